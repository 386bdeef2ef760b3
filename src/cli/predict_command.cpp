// `swimfit predict`: race times from a swimmer's records by the aerobic model
// (calibration/aerobic_fit.hpp) and the rules of thumb
// (calibration/baselines.hpp), each fitted to all the records given, with
// the leave-one-out spread of each.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "commands.hpp"
#include "model_source.hpp"
#include "swimfit/calibration/aerobic_fit.hpp"
#include "swimfit/calibration/baselines.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/control/race.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/json.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/core/parallel.hpp"
#include "swimfit/core/random.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/fit_json.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/planning/aerobic_plan.hpp"
#include "swimfit/planning/plan.hpp"

namespace swimfit::cli {
namespace {

struct PredictCommandOptions {
  std::string records_path;
  std::string fit_path;            // --fit: one race from a fit file, with its splits
  std::optional<double> distance;  // --fit: in the pool's unit
  std::string pool = "50m";
  std::string method;  // empty: all three
  std::vector<double> distances{50, 100, 200, 400, 800, 1500};
  double drag = 0.32;
  std::string model = "aerobic";  // the optimal-control model: aerobic | aerobic-turns
  TurnsOptions turns;             // --turn-gain, --start-time, --start-speed (aerobic-turns)
  bool json = false;
  long long monte_carlo = 0;  // draws of the record times; 0: off
  std::uint64_t seed = 2006271;
  double time_resolution = 0.005;  // s: each record time uniform within +- this
};

const char* const kMethods[] = {"model", "riegel", "critical-speed", "energy-balance"};

// What every fit of a prediction shares: the drag coefficient, the turns
// model (when the turn gain is set) and the pool the predictions are for.
struct Setting {
  double drag = 0.32;
  std::optional<double> turn_gain;  // m per wall: the model with turns
  std::optional<RaceStart> start;   // its start section, when given
  double pool_length_m = 50.0;      // of the predicted races
};

// One method fitted to a set of records: its parameters and its prediction
// of a race of d metres in a pool of L metres (only the model with turns
// reads the pool).
struct MethodFit {
  std::string method;
  nlohmann::json parameters;
  std::string summary;  // the parameters in words
  std::function<double(double d, double L)> predict_in;
  std::vector<FitWarning> warnings;  // the model's only
};

MethodFit FitMethod(const std::string& method, const RecordSet& set, const Setting& setting) {
  const std::vector<Record>& records = set.records;
  const double drag = setting.drag;
  MethodFit out;
  out.method = method;
  if (method == "model") {
    AerobicFitOptions options;
    options.a = drag;
    options.turn_gain = setting.turn_gain;
    options.start = setting.start;
    const AerobicFitResult f = FitAerobic(set, options);
    const AerobicParameters m = f.model;
    out.parameters = {{"a", m.a}, {"b", m.b}, {"E0", m.E0}, {"sigma", m.sigma}};
    out.summary =
        fmt::format("aerobic model{}: b = {:.4f} N/kg, E0 = {:.2f} J/kg, sigma = {:.4f} W/kg",
                    setting.turn_gain ? " with turns" : "", m.b, m.E0, m.sigma);
    if (setting.turn_gain) {
      const double gain = *setting.turn_gain;
      out.parameters["turn_gain_m"] = gain;
      out.summary += fmt::format(", turn gain {:g} m", gain);
      const std::optional<RaceStart> start = setting.start;
      if (start) {
        out.parameters["start"] = RaceStartJson(start);
        out.summary += fmt::format(", 15 m in {:g} s from {:g} m/s", start->time, start->speed);
      }
      out.predict_in = [m, gain, start](double d, double L) {
        return RaceMinimumTime(m, TurnsGeometry(L, gain, start), d);
      };
    } else {
      out.predict_in = [m](double d, double) { return AerobicMinimumTime(m, d); };
    }
    out.warnings = f.warnings;
  } else if (method == "riegel") {
    const RiegelFit f = FitRiegel(records);
    out.parameters = {{"c", f.c}, {"k", f.k}};
    out.summary = fmt::format("T = {:.4g} * D^{:.4f}", f.c, f.k);
    out.predict_in = [f](double d, double) { return f.Predict(d); };
  } else if (method == "critical-speed") {
    const CriticalSpeedFit f = FitCriticalSpeed(records);
    out.parameters = {{"critical_speed", f.critical_speed},
                      {"critical_speed_pace_per_100", 100.0 / f.critical_speed},
                      {"d_prime", f.d_prime}};
    out.summary = fmt::format("CS = {:.4f} m/s ({} per 100 m), D' = {:.2f} m", f.critical_speed,
                              FormatRaceTime(100.0 / f.critical_speed), f.d_prime);
    out.predict_in = [f](double d, double) { return f.Predict(d); };
  } else {
    const EnergyBalanceFit f = FitEnergyBalance(records, drag);
    out.parameters = {{"a", f.a}, {"sigma", f.sigma}, {"E0", f.E0}, {"t0", f.t0}};
    out.summary = fmt::format("a = {:g} /m, sigma = {:.4f} W/kg, E0 = {:.2f} J/kg, t0 = {:.3f} s",
                              f.a, f.sigma, f.E0, f.t0);
    out.predict_in = [f](double d, double) { return f.Predict(d); };
  }
  return out;
}

// The leave-one-out spread of a method: each record between the shortest
// and the longest predicted from all the others (the validation protocol of
// the README), the RMS of the relative errors. Records whose rest the method
// cannot fit are left out; nullopt when fewer than two are left.
std::optional<double> LeaveOneOutRms(const std::string& method, const RecordSet& set,
                                     const Setting& setting) {
  double sum = 0.0;
  int n = 0;
  // Record files are sorted by distance: the first and last are the ends.
  for (std::size_t i = 1; i + 1 < set.records.size(); ++i) {
    RecordSet rest = set;
    rest.records.erase(rest.records.begin() + static_cast<std::ptrdiff_t>(i));
    try {
      const MethodFit f = FitMethod(method, rest, setting);
      const Record& held = set.records[i];
      // The held-out race in its own pool.
      const double L = PoolLengthMetres(held.pool).value_or(setting.pool_length_m);
      const double e = (f.predict_in(held.distance_m, L) - held.time_s) / held.time_s;
      if (!std::isfinite(e)) continue;
      sum += e * e;
      ++n;
    } catch (const std::exception&) {
      continue;
    }
  }
  if (n < 2) return std::nullopt;
  return std::sqrt(sum / n);
}

// The 2.5 and 97.5 percentiles of each method's prediction at each distance
// over `draws` refits to the record times, each moved uniformly within
// +-half_width (timing to the hundredth: 0.005 s). Draw k depends on the
// seed and k only.
struct MonteCarloBand {
  std::vector<double> low, high;  // per distance
  int failed = 0;                 // draws whose fit failed
};
MonteCarloBand TimingNoiseBand(const std::string& method, const RecordSet& set,
                               const std::vector<double>& distances, const Setting& setting,
                               long long draws, std::uint64_t seed, double half_width) {
  const std::size_t n = static_cast<std::size_t>(draws);
  std::vector<std::vector<double>> samples(n);
  ParallelFor(n, 0, [&](std::size_t k) {
    std::mt19937_64 rng(MixSeed(seed, k));
    RecordSet moved = set;
    for (auto& r : moved.records) r.time_s += Uniform(rng, -half_width, half_width);
    try {
      const MethodFit f = FitMethod(method, moved, setting);
      for (double d : distances) samples[k].push_back(f.predict_in(d, setting.pool_length_m));
    } catch (const std::exception&) {
      samples[k].clear();  // counted as failed below
    }
  });
  MonteCarloBand band;
  for (std::size_t i = 0; i < distances.size(); ++i) {
    std::vector<double> at;
    for (const auto& s : samples) {
      if (s.size() == distances.size() && std::isfinite(s[i])) at.push_back(s[i]);
    }
    if (at.empty()) {
      band.low.push_back(std::nan(""));
      band.high.push_back(std::nan(""));
      continue;
    }
    std::sort(at.begin(), at.end());
    const auto q = [&](double p) {
      return at[static_cast<std::size_t>(std::lround(p * static_cast<double>(at.size() - 1)))];
    };
    band.low.push_back(q(0.025));
    band.high.push_back(q(0.975));
  }
  for (const auto& s : samples) band.failed += s.size() == distances.size() ? 0 : 1;
  return band;
}

// The pool (--pool), and the optimal-control model: --model aerobic (from
// rest) or aerobic-turns (with --turn-gain, default kDefaultTurnGain).
Setting MakeSetting(const PredictCommandOptions& o) {
  Setting setting;
  setting.drag = o.drag;
  const auto pool = ParsePool(o.pool);
  if (!pool) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--pool must be 25m, 50m or 25yd, not '" + ToPrintableLine(o.pool) + "'");
  }
  setting.pool_length_m = pool->length_m;
  if (o.model == "aerobic-turns") {
    setting.turn_gain = TurnGainOf(o.turns);
  } else if (o.model != "aerobic") {
    throw Error(ErrorKind::kUsage, "", 0,
                "--model must be aerobic or aerobic-turns, not '" + ToPrintableLine(o.model) + "'");
  } else if (o.turns.any()) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--turn-gain, --start-time and --start-speed are for --model aerobic-turns");
  }
  setting.start = GivenStartOf(o.turns);
  if (o.turns.start_speed && !setting.start) {
    throw Error(ErrorKind::kUsage, "", 0, "--start-speed needs --start-time");
  }
  return setting;
}

// --fit FIT.json --distance D --pool P: one race of the fitted model, its
// time, pace and optimal splits.
int RunPredictFromFit(const PredictCommandOptions& o) {
  if (!o.records_path.empty() || !o.method.empty()) {
    throw Error(ErrorKind::kUsage, "", 0,
                "give either --fit or --records (with --method), not both");
  }
  if (!o.distance) throw Error(ErrorKind::kUsage, "", 0, "--fit needs --distance");
  if (o.model != "aerobic" || o.turns.any()) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--model, --turn-gain, --start-time and --start-speed go with --records: a fit "
                "file names its own model");
  }
  if (o.monte_carlo != 0) {
    throw Error(ErrorKind::kUsage, "", 0, "--monte-carlo refits records: it goes with --records");
  }
  const auto pool = ParsePool(o.pool);
  if (!pool) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--pool must be 25m, 50m or 25yd, not '" + ToPrintableLine(o.pool) + "'");
  }
  RequireInRange(kDistanceRange, *o.distance * pool->unit_m, "--distance");
  const FitModel fit = ReadFitModelWithSupply(o.fit_path);
  const AerobicParameters p{fit.model.a, fit.model.b, fit.model.E0, fit.sigma};
  AerobicRacePlan plan;
  try {
    plan = PlanAerobicRace(p, *o.distance, *pool, fit.turn_gain, fit.start);
  } catch (const std::invalid_argument& e) {
    throw Error(ErrorKind::kUsage, "", 0, std::string("--distance: ") + e.what());
  }
  const std::string unit = pool->unit;
  std::string out;
  if (o.json) {
    nlohmann::json doc;
    doc["fit_file"] = o.fit_path;
    const char* name = fit.turn_gain ? "aerobic-turns" : fit.aerobic ? "aerobic" : "wang2006";
    doc["model"] = {{"name", name}, {"a", p.a}, {"b", p.b}, {"E0", p.E0}, {"sigma", p.sigma}};
    if (fit.turn_gain) {
      doc["model"]["turn_gain_m"] = *fit.turn_gain;
      doc["model"]["start"] = RaceStartJson(fit.start);
      doc["turns"] = plan.turns;
    }
    doc["distance"] = plan.distance;
    doc["distance_m"] = plan.distance_m;
    doc["pool"] = pool->name;
    doc["predicted_time"] = plan.predicted_time;
    doc["pace_per_100"] = plan.pace_per_100;
    doc["structure"] = plan.optimum.structure;
    nlohmann::json splits = nlohmann::json::array();
    for (const auto& sp : plan.splits) {
      splits.push_back({{"distance", sp.distance},
                        {"distance_m", sp.distance * pool->unit_m},
                        {"time", sp.time},
                        {"lap", sp.lap}});
    }
    doc["splits"] = splits;
    out = DumpJson(doc, 2) + "\n";
  } else {
    out =
        fmt::format("Prediction from {} (b = {:.4f} N/kg, E0 = {:.2f} J/kg, sigma = {:.4f} W/kg)\n",
                    ToPrintableLine(o.fit_path), p.b, p.E0, p.sigma);
    out += fmt::format("  {:g} {} in a {} pool: {}, {} per 100 {}, optimal control {{{}}}\n\n",
                       plan.distance, unit, pool->name, FormatRaceTime(plan.predicted_time),
                       FormatRaceTime(plan.pace_per_100), unit, plan.optimum.structure);
    out += fmt::format("  {:>10}  {:>10}  {:>8}\n", "distance", "time", "split");
    for (const auto& sp : plan.splits) {
      out += fmt::format("  {:>7g} {:<2}  {:>10}  {:>8.2f}\n", sp.distance, unit,
                         FormatRaceTime(sp.time), sp.lap);
    }
    const std::string opening =
        fit.start ? fmt::format("dives to 15 m in {:.2f} s and swims on from {:.2f} m/s",
                                fit.start->time, fit.start->speed)
                  : std::string("swims from rest (no dive)");
    out += fit.turn_gain ? fmt::format(
                               "\nThe model {};\nat each of its {} walls the push-off gains "
                               "{:g} m, so the pool sets the time as well as where\nthe splits "
                               "fall.\n",
                               opening, plan.turns, *fit.turn_gain)
                         : std::string(
                               "\nThe model swims from rest with no dive and no turns: the pool "
                               "sets where the splits fall,\nnot the time.\n");
  }
  WriteStdout(out);
  return kExitOk;
}

int RunPredict(const PredictCommandOptions& o) {
  if (!o.fit_path.empty()) return RunPredictFromFit(o);
  if (o.records_path.empty()) {
    throw Error(ErrorKind::kUsage, "", 0, "give --records FILE.csv or --fit FIT.json");
  }
  if (o.distance)
    throw Error(ErrorKind::kUsage, "", 0, "--distance goes with --fit; use --distances");
  std::vector<std::string> methods;
  if (o.method.empty()) {
    methods.assign(std::begin(kMethods), std::end(kMethods));
  } else if (std::find(std::begin(kMethods), std::end(kMethods), o.method) != std::end(kMethods)) {
    methods.push_back(o.method);
  } else {
    throw Error(ErrorKind::kUsage, "", 0,
                "unknown --method '" + ToPrintableLine(o.method) +
                    "': want model, riegel, critical-speed or energy-balance");
  }
  RequireInRange(kDragRange, o.drag, "--drag");
  for (double d : o.distances) RequireInRange(kDistanceRange, d, "--distances");
  const Setting setting = MakeSetting(o);
  if (ParsePool(o.pool)->unit != "m") {
    throw Error(ErrorKind::kUsage, "", 0,
                "--records predicts races in metres: --pool 50m or 25m (for a race in yards, "
                "fit first and use predict --fit with --pool 25yd)");
  }
  if (setting.turn_gain) {
    for (double d : o.distances) {
      const double lengths = d / setting.pool_length_m;
      if (std::abs(lengths - std::round(lengths)) > 1e-9) {
        throw Error(ErrorKind::kUsage, "", 0,
                    fmt::format("--distances: {:g} m is not a whole number of {:g} m lengths "
                                "(--pool {})",
                                d, setting.pool_length_m, ToPrintableLine(o.pool)));
      }
    }
  }
  const RecordSet records = ReadRecords(o.records_path);
  RequireOneRecordSet(records, "predict");
  std::vector<MethodFit> fits;
  std::vector<std::vector<double>> times;
  std::vector<std::optional<double>> spreads;
  std::vector<MonteCarloBand> bands;
  if (o.monte_carlo < 0 || o.monte_carlo > static_cast<long long>(kMaxMonteCarloDraws)) {
    throw Error(
        ErrorKind::kUsage, "", 0,
        fmt::format("--monte-carlo = {} is outside [0, {}]", o.monte_carlo, kMaxMonteCarloDraws));
  }
  if (!(o.time_resolution > 0.0 && o.time_resolution <= 10.0)) {
    throw Error(ErrorKind::kUsage, "", 0, "--time-resolution must lie in (0, 10] s");
  }
  for (const auto& m : methods) {
    try {
      fits.push_back(FitMethod(m, records, setting));
    } catch (const std::invalid_argument& e) {
      throw Error(ErrorKind::kRecords, records.path, 0, m + ": " + e.what());
    }
    std::vector<double> t;
    for (double d : o.distances) t.push_back(fits.back().predict_in(d, setting.pool_length_m));
    times.push_back(t);
    spreads.push_back(LeaveOneOutRms(m, records, setting));
    if (o.monte_carlo > 0) {
      bands.push_back(TimingNoiseBand(m, records, o.distances, setting, o.monte_carlo, o.seed,
                                      o.time_resolution));
    }
  }

  std::string out;
  if (o.json) {
    nlohmann::json doc;
    doc["records_file"] = records.path;
    // The pool of the model's predicted races (the rules know no pools).
    doc["pool"] =
        setting.turn_gain ? nlohmann::json(ParsePool(o.pool)->name) : nlohmann::json(nullptr);
    nlohmann::json arr = nlohmann::json::array();
    for (std::size_t k = 0; k < fits.size(); ++k) {
      const MethodFit& f = fits[k];
      nlohmann::json preds = nlohmann::json::array();
      for (std::size_t i = 0; i < o.distances.size(); ++i) {
        const double t = times[k][i];
        nlohmann::json p = {{"distance_m", o.distances[i]},
                            {"predicted_time", t},
                            {"pace_per_100", 100.0 * t / o.distances[i]}};
        if (spreads[k]) {
          p["band_low"] = t * (1.0 - *spreads[k]);
          p["band_high"] = t * (1.0 + *spreads[k]);
        }
        if (!bands.empty()) {
          p["mc_low"] = bands[k].low[i];
          p["mc_high"] = bands[k].high[i];
        }
        // The swimmer's own time there, when the records have one.
        if (const Record* r = records.Find(o.distances[i])) p["record_time"] = r->time_s;
        preds.push_back(p);
      }
      nlohmann::json warnings = nlohmann::json::array();
      for (const auto& w : f.warnings)
        warnings.push_back({{"code", w.code}, {"message", w.message}});
      arr.push_back({{"method", f.method},
                     {"parameters", f.parameters},
                     {"leave_one_out_rms",
                      spreads[k] ? nlohmann::json(*spreads[k]) : nlohmann::json(nullptr)},
                     {"predictions", preds},
                     {"warnings", warnings}});
      if (!bands.empty()) {
        arr.back()["monte_carlo"] = {{"draws", o.monte_carlo},
                                     {"failed", bands[k].failed},
                                     {"seed", o.seed},
                                     {"time_half_width_s", o.time_resolution}};
      }
    }
    doc["methods"] = arr;
    out = DumpJson(doc, 2) + "\n";
  } else {
    out = fmt::format("Predictions from {} ({} records), each method fitted to all of them{}\n",
                      ToPrintableLine(records.path), records.records.size(),
                      setting.turn_gain
                          ? fmt::format("; the model's races in a {} pool", ToPrintableLine(o.pool))
                          : std::string());
    for (std::size_t k = 0; k < fits.size(); ++k) {
      out += fmt::format("  {:<15} {}\n", fits[k].method, fits[k].summary);
      out += fmt::format("  {:<15} leave-one-out spread: {}\n", "",
                         spreads[k] ? fmt::format("{:.2f} %", 100.0 * *spreads[k])
                                    : std::string("too few records"));
    }
    out += fmt::format("\n  {:>10}", "distance");
    for (const auto& f : fits) out += fmt::format(" {:>16}", f.method);
    out += fmt::format(" {:>12}\n", "record");
    for (std::size_t i = 0; i < o.distances.size(); ++i) {
      out += fmt::format("  {:>8g} m", o.distances[i]);
      for (std::size_t k = 0; k < fits.size(); ++k) {
        out += fmt::format(" {:>16}", FormatRaceTime(times[k][i]));
      }
      const Record* r = records.Find(o.distances[i]);
      out += fmt::format(" {:>12}\n", r ? FormatRaceTime(r->time_s) : std::string("-"));
    }
    if (!bands.empty()) {
      out += fmt::format(
          "\n  Timing noise: 95 % of {} refits to the record times moved within +-{} s fall "
          "within\n  {:>10}",
          o.monte_carlo, FormatNumber(o.time_resolution), "");
      for (const auto& f : fits) out += fmt::format(" {:>16}", f.method);
      out += "\n";
      for (std::size_t i = 0; i < o.distances.size(); ++i) {
        out += fmt::format("  {:>8g} m", o.distances[i]);
        for (std::size_t k = 0; k < fits.size(); ++k) {
          out += fmt::format(" {:>16}",
                             fmt::format("+-{:.2f} s", 0.5 * (bands[k].high[i] - bands[k].low[i])));
        }
        out += "\n";
      }
    }
    for (const auto& f : fits) {
      for (const auto& w : f.warnings) out += fmt::format("\n  [{}] {}", w.code, w.message);
    }
    out +=
        "\n\nThe leave-one-out spread is the RMS error of each record between the shortest and "
        "the\nlongest predicted from all the others: what to expect of a prediction between "
        "the records,\nmore beyond them; it measures how well the method follows the records. "
        "The model is the\naerobic optimal-pacing model, ";
    out += !setting.turn_gain ? std::string("starting from rest, with no dive and no turns")
           : setting.start    ? fmt::format(
                                    "diving to 15 m in {:g} s and turning at every wall of the pool,\n"
                                       "where the push-off gains {:g} m",
                                    setting.start->time, *setting.turn_gain)
                           : fmt::format(
                                 "starting from rest (no dive) and turning at every wall of the "
                                 "pool,\nwhere the push-off gains {:g} m",
                                 *setting.turn_gain);
    out +=
        "; the three rules fit a curve through the records and know nothing\nof pacing or "
        "pools.\n";
  }
  WriteStdout(out);
  return kExitOk;
}

}  // namespace

Command AddPredictCommand(CLI::App& app) {
  auto o = std::make_shared<PredictCommandOptions>();
  CLI::App* sub =
      app.add_subcommand("predict",
                         "predict race times from a swimmer's records by the aerobic model, "
                         "Riegel's power law, the critical-speed line and the steady energy "
                         "balance");
  sub->add_option("--records", o->records_path, "record file (CSV, one set)");
  sub->add_option("--fit", o->fit_path,
                  "fit JSON (`swimfit fit --json`, either model): one race with its splits");
  sub->add_option("--distance", o->distance, "with --fit: the race, in the pool's unit");
  sub->add_option("--pool", o->pool,
                  "the pool of the predicted races: 50m (default), 25m or 25yd; it changes the "
                  "time with turns (--model aerobic-turns or an aerobic-turns fit)");
  sub->add_option("--model", o->model,
                  "the optimal-control model of --method model: aerobic (from rest, default) or "
                  "aerobic-turns (with the turns of each pool)");
  AddTurnsOptions(sub, o->turns);
  sub->add_option("--method", o->method,
                  "model (the aerobic optimal-pacing model), riegel, critical-speed or "
                  "energy-balance; default: all four");
  sub->add_option("--distances", o->distances, "distances to predict (m), default 50 ... 1500")
      ->delimiter(',');
  sub->add_option("--drag", o->drag, "energy balance: drag coefficient a (1/m), default 0.32");
  sub->add_flag("--json", o->json, "print one JSON document instead of the table");
  sub->add_option("--monte-carlo", o->monte_carlo,
                  "with --records: refit N times to the record times moved by timing noise, "
                  "for a 95 % band");
  sub->add_option("--seed", o->seed, "Monte Carlo seed (default 2006271)");
  sub->add_option("--time-resolution", o->time_resolution,
                  "Monte Carlo: each record time uniform within +- this (s), default 0.005");
  return Command{sub, [o] { return RunPredict(*o); }};
}

}  // namespace swimfit::cli
