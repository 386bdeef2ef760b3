// The uncertainty options shared by `swimfit fit` and `swimfit batch`:
// Monte Carlo resampling of the inputs and the sweep of the drag coefficient.
#ifndef SWIMFIT_CLI_UNCERTAINTY_OPTIONS_HPP_
#define SWIMFIT_CLI_UNCERTAINTY_OPTIONS_HPP_

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>

#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/uncertainty/monte_carlo.hpp"

namespace swimfit::cli {

struct UncertaintyCliOptions {
  long long monte_carlo = 0;  // samples; 0 = off (signed: "-1" is an error)
  std::uint64_t seed = kDefaultMonteCarloSeed;
  std::optional<double> time_sigma;  // Gaussian; otherwise uniform +-time_resolution
  double time_resolution = 0.005;
  double drag_rel_sigma = 0.0;
  std::string sweep_drag;  // FROM:TO:STEP, `fit` only
};

// Registers --monte-carlo, --seed, --time-sigma, --time-resolution,
// --drag-rel-sigma, and with `sweep` also --sweep-drag.
void AddUncertaintyOptions(CLI::App* cmd, UncertaintyCliOptions* o, bool sweep);

// The Monte Carlo options asked for, if any; Error(kUsage) when they
// are inconsistent (e.g. --seed without --monte-carlo, a negative sigma).
std::optional<MonteCarloOptions> MonteCarloFromCli(const UncertaintyCliOptions& o);

// For `fit`: runs what was asked and appends it to the report text and to the
// JSON document ("monte_carlo", "drag_sweep" keys); the tables as CSV into
// `monte_carlo_csv` and `sweep_csv` when they are given. No-op when nothing
// was asked.
void AppendUncertainty(const UncertaintyCliOptions& o, const FitSpec& spec,
                       const RecordSet& records, std::string* report, std::string* json,
                       std::string* monte_carlo_csv = nullptr, std::string* sweep_csv = nullptr);

}  // namespace swimfit::cli

#endif  // SWIMFIT_CLI_UNCERTAINTY_OPTIONS_HPP_
