// swimfit plan: the minimum-time plan, its inverse problems, splits, pools,
// real-split comparison and the CLI end to end.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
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
#include "swimfit/core/text.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/planning/compare_splits.hpp"
#include "swimfit/planning/plan.hpp"

namespace swimfit {
namespace test_plan {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace testing_support;

const std::string kSource = SWIMFIT_SOURCE_DIR;

// The paper's model (b from 21.98 s over 50 m, this code's E0), a women's
// set and a made-up third with a higher drag.
const ModelParameters kPaper{0.32, 1.8024826393679263, 176.3212468134553};
const ModelParameters kWomen{0.32, 1.5055538897644605, 148.35606130091284};
const ModelParameters kThird{0.45, 2.6, 120.0};

Pool P(const char* name) { return *ParsePool(name); }

// ---------------------------------------------------------------------------

// D*(T*(D)) = D and T*(D*(T)) = T: the two faces of eq. 12 invert each other
// over 25 m to 1500 m (the {1} regime below Dmax, the {1,0} window just above
// Tc, and {1,uc,0}) for three parameter sets.
TEST(PlanInverse, DistanceOfMinimumTime) {
  for (const auto& p : {kPaper, kWomen, kThird}) {
    for (double D : {25.0, 50.0, 75.0, 97.0, 100.0, 150.0, 200.0, 400.0, 800.0, 1500.0}) {
      const double T = MinimumRaceTime(p, D);
      ASSERT_TRUE(std::isfinite(T)) << D;
      EXPECT_NEAR(MaximumDistance(p, T), D, 1e-9 * D) << "D = " << D << ", b = " << p.b;
    }
  }
}

TEST(PlanInverse, TimeOfMaximumDistance) {
  for (const auto& p : {kPaper, kWomen, kThird}) {
    const double Tc = CriticalTime(p);
    for (double T :
         {10.0, 21.98, Tc * 0.999, Tc * 1.001, Tc + 0.3, 48.30, 105.35, 300.0, 1000.0, 2500.0}) {
      const double D = MaximumDistance(p, T);
      EXPECT_NEAR(MinimumRaceTime(p, D), T, 1e-9 * T) << "T = " << T << ", b = " << p.b;
    }
  }
}

// Splits: increasing, intervals sum to the time, each equals TimeAtDistance,
// the 50 m splits are every other 25 m split, and the last is T*(D).
TEST(PlanSplits, ConsistentWithTimeAtDistance) {
  const RacePlan plan = MinimumTimePlan(kPaper, 200.0, P("25m"));
  ASSERT_EQ(plan.lap_splits.size(), 8u);
  ASSERT_EQ(plan.fifty_splits.size(), 4u);
  double sum = 0.0, previous = 0.0;
  for (std::size_t i = 0; i < plan.lap_splits.size(); ++i) {
    const Split& s = plan.lap_splits[i];
    EXPECT_DOUBLE_EQ(s.distance_m, 25.0 * static_cast<double>(i + 1));
    EXPECT_GT(s.time, previous);
    previous = s.time;
    sum += s.interval;
    if (i + 1 < plan.lap_splits.size()) {
      EXPECT_DOUBLE_EQ(s.time,
                       TimeAtDistance(plan.solution.arcs, kPaper.a, kPaper.b, s.distance_m));
    }
    if (i % 2 == 1) {
      EXPECT_DOUBLE_EQ(plan.fifty_splits[i / 2].time, s.time);
    }
  }
  EXPECT_NEAR(sum, plan.time, 1e-12 * plan.time);
  EXPECT_NEAR(plan.lap_splits.back().time, plan.time, 1e-12 * plan.time);
  double sum50 = 0.0;
  for (const auto& s : plan.fifty_splits) sum50 += s.interval;
  EXPECT_NEAR(sum50, plan.time, 1e-12 * plan.time);
}

TEST(PlanSplits, PoolLengths) {
  EXPECT_EQ(P("SCY").name, "25yd");
  EXPECT_EQ(P("lcm").name, "50m");
  EXPECT_DOUBLE_EQ(P("25yd").length_m, 22.86);
  EXPECT_FALSE(ParsePool("33m").has_value());
  // 100 yd in a 25-yard pool: four lengths of 22.86 m, splits named in yards.
  const RacePlan yards = MinimumTimePlan(kPaper, 100 * kMetresPerYard, P("25yd"));
  ASSERT_EQ(yards.lap_splits.size(), 4u);
  ASSERT_EQ(yards.fifty_splits.size(), 2u);
  EXPECT_NEAR(yards.lap_splits[2].distance_in_unit, 75.0, 1e-12);
  EXPECT_NEAR(yards.fifty_splits[0].distance_m, 45.72, 1e-12);
  EXPECT_NEAR(yards.time, MinimumRaceTime(kPaper, 91.44), 1e-12);
  // The pool does not change the plan (no turns in the model), only the splits.
  const RacePlan lc = MinimumTimePlan(kPaper, 100.0, P("50m"));
  const RacePlan sc = MinimumTimePlan(kPaper, 100.0, P("25m"));
  EXPECT_EQ(lc.lap_splits.size(), 2u);
  EXPECT_EQ(sc.lap_splits.size(), 4u);
  EXPECT_DOUBLE_EQ(lc.time, sc.time);
  EXPECT_DOUBLE_EQ(lc.lap_splits[0].time, sc.lap_splits[1].time);
  // A race that is not a whole number of lengths is a usage error.
  try {
    MinimumTimePlan(kPaper, 60.0, P("25m"));
    ADD_FAILURE() << "no error for 60 m in a 25 m pool";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), kExitUsage);
  }
}

// What the plan says against Pontryagin's facts (control/optimal.hpp): the
// closing glide lasts 1/(2 a Vc), covers ln(3/2)/a and ends at 2 Vc/3;
// energy runs out at t2; full thrust ends at Vc.
TEST(PlanFields, CruiseGlidePlan) {
  const RacePlan plan = MinimumTimePlan(kPaper, 100.0, P("50m"));
  EXPECT_EQ(plan.structure.ToString(), "1,uc,0");
  ASSERT_TRUE(plan.has_cruise && plan.has_glide && plan.energy_runs_out);
  const double Vc = plan.cruise_speed;
  EXPECT_NEAR(plan.full_thrust_end_speed, Vc, 1e-12);
  EXPECT_NEAR(plan.cruise_force, kPaper.a * Vc * Vc / kPaper.b, 1e-12);
  EXPECT_NEAR(plan.glide_duration, 1.0 / (2.0 * kPaper.a * Vc), 1e-9);
  EXPECT_NEAR(plan.distance_m - plan.glide_start_distance, std::log(1.5) / kPaper.a, 1e-9);
  EXPECT_NEAR(plan.finish_speed, 2.0 * Vc / 3.0, 1e-9);
  EXPECT_NEAR(plan.exhaustion_time, plan.glide_start_time, 1e-12);
  EXPECT_NEAR(plan.cruise_end_time, plan.exhaustion_time, 1e-12);
  EXPECT_NEAR(plan.energy_left, 0.0, 1e-9);
}

TEST(PlanFields, SprintBelowDmaxIsFullThrust) {
  const RacePlan plan = MinimumTimePlan(kPaper, 50.0, P("50m"));
  EXPECT_EQ(plan.structure.ToString(), "1");
  EXPECT_FALSE(plan.energy_runs_out);
  EXPECT_FALSE(plan.has_cruise);
  EXPECT_NEAR(plan.energy_left, kPaper.E0 - kPaper.b * 50.0, 1e-9);  // b J/kg per metre
  EXPECT_NEAR(plan.time, 21.98, 1e-9);                               // b was fitted to exactly this
}

TEST(PlanTrajectory, SamplesAtResolution) {
  PlanOptions options;
  options.resolution = 0.5;
  const RacePlan plan = MinimumTimePlan(kPaper, 100.0, P("25m"), options);
  ASSERT_GT(plan.trajectory.size(), 10u);
  EXPECT_DOUBLE_EQ(plan.trajectory[3].t, 1.5);
  EXPECT_DOUBLE_EQ(plan.trajectory.back().t, plan.time);
  EXPECT_NEAR(plan.trajectory.back().D, 100.0, 1e-9);
  EXPECT_NEAR(plan.trajectory.back().E, 0.0, 1e-9);
  EXPECT_EQ(plan.trajectory.front().u, 1.0);
  EXPECT_EQ(plan.trajectory.back().u, 0.0);
  // Within the first arc the sample is the closed form of eq. 28.
  const TrajectorySample& s = plan.trajectory[2];
  EXPECT_NEAR(s.V, kPaper.Ve() * std::tanh(kPaper.r() * s.t / 2.0), 1e-12);
  for (std::size_t i = 1; i < plan.trajectory.size(); ++i) {
    EXPECT_GT(plan.trajectory[i].D, plan.trajectory[i - 1].D);
    EXPECT_LE(plan.trajectory[i].E, plan.trajectory[i - 1].E + 1e-12);
  }
}

TEST(PlanCompareSplits, Biedermann) {
  const std::string file = kSource + "/records/biedermann2009_men_200free_lcm.csv";
  const RecordSet records = ReadRecords(file);
  ASSERT_EQ(records.records.size(), 1u);
  const RaceSplitComparison c = CompareSplits(kPaper, records.records[0], file, std::nullopt);
  EXPECT_EQ(c.pool.name, "50m");
  EXPECT_DOUBLE_EQ(c.split_every_m, 50.0);
  ASSERT_EQ(c.rows.size(), 4u);
  EXPECT_DOUBLE_EQ(c.rows[0].real_time, 24.23);
  EXPECT_DOUBLE_EQ(c.rows[1].real_interval, 50.12 - 24.23);
  EXPECT_NEAR(c.final_error, c.plan.time - 102.0, 1e-12);
  EXPECT_NEAR(c.rows.back().shape_error, 0.0, 1e-9);  // scaled to the real final time
  // No dive in the model: its first 50 m, scaled, is slower than the real one.
  EXPECT_GT(c.rows[0].shape_error, 0.5);
}

// ---- CLI -------------------------------------------------------------------

std::string FitJson() {
  return WriteTemp("fit.json",
                   json{{"model", {{"a", kPaper.a}, {"b", kPaper.b}, {"E0", kPaper.E0}}}}.dump());
}

TEST(PlanCli, TableJsonAndCsv) {
  const std::string fit = FitJson();
  const RunResult table = RunCli({"plan", "--fit", fit, "--distance", "100", "--pool", "25m"});
  ASSERT_EQ(table.exit_code, kExitOk) << Describe(table);
  EXPECT_TRUE(Contains(table.out, "predicted time")) << table.out;
  EXPECT_TRUE(Contains(table.out, "{1,uc,0}")) << table.out;
  const RunResult j = RunCli({"plan", "--fit", fit, "--distance", "100", "--json"});
  ASSERT_EQ(j.exit_code, kExitOk) << Describe(j);
  const json doc = json::parse(j.out);
  EXPECT_NEAR(doc["time"].get<double>(), MinimumRaceTime(kPaper, 100.0), 1e-12);
  EXPECT_EQ(doc["splits"]["laps"].size(), 2u);
  const std::string csv = TempPath("traj.csv").string();
  const RunResult c =
      RunCli({"plan", "--a", "0.32", "--b", std::to_string(kPaper.b), "--E0",
              std::to_string(kPaper.E0), "--distance", "100", "--csv", csv, "--resolution", "1"});
  ASSERT_EQ(c.exit_code, kExitOk) << Describe(c);
  const std::string text = ReadFile(csv);
  EXPECT_EQ(text.rfind("t_s,distance_m,speed_mps,u,energy_jpkg\n", 0), 0u) << text;
  EXPECT_GT(std::count(text.begin(), text.end(), '\n'), 40);
  fs::remove(csv);
}

// The pace per 100 beside every speed: of the race, of the cruise, and of
// each split (its interval over its length), in the text and the JSON.
TEST(PlanCli, PacePerHundredBesideTheSpeeds) {
  const std::string fit = FitJson();
  const RunResult j =
      RunCli({"plan", "--fit", fit, "--distance", "100", "--pool", "25m", "--json"});
  ASSERT_EQ(j.exit_code, kExitOk) << Describe(j);
  const json doc = json::parse(j.out);
  EXPECT_DOUBLE_EQ(doc["pace_per_100"].get<double>(), doc["time"].get<double>());
  EXPECT_DOUBLE_EQ(doc["cruise"]["pace_per_100"].get<double>(),
                   100.0 / doc["cruise"]["speed"].get<double>());
  const json& laps = doc["splits"]["laps"];
  ASSERT_EQ(laps.size(), 4u);
  for (const auto& lap : laps) {
    EXPECT_DOUBLE_EQ(lap["pace_per_100"].get<double>(), 4.0 * lap["interval"].get<double>());
  }
  const json& fifties = doc["splits"]["fifties"];
  ASSERT_EQ(fifties.size(), 2u);
  EXPECT_DOUBLE_EQ(fifties[1]["pace_per_100"].get<double>(),
                   2.0 * fifties[1]["interval"].get<double>());
  // In yards, per 100 yd.
  const RunResult y =
      RunCli({"plan", "--fit", fit, "--distance", "100", "--pool", "25yd", "--json"});
  ASSERT_EQ(y.exit_code, kExitOk) << Describe(y);
  const json yd = json::parse(y.out);
  EXPECT_DOUBLE_EQ(yd["pace_per_100"].get<double>(), yd["time"].get<double>());
  const RunResult text = RunCli({"plan", "--fit", fit, "--distance", "100", "--pool", "25m"});
  EXPECT_TRUE(Contains(text.out, "per 100 m), structure")) << text.out;
  EXPECT_TRUE(Contains(text.out, "lap   per 100")) << text.out;
}

// The split table for a spreadsheet: one header row with units, a row per
// length then per 50, each the JSON's split rounded to the hundredth, each
// lap the difference of the rounded cumulative times (so that the laps add
// up to the final time, as in results), the speed to the mm/s, the times also
// as m:ss.hh. In yards, per 100 yd.
// The real splits against the model's likewise, the athlete's name as text.
TEST(PlanCli, SplitTablesForSpreadsheets) {
  const std::string fit = FitJson();
  for (const std::string pool : {"25m", "25yd"}) {
    const std::string csv = TempPath("splits_" + pool + ".csv").string();
    const RunResult r = RunCli(
        {"plan", "--fit", fit, "--distance", "200", "--pool", pool, "--json", "--splits-csv", csv});
    ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
    const json doc = json::parse(r.out);
    const std::string unit = pool == "25m" ? "m" : "yd";
    std::istringstream in(ReadFile(csv));
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "every,distance_" + unit + ",cumulative_s,lap_s,pace_per_100" + unit +
                        "_s,speed_mps,cumulative,lap");
    std::vector<json> want;
    for (const auto& lap : doc["splits"]["laps"]) want.push_back(lap);
    for (const auto& fifty : doc["splits"]["fifties"]) want.push_back(fifty);
    std::size_t row = 0;
    double previous_time = 0.0, previous_distance = 0.0, lap_sum = 0.0;
    for (; std::getline(in, line); ++row) {
      ASSERT_LT(row, want.size()) << line;
      if (row == doc["splits"]["laps"].size()) previous_time = previous_distance = 0.0;
      const json& w = want[row];
      const double t = std::round(100.0 * w["time"].get<double>()) / 100.0;
      const double lap = std::round(100.0 * (t - previous_time)) / 100.0;
      const double d = w["distance"].get<double>();
      EXPECT_NEAR(lap, w["interval"].get<double>(), 0.0100001) << line;
      EXPECT_EQ(line, fmt::format("{},{:g},{:.2f},{:.2f},{:.2f},{:.3f},{},{}",
                                  row < doc["splits"]["laps"].size() ? "length" : "50", d, t, lap,
                                  100.0 * lap / (d - previous_distance), w["speed"].get<double>(),
                                  t < 60.0 ? fmt::format("0:{:05.2f}", t) : FormatRaceTime(t),
                                  FormatRaceTime(lap)));
      if (row < doc["splits"]["laps"].size()) lap_sum += lap;
      previous_time = t;
      previous_distance = d;
    }
    EXPECT_EQ(row, 12u);  // 8 lengths and 4 fifties
    EXPECT_NEAR(lap_sum, std::round(100.0 * doc["time"].get<double>()) / 100.0, 1e-9);
  }
  // Real against model.
  const std::string records = WriteTemp("hostile_splits.csv",
                                        "distance_m,time,athlete,pool,date,splits\n"
                                        "100,47.00,\"=HYPERLINK(\"\"x\"\"),y\",LCM,28.07.2009,"
                                        "22.50;47.00\n");
  const std::string csv = TempPath("compare.csv").string();
  const RunResult c =
      RunCli({"plan", "--fit", fit, "--compare-splits", records, "--json", "--splits-csv", csv});
  ASSERT_EQ(c.exit_code, kExitOk) << Describe(c);
  const json doc = json::parse(c.out);
  const json& rows = doc["comparisons"][0]["rows"];
  const std::string text = ReadFile(csv);
  EXPECT_EQ(
      text.rfind(
          "athlete,date,race_m,pool,line,distance_m,real_s,model_s,model_minus_real_s,real_lap_s,"
          "model_lap_s,scaled_model_s,shape_error_s\n",
          0),
      0u)
      << text;
  // The name starts with '=': kept as text, quoted for its comma and quotes.
  EXPECT_TRUE(Contains(text, "\n\"'=HYPERLINK(\"\"x\"\"),y\",2009-07-28,100,50m,2,50,22.50,"))
      << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1 + static_cast<long>(rows.size()));
  EXPECT_TRUE(
      Contains(text, fmt::format(",100,47.00,{:.2f},", rows[1]["model_time"].get<double>())))
      << text << "\n"
      << rows.dump();
  // --splits-csv wants a finish.
  ExpectUserError(RunCli({"simulate", "--fit", fit, "--distance", "100", "--strategy", "even",
                          "--time", "40", "--splits-csv", csv}),
                  kExitUsage, "<command line>", "--splits-csv needs a race to the finish");
}

TEST(PlanCli, FromSpecAndCompareSplits) {
  const RunResult r = RunCli({"plan", "--spec", "fits/wang2006.toml", "--compare-splits",
                              "records/cielo2009_men_100free_lcm.csv"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "Cesar Cielo")) << r.out;
  EXPECT_TRUE(Contains(r.out, "22.17")) << r.out;
  EXPECT_TRUE(Contains(r.out, "no dive start")) << r.out;
}

TEST(PlanCli, Errors) {
  const std::string fit = FitJson();
  ExpectUserError(RunCli({"plan", "--fit", fit, "--distance", "100", "--pool", "33m"}), kExitUsage,
                  "<command line>", "--pool must be");
  ExpectUserError(RunCli({"plan", "--fit", fit, "--distance", "110", "--pool", "25m"}), kExitUsage,
                  "<command line>", "whole number of lengths");
  ExpectUserError(RunCli({"plan", "--distance", "100"}), kExitUsage, "<command line>",
                  "give the model");
  const std::string bad = WriteTemp("bad.json", "{\n  \"model\": {\n    \"a\": 0.32,\n  oops\n}");
  ExpectUserError(RunCli({"plan", "--fit", bad, "--distance", "100"}), kExitBadSpec, bad + ":4",
                  "not JSON");
  const std::string nob = WriteTemp("nob.json", R"({"model": {"a": 0.32, "E0": 1}})");
  ExpectUserError(RunCli({"plan", "--fit", nob, "--distance", "100"}), kExitBadSpec, nob,
                  "model.b");
  // --compare-splits on a file without splits.
  ExpectUserError(RunCli({"plan", "--fit", fit, "--compare-splits",
                          "records/sydney2000_men_freestyle_lcm.csv"}),
                  kExitBadRecords, "records/sydney2000_men_freestyle_lcm.csv",
                  "no record has splits");
  // Never overwrite an input.
  ExpectUserError(RunCli({"plan", "--fit", fit, "--distance", "100", "--csv", fit}), kExitOutput,
                  fit, "refusing to overwrite");
}

}  // namespace
}  // namespace test_plan
}  // namespace swimfit
