// The calibration of {1,uc,0} alone, in microseconds: for batch runs and
// Monte Carlo, where it is done thousands of times and only the values are
// kept. Both stages run on ceres::TinySolver (Levenberg-Marquardt on a few
// small buffers, none allocated per evaluation), each finished by Newton
// steps on the gradient (stage 1's with the Gauss-Newton curvature, stage
// 2's with the exact one of step 1 below); the inner problem is the
// allocation-free CruiseGlideOptimum. Stage 2's global minimum is proved by
// a certificate that needs a handful of evaluations instead of the energy
// scan's dozens.
//
// The certificate. Let D_i(E) = D*(t_i; E0 = E) for the stage-2 record i of
// d_i metres in t_i seconds, r_i = w_i*(D_i - d_i) (w_i = 1/d_i for the
// relative residual, 1 for the absolute) and C = 1/2 sum r_i^2, to be
// minimised over the feasible interval [lo, hi]. E* is where TinySolver and
// the Newton polish stopped, C* = C(E*), and C'(E*) = 0.
//  1. On the singular solution (control/optimal.hpp), with tau_c the
//     cruise's duration, differentiating the Pontryagin condition
//     tf = t1 + tau_c + 1/(2*a*Vc), tau_c = (E0 - b*D1(Vc))/(a*Vc^3), gives
//         dVc/dE0 = 2/(3*Vc*(1 + 2*a*Vc*tau_c)) > 0,
//     and with D' = 1/(3*a*Vc^2)
//         D'' = -kappa*D'^2,  kappa = 6*a*Vc*dVc/dE0 = 4*a/(1 + 2*a*Vc*tau_c).
//     So C'' = sum w_i^2 D_i'^2 (1 - kappa_i*(D_i - d_i)): a record swum
//     short (D_i < d_i) only adds curvature; one overshot by D_i - d_i takes
//     away at most kappa_i*(D_i - d_i) of its own.
//  2. On a core [A, B] around E*: D_i - d_i <= D_i(B) - d_i (D_i rises with
//     E0); Vc rises; and tau_c, whose slope has the sign of b - 3*a*Vc^2,
//     rises and then falls, so its least value on [A, B] is at A or B. Hence
//         kappa_i <= 4*a/(1 + 2*a*Vc_i(A)*min(tau_c,i(A), tau_c,i(B))),
//     and if that bound times D_i(B) - d_i is below 1 for every record, C is
//     strictly convex on [A, B]: E* is its only minimum there.
//  3. The singular solution holds on [A, B] if it holds at both ends: the
//     condition is phi(Tc) = tf - Tc - 1/(2*a*V(Tc)) > 0, concave in Tc,
//     and Tc rises with E0. The core starts at E* +- (hi - lo)/8 and is
//     narrowed towards E* until steps 2 and 3 hold.
//  4. Outside the core, every D_i is concave and non-decreasing in E0 in all
//     three regimes: a larger store admits every control of a smaller one,
//     and D' = 1/(3*a*Vc^2) on the singular solution, tau/(V0*(1 + a*V0*tau))
//     on {1,0} (tau = tf - Tc, V0 = V(Tc)) and 0 on {1} falls as E0 grows,
//     continuously across the regimes. ({1,0} also holds at tiny stores,
//     where 1/(2*a*V(Tc)) outlasts the race: the same formula, the same
//     slope.)
//  5. On a cell [L, R], concavity puts r_i between its chord and the lower
//     of its two end tangents, so r_i^2 >= max(chord, 0)^2 + min(tangent, 0)^2.
//     The sum of those is convex and piecewise quadratic, and its least
//     value on the cell is a lower bound of C there. Cells from lo to A and
//     from B to hi are halved until each bound is at least C*.
// The fit's E0 is within the Gauss-Newton step left there divided by the margin
// of step 2 of the minimiser (the cost's curvature on the core is at least
// the margin times the Gauss-Newton one), and held to 1e-10 of E0. The
// comparisons with C* are exact to rounding: a near-tie there is a tie.
// Where any of this fails (a record not singular at the core's ends, a bound
// too loose, more cells than allowed, the minimum on a bound of [lo, hi], a
// solve that did not converge) the fit returns nothing and the caller runs
// the general calibration, whose energy scan proves what this cannot.
#ifndef SWIMFIT_CALIBRATION_CRUISE_GLIDE_FIT_HPP_
#define SWIMFIT_CALIBRATION_CRUISE_GLIDE_FIT_HPP_

#include <optional>
#include <utility>
#include <vector>

#include "swimfit/control/optimal.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/residual_kind.hpp"

namespace swimfit {

// Stage 1 without standard errors: b by TinySolver over SprintResidual,
// finished by Gauss-Newton to 1e-13; `converged` only when the step left is
// below 1e-10 of b.
struct SprintFit {
  double b = 0.0;
  int iterations = 0;
  bool converged = false;
};
SprintFit FitSprintTiny(double a, const std::vector<Record>& sprint, ResidualKind kind);

// Stage 2 of {1,uc,0}, proved global (header).
struct CertifiedEnergyFit {
  double E0 = 0.0;     // J/kg
  double cost = 0.0;   // 1/2 sum of squared residuals
  int iterations = 0;  // TinySolver's
  // The core [A, B] of the certificate: the cost is convex on it and at
  // least `cost` outside it.
  std::pair<double, double> bracket{0.0, 0.0};
  // min over records of 1 - kappa bound * overshoot at B: > 0 proves C
  // convex on the core.
  double convexity_margin = 0.0;
  int evaluations = 0;  // D* evaluations, every record counted (records x values of E0)
  // Each record's optimum at E0, in the order given: what the fit's last
  // evaluation computed, so that the records' T* start from it.
  std::vector<CruiseGlideValue> at_E0;
};

// nullopt when the certificate does not hold or the solve fails (header);
// also for the time residual, which it does not cover.
std::optional<CertifiedEnergyFit> FitCruiseGlideEnergy(double a, double b,
                                                       const std::vector<Record>& records,
                                                       ResidualKind kind,
                                                       std::pair<double, double> interval);

}  // namespace swimfit

#endif  // SWIMFIT_CALIBRATION_CRUISE_GLIDE_FIT_HPP_
