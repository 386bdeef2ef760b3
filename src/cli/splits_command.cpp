// `swimfit splits`: a goal-time split sheet, the target cut into the times
// to swim at every length and every 50: a pace profile (even, negative,
// positive) or, with a fit file, the swimmer's own optimal race scaled to
// the target.
#include <fmt/format.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "commands.hpp"
#include "model_source.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/json.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/fit_json.hpp"
#include "swimfit/planning/aerobic_plan.hpp"
#include "swimfit/planning/split_sheet.hpp"

namespace swimfit::cli {
namespace {

struct SplitsCommandOptions {
  std::optional<double> distance;  // in the pool's unit
  std::string pool = "50m";
  std::string target;
  std::string strategy = "even";
  std::optional<double> percent;  // negative, positive: default kDefaultPercent
  std::string fit_path;
  bool json = false;
  std::optional<std::string> csv_path;
};

// A back half 2 % faster or slower: about a second in a 200 m at 2:00.
constexpr double kDefaultPercent = 2.0;

int RunSplits(const SplitsCommandOptions& o) {
  if (!o.distance) throw Error(ErrorKind::kUsage, "", 0, "give --distance (in the pool's unit)");
  if (o.target.empty()) throw Error(ErrorKind::kUsage, "", 0, "give --target (e.g. 2:10.00)");
  const std::optional<Pool> pool = PoolOption(o.pool);
  RequireInRange(kDistanceRange, *o.distance * pool->unit_m, "--distance (in metres)");
  const double target = ParseTimeOption(o.target, "--target");
  RequireInRange(kRaceTimeRange, target, "--target");
  const auto strategy = ParseSplitStrategy(o.strategy);
  if (!strategy) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--strategy must be optimal, even, negative or positive, not '" +
                    ToPrintableLine(o.strategy) + "'");
  }
  if (o.percent && *strategy != SplitStrategy::kNegative && *strategy != SplitStrategy::kPositive) {
    throw Error(ErrorKind::kUsage, "", 0, "--percent goes with --strategy negative or positive");
  }
  if (o.percent) RequireInRange(kSplitPercentRange, *o.percent, "--percent");
  if (*strategy == SplitStrategy::kOptimal && o.fit_path.empty()) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--strategy optimal needs --fit FIT.json (the swimmer's fitted model, from "
                "`swimfit fit --json`)");
  }
  if (*strategy != SplitStrategy::kOptimal && !o.fit_path.empty()) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--fit gives the swimmer's own shape: it goes with --strategy optimal");
  }

  SplitSheet sheet;
  std::string header;
  try {
    if (*strategy == SplitStrategy::kOptimal) {
      const FitModel fit = ReadFitModelWithSupply(o.fit_path);
      const AerobicParameters p{fit.model.a, fit.model.b, fit.model.E0, fit.sigma};
      const AerobicRacePlan plan = PlanAerobicRace(p, *o.distance, *pool, fit.turn_gain, fit.start);
      RequireSwimmableTarget(target, *o.distance, *pool);
      sheet = OptimalSplitSheet(plan, target);
      header = fmt::format("Fit: {} (b = {:.4f} N/kg, E0 = {:.2f} J/kg, sigma = {:.4f} W/kg)\n",
                           ToPrintableLine(o.fit_path), p.b, p.E0, p.sigma);
    } else {
      sheet = PaceProfileSplitSheet(*o.distance, *pool, target, *strategy,
                                    o.percent.value_or(kDefaultPercent));
    }
  } catch (const SlowerThanAnySwimmer& e) {
    throw Error(ErrorKind::kInfeasible, o.fit_path, 0,
                fmt::format("its model cannot swim {} {} in a {} pool: {}",
                            FormatNumber(*o.distance), pool->unit, pool->name, e.what()));
  } catch (const std::invalid_argument& e) {
    throw Error(ErrorKind::kUsage, "", 0, e.what());
  }

  // Everything is computed before anything is written: no partial output.
  OutputSet outputs;
  if (o.csv_path) outputs.Add(*o.csv_path, SplitSheetCsv(sheet));
  outputs.Commit();
  if (o.json) {
    nlohmann::json doc = SplitSheetJson(sheet);
    doc["fit_file"] = o.fit_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.fit_path);
    WriteStdout(DumpJson(doc, 2) + "\n");
  } else {
    WriteStdout(header + FormatSplitSheet(sheet));
  }
  return kExitOk;
}

}  // namespace

Command AddSplitsCommand(CLI::App& app) {
  auto o = std::make_shared<SplitsCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "splits", "a goal-time split sheet: the target time at every length and every 50");
  cmd->add_option("--distance", o->distance,
                  "race distance in the pool's unit (m, or yd for --pool 25yd)");
  cmd->add_option("--pool", o->pool, "pool length: 25m, 50m (default) or 25yd");
  cmd->add_option("--target", o->target, "the goal time: 58.20, 2:10.00 or 16:30.00");
  cmd->add_option("--strategy", o->strategy,
                  "even (default), negative or positive (a pace profile), or optimal (with --fit)");
  cmd->add_option("--percent", o->percent,
                  "negative/positive: how much faster/slower the back half is, in % (2)");
  cmd->add_option("--fit", o->fit_path,
                  "a fit file (`swimfit fit --json`): --strategy optimal scales its optimal race");
  cmd->add_flag("--json", o->json, "print one JSON document instead of the tables");
  cmd->add_option("--csv", o->csv_path, "also write the sheet to this CSV file");
  return {cmd, [o] { return RunSplits(*o); }};
}

}  // namespace swimfit::cli
