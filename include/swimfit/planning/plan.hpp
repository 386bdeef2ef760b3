// Race plans: the minimum-time plan of the Wang & Wang (2006) model for a
// race distance, with its splits and trajectory.
//
// Minimum time T*(D) and maximum distance D*(T) are the two faces of the same
// optimal-control problem (eq. 12 maximises D in a given tf; T*(D) is the tf
// at which D*(tf) = D, D* increasing in tf). The winning control is {1,uc,0}
// (section 3; tests/test_optimal.cpp checks it against the nine other
// candidates and a brute force), solved exactly by Pontryagin's conditions
// (SolveCruiseGlide); for D <= Dmax = E0/b it is full thrust {1} (eq. 29),
// and just above Tc it degenerates to {1,0}.
//
// The model has no dive, no turns and no underwater phase: the pool length
// only decides where the splits are taken. Every number here comes from the
// closed-form arcs of model/arcs.hpp through control/trajectory.hpp.
#ifndef SWIMFIT_PLANNING_PLAN_HPP_
#define SWIMFIT_PLANNING_PLAN_HPP_

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "swimfit/control/optimal.hpp"
#include "swimfit/control/trajectory.hpp"
#include "swimfit/io/records.hpp"  // kMetresPerYard

namespace swimfit {

// A pool: where laps end. Splits are counted in the pool's unit (metres, or
// yards for a 25-yard pool), so "every 50" means 50 m or 50 yd.
struct Pool {
  std::string name;        // "25m", "50m", "25yd"
  double length_m = 50.0;  // 25, 50, 22.86
  double unit_m = 1.0;     // 1 (m) or 0.9144 (yd)
  std::string unit;        // "m" or "yd"
  double length_in_unit() const { return length_m / unit_m; }
};

// "25m", "50m", "25yd"; also the record files' pool codes "SCM", "LCM",
// "SCY" (case-insensitive). nullopt for anything else.
std::optional<Pool> ParsePool(std::string_view text);
// The number of lengths of `pool` in a race of `distance` (in the pool's
// unit) when it is a positive whole number (to 1e-9 of a length), else
// nullopt.
std::optional<int> WholeLengths(double distance, const Pool& pool);

// The three pools, in that order.
const std::vector<Pool>& StandardPools();

// A split: the time at which the swimmer passes `distance_m`.
struct Split {
  double distance_m = 0.0;        // cumulative distance (m)
  double distance_in_unit = 0.0;  // the same in the pool's unit (m or yd)
  double time = 0.0;              // cumulative time (s)
  double interval = 0.0;          // since the previous split of the same list (s)
  double speed = 0.0;             // V at the split (m/s)
};

// One point of a trajectory.
struct TrajectorySample {
  double t = 0.0;  // s
  double D = 0.0;  // m swum
  double V = 0.0;  // m/s
  double u = 0.0;  // normalised force in [0, 1] (of the arc that starts at t)
  double E = 0.0;  // J/kg left
};

struct PlanOptions {
  // Seconds between trajectory samples (the finish is always sampled);
  // <= 0 or not finite: no trajectory.
  double resolution = 0.1;
};

// The minimum-time plan for one race.
struct RacePlan {
  ModelParameters model;
  Pool pool;
  double distance_m = 0.0;
  double time = 0.0;               // T*(D) (s)
  double critical_time = 0.0;      // Tc (s), eq. 29 with equality
  double critical_distance = 0.0;  // Dmax = E0/b (m)
  CandidateSolution solution;      // {1,uc,0} at tf = time
  Structure structure;             // what it is: {1}, {1,0} or {1,uc,0}

  // Full thrust (u = 1) from the start until t1.
  double full_thrust_end_time = 0.0;      // t1 (s)
  double full_thrust_end_distance = 0.0;  // m
  double full_thrust_end_speed = 0.0;     // m/s (= Vc when a cruise follows)

  // The singular cruise at Vc with u = uc = a*Vc^2/b (eqs. 26, 27, 34).
  bool has_cruise = false;
  double cruise_speed = 0.0;     // Vc (m/s)
  double cruise_force = 0.0;     // uc
  double cruise_end_time = 0.0;  // t2 (s)

  // Energy: runs out at the end of the last powered arc when tf > Tc (eq. 11
  // binds); otherwise it is left over and the race is full thrust.
  bool energy_runs_out = false;
  double exhaustion_time = 0.0;      // s
  double exhaustion_distance = 0.0;  // m
  double energy_left = 0.0;          // E(tf) (J/kg)

  // The closing glide (u = 0): 1/(2*a*Vc) s for {1,uc,0}.
  bool has_glide = false;
  double glide_start_time = 0.0;
  double glide_start_distance = 0.0;
  double glide_duration = 0.0;
  double finish_speed = 0.0;  // V(tf) (m/s)

  std::vector<Split> lap_splits;    // at every pool length, the finish last
  std::vector<Split> fifty_splits;  // every 50 (pool unit), the finish last
  std::vector<TrajectorySample> trajectory;
};

// T*(D): the minimum time to swim `distance_m` (> 0). Throws
// std::invalid_argument for a bad distance or parameters.
double MinimumRaceTime(const ModelParameters& p, double distance_m);
// D*(T): the farthest distance in `tf` (> 0) s.
double MaximumDistance(const ModelParameters& p, double tf);

// The plan. Throws Error(kUsage, "", 0, reason) when the parameters are
// not positive and finite or the distance is not positive, finite and a
// whole number of pool lengths.
RacePlan MinimumTimePlan(const ModelParameters& p, double distance_m, const Pool& pool,
                         const PlanOptions& options = {});

// The state of a trajectory (arcs from EvaluateStructure) at time t, from the
// arcs' closed forms; t beyond the last arc is clamped to its end.
TrajectorySample StateAt(const std::vector<TrajectoryArc<double>>& arcs, double a, double b,
                         double t);
// Samples at 0, resolution, 2*resolution, ... and at the trajectory's end.
std::vector<TrajectorySample> SampleTrajectory(const std::vector<TrajectoryArc<double>>& arcs,
                                               double a, double b, double resolution);
// Splits at the given increasing distances (TimeAtDistance), with intervals
// between consecutive ones; distances beyond the trajectory get time = +inf.
std::vector<Split> SplitsAt(const std::vector<TrajectoryArc<double>>& arcs, double a, double b,
                            const std::vector<double>& distances_m, double unit_m = 1.0);
// The distances where a race of `distance_m` is split: every `every_m`
// metres, the finish last.
std::vector<double> SplitDistances(double distance_m, double every_m);

// Throws Error(kUsage) unless a, b and E0 lie in their valid ranges
// (core/limits.hpp): the check every planning entry point makes before it
// solves anything.
void ValidateParameters(const ModelParameters& p);

}  // namespace swimfit

#endif  // SWIMFIT_PLANNING_PLAN_HPP_
