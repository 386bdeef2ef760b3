#include "swimfit/report/aerobic_report.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "swimfit/core/json.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/fit_json.hpp"
#include "swimfit/model/arcs.hpp"
#include "swimfit/report/report.hpp"

namespace swimfit {
namespace {

std::string WithError(double value, const AerobicFitResult& fit, int i, const char* format) {
  std::string out = fmt::format(fmt::runtime(format), value);
  if (fit.standard_errors && (i < 2 || fit.sigma_fitted)) {
    out += fmt::format(" ± {}", fmt::format(fmt::runtime(format), (*fit.standard_errors)[i]));
  }
  return out;
}

}  // namespace

std::string FormatAerobicReport(const AerobicFitResult& fit, const std::string& records_path) {
  const AerobicParameters& m = fit.model;
  std::string out = fmt::format(
      "swimfit: the aerobic model (Wang & Wang 2006 with Keller's aerobic supply){} fitted to "
      "{}\n\n",
      fit.turn_gain ? ", with turns," : "", ToPrintableLine(records_path));
  if (fit.drag_fitted) {
    out += fmt::format(
        "  a      = {:.4f}{} /m (drag; fitted with a Gaussian prior of sd {} /m, weighed\n"
        "           against the records' residual scale {:.3f} %, {})\n",
        m.a, fit.drag_standard_error ? fmt::format(" ± {:.4f}", *fit.drag_standard_error) : "",
        FormatNumber(*fit.drag_prior_sd), 100.0 * fit.record_sd,
        fit.record_sd_given ? "given" : "that of the fit with a held");
  } else {
    out += fmt::format("  a      = {} /m (fixed)\n", FormatNumber(m.a));
  }
  out += fmt::format(
      "  b      = {} N/kg (maximal propulsive force; terminal speed Ve = {:.4f} m/s, "
      "{})\n",
      WithError(m.b, fit, 0, "{:.5f}"), TerminalSpeed(m.a, m.b),
      FormatPacePer100(TerminalSpeed(m.a, m.b), 1.0, "m"));
  out += fmt::format("  E0     = {} J/kg (anaerobic store)\n", WithError(m.E0, fit, 1, "{:.2f}"));
  if (fit.sigma_fitted) {
    out += fmt::format(
        "  sigma  = {} W/kg (aerobic supply; steady speed (sigma/a)^(1/3) = {:.4f} m/s{})\n",
        WithError(m.sigma, fit, 2, "{:.4f}"),
        m.sigma > 0.0 ? AerobicSteadySpeed(m.a, m.sigma) : 0.0,
        m.sigma > 0.0 ? ", " + FormatPacePer100(AerobicSteadySpeed(m.a, m.sigma), 1.0, "m")
                      : std::string());
  } else {
    out += fmt::format("  sigma  = {} W/kg (held, not fitted)\n", FormatNumber(m.sigma));
  }
  if (fit.turn_gain) {
    if (fit.turn_gain_fitted) {
      out += fmt::format(
          "  turn   = {:.3f}{} m gained at each wall (fitted; the pool of each record)\n",
          *fit.turn_gain,
          fit.turn_gain_standard_error ? fmt::format(" ± {:.3f}", *fit.turn_gain_standard_error)
                                       : "");
    } else {
      out += fmt::format("  turn   = {} m gained at each wall (fixed; the pool of each record)\n",
                         FormatNumber(*fit.turn_gain));
    }
    if (fit.start) {
      out += fmt::format(
          "  start  = {:g} m in {:.3f} s, then free swimming from {:.3f} m/s\n"
          "           ({})\n",
          fit.start->distance, fit.start->time, fit.start->speed,
          fit.start_fitted ? fmt::format("the time fitted to {} laps of the records' splits, "
                                         "the speed held;\n            RMS {:.3f} s a lap, "
                                         "{} rounds",
                                         fit.split_laps, fit.split_rms, fit.start_rounds)
                           : std::string("given"));
    }
  }
  if (fit.standard_errors) {
    out += fit.drag_fitted
               ? "  (± one standard error from the Jacobian and the drag's prior, at the records'\n"
                 "   residual scale above: how far the records and the prior let the parameters\n"
                 "   move, not timing noise)\n"
               : "  (± one standard error from the Jacobian, scaled by the residuals: it measures "
                 "how\n   far the records' misfit lets the parameters move, not timing noise)\n";
  } else {
    out +=
        "  (no standard errors: no more records than fitted parameters, or a Jacobian the\n"
        "   records leave singular, which the warnings name)\n";
  }
  // With the turns, each record's pool (a swimmer's long- and short-course
  // bests at one distance are two rows).
  const auto pool = [&](std::size_t i) {
    return fit.turn_gain ? fmt::format("  {:>4g} m", fit.geometries[i].pool_length) : std::string();
  };
  out +=
      fmt::format("\n  {:>8}{}  {:>10}  {:>10}  {:>8}  {}\n", "distance",
                  fit.turn_gain ? "    pool" : "", "record", "model", "error", "optimal control");
  for (std::size_t i = 0; i < fit.records.size(); ++i) {
    const AerobicRecordFit& r = fit.records[i];
    out += fmt::format("  {:>8}{}  {:>10}  {:>10}  {:>+7.2f} %  {{{}}}\n", r.label, pool(i),
                       FormatRaceTime(r.time_s), FormatRaceTime(r.predicted_time),
                       100.0 * r.time_error, r.structure);
  }
  out += fmt::format("\n  RMS time error {:.2f} %, cost {:.6g}, {} iterations ({})\n",
                     100.0 * fit.rms_time_error, fit.cost, fit.iterations,
                     ToPrintableLine(fit.termination));
  if (!fit.warnings.empty()) {
    out += "\nWarnings:\n";
    for (const auto& w : fit.warnings) out += fmt::format("  [{}] {}\n", w.code, w.message);
  }
  out += fit.turn_gain
             ? std::string(fit.start ? "\nThe model dives to 15 m in the start's time and "
                                       "swims on from its speed;"
                                     : "\nThe model starts from rest in the water (no dive);") +
                   "\nat each wall of the record's pool the push-off gains the turn's metres, so "
                   "that a turn\ntakes less time the faster she swims.\n"
             : "\nThe model starts from rest in the water and swims one straight length: no "
               "dive, no turns.\n";
  out +=
      "{1} is full thrust, uc the constant-speed cruise, B the final phase on the "
      "aerobic\nsupply alone once the anaerobic store is empty, 0 a glide (from a start faster "
      "than the\ncruise).\n";
  return out;
}

std::string AerobicRecordsCsv(const AerobicFitResult& fit) {
  std::string out = "distance_m,time_s,pool_length_m,predicted_time_s,time_error_pct,structure\n";
  for (std::size_t i = 0; i < fit.records.size(); ++i) {
    const AerobicRecordFit& r = fit.records[i];
    out += fmt::format("{:g},{:.2f},{},{:.3f},{:.3f},\"{}\"\n", r.distance_m, r.time_s,
                       fit.turn_gain ? fmt::format("{:g}", fit.geometries[i].pool_length) : "",
                       r.predicted_time, 100.0 * r.time_error, r.structure);
  }
  return out;
}

std::string FormatAerobicJson(const AerobicFitResult& fit, const std::string& records_path) {
  const AerobicParameters& m = fit.model;
  nlohmann::json doc;
  doc["model"] = {{"name", fit.turn_gain ? "aerobic-turns" : "aerobic"},
                  {"a", m.a},
                  {"b", m.b},
                  {"E0", m.E0},
                  {"sigma", m.sigma},
                  {"sigma_fitted", fit.sigma_fitted},
                  {"a_fitted", fit.drag_fitted},
                  {"Ve", TerminalSpeed(m.a, m.b)},
                  {"Ve_pace_per_100", 100.0 / TerminalSpeed(m.a, m.b)},
                  {"steady_speed", m.sigma > 0.0 ? AerobicSteadySpeed(m.a, m.sigma) : 0.0},
                  {"steady_speed_pace_per_100",
                   m.sigma > 0.0 ? nlohmann::json(100.0 / AerobicSteadySpeed(m.a, m.sigma))
                                 : nlohmann::json(nullptr)}};
  if (fit.turn_gain) {
    doc["model"]["turn_gain_m"] = *fit.turn_gain;
    doc["model"]["turn_gain_fitted"] = fit.turn_gain_fitted;
    doc["model"]["start"] = RaceStartJson(fit.start);
    if (fit.start) doc["model"]["start"]["time_fitted"] = fit.start_fitted;
  }
  if (fit.drag_fitted) {
    doc["model"]["a_prior"] = {{"mean", fit.drag_prior_mean},
                               {"sd", *fit.drag_prior_sd},
                               {"record_scale", fit.record_sd},
                               {"record_scale_given", fit.record_sd_given}};
  }
  doc["records_file"] = records_path;
  doc["ignored_columns"] = fit.ignored_columns;
  nlohmann::json records = nlohmann::json::array();
  for (std::size_t i = 0; i < fit.records.size(); ++i) {
    const AerobicRecordFit& r = fit.records[i];
    records.push_back({{"distance_m", r.distance_m},
                       {"label", r.label},
                       {"time", r.time_s},
                       {"line", r.line},
                       {"predicted_time", r.predicted_time},
                       {"time_error", r.time_error},
                       {"distance_at_time", r.distance_at_time},
                       {"residual", r.residual},
                       {"structure", r.structure}});
    if (fit.turn_gain) {
      records.back()["pool_length_m"] = fit.geometries[i].pool_length;
      records.back()["turns"] = TurnCount(fit.geometries[i], r.distance_m);
    }
  }
  doc["records"] = records;
  doc["fit"] = {{"residual", "relative distance"},
                {"cost", fit.cost},
                {"rms_time_error", fit.rms_time_error},
                {"iterations", fit.iterations},
                {"termination", fit.termination}};
  if (fit.start_fitted) {
    doc["fit"]["splits"] = {
        {"laps", fit.split_laps}, {"rms_lap_error", fit.split_rms}, {"rounds", fit.start_rounds}};
  }
  if (fit.standard_errors) {
    const auto& se = *fit.standard_errors;
    doc["standard_errors"] = {{"b", se[0]}, {"E0", se[1]}};
    if (fit.sigma_fitted) doc["standard_errors"]["sigma"] = se[2];
    if (fit.drag_standard_error) doc["standard_errors"]["a"] = *fit.drag_standard_error;
    if (fit.turn_gain_standard_error) {
      doc["standard_errors"]["turn_gain_m"] = *fit.turn_gain_standard_error;
    }
  } else {
    doc["standard_errors"] = nullptr;
  }
  if (!fit.pair_correlations.empty()) {
    doc["correlations"] = nlohmann::json::object();
    for (const auto& [pair, r] : fit.pair_correlations) doc["correlations"][pair] = r;
  } else {
    doc["correlations"] = nullptr;
  }
  doc["warnings"] = WarningsJson(fit.warnings);
  return DumpJson(doc, 2) + "\n";
}

}  // namespace swimfit
