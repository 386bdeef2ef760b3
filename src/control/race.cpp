#include "swimfit/control/race.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace swimfit {

RaceGeometry TurnsGeometry(double pool_length_m, double turn_gain,
                           const std::optional<RaceStart>& start) {
  RaceGeometry g;
  g.pool_length = pool_length_m;
  g.turn_distance = turn_gain;
  if (start) {
    g.start_distance = start->distance;
    g.start_time = start->time;
    g.start_speed = start->speed;
  }
  return g;
}

int TurnCount(const RaceGeometry& g, double distance) {
  return std::max(0, static_cast<int>(std::lround(distance / g.pool_length)) - 1);
}

FreeSwim FreeSwimOf(const RaceGeometry& g, double distance) {
  const int n = TurnCount(g, distance);
  FreeSwim f;
  f.distance = distance - g.start_distance - n * g.turn_distance;
  f.fixed_time = g.start_time + n * g.turn_time;
  if (!(f.distance > 0.0)) {
    throw std::invalid_argument("the start and the turns leave no free swimming in this race");
  }
  return f;
}

namespace {

// The free swimming's duration of a race swum in `time`.
double FreeSwimTime(const RaceGeometry& g, double race_distance, double time) {
  const FreeSwim f = FreeSwimOf(g, race_distance);
  if (!(time > f.fixed_time)) {
    throw std::invalid_argument("the race time does not cover the start and the turns");
  }
  return time - f.fixed_time;
}

}  // namespace

AerobicSolution SolveRace(const AerobicParameters& p, const RaceGeometry& g, double race_distance,
                          double time) {
  return SolveAerobic(p, FreeSwimTime(g, race_distance, time), g.start_speed);
}

AerobicSolution RefineRace(const AerobicParameters& p, const RaceGeometry& g, double race_distance,
                           double time, const AerobicSolution& near) {
  return RefineAerobic(p, FreeSwimTime(g, race_distance, time), g.start_speed, near);
}

double RaceMinimumTime(const AerobicParameters& p, const RaceGeometry& g, double race_distance) {
  const FreeSwim f = FreeSwimOf(g, race_distance);
  return f.fixed_time + AerobicMinimumTime(p, f.distance, g.start_speed);
}

double RaceMinimumTime(const AerobicParameters& p, const RaceGeometry& g, double race_distance,
                       const AerobicSolution& free) {
  const FreeSwim f = FreeSwimOf(g, race_distance);
  return f.fixed_time + AerobicMinimumTime(p, f.distance, g.start_speed, free);
}

double RaceTimeAtDistance(const AerobicParameters& p, const RaceGeometry& g, double race_distance,
                          const AerobicSolution& free, double at) {
  if (!(at > g.start_distance) || !(at <= race_distance * (1.0 + 1e-12))) {
    throw std::invalid_argument("a split must lie between the end of the start and the finish");
  }
  // Walls strictly before `at`: the wall at `at` itself is still ahead of the push-off.
  const int walls_total = TurnCount(g, race_distance);
  const int walls_before = std::clamp(
      static_cast<int>(std::ceil(at / g.pool_length * (1.0 - 1e-12))) - 1, 0, walls_total);
  const double free_distance = at - g.start_distance - walls_before * g.turn_distance;
  return g.start_time + walls_before * g.turn_time + AerobicTimeAtDistance(p, free, free_distance);
}

}  // namespace swimfit
