// The global search of stage 2: E0 is one number on a bounded interval, so
// its cost can be bracketed everywhere, not only near where a local solver
// starts.
//
// The premise: every stage-2 residual is monotone in E0. D*(tf; E0) does not
// decrease as the store grows (a larger store admits every control of a
// smaller one; for {1,uc,0} dD*/dE0 = 1/(3 a Vc^2) > 0), so the relative and
// absolute residuals rise and the time residual T*(d; E0) - t falls. On a
// cell [E_lo, E_hi] a monotone residual takes every value between its end
// values and no other, so
//
//   cost(E0) >= 1/2 sum_i min over the cell of r_i^2
//             = 1/2 sum_i (0 if r_i changes sign on the cell,
//                          else min(r_i(E_lo)^2, r_i(E_hi)^2)),
//
// a lower bound that needs nothing but the end values. Branch and bound on
// that bound proves where the global minimum can be and where it cannot, to
// the bound's gap on the smallest cells. The premise is checked at every
// sample: a residual that turns back between samples voids the certificate,
// and the scan says so.
#ifndef SWIMFIT_CALIBRATION_ENERGY_SCAN_HPP_
#define SWIMFIT_CALIBRATION_ENERGY_SCAN_HPP_

#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

namespace swimfit {

// How finely the scan looks.
struct EnergyScanOptions {
  std::size_t cells = 16;    // the first, even partition of the interval
  double bracket = 1.0 / 8;  // the bracket's widest, as a fraction of the interval
  double min_width = 1e-6;   // a cell narrower than this fraction of the interval is not split
};

// One evaluated point of the cost.
struct EnergySample {
  double E0 = 0.0;
  double cost = 0.0;              // 1/2 sum of squared residuals; +inf where a residual is
  std::vector<double> residuals;  // (the time residual where the record is out of reach)
  bool defined = true;            // false where a residual could not be evaluated
};

struct EnergyScan {
  // Every sample, in ascending E0.
  std::vector<EnergySample> samples;
  // The lowest cost known (the given one or a sample's), and where.
  double best_E0 = 0.0;
  double best_cost = 0.0;
  // The certificate: the global minimum lies in [bracket.first,
  // bracket.second], which holds best_E0. Outside it the bound exceeds
  // best_cost everywhere but on cells that could not be split further;
  // `gap` is how far below best_cost their bound reaches (0 when there are
  // none; +inf when the premise failed or a residual was undefined).
  std::pair<double, double> bracket{0.0, 0.0};
  double gap = 0.0;
  bool monotone = true;  // the premise held at every sample
};

// The residuals at E0, into `residuals` (resized by the callee). May throw:
// the sample is then undefined.
using EnergyResiduals = std::function<void(double E0, std::vector<double>& residuals)>;

// Branch and bound over [interval.first, interval.second]: cells are split
// until every cell that may hold a cost below the best lies in one run of
// adjacent cells around the best point, no wider than options.bracket.
// `known` is a point already reached (a local fit's E0 and cost), which lets
// cells be excluded from the start; a cost of +inf if none.
EnergyScan ScanEnergyCost(const EnergyResiduals& residuals, std::pair<double, double> interval,
                          std::pair<double, double> known, const EnergyScanOptions& options = {});

// The local minima of the sampled cost: each sample lower than both
// neighbours (an end sample lower than its one neighbour), in ascending E0.
// Where the true cost has a local minimum that the samples resolve, one of
// these lies next to it.
std::vector<std::size_t> SampledLocalMinima(const EnergyScan& scan);

}  // namespace swimfit

#endif  // SWIMFIT_CALIBRATION_ENERGY_SCAN_HPP_
