// What the paper model's fit says about its own uncertainty: the E0 each
// stage-2 record implies alone (ImpliedEnergies), the residual-scatter
// standard error with its t-interval, spreads at a sensible precision, and
// the Monte Carlo saying what it measures.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/report/report.hpp"
#include "swimfit/uncertainty/monte_carlo.hpp"

namespace swimfit {
namespace test_fit_uncertainty {
namespace {

const std::string kSource = SWIMFIT_SOURCE_DIR;

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

FitResult PaperFit() {
  const FitSpec spec = ReadSpec(kSource + "/fits/wang2006.toml");
  return Calibrate(spec, ReadRecords(spec.records_path));
}

TEST(FormatSpread, TwoSignificantDigitsNeverAnExponent) {
  EXPECT_EQ(FormatSpread(44.3067), "44");
  EXPECT_EQ(FormatSpread(4.43067), "4.4");
  EXPECT_EQ(FormatSpread(0.0443067), "0.044");
  EXPECT_EQ(FormatSpread(562.97), "563");
  EXPECT_EQ(FormatSpread(123456.7), "123457");
  EXPECT_EQ(FormatSpread(0.0), "0");
}

TEST(EditDistance, InsertionsDeletionsSubstitutionsAndSwaps) {
  EXPECT_EQ(EditDistance("fit", "fit"), 0u);
  EXPECT_EQ(EditDistance("fitt", "fit"), 1u);
  EXPECT_EQ(EditDistance("plna", "plan"), 1u);  // two neighbours swapped
  EXPECT_EQ(EditDistance("plna", "plot"), 2u);
  EXPECT_EQ(EditDistance("", "time"), 4u);
  EXPECT_EQ(EditDistance("athelete", "athlete"), 1u);
  EXPECT_EQ(EditDistance("notes", "source"), EditDistance("source", "notes"));
}

// The Sydney records contradict each other: the 100 m alone implies a small
// store, the 200 m alone one above the whole feasible interval.
TEST(ImpliedEnergy, EachPaperRecordAloneAndItsTimingSensitivity) {
  const FitResult r = PaperFit();
  ASSERT_EQ(r.implied.size(), 2u);
  const ModelParameters fitted = r.model;
  for (const ImpliedEnergy& e : r.implied) {
    ASSERT_TRUE(e.E0.has_value()) << e.record.distance_m;
    EXPECT_EQ(e.outside, 0);
    // It is a root: the winner swims the record exactly in its time there.
    const ModelParameters alone{fitted.a, fitted.b, *e.E0};
    EXPECT_NEAR(SolveCandidate(CruiseGlide(), alone, e.record.time_s).distance, e.record.distance_m,
                1e-7);
    // The sensitivity against a finite difference: the record 0.01 s slower
    // is swum exactly with E0 + 0.01 * dE0/dt.
    const double h = 0.01;
    const ModelParameters shifted{fitted.a, fitted.b, *e.E0 + h * e.per_second};
    EXPECT_NEAR(SolveCandidate(CruiseGlide(), shifted, e.record.time_s + h).distance,
                e.record.distance_m, 1e-5);
    EXPECT_LT(e.per_second, 0.0);
  }
  EXPECT_NEAR(*r.implied[0].E0, 141.2, 0.05);
  EXPECT_NEAR(*r.implied[1].E0, 233.6, 0.05);
  EXPECT_GT(*r.implied[1].E0, r.E0_interval.second);  // the 200 m alone is above it
}

TEST(ImpliedEnergy, ARecordNoStoreReachesIsOutsideAbove) {
  FitSpec spec = DefaultSpec("mem.csv");
  spec.candidates = {CruiseGlide()};
  // Full thrust with the b of 21.98 s covers only 92.77 m in 40 s.
  const FitResult r = Calibrate(
      spec, ParseRecords("distance_m,time\n50,21.98\n100,40.00\n200,1:45.35\n", "mem.csv"));
  ASSERT_EQ(r.implied.size(), 2u);
  EXPECT_FALSE(r.implied[0].E0.has_value());
  EXPECT_EQ(r.implied[0].outside, 1);
  EXPECT_TRUE(r.implied[1].E0.has_value());
  EXPECT_TRUE(Contains(FormatReport(r, CompareWithSpec(r)), "100 m in 40.00: no E0 reaches it"));
}

TEST(FitUncertaintyReport, TheSpreadSaysWhatItMeasuresWithItsTInterval) {
  const FitResult r = PaperFit();
  const std::string report = FormatReport(r, CompareWithSpec(r));
  ASSERT_TRUE(r.winner().E0.standard_error.has_value());
  EXPECT_EQ(r.winner().E0.degrees_of_freedom, 1);
  // t(0.975, 1) = 12.7062: 12.7062 * 44.3067 = 562.97.
  EXPECT_TRUE(Contains(report,
                       "E0* = 176.3212 J/kg [standard error 44 J/kg from the residual "
                       "scatter (the records' misfit, not timing noise); 95 % interval "
                       "±563 J/kg (Student's t = 12.71, 1 degree of freedom), wider than "
                       "the whole feasible interval]"))
      << report;
  EXPECT_FALSE(Contains(report, "44.3067")) << "a spread printed to 4 decimals";
  EXPECT_TRUE(Contains(report, "100 m in 48.30: E0 = 141.2")) << report;
  EXPECT_TRUE(Contains(report, "above the feasible interval")) << report;
  EXPECT_TRUE(Contains(report, "the spread is the model's misfit")) << report;
  EXPECT_TRUE(Contains(report, "at E0* the model swims it 7.618 % too far")) << report;
  EXPECT_TRUE(Contains(report, "at E0* the model swims it 8.938 % short")) << report;
  const std::string json = FormatJson(r, CompareWithSpec(r));
  EXPECT_TRUE(Contains(json, "\"implied_E0\"")) << json.substr(0, 400);
  EXPECT_TRUE(Contains(json, "\"half_width_95\"")) << json.substr(0, 400);
}

TEST(FitUncertaintyReport, TheMonteCarloSaysWhatItMeasuresAndShowsProgress) {
  const FitSpec spec = ReadSpec(kSource + "/fits/wang2006.toml");
  FitSpec lean = spec;
  lean.candidates = {CruiseGlide()};
  MonteCarloOptions options;
  options.samples = 8;
  options.threads = 2;
  std::vector<std::size_t> reported;
  options.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 8u);
    reported.push_back(done);
  };
  const MonteCarloResult mc = RunMonteCarlo(lean, ReadRecords(spec.records_path), options);
  // Progress after every refit, counting up, whatever thread finished it.
  const std::vector<std::size_t> counted{1, 2, 3, 4, 5, 6, 7, 8};
  EXPECT_EQ(reported, counted);
  const std::string out = FormatMonteCarloReport(mc);
  EXPECT_TRUE(Contains(out, "what it measures: how far the records' timing alone moves the fit"))
      << out;
  EXPECT_TRUE(Contains(out, "the model's misfit\n  is not in it")) << out;
}

}  // namespace
}  // namespace test_fit_uncertainty
}  // namespace swimfit
