// Optimal control of the Wang & Wang (2006) model: the farthest distance in a
// given time tf (eq. 12) for each candidate structure, and which one wins.
//
// What Pontryagin's principle (eqs. 17-27) says about {1,uc,0}, derived here
// because the code relies on it (tests/test_optimal.cpp checks each claim):
//  * Cruise speed. On the singular arc V = Vc = 1/sqrt(3*a*beta) (eq. 26), so
//    beta = 1/(3*a*Vc^2) and uc = a*Vc^2/b (eqs. 27, 34).
//  * Glide. On the closing glide u = 0, V = Vc/(1 + a*Vc*s) and the costate
//    obeys d(lambda1)/dt = 1 + 2*a*V*lambda1 (eq. 22) with lambda1(tf) = 0
//    (eq. 18). Its solution gives lambda1(t2) = -g/(1 + a*Vc*g), g = tf - t2
//    the glide's duration. Continuity of the switching function
//    lambda1 + beta*V = 0 at t2 (eq. 24) then forces
//        g = tf - t2 = 1/(2*a*Vc),
//    so the glide ends at speed 2*Vc/3 after ln(3/2)/a metres (1.267 m for
//    a = 0.32), whatever tf and E0.
//  * Full thrust lasts until V reaches Vc (V is continuous), and the energy
//    constraint E(t2) = 0 fixes Vc: b*D1(Vc) + a*Vc^3*(t2 - t1) = E0.
//  * Sensitivities. dD*/dE0 = -lambda2 = beta = 1/(3*a*Vc^2) (metres per J/kg)
//    and dD*/dtf = -H = 2*Vc/3 (eq. 20: H = -V(tf) at tf).
//  * Existence. The singular solution needs t2 >= t1. For Tc < tf <
//    Tc + 1/(2*a*V(Tc)) it does not exist and the best {1,uc,0} is the
//    degenerate {1,0}: full thrust until E = 0 at Tc, then glide.
//  * Global optimality. No control u(t) in [0, 1] of any structure swims
//    farther in tf than this solution (with {1} for tf <= Tc and {1,0} in
//    the band above): with beta as the price of a joule, every control's
//    distance is bounded by a Lagrangian whose maximiser is this solution
//    (docs/optimality.md). A candidate that can swim it needs no search,
//    and nor does a bang-bang one: its family's optimum is the one solution
//    of its first-order conditions (BangBangOptimumFractions).
#ifndef SWIMFIT_CONTROL_OPTIMAL_HPP_
#define SWIMFIT_CONTROL_OPTIMAL_HPP_

#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "swimfit/control/structure.hpp"
#include "swimfit/control/trajectory.hpp"
#include "swimfit/core/error.hpp"

namespace swimfit {

// The model's parameters, per kilogram of swimmer.
struct ModelParameters {
  double a = 0.32;  // drag coefficient (1/m), eq. 3
  double b = 0.0;   // maximal propulsive force per kg (N/kg = m/s^2), eq. 4
  double E0 = 0.0;  // usable anaerobic energy store (J/kg), eq. 10
  double Ve() const { return TerminalSpeed(a, b); }
  double r() const { return RateConstant(a, b); }
};

// Throws Error(kind, file, 0, reason) unless a, b and E0 lie in their
// valid ranges (kDragRange, kForceRange, kEnergyRange in core/limits.hpp).
// `prefix` names the fields in the message: "--" for options (--a), "model."
// for a fit file (model.a).
void CheckModelParameters(const ModelParameters& p, ErrorKind kind, const std::string& file,
                          std::string_view prefix);

// Critical time Tc: when full thrust from rest has spent E0 (eq. 29 with
// equality). For tf <= Tc the optimum is {1}.
double CriticalTime(const ModelParameters& p);
// Distance swum by full thrust in Tc, Dmax = E0/b (full thrust spends b J/kg
// per metre).
double CriticalDistance(const ModelParameters& p);

struct SolverOptions {
  // Grid points per free arc for the global search (0: 65, 17, 8, 6 for one
  // to four free arcs, more beyond).
  int grid_points = 0;
  // Best grid points polished by BFGS.
  int polish_starts = 4;
  // Arcs shorter than this (s) count as collapsed.
  double collapse_tolerance = 1e-5;
  // Search the free fractions (grid + BFGS) of every structure with a free
  // arc but {1,uc,0}. By default none is searched (docs/optimality.md): a
  // structure that can swim the
  // Pontryagin solution of {1,uc,0}, which no control of any structure
  // beats, is solved by placing it there (the six singular candidates
  // always, the bang-bang ones while the optimum is {1} or {1,0}), and a
  // bang-bang one, while the optimum cruises, at its family's Lagrange
  // point. The search is the independent check.
  bool search_every_structure = false;
  friend bool operator==(const SolverOptions& x, const SolverOptions& y) {
    return x.grid_points == y.grid_points && x.polish_starts == y.polish_starts &&
           x.collapse_tolerance == y.collapse_tolerance &&
           x.search_every_structure == y.search_every_structure;
  }
};

// The best control of one structure for (p, tf).
struct CandidateSolution {
  Structure structure;            // the candidate
  Structure effective;            // what it is once zero-length arcs are dropped
  std::vector<double> fractions;  // the free fractions (trajectory.hpp)
  std::vector<TrajectoryArc<double>> arcs;
  double tf = 0.0;
  double distance = 0.0;     // D*(tf) within this structure (m)
  double energy_left = 0.0;  // E(tf) (J/kg)
  std::string method;        // "closed form", "pontryagin", "bang-bang optimum", "grid + BFGS"
  double collapse_tolerance = 1e-5;  // arcs shorter than this (s) do not count
  bool collapsed() const { return effective != structure; }
  // End times of the arcs of `effective` but the last: the switch times.
  std::vector<double> SwitchTimes() const;
  // Speed on the first cruise arc that has a length, or 0 if there is none.
  double CruiseSpeed() const;
  double CruiseForce() const;
};

// The best control within `structure`: for {1,uc,0} the Pontryagin solution
// above, for structures with no free arc the closed form. Otherwise the
// Pontryagin solution where `structure` can swim it (GlobalOptimumFractions;
// method "pontryagin"), else, for a bang-bang structure, its family's
// Lagrange point (BangBangOptimumFractions; method "bang-bang optimum").
// With options.search_every_structure, or where those roots fail, a global
// grid search over the free fractions followed by BFGS (Ceres) from the best
// grid points (method "grid + BFGS").
CandidateSolution SolveCandidate(const Structure& structure, const ModelParameters& p, double tf,
                                 const SolverOptions& options = {});

// SolveCandidate(structure, p, tf, options).fractions, to the bit, where it
// takes no search, without the trajectory (what a residual needs, with
// OptimalDistance's Jets at them); std::nullopt where SolveCandidate would
// search.
std::optional<std::vector<double>> FractionsWithoutSearch(const Structure& structure,
                                                          const ModelParameters& p, double tf,
                                                          const SolverOptions& options = {});

// A local solve: BFGS from `start` (the fractions of a nearby solution),
// for continuation along E0 or tf. Not a global search: callers confirm the
// end point with SolveCandidate(). Unless options.search_every_structure,
// every structure is solved exactly, as by SolveCandidate(): no search.
CandidateSolution RefineCandidate(const Structure& structure, const ModelParameters& p, double tf,
                                  const std::vector<double>& start,
                                  const SolverOptions& options = {});

// The Pontryagin solution of {1,uc,0} (exact up to a 1-D root).
CandidateSolution SolveCruiseGlide(const ModelParameters& p, double tf);

// The free fraction of {1,uc,0}'s full-thrust arc at the Pontryagin
// solution: t1/Tc, 1 for {1} (tf <= Tc) and for the degenerate {1,0}. The
// root SolveCruiseGlide solves, by Newton in t1; throws std::runtime_error
// if it fails.
double CruiseGlideFraction(const ModelParameters& p, double tf);

// The free fractions at which `structure` swims the Pontryagin solution of
// {1,uc,0} at tf (its {1} and {1,0} included), the global optimum over
// every control u in [0, 1] (docs/optimality.md): the first full-thrust
// arc ends where {1,uc,0}'s does, and, when that solution cruises, the first
// cruise follows it with only arcs of no length between and spends the rest
// of the store; every other free arc lasts 0. Returned only when
// EvaluateStructure() at those fractions gives {1,uc,0}'s distance to 1e-12
// of itself (a check of the walk: that they are optimal rests on the proof);
// std::nullopt when the structure cannot swim that solution (a bang-bang
// structure when the optimum cruises) or the root fails.
std::optional<std::vector<double>> GlobalOptimumFractions(const Structure& structure,
                                                          const ModelParameters& p, double tf);
// The free fractions at which a bang-bang `structure` (no cruise: full
// thrust and glides in turn, with k full-thrust arcs) swims its own optimum
// at tf, whatever tf: the farthest of {1,0} ({1} for tf <= Tc) and the one
// Lagrange point of each family with 2 to k full-thrust arcs, where every
// full-thrust arc ends at one speed w, every glide but the last at one speed
// u, and g(u) = g(w) = V(tf) for g(V) = V - mu*a*V^3 (docs/optimality.md,
// "The bang-bang candidates", proves that no other control of the family
// swims farther). Returned only when EvaluateStructure() at those fractions
// gives the point's distance to 1e-12 of itself; std::nullopt for a structure
// with a cruise, or when a root fails.
std::optional<std::vector<double>> BangBangOptimumFractions(const Structure& structure,
                                                            const ModelParameters& p, double tf);
// True when `structure` can swim that solution at every tf, as {1,uc,0}
// and the paper's five other singular candidates can (they hold it as a
// face): exactly the structures with a cruise. Its optimum is then the
// Pontryagin solution for every model and tf (where the root converges).
bool SwimsTheGlobalOptimum(const Structure& structure);

// D*(tf) of {1,uc,0} and what a calibration needs of it, without the
// trajectory: allocation-free, for the inner loop of a fit. Its Pontryagin
// root is solved in Vc, the same condition as SolveCruiseGlide's in t1, to
// which it agrees to about 1e-14 in D (in t1 too where Vc comes within 0.1 %
// of Ve, and Vc no longer fixes the race to that precision). The derivatives
// are those of OptimalDistance at the optimal fraction (envelope theorem):
// 1/(3*a*Vc^2) and 2*Vc/3 on the singular solution.
struct CruiseGlideValue {
  double distance = 0.0;  // D*(tf) (m)
  double dD_dE0 = 0.0;    // m per J/kg
  double dD_dtf = 0.0;    // m/s: the finish speed V(tf)
  double t1 = 0.0;        // end of full thrust (s)
  double Vc = 0.0;        // speed at t1 (m/s): the cruise speed when there is a cruise
  double cruise = 0.0;    // the cruise's duration t2 - t1 (s)
  bool singular = false;  // the cruise exists: tf > Tc + 1/(2*a*V(Tc))
};
// `Vc_guess` (m/s), when it is a possible cruise speed, starts the root
// search there: the cruise speed of a nearby solve, in a fit or a search.
CruiseGlideValue CruiseGlideOptimum(const ModelParameters& p, double tf,
                                    double Vc_guess = std::numeric_limits<double>::quiet_NaN());

// What CruiseGlideOptimum needs of the model whatever tf: Tc and V(Tc),
// where full thrust from rest has spent E0. A fit computes them once for all
// its records at one E0.
struct CruiseGlideLimits {
  double Tc = 0.0;    // s
  double V_Tc = 0.0;  // m/s
};
CruiseGlideLimits CruiseGlideLimitsOf(const ModelParameters& p);
// The same optimum with `limits` = CruiseGlideLimitsOf(p), to the bit.
CruiseGlideValue CruiseGlideOptimum(const ModelParameters& p, const CruiseGlideLimits& limits,
                                    double tf,
                                    double Vc_guess = std::numeric_limits<double>::quiet_NaN());

// T*(distance) of {1,uc,0}: MinimumTime(CruiseGlide(), ...) without the
// trajectory, allocation-free. On the singular solution it is one Newton root
// in the cruise speed, started at `Vc_guess` (m/s) when that is a possible
// cruise speed (the cruise speed of the record's own time, in a
// calibration); on {1} and {1,0} the general search with CruiseGlideOptimum
// at each step.
double CruiseGlideMinimumTime(const ModelParameters& p, double distance,
                              double Vc_guess = std::numeric_limits<double>::quiet_NaN());

struct OptimalSolution {
  std::vector<CandidateSolution> candidates;  // in the order given
  std::size_t best = 0;                       // index of the farthest
  const CandidateSolution& winner() const { return candidates[best]; }
};

// Every candidate solved. The winner is the earliest candidate that holds
// the proven optimum, {1,uc,0}'s Pontryagin solution (one solved without a
// search, closed form or placed, or a singular family however it was
// solved), and swims it to 1e-12 of its distance: no control swims farther
// (docs/optimality.md), and none that is not the optimum displaces it,
// however close. When no candidate is such, the winner is the farthest, the
// earliest in the list on a tie within 1e-9 m (so a structure that collapses
// into an earlier one does not displace it).
OptimalSolution SolveOptimal(const std::vector<Structure>& candidates, const ModelParameters& p,
                             double tf, const SolverOptions& options = {});

// SolveOptimal(candidates, p, tf, options).winner(), to the bit, without the
// searches it does not need: where a candidate solved without a search swims
// the optimum, the structures that would need one are not solved.
CandidateSolution SolveOptimalWinner(const std::vector<Structure>& candidates,
                                     const ModelParameters& p, double tf,
                                     const SolverOptions& options = {});

// D*(tf) of a solved candidate, re-evaluated with Jets at its optimal
// fractions. By the envelope theorem the derivatives with respect to b, E0 and
// tf at fixed fractions are those of the optimal value, so this gives exact
// derivatives for the Ceres residuals.
template <typename T>
T OptimalDistance(const CandidateSolution& solution, double a, const T& b, const T& E0,
                  const T& tf) {
  std::vector<T> s(solution.fractions.begin(), solution.fractions.end());
  return EvaluateStructure(solution.structure, s.data(), a, b, E0, tf);
}

// Minimum time to swim `distance` within `structure`: the tf with
// D*(tf) = distance (D* increases with tf). `at` receives the solution there.
// Returns +infinity when the structure does not swim `distance` within a
// horizon 2^60 times its first bracket (a {1,0} swimmer glides ever more
// slowly once the energy is gone: its glide covers ln(1 + a V1 t)/a, which
// grows without bound, but a metre more takes e^a times as long).
double MinimumTime(const Structure& structure, const ModelParameters& p, double distance,
                   const SolverOptions& options = {}, CandidateSolution* at = nullptr);

}  // namespace swimfit

#endif  // SWIMFIT_CONTROL_OPTIMAL_HPP_
