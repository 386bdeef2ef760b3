#include "swimfit/planning/plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "swimfit/core/error.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/text.hpp"

namespace swimfit {
namespace {

bool Positive(const TrajectoryArc<double>& arc, double tolerance) {
  return arc.t_end - arc.t_start >= tolerance;
}

}  // namespace

void ValidateParameters(const ModelParameters& p) {
  CheckModelParameters(p, ErrorKind::kUsage, "", "");
}

std::optional<Pool> ParsePool(std::string_view text) {
  const std::string t = AsciiLower(WithoutBlanks(text));
  const auto& pools = StandardPools();
  if (t == "25m" || t == "scm") return pools[0];
  if (t == "50m" || t == "lcm") return pools[1];
  if (t == "25yd" || t == "scy") return pools[2];
  return std::nullopt;
}

const std::vector<Pool>& StandardPools() {
  static const std::vector<Pool> pools{
      {"25m", 25.0, 1.0, "m"},
      {"50m", 50.0, 1.0, "m"},
      {"25yd", 25.0 * kMetresPerYard, kMetresPerYard, "yd"},
  };
  return pools;
}

double MinimumRaceTime(const ModelParameters& p, double distance_m) {
  // {1,uc,0} is the optimal structure (see the header); MinimumTime inverts
  // its exact D*(tf) by a bracketing root search.
  return MinimumTime(CruiseGlide(), p, distance_m);
}

double MaximumDistance(const ModelParameters& p, double tf) {
  return SolveCruiseGlide(p, tf).distance;
}

TrajectorySample StateAt(const std::vector<TrajectoryArc<double>>& arcs, double a, double b,
                         double t) {
  if (arcs.empty()) return {};
  // The arc that is under way at t: the first that ends after t (so that at a
  // switch time the sample carries the new arc's u). Past the end: the last.
  const TrajectoryArc<double>* arc = &arcs.back();
  for (const auto& candidate : arcs) {
    if (t < candidate.t_end && candidate.t_end > candidate.t_start) {
      arc = &candidate;
      break;
    }
  }
  const double tau = std::clamp(t - arc->t_start, 0.0, arc->t_end - arc->t_start);
  ArcEnd<double> end;
  switch (arc->kind) {
    case ArcKind::kFull:
      end = FullThrust(a, b, arc->V_start, tau);
      break;
    case ArcKind::kCruise:
      end = Cruise(a, arc->V_start, tau);
      break;
    case ArcKind::kGlide:
      end = Glide(a, arc->V_start, tau);
      break;
  }
  return TrajectorySample{arc->t_start + tau, arc->D_start + end.D, end.V, arc->u,
                          arc->E_start - end.E};
}

std::vector<TrajectorySample> SampleTrajectory(const std::vector<TrajectoryArc<double>>& arcs,
                                               double a, double b, double resolution) {
  std::vector<TrajectorySample> out;
  if (arcs.empty() || !(resolution > 0.0) || !std::isfinite(resolution)) return out;
  const double tf = arcs.back().t_end;
  CheckTrajectorySamples(tf, resolution);
  const double n = std::floor(tf / resolution);
  out.reserve(static_cast<std::size_t>(n) + 2);
  for (std::size_t i = 0;; ++i) {
    const double t = static_cast<double>(i) * resolution;
    // The finish is sampled exactly; a grid point within rounding of it is
    // the finish.
    if (t >= tf - 1e-9 * std::max(1.0, tf)) break;
    out.push_back(StateAt(arcs, a, b, t));
  }
  TrajectorySample last = StateAt(arcs, a, b, tf);
  last.u = arcs.back().u;
  out.push_back(last);
  return out;
}

std::vector<double> SplitDistances(double distance_m, double every_m) {
  std::vector<double> out;
  if (!(every_m > 0.0) || !(distance_m > 0.0)) return out;
  for (int k = 1;; ++k) {
    const double d = k * every_m;
    if (d >= distance_m * (1.0 - 1e-9)) break;
    out.push_back(d);
  }
  out.push_back(distance_m);
  return out;
}

std::vector<Split> SplitsAt(const std::vector<TrajectoryArc<double>>& arcs, double a, double b,
                            const std::vector<double>& distances_m, double unit_m) {
  std::vector<Split> out;
  double previous = 0.0;
  for (const double d : distances_m) {
    Split s;
    s.distance_m = d;
    s.distance_in_unit = d / unit_m;
    s.time = TimeAtDistance(arcs, a, b, d);
    // The finish of a minimum-time trajectory is its end to rounding (D*(T*)
    // = D to ~1e-15): a split there is the end, not "never".
    if (!std::isfinite(s.time) && !arcs.empty() && d <= arcs.back().D_end * (1.0 + 1e-12) + 1e-12) {
      s.time = arcs.back().t_end;
    }
    s.interval = s.time - previous;
    s.speed = std::isfinite(s.time) ? StateAt(arcs, a, b, s.time).V : 0.0;
    previous = s.time;
    out.push_back(s);
  }
  return out;
}

std::optional<int> WholeLengths(double distance, const Pool& pool) {
  const double lengths = distance / pool.length_in_unit();
  if (!(distance > 0.0) || std::abs(lengths - std::round(lengths)) > 1e-9 || lengths < 0.5) {
    return std::nullopt;
  }
  return static_cast<int>(std::lround(lengths));
}

RacePlan MinimumTimePlan(const ModelParameters& p, double distance_m, const Pool& pool,
                         const PlanOptions& options) {
  ValidateParameters(p);
  if (!(std::isfinite(distance_m) && distance_m > 0.0)) {
    throw Error(ErrorKind::kUsage, "", 0,
                fmt::format("race distance {} m is not positive and finite", distance_m));
  }
  const double laps = distance_m / pool.length_m;
  if (std::fabs(laps - std::round(laps)) > 1e-9 * std::max(1.0, laps) || std::round(laps) < 1) {
    throw Error(ErrorKind::kUsage, "", 0,
                fmt::format("a {:.6g} {} race is not a whole number of lengths of a {} pool",
                            distance_m / pool.unit_m, pool.unit, pool.name));
  }
  RacePlan plan;
  plan.model = p;
  plan.pool = pool;
  plan.distance_m = distance_m;
  plan.critical_time = CriticalTime(p);
  plan.critical_distance = CriticalDistance(p);
  plan.time = MinimumTime(CruiseGlide(), p, distance_m, {}, &plan.solution);
  if (!std::isfinite(plan.time)) {
    // {1,uc,0} reaches every distance (it can cruise at any speed): this is a bug.
    throw std::logic_error("MinimumTimePlan: {1,uc,0} did not reach the distance");
  }
  plan.structure = plan.solution.effective;
  const auto& arcs = plan.solution.arcs;
  const double tol = plan.solution.collapse_tolerance;

  // Full thrust: the first arc (every candidate starts with u = 1).
  const auto& first = arcs.front();
  plan.full_thrust_end_time = first.t_end;
  plan.full_thrust_end_distance = first.D_end;
  plan.full_thrust_end_speed = first.V_end;

  plan.cruise_speed = plan.solution.CruiseSpeed();
  plan.cruise_force = plan.solution.CruiseForce();
  plan.has_cruise = plan.cruise_speed > 0.0;
  for (const auto& arc : arcs) {
    if (arc.kind == ArcKind::kCruise && Positive(arc, tol)) plan.cruise_end_time = arc.t_end;
  }

  // Energy: exhausted at the end of the last powered arc when eq. 11 binds.
  plan.energy_left = plan.solution.energy_left;
  plan.energy_runs_out = plan.energy_left <= 1e-9 * p.E0;
  if (plan.energy_runs_out) {
    for (const auto& arc : arcs) {
      if (arc.kind != ArcKind::kGlide && Positive(arc, tol)) {
        plan.exhaustion_time = arc.t_end;
        plan.exhaustion_distance = arc.D_end;
      }
    }
  }
  for (const auto& arc : arcs) {
    if (arc.kind == ArcKind::kGlide && Positive(arc, tol)) {
      if (!plan.has_glide) {
        plan.glide_start_time = arc.t_start;
        plan.glide_start_distance = arc.D_start;
      }
      plan.has_glide = true;
      plan.glide_duration = arc.t_end - plan.glide_start_time;
    }
  }
  plan.finish_speed = arcs.back().V_end;

  plan.lap_splits =
      SplitsAt(arcs, p.a, p.b, SplitDistances(distance_m, pool.length_m), pool.unit_m);
  plan.fifty_splits =
      SplitsAt(arcs, p.a, p.b, SplitDistances(distance_m, 50.0 * pool.unit_m), pool.unit_m);
  plan.trajectory = SampleTrajectory(arcs, p.a, p.b, options.resolution);
  return plan;
}

}  // namespace swimfit
