// Uncertainty: the platform-independent random variates, the summaries, the
// Monte Carlo (reproducible, intervals of the size the sensitivities predict)
// and the sweep of b and E0* against the drag a.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/random.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/uncertainty/drag_sweep.hpp"
#include "swimfit/uncertainty/monte_carlo.hpp"

namespace swimfit {
namespace test_uncertainty {
namespace {

using namespace testing_support;

const std::string kSource = SWIMFIT_SOURCE_DIR;
const std::string kSydney = kSource + "/records/sydney2000_men_freestyle_lcm.csv";

FitSpec CruiseGlideSpec() {
  FitSpec spec = DefaultSpec(kSydney);
  spec.candidates = {CruiseGlide()};
  return spec;
}

TEST(Random, SameSeedSameNumbersAndTheRightMoments) {
  std::mt19937_64 a(42), b(42), c(43);
  EXPECT_EQ(Uniform01(a), Uniform01(b));
  EXPECT_NE(Uniform01(a), Uniform01(c));
  // The first output of mt19937_64 seeded with 42 is fixed by the standard,
  // so this value is the same on every platform.
  std::mt19937_64 d(42);
  EXPECT_EQ(Uniform01(d), static_cast<double>(std::mt19937_64(42)() >> 11) * 0x1.0p-53);
  std::mt19937_64 rng(1);
  double sum = 0, sum2 = 0, usum = 0;
  constexpr int kN = 40000;
  for (int i = 0; i < kN; ++i) {
    const double z = StandardNormal(rng);
    sum += z;
    sum2 += z * z;
    const double u = Uniform(rng, -1.0, 1.0);
    ASSERT_GE(u, -1.0);
    ASSERT_LT(u, 1.0);
    usum += u * u;
  }
  // Standard errors: 1/sqrt(N) = 0.005 for the mean, sqrt(2/N) = 0.007 for
  // the variance, 0.0015 for E[u^2] = 1/3.
  EXPECT_NEAR(sum / kN, 0.0, 0.02);
  EXPECT_NEAR(sum2 / kN, 1.0, 0.03);
  EXPECT_NEAR(usum / kN, 1.0 / 3.0, 0.006);
  EXPECT_NE(MixSeed(1, 0), MixSeed(1, 1));
}

TEST(Summarize, PercentilesByLinearInterpolation) {
  std::vector<double> v;
  for (int i = 101; i >= 1; --i) v.push_back(i);  // unsorted on purpose
  const Distribution d = Summarize(v);
  EXPECT_EQ(d.n, 101u);
  EXPECT_DOUBLE_EQ(d.mean, 51.0);
  EXPECT_DOUBLE_EQ(d.p50, 51.0);
  EXPECT_DOUBLE_EQ(d.p2_5, 3.5);  // 0.025*100 = 2.5 -> between 3 and 4
  EXPECT_DOUBLE_EQ(d.p97_5, 98.5);
  EXPECT_NEAR(d.std, std::sqrt(101.0 * 102.0 / 12.0), 1e-9);  // n(n+1)/12 for 1..n
  EXPECT_TRUE(std::isnan(Summarize({}).p50));
}

TEST(MonteCarlo, ReproducibleWhateverTheThreads) {
  const RecordSet records = ReadRecords(kSydney);
  MonteCarloOptions o;
  o.samples = 24;
  o.drag_rel_sigma = 0.1;
  o.threads = 1;
  const MonteCarloResult one = RunMonteCarlo(CruiseGlideSpec(), records, o);
  o.threads = 2;
  const MonteCarloResult two = RunMonteCarlo(CruiseGlideSpec(), records, o);
  EXPECT_EQ(one.b.p50, two.b.p50);
  EXPECT_EQ(one.E0.std, two.E0.std);
  EXPECT_EQ(MonteCarloJson(one), MonteCarloJson(two));
  o.seed += 1;
  const MonteCarloResult other = RunMonteCarlo(CruiseGlideSpec(), records, o);
  EXPECT_NE(one.b.p50, other.b.p50);
}

// d(b)/d(T50) of stage 1, by central differences: full thrust must swim 50 m.
double SprintSensitivity(const RecordSet& records, const FitSpec& spec) {
  RecordSet plus = records, minus = records;
  plus.records[0].time_s += 1e-3;
  minus.records[0].time_s -= 1e-3;
  return (Calibrate(spec, plus).model.b - Calibrate(spec, minus).model.b) / 2e-3;
}

TEST(MonteCarlo, IntervalsHaveThePredictedWidth) {
  // b depends on the 50 m time alone, so its spread is |db/dT50| times the
  // spread of the time noise: h/sqrt(3) for uniform +-h, sigma for Gaussian.
  // With 300 samples the sample std is within ~4 % (1/sqrt(2N)); 15 % allowed.
  const RecordSet records = ReadRecords(kSydney);
  const FitSpec spec = CruiseGlideSpec();
  const double slope = std::abs(SprintSensitivity(records, spec));
  const double nominal_b = Calibrate(spec, records).model.b;
  MonteCarloOptions o;
  o.samples = 300;
  o.threads = 0;
  const MonteCarloResult uniform = RunMonteCarlo(spec, records, o);
  EXPECT_EQ(uniform.failed, 0u) << uniform.first_failure;
  EXPECT_NEAR(uniform.b.std, slope * 0.005 / std::sqrt(3.0), 0.15 * slope * 0.005 / std::sqrt(3.0));
  // Uniform noise is bounded: no sample leaves the linear bound.
  EXPECT_LE(uniform.b.p97_5 - nominal_b, 1.05 * slope * 0.005);
  EXPECT_LT(uniform.b.p2_5, nominal_b);
  EXPECT_GT(uniform.b.p97_5, nominal_b);
  EXPECT_LT(uniform.E0.p2_5, uniform.E0.p50);
  EXPECT_LT(uniform.E0.p50, uniform.E0.p97_5);
  ASSERT_EQ(uniform.predicted_time.size(), 3u);
  // The 50 m is fitted exactly by stage 1: its predicted time is the record's
  // perturbed time, so it spreads like the noise itself.
  EXPECT_NEAR(uniform.predicted_time[0].std, 0.005 / std::sqrt(3.0), 0.15 * 0.005 / std::sqrt(3.0));
  EXPECT_EQ(uniform.winners.front().first, "1,uc,0");

  o.time_sigma = 0.02;
  const MonteCarloResult gauss = RunMonteCarlo(spec, records, o);
  EXPECT_NEAR(gauss.b.std, slope * 0.02, 0.15 * slope * 0.02);
}

TEST(MonteCarlo, DragUncertaintyPropagates) {
  const RecordSet records = ReadRecords(kSydney);
  MonteCarloOptions o;
  o.samples = 200;
  o.threads = 0;
  o.time_half_width = 0.0;
  o.drag_rel_sigma = 0.1;
  const MonteCarloResult mc = RunMonteCarlo(CruiseGlideSpec(), records, o);
  EXPECT_NEAR(mc.a.std, 0.032, 0.15 * 0.032);
  EXPECT_NEAR(mc.a.mean, 0.32, 3 * 0.032 / std::sqrt(200.0));
  // b grows almost in proportion to a (drag_sweep.hpp): its relative spread
  // is close to a's, and far more than timing noise gives (5e-4).
  EXPECT_GT(mc.b.std / mc.b.mean, 0.05);
  EXPECT_LT(mc.b.std / mc.b.mean, 0.1);
  MonteCarloOptions none;
  none.samples = 0;
  EXPECT_THROW(RunMonteCarlo(CruiseGlideSpec(), records, none), std::invalid_argument);
}

TEST(DragSweep, BAndE0GrowWithDrag) {
  const RecordSet records = ReadRecords(kSydney);
  const FitSpec spec = CruiseGlideSpec();
  const std::vector<double> grid = DragGrid(0.25, 0.50, 0.05);
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_DOUBLE_EQ(grid.back(), 0.50);
  const auto points = SweepDrag(spec, records, grid, {}, 2);
  ASSERT_EQ(points.size(), grid.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_TRUE(points[i].ok) << points[i].reason;
    // b = a*Ve^2 with Ve = (D + ln2/a)/T roughly: b/a changes slowly.
    if (i > 0) {
      EXPECT_GT(points[i].fit.b, points[i - 1].fit.b);
      EXPECT_GT(points[i].fit.E0, points[i - 1].fit.E0);
      EXPECT_LT(points[i].fit.Ve, points[i - 1].fit.Ve);
    }
    EXPECT_NEAR(points[i].fit.Ve, std::sqrt(points[i].fit.b / points[i].a), 1e-12);
  }
  // At the paper's a the sweep is the plain fit, lean as the sweep's own,
  // and the full fit to its convergence: Ceres stops 2e-10 of E0 short on
  // these records (CertifiedEnergyFit tests).
  const auto at032 = SweepDrag(spec, records, {0.32});
  EXPECT_NEAR(at032[0].fit.b, 1.8024826, 1e-6);
  EXPECT_EQ(at032[0].fit.E0, Calibrate(spec, records, {}, Detail::kLean).model.E0);
  const double full = Calibrate(spec, records).model.E0;
  EXPECT_NEAR(at032[0].fit.E0, full, 1e-9 * full);
  EXPECT_EQ(ParseDragGrid("0.25:0.5:0.01").size(), 26u);
  EXPECT_THROW(ParseDragGrid("0.25:0.5"), std::invalid_argument);
  EXPECT_THROW(ParseDragGrid("0.5:0.25:0.01"), std::invalid_argument);
  EXPECT_THROW(ParseDragGrid("a:0.5:0.01"), std::invalid_argument);
}

// Runs `swimfit ARGS` in the repository root; stdout into `out`.
int RunCli(const std::string& args, std::string* out) {
  const RunResult r = RunCliLine(args);
  *out = r.out;
  return r.exit_code;
}

TEST(UncertaintyCli, FitWithMonteCarloAndSweep) {
  std::string out;
  ASSERT_EQ(RunCli("fit --records records/sydney2000_men_freestyle_lcm.csv --json "
                   "--monte-carlo 16 --seed 5 --drag-rel-sigma 0.05 --sweep-drag 0.30:0.34:0.02",
                   &out),
            kExitOk)
      << out;
  const auto j = nlohmann::json::parse(out);
  ASSERT_TRUE(j.contains("monte_carlo"));
  EXPECT_EQ(j["monte_carlo"]["samples"], 16);
  EXPECT_EQ(j["monte_carlo"]["seed"], 5);
  ASSERT_EQ(j["drag_sweep"].size(), 3u);
  EXPECT_TRUE(j.contains("model"));  // the fit's own JSON is all still there
  ASSERT_EQ(RunCli("fit fits/wang2006.toml --monte-carlo 8", &out), kExitOk);
  EXPECT_NE(out.find("Monte Carlo uncertainty (times uniform +-0.005 s"), std::string::npos) << out;
  EXPECT_EQ(RunCli("fit fits/wang2006.toml --time-sigma 0.01", &out), kExitUsage);
  EXPECT_EQ(RunCli("fit fits/wang2006.toml --monte-carlo 8 --time-sigma -1", &out), kExitUsage);
  EXPECT_EQ(RunCli("fit fits/wang2006.toml --sweep-drag 0.3", &out), kExitUsage);
}

}  // namespace
}  // namespace test_uncertainty
}  // namespace swimfit
