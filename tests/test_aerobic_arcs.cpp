// The boundary arc E = 0 of the model with an aerobic supply sigma
// (model/arcs.hpp: u = sigma/(b*V), dV/dt = sigma/V - a*V^2) against CVODES,
// which integrates dV/dt = b*u - a*V^2, dE/dt = sigma - b*u*V with u =
// sigma/(b*V) and knows nothing of the closed forms; against their own
// inverses; and their derivatives (ceres::Jet) against finite differences.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "swimfit/model/arcs.hpp"
#include "swimfit/ode/cvodes_integrator.hpp"

namespace swimfit {
namespace test_aerobic_arcs {
namespace {

constexpr double kA = 0.32;                // drag, 1/m (paper)
constexpr double kB = 1.8024826393679267;  // b fitted to 50 m in 21.98 s
constexpr double kTolerance = 1e-8;        // against CVODES, relative

::testing::AssertionResult RelNear(double x, double y, double tol) {
  const double err = std::fabs(x - y);
  const double scale = std::max(1e-300, std::fabs(y));
  if (std::isfinite(x) && err <= tol * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << x << " vs " << y << ": relative error " << err / scale << " > " << tol;
}

// A boundary arc from V0 for tau seconds: (sigma, V0, tau). V0 below the
// steady speed Vs (accelerating at E = 0), above it (easing down after a
// fast start), close to it, and a 2000 s arc.
struct BoundaryCase {
  double sigma, V0, tau;
};
const BoundaryCase kCases[] = {
    {0.9, 0.8, 5.0},  {0.9, 0.8, 60.0},   {0.9, 2.2, 3.0},    {0.9, 2.2, 200.0},
    {1.2, 1.5, 1e-3}, {1.2, 1.55, 400.0}, {0.9, 1.2, 2000.0}, {0.3, 2.0, 2000.0},
};

// CVODES swims full thrust from rest up to V0, with E0 chosen so that E
// reaches 0 exactly there (E0 = b*D0 - sigma*t0), then holds E with
// u = sigma/(b*V) for tau. Returns the states at the start and the end of
// the boundary arc.
struct CvodesRun {
  IntegratedState start, end;
};
CvodesRun CvodesBoundary(double sigma, double V0, double tau, double t_extra = 0.0) {
  const double t0 = FullThrustDurationToSpeed(kA, kB, 0.0, V0);
  const double D0 = FullThrust(kA, kB, 0.0, t0).D;
  const OdeModel model{kA, kB, kB * D0 - sigma * t0, sigma};
  std::vector<ControlPiece> pieces{{t0, 1.0}, {t0 + tau + t_extra, 0.0, true}};
  const auto states = CvodesIntegrator().Sample(model, pieces, {t0, t0 + tau});
  return {states[0], states[1]};
}

TEST(AerobicArcs, BoundaryArcMatchesCvodes) {
  for (const auto& c : kCases) {
    SCOPED_TRACE(::testing::Message()
                 << "sigma " << c.sigma << ", V0 " << c.V0 << ", tau " << c.tau);
    const CvodesRun run = CvodesBoundary(c.sigma, c.V0, c.tau);
    // Full thrust lands on V0 and E = 0 as the closed forms say.
    ASSERT_TRUE(RelNear(run.start.V, c.V0, 1e-10));
    ASSERT_NEAR(run.start.E, 0.0, 1e-9);
    const ArcEnd<double> arc = Boundary(kA, c.sigma, c.V0, c.tau);
    EXPECT_TRUE(RelNear(arc.V, run.end.V, kTolerance));
    EXPECT_TRUE(RelNear(arc.D, run.end.D - run.start.D, kTolerance));
    EXPECT_TRUE(RelNear(arc.E, c.sigma * c.tau, 1e-15));
    // E stays at 0 along the arc: the supply pays exactly for the force.
    EXPECT_NEAR(run.end.E, 0.0, 1e-8);
    // The arc tends to Vs from the side it starts on (after a minute or so V
    // is Vs to rounding).
    const double Vs = AerobicSteadySpeed(kA, c.sigma);
    EXPECT_GE((arc.V - Vs) * (c.V0 - Vs), 0.0);
    EXPECT_LE(std::fabs(arc.V - Vs), std::fabs(c.V0 - Vs));
  }
}

TEST(AerobicArcs, BoundaryArcInversesAgree) {
  for (const auto& c : kCases) {
    SCOPED_TRACE(::testing::Message()
                 << "sigma " << c.sigma << ", V0 " << c.V0 << ", tau " << c.tau);
    const ArcEnd<double> arc = Boundary(kA, c.sigma, c.V0, c.tau);
    EXPECT_TRUE(RelNear(BoundarySpeedAfterDistance(kA, c.sigma, c.V0, arc.D), arc.V, 1e-14));
    EXPECT_TRUE(RelNear(BoundaryDurationToDistance(kA, c.sigma, c.V0, arc.D), c.tau, 1e-12));
    // From the end speed back: only where the speed still carries the
    // information, i.e. is not Vs to a few digits (the distance from the
    // speeds is conditioned by V/(V1 - V0) and by Vs/|V1 - Vs|).
    const double Vs = AerobicSteadySpeed(kA, c.sigma);
    if (std::fabs(arc.V - Vs) > 1e-6 * Vs) {
      EXPECT_TRUE(RelNear(BoundaryDurationToSpeed(kA, c.sigma, c.V0, arc.V), c.tau, 1e-9));
      EXPECT_TRUE(RelNear(BoundaryDistanceToSpeed(kA, c.sigma, c.V0, arc.V), arc.D, 1e-10));
    }
  }
}

// The boundary arc's distance against CVODES at distances given in advance,
// through BoundaryDurationToDistance: the time CVODES needs to reach them.
TEST(AerobicArcs, BoundaryDurationToDistanceMatchesCvodes) {
  for (const auto& c : kCases) {
    SCOPED_TRACE(::testing::Message() << "sigma " << c.sigma << ", V0 " << c.V0);
    const double d = 0.5 * Boundary(kA, c.sigma, c.V0, c.tau).D;
    const double tau = BoundaryDurationToDistance(kA, c.sigma, c.V0, d);
    const CvodesRun run = CvodesBoundary(c.sigma, c.V0, tau, c.tau);
    EXPECT_TRUE(RelNear(run.end.D - run.start.D, d, kTolerance));
  }
}

// With sigma > 0 full thrust keeps its V and D; E gains sigma*t.
TEST(AerobicArcs, FullThrustWithASupplyGainsSigmaT) {
  const double sigma = 0.9, E0 = 150.0;
  for (double t : {5.0, 40.0, 300.0}) {
    const auto s = CvodesIntegrator().Sample(OdeModel{kA, kB, E0, sigma}, {{t, 1.0}}, {t});
    const ArcEnd<double> arc = FullThrust(kA, kB, 0.0, t);
    EXPECT_TRUE(RelNear(s[0].V, arc.V, kTolerance));
    EXPECT_TRUE(RelNear(s[0].D, arc.D, kTolerance));
    EXPECT_TRUE(RelNear(s[0].E, E0 + sigma * t - arc.E, kTolerance));
  }
}

using Jet3 = ceres::Jet<double, 3>;

// d(V, D)/d(sigma, V0, tau) of the boundary arc: the implicit-function step
// in BoundarySpeedAfterDuration carries them exactly.
TEST(AerobicArcs, BoundaryDerivativesMatchFiniteDifferences) {
  for (const auto& c : kCases) {
    if (c.tau < 0.1) continue;  // finite differences need a step well inside tau
    SCOPED_TRACE(::testing::Message()
                 << "sigma " << c.sigma << ", V0 " << c.V0 << ", tau " << c.tau);
    const ArcEnd<Jet3> jet = Boundary(kA, Jet3(c.sigma, 0), Jet3(c.V0, 1), Jet3(c.tau, 2));
    const double x[3] = {c.sigma, c.V0, c.tau};
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6 * x[k];
      double plus[3] = {x[0], x[1], x[2]}, minus[3] = {x[0], x[1], x[2]};
      plus[k] += h;
      minus[k] -= h;
      const ArcEnd<double> p = Boundary(kA, plus[0], plus[1], plus[2]);
      const ArcEnd<double> m = Boundary(kA, minus[0], minus[1], minus[2]);
      const double dV = (p.V - m.V) / (2 * h), dD = (p.D - m.D) / (2 * h);
      EXPECT_NEAR(jet.V.v[k], dV, 1e-6 * std::max(1.0, std::fabs(dV))) << "dV/dx" << k;
      EXPECT_NEAR(jet.D.v[k], dD, 1e-6 * std::max(1.0, std::fabs(dD))) << "dD/dx" << k;
    }
  }
}

// dD/dV0 at a fixed duration in closed form (the one the optimum's slope
// uses) against the Jet of BoundaryDistanceAfterDuration, which reaches it by
// the implicit-function step instead; and on arcs that start a hair from
// the steady speed, where f(V0) and V - V0 both vanish and the closed form's
// cancellation of 1 - x0^3 is what keeps it finite.
TEST(AerobicArcs, StartSensitivityIsTheJetsDerivative) {
  using Jet1 = ceres::Jet<double, 1>;
  std::vector<BoundaryCase> cases(std::begin(kCases), std::end(kCases));
  const double Vs = AerobicSteadySpeed(kA, 0.9);
  for (double x0 : {1.0 - 1e-9, 1.0, 1.0 + 1e-9}) cases.push_back({0.9, x0 * Vs, 30.0});
  for (const auto& c : cases) {
    SCOPED_TRACE(::testing::Message()
                 << "sigma " << c.sigma << ", V0 " << c.V0 << ", tau " << c.tau);
    const double w = BoundaryScaledDistanceAfterDuration(kA, c.sigma, c.V0, c.tau);
    const double vs = AerobicSteadySpeed(kA, c.sigma);
    const double x = BoundarySpeedFromScaled(vs, c.V0 / vs, w) / vs;
    const double closed = BoundaryDistanceStartSensitivity(kA, vs, c.V0 / vs, x, w);
    const Jet1 jet = BoundaryDistanceAfterDuration(kA, Jet1(c.sigma), Jet1(c.V0, 0), Jet1(c.tau));
    EXPECT_TRUE(std::isfinite(closed));
    EXPECT_TRUE(RelNear(closed, jet.v[0], 1e-10));
    EXPECT_TRUE(RelNear(w / (3.0 * kA), jet.a, 1e-13));  // the T step re-rounds
  }
}

TEST(AerobicArcs, SteadySpeedBalancesTheSupply) {
  for (double sigma : {0.3, 0.9, 1.2}) {
    const double Vs = AerobicSteadySpeed(kA, sigma);
    EXPECT_TRUE(RelNear(kA * Vs * Vs * Vs, sigma, 1e-15));
    EXPECT_TRUE(RelNear(BoundaryForce(kB, sigma, Vs) * kB * Vs, sigma, 1e-15));
  }
}

}  // namespace
}  // namespace test_aerobic_arcs
}  // namespace swimfit
