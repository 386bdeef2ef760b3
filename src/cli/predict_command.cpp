// `swimfit predict`: race times from a swimmer's records by the aerobic model
// and the rules of thumb, or one race of a fit file (report/prediction.hpp
// computes and prints both).
#include <fmt/format.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "figure_options.hpp"
#include "model_source.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/control/race.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/json.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/fit_json.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/planning/aerobic_plan.hpp"
#include "swimfit/planning/compare_splits.hpp"
#include "swimfit/planning/plan.hpp"
#include "swimfit/planning/plan_format.hpp"
#include "swimfit/plotting/figures.hpp"
#include "swimfit/plotting/gnuplot.hpp"
#include "swimfit/report/prediction.hpp"

namespace swimfit::cli {
namespace {

struct PredictCommandOptions {
  std::string records_path;
  std::string fit_path;            // --fit: one race from a fit file, with its splits
  std::optional<double> distance;  // --fit: in the pool's unit
  std::string compare_path;        // --fit --compare-splits: real races beside the optimal ones
  std::optional<std::string> plots_dir;  // --compare-splits --plots: a figure of each race
  FigureCliOptions figure;               // --png-size, --dpi
  std::string pool = "50m";
  std::string method;  // empty: all three
  std::vector<double> distances{50, 100, 200, 400, 800, 1500};
  double drag = 0.32;
  std::string model = "aerobic";  // the optimal-control model: aerobic | aerobic-turns
  TurnsOptions turns;             // --turn-gain, --start-time, --start-speed (aerobic-turns)
  AerobicFitCliOptions estimate;  // --drag-prior-sd, --record-sd, --fit-turn-gain
  bool json = false;
  std::optional<std::string> csv_path;  // --csv: the table for a spreadsheet
  long long monte_carlo = 0;            // draws of the record times; 0: off
  std::uint64_t seed = 2006271;
  double time_resolution = 0.005;  // s: each record time uniform within +- this
};

constexpr const char* kWithTheFit =
    "--compare-splits and --plots put real races beside a fit's optimal ones: they go with --fit "
    "(--plots with --compare-splits)";

// The pool (--pool), and the optimal-control model: --model aerobic (from
// rest) or aerobic-turns (with --turn-gain, default kDefaultTurnGain).
RecordsPredictionOptions MakeSetting(const PredictCommandOptions& o) {
  RecordsPredictionOptions setting;
  setting.drag = o.drag;
  const std::optional<Pool> pool = PoolOption(o.pool);
  setting.pool = *pool;
  AerobicFitOptions estimate;
  ApplyAerobicFitOptions(o.estimate, o.model == "aerobic-turns", estimate);
  setting.drag_prior_sd = estimate.drag_prior_sd;
  setting.record_sd = estimate.record_sd;
  setting.fit_turn_gain = estimate.fit_turn_gain;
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
  if (!o.distance && o.compare_path.empty()) {
    throw Error(ErrorKind::kUsage, "", 0, "--fit needs --distance or --compare-splits");
  }
  if (o.model != "aerobic" || o.turns.any()) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--model, --turn-gain, --start-time and --start-speed go with --records: a fit "
                "file names its own model");
  }
  if (o.monte_carlo != 0) {
    throw Error(ErrorKind::kUsage, "", 0, "--monte-carlo refits records: it goes with --records");
  }
  if (o.estimate.any()) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--drag-prior-sd, --record-sd and --fit-turn-gain fit records: they go with "
                "--records (a fit file's values are already fitted)");
  }
  if (o.plots_dir && o.compare_path.empty()) throw Error(ErrorKind::kUsage, "", 0, kWithTheFit);
  const RenderOptions render = RenderOptionsFromCli(o.figure, o.plots_dir.has_value());
  const std::optional<Pool> pool = PoolOption(o.pool);
  if (o.distance) RequireInRange(kDistanceRange, *o.distance * pool->unit_m, "--distance");
  const FitModel fit = ReadFitModelWithSupply(o.fit_path);
  if (!o.compare_path.empty()) {
    // Every race of the file with splits (or only the one at --distance),
    // in its own pool, beside the fit's optimal race.
    const RecordSet races = ReadRecords(o.compare_path);
    const std::vector<AerobicSplitComparison> comparisons =
        CompareFitSplits(fit, races, o.compare_path, o.distance, *pool);
    const std::string out =
        o.json
            ? DumpJson(FitSplitComparisonsJson(comparisons, fit, o.fit_path, o.compare_path), 2) +
                  "\n"
            : FormatFitSplitComparisons(comparisons, fit, o.fit_path, o.compare_path);
    const std::vector<SplitComparison> shared(comparisons.begin(), comparisons.end());
    OutputSet outputs;
    if (o.csv_path) outputs.Add(*o.csv_path, SplitComparisonCsv(shared));
    if (o.plots_dir) {
      const std::string label =
          fit.athlete.empty() ? o.fit_path : fit.athlete + " (" + o.fit_path + ")";
      StageFigures(SplitComparisonFigures(shared, label), *o.plots_dir, outputs, render);
    }
    outputs.Commit();
    WriteStdout(out);
    return kExitOk;
  }
  AerobicRacePlan plan;
  try {
    plan = PredictFromFit(fit, *o.distance, *pool);
  } catch (const SlowerThanAnySwimmer& e) {
    throw Error(ErrorKind::kInfeasible, o.fit_path, 0,
                fmt::format("its model cannot swim {} {} in a {} pool: {}",
                            FormatNumber(*o.distance), pool->unit, pool->name, e.what()));
  } catch (const std::invalid_argument& e) {
    throw Error(ErrorKind::kUsage, "", 0, std::string("--distance: ") + e.what());
  }
  const std::string out = o.json ? DumpJson(FitPredictionJson(plan, fit, o.fit_path), 2) + "\n"
                                 : FormatFitPrediction(plan, fit, o.fit_path);
  // Computed in full before anything is written; never over an input.
  OutputSet outputs;
  if (o.csv_path) outputs.Add(*o.csv_path, FitPredictionCsv(plan));
  outputs.Commit();
  WriteStdout(out);
  return kExitOk;
}

int RunPredict(const PredictCommandOptions& o) {
  if (!o.fit_path.empty()) return RunPredictFromFit(o);
  if (o.plots_dir || !o.compare_path.empty()) throw Error(ErrorKind::kUsage, "", 0, kWithTheFit);
  (void)RenderOptionsFromCli(o.figure, false);  // --png-size, --dpi: refused without --plots
  if (o.records_path.empty()) {
    throw Error(ErrorKind::kUsage, "", 0, "give --records FILE.csv or --fit FIT.json");
  }
  if (o.distance)
    throw Error(ErrorKind::kUsage, "", 0, "--distance goes with --fit; use --distances");
  // The library checks the rest (methods, distances, Monte Carlo) and names
  // what is wrong.
  RecordsPredictionOptions setting = MakeSetting(o);
  if (!o.method.empty()) setting.methods.push_back(o.method);
  setting.drag = o.drag;
  setting.distances = o.distances;
  if (setting.pool.unit != "m") {
    throw Error(ErrorKind::kUsage, "", 0,
                "--records predicts races in metres: --pool 50m or 25m (for a race in yards, "
                "fit first and use predict --fit with --pool 25yd)");
  }
  setting.monte_carlo = o.monte_carlo;
  setting.seed = o.seed;
  setting.time_resolution = o.time_resolution;
  const RecordSet records = ReadRecords(o.records_path);
  RequireOneRecordSet(records, "predict");
  RecordsPrediction prediction;
  try {
    prediction = PredictFromRecords(records, setting);
  } catch (const std::invalid_argument& e) {
    throw Error(ErrorKind::kUsage, "", 0, e.what());
  }
  const std::string out = o.json ? DumpJson(RecordsPredictionJson(prediction), 2) + "\n"
                                 : FormatRecordsPrediction(prediction);
  OutputSet outputs;
  if (o.csv_path) outputs.Add(*o.csv_path, RecordsPredictionCsv(prediction));
  outputs.Commit();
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
  sub->add_option("--compare-splits", o->compare_path,
                  "with --fit: a record file of real races with splits (column `splits`), each "
                  "beside the fit's optimal race of its distance in its pool, rescaled to its "
                  "time too (with --distance, only that race)");
  sub->add_option("--pool", o->pool,
                  "the pool of the predicted races: 50m (default), 25m or 25yd; it changes the "
                  "time with turns (--model aerobic-turns or an aerobic-turns fit); with "
                  "--compare-splits, the pool of a race whose file has no pool column");
  sub->add_option("--model", o->model,
                  "the optimal-control model of --method model: aerobic (from rest, default) or "
                  "aerobic-turns (with the turns of each pool)");
  AddTurnsOptions(sub, o->turns);
  sub->add_option("--method", o->method,
                  "model (the aerobic optimal-pacing model), riegel, critical-speed or "
                  "energy-balance; default: all four");
  sub->add_option("--distances", o->distances, "distances to predict (m), default 50 ... 1500")
      ->delimiter(',');
  sub->add_option("--drag", o->drag,
                  "drag coefficient a (1/m) of the model and the energy balance, default 0.32");
  AddAerobicFitOptions(sub, o->estimate);
  sub->add_flag("--json", o->json, "print one JSON document instead of the table");
  sub->add_option("--csv", o->csv_path,
                  "also write the table to this CSV file (the predictions per method and "
                  "distance, or with --fit the splits, or the real splits beside them)");
  sub->add_option("--plots", o->plots_dir,
                  "with --fit and --compare-splits: render each race's real splits against the "
                  "model's into this directory");
  AddFigureOptions(sub, &o->figure);
  sub->add_option("--monte-carlo", o->monte_carlo,
                  "with --records: refit N times to the record times moved by timing noise, "
                  "for a 95 % band");
  sub->add_option("--seed", o->seed, "Monte Carlo seed (default 2006271)");
  sub->add_option("--time-resolution", o->time_resolution,
                  "Monte Carlo: each record time uniform within +- this (s), default 0.005");
  return Command{sub, [o] { return RunPredict(*o); }};
}

}  // namespace swimfit::cli
