// An independent check of the closed forms: CVODES integrates the model
//     dV/dt = b*u - a*V^2,  dE/dt = -b*u*V,  dD/dt = V      (eqs. 5, 7)
// under a piecewise-constant control u(t), with no knowledge of the arcs'
// closed forms. Each piece is integrated separately (the control jumps at the
// switch times, so the integrator is re-initialised there rather than asked
// to step over a discontinuity).
#ifndef SWIMFIT_CHECK_CVODES_INTEGRATOR_HPP_
#define SWIMFIT_CHECK_CVODES_INTEGRATOR_HPP_

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace swimfit {

// u(t) = u on [previous piece's t_end, t_end).
struct ControlPiece {
  double t_end = 0.0;  // s
  double u = 0.0;      // normalised force in [0, 1]
};

struct IntegratedState {
  double t = 0.0;  // s
  double V = 0.0;  // m/s
  double E = 0.0;  // J/kg left
  double D = 0.0;  // m swum
};

struct CvodesOptions {
  double relative_tolerance = 1e-12;
  double absolute_tolerance = 1e-14;
  // Per CVode call, i.e. per piece (or per interval between samples within a
  // piece); long horizons (tf = 2000 s) need many.
  long max_steps = 10'000'000;
};

// Throws InputError(kSolver, "", 0, "CVODES failed at t = ...: <flag name>")
// when CVODES fails. Throws std::invalid_argument, with the reason, for bad
// input: no pieces; t_end not finite, not > 0 or not strictly increasing; u
// outside [0, 1]; a or b not finite and > 0; E0 not finite; a time outside
// [0, last t_end] or sample times not sorted; a negative or non-finite
// distance; options with non-positive tolerances or max_steps (constructor).
// E is not clamped: a control that overspends gives E < 0.
// A pacing law with feedback, for CvodesIntegrator::SimulatePacing(). Exactly
// one of the two lists is non-empty.
struct SpeedTarget {
  double from_distance = 0.0;  // m: the target holds from here on
  double speed = 0.0;          // m/s, in [0, Ve); 0 means glide
};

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
  IntegratedState final_state;  // at the stop
  bool reached_distance = false;  // stopped at stop_distance (not the time)
  // Where E reached 0; from then on u = 0 whatever the law says.
  std::optional<IntegratedState> exhausted;
  std::vector<IntegratedState> samples;    // at the sample times reached
  std::vector<IntegratedState> crossings;  // at the crossing distances reached
  std::vector<PacingEvent> events;
};

class CvodesIntegrator {
 public:
  explicit CvodesIntegrator(CvodesOptions options = {});

  // State at t_final (<= the last piece's t_end), from V = 0, E = E0, D = 0.
  IntegratedState Integrate(double a, double b, double E0,
                            const std::vector<ControlPiece>& pieces,
                            double t_final) const;

  // States at each of `times` (sorted, within the pieces).
  std::vector<IntegratedState> Sample(double a, double b, double E0,
                                      const std::vector<ControlPiece>& pieces,
                                      const std::vector<double>& times) const;

  // First time at which D reaches `distance` (>= 0; 0 gives t = 0), found by
  // CVODES root finding on g = D - distance; nullopt if it is not reached by
  // the last piece's t_end.
  std::optional<double> TimeToDistance(double a, double b, double E0,
                                       const std::vector<ControlPiece>& pieces,
                                       double distance) const;

  // Integrates a feedback pacing law from V = 0, E = E0, D = 0 until D
  // reaches stop_distance (may be +inf) or t reaches stop_time (finite: the
  // horizon), whichever comes first. Every switch of u is a state event found by CVODES root
  // finding (V on the target speed, D on a target's start or on a crossing
  // distance, E = 0) or a time the law gives; the integrator restarts there,
  // so no step straddles a discontinuity of u. Sample times and crossing
  // distances must be sorted. Throws std::invalid_argument for a bad law (u
  // outside [0, 1], times or distances not increasing, a target speed
  // outside [0, Ve)) and InputError(kSolver) when CVODES fails.
  PacingRun SimulatePacing(double a, double b, double E0, const PacingLaw& law,
                           double stop_distance, double stop_time,
                           const std::vector<double>& sample_times = {},
                           const std::vector<double>& crossing_distances = {}) const;

 private:
  CvodesOptions options_;
};

}  // namespace swimfit

#endif  // SWIMFIT_CHECK_CVODES_INTEGRATOR_HPP_
