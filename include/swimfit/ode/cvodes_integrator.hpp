// An independent check of the closed forms: CVODES integrates the model
//     dV/dt = b*u - a*V^2,  dE/dt = sigma - b*u*V,  dD/dt = V      (eqs. 5, 7;
//     sigma = 0 in Wang & Wang, an aerobic supply sigma > 0 after Keller 1973)
// under a piecewise-constant control u(t), with no knowledge of the arcs'
// closed forms. Each piece is integrated separately (the control jumps at the
// switch times, so the integrator is re-initialised there rather than asked
// to step over a discontinuity). CvodesIntegrator takes the control as
// pieces given in advance; EventIntegrator integrates segment by segment up
// to state events, for controls with feedback decided by the caller.
#ifndef SWIMFIT_ODE_CVODES_INTEGRATOR_HPP_
#define SWIMFIT_ODE_CVODES_INTEGRATOR_HPP_

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace swimfit {

// u(t) = u on [previous piece's t_end, t_end).
struct ControlPiece {
  double t_end = 0.0;  // s
  double u = 0.0;      // normalised force in [0, 1]
  // Instead of u: u = sigma/(b*V), which holds E where it is (dE/dt = 0):
  // the boundary arc E = 0 of the model with an aerobic supply.
  bool hold_energy = false;
};

// The model's parameters: drag a (1/m), maximal force b (N/kg), anaerobic
// store E0 (J/kg) and aerobic supply sigma (W/kg; 0 is Wang & Wang's model).
// dE/dt = sigma - b*u*V (Keller 1973).
struct OdeModel {
  double a = 0.0, b = 0.0, E0 = 0.0, sigma = 0.0;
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

// Integrates a control given in advance. Every method throws
// Error(kSolver, "", 0, "CVODES failed at t = ...: <flag name>") when
// CVODES fails, and std::invalid_argument, with the reason, for bad input: no
// pieces; t_end not finite, not > 0 or not strictly increasing; u outside
// [0, 1]; a or b not finite and > 0; E0 not finite; a time outside
// [0, last t_end] or sample times not sorted; a negative or non-finite
// distance; options with non-positive tolerances or max_steps (constructor).
// E is not clamped: a control that overspends gives E < 0.
class CvodesIntegrator {
 public:
  explicit CvodesIntegrator(CvodesOptions options = {});

  // State at t_final (<= the last piece's t_end), from V = 0, E = E0, D = 0.
  IntegratedState Integrate(double a, double b, double E0, const std::vector<ControlPiece>& pieces,
                            double t_final) const;

  // States at each of `times` (sorted, within the pieces).
  std::vector<IntegratedState> Sample(double a, double b, double E0,
                                      const std::vector<ControlPiece>& pieces,
                                      const std::vector<double>& times) const;
  // The same with an aerobic supply (model.sigma >= 0).
  std::vector<IntegratedState> Sample(const OdeModel& model,
                                      const std::vector<ControlPiece>& pieces,
                                      const std::vector<double>& times) const;

  // First time at which D reaches `distance` (>= 0; 0 gives t = 0), found by
  // CVODES root finding on g = D - distance; nullopt if it is not reached by
  // the last piece's t_end.
  std::optional<double> TimeToDistance(double a, double b, double E0,
                                       const std::vector<ControlPiece>& pieces,
                                       double distance) const;

 private:
  CvodesOptions options_;
};

// The events an EventIntegrator segment watches; it stops at the first.
struct SegmentEvents {
  double distance = std::numeric_limits<double>::max();  // D rises to it
  bool energy = false;                                   // E falls to 0
  int speed_direction = 0;  // V crosses `speed` rising (+1) or falling (-1); 0: unwatched
  double speed = 0.0;       // m/s
};

// Where an EventIntegrator segment stopped.
struct SegmentStop {
  IntegratedState state;
  bool at_event = false;  // at one of the watched events (else at the requested time)
  bool distance = false, energy = false, speed = false;  // which events fired
};

// Integrates the model in segments of constant control, each until a time
// or the first watched event (CVODES root finding), restarting the
// integrator at every segment so that no step straddles a jump of u. It
// takes no decision: what u is next, and which events matter, is the
// caller's (the pacing laws of planning/pacing.hpp). Throws as
// CvodesIntegrator.
class EventIntegrator {
 public:
  EventIntegrator(const CvodesOptions& options, double a, double b, double E0);
  ~EventIntegrator();
  EventIntegrator(const EventIntegrator&) = delete;
  EventIntegrator& operator=(const EventIntegrator&) = delete;

  // Starts a segment at `start` with control u, never to step past t_stop.
  void Start(const IntegratedState& start, double u, double t_stop, const SegmentEvents& events);
  // Integrates to t_out (the segment's start <= t_out <= t_stop, never
  // decreasing between calls) or to the first event before it.
  SegmentStop Advance(double t_out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swimfit

#endif  // SWIMFIT_ODE_CVODES_INTEGRATOR_HPP_
