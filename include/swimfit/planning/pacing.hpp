// Feedback pacing laws, swum by CVODES: the control u is decided from the
// state as the race goes (a target speed reached, the energy run out, a new
// target from a distance on), and the ode layer integrates each constant-u
// segment up to the next event that could change it.
#ifndef SWIMFIT_PLANNING_PACING_HPP_
#define SWIMFIT_PLANNING_PACING_HPP_

#include <optional>
#include <string>
#include <vector>

#include "swimfit/ode/cvodes_integrator.hpp"

namespace swimfit {

struct SpeedTarget {
  double from_distance = 0.0;  // m: the target holds from here on
  double speed = 0.0;          // m/s, in [0, Ve); 0 means glide
};

// A pacing law. Exactly one of the two lists is non-empty.
struct PacingLaw {
  // u in time: pieces[i].u on [pieces[i-1].t_end, pieces[i].t_end); the last
  // piece's u also holds after its t_end (which may be +inf).
  std::vector<ControlPiece> time_pieces;
  // A target speed in distance (the first from 0, strictly increasing): u = 1
  // while V < target, u = 0 while V > target, and u = a*target^2/b (the
  // cruise force of eq. 34, which holds V at the target) once it is reached.
  std::vector<SpeedTarget> speed_targets;
};

// A switch of the control during a simulation.
struct PacingEvent {
  IntegratedState state;
  double u = 0.0;    // the control from here on
  std::string what;  // "target speed reached", "energy exhausted", ...
};

struct PacingRun {
  IntegratedState final_state;    // at the stop
  bool reached_distance = false;  // stopped at stop_distance (not the time)
  // Where E reached 0; from then on u = 0 whatever the law says.
  std::optional<IntegratedState> exhausted;
  std::vector<IntegratedState> samples;    // at the sample times reached
  std::vector<IntegratedState> crossings;  // at the crossing distances reached
  std::vector<PacingEvent> events;
};

// Swims `law` from V = 0, E = E0, D = 0 until D reaches stop_distance (may be
// +inf) or t reaches stop_time (finite: the horizon), whichever comes first.
// Every switch of u is a state event (V on the target speed, D on a target's
// start or on a crossing distance, E = 0) or a time the law gives; the
// integrator restarts there, so no step straddles a discontinuity of u.
// Sample times and crossing distances must be sorted. Throws
// std::invalid_argument for a bad law (u outside [0, 1], times or distances
// not increasing, a target speed outside [0, Ve)) and Error(kSolver)
// when CVODES fails.
PacingRun SimulatePacing(double a, double b, double E0, const PacingLaw& law, double stop_distance,
                         double stop_time, const std::vector<double>& sample_times = {},
                         const std::vector<double>& crossing_distances = {},
                         const CvodesOptions& options = {});

}  // namespace swimfit

#endif  // SWIMFIT_PLANNING_PACING_HPP_
