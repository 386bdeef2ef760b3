// The closed-form arcs of include/swimfit/model/arcs.hpp against formulas
// written independently here (in long double where that helps), against
// numerical quadrature, and against their own inverses.
//
// The reference formulas are the textbook ones the header avoids for
// numerical reasons: V = Ve*tanh(atanh(z) + k*t), D = ln(cosh(phi0 + k*t) /
// cosh(phi0))/a, evaluated in long double (64-bit mantissa, exponent range
// to ~1e4932, so cosh(k*t) does not overflow even for a 2000 s arc). Their
// rounding error is ~1e-19 relative, far below the 1e-14 asserted, except
// where ln(cosh(x)) cancels for tiny x; those tests start at x ~ 0.04.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "swimfit/model/arcs.hpp"

namespace swimfit {
namespace test_arcs {
namespace {

constexpr double kA = 0.32;                // drag, 1/m (paper)
constexpr double kB = 1.8024826393679267;  // b fitted to 50 m in 21.98 s
constexpr double kVelocityFractions[] = {0.0, 0.5, 0.999, 1.0 - 1e-9};

double Ve(double b = kB) { return std::sqrt(b / kA); }
double K(double b = kB) { return std::sqrt(kA * b); }

// |x - y| <= tol * |y| (with y = 0 meaning absolute tolerance).
::testing::AssertionResult RelNear(long double x, long double y, double tol) {
  const long double err = std::fabs(x - y);
  const long double scale = y == 0.0L ? 1.0L : std::fabs(y);
  if (std::isfinite(static_cast<double>(x)) && err <= tol * scale) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << static_cast<double>(x) << " vs " << static_cast<double>(y) << ": relative error "
         << static_cast<double>(err / scale) << " > " << tol;
}

// Reference full thrust in long double: phi0 = atanh(z).
struct LongArc {
  long double V;
  long double D;
};
LongArc ReferenceFullThrust(double a, double b, double V0, double tau) {
  const long double ve = std::sqrt(static_cast<long double>(b) / a);
  const long double k = std::sqrt(static_cast<long double>(a) * b);
  const long double phi0 = std::atanh(static_cast<long double>(V0) / ve);
  const long double phi1 = phi0 + k * tau;
  return {ve * std::tanh(phi1), std::log(std::cosh(phi1) / std::cosh(phi0)) / a};
}

// Logarithmically spaced values from lo to hi, n of them.
std::vector<double> LogSpace(double lo, double hi, int n) {
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    out.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1)));
  }
  return out;
}

// ---------------------------------------------------------------------------
// Full thrust
// ---------------------------------------------------------------------------

TEST(ArcsFullThrust, FromRestMatchesTanhAndLogCosh) {
  const double ve = Ve();
  const double r = RateConstant(kA, kB);
  EXPECT_NEAR(ve, 2.3733, 1e-4);  // printed Ve = 2.37
  EXPECT_NEAR(r, 1.5190, 1e-4);   // printed r = 1.52
  EXPECT_DOUBLE_EQ(TerminalSpeed(kA, kB), std::sqrt(kB / kA));
  for (double t : LogSpace(0.05, 2000.0, 200)) {
    const ArcEnd<double> end = FullThrust(kA, kB, 0.0, t);
    const long double v_ref = ve * std::tanh(0.5L * r * t);
    const long double d_ref = std::log(std::cosh(0.5L * r * t)) / kA;
    EXPECT_TRUE(RelNear(end.V, v_ref, 1e-14)) << "t = " << t;
    EXPECT_TRUE(RelNear(end.D, d_ref, 1e-14)) << "t = " << t;
    EXPECT_TRUE(RelNear(end.E, kB * d_ref, 1e-14)) << "t = " << t;
  }
  // The 50 m record: b was fitted so that full thrust covers 50 m in 21.98 s.
  EXPECT_NEAR(FullThrust(kA, kB, 0.0, 21.98).D, 50.0, 1e-9);
}

TEST(ArcsFullThrust, FromMovingStartMatchesReference) {
  for (double z : {0.1, 0.5, 0.9, 0.999}) {
    for (double t : LogSpace(0.05, 2000.0, 60)) {
      const double v0 = z * Ve();
      const ArcEnd<double> end = FullThrust(kA, kB, v0, t);
      const LongArc ref = ReferenceFullThrust(kA, kB, v0, t);
      EXPECT_TRUE(RelNear(end.V, ref.V, 1e-14)) << "z = " << z << ", t = " << t;
      EXPECT_TRUE(RelNear(end.D, ref.D, 1e-13)) << "z = " << z << ", t = " << t;
    }
  }
}

TEST(ArcsFullThrust, SemigroupProperty) {
  // FullThrust(V0, t1 + t2) is FullThrust(V0, t1) followed by
  // FullThrust(V(t1), t2). Durations cover both branches of the formula
  // (k*t below and above 20) and arcs that cross the switch point.
  const std::vector<double> durations = {1e-3, 0.3, 2.5, 13.0, 26.0, 27.0, 40.0, 300.0, 1500.0};
  for (double z : kVelocityFractions) {
    const double v0 = z * Ve();
    for (double t1 : durations) {
      for (double t2 : durations) {
        const ArcEnd<double> whole = FullThrust(kA, kB, v0, t1 + t2);
        const ArcEnd<double> first = FullThrust(kA, kB, v0, t1);
        const ArcEnd<double> second = FullThrust(kA, kB, first.V, t2);
        EXPECT_TRUE(RelNear(second.V, whole.V, 1e-13))
            << "z = " << z << ", t1 = " << t1 << ", t2 = " << t2;
        EXPECT_TRUE(RelNear(first.D + second.D, whole.D, 1e-13))
            << "z = " << z << ", t1 = " << t1 << ", t2 = " << t2;
        EXPECT_TRUE(RelNear(first.E + second.E, whole.E, 1e-13))
            << "z = " << z << ", t1 = " << t1 << ", t2 = " << t2;
      }
    }
  }
}

TEST(ArcsFullThrust, SpeedIsMonotoneAndBelowTerminal) {
  for (double z : kVelocityFractions) {
    double previous = z * Ve();
    for (double t : LogSpace(1e-6, 2000.0, 300)) {
      const double v = FullThrust(kA, kB, z * Ve(), t).V;
      // Non-decreasing up to one rounding of V near Ve.
      EXPECT_GE(v, previous * (1.0 - 2e-16)) << "z = " << z << ", t = " << t;
      EXPECT_LE(v, Ve() * (1.0 + 1e-15)) << "z = " << z << ", t = " << t;
      previous = v;
    }
  }
}

TEST(ArcsFullThrust, EnergyIsBTimesDistanceBySimpsonQuadrature) {
  // E = integral of b*u*V dt with u = 1; V(t) from the long-double reference,
  // composite Simpson with 4000 intervals (error ~ h^4 ~ 1e-12 relative).
  for (double z : {0.0, 0.5, 0.999}) {
    for (double tau : {0.7, 5.0, 30.0, 120.0}) {
      const double v0 = z * Ve();
      const int n = 4000;
      const double h = tau / n;
      long double sum = 0.0L;
      for (int i = 0; i <= n; ++i) {
        const long double v = ReferenceFullThrust(kA, kB, v0, i * h).V;
        const int weight = (i == 0 || i == n) ? 1 : (i % 2 == 1 ? 4 : 2);
        sum += weight * kB * v;
      }
      const long double energy = sum * h / 3.0L;
      const ArcEnd<double> end = FullThrust(kA, kB, v0, tau);
      EXPECT_TRUE(RelNear(end.E, energy, 1e-10)) << "z = " << z << ", tau = " << tau;
      EXPECT_TRUE(RelNear(end.E, kB * end.D, 1e-15)) << "z = " << z << ", tau = " << tau;
      // And the energy inverse gives the duration back.
      EXPECT_TRUE(RelNear(FullThrustDurationToEnergy(kA, kB, v0, end.E), tau, 1e-12))
          << "z = " << z << ", tau = " << tau;
    }
  }
}

TEST(ArcsFullThrust, NoOverflowAtLongArcs) {
  // tf = 2000 s is k*t ~ 1500: cosh(k*t) overflows a double; the arcs must not.
  for (double z : kVelocityFractions) {
    for (double tau : {700.0, 1000.0, 2000.0, 1e5}) {
      const ArcEnd<double> end = FullThrust(kA, kB, z * Ve(), tau);
      ASSERT_TRUE(std::isfinite(end.V) && std::isfinite(end.D) && std::isfinite(end.E))
          << "z = " << z << ", tau = " << tau;
      EXPECT_TRUE(RelNear(end.V, Ve(), 1e-15));
      // The long-double reference does not overflow at these k*tau.
      const LongArc ref = ReferenceFullThrust(kA, kB, z * Ve(), tau);
      EXPECT_TRUE(RelNear(end.D, ref.D, 1e-14)) << "z = " << z << ", tau = " << tau;
    }
  }
  // From rest: D = (k*t - ln 2)/a once exp(-2kt) is negligible.
  const double tau = 2000.0;
  EXPECT_TRUE(RelNear(FullThrust(kA, kB, 0.0, tau).D, (K() * tau - std::log(2.0)) / kA, 1e-15));
  // The inverses at long distances.
  for (double z : kVelocityFractions) {
    const double t = FullThrustDurationToDistance(kA, kB, z * Ve(), 3000.0);
    ASSERT_TRUE(std::isfinite(t));
    EXPECT_GT(t, 3000.0 / Ve());
    EXPECT_TRUE(RelNear(FullThrust(kA, kB, z * Ve(), t).D, 3000.0, 1e-13));
  }
}

TEST(ArcsFullThrust, ContinuousAcrossBranchSwitch) {
  // The formula switches at k*tau = 20. Step tau across it one ulp at a time
  // and compare the two branches with each other and with the reference.
  const double k = K();
  for (double z : {0.0, 0.5, 0.999, 1.0 - 1e-9}) {
    const double v0 = z * Ve();
    double tau_below = kFullThrustLargeArgument / k;
    while (k * tau_below >= kFullThrustLargeArgument) {
      tau_below = std::nextafter(tau_below, 0.0);
    }
    double tau_above = tau_below;
    while (k * tau_above < kFullThrustLargeArgument) {
      tau_above = std::nextafter(tau_above, 1e9);
    }
    ASSERT_LT(k * tau_below, kFullThrustLargeArgument);
    ASSERT_GE(k * tau_above, kFullThrustLargeArgument);
    const ArcEnd<double> below = FullThrust(kA, kB, v0, tau_below);
    const ArcEnd<double> above = FullThrust(kA, kB, v0, tau_above);
    ASSERT_TRUE(std::isfinite(below.D) && std::isfinite(above.D));
    EXPECT_TRUE(RelNear(above.D, below.D, 1e-14)) << "z = " << z;
    EXPECT_TRUE(RelNear(above.V, below.V, 1e-14)) << "z = " << z;
    EXPECT_TRUE(RelNear(below.D, ReferenceFullThrust(kA, kB, v0, tau_below).D, 1e-14));
    EXPECT_TRUE(RelNear(above.D, ReferenceFullThrust(kA, kB, v0, tau_above).D, 1e-14));
    // A little further on either side as well (k*tau = 20 -/+ 1e-6).
    const double lo = (kFullThrustLargeArgument - 1e-6) / k;
    const double hi = (kFullThrustLargeArgument + 1e-6) / k;
    const double slope = FullThrust(kA, kB, v0, tau_below).V;  // dD/dtau
    const double jump = FullThrust(kA, kB, v0, hi).D - FullThrust(kA, kB, v0, lo).D;
    EXPECT_TRUE(RelNear(jump, slope * (hi - lo), 1e-6)) << "z = " << z;
  }
}

TEST(ArcsFullThrust, VeryShortArcsMatchTaylorExpansion) {
  // D = V0*tau + (b - a V0^2) tau^2/2 + O(tau^3), V = V0 + (b - a V0^2) tau.
  const double tau = 1e-9;
  for (double z : {0.0, 0.1, 0.5, 0.999, 1.0 - 1e-9}) {
    const double v0 = z * Ve();
    const double accel = kB - kA * v0 * v0;
    const ArcEnd<double> end = FullThrust(kA, kB, v0, tau);
    const double d_taylor = v0 * tau + accel * tau * tau / 2.0;
    EXPECT_TRUE(RelNear(end.D, d_taylor, 1e-9)) << "z = " << z;
    EXPECT_TRUE(RelNear(end.E, kB * d_taylor, 1e-9)) << "z = " << z;
    // V itself is exact to rounding (ulp of Ve), so V - V0 is checked to that.
    EXPECT_NEAR(end.V, v0 + accel * tau, 4e-16 * Ve()) << "z = " << z;
    if (z == 0.0) {
      EXPECT_TRUE(RelNear(end.V, accel * tau, 1e-9));
    }
  }
  // Zero duration is the identity.
  const ArcEnd<double> none = FullThrust(kA, kB, 1.0, 0.0);
  EXPECT_EQ(none.V, 1.0);
  EXPECT_EQ(none.D, 0.0);
  EXPECT_EQ(none.E, 0.0);
}

// ---------------------------------------------------------------------------
// Inverses of full thrust
// ---------------------------------------------------------------------------

// Below this distance from rest the inverse loses digits (see
// ArcsInverse.DurationToDistanceShortFromRest).
constexpr double kShortFromRest = 1e-3;

void CheckDistanceRoundTrip(double z, double d) {
  const double v0 = z * Ve();
  const double tau = FullThrustDurationToDistance(kA, kB, v0, d);
  ASSERT_TRUE(std::isfinite(tau) && tau > 0.0) << "z = " << z << ", d = " << d;
  EXPECT_TRUE(RelNear(FullThrust(kA, kB, v0, tau).D, d, 1e-12)) << "z = " << z << ", d = " << d;
  // Independent: tau = (acosh(cosh(phi0) e^{ad}) - phi0)/k in long double,
  // accurate where the argument of acosh is not close to 1.
  if (z == 0.0 && kA * d > 1e-3) {
    const long double ref = std::acosh(std::exp(static_cast<long double>(kA) * d)) / K();
    EXPECT_TRUE(RelNear(tau, ref, 1e-13)) << "d = " << d;
  }
}

TEST(ArcsInverse, DurationToDistanceRoundTrip) {
  for (double z : kVelocityFractions) {
    for (double d : LogSpace(1e-6, 3000.0, 97)) {
      // From rest below 1e-3 m the inverse loses digits (library bug, see
      // ArcsInverse.DurationToDistanceShortFromRest); everything else here.
      if (z == 0.0 && d < kShortFromRest) continue;
      CheckDistanceRoundTrip(z, d);
    }
  }
  EXPECT_EQ(FullThrustDurationToDistance(kA, kB, 1.0, 0.0), 0.0);
}

TEST(ArcsInverse, DurationToDistanceShortFromRest) {
  // From rest, D = b tau^2/2 for tiny arcs, so tau = sqrt(2d/b) to relative
  // O(a*d). The header promises "no cancellation for short arcs", but
  // sqrt(1 - m) with m = (1 - z^2) exp(-2ad) cancels when z = 0: at d = 1e-6
  // the round trip is off by ~6e-11. This test records that.
  for (double d : LogSpace(1e-6, kShortFromRest, 13)) CheckDistanceRoundTrip(0.0, d);
  for (double tau : LogSpace(1e-3, 0.1, 13)) {
    const double d = FullThrust(kA, kB, 0.0, tau).D;
    EXPECT_TRUE(RelNear(FullThrustDurationToDistance(kA, kB, 0.0, d), tau, 1e-12))
        << "tau = " << tau;
  }
}

TEST(ArcsInverse, DurationToDistanceRecoversDuration) {
  // full_thrust then its inverse gives the duration back.
  for (double z : kVelocityFractions) {
    for (double tau : LogSpace(1e-3, 2000.0, 60)) {
      const double v0 = z * Ve();
      const double d = FullThrust(kA, kB, v0, tau).D;
      if (z == 0.0 && d < kShortFromRest) continue;  // see the test above
      EXPECT_TRUE(RelNear(FullThrustDurationToDistance(kA, kB, v0, d), tau, 1e-12))
          << "z = " << z << ", tau = " << tau;
    }
  }
}

TEST(ArcsInverse, DurationToSpeed) {
  const long double k = std::sqrt(static_cast<long double>(kA) * kB);
  const long double ve = std::sqrt(static_cast<long double>(kB) / kA);
  for (double z0 : {0.0, 0.3, 0.9}) {
    for (double z1 : {0.31, 0.5, 0.9, 0.95, 0.999, 0.999999}) {
      if (z1 <= z0) continue;
      const double v0 = z0 * Ve();
      const double v1 = z1 * Ve();
      const double tau = FullThrustDurationToSpeed(kA, kB, v0, v1);
      const long double ref = (std::atanh(v1 / ve) - std::atanh(v0 / ve)) / k;
      // atanh(z1) has condition number z1/((1 - z1^2) atanh(z1)): the one
      // rounding of V1/Ve is amplified by it, whichever way tau is computed.
      const double amplification = 1.0 / ((1.0 - z1 * z1) * static_cast<double>(k * ref));
      EXPECT_TRUE(RelNear(tau, ref, 1e-13 + 4e-16 * amplification))
          << "z0 = " << z0 << ", z1 = " << z1;
      EXPECT_TRUE(RelNear(FullThrust(kA, kB, v0, tau).V, v1, 1e-13))
          << "z0 = " << z0 << ", z1 = " << z1;
    }
  }
  EXPECT_EQ(FullThrustDurationToSpeed(kA, kB, 1.0, 1.0), 0.0);
  // The paper's plan: from rest to Vc = 2.27 m/s takes about 2.5 s.
  EXPECT_NEAR(FullThrustDurationToSpeed(kA, kB, 0.0, 2.271), 2.51, 0.01);
}

// The distance to a speed against long double from V^2 = Ve^2 - (Ve^2 -
// V0^2) exp(-2 a D), and against the full-thrust arc to the same speed.
TEST(ArcsInverse, DistanceToSpeed) {
  const long double ve2 = static_cast<long double>(kB) / kA;
  for (double z0 : {0.0, 0.3, 0.9}) {
    for (double z1 : {0.31, 0.5, 0.9, 0.95, 0.999, 0.999999}) {
      if (z1 <= z0) continue;
      const double v0 = z0 * Ve();
      const double v1 = z1 * Ve();
      const double d = FullThrustDistanceToSpeed(kA, kB, v0, v1);
      const long double ref = std::log((ve2 - static_cast<long double>(v0) * v0) /
                                       (ve2 - static_cast<long double>(v1) * v1)) /
                              (2.0L * kA);
      // As for the duration: 1 - z1^2 amplifies the rounding of V1.
      const double amplification = 1.0 / ((1.0 - z1 * z1) * static_cast<double>(kA * ref));
      EXPECT_TRUE(RelNear(d, ref, 1e-13 + 4e-16 * amplification))
          << "z0 = " << z0 << ", z1 = " << z1;
      const double tau = FullThrustDurationToSpeed(kA, kB, v0, v1);
      EXPECT_TRUE(RelNear(FullThrust(kA, kB, v0, tau).D, d, 1e-12 + 4e-16 * amplification))
          << "z0 = " << z0 << ", z1 = " << z1;
    }
  }
  EXPECT_EQ(FullThrustDistanceToSpeed(kA, kB, 1.0, 1.0), 0.0);
}

// ---------------------------------------------------------------------------
// Glide and cruise
// ---------------------------------------------------------------------------

TEST(ArcsGlide, MatchesClosedFormAndOde) {
  for (double v0 : {0.1, 1.0, 2.27, 2.37}) {
    for (double tau : {1e-9, 1e-3, 0.5, 0.69, 10.0, 2000.0}) {
      const ArcEnd<double> end = Glide(kA, v0, tau);
      const long double g = static_cast<long double>(kA) * v0 * tau;
      EXPECT_TRUE(RelNear(end.V, v0 / (1.0L + g), 1e-15)) << "v0 = " << v0 << ", tau = " << tau;
      EXPECT_TRUE(RelNear(end.D, std::log1p(g) / kA, 1e-14)) << "v0 = " << v0;
      EXPECT_EQ(end.E, 0.0);
      // dV/dt = -a V^2 (u = 0) by a central difference.
      if (tau > 1e-2) {
        const double h = 1e-5 * tau;
        const double dvdt = (Glide(kA, v0, tau + h).V - Glide(kA, v0, tau - h).V) / (2 * h);
        EXPECT_TRUE(RelNear(dvdt, -kA * end.V * end.V, 1e-6));
        const double dddt = (Glide(kA, v0, tau + h).D - Glide(kA, v0, tau - h).D) / (2 * h);
        EXPECT_TRUE(RelNear(dddt, end.V, 1e-6));
      }
    }
  }
  // The Pontryagin glide of {1,uc,0} lasts 1/(2 a Vc), ends at 2Vc/3 after
  // ln(3/2)/a metres.
  const double vc = 2.27;
  const ArcEnd<double> closing = Glide(kA, vc, 1.0 / (2.0 * kA * vc));
  EXPECT_TRUE(RelNear(closing.V, 2.0 * vc / 3.0, 1e-15));
  EXPECT_TRUE(RelNear(closing.D, std::log(1.5) / kA, 1e-15));
  EXPECT_NEAR(closing.D, 1.267, 5e-4);
}

TEST(ArcsGlide, InverseRoundTrip) {
  for (double v0 : {0.1, 1.0, 2.27}) {
    for (double d : LogSpace(1e-9, 50.0, 40)) {
      const double tau = GlideDurationToDistance(kA, v0, d);
      ASSERT_TRUE(std::isfinite(tau) && tau > 0.0);
      EXPECT_TRUE(RelNear(Glide(kA, v0, tau).D, d, 1e-13)) << "v0 = " << v0 << ", d = " << d;
      const long double ref = std::expm1(static_cast<long double>(kA) * d) / (kA * v0);
      EXPECT_TRUE(RelNear(tau, ref, 1e-14));
    }
  }
}

TEST(ArcsCruise, EnergyAndForce) {
  for (double vc : {0.5, 1.5, 2.27, 2.37}) {
    for (double tau : {1e-9, 1.0, 45.1, 2000.0}) {
      const ArcEnd<double> end = Cruise(kA, vc, tau);
      EXPECT_EQ(end.V, vc);
      EXPECT_TRUE(RelNear(end.D, vc * tau, 1e-15));
      EXPECT_TRUE(RelNear(end.E, kA * vc * vc * vc * tau, 1e-15));
      EXPECT_TRUE(RelNear(CruiseDurationToEnergy(kA, vc, end.E), tau, 1e-15));
    }
    const double uc = CruiseForce(kA, kB, vc);
    EXPECT_TRUE(RelNear(uc, kA * vc * vc / kB, 1e-15));
    // The cruise force holds the speed: dV/dt = b*uc - a*Vc^2 = 0.
    EXPECT_NEAR(kB * uc - kA * vc * vc, 0.0, 1e-14);
    // Power = b*uc*Vc.
    EXPECT_TRUE(RelNear(CruisePower(kA, vc), kB * uc * vc, 1e-15));
  }
  // The paper's uc = 0.92 at Vc = 2.27 (eq. 34 with a/b = 0.18).
  EXPECT_NEAR(CruiseForce(kA, kB, 2.271), 0.92, 0.005);
}

// ---------------------------------------------------------------------------
// Jets
// ---------------------------------------------------------------------------

using Jet2 = ceres::Jet<double, 2>;

TEST(ArcsJets, FullThrustDerivativesMatchFiniteDifferences) {
  for (double z : {0.0, 0.5, 0.999}) {
    for (double tau : {0.01, 2.5, 20.0 / K() - 0.5, 20.0 / K() + 0.5, 100.0, 2000.0}) {
      const double v0 = z * Ve();
      const Jet2 b(kB, 0);
      const Jet2 t(tau, 1);
      const ArcEnd<Jet2> end = FullThrust(kA, b, Jet2(v0), t);
      ASSERT_TRUE(std::isfinite(end.D.a) && std::isfinite(end.D.v[0]) && std::isfinite(end.D.v[1]));
      EXPECT_TRUE(RelNear(end.D.a, FullThrust(kA, kB, v0, tau).D, 1e-15));
      // dD/dtau = V (exactly, analytically).
      EXPECT_TRUE(RelNear(end.D.v[1], end.V.a, 1e-12)) << "z = " << z << ", tau = " << tau;
      const double ht = 1e-5 * tau;
      const double dd_dtau =
          (FullThrust(kA, kB, v0, tau + ht).D - FullThrust(kA, kB, v0, tau - ht).D) / (2 * ht);
      EXPECT_TRUE(RelNear(end.D.v[1], dd_dtau, 1e-6)) << "z = " << z << ", tau = " << tau;
      const double hb = 1e-5 * kB;
      const double dd_db =
          (FullThrust(kA, kB + hb, v0, tau).D - FullThrust(kA, kB - hb, v0, tau).D) / (2 * hb);
      EXPECT_TRUE(RelNear(end.D.v[0], dd_db, 1e-6)) << "z = " << z << ", tau = " << tau;
      // Energy = b*D, so dE/db = D + b dD/db.
      EXPECT_TRUE(RelNear(end.E.v[0], end.D.a + kB * end.D.v[0], 1e-12));
    }
  }
}

TEST(ArcsJets, FromRestDerivativeInBIsAnalytic) {
  // D = ln cosh(sqrt(ab) t)/a: dD/db = tanh(k t) * t * sqrt(a/b) / (2a).
  for (double tau : {0.5, 5.0, 50.0, 2000.0}) {
    const ArcEnd<Jet2> end = FullThrust(kA, Jet2(kB, 0), Jet2(0.0), Jet2(tau, 1));
    const double expected = std::tanh(K() * tau) * tau * std::sqrt(kA / kB) / (2.0 * kA);
    EXPECT_TRUE(RelNear(end.D.v[0], expected, 1e-13)) << "tau = " << tau;
    // dV/dtau = b - a V^2.
    EXPECT_NEAR(end.V.v[1], kB - kA * end.V.a * end.V.a, 1e-9 * kB) << "tau = " << tau;
  }
}

TEST(ArcsJets, InversesDifferentiate) {
  // d tau / d d = 1/V(tau) for the full-thrust and glide inverses.
  for (double z : {0.0, 0.5, 0.999}) {
    const double v0 = z * Ve();
    for (double d : {0.5, 10.0, 100.0}) {
      const Jet2 tau = FullThrustDurationToDistance(kA, Jet2(kB), Jet2(v0), Jet2(d, 0));
      const double v_end = FullThrust(kA, kB, v0, tau.a).V;
      EXPECT_TRUE(RelNear(tau.v[0], 1.0 / v_end, 1e-12)) << "z = " << z << ", d = " << d;
      const Jet2 g = GlideDurationToDistance(kA, Jet2(2.0), Jet2(d, 0));
      EXPECT_TRUE(RelNear(g.v[0], 1.0 / Glide(kA, 2.0, g.a).V, 1e-12));
    }
  }
}

}  // namespace
}  // namespace test_arcs
}  // namespace swimfit
