// The two-stage calibration (calibration/calibrate.hpp, residuals.hpp):
// residual Jacobians against numerical derivatives, stage 1 on the Sydney
// 50 m record, the full fit of fits/wang2006.toml, the residual kind the paper
// used, and the fits the records cannot support.
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/calibration/residuals.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/model/arcs.hpp"

namespace swimfit {
namespace test_calibration {
namespace {

const std::string kSource = SWIMFIT_SOURCE_DIR;
const std::string kWangSpec = kSource + "/fits/wang2006.toml";

constexpr double kA = 0.32;
// b fitted exactly to 50 m in 21.98 s (stage 1 of fits/wang2006.toml).
constexpr double kB = 1.8024826393679267;

constexpr ResidualKind kAllKinds[] = {ResidualKind::kRelative, ResidualKind::kAbsolute,
                                      ResidualKind::kTime};

double Round(double x, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(x * scale) / scale;
}

Record MakeRecord(double distance_m, double time_s, int line) {
  Record r;
  r.distance_m = distance_m;
  r.time_s = time_s;
  r.time_text = std::to_string(time_s);
  r.line = line;
  return r;
}

// Probes `cost` at the single parameter `x`. Returns an empty string when the
// Jacobian agrees with Ceres' numerical derivative to `relative_precision`,
// else the probe's error log.
std::string ProbeOneParameter(const ceres::CostFunction& cost, double x,
                              double relative_precision) {
  // GradientChecker differentiates by Ridders' extrapolation, whose first
  // step is ridders_relative_initial_step_size * |x| * 2^(extrapolations/2):
  // with the defaults (1e-2, 10) that is 32 % of E0, far outside the feasible
  // interval, where D*(E0) saturates (for E0 above the interval the 100 m
  // record is swum at full thrust and D* stops depending on E0) and the
  // tableau gives up early with a wrong value. A first step of 0.32 % of x
  // stays inside the interval for every probe point below.
  ceres::NumericDiffOptions numeric;
  numeric.ridders_relative_initial_step_size = 1e-4;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, numeric);
  const double* parameters[] = {&x};
  ceres::GradientChecker::ProbeResults results;
  if (checker.Probe(parameters, relative_precision, &results)) return "";
  return "return_value=" + std::to_string(results.return_value) + " max relative error " +
         std::to_string(results.maximum_relative_error) + "\n" + results.error_log;
}

// ---------------------------------------------------------------------------
// Jacobians.
//
// Tolerance. The closed-form and Pontryagin residuals ({1,0}, {1,uc,0}, the
// sprint) agree with Ridders' derivative to better than 1e-9; {1,uc,1,0} is
// solved by BFGS over its switch fractions, and the inner solve's noise
// shows up at about 4e-8 (measured when this test was written). 1e-6 leaves
// margin for that noise and is still a genuine test: a wrong chain-rule
// factor, a missing 1/d scaling or a sign error is off by O(1), and a
// derivative taken at wrong switch times (the envelope theorem misapplied)
// is off by far more than 1e-6.
constexpr double kJacobianPrecision = 1e-6;

TEST(CalibrationJacobian, SprintResidualAllKinds) {
  for (ResidualKind kind : kAllKinds) {
    for (double b : {1.2, kB, 2.5}) {
      std::unique_ptr<ceres::CostFunction> cost(SprintResidual::Create(kA, 50.0, 21.98, kind));
      EXPECT_EQ(ProbeOneParameter(*cost, b, kJacobianPrecision), "")
          << "kind " << ToString(kind) << " b " << b;
    }
  }
}

TEST(CalibrationJacobian, OptimalRecordResidualStructuresKindsAndE0) {
  // Inside the paper's interval (90.12, 202.72) at the exact b.
  const std::vector<double> energies{110.0, 150.0, 176.0, 195.0};
  const std::vector<std::pair<double, double>> records{{100.0, 48.30}, {200.0, 105.35}};
  for (const char* text : {"1,uc,0", "1,0", "1,uc,1,0"}) {
    const Structure structure = Structure::Parse(text);
    for (ResidualKind kind : kAllKinds) {
      for (const auto& [d, t] : records) {
        for (double E0 : energies) {
          // Glide-only bang-bang controls reach 200 m only after an absurdly
          // long glide at low E0; the minimum time then does not exist in
          // floating point. Not a calibration point of interest (the time
          // fit of {1,0} runs at the upper bound, see below).
          OptimalRecordResidual cost(structure, kA, kB, d, t, kind);
          EXPECT_EQ(ProbeOneParameter(cost, E0, kJacobianPrecision), "")
              << "structure {" << text << "} kind " << ToString(kind) << " record " << d << " m in "
              << t << " s, E0 " << E0;
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------
// Stage 1.

TEST(CalibrationStage1, SydneySprintGivesTheExactB) {
  for (ResidualKind kind : kAllKinds) {
    const Stage1Result s = FitSprint(kA, {MakeRecord(50.0, 21.98, 2)}, kind);
    ASSERT_TRUE(s.status.usable) << s.status.message;
    EXPECT_NEAR(s.b.value, 1.80248, 0.5e-5) << ToString(kind);
    EXPECT_NEAR(s.b.value, kB, 1e-9) << ToString(kind);
    // Printed precision of the paper: Ve = 2.37 m/s, r = 1.52 /s.
    EXPECT_DOUBLE_EQ(Round(s.Ve, 2), 2.37);
    EXPECT_DOUBLE_EQ(Round(s.r, 2), 1.52);
    EXPECT_NEAR(s.Ve, std::sqrt(s.b.value / kA), 1e-14);
    EXPECT_NEAR(s.r, 2.0 * std::sqrt(kA * s.b.value), 1e-14);
    // Full thrust with this b swims the record exactly.
    EXPECT_NEAR(FullThrust(kA, s.b.value, 0.0, 21.98).D, 50.0, 1e-9);
    // One record, one parameter: no standard error, and the note says why.
    EXPECT_FALSE(s.b.standard_error.has_value());
    EXPECT_NE(s.b.uncertainty_note.find("exactly determined"), std::string::npos)
        << s.b.uncertainty_note;
    EXPECT_FALSE(s.b.on_lower_bound);
    EXPECT_FALSE(s.b.on_upper_bound);
  }
}

// ---------------------------------------------------------------------------
// The full fit of fits/wang2006.toml, computed once for the suite.

class CalibrationWang2006 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spec_ = new FitSpec(ReadSpec(kWangSpec));
    records_ = new RecordSet(ReadRecords(spec_->records_path));
    result_ = new FitResult(Calibrate(*spec_, *records_));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete records_;
    delete spec_;
    result_ = nullptr;
    records_ = nullptr;
    spec_ = nullptr;
  }

  // 0.5 * sum of squared residuals over the stage-2 records at E0.
  static double Cost(const Structure& structure, double E0) {
    double cost = 0.0;
    for (double d : result_->stage2_distances) {
      const Record* r = records_->Find(d);
      const OptimalRecordResidual residual(structure, result_->model.a, result_->model.b,
                                           r->distance_m, r->time_s, spec_->residual);
      const double x = residual.Residual(E0);
      cost += 0.5 * x * x;
    }
    return cost;
  }

  static FitSpec* spec_;
  static RecordSet* records_;
  static FitResult* result_;
};

FitSpec* CalibrationWang2006::spec_ = nullptr;
RecordSet* CalibrationWang2006::records_ = nullptr;
FitResult* CalibrationWang2006::result_ = nullptr;

TEST_F(CalibrationWang2006, WinnerIsCruiseThenGlide) {
  const FitResult& r = *result_;
  EXPECT_EQ(r.winner().structure, CruiseGlide()) << r.winner().structure.ToPaperString();
  EXPECT_EQ(r.stage1.distances, std::vector<double>{50.0});
  EXPECT_EQ(r.stage2_distances, (std::vector<double>{100.0, 200.0}));
  EXPECT_NEAR(r.model.b, kB, 1e-12);
  EXPECT_TRUE(r.winner().status.usable);
  // Interior optimum over two records: a standard error exists.
  EXPECT_FALSE(r.winner().E0.on_lower_bound);
  EXPECT_FALSE(r.winner().E0.on_upper_bound);
  ASSERT_TRUE(r.winner().E0.standard_error.has_value()) << r.winner().E0.uncertainty_note;
  EXPECT_GT(*r.winner().E0.standard_error, 0.0);
}

TEST_F(CalibrationWang2006, GridReproducesThePapersE0) {
  ASSERT_TRUE(result_->grid.has_value());
  EXPECT_EQ(result_->grid->E0, 176.0);
  EXPECT_EQ(result_->grid->step, 1.0);
  EXPECT_EQ(result_->grid->structure, CruiseGlide());
}

TEST_F(CalibrationWang2006, ContinuousE0IsNextToTheGridPoint) {
  const double E0 = result_->model.E0;
  EXPECT_GT(E0, 176.0);
  EXPECT_LT(E0, 177.0);
  // The grid step is 1, so the best grid point is within half a step.
  EXPECT_LE(std::abs(E0 - result_->grid->E0), 0.5);
}

TEST_F(CalibrationWang2006, ContinuousE0IsAMinimiser) {
  const Structure& s = result_->winner().structure;
  const double E0 = result_->model.E0;
  const double at = Cost(s, E0);
  EXPECT_NEAR(at, result_->winner().cost, 1e-12 * at);
  EXPECT_GE(Cost(s, E0 - 0.01), at);
  EXPECT_GE(Cost(s, E0 + 0.01), at);
  // And the grid point the paper picked is worse than the continuous optimum.
  EXPECT_GT(Cost(s, 176.0), at);
}

TEST_F(CalibrationWang2006, FeasibleInterval) {
  const double b = result_->model.b;
  const auto [lo, hi] = result_->E0_interval;
  EXPECT_NEAR(lo, 50.0 * b, 1e-9 * lo);
  EXPECT_NEAR(hi, b * FullThrust(kA, b, 0.0, 48.30).D, 1e-12 * hi);
  EXPECT_LT(lo, result_->model.E0);
  EXPECT_GT(hi, result_->model.E0);
}

// ---------------------------------------------------------------------------
// The residual kind the paper used. With relative errors the fit lands on the
// paper's E0* = 176; with absolute errors in metres the 200 m record weighs
// four times as much, the fit runs to the upper bound of the interval and the
// grid point moves: evidence that the paper used relative errors.

FitResult CalibrateWang(ResidualKind kind, bool grid) {
  FitSpec spec = ReadSpec(kWangSpec);
  spec.residual = kind;
  if (!grid) spec.grid_step.reset();
  return Calibrate(spec, ReadRecords(spec.records_path));
}

TEST(CalibrationResidualKind, AbsoluteRunsToTheUpperBound) {
  const FitResult r = CalibrateWang(ResidualKind::kAbsolute, true);
  EXPECT_EQ(r.winner().structure, CruiseGlide());
  EXPECT_TRUE(r.winner().E0.on_upper_bound);
  EXPECT_FALSE(r.winner().E0.on_lower_bound);
  EXPECT_FALSE(r.winner().E0.standard_error.has_value());
  EXPECT_NE(r.winner().E0.uncertainty_note.find("bound"), std::string::npos)
      << r.winner().E0.uncertainty_note;
  EXPECT_NEAR(r.model.E0, r.E0_interval.second, 1e-6);
  ASSERT_TRUE(r.grid.has_value());
  EXPECT_NE(r.grid->E0, 176.0);
  // The last grid point below the bound 202.72.
  EXPECT_EQ(r.grid->E0, 202.0);
}

TEST(CalibrationResidualKind, RelativeGivesThePapersGridPoint) {
  const FitResult r = CalibrateWang(ResidualKind::kRelative, true);
  ASSERT_TRUE(r.grid.has_value());
  EXPECT_EQ(r.grid->E0, 176.0);
  EXPECT_FALSE(r.winner().E0.on_upper_bound);
}

// Time residuals T*(d) - t: the fit also runs to the upper bound, where Tc
// equals the 100 m record's 48.30 s, so that record is then swum at full
// thrust throughout ({1}); the 200 m record stays {1,uc,0}. Run without the
// grid: see TimeResidualsWithTheGrid.
TEST(CalibrationResidualKind, TimeRunsToTheUpperBound) {
  const FitResult r = CalibrateWang(ResidualKind::kTime, false);
  EXPECT_EQ(r.winner().structure, CruiseGlide());
  EXPECT_TRUE(r.winner().E0.on_upper_bound);
  EXPECT_FALSE(r.winner().E0.standard_error.has_value());
  EXPECT_NEAR(r.model.E0, r.E0_interval.second, 1e-6);
  EXPECT_NEAR(r.critical_time, 48.30, 1e-6);
  ASSERT_EQ(r.winner().effective.size(), 2u);
  EXPECT_EQ(r.winner().effective[0], Structure::Parse("1"));
  EXPECT_EQ(r.winner().effective[1], CruiseGlide());
}

// With time residuals the grid method evaluates the bang-bang candidates at
// low E0, where {1,0} does not swim 200 m within MinimumTime()'s horizon (its
// glide would take e^(a d) seconds): MinimumTime() returns
// +infinity, that grid point costs +infinity, and the fit goes on.
TEST(CalibrationResidualKind, TimeResidualsWithTheGrid) {
  // {1,0} (which cannot reach 200 m at low E0) and {1,uc,0} are enough to
  // show it; the time residual's inner root search makes the eight
  // grid-searched candidates slow on a grid of 112 points.
  FitSpec spec = ReadSpec(kWangSpec);
  spec.residual = ResidualKind::kTime;
  spec.candidates = {FullGlide(), CruiseGlide()};
  FitResult r;
  EXPECT_NO_THROW(r = Calibrate(spec, ReadRecords(spec.records_path)));
  ASSERT_TRUE(r.grid.has_value());
  EXPECT_EQ(r.grid->structure, CruiseGlide());
}

// ---------------------------------------------------------------------------
// Records the model cannot explain.

RecordSet SydneyWith(double time_100) {
  RecordSet set;
  set.path = "mem.csv";
  set.records = {MakeRecord(50.0, 21.98, 2), MakeRecord(100.0, time_100, 3),
                 MakeRecord(200.0, 105.35, 4)};
  return set;
}

TEST(CalibrationInfeasible, EmptyE0Interval) {
  // Full thrust for the 100 m record's time must spend more than the sprint's
  // 50*b; a 100 m "record" faster than the 50 m one cannot. (A record file
  // cannot say so, ReadRecords() rejects times that do not grow with
  // distance; Calibrate() must still refuse it.)
  FitSpec spec = ReadSpec(kWangSpec);
  try {
    Calibrate(spec, SydneyWith(20.0));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInfeasible) << e.what();
    EXPECT_EQ(e.exit_code(), kExitInfeasible);
    EXPECT_EQ(e.file(), "mem.csv");
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(e.reason().find("empty"), std::string::npos) << e.reason();
  }
}

TEST(CalibrationInfeasible, Stage1DistanceMissing) {
  FitSpec spec = ReadSpec(kWangSpec);
  spec.stage1_distances = {25.0};
  try {
    Calibrate(spec, SydneyWith(48.30));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kSpec) << e.what();
    EXPECT_EQ(e.exit_code(), kExitBadSpec);
    EXPECT_EQ(e.file(), spec.path);
    EXPECT_NE(e.reason().find("25 m"), std::string::npos) << e.reason();
    EXPECT_NE(e.reason().find("[stage1]"), std::string::npos) << e.reason();
  }
}

}  // namespace
}  // namespace test_calibration
}  // namespace swimfit
