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
#include "figure_options.hpp"
#include "model_source.hpp"
#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/io/fit_json.hpp"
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
  std::string fit_path;
  std::string out_dir;
  // Absent: the swimmer's own race (FigureOptionsFor).
  std::optional<double> distance;
  std::optional<std::string> pool;
  std::optional<double> profile_tf;
  bool all_candidates = false;
  FigureCliOptions figure;
};

// Checks the options before the fit; applies them over the fit's own.
void CheckPlotOptions(const PlotOptions& o) {
  if (!o.spec_path.empty() + !o.records_path.empty() + !o.fit_path.empty() != 1) {
    throw Error(ErrorKind::kUsage, "", 0,
                "give one of a spec (fits/*.toml), --records FILE.csv or --fit FIT.json");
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

// The fit a fit JSON describes, fitted again from its spec (or its record
// file and residual): the figures need the whole fit, the JSON holds its
// numbers. A refit that does not give the JSON's b and E0 means its inputs
// changed since, and is refused.
FitResult RefitFromJson(const std::string& fit_path) {
  const FitSource source = ReadFitSource(fit_path);
  if (source.fit.aerobic) {
    throw Error(ErrorKind::kSpec, fit_path, 0,
                "plot draws the figures of the paper's model; this is a fit of the aerobic model");
  }
  FitSpec spec =
      source.spec_path.empty() ? DefaultSpec(source.records_path) : ReadSpec(source.spec_path);
  if (source.spec_path.empty() && !source.residual.empty()) {
    if (const auto kind = ParseResidualKind(source.residual)) spec.residual = *kind;
  }
  FitResult fit = Calibrate(spec, ReadRecords(spec.records_path));
  const auto same = [](double x, double y) { return std::abs(x - y) <= 1e-9 * std::abs(y); };
  if (!same(fit.model.b, source.fit.model.b) || !same(fit.model.E0, source.fit.model.E0) ||
      !same(fit.model.a, source.fit.model.a)) {
    throw Error(ErrorKind::kSpec, fit_path, 0,
                fmt::format("fitting {} again gives b = {:.6f} N/kg and E0 = {:.4f} J/kg, not the "
                            "file's {:.6f} and {:.4f}: its inputs changed since; run swimfit fit "
                            "again",
                            spec.records_path, fit.model.b, fit.model.E0, source.fit.model.b,
                            source.fit.model.E0));
  }
  return fit;
}

int RunPlot(const PlotOptions& o) {
  CheckPlotOptions(o);  // bad options fail before the fit
  const RenderOptions render = RenderOptionsFromCli(o.figure, true);
  const FitResult result = [&] {
    if (!o.fit_path.empty()) return RefitFromJson(o.fit_path);
    const FitSpec spec = o.spec_path.empty() ? DefaultSpec(o.records_path) : ReadSpec(o.spec_path);
    return Calibrate(spec, ReadRecords(spec.records_path));
  }();
  const std::vector<Figure> figures = FitFigures(result, ToFigureOptions(o, result));
  OutputSet outputs;
  StageFigures(figures, o.out_dir, outputs, render);
  outputs.Commit();
  PrintWritten(figures, o.out_dir);
  return kExitOk;
}

}  // namespace

void StageFitPlots(const FitResult& result, const std::string& dir, OutputSet& outputs,
                   const RenderOptions& render) {
  StageFigures(FitFigures(result, FigureOptionsFor(result)), dir, outputs, render);
}

Command AddPlotCommand(CLI::App& app) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plot", "fit a spec and render its figures (SVG, PNG, and the data as CSV) with gnuplot");
  cmd->add_option("spec", o->spec_path, "fit spec (fits/*.toml)");
  cmd->add_option("--records", o->records_path,
                  "record file (CSV) to fit with default settings, instead of a spec");
  cmd->add_option("--fit", o->fit_path,
                  "a fit file (`swimfit fit --json`): fitted again from its spec or records, "
                  "which must give the same b and E0");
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
  AddFigureOptions(cmd, &o->figure);
  return {cmd, [o] { return RunPlot(*o); }};
}

}  // namespace swimfit::cli
