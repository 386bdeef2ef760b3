// `swimfit plot SPEC.toml --out DIR`: every figure of a fit (the paper's
// Figures 1-3, the fit, a race plan and a pacing comparison), rendered by
// gnuplot as SVG and PNG with the data beside them as CSV.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "model_source.hpp"
#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/planning/plan.hpp"
#include "swimfit/plotting/figures.hpp"
#include "swimfit/plotting/gnuplot.hpp"

namespace swimfit::cli {
namespace {

struct PlotOptions {
  std::string spec_path;
  std::string records_path;
  std::string out_dir;
  // Absent: the swimmer's own race (FigureOptionsFor).
  std::optional<double> distance;
  std::optional<std::string> pool;
  std::optional<double> profile_tf;
  bool all_candidates = false;
};

// Checks the options before the fit; applies them over the fit's own.
void CheckPlotOptions(const PlotOptions& o) {
  if (o.spec_path.empty() == o.records_path.empty()) {
    throw Error(ErrorKind::kUsage, "", 0, "give a spec (fits/*.toml) or --records FILE.csv");
  }
  if (o.pool) PoolOption(*o.pool);
  if (o.distance && (!(*o.distance > 0.0) || !std::isfinite(*o.distance))) {
    throw Error(ErrorKind::kUsage, "", 0,
                fmt::format("--distance {} is not a positive race distance", *o.distance));
  }
  if (o.profile_tf && (!(*o.profile_tf > 0.0) || !std::isfinite(*o.profile_tf))) {
    throw Error(ErrorKind::kUsage, "", 0,
                fmt::format("--tf {} is not a positive race time", *o.profile_tf));
  }
}

FigureOptions ToFigureOptions(const PlotOptions& o, const FitResult& fit) {
  FigureOptions f = FigureOptionsFor(fit);
  if (o.pool) f.pool = PoolOption(*o.pool);
  if (o.distance) f.race_distance_m = *o.distance * f.pool.unit_m;  // in the pool's unit
  if (o.profile_tf) f.profile_tf = *o.profile_tf;
  f.switch_all_candidates = o.all_candidates;
  return f;
}

void PrintWritten(const std::vector<Figure>& figures, const std::string& dir) {
  for (const auto& f : figures) {
    WriteStdout(fmt::format("{}/{}.{{csv,gp,svg,png}}  {}\n", dir, f.name, f.description));
  }
}

int RunPlot(const PlotOptions& o) {
  CheckPlotOptions(o);  // bad options fail before the fit
  const FitSpec spec = o.spec_path.empty() ? DefaultSpec(o.records_path) : ReadSpec(o.spec_path);
  const FitResult result = Calibrate(spec, ReadRecords(spec.records_path));
  const std::vector<Figure> figures = FitFigures(result, ToFigureOptions(o, result));
  OutputSet outputs;
  StageFigures(figures, o.out_dir, outputs);
  outputs.Commit();
  PrintWritten(figures, o.out_dir);
  return kExitOk;
}

}  // namespace

void StageFitPlots(const FitResult& result, const std::string& dir, OutputSet& outputs) {
  StageFigures(FitFigures(result, FigureOptionsFor(result)), dir, outputs);
}

void StagePlanPlots(const ModelParameters& model, const std::string& label, double distance_m,
                    const Pool& pool, const std::string& dir, OutputSet& outputs) {
  FigureOptions options;
  options.race_distance_m = distance_m;
  options.pool = pool;
  StageFigures(RaceFigures(model, label, options), dir, outputs);
}

Command AddPlotCommand(CLI::App& app) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plot", "fit a spec and render its figures (SVG, PNG, and the data as CSV) with gnuplot");
  cmd->add_option("spec", o->spec_path, "fit spec (fits/*.toml)");
  cmd->add_option("--records", o->records_path,
                  "record file (CSV) to fit with default settings, instead of a spec");
  cmd->add_option("--out", o->out_dir, "directory for the figures (created if missing)")
      ->required();
  cmd->add_option("--distance", o->distance,
                  "race of the plan and pacing figures, in the pool's unit (default: the record "
                  "swum in --tf's time, or the shortest stage-2 record)");
  cmd->add_option("--pool", o->pool,
                  "pool of the plan figure: 25m, 50m or 25yd (default: that record's, else 50m)");
  cmd->add_option("--tf", o->profile_tf,
                  "race time of Figures 2 and 3 (s; default: the spec's first plan time, else "
                  "the shortest stage-2 record's time)");
  cmd->add_flag("--all-candidates", o->all_candidates,
                "Figure 1: solve every candidate structure at each tf (slower)");
  return {cmd, [o] { return RunPlot(*o); }};
}

}  // namespace swimfit::cli
