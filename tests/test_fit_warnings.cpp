// Records the paper's model cannot fit as they stand: named warnings in the
// report and the JSON, an error for a predicted time more than ten times the
// record (a typing slip), and `fit --strict`, which makes a warning exit 5.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support.hpp"
#include "swimfit/calibration/aerobic_fit.hpp"
#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/calibration/record_checks.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/control/race.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/model/arcs.hpp"
#include "swimfit/report/report.hpp"

namespace swimfit {
namespace test_fit_warnings {
namespace {

using testing_support::Contains;
using testing_support::Describe;
using testing_support::ExpectUserError;
using testing_support::RunCli;
using testing_support::RunResult;

FitResult FitText(const std::string& csv) {
  return Calibrate(DefaultSpec("mem.csv"), ParseRecords(csv, "mem.csv"));
}

const FitWarning* Find(const FitResult& fit, const std::string& code) {
  for (const FitWarning& w : fit.warnings) {
    if (w.code == code) return &w;
  }
  return nullptr;
}

TEST(FitWarnings, TheShippedRecordsRaiseNone) {
  const FitResult fit = FitText("distance_m,time\n50,21.98\n100,48.30\n200,1:45.35\n");
  EXPECT_TRUE(fit.warnings.empty());
  const auto j = nlohmann::json::parse(FormatJson(fit, CompareWithSpec(fit)));
  EXPECT_EQ(j["warnings"], nlohmann::json::array());
  EXPECT_FALSE(Contains(FormatReport(fit, CompareWithSpec(fit)), "Warnings"));
}

// 100 m in 40 s after a 21.98 s 50 m: faster than full thrust from rest
// covers in 40 s, so no store reaches it; and faster per metre than the 50.
TEST(FitWarnings, ARecordFullThrustCannotReachIsNamed) {
  const FitResult fit = FitText("distance_m,time\n50,21.98\n100,40.00\n200,1:45.35\n");
  const FitWarning* w = Find(fit, "record-unreachable");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->record, "100 m");
  EXPECT_EQ(w->line, 3);
  const double reach = FullThrust(fit.model.a, fit.model.b, 0.0, 40.0).D;
  EXPECT_LT(reach, 100.0);
  EXPECT_NEAR(reach, 92.77, 0.005);  // the distance the trial measured
  EXPECT_TRUE(Contains(w->message, "92.77 m")) << w->message;
  const FitWarning* faster = Find(fit, "record-faster-than-shorter");
  ASSERT_NE(faster, nullptr);
  EXPECT_EQ(faster->record, "100 m");
  // In the report and the JSON, with the record and its line.
  const Comparisons c = CompareWithSpec(fit);
  EXPECT_TRUE(Contains(FormatReport(fit, c), "[record-unreachable] no energy store reaches 100 m"));
  const auto j = nlohmann::json::parse(FormatJson(fit, c));
  ASSERT_GE(j["warnings"].size(), 2u);
  EXPECT_EQ(j["warnings"][0]["code"], "record-unreachable");
  EXPECT_EQ(j["warnings"][0]["record"], "100 m");
  EXPECT_EQ(j["warnings"][0]["line"], 3);
}

TEST(FitWarnings, ARecordBeyondTwoHundredMetresIsNamed) {
  const FitResult fit = FitText("distance_m,time\n50,21.98\n100,48.30\n200,1:45.35\n400,3:40.07\n");
  const FitWarning* w = Find(fit, "record-beyond-model");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->record, "400 m");
  EXPECT_TRUE(Contains(w->message, "--model aerobic")) << w->message;
  EXPECT_EQ(Find(fit, "record-unreachable"), nullptr);
}

// A 200 m typed as 5:27.9 (for 1:47.9): the fitted model needs 12.5 hours
// for it, which is an error, not a result. Typed as 1:08.0 it is faster
// than full thrust: a warning, with the record's line.
TEST(FitWarnings, APredictedTimeTenTimesTheRecordIsAnError) {
  try {
    FitText("distance_m,time\n50,21.98\n100,48.30\n200,5:27.90\n");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInfeasible);
    EXPECT_EQ(e.line(), 4);
    EXPECT_TRUE(Contains(e.reason(), "12:27:57.61, more than ten times the record's 5:27.90"))
        << e.what();
  }
  const FitResult fast = FitText("distance_m,time\n50,21.98\n100,48.30\n200,1:08.00\n");
  const FitWarning* w = Find(fast, "record-unreachable");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->record, "200 m");
  EXPECT_EQ(w->line, 4);
}

// Stage 1 takes the sprint swum at full thrust: without a record of 50 m or
// less it is refused, on the shortest record's line, unless a spec names
// the stage-1 distance.
TEST(FitStages, NoSprintRecordIsRefusedUnlessTheSpecNamesIt) {
  const std::string csv = "distance_m,time\n100,48.30\n200,1:45.35\n400,3:45.00\n";
  try {
    FitText(csv);
    ADD_FAILURE() << "a 100 m fitted as the sprint";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRecords);
    EXPECT_EQ(e.line(), 2);
    EXPECT_TRUE(Contains(e.reason(), "stage 1 fits b from a sprint of 50 m or less")) << e.what();
    EXPECT_TRUE(Contains(e.reason(), "[stage1] distances = [100]")) << e.what();
  }
  FitSpec named = DefaultSpec("mem.csv");
  named.stage1_distances = {100.0};
  const FitResult fit = Calibrate(named, ParseRecords(csv, "mem.csv"));
  EXPECT_EQ(fit.stage1.distances, (std::vector<double>{100.0}));
  // 50 yd (45.72 m) is a sprint.
  EXPECT_NO_THROW(FitText("distance_m,time\n45.72,20.00\n91.44,44.00\n182.88,1:36.00\n"));
}

// One stroke per set, and one pool where the model has no turns; a stroke
// other than freestyle is fitted with a warning about a.
TEST(FitRecordSets, MixedStrokesAndPoolsAreRefusedAndOtherStrokesNamed) {
  const std::string header = "distance_m,time,stroke,pool\n";
  try {
    FitText(header +
            "50,21.98,freestyle,LCM\n100,53.00,Backstroke,LCM\n200,1:45.35,freestyle,LCM\n");
    ADD_FAILURE() << "mixed strokes fitted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRecords);
    EXPECT_EQ(e.line(), 3);
    EXPECT_TRUE(Contains(e.reason(), "mixes strokes: 'Backstroke' here and 'freestyle' on line 2"))
        << e.what();
  }
  const std::string pools =
      header + "50,21.98,freestyle,LCM\n100,47.00,freestyle,SCM\n200,1:45.35,freestyle,LCM\n";
  try {
    FitText(pools);
    ADD_FAILURE() << "mixed pools fitted by a model without turns";
  } catch (const Error& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_TRUE(Contains(e.reason(), "mixes pools: 'SCM' here and 'LCM' on line 2")) << e.what();
  }
  AerobicFitOptions turns;
  turns.turn_gain = kDefaultTurnGain;
  const RecordSet mixed = ParseRecords(pools, "mem.csv");
  EXPECT_NO_THROW(FitAerobic(mixed, turns)) << "the turns model swims each pool";
  EXPECT_THROW(FitAerobic(mixed, AerobicFitOptions{}), Error) << "from rest a pool is a pool";
  // Case and an empty field do not make a mix.
  EXPECT_NO_THROW(
      FitText(header + "50,21.98,Freestyle,lcm\n100,48.30,,\n200,1:45.35,freestyle,LCM\n"));

  const FitResult back = FitText(
      header + "50,25.00,backstroke,LCM\n100,53.00,backstroke,LCM\n200,1:55.00,backstroke,LCM\n");
  const FitWarning* w = Find(back, "stroke-not-freestyle");
  ASSERT_NE(w, nullptr);
  EXPECT_TRUE(Contains(w->message, "backstroke")) << w->message;
  EXPECT_TRUE(Contains(w->message, "--drag")) << w->message;
  const AerobicFitResult aerobic = FitAerobic(
      ParseRecords(
          header +
              "50,25.00,backstroke,LCM\n100,53.00,backstroke,LCM\n200,1:55.00,backstroke,LCM\n",
          "mem.csv"),
      AerobicFitOptions{});
  bool named = false;
  for (const auto& x : aerobic.warnings) named = named || x.code == "stroke-not-freestyle";
  EXPECT_TRUE(named);
}

// A 200 m typed as 5:27.9 for 1:47.9 is 59 % slower per metre than the
// 100 m: both models say so, on its line; the turns model fits it otherwise.
TEST(FitWarnings, ARecordFarSlowerThanTheShorterOneIsNamedByBothModels) {
  const std::string csv = "distance_m,time,pool\n50,30.50,SCM\n100,1:07.20,SCM\n200,5:27.90,SCM\n";
  AerobicFitOptions turns;
  turns.turn_gain = kDefaultTurnGain;
  const AerobicFitResult aerobic = FitAerobic(ParseRecords(csv, "mem.csv"), turns);
  const FitWarning* found = nullptr;
  for (const auto& w : aerobic.warnings) {
    if (w.code == "record-much-slower-than-shorter") found = &w;
  }
  ASSERT_NE(found, nullptr);
  EXPECT_EQ(found->line, 4);
  EXPECT_TRUE(Contains(found->message, "59 % slower per metre than 100 m")) << found->message;
  // Real bests drop 3-12 % a step: none of the shipped sets is named.
  for (const char* file : {"wr2025_men_freestyle_lcm.csv", "wr2025_women_freestyle_lcm.csv",
                           "example_club_swimmer_scm.csv", "sydney2000_men_freestyle_lcm.csv"}) {
    const RecordSet set = ReadRecords(std::string(SWIMFIT_SOURCE_DIR) + "/records/" + file);
    EXPECT_TRUE(SpeedOrderWarnings(set).empty()) << file;
  }
}

TEST(FitStrict, AWarningExitsFiveAndWritesNothing) {
  testing_support::TempDir dir;
  const std::string records =
      dir.Write("fast.csv", "distance_m,time\n50,21.98\n100,40.00\n200,1:45.35\n");
  const std::string out = (dir.path() / "out").string();
  const RunResult loose = RunCli({"fit", "--records", records});
  ASSERT_EQ(loose.exit_code, kExitOk) << Describe(loose);
  EXPECT_TRUE(Contains(loose.out, "[record-unreachable]")) << loose.out;
  ExpectUserError(RunCli({"fit", "--records", records, "--strict", "--out", out}), kExitInfeasible,
                  records + ":3", "--strict: [record-unreachable]");
  EXPECT_FALSE(testing_support::fs::exists(out)) << "nothing is written";
  // Without a warning --strict changes nothing.
  const std::string sydney =
      std::string(SWIMFIT_SOURCE_DIR) + "/records/sydney2000_men_freestyle_lcm.csv";
  const RunResult plain = RunCli({"fit", "--records", sydney});
  const RunResult strict = RunCli({"fit", "--records", sydney, "--strict"});
  ASSERT_EQ(strict.exit_code, kExitOk) << Describe(strict);
  EXPECT_EQ(strict.out, plain.out);
  // sigma-not-identified is the model's note, not a fault of the records:
  // --strict lets it pass.
  // Records the model swims exactly, 50 and 100 m: sigma cannot be told
  // from E0 there, and that is all the fit has to say.
  const AerobicParameters swimmer{0.32, 1.8, 100.0, 0.0};
  std::string exact = "distance_m,time\n";
  for (const double d : {50.0, 100.0}) {
    exact += fmt::format("{:g},{:.2f}\n", d, AerobicMinimumTime(swimmer, d));
  }
  const std::string model_made = dir.Write("exact.csv", exact);
  const RunResult held = RunCli({"fit", "--records", model_made, "--model", "aerobic", "--strict"});
  ASSERT_EQ(held.exit_code, kExitOk) << Describe(held);
  EXPECT_TRUE(Contains(held.out, "[sigma-not-identified]")) << held.out;
  // The typing slip is an error with or without --strict.
  const std::string slip =
      dir.Write("slip.csv", "distance_m,time\n50,21.98\n100,48.30\n200,5:27.90\n");
  ExpectUserError(RunCli({"fit", "--records", slip}), kExitInfeasible, slip + ":4",
                  "more than ten times");
}

}  // namespace
}  // namespace test_fit_warnings
}  // namespace swimfit
