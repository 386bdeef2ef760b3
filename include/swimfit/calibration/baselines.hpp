// The rules of thumb a race prediction is measured against, each fitted to
// the same records by least squares:
//  * Riegel's power law T = c*D^k (Riegel 1981; k ~ 1.06 for running), fitted
//    in log-log space;
//  * the critical-speed line D = D' + CS*T (Wakayoshi et al. 1992), fitted by
//    regressing distance on time: CS is the critical swim speed, D' the
//    distance covered on the anaerobic reserve;
//  * the steady energy balance, Keller's long-race limit of the model with an
//    aerobic supply: a race of distance d at one speed v spends the drag
//    work a*v^2*d, paid by the store E0 and the supply sigma over d/v, so
//    a*v^3 = sigma + E0*v/d, and T = t0 + d/v with a constant start time t0.
#ifndef SWIMFIT_CALIBRATION_BASELINES_HPP_
#define SWIMFIT_CALIBRATION_BASELINES_HPP_

#include <cmath>
#include <vector>

#include "swimfit/io/records.hpp"
#include "swimfit/model/arcs.hpp"

namespace swimfit {

struct RiegelFit {
  double c = 0.0;  // s/m^k
  double k = 0.0;  // the exponent
  double Predict(double distance_m) const;
};

struct CriticalSpeedFit {
  double critical_speed = 0.0;  // CS (m/s)
  double d_prime = 0.0;         // D' (m)
  double Predict(double distance_m) const;
};

struct EnergyBalanceFit {
  double a = 0.0;      // drag coefficient (1/m), fixed
  double sigma = 0.0;  // aerobic supply (W/kg)
  double E0 = 0.0;     // anaerobic store (J/kg)
  double t0 = 0.0;     // start time (s)
  // The steady speed of a race of this distance: the root of
  // a*v^3 - (E0/d)*v - sigma = 0 (unique for v > 0).
  double CruiseSpeed(double distance_m) const;
  double Predict(double distance_m) const;
};

// Each needs at least two records (three for the energy balance) at distinct
// distances and throws std::invalid_argument otherwise.
RiegelFit FitRiegel(const std::vector<Record>& records);
CriticalSpeedFit FitCriticalSpeed(const std::vector<Record>& records);
// Relative time residuals, sigma and E0 bounded below by 0.
EnergyBalanceFit FitEnergyBalance(const std::vector<Record>& records, double a);

// The steady cruise speed of the energy balance, templated for ceres::Jet:
// Newton in double from the upper bound cbrt(sigma/a) + sqrt(E0/(a*d)),
// where the cubic is convex and increasing, then one Newton step in T.
template <typename T>
T SteadyCruiseSpeed(double a, const T& sigma, const T& E0, double d) {
  const double s = ScalarValue(sigma), e = ScalarValue(E0);
  double v = std::cbrt(s / a) + std::sqrt(e / (a * d));
  for (int i = 0; i < 100; ++i) {
    const double f = a * v * v * v - (e / d) * v - s;
    const double step = f / (3.0 * a * v * v - e / d);
    v -= step;
    if (!(std::fabs(step) > 1e-15 * v)) break;
  }
  const T vt = T(v);
  return vt - (a * vt * vt * vt - (E0 / d) * vt - sigma) / (3.0 * a * v * v - e / d);
}

}  // namespace swimfit

#endif  // SWIMFIT_CALIBRATION_BASELINES_HPP_
