// Ceres residual blocks of the two calibration stages.
//
// Stage 1 (b from the sprint record, which the paper assumes is swum at full
// thrust, eq. 30): SprintResidual is a plain templated functor around the
// full-thrust evaluator, differentiated by ceres::AutoDiffCostFunction.
//
// Stage 2 (E0 from the longer records): the predicted distance D*(t; E0) is
// the optimum of an inner problem over switch times. OptimalRecordResidual
// solves that problem in doubles and then re-evaluates the same closed-form
// trajectory with Jets at the optimal switch fractions; by the envelope
// theorem this gives the exact derivative dD*/dE0 (for {1,uc,0} it equals
// 1/(3*a*Vc^2), see control/optimal.hpp). For the time residual
// T*(d; E0) - t, the implicit function theorem gives
// dT*/dE0 = -(dD*/dE0)/(dD*/dtf), both from the same Jet evaluation.
#ifndef SWIMFIT_CALIBRATION_RESIDUALS_HPP_
#define SWIMFIT_CALIBRATION_RESIDUALS_HPP_

#include <ceres/ceres.h>

#include "swimfit/control/optimal.hpp"
#include "swimfit/io/residual_kind.hpp"
#include "swimfit/model/arcs.hpp"

namespace swimfit {

// The solver settings of every least-squares fit of the calibration layer:
// Levenberg-Marquardt on a dense QR (the problems have one to three
// parameters), tolerances near rounding, silent, one thread.
ceres::Solver::Options LeastSquaresOptions();

// Residual of a sprint record under full thrust from rest; parameter: b.
struct SprintResidual {
  double a;
  double distance;  // m
  double time;      // s
  ResidualKind kind;

  template <typename T>
  bool operator()(const T* const b, T* residual) const {
    if (kind == ResidualKind::kTime) {
      residual[0] = FullThrustDurationToDistance(a, b[0], T(0.0), T(distance)) - time;
      return true;
    }
    const T D = FullThrust(a, b[0], T(0.0), T(time)).D;
    residual[0] = kind == ResidualKind::kRelative ? (D - distance) / distance : D - distance;
    return true;
  }

  static ceres::CostFunction* Create(double a, double distance, double time, ResidualKind kind) {
    return new ceres::AutoDiffCostFunction<SprintResidual, 1, 1>(
        new SprintResidual{a, distance, time, kind});
  }
};

// Residual of a record swum optimally within `structure`; parameter: E0.
class OptimalRecordResidual final : public ceres::SizedCostFunction<1, 1> {
 public:
  OptimalRecordResidual(Structure structure, double a, double b, double distance, double time,
                        ResidualKind kind, SolverOptions options = {})
      : structure_(std::move(structure)),
        a_(a),
        b_(b),
        distance_(distance),
        time_(time),
        kind_(kind),
        options_(options) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // The residual at E0 (and its derivative if `derivative` is not null).
  double Residual(double E0, double* derivative = nullptr) const;

  // Continuation: solve the inner problem locally from the previous call's
  // optimum instead of globally, where it is a search
  // (SolverOptions::search_every_structure; a structure solved exactly is
  // solved so either way). A fit moves E0 in small steps; callers check the
  // end point against GlobalResidual().
  void set_continuation(bool on) { continuation_ = on; }
  // The residual at E0 from a global inner solve, whatever the continuation
  // setting; leaves the continuation state alone.
  double GlobalResidual(double E0) const { return Compute(E0, nullptr, true, false); }

 private:
  // `global`: solve the inner problem globally; `remember`: keep its optimum
  // as the next continuation start.
  double Compute(double E0, double* derivative, bool global, bool remember) const;

  Structure structure_;
  double a_, b_, distance_, time_;
  ResidualKind kind_;
  SolverOptions options_;
  bool continuation_ = false;
  mutable std::vector<double> last_fractions_;  // continuation state (single-threaded use)
};

}  // namespace swimfit

#endif  // SWIMFIT_CALIBRATION_RESIDUALS_HPP_
