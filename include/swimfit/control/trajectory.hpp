// A trajectory under a given control structure, composed from the closed-form
// arcs of model/arcs.hpp.
//
// Parameterisation. A structure with n arcs has n - 2 free arc durations (one
// fewer for {1}, which has no closing glide): the last powered arc (the
// "energy arc") lasts until E = 0 (eq. 11 binds for tf > Tc, section 3) or
// until tf, whichever comes first, and a closing glide fills up the rest of
// tf. Each free arc's duration is given as a fraction s in [0, 1] of the
// longest it can last at that point (the time left, and for a powered arc the
// time until the energy left runs out). Every s in the unit box is a feasible
// control and every feasible control of the structure is some s: the
// optimisation over switch times becomes a box-constrained one.
//
// Templated on the scalar so that Jets flow through (E0, tf and b may be
// Jets; the fractions may be Jets too, for the inner optimisation).
#ifndef SWIMFIT_CONTROL_TRAJECTORY_HPP_
#define SWIMFIT_CONTROL_TRAJECTORY_HPP_

#include <limits>
#include <vector>

#include "swimfit/control/structure.hpp"
#include "swimfit/model/arcs.hpp"

namespace swimfit {

// One arc of a trajectory, as evaluated.
template <typename T>
struct TrajectoryArc {
  ArcKind kind = ArcKind::kFull;
  T t_start{}, t_end{};  // s
  T V_start{}, V_end{};  // m/s
  T D_start{}, D_end{};  // m
  T E_start{}, E_end{};  // J/kg left
  T u{};                 // normalised force: 1, uc or 0
};

// Longest a powered arc of kind `kind` starting at speed V with energy E left
// can last before the energy runs out (+infinity when it never does).
template <typename T>
T DurationToExhaust(ArcKind kind, double a, const T& b, const T& V, const T& E) {
  if (!(E > 0.0)) return T(0.0);
  if (kind == ArcKind::kFull) return FullThrustDurationToEnergy(a, b, V, E);
  if (kind == ArcKind::kCruise) {
    if (!(V > 0.0)) return T(std::numeric_limits<double>::infinity());
    return CruiseDurationToEnergy(a, V, E);
  }
  return T(std::numeric_limits<double>::infinity());
}

// The smaller of x and y, by value, for T = double and ceres::Jet alike
// (std::min returns a reference and needs one type).
template <typename T>
T LesserOf(const T& x, const T& y) {
  return x < y ? x : y;
}

// Distance swum in tf under `structure` with free fractions s[0..free_arcs()).
// If `arcs` is given it receives every arc (an arc of zero length included).
// If the structure does not end with a glide and time is left when its energy
// arc ends, the swimmer glides (u = 0 is all that is left) for the rest.
template <typename T>
T EvaluateStructure(const Structure& structure, const T* s, double a, const T& b, const T& E0,
                    const T& tf, std::vector<TrajectoryArc<T>>* arcs = nullptr) {
  T V(0.0), D(0.0), E(E0), t(0.0);
  const std::size_t n = structure.size();
  const std::size_t energy_arc = structure.energy_arc();
  std::size_t next_free = 0;
  if (arcs) arcs->clear();
  auto advance = [&](ArcKind kind, const T& tau) {
    TrajectoryArc<T> arc;
    arc.kind = kind;
    arc.t_start = t;
    arc.V_start = V;
    arc.D_start = D;
    arc.E_start = E;
    ArcEnd<T> end;
    switch (kind) {
      case ArcKind::kFull:
        end = FullThrust(a, b, V, tau);
        arc.u = T(1.0);
        break;
      case ArcKind::kCruise:
        end = Cruise(a, V, tau);
        arc.u = CruiseForce(a, b, V);
        break;
      case ArcKind::kGlide:
        end = Glide(a, V, tau);
        arc.u = T(0.0);
        break;
    }
    t = t + tau;
    V = end.V;
    D = D + end.D;
    E = E - end.E;
    if (arcs) {
      arc.t_end = t;
      arc.V_end = V;
      arc.D_end = D;
      arc.E_end = E;
      arcs->push_back(arc);
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    const ArcKind kind = structure[i];
    const T time_left = tf - t;
    T tau;
    if (i == energy_arc) {
      tau = LesserOf(time_left, DurationToExhaust(kind, a, b, V, E));
    } else if (i == n - 1) {  // the closing glide
      tau = time_left;
    } else {
      T longest = time_left;
      if (kind != ArcKind::kGlide) longest = LesserOf(longest, DurationToExhaust(kind, a, b, V, E));
      tau = s[next_free++] * longest;
    }
    advance(kind, tau);
  }
  // Energy gone, u = 0 for the rest. Without an arcs list a glide of no
  // length is swum too: where the energy arc ends at tf only by a tie of its
  // two limits (tf = Tc to the bit, say) it took the store's limit, and the
  // glide's tf - t, 0 in value, carries the derivatives that make the race
  // end at tf (a Jet's dD/dtf and dD/dE0 would be wrong without it). The
  // value is the same to the bit: the glide adds 0 m.
  if (tf - t > 0.0 || (!structure.ends_with_glide() && !arcs && !(tf - t < 0.0))) {
    advance(ArcKind::kGlide, tf - t);
  }
  return D;
}

// Time at which a trajectory (the arcs EvaluateStructure() wrote) reaches the
// distance d, from the arcs' closed-form inverses: the split time at d.
// Returns +infinity if d lies beyond the trajectory's end.
template <typename T>
T TimeAtDistance(const std::vector<TrajectoryArc<T>>& arcs, double a, const T& b, const T& d) {
  for (const auto& arc : arcs) {
    if (d > arc.D_end) continue;
    const T along = d - arc.D_start;
    switch (arc.kind) {
      case ArcKind::kFull:
        return arc.t_start + FullThrustDurationToDistance(a, b, arc.V_start, along);
      case ArcKind::kCruise:
        return arc.t_start + along / arc.V_start;
      case ArcKind::kGlide:
        return arc.t_start + GlideDurationToDistance(a, arc.V_start, along);
    }
  }
  return T(std::numeric_limits<double>::infinity());
}

}  // namespace swimfit

#endif  // SWIMFIT_CONTROL_TRAJECTORY_HPP_
