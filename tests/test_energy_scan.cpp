// The global search of stage 2 (calibration/energy_scan.hpp and its use in
// FitEnergy): the branch and bound on made-up monotone residuals whose
// minima are known, the premise's check, and the fits where the local solve
// from the midpoint stops at the wrong minimum.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/calibration/energy_scan.hpp"
#include "swimfit/control/optimal.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/report/report.hpp"

namespace swimfit {
namespace test_energy_scan {
namespace {

const std::string kSource = SWIMFIT_SOURCE_DIR;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Two rising residuals whose cost has two minima on [0, 10]: r1 is zero at 2,
// where r2 is flat near -0.8 (cost 0.32, a local minimum); r2 is zero near
// 7.93, where r1 is flat near 0.5 (cost 0.125, the global one).
void TwoBasins(double x, std::vector<double>& r) {
  r = {0.5 * std::tanh(3.0 * (x - 2.0)), 0.2 + std::tanh(3.0 * (x - 8.0))};
}

double CostOfTwoBasins(double x) {
  std::vector<double> r;
  TwoBasins(x, r);
  return 0.5 * (r[0] * r[0] + r[1] * r[1]);
}

// The true minimum by a dense scan, the reference the bracket must hold.
double DenseArgmin(double (*cost)(double), double lo, double hi) {
  double best = lo, best_cost = cost(lo);
  for (int k = 1; k <= 200000; ++k) {
    const double x = lo + (hi - lo) * k / 200000.0;
    if (cost(x) < best_cost) {
      best_cost = cost(x);
      best = x;
    }
  }
  return best;
}

TEST(EnergyScan, BracketsTheGlobalMinimumNotTheLocalOneItWasGiven) {
  const double truth = DenseArgmin(CostOfTwoBasins, 0.0, 10.0);
  ASSERT_GT(truth, 7.0);  // the made-up cost is as described
  // Given the local minimum near 2 as the known point.
  const double local = 2.0;
  const EnergyScan scan = ScanEnergyCost(TwoBasins, {0.0, 10.0}, {local, CostOfTwoBasins(local)});
  EXPECT_TRUE(scan.monotone);
  EXPECT_EQ(scan.gap, 0.0);
  EXPECT_LE(scan.bracket.first, truth);
  EXPECT_GE(scan.bracket.second, truth);
  EXPECT_LE(scan.bracket.second - scan.bracket.first, 10.0 / 8 + 1e-12);
  EXPECT_LT(scan.best_cost, CostOfTwoBasins(local));
  EXPECT_NEAR(scan.best_E0, truth, scan.bracket.second - scan.bracket.first);
  // Both basins show among the sampled local minima.
  bool near_two = false, near_eight = false;
  for (std::size_t k : SampledLocalMinima(scan)) {
    near_two = near_two || std::abs(scan.samples[k].E0 - 2.0) < 1.5;
    near_eight = near_eight || std::abs(scan.samples[k].E0 - truth) < 1.5;
  }
  EXPECT_TRUE(near_two);
  EXPECT_TRUE(near_eight);
}

TEST(EnergyScan, SamplesAreSortedAndTheEndsAreSampled) {
  const EnergyScan scan = ScanEnergyCost(TwoBasins, {0.0, 10.0}, {5.0, kInf});
  ASSERT_GE(scan.samples.size(), 17u);
  EXPECT_EQ(scan.samples.front().E0, 0.0);
  EXPECT_EQ(scan.samples.back().E0, 10.0);
  for (std::size_t k = 1; k < scan.samples.size(); ++k) {
    EXPECT_LT(scan.samples[k - 1].E0, scan.samples[k].E0);
  }
}

TEST(EnergyScan, AMinimumOnTheBoundIsBracketedThere) {
  // Both residuals positive and rising: the cost is lowest at the lower end.
  const auto rising = [](double x, std::vector<double>& r) { r = {1.0 + x, 2.0 + 0.5 * x}; };
  const EnergyScan scan = ScanEnergyCost(rising, {0.0, 4.0}, {2.0, 0.5 * (9.0 + 9.0)});
  EXPECT_EQ(scan.best_E0, 0.0);
  EXPECT_EQ(scan.bracket.first, 0.0);
  EXPECT_EQ(scan.gap, 0.0);
  // The lowest cell's bound is the cost at 0 itself, so nothing stays open.
  EXPECT_LE(scan.bracket.second, 4.0 / 16 + 1e-12);
}

TEST(EnergyScan, AResidualThatTurnsBackVoidsTheCertificate) {
  // r = sin(x) is not monotone on [0, 10]: the bound would be wrong.
  const auto turning = [](double x, std::vector<double>& r) { r = {std::sin(x) + 0.5}; };
  const EnergyScan scan = ScanEnergyCost(turning, {0.0, 10.0}, {0.0, kInf});
  EXPECT_FALSE(scan.monotone);
  EXPECT_EQ(scan.gap, kInf);
}

TEST(EnergyScan, AnUndefinedResidualVoidsTheCertificate) {
  const auto failing = [](double x, std::vector<double>& r) {
    if (x > 3.0 && x < 3.5) throw std::runtime_error("no solution");
    r = {x - 1.0};
  };
  const EnergyScan scan = ScanEnergyCost(failing, {0.0, 10.0}, {1.0, 0.0});
  EXPECT_EQ(scan.gap, kInf);
  bool undefined = false;
  for (const auto& s : scan.samples) undefined = undefined || !s.defined;
  EXPECT_TRUE(undefined);
}

TEST(EnergyScan, ARecordOutOfReachFallsFromInfinityAndStaysCertified) {
  // The time residual: T* = +inf below 2 (the record is out of reach), then
  // falling.
  const auto time = [](double x, std::vector<double>& r) {
    r = {x < 2.0 ? kInf : 5.0 / (x - 1.0) - 1.0};
  };
  const EnergyScan scan = ScanEnergyCost(time, {0.0, 10.0}, {0.0, kInf});
  EXPECT_TRUE(scan.monotone);
  EXPECT_EQ(scan.gap, 0.0);
  EXPECT_LE(scan.bracket.first, 6.0);  // r = 0 at x = 6
  EXPECT_GE(scan.bracket.second, 6.0);
}

TEST(EnergyScan, AKnownLowPointExcludesTheFarCells) {
  // Given the exact minimum, the scan needs no more than its first samples
  // and the splits of the bracket.
  const auto line = [](double x, std::vector<double>& r) { r = {x - 3.0}; };
  const EnergyScan scan = ScanEnergyCost(line, {0.0, 16.0}, {3.0, 0.0});
  EXPECT_EQ(scan.gap, 0.0);
  EXPECT_EQ(scan.best_cost, 0.0);
  EXPECT_LE(scan.samples.size(), 17u + 4u);
}

// ---------------------------------------------------------------------------
// In the calibration.

FitResult FitRecords(const std::string& file, ResidualKind kind) {
  FitSpec spec = DefaultSpec(kSource + "/records/" + file);
  spec.residual = kind;
  return Calibrate(spec, ReadRecords(spec.records_path));
}

// Rio 2016 men, absolute residuals: from the midpoint Ceres stops at the
// interior minimum 210.69 J/kg (cost 113.75), but the upper bound costs
// less (112.64). The scan finds the bound, says there are two minima, and
// that the local solve stopped at the other.
TEST(GlobalEnergyFit, TheLowerMinimumOnTheBoundWinsOverTheMidpointsLocalOne) {
  const FitResult r = FitRecords("rio2016_men_freestyle_lcm.csv", ResidualKind::kAbsolute);
  const CandidateFit& w = r.winner();
  ASSERT_EQ(w.structure, CruiseGlide());
  ASSERT_TRUE(w.search.has_value());
  EXPECT_TRUE(w.search->moved);
  EXPECT_TRUE(w.search->certified());
  EXPECT_TRUE(w.E0.on_upper_bound);
  EXPECT_NEAR(r.model.E0, r.E0_interval.second, 1e-6);
  EXPECT_NEAR(w.search->local.E0, 210.6889, 5e-5);
  EXPECT_NEAR(w.search->local.cost, 113.749, 5e-4);
  EXPECT_NEAR(w.cost, 112.636, 5e-4);
  ASSERT_EQ(w.search->minima.size(), 2u);
  EXPECT_NEAR(w.search->minima[0].E0, 210.6889, 5e-5);
  EXPECT_NEAR(w.search->minima[1].E0, r.E0_interval.second, 1e-6);
  // The fit's cost is the cost at its E0, evaluated afresh.
  double cost = 0.0;
  for (const RecordResult& rr : r.record_results) {
    if (rr.stage == 2) cost += 0.5 * std::pow(rr.predicted_distance - rr.record.distance_m, 2);
  }
  EXPECT_NEAR(cost, w.cost, 1e-9 * w.cost);
  const std::vector<std::string> notes = Stage2Notes(r);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("2 local minima"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find("on the upper bound"), std::string::npos) << notes[0];
  EXPECT_NE(notes[1].find("stopped at the local minimum E0 = 210.6889"), std::string::npos)
      << notes[1];
  // The singular families hold {1,uc,0}'s optimum at every E0: each has the
  // same global scan, finds the same two minima and the bound, at its cost.
  std::size_t singular = 0;
  for (const CandidateFit& c : r.candidates) {
    if (c.structure.ToString().find("uc") == std::string::npos) continue;
    ++singular;
    ASSERT_TRUE(c.search.has_value()) << c.structure.ToString();
    EXPECT_TRUE(c.search->certified()) << c.structure.ToString();
    EXPECT_TRUE(c.search->moved) << c.structure.ToString();
    EXPECT_EQ(c.search->minima.size(), 2u) << c.structure.ToString();
    EXPECT_FALSE(c.restarted_from_local.has_value()) << c.structure.ToString();
    EXPECT_NEAR(c.E0.value, r.E0_interval.second, 1e-6) << c.structure.ToString();
    EXPECT_NEAR(c.cost, w.cost, 1e-9 * w.cost) << c.structure.ToString();
  }
  EXPECT_EQ(singular, 6u);
}

// With every structure searched the singular families are fitted locally
// again: from the midpoint they stop at the interior minimum, are started
// again from {1,uc,0}'s global E0 and reach the bound too, and say so.
TEST(GlobalEnergyFit, SearchedFamiliesAreStartedAgainFromTheGlobalEnergy) {
  FitSpec spec = DefaultSpec(kSource + "/records/rio2016_men_freestyle_lcm.csv");
  spec.residual = ResidualKind::kAbsolute;
  SolverOptions search;
  search.search_every_structure = true;
  const FitResult r = Calibrate(spec, ReadRecords(spec.records_path), search);
  const CandidateFit& w = r.winner();
  ASSERT_EQ(w.structure, CruiseGlide());
  std::size_t singular = 0;
  for (const CandidateFit& c : r.candidates) {
    if (c.search || c.structure.ToString().find("uc") == std::string::npos) continue;
    ++singular;
    ASSERT_TRUE(c.restarted_from_local.has_value()) << c.structure.ToString();
    EXPECT_NEAR(*c.restarted_from_local, 210.6889, 5e-5) << c.structure.ToString();
    EXPECT_NEAR(c.E0.value, r.E0_interval.second, 1e-6) << c.structure.ToString();
    EXPECT_NEAR(c.cost, w.cost, 1e-6 * w.cost) << c.structure.ToString();
  }
  EXPECT_EQ(singular, 5u);
  const std::vector<std::string> notes = Stage2Notes(r);
  ASSERT_EQ(notes.size(), 3u);
  EXPECT_NE(notes[2].find("started again from the global E0"), std::string::npos) << notes[2];
  EXPECT_NE(notes[2].find("{1,uc,1,0} (from 210.6889)"), std::string::npos) << notes[2];
}

// Absolute residuals do not run onto the upper bound in general: Tokyo 2020
// men have an interior optimum, proved global.
TEST(GlobalEnergyFit, TokyoMenWithAbsoluteResidualsHaveAnInteriorOptimum) {
  const FitResult r = FitRecords("tokyo2020_men_freestyle_lcm.csv", ResidualKind::kAbsolute);
  ASSERT_TRUE(r.winner().search.has_value());
  EXPECT_TRUE(r.winner().search->certified());
  EXPECT_FALSE(r.winner().E0.on_upper_bound);
  EXPECT_FALSE(r.winner().E0.on_lower_bound);
  EXPECT_NEAR(r.model.E0, 213.30, 0.005);
  EXPECT_LT(r.model.E0, r.E0_interval.second - 1.0);
}

// The paper's fit: one minimum, proved, and the report says nothing more.
TEST(GlobalEnergyFit, ThePapersFitIsProvedGlobalAndUnchanged) {
  const FitSpec spec = ReadSpec(kSource + "/fits/wang2006.toml");
  const FitResult r = Calibrate(spec, ReadRecords(spec.records_path));
  const CandidateFit& w = r.winner();
  ASSERT_TRUE(w.search.has_value());
  EXPECT_FALSE(w.search->moved);
  EXPECT_TRUE(w.search->certified());
  EXPECT_TRUE(w.search->monotone);
  EXPECT_EQ(w.search->minima.size(), 1u);
  EXPECT_LE(w.search->bracket.first, r.model.E0);
  EXPECT_GE(w.search->bracket.second, r.model.E0);
  EXPECT_NEAR(r.model.E0, 176.3212, 5e-5);  // as the paper's reproduction prints it
  EXPECT_TRUE(Stage2Notes(r).empty());
  EXPECT_FALSE(GridDisagreement(r).has_value());
  // Every structure is solved exactly (placed, or at its bang-bang family's
  // Lagrange point), so every one has the global scan. The singular
  // families hold {1,uc,0}'s optimum at every E0: they share its fit, and
  // each fitted alone (the only candidate) lands on the same E0 and cost, at
  // the stop of its own Ceres run, with the same structures at the records.
  const CandidateFit* cruise_glide = nullptr;
  for (const CandidateFit& c : r.candidates) {
    EXPECT_TRUE(c.search.has_value()) << c.structure.ToString();
    if (c.structure == CruiseGlide()) cruise_glide = &c;
  }
  ASSERT_NE(cruise_glide, nullptr);
  EXPECT_FALSE(cruise_glide->shares_fit_of.has_value());
  int shared = 0;
  for (const CandidateFit& c : r.candidates) {
    if (!SwimsTheGlobalOptimum(c.structure) || c.structure == CruiseGlide()) {
      EXPECT_FALSE(c.shares_fit_of.has_value()) << c.structure.ToString();
      continue;
    }
    ++shared;
    ASSERT_TRUE(c.shares_fit_of.has_value()) << c.structure.ToString();
    EXPECT_EQ(*c.shares_fit_of, CruiseGlide());
    FitSpec alone_spec = spec;
    alone_spec.candidates = {c.structure};
    alone_spec.grid_step.reset();
    const FitResult alone = Calibrate(alone_spec, ReadRecords(spec.records_path));
    ASSERT_EQ(alone.candidates.size(), 1u);
    const CandidateFit& own = alone.candidates[0];
    EXPECT_FALSE(own.shares_fit_of.has_value());
    EXPECT_NEAR(own.E0.value, c.E0.value, 1e-6);
    EXPECT_NEAR(own.cost, c.cost, 1e-12 * c.cost);
    EXPECT_EQ(own.effective, c.effective) << c.structure.ToString();
  }
  EXPECT_EQ(shared, 5);
  // The same fit with every structure searched (each candidate then fitted
  // locally) gives every candidate's E0 and cost to the precision the
  // report prints, and the same structures at the records. The bang-bang
  // searches stop short of their family's optimum, never beyond it.
  SolverOptions search;
  search.search_every_structure = true;
  const FitResult searched = Calibrate(spec, ReadRecords(spec.records_path), search);
  ASSERT_EQ(searched.candidates.size(), r.candidates.size());
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    const CandidateFit& c = r.candidates[i];
    const CandidateFit& s = searched.candidates[i];
    SCOPED_TRACE(c.structure.ToString());
    EXPECT_NEAR(s.E0.value, c.E0.value, 1e-6);
    if (SwimsTheGlobalOptimum(c.structure)) {
      EXPECT_NEAR(s.cost, c.cost, 1e-12 * c.cost);
    } else {
      EXPECT_GE(s.cost, c.cost - 1e-14 * c.cost);
      EXPECT_NEAR(s.cost, c.cost, 1e-10 * c.cost);
    }
    EXPECT_EQ(s.effective, c.effective);
    EXPECT_FALSE(s.shares_fit_of.has_value());  // searched, each is its own fit
  }
  EXPECT_EQ(searched.best, r.best);
}

// The time residual on the upper bound: the report says which record's time
// stops depending on E0, and where.
TEST(GlobalEnergyFit, TheTimeResidualsFlatPartIsNamed) {
  const FitResult r = FitRecords("rio2016_men_freestyle_lcm.csv", ResidualKind::kTime);
  ASSERT_TRUE(r.winner().E0.on_upper_bound);
  const std::vector<std::string> notes = Stage2Notes(r);
  ASSERT_EQ(notes.size(), 1u);
  const double flat = r.model.b * 100.0;
  EXPECT_LT(flat, r.E0_interval.second);
  EXPECT_NE(notes[0].find(fmt::format("b x 100 m = {:.4f} J/kg", flat)), std::string::npos)
      << notes[0];
  // Above that E0 the 100 m record's minimum time is the full-thrust time.
  const ModelParameters above{r.model.a, r.model.b, flat + 1.0};
  const ModelParameters further{r.model.a, r.model.b, flat + 5.0};
  EXPECT_NEAR(MinimumTime(CruiseGlide(), above, 100.0), MinimumTime(CruiseGlide(), further, 100.0),
              1e-9);
}

TEST(GlobalEnergyFit, AGridFarFromTheContinuousFitIsNamed) {
  const FitSpec spec = ReadSpec(kSource + "/fits/wang2006.toml");
  FitResult r = Calibrate(spec, ReadRecords(spec.records_path));
  ASSERT_TRUE(r.grid.has_value());
  EXPECT_FALSE(GridDisagreement(r).has_value());
  r.grid->E0 = 170.0;  // six steps away
  const auto note = GridDisagreement(r);
  ASSERT_TRUE(note.has_value());
  EXPECT_NE(note->find("E0 = 170 J/kg"), std::string::npos) << *note;
  EXPECT_NE(note->find("176.3212"), std::string::npos) << *note;
}

}  // namespace
}  // namespace test_energy_scan
}  // namespace swimfit
