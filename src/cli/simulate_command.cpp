// `swimfit simulate`: a pacing strategy or profile integrated by CVODES, and
// what it costs against the optimal plan (--plots: the plan and the pacing
// figure, whose last panel is the time behind the plan along the race).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "commands.hpp"
#include "figure_options.hpp"
#include "model_source.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/json.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/planning/plan.hpp"
#include "swimfit/planning/plan_format.hpp"
#include "swimfit/planning/simulate.hpp"
#include "swimfit/plotting/figures.hpp"
#include "swimfit/plotting/gnuplot.hpp"

namespace swimfit::cli {
namespace {

struct SimulateCommandOptions {
  ModelSource model;
  std::optional<double> distance;  // in the pool's unit
  std::string pool = "50m";
  std::string strategy;
  std::string target_time;
  std::optional<double> percent;
  std::string profile_path;
  std::string time_limit;
  bool json = false;
  std::optional<std::string> csv_path;
  std::optional<std::string> splits_csv_path;  // the split table, for a spreadsheet
  double resolution = 0.1;
  std::optional<std::string> plots_dir;
  FigureCliOptions figure;
};

// The figures' samples per second along the simulated trajectory.
constexpr double kFigureSamplesPerSecond = 20.0;

int RunSimulate(const SimulateCommandOptions& o) {
  const RenderOptions render = RenderOptionsFromCli(o.figure, o.plots_dir.has_value());
  // The strategy first: a bad one is reported before any calibration runs.
  std::string name = o.strategy;
  if (name.empty()) name = o.profile_path.empty() ? "" : "profile";
  if (name.empty()) {
    throw Error(ErrorKind::kUsage, "", 0,
                "give --strategy all-out|even|negative-split|positive-split, or --profile "
                "FILE.csv");
  }
  const auto kind = ParseStrategyKind(name);
  if (!kind) {
    throw Error(ErrorKind::kProfile, "", 0,
                "unknown strategy '" + name +
                    "': want all-out, even, negative-split, positive-split or profile");
  }
  Strategy strategy;
  if (*kind == StrategyKind::kTimeProfile) {
    if (o.profile_path.empty()) {
      throw Error(ErrorKind::kUsage, "", 0, "--strategy profile needs --profile FILE.csv");
    }
    strategy = ReadProfile(o.profile_path);
  } else {
    if (!o.profile_path.empty()) {
      throw Error(ErrorKind::kUsage, "", 0, "--profile goes with --strategy profile, not " + name);
    }
    strategy.kind = *kind;
    strategy.source = "--strategy " + name;
  }
  const bool split = *kind == StrategyKind::kNegativeSplit || *kind == StrategyKind::kPositiveSplit;
  if (split && !o.percent) {
    throw Error(ErrorKind::kUsage, "", 0, "--strategy " + name + " needs --percent P");
  }
  if (!split && o.percent) {
    throw Error(ErrorKind::kUsage, "", 0, "--percent goes with negative-split or positive-split");
  }
  if (o.percent) strategy.split_percent = *o.percent;
  const bool paced = *kind == StrategyKind::kEvenPace || split;
  if (!o.target_time.empty()) {
    if (!paced) {
      throw Error(ErrorKind::kUsage, "", 0,
                  "--target-time goes with even, negative-split or positive-split");
    }
    strategy.target_time = ParseTimeOption(o.target_time, "--target-time");
  }
  if (!o.distance) throw Error(ErrorKind::kUsage, "", 0, "give --distance");
  const std::optional<Pool> pool = PoolOption(o.pool);
  RequireInRange(kResolutionRange, o.resolution, "--resolution");
  RequireInRange(kDistanceRange, *o.distance * pool->unit_m, "--distance (in metres)");
  const LoadedModel loaded = LoadModel(o.model);

  SimulationOptions options;
  options.pool = *pool;
  options.distance_m = *o.distance * pool->unit_m;
  options.resolution = !o.csv_path && !o.json ? 0.0 : o.resolution;
  if (!o.time_limit.empty()) {
    if (o.splits_csv_path) {
      throw Error(ErrorKind::kUsage, "", 0,
                  "--splits-csv needs a race to the finish: it goes with --distance, not --time");
    }
    options.time_limit = ParseTimeOption(o.time_limit, "--time");
    RequireInRange(kRaceTimeRange, *options.time_limit, "--time");
  }
  if (strategy.target_time) RequireInRange(kRaceTimeRange, *strategy.target_time, "--target-time");
  const SimulationResult result = Simulate(loaded.model, strategy, options);

  // Everything is computed before anything is written: no partial output.
  const std::string text = FormatModelHeader(loaded.model, loaded.description) + "\n" +
                           FormatSimulation(result, options);
  nlohmann::json doc = SimulationJson(result, options);
  doc["model"] = {{"a", loaded.model.a},
                  {"b", loaded.model.b},
                  {"E0", loaded.model.E0},
                  {"source", loaded.description}};
  OutputSet outputs;
  if (o.csv_path) outputs.Add(*o.csv_path, TrajectoryCsv(result.trajectory));
  if (o.splits_csv_path) {
    outputs.Add(*o.splits_csv_path, SplitsCsv(result.lap_splits, result.fifty_splits, *pool));
  }
  if (o.plots_dir) {
    // The figure samples the strategy as finely as the plan; the table's
    // run is reused when it already does.
    SimulationOptions fine = options;
    fine.resolution = 1.0 / kFigureSamplesPerSecond;
    const SimulationResult drawn =
        options.resolution == fine.resolution ? result : Simulate(loaded.model, strategy, fine);
    PlanOptions plan_options;
    plan_options.resolution = 0.0;  // the figures sample the arcs themselves
    const RacePlan plan =
        MinimumTimePlan(loaded.model, options.distance_m, options.pool, plan_options);
    StageFigures({PlanFigure(plan, loaded.FigureLabel(), kFigureSamplesPerSecond),
                  PacingFigure(plan, drawn, loaded.FigureLabel(), kFigureSamplesPerSecond)},
                 *o.plots_dir, outputs, render);
  }
  outputs.Commit();
  WriteStdout(o.json ? DumpJson(doc, 2) : text);
  return kExitOk;
}

}  // namespace

Command AddSimulateCommand(CLI::App& app) {
  auto o = std::make_shared<SimulateCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "integrate a pacing strategy with CVODES and compare it with the optimal plan");
  AddModelOptions(cmd, o->model);
  cmd->add_option("--distance", o->distance,
                  "race distance in the pool's unit (m, or yd for --pool 25yd)");
  cmd->add_option("--pool", o->pool, "pool length: 25m, 50m (default) or 25yd");
  cmd->add_option("--strategy", o->strategy,
                  "all-out, even, negative-split, positive-split or profile");
  cmd->add_option("--target-time", o->target_time,
                  "even/split: finishing time to aim at (48.30 or 1:45.35); default: the "
                  "fastest pace of that shape whose energy lasts");
  cmd->add_option("--percent", o->percent,
                  "negative/positive split: second-half target speed +/- P % of the first's");
  cmd->add_option("--profile", o->profile_path,
                  "profile CSV: header t,u (time -> force) or distance_m,speed (distance -> "
                  "target speed)");
  cmd->add_option("--time", o->time_limit,
                  "report the distance reached in this time instead of the finishing time");
  cmd->add_flag("--json", o->json, "print one JSON document instead of the table");
  cmd->add_option(
      "--csv", o->csv_path,
      "write the trajectory (t_s, distance_m, speed_mps, u, energy_jpkg) to this CSV file");
  cmd->add_option("--splits-csv", o->splits_csv_path,
                  "write the split table (per length and per 50) to this CSV file");
  cmd->add_option("--resolution", o->resolution, "seconds between trajectory samples (0.1)");
  cmd->add_option("--plots", o->plots_dir,
                  "also render the plan and the pacing figure (speed, force, energy and the time "
                  "behind the plan against distance) into this directory");
  AddFigureOptions(cmd, &o->figure);
  return {cmd, [o] { return RunSimulate(*o); }};
}

}  // namespace swimfit::cli
