// Monte Carlo uncertainty of a calibration: how far b, Ve, E0 and the
// predicted times move when the inputs move within what is known of them.
//
// Each sample perturbs
//  * every record time: uniformly within +-time_half_width (timing
//    resolution: a time printed to 0.01 s is known to +-0.005 s), or, with
//    time_sigma > 0, by a Gaussian of that standard deviation;
//  * the drag coefficient: a*(1 + drag_rel_sigma*z), z standard normal
//    (0.32 /m comes from one active-drag data set, the paper's ref. [12],
//    so the drag is the least certain input); a draw with a <= 0 is
//    drawn again;
// and reruns the whole two-stage calibration (Calibrate) on the perturbed
// inputs with the spec's candidates and residual.
//
// Reproducible: all perturbations are drawn first, in sample order, from one
// std::mt19937_64 seeded with `seed` (default kDefaultMonteCarloSeed), using
// platform-independent variates (uncertainty/random.hpp); the fits then run in
// parallel and are summarised in sample order. Same seed and inputs give the
// same numbers on any thread count and any standard library.
#ifndef SWIMFIT_UNCERTAINTY_MONTE_CARLO_HPP_
#define SWIMFIT_UNCERTAINTY_MONTE_CARLO_HPP_

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "swimfit/calibration/calibrate.hpp"

namespace swimfit {

// The publication year and issue of the paper: 2006, 27(1).
constexpr std::uint64_t kDefaultMonteCarloSeed = 2006271;

struct MonteCarloOptions {
  int samples = 1000;
  std::uint64_t seed = kDefaultMonteCarloSeed;
  double time_half_width = 0.005;  // s, uniform +-; used when time_sigma == 0
  double time_sigma = 0.0;         // s, Gaussian when > 0
  double drag_rel_sigma = 0.0;     // relative standard deviation of a
  int threads = 1;                 // 0: all cores
  // Called after each sample with the samples done so far and the total,
  // from the worker threads but never two calls at once (for a progress
  // bar; nothing by default).
  std::function<void(std::size_t done, std::size_t total)> progress;
};

// Summary of one quantity over the samples that fitted.
struct Distribution {
  std::size_t n = 0;
  double mean = 0.0;
  double std = 0.0;   // sample standard deviation (n - 1)
  double p2_5 = 0.0;  // percentiles, linear interpolation between order statistics
  double p50 = 0.0;
  double p97_5 = 0.0;
};

// Percentiles (q in [0, 1]) and moments of `values` (reordered).
Distribution Summarize(std::vector<double> values);

struct MonteCarloResult {
  MonteCarloOptions options;
  std::size_t samples = 0;    // drawn
  std::size_t failed = 0;     // whose calibration threw (e.g. empty E0 interval)
  std::string first_failure;  // the reason of the first failed sample
  Distribution a, b, Ve, r, E0;
  std::vector<double> distances;                             // each record's distance (m)
  std::vector<Distribution> predicted_time;                  // T*(d) per record (s)
  std::vector<std::pair<std::string, std::size_t>> winners;  // structure -> samples
};

// Runs the samples. Throws std::invalid_argument for bad options (samples < 1,
// negative widths). Failed samples are counted, not thrown.
MonteCarloResult RunMonteCarlo(const FitSpec& spec, const RecordSet& records,
                               const MonteCarloOptions& options, const SolverOptions& solver = {});

// "time: uniform +-0.005 s, drag: a*(1 + 0.1 z); 1000 samples, seed 2006271".
std::string DescribeMonteCarlo(const MonteCarloOptions& options);

// Text for the fit report and a JSON object (as text) for the fit JSON and the
// batch's JSON lines.
std::string FormatMonteCarloReport(const MonteCarloResult& result);
std::string MonteCarloJson(const MonteCarloResult& result);
// The report's table for a spreadsheet: quantity,unit,p2_5,p50,p97_5,std,n,
// a row per quantity (a only when the drag was drawn too), then T* of each
// record (quantity T_<d>m, unit s).
std::string MonteCarloCsv(const MonteCarloResult& result);

}  // namespace swimfit

#endif  // SWIMFIT_UNCERTAINTY_MONTE_CARLO_HPP_
