#include "swimfit/calibration/residuals.hpp"

#include <cmath>
#include <exception>
#include <optional>
#include <vector>

namespace swimfit {

ceres::Solver::Options LeastSquaresOptions() {
  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-15;
  options.gradient_tolerance = 1e-15;
  options.parameter_tolerance = 1e-13;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.num_threads = 1;
  return options;
}

double OptimalRecordResidual::Residual(double E0, double* derivative) const {
  return Compute(E0, derivative, !continuation_ || last_fractions_.empty(), continuation_);
}

double OptimalRecordResidual::Compute(double E0, double* derivative, bool global,
                                      bool remember) const {
  const ModelParameters p{a_, b_, E0};
  if (kind_ == ResidualKind::kTime) {
    // T*(d) - t. The optimal value D*(tf; E0) at the solution found for
    // tf = T* gives both partial derivatives at once (envelope theorem).
    // MinimumTime solves globally at every step of its root search.
    CandidateSolution at;
    const double T = MinimumTime(structure_, p, distance_, options_, &at);
    if (derivative) {
      using Jet2 = ceres::Jet<double, 2>;
      const Jet2 D = OptimalDistance(at, a_, Jet2(b_), Jet2(E0, 0), Jet2(T, 1));
      *derivative = -D.v[0] / D.v[1];  // dT*/dE0 = -(dD*/dE0)/(dD*/dtf)
    }
    return T - time_;
  }
  // A structure solved exactly needs no trajectory and no continuation:
  // its fractions alone, for the Jets.
  std::optional<std::vector<double>> fractions =
      FractionsWithoutSearch(structure_, p, time_, options_);
  if (!fractions) {
    fractions = (global ? SolveCandidate(structure_, p, time_, options_)
                        : RefineCandidate(structure_, p, time_, last_fractions_, options_))
                    .fractions;
  }
  if (remember) last_fractions_ = *fractions;
  using Jet1 = ceres::Jet<double, 1>;
  const std::vector<Jet1> s(fractions->begin(), fractions->end());
  const Jet1 D = EvaluateStructure(structure_, s.data(), a_, Jet1(b_), Jet1(E0, 0), Jet1(time_));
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
