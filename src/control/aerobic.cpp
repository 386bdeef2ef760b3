#include "swimfit/control/aerobic.hpp"

#include <ceres/jet.h>

#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "swimfit/control/optimal.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/text.hpp"

namespace swimfit {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// A cruise force this close to 1 is full thrust.
constexpr double kFullThrustForce = 1e-9;
// Two optima of one race whose distances differ by less than this (relative)
// are the same optimum, reached by different root searches.
constexpr double kSameOptimum = 1e-12;

// Roots to the last bits: toms748 on a bracket where f changes sign.
// With f(lo) and f(hi) given, where the caller has them already.
template <typename F>
double Root(F f, double lo, double hi, double f_lo, double f_hi) {
  std::uintmax_t iterations = 200;
  const auto [x0, x1] = boost::math::tools::toms748_solve(
      f, lo, hi, f_lo, f_hi, boost::math::tools::eps_tolerance<double>(52), iterations);
  return 0.5 * (x0 + x1);
}

template <typename F>
double Root(F f, double lo, double hi) {
  return Root(f, lo, hi, f(lo), f(hi));
}

// Store left after full thrust from V0 for t seconds.
double StoreAfterFullThrust(const AerobicParameters& p, double t, double V0) {
  return FullThrustStore<double>(p.a, p.b, p.E0, p.sigma, t, V0);
}

// The first arc (signed duration s: full thrust for s >= 0, glide for -s),
// then cruise at its end speed until E = 0: the time that takes.
double TimeToExhaust(const AerobicParameters& p, double s, double V0) {
  if (s >= 0.0) {
    const double Vc = FullThrust(p.a, p.b, V0, s).V;
    return s + StoreAfterFullThrust(p, s, V0) / (CruisePower(p.a, Vc) - p.sigma);
  }
  const double Vc = Glide(p.a, V0, -s).V;
  return -s + (p.E0 - p.sigma * s) / (CruisePower(p.a, Vc) - p.sigma);
}

double Distance(const AerobicParameters& p, double tf, double s, double V0) {
  return CruiseBoundaryDistance<double>(p.a, p.b, p.E0, p.sigma, tf, s, V0);
}

// The closing arc from V0 for the duration g: the boundary arc, or the glide
// when sigma = 0. Distance and end speed.
std::pair<double, double> ClosingArc(const AerobicParameters& p, double V0, double g) {
  if (p.sigma > 0.0) {
    const double D = BoundaryDistanceAfterDuration(p.a, p.sigma, V0, g);
    return {D, BoundarySpeedAfterDistance(p.a, p.sigma, V0, D)};
  }
  const ArcEnd<double> glide = Glide(p.a, V0, g);
  return {glide.D, glide.V};
}

// The best s of D(s) on [lo, hi]: the best stationary point, or an end. The
// slope is scanned first so that a second stationary point cannot be missed:
// at kScan even steps, and within the first step at steps that halve
// towards lo, kHalvings times. For a store that lasts a long time at full
// thrust (Tc of minutes) beside a speed reached in seconds, the maximum lies
// within the first even step, where the slope falls through 0 and rises
// back to 0 within rounding (D flat beyond it): the even steps alone see no
// sign change there, and miss the maximum by up to 1e-4 of D.
void BestOnInterval(const AerobicParameters& p, double tf, double V0, double lo, double hi,
                    double* best_s, double* best_D) {
  constexpr int kScan = 32;
  constexpr int kHalvings = 10;
  const auto consider = [&](double s) {
    const double D = Distance(p, tf, s, V0);
    if (D > *best_D) {
      *best_D = D;
      *best_s = s;
    }
  };
  consider(lo);
  consider(hi);
  double s_prev = lo;
  double slope_prev = CruiseBoundaryDistanceSlope(p, tf, lo, V0);
  const double step = (hi - lo) / kScan;
  for (int i = -kHalvings; i <= kScan; ++i) {
    const double s = i == kScan ? hi
                     : i <= 0   ? lo + std::ldexp(step, i - 1)
                                : lo + (hi - lo) * i / kScan;
    if (!(s > s_prev)) continue;
    const double slope = CruiseBoundaryDistanceSlope(p, tf, s, V0);
    if (slope_prev > 0.0 && slope <= 0.0) {
      consider(Root([&](double x) { return CruiseBoundaryDistanceSlope(p, tf, x, V0); }, s_prev, s,
                    slope_prev, slope));
    }
    s_prev = s;
    slope_prev = slope;
  }
}

}  // namespace

double CruiseBoundaryDistanceSlope(const AerobicParameters& p, double tf, double s, double V0) {
  const double a = p.a, b = p.b, sigma = p.sigma;
  // The first arc: its end speed Vc and store E1, and their rates in s.
  double Vc = 0.0, E1 = 0.0, Vc_s = 0.0, D1_s = 0.0, E1_s = 0.0, duration_s = 0.0;
  if (s >= 0.0) {
    const ArcEnd<double> full = FullThrust(a, b, V0, s);
    Vc = full.V;
    E1 = p.E0 + sigma * s - b * full.D;
    Vc_s = b - a * Vc * Vc;  // eq. 2 at u = 1
    D1_s = Vc;
    E1_s = sigma - b * Vc;
    duration_s = 1.0;
  } else {
    const ArcEnd<double> glide = Glide(a, V0, -s);
    Vc = glide.V;
    E1 = p.E0 - sigma * s;
    Vc_s = a * Vc * Vc;  // the glide's deceleration, run backwards
    D1_s = -Vc;
    E1_s = -sigma;
    duration_s = -1.0;
  }
  // The cruise until E = 0, and what is left of tf for the closing arc.
  const double P = CruisePower(a, Vc) - sigma;
  const double tau = E1 / P;
  const double tau_s = (E1_s - tau * 3.0 * a * Vc * Vc * Vc_s) / P;
  const double g = tf - std::abs(s) - tau;
  const double g_s = -duration_s - tau_s;
  // The closing arc's distance in its start speed and its duration.
  double V_end = 0.0, closing_V = 0.0;
  if (sigma > 0.0) {
    const double Vs = AerobicSteadySpeed(a, sigma);
    const double x0 = Vc / Vs;
    const double w = BoundaryScaledDistanceAfterDuration(a, sigma, Vc, g);
    const double x = BoundarySpeedFromScaled(Vs, x0, w) / Vs;
    V_end = Vs * x;
    closing_V = BoundaryDistanceStartSensitivity(a, Vs, x0, x, w);
  } else {  // the glide: D = log1p(a*Vc*g)/a
    const double q = 1.0 + a * Vc * g;
    V_end = Vc / q;
    closing_V = g / q;
  }
  return D1_s + Vc_s * tau + Vc * tau_s + closing_V * Vc_s + V_end * g_s;
}

namespace {

// Where the store can start to fall for good under full thrust: the time
// of the speed V = sigma/b, before which b*V < sigma refills it. The
// critical time lies after it, unless the store is empty there already
// (`empty`) or never runs out (`never`).
struct CriticalBracket {
  double lo = 0.0;
  bool never = false;
  bool empty = false;
};

CriticalBracket CriticalTimeBracket(const AerobicParameters& p, double V0) {
  CriticalBracket c;
  const double Ve = TerminalSpeed(p.a, p.b);
  if (p.sigma >= p.b * Ve) {
    c.never = true;
    return c;
  }
  c.lo = p.sigma > p.b * V0 ? FullThrustDurationToSpeed(p.a, p.b, V0, p.sigma / p.b) : 0.0;
  // sigma/b within rounding of Ve: full thrust reaches the speed at which
  // the store starts to fall only in the limit (NaN or infinity here).
  if (!std::isfinite(c.lo)) {
    c.never = true;
    return c;
  }
  c.empty = !(StoreAfterFullThrust(p, c.lo, V0) > 0.0);
  return c;
}

double CriticalTimeAfter(const AerobicParameters& p, double V0, const CriticalBracket& c) {
  if (c.never) return kInfinity;
  if (c.empty) return c.lo;
  double hi = std::max(2.0 * c.lo, 1.0);
  double store_hi = StoreAfterFullThrust(p, hi, V0);
  while (store_hi > 0.0) {
    hi *= 2.0;
    store_hi = StoreAfterFullThrust(p, hi, V0);
  }
  // With sigma within rounding of b*Ve the store falls by less than its own
  // rounding: it runs on until sigma*t or b*D overflows (NaN, -infinity),
  // never out.
  if (!(store_hi <= 0.0) || !std::isfinite(store_hi)) return kInfinity;
  return Root([&](double t) { return StoreAfterFullThrust(p, t, V0); }, c.lo, hi,
              StoreAfterFullThrust(p, c.lo, V0), store_hi);
}

// The critical time by Newton's method from `start`, the critical time at
// nearby parameters (a refinement's). Beyond lo the store f(t) = E0 +
// sigma*t - b*D1(t) falls and is concave (f' = sigma - b*V < 0, f'' =
// -b*dV/dt < 0), so after the first step every iterate lies beyond the root
// and falls to it monotonically: two or three full-thrust arcs where the
// bracketing search takes a dozen. The steps end at rounding: one below
// 4 eps of t, or, from the third on, one no smaller than the step before
// (where sigma nears b*Ve the store loses its digits to cancellation, and
// the steps stall at its noise). Any other start, or no convergence in
// kCriticalNewtonSteps, falls back on the bracketing search.
constexpr int kCriticalNewtonSteps = 12;

double CriticalTimeFrom(const AerobicParameters& p, double V0, double start) {
  const CriticalBracket c = CriticalTimeBracket(p, V0);
  if (c.never || c.empty || !(start > c.lo) || !std::isfinite(start)) {
    return CriticalTimeAfter(p, V0, c);
  }
  double t = start;
  double last_step = kInfinity;
  for (int i = 0; i < kCriticalNewtonSteps; ++i) {
    const ArcEnd<double> full = FullThrust(p.a, p.b, V0, t);
    const double store = p.E0 + p.sigma * t - p.b * full.D;
    const double rate = p.sigma - p.b * full.V;
    if (!(rate < 0.0)) break;
    const double step = store / rate;
    const double next = t - step;
    if (!(next > c.lo) || !std::isfinite(next)) break;
    if (std::abs(step) <= 4.0 * std::numeric_limits<double>::epsilon() * next ||
        (i >= 2 && std::abs(step) >= std::abs(last_step))) {
      return next;
    }
    last_step = step;
    t = next;
  }
  return CriticalTimeAfter(p, V0, c);
}

}  // namespace

double AerobicCriticalTime(const AerobicParameters& p, double V0) {
  return CriticalTimeAfter(p, V0, CriticalTimeBracket(p, V0));
}

namespace {

void RequireValid(const AerobicParameters& p, double tf, double V0) {
  if (!(p.a > 0.0) || !(p.b > 0.0) || !(p.E0 >= 0.0) || !(p.sigma >= 0.0) || !(tf > 0.0) ||
      !(V0 >= 0.0) || !std::isfinite(p.a + p.b + p.E0 + p.sigma + tf + V0) ||
      !(V0 < TerminalSpeed(p.a, p.b))) {
    throw std::invalid_argument(
        "aerobic optimum: needs a > 0, b > 0, E0 >= 0, sigma >= 0, tf > 0, 0 <= V0 < Ve");
  }
}

// Where the first arc's signed duration s of {1,uc,B} may lie at tf: from
// s_min, the shortest first arc whose cruise still exhausts the store by tf
// (the longest glide that does, before a start speed above Vs), to Tc. No
// family (`exists` false) when the store lasts the race (tf <= Tc: {1}) or
// runs out before full thrust reaches Vs (s = Tc alone: {1,B}).
struct Family {
  double Tc = 0.0;
  bool exists = false;
  double s_Vs = 0.0;
  double s_min = 0.0;
};

// Tc: AerobicCriticalTime(p, V0), which does not depend on tf (a caller
// that moves tf alone computes it once). FamilyEnds finds whether the
// family exists and s_Vs, the first arc that ends at Vs (below which no
// cruise drains the store); FamilyLowerEnd then s_min, by a root search.
Family FamilyEnds(const AerobicParameters& p, double tf, double V0, double Tc) {
  Family f;
  f.Tc = Tc;
  if (tf <= f.Tc) return f;
  // The cruise must be faster than Vs to drain the store. t1 + tau falls
  // along s, from +infinity at s(Vs) to Tc at s = Tc.
  const double Vs = p.sigma > 0.0 ? AerobicSteadySpeed(p.a, p.sigma) : 0.0;
  f.s_Vs = V0 > Vs ? -GlideDurationToSpeed(p.a, V0, std::max(Vs, 1e-300 * V0))
                   : FullThrustDurationToSpeed(p.a, p.b, V0, Vs);
  // When the store runs out before full thrust reaches Vs (a small E0 beside
  // the supply), no cruise can drain it, for a cruise at or below Vs refills
  // it: the family is the one member s = Tc, full thrust until E = 0 and then
  // the boundary arc, which speeds up towards Vs: {1,B}.
  f.exists = f.s_Vs < f.Tc;
  return f;
}

double FamilyLowerEnd(const AerobicParameters& p, double tf, double V0, const Family& f) {
  // The first arc and the cruise take at least |s|, so s_min >= -tf: below
  // s_Vs only where that lies further out, as it does without a supply from
  // a moving start (s_Vs is then the glide to 1e-300 of V0, some 1e300 s,
  // and the time to exhaust the store from there overflows).
  const double floor = std::max(f.s_Vs, -tf);
  // tf a few rounding steps above Tc: the time to exhaust the store at Tc
  // itself can round above tf, and the family is its end alone.
  if (!(TimeToExhaust(p, f.Tc, V0) < tf)) return f.Tc;
  double lo = f.Tc;
  double gap = f.Tc - floor;
  do {
    gap *= 0.5;
    lo = floor + gap;
  } while (TimeToExhaust(p, lo, V0) <= tf && gap > 1e-300);
  return Root([&](double x) { return TimeToExhaust(p, x, V0) - tf; }, lo, f.Tc);
}

Family FamilyAt(const AerobicParameters& p, double tf, double V0, double Tc) {
  Family f = FamilyEnds(p, tf, V0, Tc);
  if (f.exists) f.s_min = FamilyLowerEnd(p, tf, V0, f);
  return f;
}

// The optimum of the family at the first arc best_s (Tc when there is no
// family), its structure named.
AerobicSolution Assemble(const AerobicParameters& p, double tf, double V0, double Tc,
                         double best_s) {
  AerobicSolution s;
  s.tf = tf;
  s.V0 = V0;
  s.Tc = Tc;
  if (tf <= Tc) {  // {1}: the store lasts the whole race
    const ArcEnd<double> full = FullThrust(p.a, p.b, V0, tf);
    s.structure = "1";
    s.distance = full.D;
    s.t1 = s.t2 = tf;
    s.first_arc = tf;
    s.Vc = s.V_end = full.V;
    s.energy_left = StoreAfterFullThrust(p, tf, V0);
    return s;
  }
  s.first_arc = best_s;
  s.glide_first = best_s < 0.0;
  const ArcEnd<double> first =
      s.glide_first ? Glide(p.a, V0, -best_s) : FullThrust(p.a, p.b, V0, best_s);
  s.t1 = std::abs(best_s);
  s.Vc = first.V;
  s.t2 = best_s < Tc ? std::min(TimeToExhaust(p, best_s, V0), tf) : Tc;
  const auto [D_closing, V_end] = ClosingArc(p, s.Vc, tf - s.t2);
  s.distance = first.D + s.Vc * (s.t2 - s.t1) + D_closing;
  s.V_end = V_end;
  // As in the paper solver: arcs shorter than its collapse tolerance do not
  // count, and a cruise at Ve to rounding (uc = 1) is full thrust.
  const double collapse = SolverOptions{}.collapse_tolerance;
  s.cruise = s.t2 - s.t1 >= collapse && CruiseForce(p.a, p.b, s.Vc) < 1.0 - kFullThrustForce;
  s.closing = tf - s.t2 >= collapse;
  const bool opening = s.t1 >= collapse || !s.cruise;
  if (!s.cruise) s.t1 = s.t2;
  std::string structure = opening ? (s.glide_first ? "0" : "1") : "";
  if (s.cruise) structure += structure.empty() ? "uc" : ",uc";
  if (s.closing) structure += p.sigma > 0.0 ? ",B" : ",0";
  s.structure = structure;
  s.energy_left = 0.0;
  return s;
}

// The lower end of the first arc's interval: known (`lo`), or on the full-
// thrust side of a family found by FamilyEnds alone, max(s_min, 0), which
// is searched for only when a step reaches below it. A refinement that
// climbs away from it (the optimum inside the family, as in a fit) then
// spends no root search on it.
class LowerEnd {
 public:
  explicit LowerEnd(double lo) : lo_(lo), known_(true) {}
  LowerEnd(const AerobicParameters& p, double tf, double V0, const Family& f)
      : p_(&p), tf_(tf), V0_(V0), f_(f), known_(false) {}

  // x at or above the lower end: when the end is not known, by the time
  // the first arc and the cruise to E = 0 take (TimeToExhaust, which falls
  // along s), at most tf.
  bool Admits(double x) const {
    if (known_) return x >= lo_;
    if (!(x >= 0.0) || (f_.s_Vs >= 0.0 && !(x > f_.s_Vs))) return false;
    return TimeToExhaust(*p_, x, V0_) <= tf_;
  }
  double Value() const {
    if (!known_) {
      lo_ = std::max(FamilyLowerEnd(*p_, tf_, V0_, f_), 0.0);
      known_ = true;
    }
    return lo_;
  }
  // x, or the lower end when x lies below it.
  double Clamp(double x) const { return Admits(x) ? x : Value(); }

 private:
  const AerobicParameters* p_ = nullptr;
  double tf_ = 0.0, V0_ = 0.0;
  Family f_;
  mutable double lo_ = 0.0;
  mutable bool known_ = false;
};

// The local maximum of D(s) on [lower, hi] uphill from `from`. A fit or a
// root search moves the optimum a little from call to call, so the slope's
// root is sought first by secant steps from `from` and a point 1e-7 of the
// interval uphill: each step raises the error of a start that close to the
// power 1.6 (the secant's order), and the steps stop where they no longer
// move s, within rounding of the root. Before the slope changes sign a
// step goes at most four times as far as the one before, as the safe search
// does, so that it cannot leap past the nearest maximum. A secant step that
// would go downhill, or leave the bracket of a sign change, a slope that is
// not finite, or kSecantSteps without convergence hand over to the safe
// search: steps that grow fourfold until the slope changes sign (then its
// root by toms748) or an end is reached. The steps are scaled by hi -
// scale_lo, scale_lo at or below the lower end.
constexpr int kSecantSteps = 8;

double LocalBest(const AerobicParameters& p, double tf, double V0, const LowerEnd& lower,
                 double scale_lo, double hi, double from) {
  const auto slope_at = [&](double x) { return CruiseBoundaryDistanceSlope(p, tf, x, V0); };
  // The root of the slope between x and y, where it is f_x and f_y.
  const auto root = [&](double x, double y, double f_x, double f_y) {
    return x < y ? Root(slope_at, x, y, f_x, f_y) : Root(slope_at, y, x, f_y, f_x);
  };
  // x within [lower, hi].
  const auto within = [&](double x) { return x >= hi ? hi : lower.Clamp(x); };
  double s = within(from);
  double slope = slope_at(s);
  if (slope == 0.0) return s;
  const double direction = slope > 0.0 ? 1.0 : -1.0;
  const double scale = hi - scale_lo;
  // The uphill point (s, slope) furthest along, and past the root, once a
  // step crosses it, the downhill one (b, slope_b).
  bool crossed = false;
  double b = 0.0, slope_b = 0.0;
  double x0 = s, f0 = slope;
  double x1 = within(s + direction * 1e-7 * scale);
  if (x1 == s) return s;  // at the end it climbs towards
  double f1 = slope_at(x1);
  for (int i = 0;; ++i) {
    if (f1 == 0.0) return x1;
    if (!std::isfinite(f1)) break;
    if (direction * f1 > 0.0) {
      s = x1;
      slope = f1;
    } else {
      crossed = true;
      b = x1;
      slope_b = f1;
    }
    if (i == kSecantSteps) break;
    double x = x1 - f1 * (x1 - x0) / (f1 - f0);
    if (!std::isfinite(x)) break;
    if (crossed) {
      if (!(std::min(s, b) < x && x < std::max(s, b))) break;
    } else {
      if (!(direction * (x - s) > 0.0)) break;
      x = within(std::clamp(x, s - 4.0 * std::abs(x1 - x0), s + 4.0 * std::abs(x1 - x0)));
      if (x == s) return s;  // at the end, still uphill
    }
    if (std::abs(x - x1) <= 4.0 * std::numeric_limits<double>::epsilon() * std::abs(x)) {
      return x;
    }
    const double fx = slope_at(x);
    x0 = x1;
    f0 = f1;
    x1 = x;
    f1 = fx;
  }
  if (crossed) return root(s, b, slope, slope_b);
  double step = 1e-3 * scale;
  for (;;) {
    const double next = within(s + direction * step);
    if (next == s) return s;  // at the end it climbs towards
    const double next_slope = slope_at(next);
    if (!std::isfinite(next_slope)) {
      throw std::invalid_argument("aerobic optimum: the distance's slope is not finite");
    }
    if (direction * next_slope <= 0.0) return root(s, next, slope, next_slope);
    s = next;
    slope = next_slope;
    step *= 4.0;
  }
}

// SolveAerobic and RefineAerobic with the critical time Tc given.
AerobicSolution SolveAt(const AerobicParameters& p, double tf, double V0, double Tc) {
  const Family f = FamilyAt(p, tf, V0, Tc);
  double best_s = f.Tc;
  if (f.exists) {
    // D(s) on [s_min, Tc]; the glide and the full-thrust families
    // separately, as D may have a kink at s = 0 where they meet.
    double best_D = Distance(p, tf, f.Tc, V0);
    if (f.s_min < 0.0) {
      BestOnInterval(p, tf, V0, f.s_min, 0.0, &best_s, &best_D);
      BestOnInterval(p, tf, V0, 0.0, f.Tc, &best_s, &best_D);
    } else {
      BestOnInterval(p, tf, V0, f.s_min, f.Tc, &best_s, &best_D);
    }
  }
  return Assemble(p, tf, V0, f.Tc, best_s);
}

AerobicSolution RefineAt(const AerobicParameters& p, double tf, double V0, double Tc,
                         const AerobicSolution& near) {
  const double from = near.first_arc;
  double best_s = Tc;
  if (from >= 0.0) {
    // On the full-thrust side, s_min only if a step reaches it.
    const Family f = FamilyEnds(p, tf, V0, Tc);
    if (f.exists) {
      best_s = LocalBest(p, tf, V0, LowerEnd(p, tf, V0, f), std::max(f.s_Vs, 0.0), f.Tc, from);
    }
  } else {
    const Family f = FamilyAt(p, tf, V0, Tc);
    if (f.exists) {
      // On the side of the kink at s = 0 that `near` lies on.
      const bool glide = f.s_min < 0.0;
      const double lo = glide ? f.s_min : std::max(f.s_min, 0.0);
      best_s = LocalBest(p, tf, V0, LowerEnd(lo), lo, glide ? 0.0 : f.Tc, from);
    }
  }
  return Assemble(p, tf, V0, Tc, best_s);
}

}  // namespace

AerobicSolution SolveAerobic(const AerobicParameters& p, double tf, double V0) {
  RequireValid(p, tf, V0);
  return SolveAt(p, tf, V0, AerobicCriticalTime(p, V0));
}

AerobicSolution RefineAerobic(const AerobicParameters& p, double tf, double V0,
                              const AerobicSolution& near) {
  RequireValid(p, tf, V0);
  const double Tc = near.V0 == V0 ? CriticalTimeFrom(p, V0, near.Tc) : AerobicCriticalTime(p, V0);
  return RefineAt(p, tf, V0, Tc, near);
}

namespace {

// A bracket of the root a rounding wide closes on one where D there is
// this close to the distance (relative); a jump of D between two branches
// of local optima leaves it far from it.
constexpr double kClosedOnARoot = 1e-12;

// AerobicMinimumTime, its Newton steps from `start` (the global optimum at
// start->tf) or, without one, from full thrust's time.
double MinimumTime(const AerobicParameters& p, double distance, double V0,
                   const AerobicSolution* start) {
  if (!(distance > 0.0) || !std::isfinite(distance)) {
    throw std::invalid_argument("aerobic minimum time: the distance must be positive");
  }
  // Full thrust is the fastest any control can go: its time is a lower
  // bound. From there Newton on D*(tf) = distance, with the exact slope
  // dD*/dtf = V(tf): the Hamiltonian at the free end, where the store term
  // sigma - b*u*V vanishes on every closing arc (on B, u = sigma/(b*V); on
  // the glide, u = 0 and sigma = 0; on {1} the store's costate is 0). Each
  // step is kept inside the bracket [lo, hi] of the root, or bisects it.
  // (The steady energy balance, a*v^3 = sigma + (E0 + V0^2/2)*v/d, bounds
  // the time from below too, and closer; but a first global solve there
  // costs more than the Newton steps it saves.)
  const double full_thrust = FullThrustDurationToDistance(p.a, p.b, V0, distance);
  // A root beyond the slowest race anyone swims is no race.
  const double horizon = distance / kMeanRaceSpeedRange.lo;
  const auto beyond_horizon = [] {
    return SlowerThanAnySwimmer(
        "with these parameters the race is slower than any swimmer's, below " +
        FormatNumber(kMeanRaceSpeedRange.lo) +
        " m/s on average: the store and the supply carry the swimmer too little of the way");
  };
  if (!(full_thrust <= horizon)) throw beyond_horizon();
  AerobicSolution first;
  double Tc = 0.0;
  if (start != nullptr) {
    RequireValid(p, start->tf, V0);
    if (!(start->V0 == V0)) {
      throw std::invalid_argument("aerobic minimum time: the nearby optimum starts elsewhere");
    }
    first = *start;
    Tc = start->Tc;
    // Full thrust to the distance while the store lasts (to Tc) is the
    // optimum of its own time, which reaches the distance.
    if (!(full_thrust > Tc)) return full_thrust;
  } else {
    first = SolveAerobic(p, full_thrust, V0);  // checks p and V0
    Tc = AerobicCriticalTime(p, V0);
    if (!(first.distance < distance)) return full_thrust;
  }
  // The steps move tf a little at a time, so each refines the optimum of
  // the step before (continuation); the root is then confirmed by a global
  // solve, and searched again with global solves if that swims farther. The
  // first solve is global: D over the first arc can have two local maxima
  // (one at the end of the family, where the store runs out under full
  // thrust), and a local search from the wrong one stays there. So the
  // continuation's distance can lie below D* at some tf and jump to it at
  // another: the bracket it builds holds D*'s root only if it closes on a
  // root of its own (|excess| at rounding), and its lo says nothing of the
  // horizon. Either doubt hands the search to the global pass, where D* is
  // continuous and rises with tf.
  for (bool continuation : {true, false}) {
    double lo = full_thrust;
    double hi = kInfinity;
    double tf = first.tf;
    AerobicSolution s = first;
    bool converged = false;
    double root = 0.0;
    for (int iteration = 0; iteration < 200; ++iteration) {
      const double excess = s.distance - distance;
      if (excess < 0.0)
        lo = std::max(lo, tf);
      else
        hi = tf;
      if (lo > horizon) {
        if (continuation) break;
        throw beyond_horizon();
      }
      const double step = -excess / s.V_end;
      double next = tf + step;
      if (!(next > lo && next < hi)) next = std::isfinite(hi) ? 0.5 * (lo + hi) : 2.0 * lo;
      // Converged once the Newton step reaches rounding, or the bracket closes.
      if (std::abs(step) <= 1e-15 * tf) {
        root = tf + step;
        converged = true;
        break;
      }
      if (hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * lo) {
        if (continuation && !(std::abs(excess) <= kClosedOnARoot * distance)) break;
        root = 0.5 * (lo + hi);
        converged = true;
        break;
      }
      if (!std::isfinite(next)) throw std::invalid_argument("aerobic minimum time: unreachable");
      tf = next;
      s = continuation ? RefineAt(p, tf, V0, Tc, s) : SolveAt(p, tf, V0, Tc);
    }
    if (continuation && !converged) continue;
    if (!converged) root = 0.5 * (lo + hi);  // out of iterations: the bracket's middle
    if (!continuation) return root;
    const AerobicSolution global = SolveAt(p, tf, V0, Tc);
    if (global.distance <= s.distance * (1.0 + kSameOptimum)) return root;
  }
  return kInfinity;  // not reached: the global pass returns
}

}  // namespace

double AerobicMinimumTime(const AerobicParameters& p, double distance, double V0) {
  return MinimumTime(p, distance, V0, nullptr);
}

double AerobicMinimumTime(const AerobicParameters& p, double distance, double V0,
                          const AerobicSolution& near) {
  return MinimumTime(p, distance, V0, &near);
}

double AerobicTimeAtDistance(const AerobicParameters& p, const AerobicSolution& s, double x) {
  if (!(x >= 0.0) || !(x <= s.distance * (1.0 + 1e-12))) {
    throw std::invalid_argument("aerobic time at distance: x outside the race");
  }
  // The first arc (full thrust, or the opening glide), then the cruise, then
  // the closing arc; the structure "1" is the first arc to tf.
  const ArcEnd<double> first =
      s.glide_first ? Glide(p.a, s.V0, s.t1) : FullThrust(p.a, p.b, s.V0, s.t1);
  if (x <= first.D || (!s.cruise && !s.closing)) {
    return s.glide_first ? GlideDurationToDistance(p.a, s.V0, x)
                         : FullThrustDurationToDistance(p.a, p.b, s.V0, x);
  }
  const double D_cruise_end = first.D + s.Vc * (s.t2 - s.t1);
  if (x <= D_cruise_end) return s.t1 + (x - first.D) / s.Vc;
  const double rest = x - D_cruise_end;
  return s.t2 + (p.sigma > 0.0 ? BoundaryDurationToDistance(p.a, p.sigma, s.Vc, rest)
                               : GlideDurationToDistance(p.a, s.Vc, rest));
}

double FirstArcConstraintSlope(const AerobicSolution& s, double a, double b, double E0,
                               double sigma, double tf) {
  using J = ceres::Jet<double, 1>;
  return FirstArcConstraint<J>(s, a, J(b), J(E0), J(sigma), J(tf), J(s.t1, 0)).v[0];
}

}  // namespace swimfit
