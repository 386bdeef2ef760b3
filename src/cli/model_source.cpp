#include "model_source.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/fit_json.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"

namespace fs = std::filesystem;

namespace swimfit::cli {

void AddModelOptions(CLI::App* cmd, ModelSource& source) {
  cmd->add_option("--spec", source.spec_path, "fit spec (fits/*.toml): calibrate, then use it");
  cmd->add_option("--fit", source.fit_path, "the JSON `swimfit fit --json` wrote");
  cmd->add_option("--a", source.a, "drag coefficient a (1/m), with --b and --E0");
  cmd->add_option("--b", source.b,
                  "b: the most propulsive force the swimmer can make, per kg of body mass (N/kg; "
                  "about 1.8 for an Olympic sprinter)");
  cmd->add_option("--E0", source.E0,
                  "E0: her anaerobic capacity, the energy she can spend beyond what breathing "
                  "supplies, per kg (J/kg; about 176 for an Olympic sprinter)");
}

LoadedModel LoadModel(const ModelSource& s, bool aerobic) {
  const bool explicit_values = s.a || s.b || s.E0;
  const int sources = !s.spec_path.empty() + !s.fit_path.empty() + explicit_values;
  if (sources != 1) {
    throw Error(ErrorKind::kUsage, "", 0,
                sources == 0 ? "give the model: --spec FILE.toml, --fit FILE.json, or --a "
                               "--b --E0"
                             : "give the model one way only: --spec, --fit, or --a --b --E0");
  }
  LoadedModel out;
  if (!s.spec_path.empty()) {
    const FitSpec spec = ReadSpec(s.spec_path);
    FitSpec quick = spec;
    // The plan needs a, b and E0 only: skip the grid, reference and plans.
    quick.grid_step.reset();
    quick.reference_E0.reset();
    quick.plan_times.clear();
    const FitResult fit = Calibrate(quick, ReadRecords(spec.records_path));
    out.model = fit.model;
    out.description = s.spec_path + " (calibrated on " + spec.records_path + ")";
    std::vector<std::string> names;
    for (const RecordResult& r : fit.record_results) names.push_back(r.record.athlete);
    out.athlete = CommonText(names);
    out.inputs = {spec.path, spec.records_path};
  } else if (!s.fit_path.empty()) {
    const FitModel fit = ReadFitModelWithSupply(s.fit_path);
    if ((fit.aerobic || fit.sigma > 0.0) && !aerobic) {
      throw Error(ErrorKind::kSpec, s.fit_path, 0,
                  "a fit of the aerobic model (model.sigma): this command uses the paper's "
                  "model and would drop sigma; give a fit of --model wang2006, or give this "
                  "one to `swimfit predict --fit`, which plans the aerobic model's races "
                  "with their splits");
    }
    out.model = fit.model;
    out.sigma = fit.sigma;
    out.description = s.fit_path;
    out.athlete = fit.athlete;
    out.inputs = {s.fit_path};
  } else {
    if (!s.b || !s.E0) {
      throw Error(ErrorKind::kUsage, "", 0, "--b and --E0 are both needed (--a defaults to 0.32)");
    }
    out.model = ModelParameters{s.a.value_or(0.32), *s.b, *s.E0};
    CheckModelParameters(out.model, ErrorKind::kUsage, "", "--");
    out.description = "given on the command line";
  }
  return out;
}

void RequireInRange(const Range& range, double value, std::string_view option) {
  const std::string reason = OutOfRange(range, value, option);
  if (!reason.empty()) throw Error(ErrorKind::kUsage, "", 0, reason);
}

void RequireOneRecordSet(const RecordSet& records, std::string_view command) {
  for (const auto& r : records.records) {
    if (r.set != records.records.front().set) {
      throw Error(
          ErrorKind::kRecords, records.path, r.line,
          "the file holds more than one record set; " + std::string(command) + " takes one");
    }
  }
}

Pool PoolOption(const std::string& text) {
  const auto pool = ParsePool(text);
  if (!pool) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--pool must be 25m, 50m or 25yd, not '" + ToPrintableLine(text) + "'");
  }
  return *pool;
}

double ParseTimeOption(const std::string& text, const std::string& option) {
  try {
    return ParseTime(text);
  } catch (const std::invalid_argument& e) {
    throw Error(ErrorKind::kUsage, "", 0, option + ": " + e.what());
  }
}

void AddTurnsOptions(CLI::App* cmd, TurnsOptions& o) {
  cmd->add_option("--turn-gain", o.turn_gain,
                  "aerobic-turns: metres each wall's push-off gains (default 1.8, measured in "
                  "elite races)");
  cmd->add_option("--start-time", o.start_time,
                  "aerobic-turns: the dive to 15 m takes this long (s); with --start-speed");
  cmd->add_option("--start-speed", o.start_speed,
                  "aerobic-turns: the free swimming takes over at 15 m at this speed (m/s)");
}

void AddAerobicFitOptions(CLI::App* cmd, AerobicFitCliOptions& o) {
  cmd->add_option("--drag-prior-sd", o.drag_prior_sd,
                  "aerobic models: fit the drag a too, with a Gaussian prior of mean --drag "
                  "(default 0.32) and this standard deviation (1/m), e.g. 0.05");
  cmd->add_option("--record-sd", o.record_sd,
                  "with --drag-prior-sd: how far the records are trusted, a fraction of each "
                  "distance (e.g. 0.005); default: the misfit of the fit with a held, which lets "
                  "the records pull a at most about sqrt(n - p)/2 prior deviations");
  cmd->add_flag("--fit-turn-gain", o.fit_turn_gain,
                "aerobic-turns: fit the turn gain too, from --turn-gain (default 1.8 m); best "
                "with records from both a 50 m and a 25 m pool");
}

void ApplyAerobicFitOptions(const AerobicFitCliOptions& o, bool turns_model,
                            AerobicFitOptions& options) {
  if (o.drag_prior_sd) {
    RequireInRange(kDragPriorRange, *o.drag_prior_sd, "--drag-prior-sd");
    options.drag_prior_sd = *o.drag_prior_sd;
  }
  if (o.record_sd) {
    if (!o.drag_prior_sd) {
      throw Error(ErrorKind::kUsage, "", 0, "--record-sd goes with --drag-prior-sd");
    }
    RequireInRange(kRecordSdRange, *o.record_sd, "--record-sd");
    options.record_sd = *o.record_sd;
  }
  if (o.fit_turn_gain && !turns_model) {
    throw Error(ErrorKind::kUsage, "", 0, "--fit-turn-gain is for --model aerobic-turns");
  }
  options.fit_turn_gain = o.fit_turn_gain;
}

double TurnGainOf(const TurnsOptions& o) {
  const double gain = o.turn_gain.value_or(kDefaultTurnGain);
  RequireInRange(kTurnGainRange, gain, "--turn-gain");
  return gain;
}

std::optional<RaceStart> GivenStartOf(const TurnsOptions& o) {
  if (o.start_speed) RequireInRange(kStartSpeedRange, *o.start_speed, "--start-speed");
  if (!o.start_time) return std::nullopt;
  if (!o.start_speed) throw Error(ErrorKind::kUsage, "", 0, "--start-time needs --start-speed");
  RequireInRange(kStartTimeRange, *o.start_time, "--start-time");
  return RaceStart{15.0, *o.start_time, *o.start_speed};
}

}  // namespace swimfit::cli
