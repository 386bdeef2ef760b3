// Simulated pacing: any strategy a user gives, integrated by CVODES
// (SimulatePacing, planning/pacing.hpp), against the optimal plan.
//
// Strategies (what `swimfit simulate --strategy` accepts):
//  * all-out: u = 1 until the energy runs out, then u = 0 (eq. 28, then the
//    glide of eq. 32): the {1} control carried past Tc.
//  * even: full thrust up to one target speed V, then hold it (u = a*V^2/b,
//    eq. 34) to the finish. V is chosen so that the race takes the target
//    time if the energy lasts (closed form, from model/arcs.hpp); without a
//    target time, the fastest V whose energy lasts exactly to the finish
//    (the best even pace: what even pacing costs against the optimum).
//  * negative-split P / positive-split P: like even, but the second half's
//    target speed is (1 + P/100) (negative) or (1 - P/100) (positive) times
//    the first half's; at half distance the swimmer accelerates (u = 1) or
//    eases off (u = 0) to the new speed. Both speeds are chosen so that the
//    race takes the target time if the energy lasts (or, without a target
//    time, the fastest such pair whose energy lasts to the finish).
//  * profile FILE: a CSV with a header, either `t,u` (time (s) -> u from
//    then on; the first row at t = 0) or `distance_m,speed` (distance (m) ->
//    target speed (m/s) from then on; the first row at 0; speed 0 = glide).
// Whatever the strategy, u = 0 once E reaches 0, and the result says where.
#ifndef SWIMFIT_PLANNING_SIMULATE_HPP_
#define SWIMFIT_PLANNING_SIMULATE_HPP_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "swimfit/planning/pacing.hpp"
#include "swimfit/planning/plan.hpp"

namespace swimfit {

enum class StrategyKind {
  kAllOut,
  kEvenPace,
  kNegativeSplit,
  kPositiveSplit,
  kTimeProfile,   // t -> u
  kSpeedProfile,  // distance -> target speed
};

// The back half's speed over the front half's in a split of `percent` %:
// 1 + P/100 for a negative split, 1 − P/100 for a positive one (the one
// definition `simulate` and the split sheet share).
double BackHalfSpeedRatio(bool negative_split, double percent);

// "all-out", "even", "negative-split", "positive-split", "profile".
std::optional<StrategyKind> ParseStrategyKind(std::string_view text);
std::string StrategyName(StrategyKind kind);

struct Strategy {
  StrategyKind kind = StrategyKind::kAllOut;
  // even / splits: the finishing time aimed at (s); default: the fastest
  // pace of that shape whose energy lasts exactly to the finish.
  std::optional<double> target_time;
  double split_percent = 0.0;  // negative/positive split, in [0, 100)
  // Profiles (from ReadProfile): the law and where it came from.
  std::vector<ControlPiece> time_profile;  // t_end of row i = t of row i+1
  std::vector<SpeedTarget> speed_profile;
  std::string source;  // the profile file
};

// Reads a profile CSV (`t,u` or `distance_m,speed`, header required, '#'
// comments and blank lines allowed). Throws Error(kProfile, path, line,
// reason) for an unreadable or empty file, an unknown header, a row with the
// wrong number of fields or a non-number, u outside [0, 1], a negative
// speed, a first row not at 0, and times or distances that are not strictly
// increasing (unsorted or duplicate).
Strategy ReadProfile(const std::string& path);
Strategy ParseProfile(std::string_view text, const std::string& path);

struct SimulationOptions {
  double distance_m = 100.0;  // the race
  // If set: report the distance reached in this time instead of the finish.
  std::optional<double> time_limit;
  Pool pool = *ParsePool("50m");
  double resolution = 0.1;  // s between trajectory samples; <= 0: none
  CvodesOptions cvodes;
};

struct SimulationResult {
  Strategy strategy;
  std::string description;           // "even pace at 2.135 m/s (target 48.30 s)"
  std::vector<SpeedTarget> targets;  // the speed law used (even, splits)
  PacingRun run;

  bool finished = false;          // reached the distance (distance mode)
  double finish_time = 0.0;       // s (distance mode)
  double distance_reached = 0.0;  // m (at the finish or the time limit)
  double energy_left = 0.0;       // J/kg
  bool energy_ran_out = false;
  double exhaustion_time = 0.0;      // s
  double exhaustion_distance = 0.0;  // m

  // Against the optimum. Distance mode: finish_time - T*(D). Time mode:
  // time_limit - T*(distance_reached), i.e. how much sooner the optimal plan
  // covers the same distance. Both >= 0 since the plan is optimal.
  double optimal_time = 0.0;
  double seconds_lost = 0.0;
  double metres_short = 0.0;  // time mode: D*(time_limit) - distance_reached

  std::vector<Split> lap_splits;  // distance mode
  std::vector<Split> fifty_splits;
  std::vector<TrajectorySample> trajectory;
};

// Simulates `strategy`. Throws Error(kProfile, strategy.source, 0,
// reason) for a strategy that cannot be swum: a target time below T*(D) (no
// pacing reaches it), a target speed at or above Ve, a split percentage
// outside [0, 100), a profile that does not reach the distance in 100 T*(D);
// Error(kUsage) for a bad distance, time limit or parameters.
SimulationResult Simulate(const ModelParameters& p, const Strategy& strategy,
                          const SimulationOptions& options);

// A speed-target law swum in closed form (model/arcs.hpp) with the energy
// ignored: full thrust up to each target, a glide down to it, then the
// cruise at it (eq. 34). What the CVODES simulation must reproduce while the
// energy lasts.
struct IdealPace {
  double time = 0.0;    // to swim the distance (s)
  double energy = 0.0;  // spent (J/kg); may exceed E0
};
IdealPace SwimSpeedTargets(const ModelParameters& p, const std::vector<SpeedTarget>& targets,
                           double distance_m);

// The even-pace target speed V such that full thrust to V, then V held,
// covers `distance_m` in `target_time` (energy ignored); nullopt when even
// full thrust is too slow.
std::optional<double> EvenPaceSpeed(const ModelParameters& p, double distance_m,
                                    double target_time);

// The optimal plan's own control as a time profile (t -> u), for checks.
Strategy OptimalControlProfile(const RacePlan& plan);

}  // namespace swimfit

#endif  // SWIMFIT_PLANNING_SIMULATE_HPP_
