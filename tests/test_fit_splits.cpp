// `swimfit fit` shows a record's real splits beside the model's:
// the report and the JSON carry the comparison for every record
// that has a splits column, computed at the fitted parameters.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/planning/compare_splits.hpp"
#include "swimfit/planning/plan_format.hpp"
#include "swimfit/report/report.hpp"

namespace swimfit {
namespace test_fit_splits {
namespace {

// 50 m from Sydney 2000; Cielo's 100 m and Biedermann's 200 m (Rome 2009)
// with their splits, as the BRIEF gives them: a made-up set for the test,
// real races each.
constexpr char kRecords[] =
    "distance_m,time,pool,splits\n"
    "50,21.98,LCM,\n"
    "100,46.91,LCM,22.17;46.91\n"
    "200,1:42.00,LCM,24.23;50.12;1:16.30;1:42.00\n";

TEST(FitSplits, ReportAndJsonCompareRealSplits) {
  const RecordSet records = ParseRecords(kRecords, "mem.csv");
  // The paper's winner only: the comparison is of splits, not of the search.
  FitSpec spec = DefaultSpec("mem.csv");
  spec.candidates = {CruiseGlide()};
  const FitResult fit = Calibrate(spec, records);
  const Comparisons c = CompareWithSpec(fit);
  const std::string report = FormatReport(fit, c);
  const nlohmann::json j = nlohmann::json::parse(FormatJson(fit, c));

  // The JSON's comparison for the 200 m has four splits whose model times are
  // the fitted model's minimum-time splits.
  const auto& rec200 = j.at("records").at(2);
  ASSERT_TRUE(rec200.contains("splits_comparison")) << rec200.dump(2);
  PlanOptions no_trajectory;
  no_trajectory.resolution = 0.0;
  const RaceSplitComparison direct =
      CompareSplits(fit.model, records.records[2], "mem.csv", std::nullopt, no_trajectory);
  ASSERT_EQ(direct.rows.size(), 4u);
  EXPECT_EQ(rec200["splits_comparison"].dump(), SplitComparisonJson(direct, "mem.csv").dump());
  // The last split is the final time, and the model's final split is T*(200).
  EXPECT_DOUBLE_EQ(direct.rows.back().real_time, 102.0);
  EXPECT_NEAR(direct.rows.back().model_time, fit.record_results[2].predicted_time, 1e-6);
  // The 50 m record has no splits: no comparison.
  EXPECT_FALSE(j.at("records").at(0).contains("splits_comparison"));
  // The report prints a comparison table for the two records with splits.
  EXPECT_NE(report.find("24.23"), std::string::npos) << report;
  EXPECT_NE(report.find("22.17"), std::string::npos) << report;
}

}  // namespace
}  // namespace test_fit_splits
}  // namespace swimfit
