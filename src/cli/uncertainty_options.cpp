#include "uncertainty_options.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "swimfit/core/error.hpp"
#include "swimfit/core/json.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/uncertainty/drag_sweep.hpp"

namespace swimfit::cli {

void AddUncertaintyOptions(CLI::App* cmd, UncertaintyCliOptions* o, bool sweep) {
  cmd->add_option("--monte-carlo", o->monte_carlo,
                  "Monte Carlo: refit N resampled inputs and report 2.5/50/97.5 % and std of b, "
                  "Ve, E0 and the predicted times");
  cmd->add_option("--seed", o->seed,
                  fmt::format("Monte Carlo seed of std::mt19937_64 (default {}; same seed, same "
                              "numbers)",
                              kDefaultMonteCarloSeed));
  cmd->add_option("--time-sigma", o->time_sigma,
                  "Monte Carlo: Gaussian time noise of this sigma (s) instead of uniform");
  cmd->add_option("--time-resolution", o->time_resolution,
                  "Monte Carlo: uniform time noise +-this (s), default 0.005 (times to 0.01 s)");
  cmd->add_option("--drag-rel-sigma", o->drag_rel_sigma,
                  "Monte Carlo: relative sigma of the drag a (e.g. 0.2), default 0 (a fixed)");
  if (sweep) {
    cmd->add_option("--sweep-drag", o->sweep_drag,
                    "refit at every a in FROM:TO:STEP (e.g. 0.25:0.50:0.01) and tabulate b and "
                    "E0*");
  }
}

std::optional<MonteCarloOptions> MonteCarloFromCli(const UncertaintyCliOptions& o) {
  const auto usage = [](const std::string& reason) {
    return Error(ErrorKind::kUsage, "", 0, reason);
  };
  if (o.monte_carlo < 0 || o.monte_carlo > static_cast<long long>(kMaxMonteCarloDraws)) {
    throw usage(fmt::format("--monte-carlo must be a number of samples between 1 and {}",
                            kMaxMonteCarloDraws));
  }
  if (o.monte_carlo == 0) {
    if (o.time_sigma || o.drag_rel_sigma != 0.0 || o.time_resolution != 0.005 ||
        o.seed != kDefaultMonteCarloSeed) {
      throw usage(
          "--seed, --time-sigma, --time-resolution and --drag-rel-sigma need "
          "--monte-carlo N");
    }
    return std::nullopt;
  }
  if (o.time_sigma && !(*o.time_sigma > 0.0 && std::isfinite(*o.time_sigma))) {
    throw usage(fmt::format("--time-sigma {} is not a positive time (s)", *o.time_sigma));
  }
  if (!(o.time_resolution >= 0.0 && std::isfinite(o.time_resolution))) {
    throw usage(
        fmt::format("--time-resolution {} is not a non-negative time (s)", o.time_resolution));
  }
  if (!(o.drag_rel_sigma >= 0.0 && o.drag_rel_sigma < 1.0)) {
    throw usage(fmt::format("--drag-rel-sigma {} must be in [0, 1)", o.drag_rel_sigma));
  }
  MonteCarloOptions mc;
  mc.samples = static_cast<int>(o.monte_carlo);  // checked against kMaxMonteCarloDraws
  mc.seed = o.seed;
  mc.time_half_width = o.time_resolution;
  mc.time_sigma = o.time_sigma.value_or(0.0);
  mc.drag_rel_sigma = o.drag_rel_sigma;
  mc.threads = 0;
  // On a terminal, a progress line on stderr (a thousand refits over all ten
  // candidates take a minute); redirected, nothing.
  if (isatty(STDERR_FILENO)) {
    mc.progress = [](std::size_t done, std::size_t total) {
      if (done == total || done % std::max<std::size_t>(1, total / 100) == 0) {
        std::fprintf(stderr, "\rMonte Carlo: %zu of %zu refits%s", done, total,
                     done == total ? "\n" : "");
        std::fflush(stderr);
      }
    };
  }
  return mc;
}

void AppendUncertainty(const UncertaintyCliOptions& o, const FitSpec& spec,
                       const RecordSet& records, std::string* report, std::string* json,
                       std::string* monte_carlo_csv, std::string* sweep_csv) {
  const std::optional<MonteCarloOptions> mc = MonteCarloFromCli(o);
  std::vector<double> drags;
  if (!o.sweep_drag.empty()) {
    try {
      drags = ParseDragGrid(o.sweep_drag);
    } catch (const std::invalid_argument& e) {
      throw Error(ErrorKind::kUsage, "", 0, std::string("--sweep-drag: ") + e.what());
    }
  }
  if (!mc && drags.empty()) return;
  nlohmann::json doc = nlohmann::json::parse(*json);
  if (mc) {
    const MonteCarloResult result = RunMonteCarlo(spec, records, *mc);
    *report += FormatMonteCarloReport(result);
    doc["monte_carlo"] = nlohmann::json::parse(MonteCarloJson(result));
    if (monte_carlo_csv) *monte_carlo_csv = MonteCarloCsv(result);
  }
  if (!drags.empty()) {
    const std::vector<DragSweepPoint> points = SweepDrag(spec, records, drags, {}, 0);
    *report += FormatDragSweepReport(points);
    doc["drag_sweep"] = nlohmann::json::parse(DragSweepJson(points));
    if (sweep_csv) *sweep_csv = DragSweepCsv(points);
  }
  *json = DumpJson(doc, 2);
}

}  // namespace swimfit::cli
