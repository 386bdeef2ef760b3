// The lean {1,uc,0} calibration (calibration/cruise_glide_fit.hpp) and the
// allocation-free optimum it runs on (CruiseGlideOptimum, control/optimal.hpp),
// each against the general code it replaces in batch runs and Monte Carlo:
//  * CruiseGlideOptimum against SolveCruiseGlide and the Jets of its
//    trajectory, in all three regimes ({1}, {1,0}, the singular solution);
//  * the certified stage 2 against the Ceres fit and its energy scan, on the
//    shipped record sets and on synthetic ones, and its convergence measured
//    by the Gauss-Newton step left at its E0, computed with the general
//    residuals;
//  * the fits it declines: a second, lower minimum on a bound, the time
//    residual.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "swimfit/batch/synthetic.hpp"
#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/calibration/cruise_glide_fit.hpp"
#include "swimfit/calibration/residuals.hpp"
#include "swimfit/control/optimal.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"

namespace swimfit {
namespace test_cruise_glide_fit {
namespace {

const std::string kSource = SWIMFIT_SOURCE_DIR;
constexpr double kA = 0.32;
constexpr double kB = 1.8024826393679267;  // 50 m at full thrust in 21.98 s

// ---------------------------------------------------------------------------
// The allocation-free optimum.

TEST(CruiseGlideOptimum, IsTheSolutionOfSolveCruiseGlideInEveryRegime) {
  int singular = 0, degenerate = 0, full = 0;
  for (double E0 : {40.0, 90.0, 176.0, 260.0}) {
    const ModelParameters p{kA, kB, E0};
    const double Tc = CriticalTime(p);
    // Below Tc ({1}), just above it ({1,0}: the glide cannot yet be
    // 1/(2 a Vc) long), and well above it (the singular solution).
    for (double tf : {0.5 * Tc, Tc + 0.2, Tc + 0.6, 1.2 * Tc + 3.0, 2.0 * Tc, 400.0, 1500.0}) {
      const CruiseGlideValue v = CruiseGlideOptimum(p, tf);
      const CandidateSolution s = SolveCruiseGlide(p, tf);
      using Jet2 = ceres::Jet<double, 2>;
      const Jet2 D = OptimalDistance(s, kA, Jet2(kB), Jet2(E0, 0), Jet2(tf, 1));
      const std::string at = "E0 = " + std::to_string(E0) + ", tf = " + std::to_string(tf);
      EXPECT_NEAR(v.distance, s.distance, 1e-12 * s.distance) << at;
      EXPECT_NEAR(v.dD_dE0, D.v[0], 1e-10 * std::abs(D.v[0]) + 1e-15) << at;
      EXPECT_NEAR(v.dD_dtf, D.v[1], 1e-10 * D.v[1]) << at;
      EXPECT_EQ(v.singular, s.effective == CruiseGlide()) << at << " " << s.effective.ToString();
      const std::vector<double> switches = s.SwitchTimes();
      EXPECT_NEAR(v.t1, switches.empty() ? tf : switches[0], 1e-9) << at;
      if (v.singular) {
        ++singular;
        ASSERT_EQ(switches.size(), 2u) << at;
        EXPECT_NEAR(v.cruise, switches[1] - switches[0], 1e-9) << at;
        EXPECT_NEAR(v.Vc, s.CruiseSpeed(), 1e-12) << at;
        // The paper's sensitivities (control/optimal.hpp).
        EXPECT_NEAR(v.dD_dE0, 1.0 / (3.0 * kA * v.Vc * v.Vc), 1e-12) << at;
        EXPECT_NEAR(v.dD_dtf, 2.0 * v.Vc / 3.0, 1e-12) << at;
      } else {
        EXPECT_EQ(v.cruise, 0.0) << at;
        ++(tf <= Tc ? full : degenerate);
      }
    }
  }
  // Every regime was met.
  EXPECT_GT(singular, 10);
  EXPECT_GT(degenerate, 2);
  EXPECT_GT(full, 2);
}

// Just past the singular solution's onset, tf = Tc + 1/(2 a V(Tc)), after a
// full thrust long enough to reach Ve to rounding, the cruise speed no
// longer fixes the race to full precision (a root in Vc alone loses up to
// 1e-9 of D there, or finds none). The optimum is still the general one to
// 1e-14, and never fails.
TEST(CruiseGlideOptimum, KeepsItsDigitsJustPastTheSingularOnset) {
  int near_Ve = 0;
  for (double E0 = 20.0; E0 <= 400.0; E0 *= 1.1) {
    const ModelParameters p{kA, kB, E0};
    const double Tc = CriticalTime(p);
    const double V_Tc = p.Ve() * std::sqrt(-std::expm1(-2.0 * kA * CriticalDistance(p)));
    const double onset = Tc + 1.0 / (2.0 * kA * V_Tc);
    for (double past = 1e-9; past < 1.0; past *= 1.7) {
      const double tf = onset * (1.0 + past);
      CruiseGlideValue v;
      ASSERT_NO_THROW(v = CruiseGlideOptimum(p, tf)) << E0 << " " << tf;
      const CandidateSolution s = SolveCruiseGlide(p, tf);
      EXPECT_NEAR(v.distance, s.distance, 1e-14 * s.distance) << E0 << " " << tf;
      EXPECT_TRUE(v.singular) << E0 << " " << tf;
      if (1.0 - v.Vc / p.Ve() < 1e-6) ++near_Ve;
    }
  }
  EXPECT_GT(near_Ve, 100);
}

// The facts the certificate rests on (cruise_glide_fit.hpp), by central
// differences in E0 of the exact slope: on the singular solution
// D'' = -kappa*D'^2 with kappa = 4a/(1 + 2a Vc tau_c), dVc/dE0 =
// 2/(3 Vc (1 + 2a Vc tau_c)), and the cruise's duration grows with E0
// exactly where b > 3a Vc^2. Elsewhere D' still falls: D is concave in E0.
TEST(CruiseGlideOptimum, CurvatureInTheStoreIsWhatTheCertificateUses) {
  int checked = 0, rising = 0, falling = 0;
  for (double b : {0.9, kB, 2.6}) {
    for (double E0 : {30.0, 90.0, 176.0, 260.0}) {
      for (double tf : {30.0, 48.3, 105.35, 240.0, 900.0}) {
        const ModelParameters p{kA, b, E0};
        const CruiseGlideValue v = CruiseGlideOptimum(p, tf);
        const double h = 1e-4 * E0;
        const CruiseGlideValue up = CruiseGlideOptimum({kA, b, E0 + h}, tf);
        const CruiseGlideValue down = CruiseGlideOptimum({kA, b, E0 - h}, tf);
        const std::string at = "b = " + std::to_string(b) + ", E0 = " + std::to_string(E0) +
                               ", tf = " + std::to_string(tf);
        if (up.singular != v.singular || down.singular != v.singular) continue;
        const double curvature = (up.dD_dE0 - down.dD_dE0) / (2.0 * h);
        EXPECT_LE(curvature, 1e-9 * v.dD_dE0 / h) << at;  // concave
        if (!v.singular) continue;
        ++checked;
        const double kappa = 4.0 * kA / (1.0 + 2.0 * kA * v.Vc * v.cruise);
        EXPECT_NEAR(curvature, -kappa * v.dD_dE0 * v.dD_dE0, 1e-5 * kappa * v.dD_dE0 * v.dD_dE0)
            << at;
        const double dVc = (up.Vc - down.Vc) / (2.0 * h);
        EXPECT_NEAR(dVc, 2.0 / (3.0 * v.Vc * (1.0 + 2.0 * kA * v.Vc * v.cruise)), 1e-5 * dVc) << at;
        const double dcruise = (up.cruise - down.cruise) / (2.0 * h);
        const double sign = b - 3.0 * kA * v.Vc * v.Vc;
        if (std::abs(sign) > 1e-3 * b) {
          EXPECT_EQ(dcruise > 0.0, sign > 0.0) << at << " dtau_c/dE0 = " << dcruise;
          ++(sign > 0.0 ? rising : falling);
        }
      }
    }
  }
  EXPECT_GT(checked, 20);
  // Both signs of the cruise's slope were met.
  EXPECT_GT(rising, 0);
  EXPECT_GT(falling, 0);
}

TEST(CruiseGlideOptimum, MinimumTimeIsTheGeneralMinimumTime) {
  int singular = 0, other = 0;
  for (double E0 : {60.0, 176.0, 250.0}) {
    const ModelParameters p{kA, kB, E0};
    // The singular solution begins at the race whose cruise lasts 0: full
    // thrust to Tc and the closing glide, ln(3/2)/a further. Distances on
    // both sides of it, and well inside each regime.
    const double onset = CriticalDistance(p) + std::log(1.5) / kA;
    for (double d : {25.0, 50.0, 100.0, 200.0, 400.0, 1500.0, onset * (1.0 - 1e-6),
                     onset * (1.0 + 1e-6), onset * 1.01}) {
      const double general = MinimumTime(CruiseGlide(), p, d);
      const double lean = CruiseGlideMinimumTime(p, d);
      EXPECT_NEAR(lean, general, 1e-12 * general) << E0 << " " << d;
      // The lean T* swims the distance.
      EXPECT_NEAR(SolveCruiseGlide(p, lean).distance, d, 1e-12 * d) << E0 << " " << d;
      const CruiseGlideValue at = CruiseGlideOptimum(p, lean);
      ++(at.singular ? singular : other);
      // A guess only moves where Newton starts: a nearby cruise speed, one
      // far below, and none that is a cruise speed.
      for (double guess : {at.Vc * 1.02, 0.1, -1.0, 100.0}) {
        EXPECT_NEAR(CruiseGlideMinimumTime(p, d, guess), general, 1e-12 * general)
            << E0 << " " << d << " " << guess;
      }
    }
  }
  EXPECT_GT(singular, 10);
  EXPECT_GT(other, 5);
}

// ---------------------------------------------------------------------------
// The certified stage 2.

std::vector<Record> Stage2Records(const RecordSet& set) {
  return std::vector<Record>(set.records.begin() + 1, set.records.end());
}

// The Gauss-Newton step of the general residuals at E0, relative to E0: how
// far E0 is from the stationary point of the cost.
double StepLeft(double b, const std::vector<Record>& records, ResidualKind kind, double E0) {
  double gradient = 0.0, curvature = 0.0;
  for (const Record& r : records) {
    const OptimalRecordResidual residual(CruiseGlide(), kA, b, r.distance_m, r.time_s, kind);
    double slope = 0.0;
    const double value = residual.Residual(E0, &slope);
    gradient += value * slope;
    curvature += slope * slope;
  }
  return std::abs(gradient / curvature) / E0;
}

TEST(CertifiedEnergyFit, ThePapersRecordsToTheConvergedOptimum) {
  const RecordSet set = ReadRecords(kSource + "/records/sydney2000_men_freestyle_lcm.csv");
  const std::vector<Record> longer = Stage2Records(set);
  const std::pair<double, double> interval{90.12413197, 202.7187240};
  const auto fit = FitCruiseGlideEnergy(kA, kB, longer, ResidualKind::kRelative, interval);
  ASSERT_TRUE(fit.has_value());
  // Converged to 1e-10 relative, measured with the general residuals.
  EXPECT_LT(StepLeft(kB, longer, ResidualKind::kRelative, fit->E0), 1e-12);
  // Ceres stops 3.5e-8 J/kg (2e-10 relative) short of it: rounding hides
  // the fall of its cost there.
  const FitResult ceres = Calibrate(ReadSpec(kSource + "/fits/wang2006.toml"), set);
  EXPECT_NEAR(fit->E0, ceres.model.E0, 1e-9 * fit->E0);
  EXPECT_GT(StepLeft(kB, longer, ResidualKind::kRelative, ceres.model.E0), 1e-10);
  EXPECT_NEAR(fit->cost, ceres.winner().cost, 1e-12 * fit->cost);
  // The certificate: E0 inside its convex core, with room to spare.
  EXPECT_LT(fit->bracket.first, fit->E0);
  EXPECT_GT(fit->bracket.second, fit->E0);
  EXPECT_GT(fit->convexity_margin, 0.5);
  EXPECT_LT(fit->evaluations, 40);
}

FitSpec CruiseGlideSpec(const std::string& file, ResidualKind kind) {
  FitSpec spec = DefaultSpec(kSource + "/records/" + file);
  spec.candidates = {CruiseGlide()};
  spec.residual = kind;
  return spec;
}

// The lean fit of each shipped record set is the full fit (Ceres and its
// energy scan), to the full fit's convergence.
TEST(CertifiedEnergyFit, LeanFitsAreTheFullFitsOnTheShippedRecords) {
  int certified = 0;
  for (const char* file : {"sydney2000_men_freestyle_lcm.csv", "london2012_men_freestyle_lcm.csv",
                           "london2012_women_freestyle_lcm.csv", "rio2016_men_freestyle_lcm.csv",
                           "rio2016_women_freestyle_lcm.csv", "tokyo2020_men_freestyle_lcm.csv",
                           "tokyo2020_women_freestyle_lcm.csv", "wr2025_men_freestyle_lcm.csv",
                           "wr2025_women_freestyle_lcm.csv", "example_club_swimmer_scm.csv"}) {
    for (ResidualKind kind :
         {ResidualKind::kRelative, ResidualKind::kAbsolute, ResidualKind::kTime}) {
      const FitSpec spec = CruiseGlideSpec(file, kind);
      const RecordSet set = ReadRecords(spec.records_path);
      const FitResult full = Calibrate(spec, set);
      const FitResult lean = Calibrate(spec, set, {}, Detail::kLean);
      const std::string at = std::string(file) + " " + std::string(ToString(kind));
      const bool tiny = lean.winner().status.message.find("TinySolver") != std::string::npos;
      certified += tiny;
      EXPECT_NEAR(lean.model.b, full.model.b, 1e-13 * full.model.b) << at;
      const bool on_bound = full.winner().E0.on_lower_bound || full.winner().E0.on_upper_bound;
      if (tiny) {
        // The certified E0 is converged; Ceres' stops short by about its
        // own Gauss-Newton step (2e-10 to 1e-9 of E0 here).
        const std::vector<Record> longer = Stage2Records(set);
        EXPECT_LT(StepLeft(lean.model.b, longer, kind, lean.model.E0), 1e-12) << at;
        const double short_by = StepLeft(full.model.b, longer, kind, full.model.E0);
        EXPECT_NEAR(lean.model.E0, full.model.E0, (1.5 * short_by + 1e-12) * full.model.E0) << at;
      } else {
        // The general fit in both, from b's that agree to rounding.
        EXPECT_NEAR(lean.model.E0, full.model.E0, 1e-12 * full.model.E0) << at;
      }
      EXPECT_NEAR(lean.winner().cost, full.winner().cost, 1e-9 * full.winner().cost) << at;
      // Certified wherever the optimum is interior: the fits on a bound and
      // the time residual are the general fit's.
      EXPECT_EQ(tiny, kind != ResidualKind::kTime && !on_bound) << at;
      ASSERT_EQ(lean.record_results.size(), full.record_results.size()) << at;
      for (std::size_t i = 0; i < lean.record_results.size(); ++i) {
        // dD*/dE0 is about 0.2 m per J/kg.
        EXPECT_NEAR(lean.record_results[i].predicted_distance,
                    full.record_results[i].predicted_distance, 1e-6)
            << at << " " << i;
        // dT*/dE0 is at most a few hundredths of a second per J/kg here.
        EXPECT_NEAR(lean.record_results[i].predicted_time, full.record_results[i].predicted_time,
                    1e-6)
            << at << " record " << i;
      }
      EXPECT_TRUE(lean.warnings.empty()) << at;  // a lean fit writes none
    }
  }
  // Eight of the ten sets have an interior optimum with relative residuals,
  // Tokyo 2020 men with absolute ones too.
  EXPECT_EQ(certified, 9);
}

// The Gauss-Newton step of stage 1's residuals at b, relative to b.
double SprintStepLeft(const std::vector<Record>& sprint, ResidualKind kind, double b) {
  double gradient = 0.0, curvature = 0.0;
  for (const Record& r : sprint) {
    using Jet1 = ceres::Jet<double, 1>;
    const Jet1 b_jet(b, 0);
    Jet1 value;
    SprintResidual{kA, r.distance_m, r.time_s, kind}(&b_jet, &value);
    gradient += value.a * value.v[0];
    curvature += value.v[0] * value.v[0];
  }
  return std::abs(gradient / curvature) / b;
}

// Two sprint records (50 and 100 m) make stage 1 a least-squares fit of its
// own: the lean b is its minimum, and Ceres' b stops short by about its
// Gauss-Newton step.
TEST(CertifiedEnergyFit, StageOneOfSeveralSprintsToTheConvergedOptimum) {
  for (ResidualKind kind : {ResidualKind::kRelative, ResidualKind::kAbsolute}) {
    FitSpec spec = CruiseGlideSpec("tokyo2020_men_freestyle_lcm.csv", kind);
    spec.stage1_distances = {50.0, 100.0};
    const RecordSet set = ReadRecords(spec.records_path);
    const std::vector<Record> sprint(set.records.begin(), set.records.begin() + 2);
    ASSERT_EQ(sprint[1].distance_m, 100.0);
    const FitResult full = Calibrate(spec, set);
    const FitResult lean = Calibrate(spec, set, {}, Detail::kLean);
    EXPECT_LT(SprintStepLeft(sprint, kind, lean.model.b), 1e-12);
    const double short_by = SprintStepLeft(sprint, kind, full.model.b);
    EXPECT_NEAR(lean.model.b, full.model.b, (1.5 * short_by + 1e-13) * full.model.b);
    EXPECT_EQ(lean.winner().status.message.find("TinySolver") != std::string::npos,
              !(full.winner().E0.on_lower_bound || full.winner().E0.on_upper_bound));
  }
}

// Rio 2016 men with absolute residuals: from the midpoint the local fit
// stops at 210.69 J/kg, but the upper bound costs less
// (GlobalEnergyFit.TheLowerMinimumOnTheBoundWinsOverTheMidpointsLocalOne).
// The certificate cannot prove the local minimum global and declines, and
// the lean calibration then finds the bound as the full one does.
TEST(CertifiedEnergyFit, DeclinesALocalMinimumWithALowerBoundBeside) {
  const FitSpec spec = CruiseGlideSpec("rio2016_men_freestyle_lcm.csv", ResidualKind::kAbsolute);
  const RecordSet set = ReadRecords(spec.records_path);
  const FitResult full = Calibrate(spec, set);
  ASSERT_TRUE(full.winner().E0.on_upper_bound);
  EXPECT_FALSE(FitCruiseGlideEnergy(kA, full.model.b, Stage2Records(set), ResidualKind::kAbsolute,
                                    full.E0_interval)
                   .has_value());
  const FitResult lean = Calibrate(spec, set, {}, Detail::kLean);
  EXPECT_NEAR(lean.model.E0, full.E0_interval.second, 1e-6);
  EXPECT_EQ(lean.winner().status.message.find("TinySolver"), std::string::npos);
}

TEST(CertifiedEnergyFit, LeavesTheTimeResidualToTheGeneralFit) {
  const RecordSet set = ReadRecords(kSource + "/records/sydney2000_men_freestyle_lcm.csv");
  EXPECT_FALSE(FitCruiseGlideEnergy(kA, kB, Stage2Records(set), ResidualKind::kTime,
                                    {90.12413197, 202.7187240})
                   .has_value());
}

// Synthetic sets with timing noise, as batch runs fit them: the lean fit is
// the full fit, and nearly every set is certified.
TEST(CertifiedEnergyFit, LeanFitsAreTheFullFitsOnSyntheticSets) {
  SyntheticOptions options;
  options.time_noise = 0.005;
  options.seed = 7;
  FitSpec spec = DefaultSpec("");
  spec.candidates = {CruiseGlide()};
  constexpr std::size_t kSets = 120;
  std::size_t certified = 0;
  double worst_step = 0.0;
  for (std::size_t i = 0; i < kSets; ++i) {
    const SyntheticSet s = MakeSyntheticSet(options, i);
    RecordSet set;
    set.path = s.id;
    set.records = s.records;
    const FitResult full = Calibrate(spec, set);
    const FitResult lean = Calibrate(spec, set, {}, Detail::kLean);
    EXPECT_NEAR(lean.model.b, full.model.b, 1e-13 * full.model.b) << s.id;
    if (lean.winner().status.message.find("TinySolver") != std::string::npos) {
      ++certified;
      const std::vector<Record> longer = Stage2Records(set);
      worst_step = std::max(worst_step,
                            StepLeft(lean.model.b, longer, ResidualKind::kRelative, lean.model.E0));
      const double short_by =
          StepLeft(full.model.b, longer, ResidualKind::kRelative, full.model.E0);
      EXPECT_NEAR(lean.model.E0, full.model.E0, (1.5 * short_by + 1e-12) * full.model.E0) << s.id;
    } else {
      EXPECT_NEAR(lean.model.E0, full.model.E0, 1e-12 * full.model.E0) << s.id;
    }
  }
  EXPECT_GE(certified, kSets * 95 / 100);
  EXPECT_LT(worst_step, 1e-12);
}

// CalibrateLean is the lean Calibrate's summary to the bit, certified or
// not: on the shipped record sets with every residual (the time residual and
// the fits on a bound take the general fit), with two candidates (no lean
// fit), and on synthetic sets.
void ExpectSameSummary(const FitSummary& x, const FitSummary& y, const std::string& at) {
  EXPECT_EQ(x.a, y.a) << at;
  EXPECT_EQ(x.b, y.b) << at;
  EXPECT_EQ(x.Ve, y.Ve) << at;
  EXPECT_EQ(x.r, y.r) << at;
  EXPECT_EQ(x.E0, y.E0) << at;
  EXPECT_EQ(x.E0_lo, y.E0_lo) << at;
  EXPECT_EQ(x.E0_hi, y.E0_hi) << at;
  EXPECT_EQ(x.E0_on_bound, y.E0_on_bound) << at;
  EXPECT_EQ(x.structure, y.structure) << at;
  EXPECT_EQ(x.cost, y.cost) << at;
  EXPECT_EQ(x.critical_time, y.critical_time) << at;
  EXPECT_EQ(x.predicted_times, y.predicted_times) << at;
}

TEST(CalibrateLean, IsTheLeanCalibrationsSummary) {
  int on_bound = 0, general = 0;
  for (const char* file : {"sydney2000_men_freestyle_lcm.csv", "london2012_women_freestyle_lcm.csv",
                           "wr2025_men_freestyle_lcm.csv", "example_club_swimmer_scm.csv"}) {
    for (ResidualKind kind :
         {ResidualKind::kRelative, ResidualKind::kAbsolute, ResidualKind::kTime}) {
      FitSpec spec = CruiseGlideSpec(file, kind);
      const RecordSet set = ReadRecords(spec.records_path);
      const FitResult lean = Calibrate(spec, set, {}, Detail::kLean);
      const std::string at = std::string(file) + " " + std::string(ToString(kind));
      ExpectSameSummary(CalibrateLean(spec, set), SummarizeFit(lean), at);
      on_bound += lean.winner().E0.on_lower_bound || lean.winner().E0.on_upper_bound;
      general += lean.winner().status.message.find("TinySolver") == std::string::npos;
      if (kind == ResidualKind::kRelative) {
        spec.candidates = {CruiseGlide(), FullGlide()};
        ExpectSameSummary(CalibrateLean(spec, set),
                          SummarizeFit(Calibrate(spec, set, {}, Detail::kLean)),
                          at + " two candidates");
      }
    }
  }
  // Both paths were taken: the certified fit and the general one.
  EXPECT_GT(on_bound, 0);
  EXPECT_GT(general, 0);
  EXPECT_LT(general, 12);
  SyntheticOptions options;
  options.time_noise = 0.005;
  options.seed = 11;
  FitSpec spec = DefaultSpec("");
  spec.candidates = {CruiseGlide()};
  for (std::size_t i = 0; i < 40; ++i) {
    const SyntheticSet s = MakeSyntheticSet(options, i);
    RecordSet set;
    set.path = s.id;
    set.records = s.records;
    ExpectSameSummary(CalibrateLean(spec, set),
                      SummarizeFit(Calibrate(spec, set, {}, Detail::kLean)), s.id);
  }
}

// Its errors are the lean Calibrate's: the typing slip names the record's
// line. The 200 m is in neither stage, so that the certificate holds and the
// slip is CalibrateLean's own check.
TEST(CalibrateLean, RefusesATypingSlipAsCalibrateDoes) {
  FitSpec spec = CruiseGlideSpec("sydney2000_men_freestyle_lcm.csv", ResidualKind::kRelative);
  spec.stage2_distances = {100.0};
  RecordSet set = ReadRecords(spec.records_path);
  ASSERT_EQ(set.records.size(), 3u);
  const FitResult as_read = Calibrate(spec, set, {}, Detail::kLean);
  ASSERT_NE(as_read.winner().status.message.find("TinySolver"), std::string::npos);
  // The 200 m typed as 5 s: the fitted model swims it in 27 times that.
  std::string lean_error, calibrate_error;
  set.records[2].time_s = 5.0;
  try {
    CalibrateLean(spec, set);
  } catch (const Error& e) {
    lean_error = e.what();
  }
  try {
    Calibrate(spec, set, {}, Detail::kLean);
  } catch (const Error& e) {
    calibrate_error = e.what();
  }
  EXPECT_NE(lean_error.find("more than ten times"), std::string::npos) << lean_error;
  EXPECT_NE(lean_error.find(":" + std::to_string(set.records[2].line) + ":"), std::string::npos)
      << lean_error;
  EXPECT_EQ(lean_error, calibrate_error);
}

// A set built in code may hold one distance twice (a file may not): each
// record's D* is taken at its own time, whichever the fit used.
TEST(CalibrateLean, EachRecordIsEvaluatedAtItsOwnTime) {
  FitSpec spec = DefaultSpec("");
  spec.candidates = {CruiseGlide()};
  RecordSet set;
  set.path = "in memory";
  for (const auto& [d, t] : std::vector<std::pair<double, double>>{
           {50.0, 21.98}, {100.0, 48.30}, {200.0, 105.35}, {200.0, 106.5}}) {
    Record r;
    r.distance_m = d;
    r.time_s = t;
    set.records.push_back(r);
  }
  const FitResult lean = Calibrate(spec, set, {}, Detail::kLean);
  ASSERT_EQ(lean.record_results.size(), 4u);
  for (const RecordResult& rr : lean.record_results) {
    const double general = SolveCruiseGlide(lean.model, rr.record.time_s).distance;
    EXPECT_NEAR(rr.predicted_distance, general, 1e-12 * general) << rr.record.time_s;
  }
  ExpectSameSummary(CalibrateLean(spec, set), SummarizeFit(lean), "twice 200 m");
}

}  // namespace
}  // namespace test_cruise_glide_fit
}  // namespace swimfit
