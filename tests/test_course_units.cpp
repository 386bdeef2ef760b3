// Yards stay yards: a record file in distance_yd is reported in yards (the
// stages, the records table, each record alone, the warnings and the JSON),
// with metres only where the model computes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "swimfit/calibration/aerobic_fit.hpp"
#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/report/aerobic_report.hpp"
#include "swimfit/report/report.hpp"

namespace swimfit {
namespace test_course_units {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The paper's fit with its winning structure only: the units do not depend
// on the candidates, and one is a tenth of the cost.
FitSpec OneCandidateSpec(const std::string& path) {
  FitSpec spec = DefaultSpec(path);
  spec.candidates = {CruiseGlide()};
  return spec;
}

// A short-course-yards swimmer: 50/100/200 yd.
const char* kYards = "distance_yd,time,pool\n50,19.50,SCY\n100,42.50,SCY\n200,1:33.00,SCY\n";

TEST(CourseUnits, ARecordKnowsItsUnit) {
  const RecordSet set = ParseRecords(kYards, "scy.csv");
  ASSERT_EQ(set.records.size(), 3u);
  EXPECT_TRUE(set.records[0].yards);
  EXPECT_DOUBLE_EQ(set.records[0].distance_m, 45.72);
  EXPECT_EQ(CourseDistance(set.records[0]), 50.0);
  EXPECT_EQ(DistanceLabel(set.records[1]), "100 yd");
  const RecordSet metres = ParseRecords("distance_m,time\n50,21.98\n", "m.csv");
  EXPECT_FALSE(metres.records[0].yards);
  EXPECT_EQ(DistanceLabel(metres.records[0]), "50 m");
}

TEST(CourseUnits, ThePaperFitOfAYardFileReadsInYards) {
  const RecordSet set = ParseRecords(kYards, "scy.csv");
  const FitResult fit = Calibrate(OneCandidateSpec("scy.csv"), set);
  const std::string report = FormatReport(fit, CompareWithSpec(fit));
  EXPECT_TRUE(Contains(report, "Stage 1: b from the 50 yd record(s)")) << report;
  EXPECT_FALSE(Contains(report, "45.72")) << report;
  EXPECT_TRUE(Contains(report, "Stage 2: E0 from the 100 yd, 200 yd records")) << report;
  EXPECT_TRUE(Contains(report, "d (yd)")) << report;
  EXPECT_TRUE(Contains(report, "D*(t) (yd)")) << report;
  EXPECT_TRUE(Contains(report, "  100 yd in 42.50: ")) << report;
  // The table's model distance is the metres' conversion.
  const RecordResult& hundred = fit.record_results[1];
  EXPECT_TRUE(Contains(report, fmt::format("{:.4f}", hundred.predicted_distance / 0.9144)))
      << report;
  const nlohmann::json j = nlohmann::json::parse(FormatJson(fit, CompareWithSpec(fit)));
  EXPECT_EQ(j["unit"], "yd");
  EXPECT_EQ(j["records"][1]["distance"], 100.0);
  EXPECT_EQ(j["records"][1]["unit"], "yd");
  EXPECT_DOUBLE_EQ(j["records"][1]["distance_m"].get<double>(), 91.44);
}

TEST(CourseUnits, WarningsNameTheRecordInItsUnit) {
  // 200 yd faster per length than 100 yd.
  const RecordSet set = ParseRecords(
      "distance_yd,time,pool\n50,19.50,SCY\n100,42.50,SCY\n200,1:24.00,SCY\n", "scy.csv");
  const FitResult fit = Calibrate(OneCandidateSpec("scy.csv"), set);
  bool found = false;
  for (const FitWarning& w : fit.warnings) {
    if (w.code != "record-faster-than-shorter") continue;
    found = true;
    EXPECT_EQ(w.record, "200 yd");
    EXPECT_TRUE(Contains(w.message, "200 yd in 1:24.00")) << w.message;
    EXPECT_TRUE(Contains(w.message, "than 100 yd in 42.50")) << w.message;
  }
  EXPECT_TRUE(found);
}

TEST(CourseUnits, TheAerobicFitsTableReadsInYards) {
  const RecordSet set = ParseRecords(kYards, "scy.csv");
  const AerobicFitResult fit = FitAerobic(set, AerobicFitOptions{});
  ASSERT_EQ(fit.records.size(), 3u);
  EXPECT_EQ(fit.records[2].label, "200 yd");
  const std::string report = FormatAerobicReport(fit, "scy.csv");
  EXPECT_TRUE(Contains(report, "    200 yd")) << report;
  const nlohmann::json j = nlohmann::json::parse(FormatAerobicJson(fit, "scy.csv"));
  EXPECT_EQ(j["records"][2]["label"], "200 yd");
}

}  // namespace
}  // namespace test_course_units
}  // namespace swimfit
