// An independent check of the closed forms: CVODES integrates the model
//     dV/dt = b*u - a*V^2,  dE/dt = -b*u*V,  dD/dt = V      (eqs. 5, 7)
// under a piecewise-constant control u(t), with no knowledge of the arcs'
// closed forms. Each piece is integrated separately (the control jumps at the
// switch times, so the integrator is re-initialised there rather than asked
// to step over a discontinuity).
#ifndef SWIMFIT_CHECK_CVODES_INTEGRATOR_HPP_
#define SWIMFIT_CHECK_CVODES_INTEGRATOR_HPP_

#include <optional>
#include <vector>

namespace swimfit {

// u(t) = u on [previous piece's t_end, t_end).
struct ControlPiece {
  double t_end = 0.0;  // s
  double u = 0.0;      // normalised force in [0, 1]
};

struct IntegratedState {
  double t = 0.0;  // s
  double V = 0.0;  // m/s
  double E = 0.0;  // J/kg left
  double D = 0.0;  // m swum
};

struct CvodesOptions {
  double relative_tolerance = 1e-12;
  double absolute_tolerance = 1e-14;
  // Per CVode call, i.e. per piece (or per interval between samples within a
  // piece); long horizons (tf = 2000 s) need many.
  long max_steps = 10'000'000;
};

// Throws InputError(kSolver, "", 0, "CVODES failed at t = ...: <flag name>")
// when CVODES fails. Throws std::invalid_argument, with the reason, for bad
// input: no pieces; t_end not finite, not > 0 or not strictly increasing; u
// outside [0, 1]; a or b not finite and > 0; E0 not finite; a time outside
// [0, last t_end] or sample times not sorted; a negative or non-finite
// distance; options with non-positive tolerances or max_steps (constructor).
// E is not clamped: a control that overspends gives E < 0.
class CvodesIntegrator {
 public:
  explicit CvodesIntegrator(CvodesOptions options = {});

  // State at t_final (<= the last piece's t_end), from V = 0, E = E0, D = 0.
  IntegratedState Integrate(double a, double b, double E0,
                            const std::vector<ControlPiece>& pieces,
                            double t_final) const;

  // States at each of `times` (sorted, within the pieces).
  std::vector<IntegratedState> Sample(double a, double b, double E0,
                                      const std::vector<ControlPiece>& pieces,
                                      const std::vector<double>& times) const;

  // First time at which D reaches `distance` (>= 0; 0 gives t = 0), found by
  // CVODES root finding on g = D - distance; nullopt if it is not reached by
  // the last piece's t_end.
  std::optional<double> TimeToDistance(double a, double b, double E0,
                                       const std::vector<ControlPiece>& pieces,
                                       double distance) const;

 private:
  CvodesOptions options_;
};

}  // namespace swimfit

#endif  // SWIMFIT_CHECK_CVODES_INTEGRATOR_HPP_
