#include "swimfit/calibration/residuals.hpp"

#include <cmath>
#include <exception>

namespace swimfit {

CandidateSolution OptimalRecordResidual::Solve(const ModelParameters& p) const {
  CandidateSolution at = continuation_ && !last_fractions_.empty()
                             ? RefineCandidate(structure_, p, time_, last_fractions_, options_)
                             : SolveCandidate(structure_, p, time_, options_);
  last_fractions_ = at.fractions;
  return at;
}

bool OptimalRecordResidual::ConfirmedGlobal(double E0) const {
  if (kind_ == ResidualKind::kTime) return true;  // MinimumTime always solves globally
  const ModelParameters p{a_, b_, E0};
  const double local = Solve(p).distance;
  const double global = SolveCandidate(structure_, p, time_, options_).distance;
  return global <= local + 1e-9 * std::abs(local);
}

double OptimalRecordResidual::Residual(double E0, double* derivative) const {
  const ModelParameters p{a_, b_, E0};
  if (kind_ == ResidualKind::kTime) {
    // T*(d) - t. The optimal value D*(tf; E0) at the solution found for
    // tf = T* gives both partial derivatives at once (envelope theorem).
    CandidateSolution at;
    const double T = MinimumTime(structure_, p, distance_, options_, &at);
    if (derivative) {
      using Jet2 = ceres::Jet<double, 2>;
      const Jet2 D = OptimalDistance(at, a_, Jet2(b_), Jet2(E0, 0), Jet2(T, 1));
      *derivative = -D.v[0] / D.v[1];  // dT*/dE0 = -(dD*/dE0)/(dD*/dtf)
    }
    return T - time_;
  }
  const CandidateSolution at = Solve(p);
  using Jet1 = ceres::Jet<double, 1>;
  const Jet1 D = OptimalDistance(at, a_, Jet1(b_), Jet1(E0, 0), Jet1(time_));
  const double scale = kind_ == ResidualKind::kRelative ? 1.0 / distance_ : 1.0;
  if (derivative) *derivative = D.v[0] * scale;
  return (D.a - distance_) * scale;
}

bool OptimalRecordResidual::Evaluate(double const* const* parameters, double* residuals,
                                     double** jacobians) const {
  double derivative = 0.0;
  const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
  try {
    residuals[0] = Residual(parameters[0][0], want_jacobian ? &derivative : nullptr);
  } catch (const std::exception&) {
    return false;  // Ceres treats the point as infeasible and backs off
  }
  if (want_jacobian) jacobians[0][0] = derivative;
  return std::isfinite(residuals[0]) && std::isfinite(derivative);
}

}  // namespace swimfit
