// swimfit simulate: CVODES pacing against the closed forms and the optimal
// plan; profiles and strategies that cannot be swum, through the real CLI.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/model/arcs.hpp"
#include "swimfit/planning/plan.hpp"
#include "swimfit/planning/simulate.hpp"

namespace swimfit {
namespace test_simulate {
namespace {

using nlohmann::json;
using namespace testing_support;

const ModelParameters kPaper{0.32, 1.8024826393679263, 176.3212468134553};
const ModelParameters kWomen{0.32, 1.5055538897644605, 148.35606130091284};

std::vector<std::string> Model() {
  return {"--a", "0.32", "--b", "1.8024826393679263", "--E0", "176.3212468134553"};
}
std::vector<std::string> Args(std::vector<std::string> head) {
  for (const auto& m : Model()) head.push_back(m);
  return head;
}
// ---------------------------------------------------------------------------

SimulationOptions Race(double D) {
  SimulationOptions o;
  o.distance_m = D;
  o.resolution = 0.0;
  return o;
}

Strategy Named(StrategyKind kind, std::optional<double> target = {}, double percent = 0.0) {
  Strategy s;
  s.kind = kind;
  s.target_time = target;
  s.split_percent = percent;
  return s;
}

// All-out is {1} (eq. 28) until E = 0 at Tc, then the glide of eq. 32.
TEST(SimulateAllOut, ClosedFormThenGlide) {
  for (const auto& p : {kPaper, kWomen}) {
    const double D = 100.0;  // Dmax < 100 m: a glide of a few metres at the end
    SimulationOptions o = Race(D);
    o.resolution = 0.25;
    const SimulationResult r = Simulate(p, Named(StrategyKind::kAllOut), o);
    const double Tc = CriticalTime(p);
    ASSERT_TRUE(r.energy_ran_out);
    EXPECT_NEAR(r.exhaustion_time, Tc, 1e-8 * Tc);
    EXPECT_NEAR(r.exhaustion_distance, CriticalDistance(p), 1e-8 * D);
    const double Vc = FullThrust(p.a, p.b, 0.0, Tc).V;
    const double expected = Tc + GlideDurationToDistance(p.a, Vc, D - CriticalDistance(p));
    EXPECT_NEAR(r.finish_time, expected, 1e-8 * expected);
    for (const auto& s : r.trajectory) {
      if (s.t < Tc) {
        EXPECT_NEAR(s.V, FullThrust(p.a, p.b, 0.0, s.t).V, 1e-8) << s.t;
        EXPECT_EQ(s.u, 1.0);
      } else if (s.t > Tc) {
        EXPECT_NEAR(s.V, Glide(p.a, Vc, s.t - Tc).V, 1e-8) << s.t;
        EXPECT_EQ(s.u, 0.0);
      }
    }
  }
}

// The optimal plan's control replayed by CVODES loses nothing; the same plan
// as "hold Vc" (the even pace at the optimal cruise speed) neither, since
// exhaustion at t2 starts the optimal closing glide.
TEST(SimulateOptimal, OwnControlAndEvenPaceAtVc) {
  for (double D : {100.0, 200.0}) {
    const RacePlan plan = MinimumTimePlan(kPaper, D, *ParsePool("50m"));
    const SimulationResult own = Simulate(kPaper, OptimalControlProfile(plan), Race(D));
    EXPECT_NEAR(own.seconds_lost, 0.0, 1e-6) << D;
    Strategy hold;
    hold.kind = StrategyKind::kSpeedProfile;
    hold.speed_profile = {{0.0, plan.cruise_speed}};
    const SimulationResult even = Simulate(kPaper, hold, Race(D));
    EXPECT_NEAR(even.seconds_lost, 0.0, 1e-6) << D;
    EXPECT_NEAR(even.exhaustion_distance, plan.exhaustion_distance, 1e-6) << D;
  }
}

// The optimum is optimal: no strategy beats it.
TEST(SimulateOptimal, SecondsLostNonNegative) {
  for (double D : {100.0, 200.0, 400.0}) {
    const double T = MinimumRaceTime(kPaper, D);
    // Near the optimum but not it: a shorter sprint, then 3 % below uc.
    const RacePlan plan = MinimumTimePlan(kPaper, D, *ParsePool("50m"));
    Strategy profile;
    profile.kind = StrategyKind::kTimeProfile;
    profile.time_profile = {{0.8 * plan.full_thrust_end_time, 1.0},
                            {INFINITY, 0.97 * plan.cruise_force}};
    for (const Strategy& s :
         {Named(StrategyKind::kAllOut), Named(StrategyKind::kEvenPace),
          Named(StrategyKind::kEvenPace, T + 1.0), Named(StrategyKind::kNegativeSplit, {}, 2.0),
          Named(StrategyKind::kPositiveSplit, {}, 2.0),
          Named(StrategyKind::kNegativeSplit, T * 1.02, 3.0), profile}) {
      if (s.kind == StrategyKind::kAllOut && D > 100.0) continue;  // glides for ever
      const SimulationResult r = Simulate(kPaper, s, Race(D));
      EXPECT_GT(r.seconds_lost, 1e-4) << r.description << ", D = " << D;
    }
  }
}

// While the energy lasts, the CVODES run of an even or split pace finishes at
// the time its closed form (SwimSpeedTargets) was solved for.
TEST(SimulateEven, HitsTargetTime) {
  const double D = 200.0;
  const double T = MinimumRaceTime(kPaper, D) + 3.0;
  for (const Strategy& s :
       {Named(StrategyKind::kEvenPace, T), Named(StrategyKind::kNegativeSplit, T, 2.0),
        Named(StrategyKind::kPositiveSplit, T, 2.0)}) {
    const SimulationResult r = Simulate(kPaper, s, Race(D));
    ASSERT_FALSE(r.energy_ran_out) << r.description;
    EXPECT_NEAR(r.finish_time, T, 1e-7 * T) << r.description;
    EXPECT_GT(r.energy_left, 0.0);
  }
  // Negative split: the second 100 m is faster than the first.
  const SimulationResult neg =
      Simulate(kPaper, Named(StrategyKind::kNegativeSplit, T, 2.0), Race(D));
  ASSERT_EQ(neg.fifty_splits.size(), 4u);
  EXPECT_LT(neg.fifty_splits[3].time - neg.fifty_splits[1].time, neg.fifty_splits[1].time);
}

// Distance in a given time: all-out for tf <= Tc is the optimum {1}.
// A 50 m negative split with the fastest pace whose energy lasts would need a
// second half above Ve: the target is capped, and the description says so,
// with the energy left over that the simulation also ends with.
TEST(SimulateSplit, ACapAtTheTerminalSpeedIsReported) {
  const SimulationResult r =
      Simulate(kPaper, Named(StrategyKind::kNegativeSplit, {}, 5.0), Race(50.0));
  EXPECT_NE(r.description.find("capped: the second half's target is held just under the "
                               "terminal speed Ve = 2.3733 m/s"),
            std::string::npos)
      << r.description;
  EXPECT_GT(r.energy_left, 1.0);
  EXPECT_NE(r.description.find(fmt::format("{:.2f} J/kg are left", r.energy_left)),
            std::string::npos)
      << r.description << " / " << r.energy_left;
  // Where the energy runs out first, no cap and no such words.
  const SimulationResult longer =
      Simulate(kPaper, Named(StrategyKind::kNegativeSplit, {}, 5.0), Race(200.0));
  EXPECT_EQ(longer.description.find("capped"), std::string::npos) << longer.description;
  EXPECT_NE(longer.description.find("fastest pace whose energy lasts"), std::string::npos);
}

TEST(SimulateTimeMode, AllOutBelowCriticalTime) {
  SimulationOptions o = Race(100.0);
  o.time_limit = 30.0;
  const SimulationResult r = Simulate(kPaper, Named(StrategyKind::kAllOut), o);
  EXPECT_NEAR(r.distance_reached, FullThrust(kPaper.a, kPaper.b, 0.0, 30.0).D, 1e-8);
  EXPECT_NEAR(r.seconds_lost, 0.0, 1e-7);
  EXPECT_NEAR(r.metres_short, 0.0, 1e-7);
}

TEST(SimulateProfiles, ParseErrors) {
  auto expect_error = [](const std::string& text, int line, const std::string& reason) {
    try {
      ParseProfile(text, "p.csv");
      ADD_FAILURE() << "no error for\n" << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_code(), kExitBadProfile);
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_TRUE(Contains(e.reason(), reason)) << e.what();
    }
  };
  expect_error("t,u\n0,1\n10,1.2\n", 3, "outside [0, 1]");
  expect_error("t,u\n0,1\n10,-0.1\n", 3, "outside [0, 1]");
  expect_error("t,u\n0,1\n20,0.9\n10,0.8\n", 4, "before");
  expect_error("t,u\n0,1\n10,0.9\n10,0.8\n", 4, "duplicate");
  expect_error("t,u\n5,1\n", 2, "first row");
  expect_error("time,force\n0,1\n", 1, "unknown header");
  expect_error("t,u\n0,abc\n", 2, "not a number");
  expect_error("# only a comment\n", 0, "empty profile");
  expect_error("distance_m,speed\n0,2\n50,-1\n", 3, "negative");
  const Strategy ok = ParseProfile("# pacing\nt,u\n0,1\n\n5,0.9\n", "p.csv");
  ASSERT_EQ(ok.time_profile.size(), 2u);
  EXPECT_EQ(ok.time_profile[0].t_end, 5.0);
  EXPECT_TRUE(std::isinf(ok.time_profile[1].t_end));
}

// ---- CLI -------------------------------------------------------------------

TEST(SimulateCli, StrategiesRun) {
  const RunResult r = RunCli(
      Args({"simulate", "--distance", "100", "--pool", "25m", "--strategy", "even", "--json"}));
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const json doc = json::parse(r.out);
  EXPECT_GT(doc["seconds_lost"].get<double>(), 0.0);
  EXPECT_EQ(doc["splits"]["laps"].size(), 4u);
  // The pace per 100 beside the time, the target speeds and the splits.
  EXPECT_DOUBLE_EQ(doc["pace_per_100"].get<double>(), doc["finish_time"].get<double>());
  const json& target = doc["strategy"]["targets"][0];
  EXPECT_DOUBLE_EQ(target["pace_per_100"].get<double>(), 100.0 / target["speed"].get<double>());
  EXPECT_DOUBLE_EQ(doc["splits"]["laps"][1]["pace_per_100"].get<double>(),
                   4.0 * doc["splits"]["laps"][1]["interval"].get<double>());
  const std::string profile = WriteTemp("speed.csv", "distance_m,speed\n0,2.2\n50,2.3\n");
  const RunResult p = RunCli(Args({"simulate", "--distance", "100", "--profile", profile}));
  ASSERT_EQ(p.exit_code, kExitOk) << Describe(p);
  EXPECT_TRUE(Contains(p.out, "seconds lost")) << p.out;
  const RunResult a = RunCli(Args({"simulate", "--distance", "100", "--strategy", "all-out"}));
  ASSERT_EQ(a.exit_code, kExitOk) << Describe(a);
  EXPECT_TRUE(Contains(a.out, "ran out at")) << a.out;
  EXPECT_TRUE(Contains(a.out, "u = 0")) << a.out;
}

TEST(SimulateCli, BadProfilesAndStrategies) {
  const std::string high = WriteTemp("high.csv", "t,u\n0,1\n10,1.5\n");
  ExpectUserError(RunCli(Args({"simulate", "--distance", "100", "--profile", high})),
                  kExitBadProfile, high + ":3", "outside [0, 1]");
  const std::string unsorted = WriteTemp("unsorted.csv", "t,u\n0,1\n20,0.9\n10,0.9\n");
  ExpectUserError(RunCli(Args({"simulate", "--distance", "100", "--profile", unsorted})),
                  kExitBadProfile, unsorted + ":4", "strictly increasing");
  const std::string dup = WriteTemp("dup.csv", "t,u\n0,1\n10,0.9\n10,0.8\n");
  ExpectUserError(RunCli(Args({"simulate", "--distance", "100", "--profile", dup})),
                  kExitBadProfile, dup + ":4", "duplicate");
  ExpectUserError(RunCli(Args({"simulate", "--distance", "100", "--strategy", "sprint"})),
                  kExitBadProfile, "<command line>", "unknown strategy 'sprint'");
  ExpectUserError(RunCli(Args({"simulate", "--distance", "100", "--strategy", "even",
                               "--target-time", "40.00"})),
                  kExitBadProfile, "--strategy even", "cannot be reached");
  const std::string fast = WriteTemp("fast.csv", "distance_m,speed\n0,2.0\n50,2.5\n");
  ExpectUserError(RunCli(Args({"simulate", "--distance", "100", "--profile", fast})),
                  kExitBadProfile, fast, "terminal speed");
  const std::string stop = WriteTemp("stop.csv", "t,u\n0,1\n5,0\n");
  ExpectUserError(RunCli(Args({"simulate", "--distance", "100", "--profile", stop})),
                  kExitBadProfile, stop, "does not finish");
  ExpectUserError(RunCli(Args({"simulate", "--distance", "100", "--strategy", "negative-split"})),
                  kExitUsage, "<command line>", "--percent");
  ExpectUserError(RunCli(Args({"simulate", "--distance", "100", "--strategy", "negative-split",
                               "--percent", "150"})),
                  kExitBadProfile, "--strategy negative-split", "outside [0, 100)");
}

}  // namespace
}  // namespace test_simulate
}  // namespace swimfit
