// The optimum of the aerobic model (control/aerobic.hpp) against checks that
// share nothing with its derivation:
//  * with sigma = 0, the paper solver's optimum over its ten candidates;
//  * with sigma > 0, the unrestricted IPOPT transcription, which assumes no
//    structure, and its control's pattern (full thrust, cruise, boundary arc);
//  * CVODES integrating the {1,uc,B} control with no closed form;
//  * the envelope theorem, by finite differences of the solved optimum.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "swimfit/control/aerobic.hpp"
#include "swimfit/control/optimal.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/control/transcription.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/model/arcs.hpp"
#include "swimfit/ode/cvodes_integrator.hpp"

namespace swimfit {
namespace test_aerobic_optimal {
namespace {

constexpr double kPaperB = 1.8024826393679267;

TEST(AerobicOptimal, WithoutSupplyIsThePaperOptimum) {
  for (const ModelParameters& p :
       {ModelParameters{0.32, kPaperB, 176.0}, ModelParameters{0.32, 1.5, 120.0},
        ModelParameters{0.4, 2.2, 250.0}}) {
    const double Tc = CriticalTime(p);
    EXPECT_NEAR(AerobicCriticalTime({p.a, p.b, p.E0, 0.0}), Tc, 1e-9 * Tc);
    for (double tf : {0.5 * Tc, Tc + 0.3, Tc + 2.0, 1.2 * Tc, 2.5 * Tc, 10.0 * Tc}) {
      const CandidateSolution paper = SolveOptimal(PaperCandidates(), p, tf).winner();
      const AerobicSolution s = SolveAerobic({p.a, p.b, p.E0, 0.0}, tf);
      EXPECT_NEAR(s.distance, paper.distance, 1e-9 * paper.distance) << "tf = " << tf;
      EXPECT_EQ(s.structure, paper.effective.ToString()) << "tf = " << tf;
      if (s.structure == "1,uc,0") {
        EXPECT_NEAR(s.Vc, paper.CruiseSpeed(), 1e-8) << "tf = " << tf;
        // The closing glide of {1,uc,0} lasts 1/(2*a*Vc) (optimal.hpp).
        EXPECT_NEAR(tf - s.t2, 1.0 / (2.0 * p.a * s.Vc), 1e-7) << "tf = " << tf;
      }
    }
  }
}

TEST(AerobicOptimal, ASmallSupplyIsASmallChange) {
  const AerobicParameters dry{0.32, kPaperB, 176.0, 0.0};
  AerobicParameters wet = dry;
  wet.sigma = 1e-6;
  for (double tf : {48.3, 105.35}) {
    const AerobicSolution s0 = SolveAerobic(dry, tf), s1 = SolveAerobic(wet, tf);
    EXPECT_EQ(s1.structure, "1,uc,B");
    // dD*/dsigma is of the order of tf*beta: 1e-6 W/kg moves D by < 1e-4 m.
    EXPECT_GT(s1.distance, s0.distance);
    EXPECT_LT(s1.distance - s0.distance, 1e-4);
  }
}

struct Case {
  AerobicParameters p;
  double tf;
  double V0 = 0.0;                   // speed at the start
  const char* structure = "1,uc,B";  // the optimum's
};

class AerobicAgainstTranscription : public ::testing::TestWithParam<Case> {};

TEST_P(AerobicAgainstTranscription, NoControlGoesFarther) {
  const Case c = GetParam();
  const AerobicSolution s = SolveAerobic(c.p, c.tf, c.V0);
  ASSERT_EQ(s.structure, c.structure);
  const TranscriptionResult tr = SolveTranscription({c.p.a, c.p.b, c.p.E0, c.p.sigma, c.V0}, c.tf);
  ASSERT_TRUE(tr.converged) << tr.status;
  // The transcription imposes E >= 0 at its nodes only; the energy it
  // borrows between them (|min_energy|) is worth at most beta = dD*/dE0 =
  // 1/(3*a*Vc^2) metres per J/kg. Beyond that it must not beat the optimum.
  const double beta = 1.0 / (3.0 * c.p.a * s.Vc * s.Vc);
  const double borrowed = std::max(0.0, -tr.min_energy);
  EXPECT_LT(borrowed, 1e-3);
  EXPECT_GE(s.distance, tr.distance - beta * borrowed - 1e-9)
      << "the transcription swims " << tr.distance - s.distance << " m farther";
  // Short only by its discretisation: the shortfall limit of control/verify.hpp.
  EXPECT_LT(s.distance - tr.distance, 1e-6 * s.distance) << "the transcription stops short";

  // Its control has the pattern: 1 before t1 (0 when the race opens with a
  // glide), uc = a*Vc^2/b between t1 and t2, sigma/(b*V) after t2, away from
  // the switches where it rings.
  const double first = s.glide_first ? 0.0 : 1.0;
  const double uc = CruiseForce(c.p.a, c.p.b, s.Vc);
  int compared = 0;
  for (std::size_t k = 0; k + 1 < tr.t.size(); ++k) {
    const double t0 = tr.t[k], t1 = tr.t[k + 1], margin = 10.0 * (t1 - t0);
    if (t1 < s.t1 - margin) {
      EXPECT_NEAR(tr.u[k], first, 1e-3) << "first arc at t = " << t0;
    } else if (t0 > s.t1 + margin && t1 < s.t2 - margin) {
      EXPECT_NEAR(tr.u[k], uc, 1e-3) << "cruise at t = " << t0;
    } else if (t0 > s.t2 + margin) {
      const double V = 0.5 * (tr.V[k] + tr.V[k + 1]);
      EXPECT_NEAR(tr.u[k], c.p.sigma / (c.p.b * V), 1e-3) << "boundary arc at t = " << t0;
    } else {
      continue;
    }
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

INSTANTIATE_TEST_SUITE_P(SupplyAndRaceLength, AerobicAgainstTranscription,
                         ::testing::Values(Case{{0.32, kPaperB, 100.0, 0.5}, 50.0},
                                           Case{{0.32, kPaperB, 100.0, 2.0}, 50.0},
                                           Case{{0.32, kPaperB, 100.0, 1.0}, 250.0},
                                           Case{{0.4, 2.2, 60.0, 1.5}, 120.0},
                                           // Entering faster than the cruise: a glide first.
                                           Case{{0.32, 1.8, 80.0, 1.5}, 240.0, 2.0, "0,uc,B"},
                                           Case{{0.32, 1.8, 80.0, 1.5}, 60.0, 2.3, "0,uc,B"},
                                           Case{{0.32, 1.8, 80.0, 1.5}, 60.0, 1.0},
                                           // Without a supply from a moving start: the
                                           // glides' family reaches 1e300 s below s = 0.
                                           Case{{0.32, 1.36656, 193.61, 0.0}, 95.0, 1.9, "0,uc,0"},
                                           Case{{0.32, 1.36656, 193.61, 0.0}, 300.0, 1.9, "0,uc,0"},
                                           Case{{0.32, kPaperB, 40.0, 0.0}, 60.0, 1.2, "1,uc,0"},
                                           // A store that lasts minutes at full thrust: the
                                           // maximum within the first even step of the scan.
                                           Case{{0.42929372748615285, 1.0475778002237852,
                                                 178.87460814390894, 1.4558559313072119},
                                                1016.9010988930581}));

// At the edges of rounding the optimum is still an optimum, not NaN or an
// error: sigma one rounding step below b*Ve (the store falls by less than
// its rounding, and never runs out), and tf a few rounding steps above Tc
// (the family is its end alone).
TEST(AerobicOptimal, AtTheEdgesOfRoundingTheOptimumIsFullThrust) {
  const AerobicParameters lasting{0.35635300203555553, 8.0141029702696631, 184.52527653391951,
                                  38.00512510166655};
  const double V0 = 2.4701492480471408;
  const AerobicSolution s = SolveAerobic(lasting, 100.0, V0);
  EXPECT_EQ(s.structure, "1");
  EXPECT_NEAR(s.distance, FullThrust(lasting.a, lasting.b, V0, 100.0).D, 1e-12 * s.distance);
  // The same from a start faster than sigma/b, which rounds to Ve.
  const AerobicParameters near_Ve{0.060819562293557942, 0.65644630176591079, 0.2024863881709266,
                                  2.1566375560743891};
  const double V2 = 2.6308926797466583, long_race = 1227.0365702422248;
  const AerobicSolution u = SolveAerobic(near_Ve, long_race, V2);
  EXPECT_EQ(u.structure, "1");
  EXPECT_NEAR(u.distance, FullThrust(near_Ve.a, near_Ve.b, V2, long_race).D, 1e-12 * u.distance);
  const AerobicParameters brief{0.026503012596646652, 20.0, 0.1, 4.0951104145344277e-06};
  const double V1 = 2.0475553453266304e-07, tf = 0.022361173633659755;
  const AerobicSolution t = SolveAerobic(brief, tf, V1);
  EXPECT_GT(tf, t.Tc);
  EXPECT_NEAR(t.distance, FullThrust(brief.a, brief.b, V1, tf).D, 1e-9 * t.distance);
}

// CVODES integrates the optimal control, knowing no closed form: full thrust
// to t1, the cruise force to t2, then u = sigma/(b*V) (hold_energy) to tf.
TEST(AerobicOptimal, CvodesSwimsTheSameRace) {
  for (const Case& c :
       {Case{{0.32, kPaperB, 100.0, 1.0}, 120.0}, Case{{0.32, 1.5, 80.0, 1.2}, 900.0}}) {
    const AerobicSolution s = SolveAerobic(c.p, c.tf);
    ASSERT_EQ(s.structure, "1,uc,B");
    const std::vector<ControlPiece> pieces{
        {s.t1, 1.0, false}, {s.t2, CruiseForce(c.p.a, c.p.b, s.Vc), false}, {c.tf, 0.0, true}};
    const std::vector<IntegratedState> at = CvodesIntegrator().Sample(
        OdeModel{c.p.a, c.p.b, c.p.E0, c.p.sigma}, pieces, {s.t1, s.t2, c.tf});
    EXPECT_NEAR(at[0].V, s.Vc, 1e-8);
    EXPECT_NEAR(at[1].V, s.Vc, 1e-8);
    EXPECT_NEAR(at[1].E, 0.0, 1e-7) << "the store runs out where the boundary arc starts";
    EXPECT_NEAR(at[2].E, 0.0, 1e-7);
    EXPECT_NEAR(at[2].V, s.V_end, 1e-8);
    EXPECT_NEAR(at[2].D, s.distance, 1e-8 * s.distance);
  }
}

// A store so small that it runs out before full thrust reaches the steady
// speed Vs: no cruise can drain it (a cruise at or below Vs refills it), so
// the optimum is full thrust to Tc and then the boundary arc, which speeds
// up towards Vs. CVODES swims the same race.
TEST(AerobicOptimal, AStoreThatRunsOutBelowTheSteadySpeedIsFullThrustThenBoundary) {
  const AerobicParameters p{0.32, 1.8, 0.1, 1.5};
  const double Tc = AerobicCriticalTime(p);
  const double Vs = AerobicSteadySpeed(p.a, p.sigma);
  ASSERT_LT(FullThrust(p.a, p.b, 0.0, Tc).V, Vs) << "the case this test is about";
  for (const double tf : {20.0, 60.0, 300.0}) {
    const AerobicSolution s = SolveAerobic(p, tf);
    EXPECT_EQ(s.structure, "1,B") << tf;
    EXPECT_DOUBLE_EQ(s.t2, Tc) << tf;
    const std::vector<ControlPiece> pieces{{Tc, 1.0, false}, {tf, 0.0, true}};
    const std::vector<IntegratedState> at =
        CvodesIntegrator().Sample(OdeModel{p.a, p.b, p.E0, p.sigma}, pieces, {Tc, tf});
    EXPECT_NEAR(at[0].E, 0.0, 1e-7) << tf;
    EXPECT_NEAR(at[1].E, 0.0, 1e-7) << tf;
    EXPECT_NEAR(at[1].V, s.V_end, 1e-8) << tf;
    EXPECT_LE(s.V_end, Vs * (1.0 + 1e-12)) << tf;  // towards Vs, to rounding by 60 s
    EXPECT_NEAR(at[1].D, s.distance, 1e-8 * s.distance) << tf;
  }
  // The minimum time inverts it.
  EXPECT_NEAR(SolveAerobic(p, AerobicMinimumTime(p, 100.0)).distance, 100.0, 1e-9);
}

// The slope of D over the first arc in closed form, whose roots the optimum
// is found at, against the Jet of CruiseBoundaryDistance: opening with full
// thrust and with a glide from a fast start, closing with the boundary arc
// and (sigma = 0) with the glide, at first arcs of the family (the cruise
// and the closing arc both of positive length).
TEST(AerobicOptimal, TheFamilysSlopeIsTheJetsSlope) {
  using J = ceres::Jet<double, 1>;
  int checked = 0;
  for (double sigma : {0.0, 0.5, 1.5}) {
    for (double V0 : {0.0, 1.0, 2.3}) {
      for (double tf : {60.0, 235.0, 900.0}) {
        for (double s : {-2.0, -0.5, 0.5, 3.0, 10.0}) {
          if (s < 0.0 && V0 == 0.0) continue;
          const AerobicParameters p{0.32, 6.0, 300.0, sigma};
          const ArcEnd<double> first = s >= 0.0 ? FullThrust(p.a, p.b, V0, s) : Glide(p.a, V0, -s);
          const double E1 = s >= 0.0 ? p.E0 + sigma * s - p.b * first.D : p.E0 - sigma * s;
          const double tau = E1 / (CruisePower(p.a, first.V) - sigma);
          if (!(tau > 0.0) || !(tf - std::abs(s) - tau > 0.0)) continue;  // not in the family
          SCOPED_TRACE(::testing::Message()
                       << "sigma " << sigma << ", V0 " << V0 << ", tf " << tf << ", s " << s);
          const J D =
              CruiseBoundaryDistance<J>(p.a, J(p.b), J(p.E0), J(p.sigma), J(tf), J(s, 0), J(V0));
          EXPECT_NEAR(CruiseBoundaryDistanceSlope(p, tf, s, V0), D.v[0],
                      1e-11 * std::max(1.0, std::abs(D.v[0])));
          ++checked;
        }
      }
    }
  }
  EXPECT_GE(checked, 40);
}

// The envelope theorem: at the optimal t1 held fixed, the Jet derivatives of
// CruiseBoundaryDistance are those of D*; dD*/dE0 is beta = 1/(3*a*Vc^2).
TEST(AerobicOptimal, DerivativesAtFixedT1AreThoseOfTheOptimum) {
  using J = ceres::Jet<double, 4>;
  const AerobicParameters p{0.32, kPaperB, 100.0, 1.0};
  const double tf = 120.0;
  const AerobicSolution s = SolveAerobic(p, tf);
  ASSERT_EQ(s.structure, "1,uc,B");
  const J D =
      CruiseBoundaryDistance<J>(p.a, J(p.b, 0), J(p.E0, 1), J(p.sigma, 2), J(tf, 3), J(s.t1));
  EXPECT_NEAR(D.a, s.distance, 1e-10);
  EXPECT_NEAR(D.v[1], 1.0 / (3.0 * p.a * s.Vc * s.Vc), 1e-8);
  const auto moved = [&](int i, double h) {
    AerobicParameters q = p;
    double t = tf;
    if (i == 0) q.b += h;
    if (i == 1) q.E0 += h;
    if (i == 2) q.sigma += h;
    if (i == 3) t += h;
    return SolveAerobic(q, t).distance;
  };
  for (int i = 0; i < 4; ++i) {
    const double h = 1e-5;
    const double fd = (moved(i, h) - moved(i, -h)) / (2.0 * h);
    EXPECT_NEAR(D.v[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "parameter " << i;
  }
}

// AerobicOptimalDistance carries exact derivatives of D* for every
// structure, the degenerate ones included (where t1 moves with the
// parameters): against central differences of the solved optimum.
TEST(AerobicOptimal, OptimalDistanceDerivativesForEveryStructure) {
  using J = ceres::Jet<double, 4>;
  const AerobicParameters p{0.32, kPaperB, 100.0, 1.0};
  const double Tc = AerobicCriticalTime(p);
  const AerobicParameters dry{0.32, kPaperB, 176.0, 0.0};
  const double Tc_dry = CriticalTime({dry.a, dry.b, dry.E0});
  struct Race {
    AerobicParameters p;
    double tf;
    const char* structure;
  };
  for (const Race& race :
       {Race{p, 0.8 * Tc, "1"}, Race{p, 120.0, "1,uc,B"}, Race{dry, 0.7 * Tc_dry, "1"},
        Race{dry, Tc_dry + 0.3, "1,0"}, Race{dry, 105.35, "1,uc,0"}}) {
    const AerobicSolution s = SolveAerobic(race.p, race.tf);
    ASSERT_EQ(s.structure, race.structure) << "tf = " << race.tf;
    const J D = AerobicOptimalDistance<J>(s, race.p.a, J(race.p.b, 0), J(race.p.E0, 1),
                                          J(race.p.sigma, 2), J(race.tf, 3));
    EXPECT_NEAR(D.a, s.distance, 1e-9 * s.distance);
    const auto moved = [&](int i, double h) {
      AerobicParameters q = race.p;
      double t = race.tf;
      (i == 0 ? q.b : i == 1 ? q.E0 : i == 2 ? q.sigma : t) += h;
      return SolveAerobic(q, t).distance;
    };
    for (int i = 0; i < 4; ++i) {
      if (i == 2 && race.p.sigma == 0.0) continue;  // sigma < 0 is outside the model
      const double h = 1e-6;
      const double fd = (moved(i, h) - moved(i, -h)) / (2.0 * h);
      EXPECT_NEAR(D.v[i], fd, 1e-5 * std::max(1.0, std::abs(fd)))
          << race.structure << ", parameter " << i;
    }
  }
}

// From a moving start the same holds, the opening glide included.
TEST(AerobicOptimal, OptimalDistanceDerivativesFromAMovingStart) {
  using J = ceres::Jet<double, 4>;
  const AerobicParameters p{0.32, 1.8, 80.0, 1.5};
  struct Race {
    double V0, tf;
    const char* structure;
  };
  for (const Race& race :
       {Race{2.0, 240.0, "0,uc,B"}, Race{1.0, 60.0, "1,uc,B"}, Race{2.0, 20.0, "1"}}) {
    // Plain copies: a lambda may not capture a structured binding in C++17.
    const double V0 = race.V0, tf = race.tf;
    const char* const structure = race.structure;
    const AerobicSolution s = SolveAerobic(p, tf, V0);
    ASSERT_EQ(s.structure, structure);
    const J D = AerobicOptimalDistance<J>(s, p.a, J(p.b, 0), J(p.E0, 1), J(p.sigma, 2), J(tf, 3));
    EXPECT_NEAR(D.a, s.distance, 1e-9 * s.distance);
    const auto moved = [&](int i, double h) {
      AerobicParameters q = p;
      double t = tf;
      (i == 0 ? q.b : i == 1 ? q.E0 : i == 2 ? q.sigma : t) += h;
      return SolveAerobic(q, t, V0).distance;
    };
    for (int i = 0; i < 4; ++i) {
      const double h = 1e-6;
      const double fd = (moved(i, h) - moved(i, -h)) / (2.0 * h);
      EXPECT_NEAR(D.v[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << structure << ", " << i;
    }
  }
  EXPECT_THROW(SolveAerobic(p, 60.0, TerminalSpeed(p.a, p.b)), std::invalid_argument);
  EXPECT_THROW(SolveAerobic(p, 60.0, -0.1), std::invalid_argument);
}

TEST(AerobicOptimal, MinimumTimeInvertsTheDistance) {
  const AerobicParameters p{0.32, kPaperB, 100.0, 1.0};
  for (double d : {25.0, 100.0, 400.0, 1500.0}) {
    const double T = AerobicMinimumTime(p, d);
    EXPECT_NEAR(SolveAerobic(p, T).distance, d, 1e-12 * d) << d << " m";
  }
  // Without a supply it is the paper solver's minimum time.
  const ModelParameters dry{0.32, kPaperB, 176.0};
  for (double d : {50.0, 100.0, 200.0}) {
    EXPECT_NEAR(AerobicMinimumTime({dry.a, dry.b, dry.E0, 0.0}, d),
                MinimumTime(CruiseGlide(), dry, d), 1e-8)
        << d << " m";
  }
  EXPECT_THROW(AerobicMinimumTime(p, 0.0), std::invalid_argument);
  // From a moving start too, and faster than from rest.
  const double T = AerobicMinimumTime(p, 400.0, 2.0);
  EXPECT_NEAR(SolveAerobic(p, T, 2.0).distance, 400.0, 1e-12 * 400.0);
  EXPECT_LT(T, AerobicMinimumTime(p, 400.0));
}

// Parameters that swim a distance slower than any swimmer races it say so:
// without a supply the optimum spreads the store over the race, a*V^2*d =
// E0, and its time grows like sqrt(a*d^3/E0) (0.1 J/kg: 100 m in 1800 s,
// against 500 s at 0.2 m/s); a terminal speed sqrt(b/a) below the slowest
// race's mean speed never gets there. Each is a clear error, and fast,
// from rest and from a dive.
TEST(AerobicOptimal, NoSwimmersRaceIsAnError) {
  const struct {
    AerobicParameters p;
    double V0, distance;
  } cases[] = {
      {{0.32, 1.8, 0.1, 0.0}, 1.2, 100.0},    {{0.32, 1.8, 0.1, 0.0}, 0.0, 50.0},
      {{0.32, 1.9916, 1.0, 0.0}, 2.4, 100.0}, {{0.32, 1.8, 1e-12, 0.0}, 1.2, 1500.0},
      {{0.32, 1.8, 0.0, 0.0}, 2.0, 100.0},    {{2.0, 0.05, 176.0, 1.5}, 0.0, 50.0},
  };
  for (const auto& c : cases) {
    EXPECT_THROW(AerobicMinimumTime(c.p, c.distance, c.V0), SlowerThanAnySwimmer)
        << "E0 " << c.p.E0 << ", V0 " << c.V0 << ", " << c.distance << " m";
  }
  // A slow swimmer still swims: 1500 m at 0.25 m/s.
  const AerobicParameters slow{0.32, 0.05, 0.1, 0.005};
  const double T = AerobicMinimumTime(slow, 1500.0);
  EXPECT_NEAR(SolveAerobic(slow, T).distance, 1500.0, 1e-9 * 1500.0);
  EXPECT_LT(T, 1500.0 / kMeanRaceSpeedRange.lo);
}

// From the optimum at a nearby time (a fit's race at its record time) the
// minimum time is the same root: from rest and from a moving start, from
// below and above it, from far off, from below full thrust's time and with
// full thrust to the finish (the sprint of a large store, below Tc); and an
// optimum from another start speed is refused.
TEST(AerobicOptimal, MinimumTimeFromANearbyOptimumIsTheSameRoot) {
  const AerobicParameters models[] = {
      {0.32, kPaperB, 100.0, 1.0}, {0.32, 1.5622, 55.0, 1.3424}, {0.32, 1.9, 400.0, 0.5}};
  for (const AerobicParameters& p : models) {
    for (double V0 : {0.0, 2.0}) {
      for (double d : {25.0, 50.0, 100.0, 400.0, 1500.0}) {
        const double T = AerobicMinimumTime(p, d, V0);
        const double full_thrust = FullThrustDurationToDistance(p.a, p.b, V0, d);
        for (double tf : {T * 0.997, T * 1.003, T * 0.5, T * 2.0, 0.9 * full_thrust}) {
          const AerobicSolution near = SolveAerobic(p, tf, V0);
          EXPECT_NEAR(AerobicMinimumTime(p, d, V0, near), T, 4e-15 * T)
              << "E0 " << p.E0 << ", V0 " << V0 << ", " << d << " m from " << tf << " s";
        }
      }
    }
  }
  const AerobicParameters& p = models[0];
  EXPECT_THROW(AerobicMinimumTime(p, 400.0, 0.0, SolveAerobic(p, 200.0, 2.0)),
               std::invalid_argument);
}

// The minimum time's continuation follows a local optimum, which can lie
// below D* (the end of the family, {1,B} or {1,0}, while D* is the family's
// {1,uc,B}; or without a supply from a dive, the full-thrust side while D*
// opens with a glide) and jump to it further on. Its root must still be
// D*'s, from rest and from a dive, from full thrust's time or from a
// nearby optimum of either branch, with a supply and without; and a race a
// swimmer swims is never refused as slower than any swimmer's.
TEST(AerobicOptimal, MinimumTimeIsTheRootOfTheGlobalOptimum) {
  const struct {
    AerobicParameters p;
    double V0, distance, near_time;
  } cases[] = {
      // A fit of six records: 200 m near its record time, on {1,B}.
      {{0.32, 1.3521844538624372, 73.412428061382471, 1.9833402505367541},
       0.0,
       200.0,
       96.413511308027736},
      // Without a supply from a dive (the free swimming of a 200 m).
      {{0.32, 2.4862463225882396, 213.78314512608242, 0.0}, 2.0532532535584753, 179.6, 90.0},
      {{0.32, 2.36659, 112.183, 0.0}, 0.0, 49.942, 18.5},
  };
  for (const auto& c : cases) {
    const double cold = AerobicMinimumTime(c.p, c.distance, c.V0);
    const double warm =
        AerobicMinimumTime(c.p, c.distance, c.V0, SolveAerobic(c.p, c.near_time, c.V0));
    for (double T : {cold, warm}) {
      EXPECT_NEAR(SolveAerobic(c.p, T, c.V0).distance, c.distance, 1e-12 * c.distance)
          << "E0 " << c.p.E0 << ", " << c.distance << " m in " << T << " s";
    }
    EXPECT_NEAR(warm, cold, 4e-15 * cold);
  }
  // Random swimmers, half without a supply, from rest and from a dive, each
  // root from full thrust's time and from optima at 0.9 to 1.1 of it.
  std::mt19937_64 bits(7);
  const auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(bits() >> 11) * 0x1.0p-53;
  };
  for (int k = 0; k < 300; ++k) {
    const AerobicParameters p{0.32, uniform(1.0, 2.6), uniform(20.0, 250.0),
                              k % 2 == 0 ? 0.0 : uniform(0.3, 2.5)};
    const double V0 = k % 4 < 2 ? 0.0 : uniform(0.5, 0.95) * TerminalSpeed(p.a, p.b);
    const double d = uniform(20.0, 1500.0);
    double T = 0.0;
    try {
      T = AerobicMinimumTime(p, d, V0);
    } catch (const SlowerThanAnySwimmer&) {
      // Then so slow that no control swims d in d / 0.2 m/s.
      EXPECT_LT(SolveAerobic(p, d / kMeanRaceSpeedRange.lo, V0).distance, d) << k;
      continue;
    }
    EXPECT_NEAR(SolveAerobic(p, T, V0).distance, d, 1e-12 * d) << k;
    for (double f : {0.9, 0.97, 1.03, 1.1}) {
      EXPECT_NEAR(AerobicMinimumTime(p, d, V0, SolveAerobic(p, f * T, V0)), T, 4e-15 * T)
          << k << " from " << f;
    }
  }
}

// The local solve that the minimum time's Newton steps use: from the optimum
// at a nearby tf it finds SolveAerobic's optimum, from rest and from a start
// faster than the cruise (the opening glide). It is local: D over the first
// arc can have a second maximum at the end of the family (full thrust until
// the store is empty), and from there it stays on it, metres short, which is
// why the minimum time confirms its root with SolveAerobic.
TEST(AerobicOptimal, RefineFollowsTheOptimumAndIsOnlyLocal) {
  const AerobicParameters p{0.32, 1.9, 90.0, 1.4};
  for (double V0 : {0.0, 2.0}) {
    for (double tf : {30.0, 60.0, 120.0, 240.0, 500.0, 900.0}) {
      const AerobicSolution near = SolveAerobic(p, tf, V0);
      for (double scale : {0.99, 1.01, 1.1}) {
        const AerobicSolution global = SolveAerobic(p, tf * scale, V0);
        const AerobicSolution local = RefineAerobic(p, tf * scale, V0, near);
        EXPECT_NEAR(local.distance, global.distance, 1e-12 * global.distance)
            << tf << " s x " << scale << " from " << V0 << " m/s";
        EXPECT_EQ(local.structure, global.structure) << tf << " s x " << scale;
      }
    }
  }
  // The women's world-record fit, at the full-thrust time of 400 m.
  const AerobicParameters women{0.32, 1.5622, 55.0, 1.3424};
  const double tf = FullThrustDurationToDistance(women.a, women.b, 0.0, 400.0);
  AerobicSolution from_end;
  from_end.first_arc = std::numeric_limits<double>::infinity();
  const AerobicSolution global = SolveAerobic(women, tf);
  const AerobicSolution local = RefineAerobic(women, tf, 0.0, from_end);
  EXPECT_LT(local.distance, global.distance - 1.0);
  EXPECT_GT(local.first_arc, 10.0 * global.first_arc);
}

// As a fit uses it: from the optimum at nearby parameters (each of b, E0
// and sigma moved by 1e-3, and all three by 2 %), the refinement finds
// SolveAerobic's optimum and carries the critical time of its own parameters,
// which the next refinement's Newton iteration starts from; also where sigma
// nears b*Ve, where the store loses digits and the Newton steps stall at its
// rounding. From a first arc far below the family's lower end (a cruise that
// cannot drain the store by tf) it searches that end and climbs from it.
TEST(AerobicOptimal, RefineFollowsTheParametersAndCarriesTheCriticalTime) {
  const AerobicParameters base{0.32, 1.9, 90.0, 1.4};
  const double Ve = TerminalSpeed(base.a, base.b);
  for (double V0 : {0.0, 2.0}) {
    for (double tf : {60.0, 240.0, 900.0}) {
      const AerobicSolution near = SolveAerobic(base, tf, V0);
      EXPECT_EQ(near.Tc, AerobicCriticalTime(base, V0));
      std::vector<AerobicParameters> moved;
      for (int k = 0; k < 3; ++k) {
        for (double f : {0.999, 1.001}) {
          AerobicParameters q = base;
          (k == 0 ? q.b : k == 1 ? q.E0 : q.sigma) *= f;
          moved.push_back(q);
        }
      }
      moved.push_back({base.a, 1.02 * base.b, 0.98 * base.E0, 1.02 * base.sigma});
      for (const AerobicParameters& q : moved) {
        const AerobicSolution global = SolveAerobic(q, tf, V0);
        const AerobicSolution local = RefineAerobic(q, tf, V0, near);
        EXPECT_NEAR(local.distance, global.distance, 1e-12 * global.distance)
            << tf << " s from " << V0 << " m/s, b " << q.b << " E0 " << q.E0 << " sigma "
            << q.sigma;
        EXPECT_EQ(local.structure, global.structure);
        const double Tc = AerobicCriticalTime(q, V0);
        EXPECT_NEAR(local.Tc, Tc, 8e-16 * Tc) << "b " << q.b << " E0 " << q.E0;
      }
    }
  }
  for (double share : {0.9, 0.98}) {
    AerobicParameters q = base;
    q.sigma = share * base.b * Ve;
    AerobicSolution near = SolveAerobic(q, 600.0);
    q.E0 *= 1.001;
    const double Tc = AerobicCriticalTime(q);
    EXPECT_NEAR(RefineAerobic(q, 600.0, 0.0, near).Tc, Tc, 1e-12 * Tc) << share;
  }
  const AerobicSolution global = SolveAerobic(base, 240.0);
  AerobicSolution below = global;
  below.first_arc = 1e-3;  // full thrust to a speed far below any cruise that drains the store
  const AerobicSolution local = RefineAerobic(base, 240.0, 0.0, below);
  EXPECT_NEAR(local.distance, global.distance, 1e-12 * global.distance);
  EXPECT_NEAR(local.first_arc, global.first_arc, 1e-9 * global.first_arc);
}

// The minimum time's Newton steps use dD*/dtf = V(tf), the Hamiltonian at
// the free end: against central differences of D*, for every structure
// (full thrust, the thin {1,B} band, {1,uc,B}) and from a moving start.
TEST(AerobicOptimal, DistanceGrowsWithTimeAtTheFinalSpeed) {
  const AerobicParameters p{0.32, kPaperB, 100.0, 1.0};
  for (double V0 : {0.0, 2.0}) {
    const double Tc = AerobicCriticalTime(p, V0);
    for (double tf : {0.5 * Tc, Tc + 0.05, 60.0, 240.0, 900.0}) {
      const AerobicSolution s = SolveAerobic(p, tf, V0);
      const double h = 1e-6 * tf;
      const double slope =
          (SolveAerobic(p, tf + h, V0).distance - SolveAerobic(p, tf - h, V0).distance) / (2 * h);
      EXPECT_NEAR(slope, s.V_end, 1e-6 * s.V_end) << "tf " << tf << " {" << s.structure << "}";
    }
  }
}

TEST(AerobicOptimal, ShortRacesAndLargeSuppliesAreFullThrust) {
  const AerobicParameters p{0.32, kPaperB, 100.0, 1.0};
  const double Tc = AerobicCriticalTime(p);
  const AerobicSolution s = SolveAerobic(p, 0.9 * Tc);
  EXPECT_EQ(s.structure, "1");
  EXPECT_NEAR(s.distance, FullThrust(p.a, p.b, 0.0, 0.9 * Tc).D, 1e-12);
  EXPECT_GT(s.energy_left, 0.0);
  // A supply above b*Ve pays for full thrust for ever.
  AerobicParameters rich = p;
  rich.sigma = 1.01 * p.b * TerminalSpeed(p.a, p.b);
  EXPECT_EQ(AerobicCriticalTime(rich), std::numeric_limits<double>::infinity());
  EXPECT_EQ(SolveAerobic(rich, 900.0).structure, "1");
}

TEST(AerobicOptimal, RejectsBadParameters) {
  EXPECT_THROW(SolveAerobic({0.32, kPaperB, 100.0, -1.0}, 50.0), std::invalid_argument);
  EXPECT_THROW(SolveAerobic({0.32, 0.0, 100.0, 1.0}, 50.0), std::invalid_argument);
  EXPECT_THROW(SolveAerobic({0.32, kPaperB, 100.0, 1.0}, -1.0), std::invalid_argument);
  EXPECT_THROW(SolveAerobic({0.32, kPaperB, NAN, 1.0}, 50.0), std::invalid_argument);
}

}  // namespace
}  // namespace test_aerobic_optimal
}  // namespace swimfit
