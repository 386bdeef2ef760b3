#include "swimfit/planning/pacing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace swimfit {
namespace {

// Every digit, for messages about exact values.
std::string Exact(double x) { return fmt::format("{:.17g}", x); }

void ValidatePacingLaw(double a, double b, const PacingLaw& law) {
  const bool by_time = !law.time_pieces.empty();
  const bool by_speed = !law.speed_targets.empty();
  if (by_time == by_speed) {
    throw std::invalid_argument(
        "SimulatePacing: a pacing law needs either time pieces or speed targets (not both)");
  }
  double previous = 0.0;
  for (std::size_t i = 0; i < law.time_pieces.size(); ++i) {
    const ControlPiece& piece = law.time_pieces[i];
    const bool last = i + 1 == law.time_pieces.size();
    if (std::isnan(piece.t_end) || !(piece.t_end > previous) ||
        (!last && !std::isfinite(piece.t_end))) {
      throw std::invalid_argument("SimulatePacing: pacing piece " + std::to_string(i) +
                                  " ends at t = " + Exact(piece.t_end) +
                                  " (t_end must be > 0 and strictly increasing)");
    }
    if (!(piece.u >= 0.0 && piece.u <= 1.0)) {
      throw std::invalid_argument("SimulatePacing: pacing piece " + std::to_string(i) +
                                  " has u = " + Exact(piece.u) + ", outside [0, 1]");
    }
    previous = piece.t_end;
  }
  const double Ve = std::sqrt(b / a);
  for (std::size_t i = 0; i < law.speed_targets.size(); ++i) {
    const SpeedTarget& target = law.speed_targets[i];
    const double from = target.from_distance;
    if (i == 0 ? from != 0.0 : !(from > law.speed_targets[i - 1].from_distance)) {
      throw std::invalid_argument("SimulatePacing: speed target " + std::to_string(i) +
                                  " starts at " + Exact(from) +
                                  " m (the first at 0, then strictly increasing)");
    }
    if (!std::isfinite(from)) {
      throw std::invalid_argument("SimulatePacing: speed target " + std::to_string(i) +
                                  " starts at a non-finite distance");
    }
    if (!(target.speed >= 0.0 && target.speed < Ve)) {
      throw std::invalid_argument("SimulatePacing: speed target " + std::to_string(i) + " is " +
                                  Exact(target.speed) + " m/s, outside [0, Ve = " + Exact(Ve) +
                                  ")");
    }
  }
}

void ValidateSorted(const std::vector<double>& values, const char* what) {
  double previous = 0.0;
  for (const double v : values) {
    if (!(v >= previous) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("SimulatePacing: ") + what +
                                  " must be finite, >= 0 and sorted (" + Exact(v) + ")");
    }
    previous = v;
  }
}

// Within rounding of the event: a root is located to ~1e-13 s, so D and t
// land that close to their targets, never exactly on them.
bool Reached(double value, double target) {
  return value >= target - 1e-9 * std::max(1.0, std::abs(target));
}

// The control a law gives from a state on, and the state events that would
// change it.
struct Decision {
  double u = 0.0;
  std::string why;
  int speed_direction = 0;  // watch V crossing target_speed: +1 rising, -1 falling
  double target_speed = 0.0;
};

// Where the law stands along the race: the current piece or target.
class LawFollower {
 public:
  LawFollower(double a, double b, const PacingLaw& law) : a_(a), b_(b), law_(law) {}

  bool by_time() const { return !law_.time_pieces.empty(); }

  // The control from `state` on (u = 0 once exhausted).
  Decision Decide(const IntegratedState& state, bool exhausted) {
    std::string why;
    if (by_time()) {
      while (piece_ + 1 < law_.time_pieces.size() &&
             Reached(state.t, law_.time_pieces[piece_].t_end)) {
        ++piece_;
      }
    } else {
      while (target_ + 1 < law_.speed_targets.size() &&
             Reached(state.D, law_.speed_targets[target_ + 1].from_distance)) {
        ++target_;
        at_target_ = false;
        why = "new target speed";
      }
    }
    Decision d;
    if (exhausted) {
      d.why = "energy exhausted, u = 0 from here on";
      return d;
    }
    if (by_time()) {
      d.u = law_.time_pieces[piece_].u;
      d.why = why.empty() ? "profile" : why;
      return d;
    }
    d.target_speed = law_.speed_targets[target_].speed;
    const double target = d.target_speed;
    if (at_target_ || std::abs(state.V - target) <= 1e-12 * std::max(1.0, target)) {
      at_target_ = true;
      d.u = a_ * target * target / b_;  // the cruise force, eq. 34
      d.why = "holding the target speed";
    } else if (state.V < target) {
      d.u = 1.0;
      d.speed_direction = 1;
      d.why = why.empty() ? "full thrust to the target speed" : why;
    } else {
      d.u = 0.0;
      d.speed_direction = -1;
      d.why = why.empty() ? "easing off to the target speed" : why;
    }
    return d;
  }

  // The next time the law itself switches (a piece's end), capped at `stop`.
  double NextSwitchTime(double stop) const {
    if (by_time() && piece_ + 1 < law_.time_pieces.size()) {
      return std::min(stop, law_.time_pieces[piece_].t_end);
    }
    return stop;
  }

  // The next distance at which a new target starts, capped at `stop`.
  double NextTargetDistance(double stop) const {
    if (!by_time() && target_ + 1 < law_.speed_targets.size()) {
      return std::min(stop, law_.speed_targets[target_ + 1].from_distance);
    }
    return stop;
  }

  void ReachedTarget() { at_target_ = true; }

 private:
  double a_, b_;
  const PacingLaw& law_;
  std::size_t piece_ = 0;   // time law: the current piece
  std::size_t target_ = 0;  // speed law: the current target
  bool at_target_ = false;  // speed law: V has reached the current target
};

}  // namespace

PacingRun SimulatePacing(double a, double b, double E0, const PacingLaw& law, double stop_distance,
                         double stop_time, const std::vector<double>& sample_times,
                         const std::vector<double>& crossing_distances,
                         const CvodesOptions& options) {
  EventIntegrator integrator(options, a, b, E0);  // checks a, b, E0 and the options
  ValidatePacingLaw(a, b, law);
  ValidateSorted(sample_times, "sample times");
  ValidateSorted(crossing_distances, "crossing distances");
  if (!(std::isfinite(stop_time) && stop_time > 0.0)) {
    throw std::invalid_argument("SimulatePacing: stop_time must be finite and > 0, got " +
                                Exact(stop_time));
  }
  if (!(stop_distance > 0.0)) {
    throw std::invalid_argument("SimulatePacing: stop_distance must be > 0, got " +
                                Exact(stop_distance));
  }

  PacingRun run;
  LawFollower follower(a, b, law);
  IntegratedState state{0.0, 0.0, E0, 0.0};
  bool exhausted = !(E0 > 0.0);
  if (exhausted) run.exhausted = state;
  std::size_t next_sample = 0;
  std::size_t next_crossing = 0;
  double u_previous = -1.0;

  for (;;) {
    // Record what the current state has reached.
    while (next_sample < sample_times.size() && Reached(state.t, sample_times[next_sample])) {
      IntegratedState s = state;
      s.t = sample_times[next_sample++];
      run.samples.push_back(s);
    }
    while (next_crossing < crossing_distances.size() &&
           Reached(state.D, crossing_distances[next_crossing])) {
      run.crossings.push_back(state);
      ++next_crossing;
    }
    if (Reached(state.D, stop_distance)) {
      run.reached_distance = true;
      break;
    }
    if (Reached(state.t, stop_time)) break;

    const Decision d = follower.Decide(state, exhausted);
    if (d.u != u_previous || run.events.empty()) {
      run.events.push_back(PacingEvent{state, d.u, d.why});
      u_previous = d.u;
    }

    const double t_stop = follower.NextSwitchTime(stop_time);
    SegmentEvents events;
    events.distance = stop_distance;
    if (next_crossing < crossing_distances.size()) {
      events.distance = std::min(events.distance, crossing_distances[next_crossing]);
    }
    events.distance = follower.NextTargetDistance(events.distance);
    if (!std::isfinite(events.distance)) events.distance = std::numeric_limits<double>::max();
    events.energy = !exhausted;
    events.speed_direction = d.speed_direction;
    events.speed = d.target_speed;
    integrator.Start(state, d.u, t_stop, events);

    // Integrate through the sample times (dense output, no restart) until an
    // event or t_stop.
    for (;;) {
      const double t_out = next_sample < sample_times.size() && sample_times[next_sample] < t_stop
                               ? sample_times[next_sample]
                               : t_stop;
      SegmentStop stop = integrator.Advance(t_out);
      if (stop.at_event) {
        state = stop.state;
        if (stop.energy) {
          exhausted = true;
          run.exhausted = stop.state;
        }
        if (stop.speed) follower.ReachedTarget();
        break;
      }
      if (t_out == t_stop) {
        state = stop.state;
        state.t = t_stop;
        break;
      }
      stop.state.t = t_out;
      run.samples.push_back(stop.state);
      ++next_sample;
    }
  }
  run.final_state = state;
  return run;
}

}  // namespace swimfit
