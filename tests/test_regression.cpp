// CI regression of fitted values: every fits/*.toml is fitted and compared
// with its [expected] values (what `swimfit check` does), and the paper's
// published values are reproduced at their printed precision except for a
// named list of documented exceptions.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/report/report.hpp"

namespace swimfit {
namespace test_regression {
namespace {

namespace fs = std::filesystem;

const std::string kSource = SWIMFIT_SOURCE_DIR;

std::vector<std::string> FitSpecs() {
  std::vector<std::string> specs;
  for (const auto& e : fs::directory_iterator(fs::path(kSource) / "fits")) {
    if (e.is_regular_file() && e.path().extension() == ".toml") specs.push_back(e.path().string());
  }
  std::sort(specs.begin(), specs.end());
  return specs;
}

Comparisons FitAndCompare(const std::string& spec_path) {
  const FitSpec spec = ReadSpec(spec_path);
  return CompareWithSpec(Calibrate(spec, ReadRecords(spec.records_path)));
}

TEST(Regression, EveryFitSpecKeepsItsExpectedValues) {
  const std::vector<std::string> specs = FitSpecs();
  ASSERT_FALSE(specs.empty()) << "no fits/*.toml";
  bool has_wang = false;
  for (const std::string& path : specs) {
    const std::string name = fs::path(path).stem().string();
    has_wang = has_wang || name == "wang2006";
    SCOPED_TRACE(path);
    Comparisons c;
    try {
      c = FitAndCompare(path);
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ": " << e.what();
      continue;
    }
    EXPECT_FALSE(c.regression.empty()) << path << " has no [expected] values";
    EXPECT_FALSE(c.expected_structure_failure.has_value())
        << path << ": " << c.expected_structure_failure.value_or("");
    for (const RegressionRow& row : c.regression) {
      const std::string digits = fmt::format("{:.1f}", row.correct_digits);
      std::cout << fmt::format("[regression] {:<16} {:<28} {:>5} digits  {}\n", name, row.name,
                               digits, row.pass ? "ok" : "FAIL");
      ::testing::Test::RecordProperty(name + "." + row.name + ".correct_digits", digits);
      EXPECT_TRUE(row.pass) << fmt::format(
          "{}: {} expected {:.12g} actual {:.12g} tolerance {:.3g} (off by {:.3g}, {:.1f} correct "
          "digits){}{}",
          path, row.name, row.expected, row.actual, row.tolerance, row.actual - row.expected,
          row.correct_digits, row.reason.empty() ? "" : ": ", row.reason);
    }
  }
  EXPECT_TRUE(has_wang) << "fits/wang2006.toml is the paper's own fit";
}

// The published values of Wang & Wang (2006) this code does not reproduce at
// the printed precision, each explained by a note in fits/wang2006.toml.
const std::set<std::string> kDocumentedExceptions = {
    "b",                      // the paper's b from Ve rounded to 2.37, then truncated
    "E0_lo",                  // b*50 m with that rounded b
    "E0_hi",                  // ditto, b*D_full(48.30)
    "ref.rel@105.35",         // -8.88 % is inconsistent with the printed 182.01 m
    "ref.critical_time",      // Tc with the rounded b
    "ref.critical_distance",  // E0/b with the printed b = 1.79
    "ref.plan@48.30.t1",      // t1 with the rounded b
};

class RegressionWang2006 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    comparisons_ = new Comparisons(FitAndCompare(kSource + "/fits/wang2006.toml"));
  }
  static void TearDownTestSuite() {
    delete comparisons_;
    comparisons_ = nullptr;
  }
  static const PublishedRow* Row(const std::string& name) {
    for (const auto& row : comparisons_->published) {
      if (row.name == name) return &row;
    }
    return nullptr;
  }
  static Comparisons* comparisons_;
};

Comparisons* RegressionWang2006::comparisons_ = nullptr;

TEST_F(RegressionWang2006, PublishedValuesMatchExceptTheDocumentedOnes) {
  ASSERT_FALSE(comparisons_->published.empty());
  for (const PublishedRow& row : comparisons_->published) {
    EXPECT_TRUE(row.known) << row.name << " is not a quantity the fit produces";
    const std::string what = fmt::format("{}: printed {:.{}f}, computed {:.{}f}", row.name,
                                         row.printed, row.decimals, row.computed, row.decimals + 2);
    if (kDocumentedExceptions.count(row.name)) {
      EXPECT_FALSE(row.matches) << what << " now matches: drop it from the exceptions";
      EXPECT_FALSE(row.note.empty()) << what << " differs without a note in the spec";
    } else {
      EXPECT_TRUE(row.matches) << what;
    }
  }
  for (const std::string& name : kDocumentedExceptions) {
    EXPECT_NE(Row(name), nullptr) << name << " is no longer in [published]";
  }
}

TEST_F(RegressionWang2006, RoundedBReplaysReproduceThePapersNumbers) {
  // The paper computed b = a*Ve^2 with Ve rounded to 2.37: 1.7974 N/kg.
  for (const char* name : {"E0_hi", "ref.critical_time", "ref.plan@48.30.t1"}) {
    const PublishedRow* row = Row(name);
    ASSERT_NE(row, nullptr) << name;
    EXPECT_FALSE(row->replay.empty()) << name << " is not reproduced by any replay";
    EXPECT_NE(row->replay.find("1.7974"), std::string::npos) << name << ": " << row->replay;
  }
  // Dmax = E0/b with the printed b = 1.79.
  const PublishedRow* dmax = Row("ref.critical_distance");
  ASSERT_NE(dmax, nullptr);
  EXPECT_NE(dmax->replay.find("printed b = 1.79"), std::string::npos) << dmax->replay;
}

// What the README and the spec's notes say about the rounded b, computed:
// the replayed upper end is 201.86 (printed 201.9), and the same b would
// make Table 1's 50 m row 49.93 m, not the printed 50.00.
TEST_F(RegressionWang2006, TheRoundedBsUpperEndAndSprintAreAsTheNotesSay) {
  const FitSpec spec = ReadSpec(kSource + "/fits/wang2006.toml");
  const FitResult fit = Calibrate(spec, ReadRecords(spec.records_path));
  const double rounded_b = 0.32 * 2.37 * 2.37;
  double upper = 0.0, sprint = 0.0;
  for (const auto& [name, value] : DerivedQuantities(fit, rounded_b)) {
    if (name == "E0_hi") upper = value;
    if (name == "ref.D@21.98") sprint = value;
  }
  EXPECT_NEAR(upper, 201.86, 0.005);
  EXPECT_NEAR(sprint, 49.93, 0.005);
  for (const PublishedValue& p : spec.published) {
    if (p.name == "E0_hi") {
      EXPECT_NE(p.note.find("201.86"), std::string::npos) << p.note;
    }
  }
}

// The quantities at the fitted b take the fit's own plans instead of ten
// global searches each: they must be the very numbers the searches give,
// which a fit without its plans recomputes.
TEST(Regression, TheFittedPlansAreTheQuantitiesOwn) {
  const FitSpec spec = ReadSpec(kSource + "/fits/wang2006.toml");
  const FitResult fit = Calibrate(spec, ReadRecords(spec.records_path));
  ASSERT_EQ(fit.plans.size(), spec.plan_times.size());
  FitResult without = fit;
  without.plans.clear();
  const auto reused = FitQuantities(fit);
  const auto solved = FitQuantities(without);
  ASSERT_EQ(reused.size(), solved.size());
  int plan_values = 0;
  for (std::size_t i = 0; i < reused.size(); ++i) {
    EXPECT_EQ(reused[i].first, solved[i].first);
    EXPECT_EQ(reused[i].second, solved[i].second) << reused[i].first;  // to the bit
    plan_values += reused[i].first.rfind("plan@", 0) == 0 ? 1 : 0;
  }
  EXPECT_EQ(plan_values, 5);  // t1, t2, cruise speed and force, distance at 48.30 s
}

}  // namespace
}  // namespace test_regression
}  // namespace swimfit
