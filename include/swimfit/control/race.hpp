// The geometry of a real race around the aerobic optimum: the dive start and
// the turns, which the model of the free swimming (control/aerobic.hpp) does
// not describe.
//
// A race of distance d in a pool of length L has n = d/L - 1 turns. The
// start covers start_distance metres in start_time seconds and hands over to
// the free swimming at start_speed; each turn covers turn_distance metres in
// turn_time seconds. The free swimming is the optimum of the aerobic model
// over the rest, d - start_distance - n*turn_distance metres, from
// start_speed, with two simplifications: the speed is continuous across a
// turn (the push-off returns the swimmer at the speed she arrived with), and
// the start and the turns leave the store where it was (the aerobic supply
// pays for their work). With start_distance = turn_distance = 0 and
// start_speed = 0 it is the model's race from rest in one straight length.
//
// The turns model (TurnsGeometry) is the case turn_time = 0: the push-off
// carries the swimmer turn_distance metres for nothing, so that a turn
// costs the time of swimming the rest of the turn section at her own speed.
// The time through the section then scales with her speed, as measured:
// slower swimmers turn slower.
#ifndef SWIMFIT_CONTROL_RACE_HPP_
#define SWIMFIT_CONTROL_RACE_HPP_

#include <optional>

#include "swimfit/control/aerobic.hpp"

namespace swimfit {

struct RaceGeometry {
  double pool_length = 50.0;    // m
  double start_distance = 0.0;  // m, from the block
  double start_time = 0.0;      // s, to start_distance
  double start_speed = 0.0;     // m/s, at start_distance
  double turn_distance = 0.0;   // m, the section around each wall
  double turn_time = 0.0;       // s, through that section
};

// The gain of a freestyle turn, in metres per wall: the distance the push-off
// carries the swimmer beyond what her swimming covers in the same time.
// Measured in the men's 1500 m final of the 2018 short-course world
// championships (Hangzhou; Charles University race analysis, "the turns -
// 5 m in and 5 m out - represent 39.33 % of the total distance and race
// time", explorer.cuni.cz/publication/567663): the medallists covered each
// 10 m turn section in 5.00-5.09 s, against 1500 - 59*10 = 910 m of pure
// swimming in 549-554 s (1.64-1.66 m/s), a gain of 10 - 1.65*5.05 = 1.7 to
// 1.8 m a turn.
inline constexpr double kDefaultTurnGain = 1.8;

// The start section of race analysis: the dive, the flight and the
// underwater phase to the distance `distance` (15 m), reached at `time`
// seconds at the speed `speed`, where the free swimming takes over.
struct RaceStart {
  double distance = 15.0;  // m
  double time = 0.0;       // s
  double speed = 0.0;      // m/s
};

// The turns model in a pool of `pool_length_m` metres (50, 25 or 22.86):
// a race from rest in the water, or through `start` when one is given, and
// at each wall the push-off gains `turn_gain` metres (turn_time = 0).
RaceGeometry TurnsGeometry(double pool_length_m, double turn_gain,
                           const std::optional<RaceStart>& start = std::nullopt);

// Turns in a race of `distance` metres: distance/pool_length - 1, rounded
// to the nearest whole length, at least 0.
int TurnCount(const RaceGeometry& g, double distance);

// The free-swimming part of a race of `distance` metres.
struct FreeSwim {
  double distance = 0.0;    // m
  double fixed_time = 0.0;  // s of start and turns
};
// Throws std::invalid_argument when the start and turns leave no free
// swimming (distance too short for the geometry).
FreeSwim FreeSwimOf(const RaceGeometry& g, double distance);

// The distance covered at time T in a race whose length fixes the turns:
// D = start + turns + D*_free(T - fixed time; start_speed), templated for
// Jets through the aerobic optimum `free` solved at T - fixed time. Exact
// derivatives in b, E0, sigma and T, and in a when it is a Jet too.
template <typename T, typename A>
T RaceDistance(const RaceGeometry& g, double race_distance, const AerobicSolution& free, const A& a,
               const T& b, const T& E0, const T& sigma, const T& time) {
  const FreeSwim f = FreeSwimOf(g, race_distance);
  const double fixed_distance = race_distance - f.distance;
  return fixed_distance + AerobicOptimalDistance(free, a, b, E0, sigma, time - f.fixed_time);
}

// The free-swimming optimum of a race of `race_distance` metres at time T,
// and the race's minimum time. Throw std::invalid_argument as SolveAerobic
// and FreeSwimOf, and when T does not leave time to swim.
AerobicSolution SolveRace(const AerobicParameters& p, const RaceGeometry& g, double race_distance,
                          double time);
// SolveRace by RefineAerobic from `near`, a solution of the same race at
// nearby parameters (continuation).
AerobicSolution RefineRace(const AerobicParameters& p, const RaceGeometry& g, double race_distance,
                           double time, const AerobicSolution& near);
double RaceMinimumTime(const AerobicParameters& p, const RaceGeometry& g, double race_distance);
// The same from `free`, SolveRace of these parameters at a time near the
// minimum (AerobicMinimumTime from a nearby optimum).
double RaceMinimumTime(const AerobicParameters& p, const RaceGeometry& g, double race_distance,
                       const AerobicSolution& free);

// The time at which a race of `race_distance` metres, swum as the optimum
// `free` of its free swimming (SolveRace), passes `at` metres from the
// start. A swimmer at a wall has not yet pushed off: the walls before `at`
// count, not the one at `at`. Throws std::invalid_argument for `at` inside
// the start or beyond the finish.
double RaceTimeAtDistance(const AerobicParameters& p, const RaceGeometry& g, double race_distance,
                          const AerobicSolution& free, double at);

}  // namespace swimfit

#endif  // SWIMFIT_CONTROL_RACE_HPP_
