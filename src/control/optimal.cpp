#include "swimfit/control/optimal.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "swimfit/core/limits.hpp"

namespace swimfit {
namespace {

// The method of a candidate solved by the global search.
constexpr const char* kSearchMethod = "grid + BFGS";
// The method of a bang-bang candidate solved at its family's Lagrange point
// (BangBangOptimumFractions), while the global optimum cruises.
constexpr const char* kBangBangMethod = "bang-bang optimum";

// Fills in arcs, distance, energy and the collapsed structure.
CandidateSolution Finish(const Structure& structure, std::vector<double> fractions,
                         const ModelParameters& p, double tf, std::string method,
                         const SolverOptions& options) {
  CandidateSolution sol;
  sol.structure = structure;
  sol.fractions = std::move(fractions);
  sol.tf = tf;
  sol.method = std::move(method);
  sol.collapse_tolerance = options.collapse_tolerance;
  sol.distance =
      EvaluateStructure<double>(structure, sol.fractions.data(), p.a, p.b, p.E0, tf, &sol.arcs);
  sol.energy_left = sol.arcs.empty() ? p.E0 : sol.arcs.back().E_end;
  // What the control is once arcs shorter than the tolerance are dropped and
  // equal neighbours merged ({1,0,1,0} without its first glide is {1,0}).
  // This also names the implicit glide of {1} after its energy runs out.
  // A cruise at V = Ve to rounding (uc = 1) is full thrust.
  std::vector<ArcKind> kept;
  for (const auto& arc : sol.arcs) {
    if (arc.t_end - arc.t_start < options.collapse_tolerance) continue;
    const ArcKind kind =
        arc.kind == ArcKind::kCruise && arc.u >= 1.0 - 1e-9 ? ArcKind::kFull : arc.kind;
    if (kept.empty() && kind != ArcKind::kFull) continue;  // nothing happens at rest
    if (!kept.empty() && kept.back() == kind) continue;
    kept.push_back(kind);
  }
  if (kept.empty()) kept.push_back(ArcKind::kFull);
  sol.effective = Structure(std::move(kept));
  return sol;
}

// Minimises -D over x with s = sin(x)^2: a smooth, unconstrained problem whose
// minimisers map onto the optimum of the box [0, 1]^K, boundary included.
template <int K>
struct NegativeDistance {
  const Structure* structure;
  double a, b, E0, tf;
  template <typename T>
  bool operator()(const T* x, T* cost) const {
    using std::sin;
    T s[K];
    for (int i = 0; i < K; ++i) {
      const T si = sin(x[i]);
      s[i] = si * si;
    }
    *cost = -EvaluateStructure<T>(*structure, s, a, T(b), T(E0), T(tf));
    return true;
  }
};

template <int K>
std::vector<double> Polish(const Structure& structure, const ModelParameters& p, double tf,
                           const std::vector<double>& s0) {
  std::vector<double> x(K);
  for (int i = 0; i < K; ++i) x[i] = std::asin(std::sqrt(std::clamp(s0[i], 0.0, 1.0)));
  ceres::GradientProblem problem(new ceres::AutoDiffFirstOrderFunction<NegativeDistance<K>, K>(
      new NegativeDistance<K>{&structure, p.a, p.b, p.E0, tf}));
  // Dense BFGS: with at most six variables it is cheaper than L-BFGS's
  // rank-20 update and converges superlinearly.
  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::BFGS;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-11;
  options.parameter_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  // No control swims farther than full thrust throughout. From a start
  // closer to that than the solve's own function tolerance (a first
  // full-thrust arc that lasts the race to 1e-8, the others of no length:
  // the continuation's start at the upper bound of E0, where Tc = tf), BFGS
  // would iterate on the gradient's rounding along directions where the
  // cost is constant, and Ceres' line search would fit constant polynomials
  // to its samples.
  const double farthest = FullThrust(p.a, p.b, 0.0, tf).D;
  const double at_start = EvaluateStructure<double>(structure, s0.data(), p.a, p.b, p.E0, tf);
  if (farthest - at_start <= options.function_tolerance * farthest) return s0;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, x.data(), &summary);
  std::vector<double> s(K);
  for (int i = 0; i < K; ++i) {
    const double si = std::sin(x[i]);
    s[i] = si * si;
  }
  return s;
}

std::vector<double> PolishAny(const Structure& structure, const ModelParameters& p, double tf,
                              const std::vector<double>& s0) {
  switch (s0.size()) {
    case 1:
      return Polish<1>(structure, p, tf, s0);
    case 2:
      return Polish<2>(structure, p, tf, s0);
    case 3:
      return Polish<3>(structure, p, tf, s0);
    case 4:
      return Polish<4>(structure, p, tf, s0);
    case 5:
      return Polish<5>(structure, p, tf, s0);
    case 6:
      return Polish<6>(structure, p, tf, s0);
    default:
      return s0;  // more than six free arcs: grid only
  }
}

int DefaultGridPoints(std::size_t free_arcs) {
  switch (free_arcs) {
    case 1:
      return 65;
    case 2:
      return 17;
    case 3:
      return 8;
    case 4:
      return 6;
    default:
      return 4;
  }
}

// The best `options.polish_starts` points of a grid over [0, 1]^k.
std::vector<std::vector<double>> GridStarts(const Structure& structure, const ModelParameters& p,
                                            double tf, const SolverOptions& options) {
  const std::size_t k = structure.free_arcs();
  const int g = options.grid_points > 1 ? options.grid_points : DefaultGridPoints(k);
  std::size_t total = 1;
  for (std::size_t i = 0; i < k; ++i) total *= static_cast<std::size_t>(g);
  const std::size_t keep = static_cast<std::size_t>(std::max(1, options.polish_starts));
  std::vector<std::pair<double, std::vector<double>>> best;
  std::vector<double> s(k);
  for (std::size_t index = 0; index < total; ++index) {
    std::size_t rest = index;
    for (std::size_t i = 0; i < k; ++i) {
      s[i] = static_cast<double>(rest % g) / (g - 1);
      rest /= g;
    }
    const double d = EvaluateStructure<double>(structure, s.data(), p.a, p.b, p.E0, tf);
    if (best.size() < keep || d > best.back().first) {
      best.emplace_back(d, s);
      std::sort(best.begin(), best.end(),
                [](const auto& x, const auto& y) { return x.first > y.first; });
      if (best.size() > keep) best.pop_back();
    }
  }
  std::vector<std::vector<double>> starts;
  for (auto& [d, start] : best) starts.push_back(std::move(start));
  return starts;
}

// BFGS from each start, then the short-arc snapping below; the farthest wins.
CandidateSolution PolishAndSnap(const Structure& structure, const ModelParameters& p, double tf,
                                const std::vector<std::vector<double>>& starts,
                                const SolverOptions& options) {
  std::vector<double> winner = starts.front();
  double winner_distance = EvaluateStructure<double>(structure, winner.data(), p.a, p.b, p.E0, tf);
  for (const auto& s0 : starts) {
    std::vector<double> polished = PolishAny(structure, p, tf, s0);
    const double d = EvaluateStructure<double>(structure, polished.data(), p.a, p.b, p.E0, tf);
    if (d > winner_distance) {
      winner_distance = d;
      winner = std::move(polished);
    }
  }
  // Near-degenerate arcs (a glide of a few ms followed by a burst of full
  // thrust) cost the distance only to second order in their length, so
  // BFGS stops before it has shrunk them to zero. Try closing each short
  // free arc, and all of them at once, and polish again.
  const double short_arc = 1e-2 * tf;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<TrajectoryArc<double>> arcs;
    EvaluateStructure<double>(structure, winner.data(), p.a, p.b, p.E0, tf, &arcs);
    std::vector<std::size_t> free_index;  // arc index of each free fraction
    for (std::size_t i = 0; i + 1 < structure.size(); ++i) {
      if (i != structure.energy_arc()) free_index.push_back(i);
    }
    std::vector<std::vector<double>> trials;
    std::vector<double> all = winner;
    for (std::size_t j = 0; j < free_index.size() && j < winner.size(); ++j) {
      const auto& arc = arcs[free_index[j]];
      if (arc.t_end - arc.t_start < short_arc && winner[j] > 0.0) {
        std::vector<double> trial = winner;
        trial[j] = 0.0;
        trials.push_back(trial);
        all[j] = 0.0;
      }
      // A short energy arc right after a free arc closes when that arc takes
      // all it can.
      const std::size_t next = free_index[j] + 1;
      if (next == structure.energy_arc() && arcs[next].t_end - arcs[next].t_start < short_arc &&
          winner[j] < 1.0) {
        std::vector<double> trial = winner;
        trial[j] = 1.0;
        trials.push_back(trial);
      }
    }
    if (trials.size() > 1) trials.push_back(all);
    bool improved = false;
    for (auto& trial : trials) {
      std::vector<double> polished = PolishAny(structure, p, tf, trial);
      const double d = EvaluateStructure<double>(structure, polished.data(), p.a, p.b, p.E0, tf);
      if (d >= winner_distance) {
        improved = improved || d > winner_distance;
        winner_distance = d;
        winner = std::move(polished);
      }
    }
    if (!improved) break;
  }
  return Finish(structure, std::move(winner), p, tf, kSearchMethod, options);
}

}  // namespace

void CheckModelParameters(const ModelParameters& p, ErrorKind kind, const std::string& file,
                          std::string_view prefix) {
  const std::string pre(prefix);
  for (const auto& [range, value, name] :
       {std::tuple{kDragRange, p.a, "a"}, std::tuple{kForceRange, p.b, "b"},
        std::tuple{kEnergyRange, p.E0, "E0"}}) {
    const std::string reason = OutOfRange(range, value, pre + name);
    if (!reason.empty()) throw Error(kind, file, 0, reason);
  }
}

double CriticalTime(const ModelParameters& p) {
  return FullThrustDurationToEnergy(p.a, p.b, 0.0, p.E0);
}

double CriticalDistance(const ModelParameters& p) { return p.E0 / p.b; }

std::vector<double> CandidateSolution::SwitchTimes() const {
  std::vector<double> times;
  double t_end = 0.0;
  ArcKind current = ArcKind::kFull;
  bool started = false;
  for (const auto& arc : arcs) {
    if (arc.t_end - arc.t_start < collapse_tolerance) continue;
    if (started && arc.kind != current) times.push_back(t_end);
    current = arc.kind;
    started = true;
    t_end = arc.t_end;
  }
  return times;
}

double CandidateSolution::CruiseSpeed() const {
  for (const auto& arc : arcs) {
    if (arc.kind == ArcKind::kCruise && arc.t_end - arc.t_start >= collapse_tolerance) {
      return arc.V_start;
    }
  }
  return 0.0;
}

double CandidateSolution::CruiseForce() const {
  for (const auto& arc : arcs) {
    if (arc.kind == ArcKind::kCruise && arc.t_end - arc.t_start >= collapse_tolerance) {
      return arc.u;
    }
  }
  return 0.0;
}

namespace {

// The switch of the Pontryagin solution of {1,uc,0}: t1 = Tc for {1} and
// the degenerate {1,0}; on the singular solution also Vc, the full-thrust
// arc's distance D1 and the cruise's duration.
struct Switch {
  double t1 = 0.0, Tc = 0.0;
  bool singular = false;
  double Vc = 0.0, D1 = 0.0, cruise = 0.0;
};

// V(Tc), where full thrust from rest has spent E0: V^2 = Ve^2*(1 - exp(-2*a*D))
// (eq. 28) at D = E0/b. The fastest cruise speed of {1,uc,0}: its cruise
// lasts 0 there.
double SpeedAtCriticalTime(const ModelParameters& p) {
  return p.Ve() * std::sqrt(-std::expm1(-2.0 * p.a * CriticalDistance(p)));
}

// The closing glide of the singular solution, 1/(2*a*Vc) from the cruise
// speed Vc (Pontryagin's condition, section 3): it ends at 2*Vc/3 and covers
// ln(3/2)/a, whatever Vc.
ArcEnd<double> ClosingGlide(double a, double Vc) { return Glide(a, Vc, 1.0 / (2.0 * a * Vc)); }

std::pair<double, double> CruiseGlideSwitchTime(const ModelParameters& p, double tf);

// Below this 1 - Vc/Ve the cruise speed no longer fixes the race to full
// precision: 1 - z in t1(Vc) and D1(Vc) keeps only eps/(1 - z) of its
// digits (up to 1e-9 of D, or no root found, in races just past the
// singular solution's onset after full thrust long enough to come within
// rounding of Ve). The root is then taken in t1.
constexpr double kCruiseSpeedNearVe = 1e-3;

// A root iteration in the cruise speed, as CruiseGlideSwitch and
// CruiseGlideMinimumTime run it: it ended at Vc (within its iteration
// budget or not), its last iterate at `last_Vc` with value f and slope f'
// there. Converged when both its last step and the Newton step f/f' at that
// iterate are below 1e-8 of Vc (the iteration may also end on a bisection
// step or at the bracket's end), and when Vc is clear of Ve
// (kCruiseSpeedNearVe).
bool CruiseSpeedRootHolds(const ModelParameters& p, double Vc, double last_Vc, double f,
                          double slope, bool within_budget) {
  return within_budget && std::abs(Vc - last_Vc) <= 1e-8 * Vc &&
         std::abs(f) <= 1e-8 * Vc * std::abs(slope) && 1.0 - Vc / p.Ve() >= kCruiseSpeedNearVe;
}

// Where a root iteration in the cruise speed on (lo, V_Tc) starts: the
// caller's guess when it lies inside, else `estimate` kept inside.
double CruiseSpeedStart(double lo, double V_Tc, double Vc_guess, double estimate) {
  return 2.0 * lo < Vc_guess && Vc_guess < V_Tc ? Vc_guess : std::clamp(estimate, 2.0 * lo, V_Tc);
}

// D1 of full thrust to Vc from D1 at the nearby `last_Vc`, to first order
// (D1' = Vc*t1', t1' = 1/(b - a*Vc^2)): the error is of order (Vc - last_Vc)^2.
double FullThrustDistanceNear(const ModelParameters& p, double last_Vc, double last_D1, double Vc) {
  return last_D1 + last_Vc * (Vc - last_Vc) / (p.b - p.a * last_Vc * last_Vc);
}

Switch CruiseGlideSwitch(const ModelParameters& p, const CruiseGlideLimits& limits, double tf,
                         double Vc_guess) {
  const double Tc = limits.Tc;
  if (tf <= Tc) {
    // Energy never binds: full thrust throughout, {1} (section 3, case 1).
    return {Tc, Tc};
  }
  // The singular solution in its cruise speed Vc (the full-thrust arc ends
  // at V = Vc): phi(Vc) = tf - t1(Vc) - tau_c(Vc) - 1/(2*a*Vc), the time left
  // for the closing glide minus the 1/(2*a*Vc) that Pontryagin's conditions
  // demand, with t1 and D1 of full thrust to Vc in closed form and the
  // cruise tau_c = (E0 - b*D1)/(a*Vc^3) spending the rest (eq. 27). With
  // t1' = 1/(b - a*Vc^2) and D1' = Vc*t1',
  //     phi'(Vc) = 3/(2*a*Vc^2) + 3*tau_c/Vc > 0,
  // so phi has at most one root below V(Tc), where tau_c = 0.
  struct Iterate {
    double Vc = std::numeric_limits<double>::quiet_NaN(), t1 = 0.0, D1 = 0.0, phi = 0.0;
    double slope = 0.0;  // phi'
  } last;
  // With tau_c' = -b/(a*Vc^2*(b - a*Vc^2)) - 3*tau_c/Vc, also
  //     phi''(Vc) = -3/(a*Vc^3) + 3*tau_c'/Vc - 3*tau_c/Vc^2,
  // for Halley's iteration: no logarithm beyond phi's own two.
  auto phi_and_derivatives = [&](double Vc) {
    last.Vc = Vc;
    last.t1 = FullThrustDurationToSpeed(p.a, p.b, 0.0, Vc);
    last.D1 = FullThrustDistanceToSpeed(p.a, p.b, 0.0, Vc);
    const double cruise_time = (p.E0 - p.b * last.D1) / CruisePower(p.a, Vc);
    last.phi = tf - last.t1 - cruise_time - 1.0 / (2.0 * p.a * Vc);
    const double aV2 = p.a * Vc * Vc;
    const double dcruise = -p.b / (aV2 * (p.b - aV2)) - 3.0 * cruise_time / Vc;
    last.slope = 1.5 / aV2 + 3.0 * cruise_time / Vc;
    return std::make_tuple(last.phi, last.slope,
                           -3.0 / (aV2 * Vc) + 3.0 * (dcruise - cruise_time / Vc) / Vc);
  };
  const double V_Tc = limits.V_Tc;
  const double phi_at_Tc = tf - Tc - 1.0 / (2.0 * p.a * V_Tc);
  if (!(phi_at_Tc > 0.0)) {
    // No singular solution: the family's best is t1 = Tc, i.e. {1,0}.
    return {Tc, Tc};
  }
  // Safeguarded Halley from the caller's guess, or else from the cruise
  // speed that would spend E0 in tf, Vc ~ (E0/(a*tf))^(1/3) (eq. 27: power
  // a*Vc^3). It stops after a step below 2^-29 of Vc, which leaves Vc
  // within rounding of the root: phi is smooth, so the error after a step
  // of h is of order h^3 (h^2 for a Newton step, which the iteration takes
  // where Halley's is not to be trusted), below 1e-17 m/s here. t1 and
  // D1 at that last step follow to first order from the iterate before it
  // (t1' = 1/(b - a*Vc^2), D1' = Vc*t1', an error of order h^2 too): no
  // further evaluation (CruiseSpeedRootHolds says when that holds).
  const double lo = 1e-12 * V_Tc;
  std::uintmax_t max_iter = 100;
  const double Vc = boost::math::tools::halley_iterate(
      phi_and_derivatives, CruiseSpeedStart(lo, V_Tc, Vc_guess, std::cbrt(p.E0 / (p.a * tf))), lo,
      V_Tc, 30, max_iter);
  Switch out;
  out.Tc = Tc;
  if (!CruiseSpeedRootHolds(p, Vc, last.Vc, last.phi, last.slope, max_iter < 100)) {
    // Near Ve: the same root in t1, where full thrust keeps its digits.
    const double t1 = CruiseGlideSwitchTime(p, tf).first;
    out.t1 = t1;
    out.singular = t1 < Tc;
    if (!out.singular) return out;
    const ArcEnd<double> accel = FullThrust(p.a, p.b, 0.0, t1);
    out.Vc = accel.V;
    out.D1 = accel.D;
    out.cruise = std::max(0.0, (p.E0 - accel.E) / CruisePower(p.a, accel.V));
    return out;
  }
  out.t1 = std::min(last.t1 + (Vc - last.Vc) / (p.b - p.a * last.Vc * last.Vc), Tc);
  out.singular = out.t1 < Tc;
  out.Vc = Vc;
  out.D1 = FullThrustDistanceNear(p, last.Vc, last.D1, Vc);
  out.cruise = std::max(0.0, (p.E0 - p.b * out.D1) / CruisePower(p.a, Vc));
  return out;
}

// phi(t1) of CruiseGlideSwitchTime: the glide duration implied by the energy
// constraint minus the glide duration 1/(2*a*Vc) that Pontryagin's
// conditions demand. phi is strictly increasing in t1 (the cruise gets
// shorter faster than t1 grows, since Vc < Ve), so it has at most one root.
double CruiseGlideSwitchCondition(const ModelParameters& p, double tf, double t1) {
  const ArcEnd<double> accel = FullThrust(p.a, p.b, 0.0, t1);
  const double Vc = accel.V;
  const double cruise_time = (p.E0 - accel.E) / CruisePower(p.a, Vc);
  return tf - t1 - cruise_time - 1.0 / (2.0 * p.a * Vc);
}

// True when {1,uc,0}'s solution at tf has a cruise by CruiseGlideSwitchTime's
// own test (tf above the band Tc < tf < Tc + 1/(2*a*V(Tc))), without its root.
bool CruiseGlideCruises(const ModelParameters& p, double tf) {
  const double Tc = CriticalTime(p);
  return tf > Tc && CruiseGlideSwitchCondition(p, tf, Tc) > 0.0;
}

// t1 and Tc of the Pontryagin solution of {1,uc,0} by Newton in t1, as
// SolveCruiseGlide has always solved it: fit's Ceres stage 2 stops within its
// tolerance at a point that the last bits of D move, so its regressions keep
// this iteration to the digit. CruiseGlideSwitch solves the same condition
// in Vc, in a third of the time; the two agree to about 1e-14 in D.
std::pair<double, double> CruiseGlideSwitchTime(const ModelParameters& p, double tf) {
  const double Tc = CriticalTime(p);
  if (tf <= Tc) return {Tc, Tc};  // {1}
  auto phi = [&](double t1) { return CruiseGlideSwitchCondition(p, tf, t1); };
  if (!(phi(Tc) > 0.0)) return {Tc, Tc};  // {1,0}
  // Safeguarded Newton on phi, with phi' from V' = b - a*V^2 (eq. 5, u = 1)
  // and D1' = V: tau_c' = -b/(a*V^2) - 3*tau_c*V'/V, so
  // phi' = -1 - tau_c' + V'/(2*a*V^2) > 0. Start from the cruise speed that
  // would spend E0 in tf, Vc ~ (E0/(a*tf))^(1/3) (eq. 27 power a*Vc^3).
  auto phi_and_slope = [&](double t1) {
    const ArcEnd<double> accel = FullThrust(p.a, p.b, 0.0, t1);
    const double V = accel.V;
    const double dV = p.b - p.a * V * V;
    const double cruise_time = (p.E0 - accel.E) / CruisePower(p.a, V);
    const double dcruise = -p.b / (p.a * V * V) - 3.0 * cruise_time * dV / V;
    return std::make_pair(tf - t1 - cruise_time - 1.0 / (2.0 * p.a * V),
                          -1.0 - dcruise + dV / (2.0 * p.a * V * V));
  };
  const double Ve = p.Ve();
  const double Vc_guess = std::min(std::cbrt(p.E0 / (p.a * tf)), 0.99 * Ve);
  const double lo = 1e-12 * Tc;
  const double guess = std::clamp(FullThrustDurationToSpeed(p.a, p.b, 0.0, Vc_guess), 2.0 * lo, Tc);
  std::uintmax_t max_iter = 100;
  const double t1 =
      boost::math::tools::newton_raphson_iterate(phi_and_slope, guess, lo, Tc, 50, max_iter);
  if (max_iter >= 100 || !(std::abs(phi(t1)) <= 1e-9 * tf)) {
    throw std::runtime_error("the Pontryagin root of {1,uc,0} (Newton in t1) did not converge");
  }
  return {t1, Tc};
}

// The bracket and Newton search of T*(distance) for any structure:
// `excess(tf)` is D*(tf) - distance, `excess_and_slope(tf)` the same with
// dD*/dtf. +infinity when the distance is out of reach, *horizon then the
// last tf tried. Newton starts from the bracket's middle.
template <typename Excess, typename ExcessAndSlope>
double SearchMinimumTime(const ModelParameters& p, double distance, const Excess& excess,
                         const ExcessAndSlope& excess_and_slope, double* horizon) {
  if (!(distance > 0.0) || !std::isfinite(distance)) {
    throw std::invalid_argument("MinimumTime: distance must be positive and finite");
  }
  const double Dmax = CriticalDistance(p);
  if (distance <= Dmax) {
    // Full thrust reaches `distance` before the energy runs out.
    return FullThrustDurationToDistance(p.a, p.b, 0.0, distance);
  }
  const double Tc = CriticalTime(p);
  double lo = Tc;
  double hi = Tc + (distance - Dmax) / (0.5 * p.Ve()) + 1.0;
  double f_hi = excess(hi);
  for (int i = 0; i < 60 && f_hi < 0.0; ++i) {
    lo = hi;
    hi *= 2.0;
    f_hi = excess(hi);
  }
  if (f_hi < 0.0) {
    // Structures that end every powered arc early (e.g. {1,0}) glide ever
    // more slowly, V = V1/(1 + a V1 t): the glide's distance ln(1 + a V1 t)/a
    // grows without bound, but so slowly (e^(a d)) that a distance past the
    // horizon searched here, 2^60 times the first bracket, counts as out of
    // reach.
    *horizon = hi;
    return std::numeric_limits<double>::infinity();
  }
  // Newton on tf with the exact slope dD*/dtf of the optimal value
  // (envelope theorem: the Jet of OptimalDistance at the optimal fractions;
  // 2*Vc/3 for {1,uc,0}, eq. 20), kept inside [lo, hi].
  std::uintmax_t max_iter = 100;
  return boost::math::tools::newton_raphson_iterate(excess_and_slope, lo + (hi - lo) * 0.5, lo, hi,
                                                    48, max_iter);
}

}  // namespace

CandidateSolution SolveCruiseGlide(const ModelParameters& p, double tf) {
  return Finish(CruiseGlide(), {CruiseGlideFraction(p, tf)}, p, tf, "pontryagin", SolverOptions{});
}

double CruiseGlideFraction(const ModelParameters& p, double tf) {
  const auto [t1, Tc] = CruiseGlideSwitchTime(p, tf);
  // The free fraction of the full-thrust arc is t1 over its longest, Tc.
  return t1 == Tc ? 1.0 : t1 / Tc;
}

CruiseGlideLimits CruiseGlideLimitsOf(const ModelParameters& p) {
  return {CriticalTime(p), SpeedAtCriticalTime(p)};
}

CruiseGlideValue CruiseGlideOptimum(const ModelParameters& p, double tf, double Vc_guess) {
  return CruiseGlideOptimum(p, CruiseGlideLimitsOf(p), tf, Vc_guess);
}

CruiseGlideValue CruiseGlideOptimum(const ModelParameters& p, const CruiseGlideLimits& limits,
                                    double tf, double Vc_guess) {
  if (!(tf > 0.0) || !std::isfinite(tf)) {
    throw std::invalid_argument("CruiseGlideOptimum: tf must be positive and finite");
  }
  const Switch at = CruiseGlideSwitch(p, limits, tf, Vc_guess);
  CruiseGlideValue out;
  if (at.singular) {
    // Full thrust to Vc, the cruise, and the closing glide of 1/(2*a*Vc)
    // (header), arc by arc; the sensitivities beta = 1/(3*a*Vc^2) and
    // V(tf) = 2*Vc/3 of the header.
    const ArcEnd<double> closing = ClosingGlide(p.a, at.Vc);
    out.distance = at.D1 + Cruise(p.a, at.Vc, at.cruise).D + closing.D;
    out.dD_dE0 = 1.0 / (3.0 * p.a * at.Vc * at.Vc);
    out.dD_dtf = closing.V;
    out.t1 = at.t1;
    out.Vc = at.Vc;
    out.cruise = at.cruise;
    out.singular = true;
    return out;
  }
  if (tf <= at.Tc) {
    // {1}: full thrust throughout, the store never binds (dD*/dE0 = 0).
    const ArcEnd<double> full = FullThrust(p.a, p.b, 0.0, tf);
    out.distance = full.D;
    out.dD_dtf = full.V;
    out.t1 = tf;
    out.Vc = full.V;
    return out;
  }
  // {1,0}: the Jets of OptimalDistance at the fraction 1.
  const Structure& structure = CruiseGlide();
  using Jet2 = ceres::Jet<double, 2>;
  const Jet2 s(1.0);
  const Jet2 D = EvaluateStructure(structure, &s, p.a, Jet2(p.b), Jet2(p.E0, 0), Jet2(tf, 1));
  out.distance = D.a;
  out.dD_dE0 = D.v[0];
  out.dD_dtf = D.v[1];
  out.t1 = std::min(at.Tc, tf);
  out.Vc = FullThrust(p.a, p.b, 0.0, out.t1).V;
  return out;
}

namespace {

// T* of {1,uc,0} on the singular solution by its root in the end t1 of full
// thrust (CruiseGlideMinimumTime): full thrust to t1 reaches Vc = V(t1) with
// D1 = D(t1), and D1 + Vc*tau_c + `closing` = distance falls with t1 (its
// slope in Vc times V' = b - a*Vc^2, eq. 5 with u = 1). Slower than the root
// in Vc, but where full thrust comes within rounding of Ve the t1 that share
// one Vc also share one distance and one T*.
double SingularMinimumTimeInT1(const ModelParameters& p, double distance, double closing,
                               double Tc) {
  const auto at = [&](double t1) {
    const ArcEnd<double> accel = FullThrust(p.a, p.b, 0.0, t1);
    return std::make_pair(accel, (p.E0 - accel.E) / CruisePower(p.a, accel.V));
  };
  double last_excess = std::numeric_limits<double>::infinity();
  const auto excess_and_slope = [&](double t1) {
    const auto [accel, tau] = at(t1);
    const double Vc = accel.V;
    last_excess = accel.D + Cruise(p.a, Vc, tau).D + closing - distance;
    return std::make_pair(last_excess, (-1.0 / (p.a * Vc) - 2.0 * tau) * (p.b - p.a * Vc * Vc));
  };
  // From full thrust to the cruise speed that would spend the store over the
  // distance, a*Vc^2*distance = E0.
  const double lo = 1e-12 * Tc;
  const double guess =
      std::clamp(FullThrustDurationToSpeed(
                     p.a, p.b, 0.0, std::min(std::sqrt(p.E0 / (p.a * distance)), 0.99 * p.Ve())),
                 2.0 * lo, Tc);
  std::uintmax_t max_iter = 100;
  const double t1 =
      boost::math::tools::newton_raphson_iterate(excess_and_slope, guess, lo, Tc, 50, max_iter);
  // Converged as CruiseGlideSwitchTime is: a small excess at the last iterate
  // evaluated (the result is a step closer), or at the result itself.
  if (max_iter >= 100 || !(std::abs(last_excess) <= 1e-9 * distance ||
                           std::abs(excess_and_slope(t1).first) <= 1e-9 * distance)) {
    throw std::runtime_error("T* of {1,uc,0} (Newton in t1) did not converge");
  }
  const auto [accel, tau] = at(t1);
  return t1 + tau + 1.0 / (2.0 * p.a * accel.V);
}

}  // namespace

double CruiseGlideMinimumTime(const ModelParameters& p, double distance, double Vc_guess) {
  if (!(distance > 0.0) || !std::isfinite(distance)) {
    throw std::invalid_argument("CruiseGlideMinimumTime: distance must be positive and finite");
  }
  // D*(tf) rises with tf, and the singular solution holds from the race
  // whose cruise lasts 0: full thrust to Tc, then the closing glide from
  // V(Tc). Past that distance T* is one root in the cruise speed, as D* is:
  // full thrust to Vc covers D1(Vc), the cruise spends the rest of the store,
  //     tau_c(Vc) = (E0 - b*D1(Vc))/(a*Vc^3)   (eq. 27),
  // and f(Vc) = D1 + Vc*tau_c + ln(3/2)/a - distance = 0. f falls with Vc,
  // f' = -1/(a*Vc) - 2*tau_c (from D1' = Vc*t1', t1' = 1/(b - a*Vc^2)), and
  // is convex, so Newton overshoots at most once. T* is then
  // t1 + tau_c + 1/(2*a*Vc). Within 0.1 % of Ve, where Vc no longer fixes
  // the race to full precision (CruiseGlideSwitch), the root is taken in t1.
  const double V_Tc = SpeedAtCriticalTime(p);
  const double closing = ClosingGlide(p.a, V_Tc).D;
  if (distance > CriticalDistance(p) + closing) {
    struct Iterate {
      double Vc = std::numeric_limits<double>::quiet_NaN(), D1 = 0.0, excess = 0.0;
      double slope = 0.0;  // f' < 0
    } last;
    const auto excess_and_slope = [&](double Vc) {
      last.Vc = Vc;
      last.D1 = FullThrustDistanceToSpeed(p.a, p.b, 0.0, Vc);
      const double tau = (p.E0 - p.b * last.D1) / CruisePower(p.a, Vc);
      last.excess = last.D1 + Cruise(p.a, Vc, tau).D + closing - distance;
      last.slope = -1.0 / (p.a * Vc) - 2.0 * tau;
      return std::make_pair(last.excess, last.slope);
    };
    // Without a guess: the cruise that spends the whole store over the
    // distance, a*Vc^2*distance = E0 (its D1 and glide only slow it).
    const double lo = 1e-12 * V_Tc;
    std::uintmax_t max_iter = 100;
    // Stopped and finished as CruiseGlideSwitch is: after a step below 2^-29
    // of Vc, with D1 to first order from the iterate before it.
    const double Vc = boost::math::tools::newton_raphson_iterate(
        excess_and_slope, CruiseSpeedStart(lo, V_Tc, Vc_guess, std::sqrt(p.E0 / (p.a * distance))),
        lo, V_Tc, 30, max_iter);
    if (CruiseSpeedRootHolds(p, Vc, last.Vc, last.excess, last.slope, max_iter < 100)) {
      const double D1 = FullThrustDistanceNear(p, last.Vc, last.D1, Vc);
      return FullThrustDurationToSpeed(p.a, p.b, 0.0, Vc) +
             (p.E0 - p.b * D1) / CruisePower(p.a, Vc) + 1.0 / (2.0 * p.a * Vc);
    }
    return SingularMinimumTimeInT1(p, distance, closing, CriticalTime(p));
  }
  // {1} or {1,0}: Newton on tf.
  double horizon = 0.0;
  // Each step starts the next one's Pontryagin root at its cruise speed.
  const CruiseGlideLimits limits = CruiseGlideLimitsOf(p);
  double Vc = std::numeric_limits<double>::quiet_NaN();
  const auto optimum = [&](double tf) {
    const CruiseGlideValue v = CruiseGlideOptimum(p, limits, tf, Vc);
    Vc = v.singular ? v.Vc : std::numeric_limits<double>::quiet_NaN();
    return v;
  };
  return SearchMinimumTime(
      p, distance, [&](double tf) { return optimum(tf).distance - distance; },
      [&](double tf) {
        const CruiseGlideValue v = optimum(tf);
        return std::make_pair(v.distance - distance, v.dD_dtf);
      },
      &horizon);
}

namespace {

// The free fractions of `structure` that swim {1,uc,0}'s control with its
// first arc at `fraction` of its longest (t1/Tc), cruising after it or not
// (GlobalOptimumFractions); std::nullopt when the structure cannot.
std::optional<std::vector<double>> PlaceCruiseGlide(const Structure& structure, double fraction,
                                                    bool cruises) {
  const std::size_t n = structure.size();
  const std::size_t energy_arc = structure.energy_arc();
  std::vector<double> s;
  s.reserve(structure.free_arcs());
  // As EvaluateStructure() walks the arcs: the energy arc and the closing
  // glide have no fraction.
  bool cruise_to_come = cruises;
  for (std::size_t i = 0; i < n; ++i) {
    const bool free = i != energy_arc && i != n - 1;
    if (i == 0) {
      if (structure[0] != ArcKind::kFull) return std::nullopt;
      if (free) {
        s.push_back(fraction);
      } else if (cruises) {
        return std::nullopt;  // its one powered arc spends the store at full thrust
      }
      continue;
    }
    if (cruise_to_come) {
      if (structure[i] == ArcKind::kCruise) {
        // At the speed full thrust reached, spending all that is left (the
        // energy arc does by itself).
        if (free) s.push_back(1.0);
        cruise_to_come = false;
        continue;
      }
      if (!free) return std::nullopt;  // thrust or the closing glide before any cruise
    }
    if (free) s.push_back(0.0);
  }
  if (cruise_to_come) return std::nullopt;
  return s;
}

}  // namespace

bool SwimsTheGlobalOptimum(const Structure& structure) {
  // A valid structure starts with full thrust and its energy arc is its last
  // powered one: with a cruise anywhere, the first arc is free and so is
  // every arc before the first cruise (PlaceCruiseGlide's walk), and without
  // one it cannot cruise. Placing the solution needs nothing else.
  return std::find(structure.arcs().begin(), structure.arcs().end(), ArcKind::kCruise) !=
         structure.arcs().end();
}

namespace {

// {1,uc,0}'s Pontryagin solution at tf, the farthest any control swims: the
// fraction t1/Tc of its full-thrust arc and its distance; std::nullopt if
// its root fails.
struct Optimum {
  double fraction = 1.0;
  double distance = 0.0;
};
std::optional<Optimum> OptimumAt(const ModelParameters& p, double tf) {
  Optimum o;
  try {
    o.fraction = CruiseGlideFraction(p, tf);
  } catch (const std::runtime_error&) {
    return std::nullopt;
  }
  o.distance = EvaluateStructure<double>(CruiseGlide(), &o.fraction, p.a, p.b, p.E0, tf);
  return o;
}

}  // namespace

std::optional<std::vector<double>> GlobalOptimumFractions(const Structure& structure,
                                                          const ModelParameters& p, double tf) {
  // A structure without a cruise cannot swim a solution that cruises: no
  // root needed to say so.
  if (!SwimsTheGlobalOptimum(structure) && CruiseGlideCruises(p, tf)) return std::nullopt;
  const std::optional<Optimum> optimum = OptimumAt(p, tf);
  if (!optimum) return std::nullopt;
  // {1,uc,0}'s first arc lasts t1 = fraction*Tc; it cruises when t1 < Tc
  // (else it is {1}, or {1,0} ending its thrust at Tc, fraction 1 either
  // way: the first arc then lasts min(tf, Tc), its longest).
  std::optional<std::vector<double>> s =
      PlaceCruiseGlide(structure, optimum->fraction, optimum->fraction < 1.0);
  if (!s) return std::nullopt;
  // The check of the walk: these fractions swim the optimum's distance
  // (which no control exceeds, docs/optimality.md: that is what makes them
  // optimal within `structure`).
  const double here = EvaluateStructure<double>(structure, s->data(), p.a, p.b, p.E0, tf);
  if (!(std::abs(here - optimum->distance) <= 1e-12 * optimum->distance)) return std::nullopt;
  return s;
}

namespace {

// The Lagrange point of the bang-bang family with j >= 2 full-thrust arcs
// (docs/optimality.md, "The bang-bang candidates"): full thrust from rest to
// w, then j - 1 cycles of a glide down to u and full thrust back to w, then
// the closing glide, with g(u) = g(w) = V(tf) for g(V) = V - mu*a*V^3. In
// the times t_lo, t_hi that full thrust from rest takes to reach u and w
// (so that a full-thrust arc from u to w lasts t_hi - t_lo and covers
// D(t_hi) - D(t_lo)), the store fixes t_hi from t_lo,
//     j*D(t_hi) - (j - 1)*D(t_lo) = E0/b,
// and the race's time
//     T = t_hi + (j - 1)*(t_hi - t_lo + (w - u)/(a*w*u)) + w/(a*u*(w + u))
// falls strictly with u from +inf (u -> 0) to the band's upper edge
// Tc + 1/(2*a*V(Tc)) (u -> V(Tc), no cycle): one root for every tf above it.
// The time is kept, not the speed: the paper's races thrust to within
// rounding of Ve, where the speed no longer tells one arc from another.
struct BangBangPoint {
  bool above_edge = false;        // tf above the band's edge: the point exists
  bool found = false;             // and its root converged
  double t_lo = 0.0, t_hi = 0.0;  // full thrust's times from rest to u and w (s)
  double u = 0.0, w = 0.0;        // the cycle's speeds (m/s)
  double distance = 0.0;          // E0/b + ((j - 1)*ln(w/u) + ln(w/V(tf)))/a (m)
};

BangBangPoint BangBangLagrangePoint(const ModelParameters& p, double tf, std::size_t j) {
  const double jd = static_cast<double>(j);
  BangBangPoint at;
  const auto race_time = [&](double t_lo) {
    const ArcEnd<double> low = FullThrust(p.a, p.b, 0.0, t_lo);
    at.t_lo = t_lo;
    at.t_hi = FullThrustDurationToDistance(p.a, p.b, 0.0, (p.E0 / p.b + (jd - 1.0) * low.D) / jd);
    at.u = low.V;
    at.w = FullThrust(p.a, p.b, 0.0, at.t_hi).V;
    const double cycle = at.t_hi - t_lo + (at.w - at.u) / (p.a * at.w * at.u);
    return at.t_hi + (jd - 1.0) * cycle + at.w / (p.a * at.u * (at.w + at.u)) - tf;
  };
  // At Tc the cycles vanish and T is the band's edge. A value that is not a
  // number is a failure, not a race below the edge.
  BangBangPoint failed;
  failed.above_edge = true;
  const double Tc = CriticalTime(p);
  if (!(Tc > 0.0) || !std::isfinite(Tc)) return failed;
  double hi = Tc;
  const double excess_hi = race_time(hi);
  if (std::isnan(excess_hi)) return failed;
  if (!(excess_hi < 0.0)) return {};  // tf at or below the band's edge
  double lo = 0.5 * hi;
  double excess_lo = race_time(lo);
  for (int i = 0; i < 1100 && !(excess_lo > 0.0); ++i) {
    if (!std::isfinite(excess_lo)) return failed;
    hi = lo;
    lo *= 0.5;
    excess_lo = race_time(lo);
  }
  if (!(excess_lo > 0.0) || !std::isfinite(excess_lo)) return failed;
  std::uintmax_t max_iter = 200;
  const auto [a_end, b_end] =
      boost::math::tools::toms748_solve(race_time, lo, hi, excess_lo, race_time(hi),
                                        boost::math::tools::eps_tolerance<double>(52), max_iter);
  if (max_iter >= 200) return failed;
  race_time(0.5 * (a_end + b_end));
  // V(tf) = g(w) = w*u*(w + u)/(w^2 + w*u + u^2): ln(w/V(tf)) of the closing glide.
  const double closing =
      std::log((at.w * at.w + at.w * at.u + at.u * at.u) / (at.u * (at.w + at.u)));
  at.distance = p.E0 / p.b + ((jd - 1.0) * std::log(at.w / at.u) + closing) / p.a;
  at.above_edge = true;
  at.found = std::isfinite(at.distance);
  return at;
}

// The free fractions of `structure` whose arcs last `durations` (one per arc
// in order; arcs past the list last 0), walked as EvaluateStructure() walks
// them: each free arc's fraction of its longest, the energy arc and the
// closing glide as they come.
std::vector<double> FractionsForDurations(const Structure& structure, const ModelParameters& p,
                                          double tf, const std::vector<double>& durations) {
  const std::size_t n = structure.size();
  const std::size_t energy_arc = structure.energy_arc();
  std::vector<double> s;
  s.reserve(structure.free_arcs());
  double t = 0.0, V = 0.0, E = p.E0;
  for (std::size_t i = 0; i < n; ++i) {
    const ArcKind kind = structure[i];
    const double time_left = tf - t;
    double tau;
    if (i == energy_arc) {
      tau = std::min(time_left, DurationToExhaust(kind, p.a, p.b, V, E));
    } else if (i == n - 1) {
      tau = time_left;
    } else {
      double longest = time_left;
      if (kind != ArcKind::kGlide) {
        longest = std::min(longest, DurationToExhaust(kind, p.a, p.b, V, E));
      }
      const double want = i < durations.size() ? durations[i] : 0.0;
      const double fraction = longest > 0.0 ? std::clamp(want / longest, 0.0, 1.0) : 0.0;
      s.push_back(fraction);
      tau = fraction * longest;
    }
    const ArcEnd<double> end =
        kind == ArcKind::kGlide ? Glide(p.a, V, tau) : FullThrust(p.a, p.b, V, tau);
    t += tau;
    V = end.V;
    E -= end.E;
  }
  return s;
}

}  // namespace

std::optional<std::vector<double>> BangBangOptimumFractions(const Structure& structure,
                                                            const ModelParameters& p, double tf) {
  if (SwimsTheGlobalOptimum(structure) || !(tf > 0.0) || !std::isfinite(tf)) return std::nullopt;
  // Without a cruise a valid structure alternates full thrust and glides
  // from full thrust: its family holds every control with at most this many
  // full-thrust arcs.
  const std::size_t thrusts = (structure.size() + 1) / 2;
  const double Tc = CriticalTime(p);
  // The farthest of {1,0} (one full-thrust arc, to Tc: for tf <= Tc it is
  // {1}, full thrust to tf) and each family's Lagrange point.
  std::vector<double> best = {std::min(Tc, tf), std::max(0.0, tf - Tc)};
  const ArcEnd<double> accel = FullThrust(p.a, p.b, 0.0, std::min(Tc, tf));
  double best_distance = accel.D + (tf > Tc ? Glide(p.a, accel.V, tf - Tc).D : 0.0);
  for (std::size_t j = 2; j <= thrusts && tf > Tc; ++j) {
    const BangBangPoint at = BangBangLagrangePoint(p, tf, j);
    if (!at.above_edge) break;  // no family has a Lagrange point: {1,0}
    if (!at.found) return std::nullopt;
    // Just above the band's edge a point swims farther than the smaller
    // family's optimum by less than rounding (the gain grows as the square
    // of tf - edge), but its derivatives differ at first order: it is kept
    // unless it swims shorter by more than rounding.
    if (!(at.distance >= best_distance * (1.0 - 4.0 * std::numeric_limits<double>::epsilon()))) {
      continue;
    }
    best_distance = std::max(best_distance, at.distance);
    best.assign(1, at.t_hi);
    for (std::size_t c = 1; c < j; ++c) {
      best.push_back((at.w - at.u) / (p.a * at.w * at.u));
      best.push_back(at.t_hi - at.t_lo);
    }
    best.push_back(at.w / (p.a * at.u * (at.w + at.u)));
  }
  std::vector<double> s = FractionsForDurations(structure, p, tf, best);
  // The check of the walk: these fractions swim the point's distance.
  const double here = EvaluateStructure<double>(structure, s.data(), p.a, p.b, p.E0, tf);
  if (!(std::abs(here - best_distance) <= 1e-12 * best_distance)) return std::nullopt;
  return s;
}

namespace {

// The candidate's optimum where it takes no search: {1,uc,0} by Pontryagin,
// a structure without a free arc in closed form, one that holds the global
// optimum by placing it, and a bang-bang one, while the optimum cruises, at
// its family's Lagrange point (the last two unless
// options.search_every_structure).
struct ExactFractions {
  std::vector<double> fractions;
  const char* method = "";
};
std::optional<ExactFractions> FractionsAndMethodWithoutSearch(const Structure& structure,
                                                              const ModelParameters& p, double tf,
                                                              const SolverOptions& options) {
  if (structure == CruiseGlide()) return ExactFractions{{CruiseGlideFraction(p, tf)}, "pontryagin"};
  if (structure.free_arcs() == 0) return ExactFractions{{}, "closed form"};
  if (!options.search_every_structure) {
    if (auto s = GlobalOptimumFractions(structure, p, tf)) {
      return ExactFractions{std::move(*s), "pontryagin"};
    }
    if (auto s = BangBangOptimumFractions(structure, p, tf)) {
      return ExactFractions{std::move(*s), kBangBangMethod};
    }
  }
  return std::nullopt;
}

std::optional<CandidateSolution> SolveWithoutSearch(const Structure& structure,
                                                    const ModelParameters& p, double tf,
                                                    const SolverOptions& options) {
  // {1,uc,0} as SolveCruiseGlide() finishes it (its own collapse tolerance).
  if (structure == CruiseGlide()) return SolveCruiseGlide(p, tf);
  std::optional<ExactFractions> exact = FractionsAndMethodWithoutSearch(structure, p, tf, options);
  if (!exact) return std::nullopt;
  return Finish(structure, std::move(exact->fractions), p, tf, exact->method, options);
}

// {1,uc,0}'s Pontryagin distance at tf; NaN if its root fails.
double OptimumDistance(const ModelParameters& p, double tf) {
  const std::optional<Optimum> optimum = OptimumAt(p, tf);
  return optimum ? optimum->distance : std::numeric_limits<double>::quiet_NaN();
}

// A candidate that holds the optimum (solved in closed form or placed, or a
// singular family however it was solved) and swims it to 1e-12 of its
// distance. A bang-bang structure's search or Lagrange point does not count,
// however close it comes: it is not the optimum (which is unique, and
// cruises there).
bool SwimsOptimum(const CandidateSolution& solution, double optimum) {
  const bool holds = (solution.method != kSearchMethod && solution.method != kBangBangMethod) ||
                     SwimsTheGlobalOptimum(solution.structure);
  return holds && std::abs(solution.distance - optimum) <= 1e-12 * optimum;
}

}  // namespace

std::optional<std::vector<double>> FractionsWithoutSearch(const Structure& structure,
                                                          const ModelParameters& p, double tf,
                                                          const SolverOptions& options) {
  if (!(tf > 0.0) || !std::isfinite(tf)) {
    throw std::invalid_argument("FractionsWithoutSearch: tf must be positive and finite");
  }
  std::optional<ExactFractions> exact = FractionsAndMethodWithoutSearch(structure, p, tf, options);
  if (!exact) return std::nullopt;
  return std::move(exact->fractions);
}

CandidateSolution SolveCandidate(const Structure& structure, const ModelParameters& p, double tf,
                                 const SolverOptions& options) {
  if (!(tf > 0.0) || !std::isfinite(tf)) {
    throw std::invalid_argument("SolveCandidate: tf must be positive and finite");
  }
  if (auto solution = SolveWithoutSearch(structure, p, tf, options)) return std::move(*solution);
  return PolishAndSnap(structure, p, tf, GridStarts(structure, p, tf, options), options);
}

CandidateSolution RefineCandidate(const Structure& structure, const ModelParameters& p, double tf,
                                  const std::vector<double>& start, const SolverOptions& options) {
  if (start.size() != structure.free_arcs() || structure == CruiseGlide() ||
      structure.free_arcs() == 0) {
    return SolveCandidate(structure, p, tf, options);
  }
  if (auto solution = SolveWithoutSearch(structure, p, tf, options)) return std::move(*solution);
  // Every structure is solved exactly by its callers' account (no
  // confirmation of a continuation follows) unless every one is searched:
  // where placing its optimum failed, a global search, not a local one.
  if (!options.search_every_structure) return SolveCandidate(structure, p, tf, options);
  return PolishAndSnap(structure, p, tf, {start}, options);
}

OptimalSolution SolveOptimal(const std::vector<Structure>& candidates, const ModelParameters& p,
                             double tf, const SolverOptions& options) {
  if (candidates.empty()) throw std::invalid_argument("SolveOptimal: no candidate structure");
  OptimalSolution out;
  for (const auto& c : candidates) {
    out.candidates.push_back(SolveCandidate(c, p, tf, options));
    const double d = out.candidates.back().distance;
    if (d > out.candidates[out.best].distance + 1e-9) out.best = out.candidates.size() - 1;
  }
  const double optimum = OptimumDistance(p, tf);
  for (std::size_t i = 0; i < out.candidates.size(); ++i) {
    if (SwimsOptimum(out.candidates[i], optimum)) {
      out.best = i;
      break;
    }
  }
  return out;
}

CandidateSolution SolveOptimalWinner(const std::vector<Structure>& candidates,
                                     const ModelParameters& p, double tf,
                                     const SolverOptions& options) {
  if (candidates.empty()) {
    throw std::invalid_argument("SolveOptimalWinner: no candidate structure");
  }
  if (!(tf > 0.0) || !std::isfinite(tf)) {
    throw std::invalid_argument("SolveOptimalWinner: tf must be positive and finite");
  }
  const double optimum = OptimumDistance(p, tf);
  for (const auto& c : candidates) {
    std::optional<CandidateSolution> solution = SolveWithoutSearch(c, p, tf, options);
    // A singular family searched (options.search_every_structure) counts too.
    if (!solution && SwimsTheGlobalOptimum(c)) solution = SolveCandidate(c, p, tf, options);
    if (solution && SwimsOptimum(*solution, optimum)) return std::move(*solution);
  }
  return SolveOptimal(candidates, p, tf, options).winner();
}

double MinimumTime(const Structure& structure, const ModelParameters& p, double distance,
                   const SolverOptions& options, CandidateSolution* at) {
  double horizon = 0.0;
  const double t = SearchMinimumTime(
      p, distance,
      [&](double tf) { return SolveCandidate(structure, p, tf, options).distance - distance; },
      [&](double tf) {
        const CandidateSolution sol = SolveCandidate(structure, p, tf, options);
        using Jet1 = ceres::Jet<double, 1>;
        const Jet1 D = OptimalDistance(sol, p.a, Jet1(p.b), Jet1(p.E0), Jet1(tf, 0));
        return std::make_pair(D.a - distance, D.v[0]);
      },
      &horizon);
  if (at) *at = SolveCandidate(structure, p, std::isfinite(t) ? t : horizon, options);
  return t;
}

}  // namespace swimfit
