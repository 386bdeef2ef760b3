#include "swimfit/calibration/energy_scan.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

namespace swimfit {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A scan that has not settled after this many samples stops, and its gap
// says how far it got.
constexpr std::size_t kMaxSamples = 4096;

double CostOf(const std::vector<double>& r) {
  double cost = 0.0;
  for (double x : r) cost += 0.5 * x * x;
  return std::isnan(cost) ? kInf : cost;
}

// The lower bound of the cost on the cell between two samples, monotone
// residuals taken for granted (see the header); 0 where an end is undefined.
double LowerBound(const EnergySample& left, const EnergySample& right) {
  if (!left.defined || !right.defined) return 0.0;
  double bound = 0.0;
  for (std::size_t i = 0; i < left.residuals.size(); ++i) {
    const double l = left.residuals[i], r = right.residuals[i];
    if (std::isnan(l) || std::isnan(r)) return 0.0;
    if ((l <= 0.0 && r >= 0.0) || (l >= 0.0 && r <= 0.0)) continue;  // a zero inside
    bound += 0.5 * std::min(l * l, r * r);
  }
  return bound;
}

// Whether residual i, in ascending E0, never turns back (beyond rounding).
bool Monotone(const std::vector<EnergySample>& sorted, std::size_t i) {
  int direction = 0;
  for (std::size_t k = 1; k < sorted.size(); ++k) {
    const double a = sorted[k - 1].residuals[i], b = sorted[k].residuals[i];
    if (!std::isfinite(a) || !std::isfinite(b)) {
      // An unreachable record: T* = +inf below some E0 and finite above, so
      // the time residual falls from +inf; anything else is a turn.
      if (a == kInf && b <= kInf) {
        if (direction > 0) return false;
        direction = -1;
        continue;
      }
      if (a == b) continue;
      return false;
    }
    const double step = b - a;
    if (std::abs(step) <= 1e-12 * (1.0 + std::abs(a) + std::abs(b))) continue;
    const int d = step > 0.0 ? 1 : -1;
    if (direction != 0 && d != direction) return false;
    direction = d;
  }
  return true;
}

struct Cell {
  std::size_t left, right;  // sample indices
  double bound;
};

}  // namespace

EnergyScan ScanEnergyCost(const EnergyResiduals& residuals, std::pair<double, double> interval,
                          std::pair<double, double> known, const EnergyScanOptions& options) {
  const auto [lo, hi] = interval;
  std::vector<EnergySample> samples;
  EnergyScan scan;
  scan.best_E0 = known.first;
  scan.best_cost = known.second;
  auto sample = [&](double E0) {
    EnergySample s;
    s.E0 = E0;
    try {
      residuals(E0, s.residuals);
      s.cost = CostOf(s.residuals);
    } catch (const std::exception&) {
      s.defined = false;
      s.cost = kInf;
    }
    if (s.cost < scan.best_cost) {
      scan.best_cost = s.cost;
      scan.best_E0 = E0;
    }
    samples.push_back(std::move(s));
    return samples.size() - 1;
  };
  const std::size_t n = std::max<std::size_t>(options.cells, 1);
  for (std::size_t k = 0; k <= n; ++k) {
    sample(k == n ? hi : lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(n));
  }
  std::vector<Cell> cells;  // in ascending E0, adjacent
  for (std::size_t k = 0; k < n; ++k) {
    cells.push_back({k, k + 1, LowerBound(samples[k], samples[k + 1])});
  }
  const double min_width = options.min_width * (hi - lo);
  const double widest_bracket = options.bracket * (hi - lo);
  const auto width = [&](const Cell& c) { return samples[c.right].E0 - samples[c.left].E0; };
  // A cell whose bound is not below the best cannot hold a lower cost.
  const auto live = [&](const Cell& c) { return !(c.bound >= scan.best_cost); };
  std::size_t run_begin = 0, run_end = 0;  // the bracket's cells, [begin, end) in `cells`
  for (;;) {
    // The run of adjacent live cells around the best point.
    run_begin = run_end = 0;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const Cell& c = cells[i];
      if (!live(c) || samples[c.left].E0 > scan.best_E0 || scan.best_E0 > samples[c.right].E0) {
        continue;
      }
      run_begin = i;
      while (run_begin > 0 && live(cells[run_begin - 1])) --run_begin;
      run_end = i + 1;
      while (run_end < cells.size() && live(cells[run_end])) ++run_end;
      break;
    }
    const double run_width = run_end > run_begin ? samples[cells[run_end - 1].right].E0 -
                                                       samples[cells[run_begin].left].E0
                                                 : 0.0;
    const bool split_run = run_width > widest_bracket;
    std::vector<Cell> next;
    bool split = false;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const Cell& c = cells[i];
      const bool in_run = run_begin <= i && i < run_end;
      if (!live(c) || (in_run && !split_run) || width(c) <= min_width ||
          samples.size() >= kMaxSamples) {
        next.push_back(c);
        continue;
      }
      const std::size_t mid = sample(0.5 * (samples[c.left].E0 + samples[c.right].E0));
      next.push_back({c.left, mid, LowerBound(samples[c.left], samples[mid])});
      next.push_back({mid, c.right, LowerBound(samples[mid], samples[c.right])});
      split = true;
    }
    cells = std::move(next);
    if (!split) break;
  }
  scan.bracket = run_end > run_begin ? std::make_pair(samples[cells[run_begin].left].E0,
                                                      samples[cells[run_end - 1].right].E0)
                                     : std::make_pair(scan.best_E0, scan.best_E0);
  double lowest_foreign = kInf;  // the lowest bound of a live cell outside the bracket
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (live(cells[i]) && (i < run_begin || i >= run_end)) {
      lowest_foreign = std::min(lowest_foreign, cells[i].bound);
    }
  }
  std::sort(samples.begin(), samples.end(),
            [](const EnergySample& x, const EnergySample& y) { return x.E0 < y.E0; });
  const bool defined =
      std::all_of(samples.begin(), samples.end(), [](const EnergySample& s) { return s.defined; });
  for (std::size_t i = 0; defined && i < samples.front().residuals.size(); ++i) {
    scan.monotone = scan.monotone && Monotone(samples, i);
  }
  if (!defined || !scan.monotone || !std::isfinite(scan.best_cost)) {
    scan.gap = kInf;
  } else {
    scan.gap = std::isfinite(lowest_foreign) ? std::max(0.0, scan.best_cost - lowest_foreign) : 0.0;
  }
  scan.samples = std::move(samples);
  return scan;
}

std::vector<std::size_t> SampledLocalMinima(const EnergyScan& scan) {
  std::vector<std::size_t> out;
  const auto& s = scan.samples;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!std::isfinite(s[k].cost)) continue;
    const bool below_left = k == 0 || s[k].cost < s[k - 1].cost;
    const bool below_right = k + 1 == s.size() || s[k].cost <= s[k + 1].cost;
    if (below_left && below_right) out.push_back(k);
  }
  return out;
}

}  // namespace swimfit
