#include "swimfit/report/prediction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <exception>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "swimfit/calibration/baselines.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/parallel.hpp"
#include "swimfit/core/random.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/planning/plan_format.hpp"
#include "swimfit/report/report.hpp"

namespace swimfit {
namespace {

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

MethodFit FitMethod(const std::string& method, const RecordSet& set,
                    const RecordsPredictionOptions& setting) {
  const std::vector<Record>& records = set.records;
  const double drag = setting.drag;
  MethodFit out;
  out.method = method;
  if (method == "model") {
    AerobicFitOptions options;
    options.a = drag;
    options.turn_gain = setting.turn_gain;
    options.start = setting.start;
    options.drag_prior_sd = setting.drag_prior_sd;
    options.record_sd = setting.record_sd;
    options.fit_turn_gain = setting.fit_turn_gain;
    const AerobicFitResult f = FitAerobic(set, options);
    const AerobicParameters m = f.model;
    out.parameters = {{"a", m.a}, {"b", m.b}, {"E0", m.E0}, {"sigma", m.sigma}};
    out.summary =
        fmt::format("aerobic model{}: b = {:.4f} N/kg, E0 = {:.2f} J/kg, sigma = {:.4f} W/kg",
                    setting.turn_gain ? " with turns" : "", m.b, m.E0, m.sigma);
    if (f.drag_fitted) out.summary += fmt::format(", a = {:.4f} /m (fitted)", m.a);
    if (setting.turn_gain) {
      const double gain = *f.turn_gain;  // given, or fitted
      out.parameters["turn_gain_m"] = gain;
      out.summary += f.turn_gain_fitted ? fmt::format(", turn gain {:.3f} m (fitted)", gain)
                                        : fmt::format(", turn gain {:g} m", gain);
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
// and the longest distance predicted from the records at the other
// distances (the validation protocol of the README), the RMS of the
// relative errors. Records whose rest the method cannot fit are left out;
// nullopt when fewer than two are left.
std::optional<double> LeaveOneOutRms(const std::string& method, const RecordSet& set,
                                     const RecordsPredictionOptions& setting) {
  double sum = 0.0;
  int n = 0;
  // Record files are sorted by distance: the first and last distances are
  // the ends. A distance may come once per pool (a long- and a short-course
  // best): all of its records are held out together, so that neither
  // predicts its twin.
  const std::vector<Record>& records = set.records;
  if (records.empty()) return std::nullopt;
  const double shortest = records.front().distance_m, longest = records.back().distance_m;
  for (std::size_t i = 0; i < records.size();) {
    const double d = records[i].distance_m;
    std::size_t end = i;
    while (end < records.size() && SameDistance(records[end].distance_m, d)) ++end;
    if (SameDistance(d, shortest) || SameDistance(d, longest)) {
      i = end;
      continue;
    }
    RecordSet rest = set;
    rest.records.clear();
    for (std::size_t k = 0; k < records.size(); ++k) {
      if (k < i || k >= end) rest.records.push_back(records[k]);
    }
    try {
      const MethodFit f = FitMethod(method, rest, setting);
      for (std::size_t k = i; k < end; ++k) {
        const Record& held = records[k];
        // The held-out race in its own pool.
        const double L = PoolLengthMetres(held.pool).value_or(setting.pool.length_m);
        const double e = (f.predict_in(held.distance_m, L) - held.time_s) / held.time_s;
        if (!std::isfinite(e)) continue;
        sum += e * e;
        ++n;
      }
    } catch (const std::exception&) {
      // a rest the method cannot fit: that distance is left out
    }
    i = end;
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
                               const std::vector<double>& distances,
                               const RecordsPredictionOptions& setting, long long draws,
                               std::uint64_t seed, double half_width) {
  const std::size_t n = static_cast<std::size_t>(draws);
  std::vector<std::vector<double>> samples(n);
  ParallelFor(n, 0, [&](std::size_t k) {
    std::mt19937_64 rng(MixSeed(seed, k));
    RecordSet moved = set;
    for (auto& r : moved.records) r.time_s += Uniform(rng, -half_width, half_width);
    try {
      const MethodFit f = FitMethod(method, moved, setting);
      for (double d : distances) samples[k].push_back(f.predict_in(d, setting.pool.length_m));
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

// The swimmer's own time at `distance_m` in the pool of the predictions: a
// record swum in another pool is another race to the turns model (and the
// rules know no pools, so they are compared with it in the same way).
const Record* RecordInThePool(const RecordsPrediction& p, double distance_m) {
  if (!p.options.turn_gain && !p.rules_in_pool) return p.records.Find(distance_m);
  for (const Record& r : p.records.records) {
    if (!SameDistance(r.distance_m, distance_m)) continue;
    const std::optional<double> length = PoolLengthMetres(r.pool);
    if (!length || std::abs(*length - p.options.pool.length_m) <= 1e-9) return &r;
  }
  return nullptr;
}

}  // namespace

const std::vector<std::string>& PredictionMethods() {
  static const std::vector<std::string> methods{"model", "riegel", "critical-speed",
                                                "energy-balance"};
  return methods;
}

RecordsPrediction PredictFromRecords(const RecordSet& records,
                                     const RecordsPredictionOptions& options) {
  RecordsPrediction out;
  out.records = records;
  out.options = options;
  RecordsPredictionOptions& o = out.options;
  const bool every_method = o.methods.empty();
  if (every_method) o.methods = PredictionMethods();
  for (const auto& m : o.methods) {
    const auto& known = PredictionMethods();
    if (std::find(known.begin(), known.end(), m) == known.end()) {
      throw std::invalid_argument("unknown method '" + ToPrintableLine(m) +
                                  "': want model, riegel, critical-speed or energy-balance");
    }
  }
  if (const std::string bad = OutOfRange(kDragRange, o.drag, "drag"); !bad.empty()) {
    throw std::invalid_argument(bad);
  }
  for (double d : o.distances) {
    if (const std::string bad = OutOfRange(kDistanceRange, d, "distances"); !bad.empty()) {
      throw std::invalid_argument(bad);
    }
  }
  if (o.pool.unit != "m") {
    throw std::invalid_argument(
        "predictions from records are for races in metres: pool 50m or 25m");
  }
  if (o.start && !o.turn_gain) throw std::invalid_argument("a start section needs the turns");
  if (o.turn_gain) {
    for (double d : o.distances) {
      if (!WholeLengths(d, o.pool)) {
        throw std::invalid_argument(
            fmt::format("distances: {:g} m is not a whole number of {:g} m lengths (pool {})", d,
                        o.pool.length_m, o.pool.name));
      }
    }
  }
  if (o.monte_carlo < 0 || o.monte_carlo > static_cast<long long>(kMaxMonteCarloDraws)) {
    throw std::invalid_argument(
        fmt::format("{} Monte Carlo draws is outside [0, {}]", o.monte_carlo, kMaxMonteCarloDraws));
  }
  if (!(o.time_resolution > 0.0 && o.time_resolution <= 10.0)) {
    throw std::invalid_argument("time_resolution must lie in (0, 10] s");
  }
  // The rules know no pools: from a file that mixes them they are fitted to
  // the records of the predicted pool only (the model swims each record in
  // its own).
  bool mixed = false;
  const auto L0 =
      records.records.empty() ? std::nullopt : PoolLengthMetres(records.records.front().pool);
  for (const Record& r : records.records) {
    const auto L = PoolLengthMetres(r.pool);
    mixed = mixed || (L && L0 && std::abs(*L - *L0) > 1e-9);
  }
  RecordSet in_pool = records;
  in_pool.records.clear();
  for (const Record& r : records.records) {
    const auto L = PoolLengthMetres(r.pool);
    if (!L || std::abs(*L - o.pool.length_m) <= 1e-9) in_pool.records.push_back(r);
  }
  out.rules_in_pool = mixed;
  for (const auto& m : o.methods) {
    const bool own_pool = mixed && m != "model";
    const RecordSet& fitted = own_pool ? in_pool : records;
    MethodFit f;
    try {
      f = FitMethod(m, fitted, o);
    } catch (const std::invalid_argument& e) {
      const std::string why =
          e.what() + (own_pool ? fmt::format(" (the rules take the {} records of the {} pool "
                                             "only, since they know no pools)",
                                             fitted.records.size(), o.pool.name)
                               : std::string());
      // Asked for every method, a rule that the pool's records cannot fit
      // is left out and named; asked for by name, it is an error.
      if (own_pool && every_method) {
        out.skipped.emplace_back(m, why);
        continue;
      }
      throw Error(ErrorKind::kRecords, records.path, 0, m + ": " + why);
    }
    if (own_pool) {
      f.summary +=
          fmt::format(" (the {} records of the {} pool)", fitted.records.size(), o.pool.name);
    }
    MethodPrediction p;
    p.method = f.method;
    p.parameters = f.parameters;
    p.summary = f.summary;
    p.warnings = f.warnings;
    for (double d : o.distances) {
      try {
        p.times.push_back(f.predict_in(d, o.pool.length_m));
      } catch (const SlowerThanAnySwimmer& e) {
        throw Error(ErrorKind::kInfeasible, records.path, 0,
                    fmt::format("{}: {} m, fitted to these records: {} (leave it out of "
                                "--distances)",
                                m, FormatNumber(d), e.what()));
      }
    }
    p.records_used = static_cast<int>(fitted.records.size());
    p.leave_one_out_rms = LeaveOneOutRms(m, fitted, o);
    if (o.monte_carlo > 0) {
      MonteCarloBand band =
          TimingNoiseBand(m, fitted, o.distances, o, o.monte_carlo, o.seed, o.time_resolution);
      p.mc_low = std::move(band.low);
      p.mc_high = std::move(band.high);
      p.mc_failed = band.failed;
    }
    out.methods.push_back(std::move(p));
  }
  return out;
}

nlohmann::json RecordsPredictionJson(const RecordsPrediction& p) {
  const RecordsPredictionOptions& o = p.options;
  nlohmann::json doc;
  doc["records_file"] = p.records.path;
  // The pool of the model's predicted races (the rules know no pools).
  doc["pool"] =
      o.turn_gain || p.rules_in_pool ? nlohmann::json(o.pool.name) : nlohmann::json(nullptr);
  nlohmann::json arr = nlohmann::json::array();
  for (const MethodPrediction& f : p.methods) {
    nlohmann::json preds = nlohmann::json::array();
    for (std::size_t i = 0; i < o.distances.size(); ++i) {
      const double t = f.times[i];
      nlohmann::json row = {{"distance_m", o.distances[i]},
                            {"predicted_time", t},
                            {"pace_per_100", 100.0 * t / o.distances[i]}};
      if (f.leave_one_out_rms) {
        row["band_low"] = t * (1.0 - *f.leave_one_out_rms);
        row["band_high"] = t * (1.0 + *f.leave_one_out_rms);
      }
      if (o.monte_carlo > 0) {
        row["mc_low"] = f.mc_low[i];
        row["mc_high"] = f.mc_high[i];
      }
      // The swimmer's own time there, when the records have one.
      if (const Record* r = RecordInThePool(p, o.distances[i])) row["record_time"] = r->time_s;
      preds.push_back(row);
    }
    arr.push_back({{"method", f.method},
                   {"parameters", f.parameters},
                   {"leave_one_out_rms", f.leave_one_out_rms ? nlohmann::json(*f.leave_one_out_rms)
                                                             : nlohmann::json(nullptr)},
                   {"predictions", preds},
                   {"records_used", f.records_used},
                   {"warnings", WarningsJson(f.warnings)}});
    if (o.monte_carlo > 0) {
      arr.back()["monte_carlo"] = {{"draws", o.monte_carlo},
                                   {"failed", f.mc_failed},
                                   {"seed", o.seed},
                                   {"time_half_width_s", o.time_resolution}};
    }
  }
  doc["methods"] = arr;
  doc["skipped"] = nlohmann::json::array();
  for (const auto& [method, why] : p.skipped) {
    doc["skipped"].push_back({{"method", method}, {"reason", why}});
  }
  return doc;
}

std::string FormatRecordsPrediction(const RecordsPrediction& p) {
  const RecordsPredictionOptions& o = p.options;
  const auto& fits = p.methods;
  std::string out = fmt::format(
      "Predictions from {} ({} records), {}{}\n", ToPrintableLine(p.records.path),
      p.records.records.size(),
      p.rules_in_pool
          ? fmt::format("the model fitted to all of them, the rules (which know no pools) to "
                        "those of the {} pool",
                        o.pool.name)
          : std::string("each method fitted to all of them"),
      o.turn_gain ? fmt::format("; the model's races in a {} pool", o.pool.name) : std::string());
  for (const auto& [method, why] : p.skipped) {
    out += fmt::format("  {:<15} left out: {}\n", method, why);
  }
  for (const MethodPrediction& f : fits) {
    out += fmt::format("  {:<15} {}\n", f.method, f.summary);
    out += fmt::format("  {:<15} leave-one-out spread: {}\n", "",
                       f.leave_one_out_rms ? fmt::format("{:.2f} %", 100.0 * *f.leave_one_out_rms)
                                           : std::string("too few records"));
  }
  out += fmt::format("\n  {:>10}", "distance");
  for (const auto& f : fits) out += fmt::format(" {:>16}", f.method);
  out += fmt::format(" {:>12}\n", "record");
  for (std::size_t i = 0; i < o.distances.size(); ++i) {
    out += fmt::format("  {:>8g} m", o.distances[i]);
    for (const auto& f : fits) out += fmt::format(" {:>16}", FormatRaceTime(f.times[i]));
    const Record* r = RecordInThePool(p, o.distances[i]);
    out += fmt::format(" {:>12}\n", r ? FormatRaceTime(r->time_s) : std::string("-"));
  }
  if (o.monte_carlo > 0) {
    out += fmt::format(
        "\n  Timing noise: 95 % of {} refits to the record times moved within +-{} s fall "
        "within\n  {:>10}",
        o.monte_carlo, FormatNumber(o.time_resolution), "");
    for (const auto& f : fits) out += fmt::format(" {:>16}", f.method);
    out += "\n";
    for (std::size_t i = 0; i < o.distances.size(); ++i) {
      out += fmt::format("  {:>8g} m", o.distances[i]);
      for (const auto& f : fits) {
        out +=
            fmt::format(" {:>16}", fmt::format("+-{:.2f} s", 0.5 * (f.mc_high[i] - f.mc_low[i])));
      }
      out += "\n";
    }
  }
  for (const auto& f : fits) {
    for (const auto& w : f.warnings) out += fmt::format("\n  [{}] {}", w.code, w.message);
  }
  out +=
      "\n\nThe leave-one-out spread is the RMS error of each record between the shortest and "
      "the\nlongest distance predicted from the records at the other distances (a distance "
      "swum in\nboth pools is held out whole): what to expect of a prediction between "
      "the records,\nmore beyond them; it measures how well the method follows the records.";
  // What the methods shown are: the model, the rules, or both.
  const bool model = std::any_of(fits.begin(), fits.end(),
                                 [](const MethodPrediction& f) { return f.method == "model"; });
  const bool rules = std::any_of(fits.begin(), fits.end(),
                                 [](const MethodPrediction& f) { return f.method != "model"; });
  if (model) {
    const std::string gain = !o.turn_gain      ? std::string()
                             : o.fit_turn_gain ? std::string("the fitted turn gain")
                                               : fmt::format("{:g} m", *o.turn_gain);
    out += " The model is the\naerobic optimal-pacing model, ";
    out += !o.turn_gain ? std::string("starting from rest, with no dive and no turns")
           : o.start    ? fmt::format(
                              "diving to 15 m in {:g} s and turning at every wall of the pool,\n"
                                 "where the push-off gains {}",
                              o.start->time, gain)
                     : fmt::format(
                           "starting from rest (no dive) and turning at every wall of the "
                           "pool,\nwhere the push-off gains {}",
                           gain);
    out += rules ? "; the" : ".";
  } else {
    out += "\nThe";
  }
  if (rules) {
    const std::size_t n = fits.size() - (model ? 1 : 0);
    out += n == 1 ? " rule fits a curve through the records and knows nothing\nof pacing or pools."
           : n == 3
               ? " three rules fit a curve through the records and know nothing\nof pacing or "
                 "pools."
               : " rules fit a curve through the records and know nothing\nof pacing or pools.";
  }
  out += "\n";
  return out;
}

std::string RecordsPredictionCsv(const RecordsPrediction& p) {
  const RecordsPredictionOptions& o = p.options;
  const auto cell = [](bool has, double v) {
    return has ? fmt::format("{:.2f}", v) : std::string();
  };
  std::string out =
      "method,distance_m,predicted_time_s,predicted_time,pace_per_100m_s,record_time_s,"
      "band_low_s,band_high_s,mc_low_s,mc_high_s\n";
  for (const MethodPrediction& f : p.methods) {
    for (std::size_t i = 0; i < o.distances.size(); ++i) {
      const double t = f.times[i];
      const Record* r = RecordInThePool(p, o.distances[i]);
      const bool band = f.leave_one_out_rms.has_value();
      const bool mc = o.monte_carlo > 0;
      out += fmt::format("{},{:g},{:.2f},{},{:.2f},{},{},{},{},{}\n", f.method, o.distances[i], t,
                         FormatRaceTime(t), 100.0 * t / o.distances[i],
                         cell(r != nullptr, r ? r->time_s : 0.0),
                         cell(band, band ? t * (1.0 - *f.leave_one_out_rms) : 0.0),
                         cell(band, band ? t * (1.0 + *f.leave_one_out_rms) : 0.0),
                         cell(mc, mc ? f.mc_low[i] : 0.0), cell(mc, mc ? f.mc_high[i] : 0.0));
    }
  }
  return out;
}

std::string FitPredictionCsv(const AerobicRacePlan& plan) {
  // Each lap the difference of the cumulative times to the hundredth, so
  // that the laps add up to the final time in a spreadsheet.
  std::string out = fmt::format("distance_{},time_s,lap_s,time,lap\n", plan.pool.unit);
  double previous = 0.0;
  for (const AerobicSplit& s : plan.splits) {
    const double time = RoundToHundredth(s.time);
    const double lap = LapToHundredth(s.time, previous);
    previous = s.time;
    out += fmt::format("{:g},{:.2f},{:.2f},{},{}\n", s.distance, time, lap, FormatRaceTime(time),
                       FormatRaceTime(lap));
  }
  return out;
}

AerobicRacePlan PredictFromFit(const FitModel& fit, double distance, const Pool& pool) {
  const AerobicParameters p{fit.model.a, fit.model.b, fit.model.E0, fit.sigma};
  return PlanAerobicRace(p, distance, pool, fit.turn_gain, fit.start);
}

namespace {

// The fit's model as predict's JSON names it.
nlohmann::json FitModelJson(const FitModel& fit) {
  const char* name = fit.turn_gain ? "aerobic-turns" : fit.aerobic ? "aerobic" : "wang2006";
  nlohmann::json model = {{"name", name},
                          {"a", fit.model.a},
                          {"b", fit.model.b},
                          {"E0", fit.model.E0},
                          {"sigma", fit.sigma}};
  if (fit.turn_gain) {
    model["turn_gain_m"] = *fit.turn_gain;
    model["start"] = RaceStartJson(fit.start);
  }
  return model;
}

}  // namespace

nlohmann::json FitPredictionJson(const AerobicRacePlan& plan, const FitModel& fit,
                                 const std::string& fit_path) {
  const Pool& pool = plan.pool;
  nlohmann::json doc;
  doc["fit_file"] = fit_path;
  doc["model"] = FitModelJson(fit);
  if (fit.turn_gain) doc["turns"] = plan.turns;
  doc["distance"] = plan.distance;
  doc["distance_m"] = plan.distance_m;
  doc["pool"] = pool.name;
  doc["predicted_time"] = plan.predicted_time;
  doc["pace_per_100"] = plan.pace_per_100;
  doc["structure"] = plan.optimum.structure;
  nlohmann::json splits = nlohmann::json::array();
  for (const auto& sp : plan.splits) {
    splits.push_back({{"distance", sp.distance},
                      {"distance_m", sp.distance * pool.unit_m},
                      {"time", sp.time},
                      {"lap", sp.lap}});
  }
  doc["splits"] = splits;
  return doc;
}

std::string FormatFitPrediction(const AerobicRacePlan& plan, const FitModel& fit,
                                const std::string& fit_path) {
  const Pool& pool = plan.pool;
  const std::string unit = pool.unit;
  std::string out =
      fmt::format("Prediction from {} (b = {:.4f} N/kg, E0 = {:.2f} J/kg, sigma = {:.4f} W/kg)\n",
                  ToPrintableLine(fit_path), fit.model.b, fit.model.E0, fit.sigma);
  out += fmt::format("  {:g} {} in a {} pool: {}, {} per 100 {}, optimal control {{{}}}\n\n",
                     plan.distance, unit, pool.name, FormatRaceTime(plan.predicted_time),
                     FormatRaceTime(plan.pace_per_100), unit, plan.optimum.structure);
  out += fmt::format("  {:>10}  {:>10}  {:>8}\n", "distance", "time", "split");
  double previous = 0.0;
  for (const auto& sp : plan.splits) {
    out += fmt::format("  {:>7g} {:<2}  {:>10}  {:>8.2f}\n", sp.distance, unit,
                       FormatRaceTime(sp.time), LapToHundredth(sp.time, previous));
    previous = sp.time;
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
  if (!fit.aerobic && plan.distance_m > kPaperLongestRace) {
    out += fmt::format(
        "The paper's model has no aerobic supply: beyond {:g} m it is an extrapolation (fit "
        "--model aerobic).\n",
        kPaperLongestRace);
  }
  return out;
}

std::vector<AerobicSplitComparison> CompareFitSplits(const FitModel& fit, const RecordSet& races,
                                                     const std::string& races_path,
                                                     std::optional<double> distance,
                                                     const Pool& pool) {
  const AerobicParameters p{fit.model.a, fit.model.b, fit.model.E0, fit.sigma};
  std::vector<AerobicSplitComparison> out;
  for (const RaceWithSplits& race : RacesWithSplits(races, races_path, distance, pool)) {
    out.push_back(
        CompareAerobicSplits(p, *race.record, races_path, race.pool, fit.turn_gain, fit.start));
  }
  return out;
}

std::string FormatFitSplitComparisons(const std::vector<AerobicSplitComparison>& comparisons,
                                      const FitModel& fit, const std::string& fit_path,
                                      const std::string& races_path) {
  std::string out = fmt::format(
      "Optimal races of {} (b = {:.4f} N/kg, E0 = {:.2f} J/kg, sigma = {:.4f} W/kg) against the "
      "real races of {}\n",
      ToPrintableLine(fit_path), fit.model.b, fit.model.E0, fit.sigma, ToPrintableLine(races_path));
  for (const AerobicSplitComparison& c : comparisons) {
    out += "\n" + FormatSplitComparison(c, races_path);
  }
  return out;
}

nlohmann::json FitSplitComparisonsJson(const std::vector<AerobicSplitComparison>& comparisons,
                                       const FitModel& fit, const std::string& fit_path,
                                       const std::string& races_path) {
  nlohmann::json doc;
  doc["fit_file"] = fit_path;
  doc["model"] = FitModelJson(fit);
  doc["comparisons"] = nlohmann::json::array();
  for (const AerobicSplitComparison& c : comparisons) {
    nlohmann::json one = SplitComparisonJson(c, races_path);
    one["structure"] = c.plan.optimum.structure;
    if (fit.turn_gain) one["turns"] = c.plan.turns;
    doc["comparisons"].push_back(std::move(one));
  }
  return doc;
}

}  // namespace swimfit
