// Optimal control of the model with an aerobic supply sigma > 0 (Keller
// 1973): dV/dt = b*u - a*V^2, dE/dt = sigma - b*u*V, 0 <= u <= 1, and the
// state constraint E >= 0 along the whole race.
//
// The structure, from Pontryagin's principle with a state constraint
// (tests/test_aerobic_optimal.cpp checks it against the unrestricted IPOPT
// transcription of control/transcription.hpp, which assumes none of it):
//  * H = V + lambda1*(b*u - a*V^2) + lambda2*(sigma - b*u*V). While E > 0,
//    dlambda2/dt = -dH/dE = 0, so lambda2 is constant and the singular arc is
//    the paper's: V = Vc, beta = lambda2 = 1/(3*a*Vc^2) (eqs. 24-27 hold
//    unchanged, since sigma does not enter dH/dV). The race opens with full
//    thrust up to Vc.
//  * The energy cannot end unused (more thrust would go farther), so E
//    reaches 0 at some t2 < tf. From then on the constraint E >= 0 binds: a
//    glide would leave the incoming sigma unspent, and any stronger thrust
//    would push E below 0, so the control is the boundary arc E = 0,
//    u = sigma/(b*V) (feasible while V >= sigma/b), with dV/dt = sigma/V -
//    a*V^2, to the finish. With sigma = 0 the boundary arc is the glide, and
//    the structure is the paper's {1,uc,0}.
//  * {1,uc,B} is then one free number, the end t1 of full thrust, or its
//    speed Vc = V(t1): full thrust to Vc, cruise at Vc until E = 0 (the
//    cruise drains a*Vc^3 - sigma > 0, so Vc > Vs = (sigma/a)^(1/3)),
//    boundary arc to tf. D*(tf) = max over t1 of
//        D(t1) = D1(t1) + Vc*tau + DB(Vc, tf - t1 - tau),
//    tau = (E0 + sigma*t1 - b*D1)/(a*Vc^3 - sigma); the optimum sets
//    dD/dt1 = 0 (a root, found to rounding), and the envelope theorem makes
//    dD*/dp = dD/dp at fixed t1 for every parameter p.
//  * At the ends of the t1 interval the structure degenerates: t1 = Tc
//    gives {1,B} (full thrust until E = 0 at the critical time Tc, then the
//    boundary arc), the other end {1,uc} with E(tf) = 0. For tf <= Tc the
//    optimum is {1}.
//  * The boundary arc keeps V between Vc and Vs, so it needs Vs >= sigma/b,
//    which is sigma <= b*Ve: the condition for full thrust to exhaust the
//    store at all. A supply beyond b*Ve pays for full thrust forever, Tc is
//    infinite and the optimum is {1} at every tf.
#ifndef SWIMFIT_CONTROL_AEROBIC_HPP_
#define SWIMFIT_CONTROL_AEROBIC_HPP_

#include <stdexcept>
#include <string>

#include "swimfit/model/arcs.hpp"

namespace swimfit {

// The aerobic model's parameters, per kilogram of swimmer.
struct AerobicParameters {
  double a = 0.32;     // drag coefficient (1/m)
  double b = 0.0;      // maximal propulsive force (N/kg)
  double E0 = 0.0;     // anaerobic store (J/kg)
  double sigma = 0.0;  // aerobic supply (W/kg); 0 is Wang & Wang
};

// The optimum of the aerobic model at tf.
struct AerobicSolution {
  // "1", "1,B", "1,uc,B" ("B": the boundary arc E = 0); from a start speed
  // above the cruise speed "0,uc,B" (a glide down to Vc first) or "uc,B".
  std::string structure;
  double tf = 0.0;
  double V0 = 0.0;           // speed at the start (m/s)
  bool glide_first = false;  // the first arc is a glide, not full thrust
  bool cruise = false;       // the structure has a cruise uc
  bool closing = false;      // it ends with the boundary arc (B, or 0 when sigma = 0)
  double distance = 0.0;     // D*(tf) (m)
  double t1 = 0.0;           // end of the first arc: full thrust, or the opening glide (s)
  double first_arc = 0.0;    // its signed duration s of CruiseBoundaryDistance (s)
  double t2 = 0.0;           // E reaches 0: start of the boundary arc (s; tf if never)
  double Vc = 0.0;           // cruise speed, or the speed at t1 when there is no cruise (m/s)
  double V_end = 0.0;        // speed at tf (m/s)
  double energy_left = 0.0;  // E(tf) (J/kg)
  // The critical time of its parameters (AerobicCriticalTime): where a
  // refinement at nearby parameters starts its own.
  double Tc = 0.0;
};

// Critical time: when full thrust from the speed V0 has spent the store,
// E0 + sigma*t = b*D1(t). +infinity when full thrust never exhausts it
// (sigma >= b*Ve).
double AerobicCriticalTime(const AerobicParameters& p, double V0 = 0.0);

// D of {1,uc,B} at tf from the speed V0, as a function of the first arc's
// signed duration s: full thrust for s >= 0 (to Vc = V(s) >= V0), a glide
// for -s when s < 0 (to Vc < V0, for a swimmer who enters the race faster
// than she can cruise: after a dive or a push-off). Then cruise at Vc until
// E = 0, boundary arc to tf (a glide when sigma = 0). In s rather than Vc
// because Vc -> Ve makes s(Vc) ill-conditioned while V(s) never is. Needs
// Vc > Vs, and the first arc plus the cruise within tf. Templated for Jets in
// every argument.
template <typename T, typename A>
T CruiseBoundaryDistance(const A& a, const T& b, const T& E0, const T& sigma, const T& tf,
                         const T& s, const T& V0 = T(0.0)) {
  T D1, Vc, E1, duration;
  if (ScalarValue(s) >= 0.0) {
    const ArcEnd<T> full = FullThrust(a, b, V0, s);
    D1 = full.D;
    Vc = full.V;
    E1 = E0 + sigma * s - b * full.D;
    duration = s;
  } else {
    const ArcEnd<T> glide = Glide(a, V0, T(-s));
    D1 = glide.D;
    Vc = glide.V;
    E1 = E0 - sigma * s;  // nothing spent, the supply comes in
    duration = -s;
  }
  const T tau = E1 / (CruisePower(a, Vc) - sigma);
  const T g = tf - duration - tau;
  const T closing =
      ScalarValue(sigma) > 0.0 ? BoundaryDistanceAfterDuration(a, sigma, Vc, g) : Glide(a, Vc, g).D;
  return D1 + Vc * tau + closing;
}

// dD/ds of CruiseBoundaryDistance, in closed form (the chain rule through
// the first arc, the cruise's length and the closing arc's start speed and
// duration; BoundaryDistanceStartSensitivity for the last): the slope whose
// root is the optimal first arc, in two thirds of a Jet's time (measured).
double CruiseBoundaryDistanceSlope(const AerobicParameters& p, double tf, double s,
                                   double V0 = 0.0);

// D*(tf) and its structure, from the speed V0 at t = 0 (0: from rest, the
// paper's race). Throws std::invalid_argument unless a > 0, b > 0, E0 >= 0,
// sigma >= 0, tf > 0, 0 <= V0 < Ve, all finite.
AerobicSolution SolveAerobic(const AerobicParameters& p, double tf, double V0 = 0.0);

// The optimum at tf nearest `near` (a solution at nearby parameters or
// tf): the local maximum of D over the first arc, uphill from near's, in a
// few evaluations instead of SolveAerobic's scan of the whole family. For
// continuation along a fit or a root search, whose end point the caller
// confirms with SolveAerobic, as the paper's fits do. Throws as SolveAerobic.
AerobicSolution RefineAerobic(const AerobicParameters& p, double tf, double V0,
                              const AerobicSolution& near);

// Store left after full thrust from rest for t: E0 + sigma*t - b*D1(t).
template <typename T, typename A>
T FullThrustStore(const A& a, const T& b, const T& E0, const T& sigma, const T& t,
                  const T& V0 = T(0.0)) {
  return E0 + sigma * t - b * FullThrust(a, b, V0, t).D;
}

// D*(tf) of a solved optimum `s`, re-evaluated with Jets in b, E0, sigma and
// tf (and in a, when the drag is fitted too; a double holds it fixed), for
// exact derivatives of the optimal distance:
//  * {1,uc,B}, {1,uc,0}: at the optimal t1 held fixed (the envelope theorem);
//  * {1,B}, {1,0}: t1 is the critical time, carried by one Newton step on
//    FullThrustStore(t1) = 0 from the solved value (the implicit function
//    theorem), which leaves the cruise of zero length to first order;
//  * {1,uc}: t1 where t1 + tau = tf, by one Newton step likewise;
//  * {1}: full thrust for tf.
// The constraint that pins the first arc of a degenerate optimum, g(t1) = 0:
// for {1,B} the store is empty at t1; for {1,uc} and {0,uc} the first arc
// and the cruise fill tf.
template <typename T, typename A>
T FirstArcConstraint(const AerobicSolution& s, const A& a, const T& b, const T& E0, const T& sigma,
                     const T& tf, const T& t1) {
  const T V0(s.V0);
  if (s.closing) return FullThrustStore(a, b, E0, sigma, t1, V0);
  if (!s.glide_first) {
    const ArcEnd<T> full = FullThrust(a, b, V0, t1);
    return t1 + FullThrustStore(a, b, E0, sigma, t1, V0) / (CruisePower(a, full.V) - sigma) - tf;
  }
  const ArcEnd<T> glide = Glide(a, V0, t1);
  return t1 + (E0 + sigma * t1) / (CruisePower(a, glide.V) - sigma) - tf;
}

// dg/dt1 of FirstArcConstraint at the solved t1 (by a Jet, in aerobic.cpp).
double FirstArcConstraintSlope(const AerobicSolution& s, double a, double b, double E0,
                               double sigma, double tf);

template <typename T, typename A>
T AerobicOptimalDistance(const AerobicSolution& s, const A& a, const T& b, const T& E0,
                         const T& sigma, const T& tf) {
  const T V0(s.V0);
  if (!s.cruise && !s.closing) return FullThrust(a, b, V0, tf).D;  // {1}
  const T s1 = T(s.glide_first ? -s.t1 : s.t1);                    // the signed first arc
  if (s.cruise && s.closing) return CruiseBoundaryDistance(a, b, E0, sigma, tf, s1, V0);
  // One Newton step on the constraint that pins t1, from its solved value.
  const double slope = FirstArcConstraintSlope(s, ScalarValue(a), ScalarValue(b), ScalarValue(E0),
                                               ScalarValue(sigma), ScalarValue(tf));
  const T t1 = T(s.t1) - FirstArcConstraint(s, a, b, E0, sigma, tf, T(s.t1)) / slope;
  if (s.closing) return CruiseBoundaryDistance(a, b, E0, sigma, tf, t1, V0);
  const ArcEnd<T> first = s.glide_first ? Glide(a, V0, t1) : FullThrust(a, b, V0, t1);
  return first.D + first.V * (tf - t1);
}

// When the optimum `s` (of parameters p) passes the distance x (0 <= x <=
// s.distance): the inverse of its D(t), arc by arc, each in closed form.
// Throws std::invalid_argument for x outside [0, s.distance].
double AerobicTimeAtDistance(const AerobicParameters& p, const AerobicSolution& s, double x);

// What AerobicMinimumTime throws when the parameters swim the distance
// slower than any swimmer races it (kMeanRaceSpeedRange.lo on average):
// their store and supply carry the swimmer too little of the way. Without
// a supply the optimum spreads the store over the race, a*V^2*d = E0, so
// that the time grows like sqrt(a*d^3/E0): 1800 s for 100 m on 0.1 J/kg.
class SlowerThanAnySwimmer : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Minimum time to swim `distance` (m) from the speed V0: the tf with D*(tf) =
// distance (D* rises with tf). Throws std::invalid_argument as SolveAerobic,
// or for a distance that is not positive and finite, and
// SlowerThanAnySwimmer.
double AerobicMinimumTime(const AerobicParameters& p, double distance, double V0 = 0.0);
// The same root searched from `near`, the global optimum of these
// parameters from V0 at a time near it (SolveAerobic(p, near.tf, V0)): a
// fit's race at its record time. Fewer steps, and the same root to its
// rounding; the root is confirmed by a global solve either way.
double AerobicMinimumTime(const AerobicParameters& p, double distance, double V0,
                          const AerobicSolution& near);

}  // namespace swimfit

#endif  // SWIMFIT_CONTROL_AEROBIC_HPP_
