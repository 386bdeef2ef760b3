#include "swimfit/calibration/cruise_glide_fit.hpp"

#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>

#include <algorithm>
#include <boost/container/small_vector.hpp>
#include <cmath>
#include <exception>
#include <limits>

#include "swimfit/calibration/residuals.hpp"
#include "swimfit/control/optimal.hpp"

namespace swimfit {
namespace {

// Far outside any residual's range: TinySolver rejects a trial step whose
// residuals come back as this (it reads them whatever the functor returns).
constexpr double kRejected = 1e100;

// TinySolver stops when a step is below this, relative to E0 or b: the fits
// converge to about 1e-13, well inside the 1e-10 promised.
constexpr double kStepTolerance = 1e-13;

// Newton steps after Levenberg-Marquardt (FitSprintTiny, FitCruiseGlideEnergy).
constexpr int kPolishSteps = 8;
// Levenberg-Marquardt of stage 2 stops at this relative step: from there
// one exact Newton step (quadratic) usually reaches rounding, where
// Gauss-Newton's (linear, at the rate of the residuals' size) takes two.
constexpr double kLocalTolerance = 1e-7;

template <typename Function>
ceres::TinySolver<Function> Solver() {
  ceres::TinySolver<Function> solver;
  solver.options.max_num_iterations = 100;
  solver.options.parameter_tolerance = kStepTolerance;
  // Only the step ends a solve: a cost or gradient threshold would stop a
  // fit that matches its records (cost -> 0) short of 1e-10 in E0.
  solver.options.gradient_tolerance = 0.0;
  solver.options.function_tolerance = 0.0;
  solver.options.cost_threshold = 0.0;
  return solver;
}

// With every tolerance but the step's at 0, a small step is the only way a
// solve ends well: TinySolver's other ends are a failed first evaluation
// (its gradient norm then stays at -1) and the iteration limit. A small
// step can also follow a run of rejected steps away from the minimum, which
// the Gauss-Newton step left at the end point catches.
bool Converged(int status) {
  using S = ceres::TinySolver<ceres::TinySolverAutoDiffFunction<SprintResidual, 1, 1>>;
  return status == S::RELATIVE_STEP_SIZE_TOO_SMALL;
}

// Newton steps on the gradient of one parameter x of 1/2 sum r_i(x)^2, from
// where a trust-region solve stopped. Ceres and TinySolver accept a step by
// the fall of the cost, which rounding hides once the step is below about
// sqrt(eps*cost/curvature): 3.5e-8 J/kg on the paper's records, 2e-10 of
// E0. The gradient sum r_i*r_i' keeps its digits there. `at(x, gradient,
// curvature)` sets sum r_i*r_i' and a curvature, Gauss-Newton's sum r_i'^2
// or the exact sum r_i'^2 + r_i*r_i'', and returns false where the residuals
// are undefined. Stops when a step is below `tolerance` of |x| or after
// `max_steps`; returns the size of the step left at the final x relative to
// |x| (+inf when a step failed, x then unchanged).
template <typename GradientAt>
double PolishByNewton(double& x, const GradientAt& at, int max_steps, double tolerance) {
  double y = x;
  for (int k = 0;; ++k) {
    double gradient = 0.0, curvature = 0.0;
    if (!at(y, gradient, curvature) || !(curvature > 0.0)) {
      return std::numeric_limits<double>::infinity();
    }
    const double step = gradient / curvature;
    const double left = std::abs(step) / std::abs(y);
    if (!std::isfinite(left)) return std::numeric_limits<double>::infinity();
    if (left <= tolerance || k == max_steps) {
      x = y;
      return left;
    }
    y -= step;
  }
}

// Stage 1's residuals, one per sprint record.
struct SprintResiduals {
  double a;
  const std::vector<Record>* sprint;
  ResidualKind kind;
  int NumResiduals() const { return static_cast<int>(sprint->size()); }
  template <typename T>
  bool operator()(const T* b, T* residuals) const {
    for (std::size_t i = 0; i < sprint->size(); ++i) {
      const Record& r = (*sprint)[i];
      SprintResidual{a, r.distance_m, r.time_s, kind}(b, residuals + i);
    }
    return true;
  }
};

// One stage-2 record at one E0.
struct RecordValue {
  double residual = 0.0;  // w*(D - d)
  double slope = 0.0;     // w*dD/dE0
  CruiseGlideValue value;
};

// The stage-2 records at one E0. Inline up to a set's usual count, so that
// a fit allocates none of the half-dozen it keeps.
using RecordValues = boost::container::small_vector<RecordValue, 6>;

// Stage 2's residuals at E0, every record, with the last point kept:
// TinySolver evaluates each accepted point twice (without and then with the
// Jacobian).
class StageTwoResiduals {
 public:
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = 1 };

  StageTwoResiduals(double a, double b, const std::vector<Record>& records, ResidualKind kind)
      : a_(a), b_(b), records_(&records), kind_(kind) {
    values_.resize(records.size());
    Vc_.assign(records.size(), std::numeric_limits<double>::quiet_NaN());
  }
  int NumResiduals() const { return static_cast<int>(records_->size()); }

  bool operator()(const double* E0, double* residuals, double* jacobian) const {
    if (!Evaluate(E0[0])) {
      for (std::size_t i = 0; i < values_.size(); ++i) residuals[i] = kRejected;
      if (jacobian) std::fill(jacobian, jacobian + values_.size(), 0.0);
      return false;
    }
    for (std::size_t i = 0; i < values_.size(); ++i) {
      residuals[i] = values_[i].residual;
      if (jacobian) jacobian[i] = values_[i].slope;
    }
    return true;
  }

  // Every record at E0 into values(); false where the model is undefined.
  bool Evaluate(double E0) const {
    if (E0 == at_ && valid_) return true;
    at_ = E0;
    valid_ = false;
    if (!(E0 > 0.0) || !std::isfinite(E0)) return false;
    for (std::size_t i = 0; i < values_.size(); ++i) {
      if (!At(i, E0, values_[i])) return false;
    }
    valid_ = true;
    return true;
  }

  // Record i alone at E0, into `out`; false where the model is undefined.
  bool At(std::size_t i, double E0, RecordValue& out) const {
    const Record& r = (*records_)[i];
    try {
      // From the last cruise speed of this record: E0 moves little between
      // evaluations.
      const ModelParameters p{a_, b_, E0};
      // Tc and V(Tc) once for all the records at one E0.
      if (!(E0 == limits_E0_)) {
        limits_ = CruiseGlideLimitsOf(p);
        limits_E0_ = E0;
      }
      out.value = CruiseGlideOptimum(p, limits_, r.time_s, Vc_[i]);
    } catch (const std::exception&) {
      return false;
    }
    Vc_[i] = out.value.singular ? out.value.Vc : std::numeric_limits<double>::quiet_NaN();
    ++evaluations_;
    const double w = kind_ == ResidualKind::kRelative ? 1.0 / r.distance_m : 1.0;
    out.residual = w * (out.value.distance - r.distance_m);
    out.slope = w * out.value.dD_dE0;
    return std::isfinite(out.residual) && std::isfinite(out.slope);
  }

  const RecordValues& values() const { return values_; }
  int evaluations() const { return evaluations_; }

 private:
  double a_, b_;
  const std::vector<Record>* records_;
  ResidualKind kind_;
  mutable RecordValues values_;
  mutable boost::container::small_vector<double, 6> Vc_;  // each record's last cruise speed
  mutable CruiseGlideLimits limits_;                      // at limits_E0_
  mutable double limits_E0_ = std::numeric_limits<double>::quiet_NaN();
  mutable double at_ = std::numeric_limits<double>::quiet_NaN();
  mutable bool valid_ = false;
  mutable int evaluations_ = 0;
};

// The core of the certificate is narrowed at most this many times, and the
// outer regions are proved with at most this many cells in all.
constexpr int kNarrowings = 6;
constexpr int kOuterCells = 32;
// The core's first half-width, as a fraction of the feasible interval.
constexpr double kCoreWidth = 1.0 / 8;
// The fit starts no nearer an end of the interval than this fraction of it
// (at the ends {1} flattens the residuals).
constexpr double kStartMargin = 1.0 / 16;

// A quadratic c2*x^2 + c1*x + c0 in x = E0 - L.
struct Quadratic {
  double c2 = 0.0, c1 = 0.0, c0 = 0.0;
  // Adds 1/2*(m*x + q)^2.
  void AddHalfSquare(double m, double q) {
    c2 += 0.5 * m * m;
    c1 += m * q;
    c0 += 0.5 * q * q;
  }
  double At(double x) const { return (c2 * x + c1) * x + c0; }
  double MinimumOn(double x0, double x1) const {
    double best = std::min(At(x0), At(x1));
    if (c2 > 0.0) {
      const double x = -c1 / (2.0 * c2);
      if (x0 < x && x < x1) best = std::min(best, At(x));
    }
    return best;
  }
};

// A lower bound of the cost on [L, R] from each residual's value and slope
// at the ends (step 5 of the header). Every D_i is concave and rising in E0,
// so on the cell r_i lies between its chord and the lower of its two end
// tangents, T_i; hence r_i^2 >= max(chord_i, 0)^2 + min(T_i, 0)^2. The sum of
// those is convex and piecewise quadratic: its least value on the cell,
// piece by piece, is the bound.
double CostBound(double L, const RecordValues& left, double R, const RecordValues& right) {
  const double width = R - L;
  // The pieces' ends: where a chord or a tangent crosses zero, and where the
  // two tangents cross.
  boost::container::small_vector<double, 32> ends{0.0, width};
  const auto add = [&](double x) {
    if (0.0 < x && x < width && std::isfinite(x)) ends.push_back(x);
  };
  for (std::size_t i = 0; i < left.size(); ++i) {
    const double rL = left[i].residual, rR = right[i].residual;
    const double sL = left[i].slope, sR = right[i].slope;
    if (rL != rR) add(-rL * width / (rR - rL));
    if (sL > 0.0) add(-rL / sL);
    if (sR > 0.0) add(width - rR / sR);
    if (sL != sR) add((rR - sR * width - rL) / (sL - sR));
  }
  std::sort(ends.begin(), ends.end());
  double bound = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < ends.size(); ++k) {
    const double x0 = ends[k], x1 = ends[k + 1];
    if (!(x1 > x0)) continue;
    const double mid = 0.5 * (x0 + x1);
    Quadratic q;
    for (std::size_t i = 0; i < left.size(); ++i) {
      const double rL = left[i].residual, rR = right[i].residual;
      const double sL = left[i].slope, sR = right[i].slope;
      const double chord_slope = (rR - rL) / width;
      if (rL + chord_slope * mid > 0.0) q.AddHalfSquare(chord_slope, rL);
      const double tangent_left = rL + sL * mid;
      const double tangent_right = rR - sR * (width - mid);
      if (tangent_left <= tangent_right) {
        if (tangent_left < 0.0) q.AddHalfSquare(sL, rL);
      } else if (tangent_right < 0.0) {
        q.AddHalfSquare(sR, rR - sR * width);
      }
    }
    bound = std::min(bound, q.MinimumOn(x0, x1));
  }
  return bound;
}

// Whether the cost is at least `cost` everywhere on [L, R], by bisection of
// the cells whose bound falls short, `budget` cells at most.
bool CostStaysAbove(const StageTwoResiduals& f, double L, const RecordValues& left, double R,
                    const RecordValues& right, double cost, int& budget) {
  if (CostBound(L, left, R, right) >= cost) return true;
  if (--budget < 0) return false;
  const double M = 0.5 * (L + R);
  RecordValues middle(left.size());
  for (std::size_t i = 0; i < left.size(); ++i) {
    if (!f.At(i, M, middle[i])) return false;
  }
  return CostStaysAbove(f, L, left, M, middle, cost, budget) &&
         CostStaysAbove(f, M, middle, R, right, cost, budget);
}

}  // namespace

SprintFit FitSprintTiny(double a, const std::vector<Record>& sprint, ResidualKind kind) {
  // The start of the Ceres stage 1: the b whose terminal speed is 10 % above
  // the mean speed. (The aerobic fits start from this b, and their Ceres
  // paths follow its last bits: a start nearer the root would save three
  // steps here and change them.)
  Eigen::Matrix<double, 1, 1> b;
  b(0) = 0.0;
  for (const auto& r : sprint) {
    const double Ve0 = 1.1 * r.distance_m / r.time_s;
    b(0) += a * Ve0 * Ve0 / static_cast<double>(sprint.size());
  }
  using Function = ceres::TinySolverAutoDiffFunction<SprintResiduals, Eigen::Dynamic, 1>;
  const SprintResiduals residuals{a, &sprint, kind};
  const Function f(residuals);  // holds a reference to `residuals`
  auto solver = Solver<Function>();
  const auto& summary = solver.Solve(f, &b);
  SprintFit out;
  out.iterations = summary.iterations;
  if (!Converged(summary.status) || !std::isfinite(b(0)) || !(b(0) > 1e-9)) return out;
  // Finished as stage 2 is: with several sprint records Levenberg-Marquardt
  // stops where rounding hides the fall of the cost (one record is fitted
  // exactly, and this changes nothing).
  double x = b(0);
  const double left = PolishByNewton(
      x,
      [&](double b_trial, double& gradient, double& curvature) {
        using Jet1 = ceres::Jet<double, 1>;
        for (const Record& r : sprint) {
          const Jet1 b_jet(b_trial, 0);
          Jet1 value;
          SprintResidual{a, r.distance_m, r.time_s, kind}(&b_jet, &value);
          if (!std::isfinite(value.a) || !std::isfinite(value.v[0])) return false;
          gradient += value.a * value.v[0];
          curvature += value.v[0] * value.v[0];
        }
        return true;
      },
      kPolishSteps, kStepTolerance);
  out.b = x;
  out.converged = left <= 1e-10 && x > 1e-9;
  return out;
}

std::optional<CertifiedEnergyFit> FitCruiseGlideEnergy(double a, double b,
                                                       const std::vector<Record>& records,
                                                       ResidualKind kind,
                                                       std::pair<double, double> interval) {
  if (kind == ResidualKind::kTime || records.empty()) return std::nullopt;
  const auto [lo, hi] = interval;
  if (!(lo < hi)) return std::nullopt;
  const StageTwoResiduals f(a, b, records, kind);
  // The records at the interval's ends, which step 5 needs anyway, place the
  // start: the least-squares point of the residuals' chords between them.
  const std::size_t n = records.size();
  RecordValues at_lo(n), at_hi(n);
  double along = 0.0, across = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!f.At(i, lo, at_lo[i])) return std::nullopt;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!f.At(i, hi, at_hi[i])) return std::nullopt;
    const double rise = at_hi[i].residual - at_lo[i].residual;
    along -= at_lo[i].residual * rise;
    across += rise * rise;
  }
  Eigen::Matrix<double, 1, 1> E0;
  E0(0) = across > 0.0
              ? lo + std::clamp(along / across, kStartMargin, 1.0 - kStartMargin) * (hi - lo)
              : 0.5 * (lo + hi);
  // The records at the start, kept: an end of the certificate's core when
  // the start lies close enough to the minimum (TinySolver's own first
  // evaluation then finds them computed).
  const double start = E0(0);
  if (!f.Evaluate(start)) return std::nullopt;
  const RecordValues at_start = f.values();
  auto solver = Solver<StageTwoResiduals>();
  // Only to where rounding begins to hide the fall of the cost: the
  // Newton polish below takes it from there.
  solver.options.parameter_tolerance = kLocalTolerance;
  const auto& summary = solver.Solve(f, &E0);
  if (!Converged(summary.status) || !f.Evaluate(E0(0))) return std::nullopt;
  CertifiedEnergyFit out;
  out.E0 = E0(0);
  out.iterations = summary.iterations;
  // Levenberg-Marquardt stops short of where rounding hides the fall of the
  // cost: Newton on the gradient takes E0 the rest of the way, converged
  // below 1e-13 of E0 and usable only below 1e-10. Its curvature is exact
  // on the singular solution, r_i*r_i'' = -kappa_i*(D_i - d_i)*r_i'^2 (step
  // 1 of the header), and Gauss-Newton's for a record off it.
  const double newton_left = PolishByNewton(
      out.E0,
      [&](double x, double& gradient, double& curvature) {
        if (!f.Evaluate(x)) return false;
        for (std::size_t i = 0; i < records.size(); ++i) {
          const RecordValue& v = f.values()[i];
          gradient += v.residual * v.slope;
          double c = v.slope * v.slope;
          if (v.value.singular) {
            const double kappa = 4.0 * a / (1.0 + 2.0 * a * v.value.Vc * v.value.cruise);
            c *= 1.0 - kappa * (v.value.distance - records[i].distance_m);
          }
          curvature += c;
        }
        return true;
      },
      kPolishSteps, kStepTolerance);
  if (!(newton_left <= 1e-10) || !f.Evaluate(out.E0)) return std::nullopt;
  const RecordValues at = f.values();
  // The Gauss-Newton step left at E0, which step 2's margin turns into a
  // distance to the minimiser (below).
  double gradient = 0.0, gauss_newton = 0.0;
  for (const RecordValue& v : at) {
    gradient += v.residual * v.slope;
    gauss_newton += v.slope * v.slope;
  }
  const double left = std::abs(gradient / gauss_newton) / std::abs(out.E0);
  for (const RecordValue& v : at) out.cost += 0.5 * v.residual * v.residual;
  // Inside the interval, clear of its bounds (a fit on a bound is the
  // general calibration's: it marks the bound).
  const double bound_tolerance = 1e-7 * std::max(1.0, hi - lo);
  if (!(out.E0 - lo > bound_tolerance && hi - out.E0 > bound_tolerance)) return std::nullopt;
  // Steps 1 to 3 on a core [A, B] around the minimum, narrowed towards it
  // where a record leaves the singular solution or the curvature bound is
  // too loose.
  const double width = hi - lo;
  double half = kCoreWidth * width;
  double A = 0.0, B = 0.0;
  RecordValues at_A(at.size()), at_B(at.size());
  bool proved = false;
  for (int attempt = 0; attempt < kNarrowings && !proved; ++attempt, half *= 0.25) {
    A = std::max(lo, out.E0 - half);
    B = std::min(hi, out.E0 + half);
    // The start for an end of the core between a quarter of `half` and
    // `half` from the minimum: any A < E0 < B serves steps 2 and 3, and its
    // records are computed. (Nearer, the cost there is barely above the
    // minimum, and the outer cell beside it would need many halvings.)
    const double from_minimum = std::abs(start - out.E0);
    const bool start_is_end = 0.25 * half <= from_minimum && from_minimum <= half;
    const bool start_is_A = start_is_end && start < out.E0;
    const bool start_is_B = start_is_end && start > out.E0;
    if (start_is_A) {
      A = start;
      at_A = at_start;
    }
    if (start_is_B) {
      B = start;
      at_B = at_start;
    }
    bool singular = true;
    for (std::size_t i = 0; i < at.size() && singular; ++i) {
      if (!start_is_A && !f.At(i, A, at_A[i])) return std::nullopt;
      singular = at_A[i].value.singular;
    }
    for (std::size_t i = 0; i < at.size() && singular; ++i) {
      if (!start_is_B && !f.At(i, B, at_B[i])) return std::nullopt;
      singular = at_B[i].value.singular;
    }
    if (!singular) continue;
    double margin = 1.0;
    for (std::size_t i = 0; i < at.size(); ++i) {
      const double overshoot = at_B[i].value.distance - records[i].distance_m;
      if (overshoot <= 0.0) continue;
      const double tau = std::min(at_A[i].value.cruise, at_B[i].value.cruise);
      const double kappa = 4.0 * a / (1.0 + 2.0 * a * at_A[i].value.Vc * tau);
      margin = std::min(margin, 1.0 - kappa * overshoot);
    }
    out.convexity_margin = margin;
    proved = margin > 0.0;
  }
  if (!proved) return std::nullopt;
  // Steps 4 and 5: on either side of the core the cost stays at or above
  // the minimum's.
  int budget = kOuterCells;
  if (A > lo && !CostStaysAbove(f, lo, at_lo, A, at_A, out.cost, budget)) return std::nullopt;
  if (B < hi && !CostStaysAbove(f, B, at_B, hi, at_hi, out.cost, budget)) return std::nullopt;
  // The polish measured its step with the Gauss-Newton curvature sum s^2;
  // the cost's own is at least margin times that on the core (step 1), so E0
  // lies within step/margin of the minimiser: held to 1e-10 of E0 too.
  if (!(left <= 1e-10 * out.convexity_margin)) return std::nullopt;
  out.bracket = {A, B};
  out.evaluations = f.evaluations();
  out.at_E0.reserve(at.size());
  for (const RecordValue& v : at) out.at_E0.push_back(v.value);
  return out;
}

}  // namespace swimfit
