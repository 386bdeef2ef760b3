// Closed-form arcs of the Wang & Wang (2006) swimming model.
//
// The model, per kilogram of swimmer (eqs. 5, 7):
//     dV/dt = b*u - a*V^2,     dE/dt = -b*u*V,     dD/dt = V,
// with 0 <= u <= 1. An optimal control is a sequence of three kinds of arc
// (eq. 24): full thrust (u = 1), the singular cruise (u = uc = a*Vc^2/b, so
// that V stays at Vc, eqs. 25-27 and 34) and the glide (u = 0).
//
// This header is the single source of truth for those arcs: the Ceres
// residual blocks, the optimal-control solver, the reports and the tests all
// call these functions. Every function is templated on the scalar so that the
// same code runs on double and on ceres::Jet; math functions are called
// unqualified so that Jets find their overloads by argument-dependent lookup.
//
// Numerical notes (why the formulas look the way they do):
//  * Full thrust from V0 = z*Ve: V(t) = Ve*tanh(phi0 + k*t), k = sqrt(a*b) =
//    r/2, tanh(phi0) = z (eq. 28 is the case z = 0). The distance is
//    (1/a)*ln(cosh(phi0 + k*t)/cosh(phi0)). Written naively this overflows
//    cosh for k*t > 710 (a 1500 m race) and loses all digits for very short
//    arcs. We use ln(cosh(phi0+x)/cosh(phi0)) = log1p(2*sinh(x/2)^2 +
//    z*sinh(x)) for x < 20 (the hyperbolic functions from one expm1) and
//    x + log1p(q*exp(-2x)) - log1p(q) with
//    q = (1-z)/(1+z) = exp(-2*phi0) beyond, both exact to rounding and free
//    of atanh (which ceres::Jet lacks).
//  * The energy spent under full thrust is b times the distance swum
//    (dE/dt = -b*V), so every energy question about a full-thrust arc is a
//    distance question.
//
// With an aerobic supply sigma >= 0 (Keller 1973), dE/dt = sigma - b*u*V:
// the arcs above keep their V and D, and ArcEnd::E stays the energy spent on
// propulsion (the supply sigma*tau is the caller's to add). A fourth arc
// appears, the boundary arc of the state constraint E >= 0: E = 0 held by
// u = sigma/(b*V), so dV/dt = sigma/V - a*V^2, which tends to the steady
// speed Vs = (sigma/a)^(1/3). With x = V/Vs,
//     dt = x dx / (a*Vs*(1 - x^3)),   dD = x^2 dx / (a*(1 - x^3)),
// both integrable in closed form (partial fractions of x/(1 - x^3)); each
// difference between two speeds is written through log1p and one atan of a
// difference, so that short arcs keep their digits.
#ifndef SWIMFIT_MODEL_ARCS_HPP_
#define SWIMFIT_MODEL_ARCS_HPP_

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace swimfit {

// Where the full-thrust formulas switch from the small-argument to the
// large-argument form. Both are exact to rounding on either side; 20 keeps
// sinh(x) far from overflow and exp(-2x) (~4e-18) negligible against 1.
inline constexpr double kFullThrustLargeArgument = 20.0;

// The double value of a double or of a ceres::Jet (its part a), for the
// parts of a computation that iterate in double.
template <typename T>
double ScalarValue(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return static_cast<double>(x);
  } else {
    return x.a;
  }
}

// State at the end of an arc.
template <typename T>
struct ArcEnd {
  T V;  // speed at the end of the arc (m/s)
  T D;  // distance swum on the arc (m)
  T E;  // energy spent on the arc (J/kg)
};

// Terminal speed Ve = sqrt(b/a): the speed full thrust approaches (eq. 28).
template <typename T, typename U>
T TerminalSpeed(const U& a, const T& b) {
  using std::sqrt;
  return sqrt(b / a);
}

// Rate constant r = 2*sqrt(a*b) of eq. (28); full thrust from rest gives
// V(t) = Ve*tanh(r*t/2).
template <typename T, typename U>
T RateConstant(const U& a, const T& b) {
  using std::sqrt;
  return 2.0 * sqrt(a * b);
}

// ---------------------------------------------------------------------------
// Full thrust, u = 1 (eqs. 5, 7, 28), from start speed V0 in [0, Ve).
// ---------------------------------------------------------------------------

// Full thrust for a duration tau starting at speed V0.
template <typename T, typename U>
ArcEnd<T> FullThrust(const U& a, const T& b, const T& V0, const T& tau) {
  using std::exp;
  using std::expm1;
  using std::log1p;
  using std::sqrt;
  using std::tanh;
  const T Ve = TerminalSpeed(a, b);
  const T k = sqrt(a * b);  // r/2
  const T z = V0 / Ve;
  const T x = k * tau;
  ArcEnd<T> end;
  T th, log_cosh_ratio;
  if (x < kFullThrustLargeArgument) {
    // One expm1 gives the half-angle functions exactly (no cancellation for
    // small x): with m = expm1(x/2), sinh(x/2) = m*(m + 2)/(2*(m + 1)) and
    // cosh(x/2) = ((m + 1) + 1/(m + 1))/2; then sinh(x) = 2*sh*ch and
    // tanh(x) = 2*t/(1 + t^2), t = tanh(x/2).
    const T m = expm1(0.5 * x);
    const T sh = m * (m + 2.0) / (2.0 * (m + 1.0));
    const T ch = 0.5 * ((m + 1.0) + 1.0 / (m + 1.0));
    const T t = sh / ch;
    th = 2.0 * t / (1.0 + t * t);
    log_cosh_ratio = log1p(2.0 * sh * sh + z * 2.0 * sh * ch);
  } else {
    const T q = (1.0 - z) / (1.0 + z);
    th = tanh(x);
    log_cosh_ratio = x + log1p(q * exp(-2.0 * x)) - log1p(q);
  }
  // tanh addition formula, tanh(phi0 + x) with tanh(phi0) = z, written as
  // the gain over V0 so that short arcs near Ve keep their digits:
  // (z + th)/(1 + z*th) - z = th*(1 - z)*(1 + z)/(1 + z*th).
  end.V = V0 + Ve * th * (1.0 - z) * (1.0 + z) / (1.0 + z * th);
  end.D = log_cosh_ratio / a;
  end.E = b * end.D;
  return end;
}

// Duration of full thrust from V0 needed to swim the distance d >= 0.
// Inverts FullThrust(): cosh(phi0 + x)/cosh(phi0) = exp(a*d), solved for
// x = k*tau as x = a*d + log1p((1-z)*(-expm1(-2ad)) / (sqrt(1-(1-z^2)e^-2ad) + z)),
// with 1-(1-z^2)e^-2ad = -expm1(-2ad) + z^2 e^-2ad: no cancellation for short
// arcs (from rest or not) or for z close to 1.
template <typename T, typename U>
T FullThrustDurationToDistance(const U& a, const T& b, const T& V0, const T& d) {
  using std::exp;
  using std::expm1;
  using std::log1p;
  using std::sqrt;
  const T Ve = TerminalSpeed(a, b);
  const T k = sqrt(a * b);
  const T z = V0 / Ve;
  const T ad = a * d;
  // 1 - (1 - z^2)*exp(-2ad), written so that it keeps its digits for short
  // distances from rest (where both terms are close to 1).
  const T e = exp(-2.0 * ad);
  const T one_minus_m = -expm1(-2.0 * ad) + z * z * e;
  const T x = ad + log1p((1.0 - z) * (-expm1(-2.0 * ad)) / (sqrt(one_minus_m) + z));
  return x / k;
}

// Duration of full thrust from V0 that spends the energy dE >= 0.
template <typename T, typename U>
T FullThrustDurationToEnergy(const U& a, const T& b, const T& V0, const T& dE) {
  return FullThrustDurationToDistance(a, b, V0, T(dE / b));
}

// Duration of full thrust from V0 to reach the speed V1 in [V0, Ve):
// tau = (atanh(V1/Ve) - atanh(V0/Ve))/k, with atanh written through log1p.
template <typename T, typename U>
T FullThrustDurationToSpeed(const U& a, const T& b, const T& V0, const T& V1) {
  using std::log1p;
  using std::sqrt;
  const T Ve = TerminalSpeed(a, b);
  const T k = sqrt(a * b);
  // atanh(z1) - atanh(z0) = atanh(w), w = (z1 - z0)/(1 - z0*z1), and
  // atanh(w) = log1p(2w/(1 - w))/2 with 2w/(1 - w) = 2(z1 - z0)/((1 - z1)(1 + z0)),
  // free of the cancellation in 1 - w for speeds close to Ve.
  const T z0 = V0 / Ve;
  const T z1 = V1 / Ve;
  return 0.5 * log1p(2.0 * (z1 - z0) / ((1.0 - z1) * (1.0 + z0))) / k;
}

// Distance of full thrust from V0 to the speed V1 in [V0, Ve): V' = b - a*V^2
// and dD = V dt give V^2 = Ve^2 - (Ve^2 - V0^2)*exp(-2*a*D), so
// D = log1p((V1^2 - V0^2)/(Ve^2 - V1^2))/(2*a).
template <typename T, typename U>
T FullThrustDistanceToSpeed(const U& a, const T& b, const T& V0, const T& V1) {
  using std::log1p;
  const T Ve2 = b / a;
  return log1p((V1 - V0) * (V1 + V0) / (Ve2 - V1 * V1)) / (2.0 * a);
}

// ---------------------------------------------------------------------------
// Singular cruise, u = uc = a*Vc^2/b (eqs. 26, 27, 34): V stays at Vc.
// ---------------------------------------------------------------------------

// Normalised force that holds the speed Vc: uc = a*Vc^2/b (eq. 34 with the
// paper's a/b = 0.18).
template <typename T, typename U>
T CruiseForce(const U& a, const T& b, const T& Vc) {
  return a * Vc * Vc / b;
}

// Power spent while cruising at Vc: b*uc*Vc = a*Vc^3 (J/kg/s).
template <typename T, typename U>
T CruisePower(const U& a, const T& Vc) {
  return a * Vc * Vc * Vc;
}

template <typename T, typename U>
ArcEnd<T> Cruise(const U& a, const T& Vc, const T& tau) {
  return ArcEnd<T>{Vc, Vc * tau, CruisePower(a, Vc) * tau};
}

// Duration of a cruise at Vc that spends the energy dE.
template <typename T, typename U>
T CruiseDurationToEnergy(const U& a, const T& Vc, const T& dE) {
  return dE / CruisePower(a, Vc);
}

// ---------------------------------------------------------------------------
// Glide, u = 0 (last line of eq. 32): V(t) = V0/(1 + a*V0*t).
// ---------------------------------------------------------------------------

template <typename T, typename U>
ArcEnd<T> Glide(const U& a, const T& V0, const T& tau) {
  using std::log1p;
  const T g = a * V0 * tau;
  return ArcEnd<T>{V0 / (1.0 + g), log1p(g) / a, T(0.0)};
}

// Duration of a glide from V0 needed to cover the distance d:
// tau = expm1(a*d)/(a*V0).
template <typename T, typename U>
T GlideDurationToDistance(const U& a, const T& V0, const T& d) {
  using std::expm1;
  return expm1(a * d) / (a * V0);
}

// Duration of a glide from V0 down to the speed V1 in (0, V0]: inverts
// V1 = V0/(1 + a*V0*tau), tau = (V0 - V1)/(a*V0*V1) (the difference written
// first so that a short glide keeps its digits).
template <typename T, typename U>
T GlideDurationToSpeed(const U& a, const T& V0, const T& V1) {
  return (V0 - V1) / (a * V0 * V1);
}

// ---------------------------------------------------------------------------
// Boundary arc E = 0 of the aerobic model: u = sigma/(b*V), V -> Vs.
// Speeds on one arc stay on one side of Vs (V0 < V1 < Vs accelerating,
// V0 > V1 > Vs decelerating); the arc needs u <= 1, i.e. V >= sigma/b.
// ---------------------------------------------------------------------------

// Steady speed Vs = (sigma/a)^(1/3), where the aerobic supply pays the drag
// exactly (a*Vs^3 = sigma): Keller's long-race limit.
template <typename T, typename U>
T AerobicSteadySpeed(const U& a, const T& sigma) {
  using std::cbrt;
  return cbrt(sigma / a);
}

// Normalised force that keeps E at 0 on the boundary arc: u = sigma/(b*V).
template <typename T>
T BoundaryForce(const T& b, const T& sigma, const T& V) {
  return sigma / (b * V);
}

// The boundary arc is best followed in its scaled distance w = 3*a*D: the
// speed is x^3 = 1 - (1 - x0^3)*exp(-w) (so x -> 1 without ever reaching it,
// where x itself rounds to 1 after a minute), and the duration is
//   3*a*Vs*tau = w + (3/2) log1p((x - x0)(x + x0 + 1)/(x0^2 + x0 + 1))
//                  - sqrt(3) atan(sqrt(3)(x - x0)/(2 x x0 + x + x0 + 2)),
// the differences between x0 and x of -ln|1 - x| + (1/2) ln(x^2 + x + 1)
// - sqrt(3) atan((2x + 1)/sqrt(3)) (the integral of x/(1 - x^3)), with
// -ln|1 - x| written through 1 - x^3 = (1 - x0^3) exp(-w): finite and exact
// to rounding at any w.
// The two formulas in the scaled speeds, Vs and x0 = V0/Vs given: the speed
// at w, and the duration to the scaled speed x reached at w. A caller that
// needs both at many w (the Newton iteration below) computes Vs and each
// speed once.
template <typename T>
T BoundarySpeedFromScaled(const T& Vs, const T& x0, const T& w) {
  using std::cbrt;
  using std::expm1;
  const T x0_cubed = x0 * x0 * x0;
  return Vs * cbrt(x0_cubed - (1.0 - x0_cubed) * expm1(-w));
}

template <typename T, typename U>
T BoundaryDurationFromScaled(const U& a, const T& Vs, const T& x0, const T& x, const T& w) {
  using std::atan;
  using std::log1p;
  const T dx = x - x0;
  const double root3 = std::sqrt(3.0);
  const T sum = w + 1.5 * log1p(dx * (x + x0 + 1.0) / (x0 * x0 + x0 + 1.0)) -
                root3 * atan(root3 * dx / (2.0 * x * x0 + x + x0 + 2.0));
  return sum / (3.0 * a * Vs);
}

template <typename T, typename U>
T BoundarySpeedAtScaledDistance(const U& a, const T& sigma, const T& V0, const T& w) {
  const T Vs = AerobicSteadySpeed(a, sigma);
  return BoundarySpeedFromScaled(Vs, T(V0 / Vs), w);
}

template <typename T, typename U>
T BoundaryDurationAtScaledDistance(const U& a, const T& sigma, const T& V0, const T& w) {
  const T Vs = AerobicSteadySpeed(a, sigma);
  const T x0 = V0 / Vs;
  const T x = BoundarySpeedFromScaled(Vs, x0, w) / Vs;
  return BoundaryDurationFromScaled(a, Vs, x0, x, w);
}

// Distance swum on the boundary arc from V0 to V1:
// D = w/(3a), w = -log1p((x0^3 - x1^3)/(1 - x0^3)).
template <typename T, typename U>
T BoundaryDistanceToSpeed(const U& a, const T& sigma, const T& V0, const T& V1) {
  using std::log1p;
  const T Vs = AerobicSteadySpeed(a, sigma);
  const T x0 = V0 / Vs;
  const T x1 = V1 / Vs;
  const T cube_gap = (x0 - x1) * (x0 * x0 + x0 * x1 + x1 * x1);  // x0^3 - x1^3
  return -log1p(cube_gap / (1.0 - x0 * x0 * x0)) / (3.0 * a);
}

// Duration of the boundary arc from V0 to V1.
template <typename T, typename U>
T BoundaryDurationToSpeed(const U& a, const T& sigma, const T& V0, const T& V1) {
  const T w = 3.0 * a * BoundaryDistanceToSpeed(a, sigma, V0, V1);
  return BoundaryDurationAtScaledDistance(a, sigma, V0, w);
}

// Speed after the distance d >= 0 on the boundary arc from V0.
template <typename T, typename U>
T BoundarySpeedAfterDistance(const U& a, const T& sigma, const T& V0, const T& d) {
  return BoundarySpeedAtScaledDistance(a, sigma, V0, T(3.0 * a * d));
}

// Duration of the boundary arc from V0 that swims the distance d.
template <typename T, typename U>
T BoundaryDurationToDistance(const U& a, const T& sigma, const T& V0, const T& d) {
  return BoundaryDurationAtScaledDistance(a, sigma, V0, T(3.0 * a * d));
}

// Distance swum on the boundary arc from V0 in the duration tau >= 0. The
// duration has no closed-form inverse: Newton on it in w (dt/dw =
// 1/(3*a*V)) in double, for the scaled distance w = 3*a*D; then
// (BoundaryDistanceAfterDuration) one Newton step in T, exact at the
// converged point, to carry the derivatives (implicit function theorem).
//  * The start is the nearer of two bounds on the same side of the root.
//    One is the distance at the arc's first speed, w = 3*a*V0*tau. The other
//    is the duration's limit for x -> 1: 3*a*Vs*tau = w + C(x0), with C(x0)
//    = (3/2) ln(3/(x0^2 + x0 + 1)) - sqrt(3) atan(sqrt(3)(1 - x0)/(3(1 + x0))).
//    Its error falls as exp(-w), so a long arc starts at the root to
//    rounding.
//  * Both bounds lie below the root while the arc accelerates (x0 < 1),
//    where t(w) is concave, and above it while the arc eases down, where
//    t(w) is convex: Newton from there moves monotonically to the root.
inline double BoundaryScaledDistanceAfterDuration(double a, double sigma, double V0, double tau) {
  const double Vs = AerobicSteadySpeed(a, sigma);
  const double x0 = V0 / Vs;
  const double root3 = std::sqrt(3.0);
  const double limit = 1.5 * std::log(3.0 / (x0 * x0 + x0 + 1.0)) -
                       root3 * std::atan(root3 * (1.0 - x0) / (3.0 * (1.0 + x0)));
  const double w_first = 3.0 * a * V0 * tau;
  const double w_limit = 3.0 * a * Vs * tau - limit;
  double w = std::max(0.0, x0 < 1.0 ? std::max(w_first, w_limit) : std::min(w_first, w_limit));
  for (int i = 0; i < 100; ++i) {
    const double V = BoundarySpeedFromScaled(Vs, x0, w);
    const double t = BoundaryDurationFromScaled(a, Vs, x0, V / Vs, w);
    const double step = (t - tau) * 3.0 * a * V;
    w = std::max(0.0, w - step);
    if (!(std::abs(step) > 1e-15 * std::max(1.0, w))) break;
  }
  return w;
}

template <typename T, typename U>
T BoundaryDistanceAfterDuration(const U& a, const T& sigma, const T& V0, const T& tau) {
  const double w = BoundaryScaledDistanceAfterDuration(ScalarValue(a), ScalarValue(sigma),
                                                       ScalarValue(V0), ScalarValue(tau));
  // The step in T: the steady speed and the speed at w once each.
  const T Vs = AerobicSteadySpeed(a, sigma);
  const T x0 = V0 / Vs;
  const T wt = T(w);
  const T V = BoundarySpeedFromScaled(Vs, x0, wt);
  const T t = BoundaryDurationFromScaled(a, Vs, x0, T(V / Vs), wt);
  const T wn = wt - (t - tau) * 3.0 * a * V;
  return wn / (3.0 * a);
}

// d/dV0 of the distance swum on the boundary arc from V0 in a fixed
// duration, given the arc's scaled distance w and end speed x = V/Vs. For
// the autonomous dV/dt = f(V) = sigma/V - a*V^2 a change of V0 moves the
// whole arc, dV(t)/dV0 = f(V(t))/f(V0), so dD/dV0 = (V - V0)/f(V0). With
// x^3 - x0^3 = -(1 - x0^3) expm1(-w) the factor 1 - x0^3 of f(V0) cancels:
//   dD/dV0 = -expm1(-w) x0 / (a Vs (x^2 + x x0 + x0^2)),
// finite and exact to rounding as V0 -> Vs, where both f(V0) and V - V0
// vanish.
inline double BoundaryDistanceStartSensitivity(double a, double Vs, double x0, double x, double w) {
  return -std::expm1(-w) * x0 / (a * Vs * (x * x + x * x0 + x0 * x0));
}

// The boundary arc for a duration tau from V0: the energy spent on
// propulsion is what the supply brings in, sigma*tau (E stays at 0).
template <typename T, typename U>
ArcEnd<T> Boundary(const U& a, const T& sigma, const T& V0, const T& tau) {
  const T D = BoundaryDistanceAfterDuration(a, sigma, V0, tau);
  return ArcEnd<T>{BoundarySpeedAfterDistance(a, sigma, V0, D), D, sigma * tau};
}

}  // namespace swimfit

#endif  // SWIMFIT_MODEL_ARCS_HPP_
