// Goal-time split sheets: the pace profiles against their definition (each
// half at an even speed, the back half's BackHalfSpeedRatio times the
// front's), the optimal sheet against the plan it scales, laps that add up
// to the target, and `swimfit splits` from the command line.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "support.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/planning/aerobic_plan.hpp"
#include "swimfit/planning/plan.hpp"
#include "swimfit/planning/simulate.hpp"
#include "swimfit/planning/split_sheet.hpp"

namespace swimfit {
namespace test_split_sheet {
namespace {

using testing_support::Contains;
using testing_support::Describe;
using testing_support::ExpectUserError;
using testing_support::RunCli;
using testing_support::RunResult;

// The laps of a sheet add up to its final time, which is the target.
void ExpectLapsAddUp(const std::vector<GoalSplit>& rows, double target) {
  double sum = 0.0;
  for (const GoalSplit& r : rows) {
    sum += r.lap;
    EXPECT_NEAR(r.time, sum, 1e-9) << "at " << r.distance;
    EXPECT_NEAR(r.lap * 100.0, std::round(r.lap * 100.0), 1e-6) << "to the hundredth";
  }
  EXPECT_NEAR(rows.back().time, std::round(target * 100.0) / 100.0, 1e-9);
}

// Times as results print them: to the hundredth, each lap the difference of
// the printed cumulative times (so 44.2436 then 58.7576 gives 44.24 and a
// lap of 14.52, not the 14.51 of the raw difference); no "-0.000".
TEST(TimesAsPrinted, LapsAreDifferencesOfTheRoundedTimes) {
  EXPECT_DOUBLE_EQ(RoundToHundredth(44.2436), 44.24);
  EXPECT_DOUBLE_EQ(LapToHundredth(58.7576, 44.2436), 14.52);
  EXPECT_NEAR(58.7576 - 44.2436, 14.514, 1e-12);
  double sum = 0.0, previous = 0.0;
  for (const double t : {15.5614, 29.9049, 44.2436, 58.7576}) {
    sum += LapToHundredth(t, previous);
    previous = t;
  }
  EXPECT_NEAR(sum, 58.76, 1e-9);
  EXPECT_EQ(FormatFixed(-0.0001, 3), "0.000");
  EXPECT_EQ(FormatFixed(-0.0006, 3), "-0.001");
  EXPECT_EQ(FormatFixed(7.5692, 3), "7.569");
  EXPECT_EQ(CommonText({"Example swimmer", "Example swimmer"}), "Example swimmer");
  EXPECT_EQ(CommonText({"Gary Hall Jr.", "Pieter van den Hoogenband"}), "");
  EXPECT_EQ(CommonText({}), "");
  EXPECT_EQ(FormatPacePer100(100.0 / 57.36, 1.0, "m"), "57.36 per 100 m");
  EXPECT_EQ(FormatPacePer100(91.44 / 62.5, 0.9144, "yd"), "1:02.50 per 100 yd");
  EXPECT_EQ(SpreadsheetTextCell("=HYPERLINK(\"x\")"), "\"'=HYPERLINK(\"\"x\"\")\"");
  EXPECT_EQ(SpreadsheetTextCell("Zoé Müller"), "Zoé Müller");
  EXPECT_EQ(SpreadsheetTextCell("-1"), "'-1");
}

TEST(SplitSheet, EvenPaceCutsTheTargetIntoEqualLengths) {
  const Pool pool = *ParsePool("25m");
  const SplitSheet s = PaceProfileSplitSheet(200.0, pool, 130.0, SplitStrategy::kEven, 5.0);
  ASSERT_EQ(s.lengths.size(), 8u);
  ASSERT_EQ(s.fifties.size(), 4u);
  EXPECT_EQ(s.percent, 0.0);  // an even sheet has no split difference
  for (const GoalSplit& r : s.lengths) {
    EXPECT_NEAR(r.lap, 16.25, 1e-9);
    EXPECT_NEAR(r.pace_per_100, 65.0, 1e-9);
  }
  for (std::size_t i = 0; i < s.fifties.size(); ++i) {
    EXPECT_NEAR(s.fifties[i].distance, 50.0 * static_cast<double>(i + 1), 1e-12);
    EXPECT_NEAR(s.fifties[i].lap, 32.5, 1e-9);
  }
  ExpectLapsAddUp(s.lengths, 130.0);
  ExpectLapsAddUp(s.fifties, 130.0);
  EXPECT_NEAR(*s.front_half, 65.0, 1e-9);
  EXPECT_NEAR(*s.back_half, 65.0, 1e-9);
}

// Negative and positive: each half even, the back half's speed
// BackHalfSpeedRatio times the front half's, as `simulate` swims them.
TEST(SplitSheet, SplitProfilesHaveTheBackHalfAtTheRatioOfSpeeds) {
  const Pool pool = *ParsePool("50m");
  for (const auto strategy : {SplitStrategy::kNegative, SplitStrategy::kPositive}) {
    const bool negative = strategy == SplitStrategy::kNegative;
    const double target = 4 * 60 + 10.0;
    const SplitSheet s = PaceProfileSplitSheet(400.0, pool, target, strategy, 4.0);
    ASSERT_EQ(s.lengths.size(), 8u);
    const double ratio = BackHalfSpeedRatio(negative, 4.0);
    EXPECT_NEAR(ratio, negative ? 1.04 : 0.96, 1e-15);
    // Speeds over equal distances: the ratio of the halves' times inverted.
    EXPECT_NEAR(*s.front_half / *s.back_half, ratio, 0.01 / *s.back_half * 2.0);
    // Front half: 4 even laps of target·ratio/(1 + ratio)/4.
    const double front_lap = target * ratio / (1.0 + ratio) / 4.0;
    const double back_lap = target / (1.0 + ratio) / 4.0;
    for (int i = 0; i < 8; ++i) {
      EXPECT_NEAR(s.lengths[static_cast<std::size_t>(i)].lap, i < 4 ? front_lap : back_lap, 0.011)
          << "lap " << i;
    }
    EXPECT_EQ(negative, back_lap < front_lap);
    ExpectLapsAddUp(s.lengths, target);
  }
}

// With an odd number of lengths the middle one straddles the half: part of
// it at each speed.
TEST(SplitSheet, AnOddNumberOfLengthsSplitsTheMiddleOne) {
  const Pool pool = *ParsePool("50m");
  const double target = 100.0;
  const SplitSheet s = PaceProfileSplitSheet(150.0, pool, target, SplitStrategy::kNegative, 10.0);
  ASSERT_EQ(s.lengths.size(), 3u);
  EXPECT_FALSE(s.front_half.has_value());   // no wall at 75 m
  const double front = target * 1.1 / 2.1;  // the first 75 m
  const double back = target - front;
  EXPECT_NEAR(s.lengths[0].time, std::round(100.0 * front * 50.0 / 75.0) / 100.0, 1e-9);
  EXPECT_NEAR(s.lengths[1].time, std::round(100.0 * (front + back * 25.0 / 75.0)) / 100.0, 1e-9);
  ExpectLapsAddUp(s.lengths, target);
  // In a 50 m pool every length is a 50.
  ASSERT_EQ(s.fifties.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(s.fifties[i].time, s.lengths[i].time);
}

// Rounding to the hundredth never leaves the laps short of the target, over
// the race distances, pools, strategies, targets across the swimmable mean
// speeds and the whole range of split differences.
TEST(SplitSheet, LapsAddUpOverTheValidRanges) {
  for (const char* pool : {"25m", "50m", "25yd"}) {
    const Pool p = *ParsePool(pool);
    for (const double distance : {50.0, 100.0, 150.0, 200.0, 400.0, 800.0, 1500.0}) {
      for (const auto strategy :
           {SplitStrategy::kEven, SplitStrategy::kNegative, SplitStrategy::kPositive}) {
        for (const double speed : {0.21, 0.77, 1.33, 2.05, 2.99}) {
          const double target = std::round(distance * p.unit_m / speed * 100.0) / 100.0;
          for (const double percent : {0.0, 0.5, 20.0}) {
            const SplitSheet s = PaceProfileSplitSheet(distance, p, target, strategy, percent);
            SCOPED_TRACE(std::string(pool) + " " + std::to_string(distance) + " " +
                         std::to_string(target) + " " + std::to_string(percent));
            ExpectLapsAddUp(s.lengths, target);
            ExpectLapsAddUp(s.fifties, target);
            EXPECT_EQ(s.fifties.back().distance, distance);
          }
        }
      }
    }
  }
}

// The optimal sheet: the plan's laps in the plan's proportions at the target.
TEST(SplitSheet, OptimalSheetScalesThePlan) {
  const AerobicParameters p{0.32, 1.99, 82.0, 1.40};
  const Pool pool = *ParsePool("25m");
  const AerobicRacePlan plan = PlanAerobicRace(p, 400.0, pool, 1.8);
  const double target = 4 * 60 + 20.0;
  const SplitSheet s = OptimalSplitSheet(plan, target);
  ASSERT_EQ(s.lengths.size(), plan.splits.size());
  EXPECT_EQ(*s.model_time, plan.predicted_time);
  EXPECT_TRUE(s.turns);
  EXPECT_FALSE(s.dive);
  const double scale = target / plan.predicted_time;
  for (std::size_t i = 0; i < s.lengths.size(); ++i) {
    EXPECT_NEAR(s.lengths[i].time, plan.splits[i].time * scale, 0.005 + 1e-9) << "length " << i;
  }
  ExpectLapsAddUp(s.lengths, target);
  ASSERT_EQ(s.fifties.size(), 8u);
  EXPECT_EQ(s.fifties[3].time, s.lengths[7].time);
  // From rest, the first length is the slowest: no dive.
  EXPECT_GT(s.lengths[0].lap, s.lengths[1].lap);
}

TEST(SplitSheet, BadArgumentsThrow) {
  const Pool pool = *ParsePool("25m");
  EXPECT_THROW(PaceProfileSplitSheet(110.0, pool, 60.0, SplitStrategy::kEven, 0.0),
               std::invalid_argument);
  EXPECT_THROW(PaceProfileSplitSheet(100.0, pool, 0.0, SplitStrategy::kEven, 0.0),
               std::invalid_argument);
  EXPECT_THROW(PaceProfileSplitSheet(100.0, pool, 60.0, SplitStrategy::kNegative, 25.0),
               std::invalid_argument);
  EXPECT_THROW(PaceProfileSplitSheet(100.0, pool, 60.0, SplitStrategy::kOptimal, 0.0),
               std::invalid_argument);
  // A goal no swimmer swims: 200 m in 10 s, or in two hours.
  EXPECT_THROW(PaceProfileSplitSheet(200.0, pool, 10.0, SplitStrategy::kEven, 0.0),
               std::invalid_argument);
  EXPECT_THROW(PaceProfileSplitSheet(200.0, pool, 7200.0, SplitStrategy::kEven, 0.0),
               std::invalid_argument);
  EXPECT_FALSE(ParseSplitStrategy("negative-split").has_value());
}

TEST(SplitsCli, TextJsonAndCsvAgree) {
  testing_support::TempDir dir;
  const std::string csv = (dir.path() / "sheet.csv").string();
  const RunResult text = RunCli({"splits", "--distance", "200", "--pool", "25m", "--target",
                                 "2:10.00", "--strategy", "negative", "--csv", csv});
  ASSERT_EQ(text.exit_code, kExitOk) << Describe(text);
  EXPECT_TRUE(Contains(text.out, "200 m in a 25 m pool in 2:10.00")) << text.out;
  EXPECT_TRUE(Contains(text.out, "2 % above")) << text.out;  // the default difference
  EXPECT_TRUE(Contains(text.out, "Every 50 m")) << text.out;
  const RunResult json = RunCli({"splits", "--distance", "200", "--pool", "25m", "--target",
                                 "2:10.00", "--strategy", "negative", "--json"});
  ASSERT_EQ(json.exit_code, kExitOk) << Describe(json);
  const auto doc = nlohmann::json::parse(json.out);
  const SplitSheet library =
      PaceProfileSplitSheet(200.0, *ParsePool("25m"), 130.0, SplitStrategy::kNegative, 2.0);
  EXPECT_EQ(doc["strategy"], "negative");
  EXPECT_EQ(doc["percent"].get<double>(), 2.0);
  ASSERT_EQ(doc["lengths"].size(), library.lengths.size());
  for (std::size_t i = 0; i < library.lengths.size(); ++i) {
    EXPECT_EQ(doc["lengths"][i]["time"].get<double>(), library.lengths[i].time);
  }
  EXPECT_EQ(doc["fifties"].size(), 4u);
  EXPECT_TRUE(doc["fit_file"].is_null());
  // The CSV: one header row with units, 8 lengths and 4 fifties.
  const std::string sheet = testing_support::ReadFile(csv);
  EXPECT_EQ(sheet.substr(0, sheet.find('\n')),
            "every,distance_m,cumulative_s,lap_s,pace_per_100m_s,cumulative,lap");
  EXPECT_TRUE(Contains(sheet, "\nlength,25,")) << sheet;
  EXPECT_TRUE(Contains(sheet, "\n50,200,130.00,")) << sheet;
  int rows = 0;
  for (char c : sheet) rows += c == '\n';
  EXPECT_EQ(rows, 1 + 8 + 4);
}

TEST(SplitsCli, OptimalScalesTheFitsRace) {
  testing_support::TempDir dir;
  const std::string women =
      std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_women_freestyle_lcm.csv";
  const RunResult fit = RunCli({"fit", "--records", women, "--model", "aerobic-turns", "--json"});
  ASSERT_EQ(fit.exit_code, kExitOk) << Describe(fit);
  const std::string path = dir.Write("fit.json", fit.out);
  const RunResult r = RunCli({"splits", "--distance", "400", "--target", "4:05.00", "--strategy",
                              "optimal", "--fit", path, "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  const auto predicted =
      nlohmann::json::parse(RunCli({"predict", "--fit", path, "--distance", "400", "--json"}).out);
  EXPECT_EQ(doc["model_time"].get<double>(), predicted["predicted_time"].get<double>());
  EXPECT_TRUE(doc["turns"].get<bool>());
  ASSERT_EQ(doc["lengths"].size(), predicted["splits"].size());
  const double scale = 245.0 / predicted["predicted_time"].get<double>();
  for (std::size_t i = 0; i < doc["lengths"].size(); ++i) {
    EXPECT_NEAR(doc["lengths"][i]["time"].get<double>(),
                predicted["splits"][i]["time"].get<double>() * scale, 0.005 + 1e-9);
  }
  const RunResult text = RunCli({"splits", "--distance", "400", "--target", "4:05.00", "--strategy",
                                 "optimal", "--fit", path});
  EXPECT_TRUE(Contains(text.out, "no dive")) << text.out;
}

TEST(SplitsCli, BadOptionsAreClearErrors) {
  const std::string fit =
      std::string(SWIMFIT_SOURCE_DIR) + "/tests/fuzz/corpus/fit_json/wang2006.json";
  const auto splits = [](std::vector<std::string> extra) {
    std::vector<std::string> args{"splits", "--distance", "100", "--target", "1:00.00"};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunCli(args);
  };
  ExpectUserError(RunCli({"splits", "--target", "1:00"}), kExitUsage, "<command line>",
                  "--distance");
  ExpectUserError(RunCli({"splits", "--distance", "100"}), kExitUsage, "<command line>",
                  "--target");
  ExpectUserError(splits({"--strategy", "fast"}), kExitUsage, "<command line>", "--strategy");
  ExpectUserError(splits({"--strategy", "optimal"}), kExitUsage, "<command line>", "needs --fit");
  ExpectUserError(splits({"--fit", fit}), kExitUsage, "<command line>", "--strategy optimal");
  ExpectUserError(splits({"--percent", "3"}), kExitUsage, "<command line>", "--percent");
  ExpectUserError(splits({"--strategy", "negative", "--percent", "30"}), kExitUsage,
                  "<command line>", "--percent");
  ExpectUserError(splits({"--pool", "33m"}), kExitUsage, "<command line>", "--pool");
  ExpectUserError(RunCli({"splits", "--distance", "110", "--target", "1:00"}), kExitUsage,
                  "<command line>", "whole number of pool lengths");
  ExpectUserError(RunCli({"splits", "--distance", "100", "--target", "1:0x"}), kExitUsage,
                  "<command line>", "--target");
  ExpectUserError(RunCli({"splits", "--distance", "200", "--target", "10"}), kExitUsage,
                  "<command line>", "a mean speed of 20.00 m/s");
  // The CSV never replaces an input.
  ExpectUserError(splits({"--strategy", "optimal", "--fit", fit, "--csv", fit}), kExitOutput, fit,
                  "");
}

}  // namespace
}  // namespace test_split_sheet
}  // namespace swimfit
