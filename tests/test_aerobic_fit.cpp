// The joint calibration of the aerobic model (calibration/aerobic_fit.hpp):
// it recovers a known swimmer from her exact times, says when the records
// cannot identify sigma, and its out-of-sample error on the world records
// is measured here (the test fails if it moves).
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "support.hpp"
#include "swimfit/calibration/aerobic_fit.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/control/race.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/planning/aerobic_plan.hpp"
#include "swimfit/planning/compare_splits.hpp"
#include "swimfit/planning/plan.hpp"

namespace swimfit {
namespace test_aerobic_fit {
namespace {

RecordSet Synthetic(const AerobicParameters& truth, const std::vector<double>& distances) {
  RecordSet set;
  set.path = "synthetic.csv";
  int line = 2;
  for (double d : distances) {
    Record r;
    r.distance_m = d;
    r.time_s = AerobicMinimumTime(truth, d);
    r.line = line++;
    set.records.push_back(r);
  }
  return set;
}

bool HasWarning(const AerobicFitResult& fit, const std::string& code) {
  return std::any_of(fit.warnings.begin(), fit.warnings.end(),
                     [&](const FitWarning& w) { return w.code == code; });
}

// Exact races of the turns model in both pools, 50 to 800 m, sorted by
// distance; with `dive` through that start, and the long-course 200 m with
// its splits at every wall when `splits`.
RecordSet BothPools(const AerobicParameters& truth, double gain,
                    const std::optional<RaceStart>& dive = std::nullopt, bool splits = false) {
  RecordSet set;
  set.path = "both_pools.csv";
  for (const char* pool : {"LCM", "SCM"}) {
    const double L = *PoolLengthMetres(pool);
    const RaceGeometry g = TurnsGeometry(L, gain, dive);
    for (double d : {50.0, 100.0, 200.0, 400.0, 800.0}) {
      Record r;
      r.distance_m = d;
      r.time_s = RaceMinimumTime(truth, g, d);
      r.pool = pool;
      r.line = static_cast<int>(set.records.size()) + 2;
      if (splits && d == 200.0 && L == 50.0) {
        const AerobicSolution free = SolveRace(truth, g, d, r.time_s);
        for (double at : {50.0, 100.0, 150.0}) {
          r.splits_s.push_back(RaceTimeAtDistance(truth, g, d, free, at));
        }
        r.splits_s.push_back(r.time_s);
      }
      set.records.push_back(r);
    }
  }
  std::stable_sort(set.records.begin(), set.records.end(),
                   [](const Record& x, const Record& y) { return x.distance_m < y.distance_m; });
  return set;
}

// A fit of a swimmer's exact times: her parameters to 1e-6, her times to
// 1e-6 s, the 50 m at full thrust and each longer race of `structure`.
void ExpectRecovers(const AerobicFitResult& fit, const AerobicParameters& truth,
                    const std::string& structure) {
  EXPECT_NEAR(fit.model.b, truth.b, 1e-6 * truth.b);
  EXPECT_NEAR(fit.model.E0, truth.E0, 1e-6 * truth.E0);
  EXPECT_NEAR(fit.model.sigma, truth.sigma, 1e-6 * truth.sigma);
  EXPECT_LT(fit.cost, 1e-20);
  for (const auto& r : fit.records) {
    EXPECT_NEAR(r.predicted_time, r.time_s, 1e-6) << r.distance_m << " m";
    EXPECT_EQ(r.structure, r.distance_m == 50.0 ? "1" : structure) << r.distance_m << " m";
  }
}

TEST(AerobicFit, RecoversAKnownSwimmerFromHerExactTimes) {
  const AerobicParameters truth{0.32, 1.9, 90.0, 1.4};
  const AerobicFitResult fit =
      FitAerobic(Synthetic(truth, {50, 100, 200, 400, 800, 1500}), AerobicFitOptions{});
  EXPECT_TRUE(fit.sigma_fitted);
  ExpectRecovers(fit, truth, "1,uc,B");
  EXPECT_FALSE(HasWarning(fit, "sigma-not-identified"));
  EXPECT_FALSE(HasWarning(fit, "record-misfit"));
}

// The Gauss-Newton step at a fit, from each record's global optimum
// (SolveRace, in the fit's geometry of the record) and its exact Jacobian
// (Jets through RaceDistance; each wall adds the turn gain to the race),
// with the drag prior's row when a was fitted, relative to each fitted
// parameter (b, E0, then sigma, a and the gain when fitted): how far the fit
// stopped from the least-squares minimum, to first order.
std::vector<double> GaussNewtonStepLeft(const RecordSet& set, const AerobicFitResult& fit) {
  using J = ceres::Jet<double, 4>;
  const AerobicParameters& p = fit.model;
  std::vector<double> values = {p.b, p.E0};
  if (fit.sigma_fitted) values.push_back(p.sigma);
  if (fit.drag_fitted) values.push_back(p.a);
  if (fit.turn_gain_fitted) values.push_back(*fit.turn_gain);
  const auto n = static_cast<Eigen::Index>(set.records.size());
  const Eigen::Index m = n + (fit.drag_fitted ? 1 : 0);
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(m, static_cast<Eigen::Index>(values.size()));
  Eigen::VectorXd r(m);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Record& record = set.records[static_cast<std::size_t>(i)];
    const RaceGeometry& g = fit.geometries[static_cast<std::size_t>(i)];
    const AerobicSolution s = SolveRace(p, g, record.distance_m, record.time_s);
    const J D = RaceDistance<J>(g, record.distance_m, s, J(p.a, 3), J(p.b, 0), J(p.E0, 1),
                                J(p.sigma, 2), J(record.time_s));
    r[i] = (D.a - record.distance_m) / record.distance_m;
    Eigen::Index c = 0;
    for (int k = 0; k < 4; ++k) {
      if ((k == 2 && !fit.sigma_fitted) || (k == 3 && !fit.drag_fitted)) continue;
      jacobian(i, c++) = D.v[k] / record.distance_m;
    }
    if (fit.turn_gain_fitted) jacobian(i, c) = TurnCount(g, record.distance_m) / record.distance_m;
  }
  if (fit.drag_fitted) {
    const double weight = fit.record_sd / *fit.drag_prior_sd;
    r[n] = weight * (p.a - fit.drag_prior_mean);
    jacobian(n, fit.sigma_fitted ? 3 : 2) = weight;
  }
  const Eigen::VectorXd step = jacobian.colPivHouseholderQr().solve(-r);
  std::vector<double> left;
  for (std::size_t k = 0; k < values.size(); ++k) {
    left.push_back(std::abs(step[static_cast<Eigen::Index>(k)] / values[k]));
  }
  return left;
}

TEST(AerobicFit, EndsAtTheLeastSquaresMinimum) {
  // Levenberg-Marquardt, accepting or rejecting its steps on the cost, can
  // stop 2e-9 of E0 short of the minimum on these records (the women's with
  // turns): the fit's Gauss-Newton steps on the gradient must take it to the
  // residuals' rounding, with a and the turn gain among the parameters too.
  const auto expect_at_minimum = [](const RecordSet& set, const AerobicFitOptions& options,
                                    const std::string& what) {
    const AerobicFitResult fit = FitAerobic(set, options);
    const std::vector<double> left = GaussNewtonStepLeft(set, fit);
    for (std::size_t k = 0; k < left.size(); ++k) {
      EXPECT_LT(left[k], 1e-10) << what << ", parameter " << k << " (" << fit.termination << ")";
    }
    return fit;
  };
  for (const char* sex : {"men", "women"}) {
    const RecordSet set = ReadRecords(std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_" + sex +
                                      "_freestyle_lcm.csv");
    for (bool turns : {false, true}) {
      AerobicFitOptions options;
      if (turns) options.turn_gain = kDefaultTurnGain;
      const AerobicFitResult fit = expect_at_minimum(
          set, options, std::string(sex) + (turns ? " with turns" : " from rest"));
      EXPECT_TRUE(fit.sigma_fitted);
    }
  }
  const RecordSet men =
      ReadRecords(std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_men_freestyle_lcm.csv");
  AerobicFitOptions drag;
  drag.drag_prior_sd = 0.05;
  const AerobicFitResult with_drag = expect_at_minimum(men, drag, "men, a with a prior");
  EXPECT_TRUE(with_drag.drag_fitted);
  EXPECT_NE(with_drag.termination.find("Gauss-Newton"), std::string::npos) << with_drag.termination;
  AerobicFitOptions gain;
  gain.turn_gain = kDefaultTurnGain;
  gain.fit_turn_gain = true;
  const AerobicFitResult with_gain =
      expect_at_minimum(BothPools({0.32, 1.6, 60.0, 1.2}, 1.2), gain, "both pools, the gain");
  EXPECT_TRUE(with_gain.turn_gain_fitted);
}

// Noisy records of random swimmers, each at four to six distances from 50
// to 1500 m with one of 400 m or more. The least squares has local minima
// far from the swimmer (b 2.39 N/kg and E0 53 J/kg beside b 1.90 and E0
// 114, each the end of some start): a fit is global only if no local
// minimum it ends in costs more than the parameters that made the records.
// (From the energy balance's start alone, 13 of 320 such fits ended above
// them, and one of these 60.) The draws are the generator's own bits, not a std distribution, so
// that the swimmers are the same with every standard library.
TEST(AerobicFit, NoFitEndsAboveTheSwimmerWhoSwamTheRecords) {
  std::mt19937_64 bits(20261222);
  const auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(bits() >> 11) * 0x1.0p-53;
  };
  const double distances[] = {50, 100, 200, 400, 800, 1500};
  int fits = 0;
  while (fits < 60) {
    const AerobicParameters truth{0.32, uniform(1.0, 2.6), uniform(20.0, 180.0), uniform(0.3, 2.5)};
    const double noise = uniform(0.002, 0.017);  // the largest relative time error
    RecordSet set;
    set.path = "synthetic.csv";
    bool long_race = false;
    for (double d : distances) {
      if (uniform(0.0, 1.0) < 0.3) continue;
      Record r;
      r.distance_m = d;
      r.time_s = AerobicMinimumTime(truth, d) * (1.0 + uniform(-noise, noise));
      r.line = static_cast<int>(set.records.size()) + 2;
      set.records.push_back(r);
      long_race = long_race || d >= 400.0;
    }
    if (set.records.size() < 4 || !long_race) continue;
    ++fits;
    const AerobicFitResult fit = FitAerobic(set, AerobicFitOptions{});
    double cost_of_truth = 0.0;
    for (std::size_t i = 0; i < set.records.size(); ++i) {
      const Record& r = set.records[i];
      const RaceGeometry& g = fit.geometries[i];
      const AerobicSolution s = SolveRace(truth, g, r.distance_m, r.time_s);
      const double D = RaceDistance<double>(g, r.distance_m, s, truth.a, truth.b, truth.E0,
                                            truth.sigma, r.time_s);
      const double residual = (D - r.distance_m) / r.distance_m;
      cost_of_truth += 0.5 * residual * residual;
    }
    EXPECT_LE(fit.cost, cost_of_truth * (1.0 + 1e-9) + 1e-24)
        << "swimmer " << fits << ": b " << truth.b << ", E0 " << truth.E0 << ", sigma "
        << truth.sigma << ", " << set.records.size() << " records; the fit b " << fit.model.b
        << ", E0 " << fit.model.E0 << ", sigma " << fit.model.sigma;
  }
}

// Sprint records hold sigma at 0, and from a dive every race opens faster
// than its cruise: the family of glides first then reaches 1e300 s below
// s = 0 (a glide without a supply never slows to the steady speed 0). The
// fit recovers the sprinter who swam them, each race a glide to the cruise.
TEST(AerobicFit, RecoversASprinterFromADiveWithoutASupply) {
  const AerobicParameters truth{0.32, 1.5, 60.0, 0.0};
  const RaceStart dive{15.0, 5.5, 1.9};
  const RaceGeometry g = TurnsGeometry(50.0, kDefaultTurnGain, dive);
  RecordSet set;
  set.path = "sprinter.csv";
  for (double d : {50.0, 100.0, 200.0}) {
    Record r;
    r.distance_m = d;
    r.time_s = RaceMinimumTime(truth, g, d);
    r.pool = "LCM";
    r.line = static_cast<int>(set.records.size()) + 2;
    set.records.push_back(r);
  }
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  options.start = dive;
  const AerobicFitResult fit = FitAerobic(set, options);
  EXPECT_FALSE(fit.sigma_fitted);
  ExpectRecovers(fit, truth, "0,uc,0");
}

TEST(AerobicFit, SprintRecordsCannotIdentifySigma) {
  const AerobicParameters truth{0.32, 1.9, 90.0, 1.4};
  const RecordSet sprint = Synthetic(truth, {50, 100, 200});
  const AerobicFitResult held = FitAerobic(sprint, AerobicFitOptions{});
  EXPECT_FALSE(held.sigma_fitted);
  EXPECT_EQ(held.model.sigma, 0.0);
  EXPECT_TRUE(HasWarning(held, "sigma-not-identified"));
  // Held at the true value, the other two come back.
  AerobicFitOptions given;
  given.sigma = truth.sigma;
  const AerobicFitResult fit = FitAerobic(sprint, given);
  EXPECT_FALSE(fit.sigma_fitted);
  EXPECT_FALSE(HasWarning(fit, "sigma-not-identified"));
  EXPECT_EQ(fit.model.sigma, truth.sigma);
  EXPECT_NEAR(fit.model.b, truth.b, 1e-6 * truth.b);
  EXPECT_NEAR(fit.model.E0, truth.E0, 1e-6 * truth.E0);
}

TEST(AerobicFit, ThePapersRecordsAreMissedAndSaySo) {
  const RecordSet sydney =
      ReadRecords(std::string(SWIMFIT_SOURCE_DIR) + "/records/sydney2000_men_freestyle_lcm.csv");
  const AerobicFitResult fit = FitAerobic(sydney, AerobicFitOptions{});
  EXPECT_TRUE(HasWarning(fit, "sigma-not-identified"));
  EXPECT_TRUE(HasWarning(fit, "record-misfit"));
}

TEST(AerobicFit, OneRecordIsARecordsError) {
  RecordSet one = Synthetic({0.32, 1.9, 90.0, 1.4}, {100});
  try {
    FitAerobic(one, AerobicFitOptions{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRecords);
    EXPECT_EQ(e.file(), "synthetic.csv");
  }
}

// Leave one distance out on the long-course world records: 100, 200, 400 and
// 800 m, each predicted from the other five. Start from rest in the water, b
// is pinned by the 50 m, and the 100 m comes out too fast: out of sample the
// model loses to the steady energy balance (0.63 % / 0.38 %, test_baselines),
// as the brief's independent fit found (1.40 % / 0.68 %, max 2.4 %).
TEST(AerobicFit, LeaveOneDistanceOutOnTheWorldRecords) {
  // From rest, and with the turns of the 50 m pool (kDefaultTurnGain a wall).
  // With the turns, the drag fitted too, with a prior of 0.32 +- 0.05 /m,
  // and with a wide one (+- 0.3), under which the fit of all six records
  // runs to a small a. What slows the model's opening helps it out of
  // sample: a small drag held (0.08 /m), a slower start section (15 m in
  // 7 s rather than the 5.5 s of race analysis, handing over at nine tenths
  // of the 50 m's mean speed).
  const struct {
    const char* sex;
    bool turns;
    double drag_prior_sd;     // 0: a held
    double rms, max;          // measured here (%)
    double a_all;             // measured here: a fitted to all six records (1/m)
    double a = 0.32;          // held, or the prior's mean
    double start_time = 0.0;  // s to 15 m; 0: from rest
  } kMeasured[] = {{"men", false, 0.0, 1.406, 2.375, 0.32},
                   {"women", false, 0.0, 0.693, 1.075, 0.32},
                   {"men", true, 0.0, 1.168, 1.888, 0.32},
                   {"women", true, 0.0, 0.527, 0.755, 0.32},
                   {"men", true, 0.05, 1.168, 1.888, 0.3178},
                   {"women", true, 0.05, 0.526, 0.754, 0.3174},
                   {"men", true, 0.3, 1.208, 1.894, 0.0662},
                   {"men", true, 0.0, 0.750, 0.908, 0.08, 0.08},
                   {"women", true, 0.0, 0.360, 0.623, 0.08, 0.08},
                   {"men", true, 0.0, 1.878, 3.299, 0.32, 0.32, 5.5},
                   {"men", true, 0.0, 1.432, 2.424, 0.32, 0.32, 7.0}};
  for (const auto& m : kMeasured) {
    SCOPED_TRACE(std::string(m.sex) + (m.turns ? " with turns" : " from rest") +
                 (m.drag_prior_sd > 0.0 ? ", a fitted" : "") + ", a " + std::to_string(m.a) +
                 ", start " + std::to_string(m.start_time));
    const RecordSet wr = ReadRecords(std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_" + m.sex +
                                     "_freestyle_lcm.csv");
    AerobicFitOptions options;
    options.a = m.a;
    if (m.turns) options.turn_gain = kDefaultTurnGain;
    if (m.drag_prior_sd > 0.0) options.drag_prior_sd = m.drag_prior_sd;
    if (m.start_time > 0.0) {
      const Record& fifty = wr.records.front();
      options.start = RaceStart{15.0, m.start_time, 0.9 * fifty.distance_m / fifty.time_s};
    }
    double sum = 0.0, max = 0.0;
    int n = 0;
    for (double held : {100.0, 200.0, 400.0, 800.0}) {
      RecordSet rest = wr;
      rest.records.clear();
      double actual = 0.0;
      for (const auto& r : wr.records) {
        if (r.distance_m == held) {
          actual = r.time_s;
        } else {
          rest.records.push_back(r);
        }
      }
      const AerobicFitResult fit = FitAerobic(rest, options);
      if (m.drag_prior_sd == 0.3 && held == 100.0) {
        // Without the 100 m nothing pulls a down (measured here).
        std::printf("[aerobic model] %s without the 100 m: a = %.4f /m\n", m.sex, fit.model.a);
        EXPECT_NEAR(fit.model.a, 0.3254, 5e-5);
      }
      const RaceGeometry geometry =
          m.turns ? TurnsGeometry(50.0, kDefaultTurnGain, options.start) : RaceGeometry{};
      const double e = 100.0 * (RaceMinimumTime(fit.model, geometry, held) - actual) / actual;
      sum += e * e;
      max = std::max(max, std::abs(e));
      ++n;
    }
    const double rms = std::sqrt(sum / n);
    const double a_all = FitAerobic(wr, options).model.a;
    std::printf("[aerobic model] %s: a = %.4f /m fitted to all six\n", m.sex, a_all);
    EXPECT_NEAR(a_all, m.a_all, 5e-5);
    std::printf("[aerobic model%s%s] %s: leave-one-out RMS %.3f %% (max %.3f %%)\n",
                m.turns ? " with turns" : "", m.drag_prior_sd > 0.0 ? ", a fitted" : "", m.sex, rms,
                max);
    EXPECT_NEAR(rms, m.rms, 0.005);
    EXPECT_NEAR(max, m.max, 0.005);
  }
  // The men's records of 2009 (200 and 800 m, swum in the polyurethane
  // suits) are the ones the turns model is slower than; it is faster than
  // the later ones (100, 400, 1500 m). The 2009 50 m it meets (it sets b).
  AerobicFitOptions turns;
  turns.turn_gain = kDefaultTurnGain;
  const AerobicFitResult men = FitAerobic(
      ReadRecords(std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_men_freestyle_lcm.csv"),
      turns);
  EXPECT_NEAR(100.0 * men.records[2].time_error, 0.83, 0.005);  // 200 m
  EXPECT_NEAR(100.0 * men.records[4].time_error, 0.47, 0.005);  // 800 m
  EXPECT_NEAR(100.0 * men.rms_time_error, 0.50, 0.005);
  for (const AerobicRecordFit& r : men.records) {
    SCOPED_TRACE(r.label);
    if (r.distance_m == 50.0) {
      EXPECT_LT(std::abs(r.time_error * r.time_s), 1e-3);  // met to the thousandth
    } else {
      EXPECT_EQ(r.time_error > 0.0, r.distance_m == 200.0 || r.distance_m == 800.0);
    }
  }
}

// The drag's derivative, which a fit of a needs, is the envelope theorem's
// as for b, E0 and sigma: the Jet through the solved optimum against central
// differences of the optimum solved again at a +- h, over the structures
// {1} (a sprint), {1,uc,B} and a start faster than the cruise.
TEST(AerobicFit, TheDragDerivativeIsExact) {
  const AerobicParameters p{0.32, 1.9, 80.0, 1.4};
  const double Tc = AerobicCriticalTime(p);
  const struct {
    RaceGeometry geometry;
    double distance, time;
    const char* structure;  // of the free swimming's optimum
  } kRaces[] = {
      {RaceGeometry{}, 25.0, 12.0, "1"},
      {RaceGeometry{}, 400.0, 225.0, "1,uc,B"},
      // Just past the critical time: {1,B}, its first arc carried by
      // the implicit-function step rather than held.
      {RaceGeometry{}, 100.0, Tc + 0.05, "1,B"},
      {TurnsGeometry(50.0, kDefaultTurnGain), 200.0, 103.0, "1,uc,B"},
      {TurnsGeometry(25.0, kDefaultTurnGain, RaceStart{15.0, 5.5, 2.3}), 100.0, 47.0, "0,uc,B"}};
  for (const auto& race : kRaces) {
    SCOPED_TRACE(race.structure);
    const auto D = [&](double a) {
      AerobicParameters q = p;
      q.a = a;
      const AerobicSolution s = SolveRace(q, race.geometry, race.distance, race.time);
      return RaceDistance<double>(race.geometry, race.distance, s, a, q.b, q.E0, q.sigma,
                                  race.time);
    };
    using J = ceres::Jet<double, 1>;
    const AerobicSolution s = SolveRace(p, race.geometry, race.distance, race.time);
    EXPECT_EQ(s.structure, race.structure);
    const J jet = RaceDistance<J>(race.geometry, race.distance, s, J(p.a, 0), J(p.b), J(p.E0),
                                  J(p.sigma), J(race.time));
    const double h = 1e-6;
    const double central = (D(p.a + h) - D(p.a - h)) / (2.0 * h);
    EXPECT_NEAR(jet.a, D(p.a), 1e-9);
    EXPECT_NEAR(jet.v[0], central, 1e-5 * std::abs(central));
  }
}

// Exact times of a swimmer whose drag is 0.40 /m, fitted with the prior
// centred on 0.32: the posterior mode moves towards 0.40 and costs less than
// either end (a held at the prior's mean, or the truth against the prior);
// a narrow prior holds a at its mean and says the records did not inform it.
TEST(AerobicFit, TheDragPriorIsWeighedAgainstTheRecords) {
  const AerobicParameters truth{0.40, 2.4, 100.0, 1.6};
  const RecordSet set = Synthetic(truth, {50, 100, 200, 400, 800, 1500});
  AerobicFitOptions held;
  const AerobicFitResult at_mean = FitAerobic(set, held);
  AerobicFitOptions wide = held;
  wide.drag_prior_sd = 0.2;
  const AerobicFitResult fit = FitAerobic(set, wide);
  ASSERT_TRUE(fit.drag_fitted);
  EXPECT_GT(fit.record_sd, 0.0);
  EXPECT_GT(fit.model.a, 0.32);
  EXPECT_LT(fit.model.a, 0.40 + 1e-6);
  EXPECT_LT(fit.cost, at_mean.cost);  // the mean, with no prior cost, is a worse posterior
  const double w = fit.record_sd / 0.2;
  EXPECT_LT(fit.cost, 0.5 * w * w * 0.08 * 0.08);  // so is the truth, records exact
  ASSERT_TRUE(fit.drag_standard_error.has_value());
  EXPECT_LT(*fit.drag_standard_error, 0.2);
  std::printf("[drag prior] a = %.4f +- %.4f /m from a truth of 0.40, prior 0.32 +- 0.2\n",
              fit.model.a, *fit.drag_standard_error);

  // With the misfit as the records' scale, they pull a at most about
  // sqrt(n - p)/2 = 0.87 prior deviations, whatever the truth (a swimmer
  // whose drag is three times the prior's mean included). Records trusted
  // to 1e-4 of their distance pull it far beyond, and the fit says how far
  // from the prior it went.
  const RecordSet far = Synthetic({1.0, 6.0, 300.0, 5.0}, {50, 100, 200, 400, 800, 1500});
  AerobicFitOptions tight = held;
  tight.drag_prior_sd = 0.1;
  const AerobicFitResult bounded = FitAerobic(far, tight);
  EXPECT_LT((bounded.model.a - 0.32) / 0.1, std::sqrt(3.0) / 2.0);
  EXPECT_NEAR(bounded.model.a, 0.3887, 5e-4);  // measured here
  EXPECT_FALSE(bounded.record_sd_given);
  tight.record_sd = 1e-4;
  const AerobicFitResult pulled = FitAerobic(far, tight);
  std::printf(
      "[drag prior] truth 1.0, prior 0.32 +- 0.1: a = %.4f /m (misfit scale), %.4f /m "
      "(records to 1e-4)\n",
      bounded.model.a, pulled.model.a);
  EXPECT_TRUE(pulled.record_sd_given);
  EXPECT_EQ(pulled.record_sd, 1e-4);
  // Measured here: not all the way to 1.0, since b, E0 and sigma follow a
  // along a valley where exact records still fit to about 1e-4.
  EXPECT_NEAR(pulled.model.a, 0.6834, 5e-4);
  EXPECT_TRUE(HasWarning(pulled, "drag-far-from-prior"));
  EXPECT_FALSE(HasWarning(bounded, "drag-far-from-prior"));

  // The men's world records hardly inform a: the posterior is the prior
  // (0.32 +- 0.05). A wide prior lets a run to a fifth of it, which fits
  // the records better in sample (RMS 0.37 % against 0.50 %).
  const RecordSet men =
      ReadRecords(std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_men_freestyle_lcm.csv");
  AerobicFitOptions turns;
  turns.turn_gain = kDefaultTurnGain;
  turns.drag_prior_sd = 0.05;
  const AerobicFitResult wr = FitAerobic(men, turns);
  EXPECT_NEAR(wr.model.a, 0.318, 5e-4);
  EXPECT_NEAR(*wr.drag_standard_error, 0.050, 5e-4);
  EXPECT_TRUE(HasWarning(wr, "drag-not-identified"));
  turns.drag_prior_sd = 0.3;
  const AerobicFitResult wide_wr = FitAerobic(men, turns);
  EXPECT_NEAR(100.0 * wide_wr.rms_time_error, 0.37, 0.005);

  AerobicFitOptions narrow = held;
  narrow.drag_prior_sd = 0.001;
  const AerobicFitResult pinned = FitAerobic(set, narrow);
  EXPECT_NEAR(pinned.model.a, 0.32, 0.001);
  EXPECT_TRUE(HasWarning(pinned, "drag-not-identified"));
}

// A swimmer's exact times in both pools (the turns model, gain 1.2 m a
// wall): fitted from the default 1.8 m, the gain and the swimmer come back.
// From one pool the gain is not identified, and the fit says so.
TEST(AerobicFit, TheTurnGainFromBothPools) {
  const AerobicParameters truth{0.32, 1.6, 60.0, 1.2};
  const double gain = 1.2;
  const RecordSet both = BothPools(truth, gain);
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  options.fit_turn_gain = true;
  const AerobicFitResult fit = FitAerobic(both, options);
  ASSERT_TRUE(fit.turn_gain_fitted);
  EXPECT_NEAR(*fit.turn_gain, gain, 1e-6);
  EXPECT_NEAR(fit.model.b, truth.b, 1e-6 * truth.b);
  EXPECT_NEAR(fit.model.E0, truth.E0, 1e-6 * truth.E0);
  EXPECT_NEAR(fit.model.sigma, truth.sigma, 1e-6 * truth.sigma);
  EXPECT_FALSE(HasWarning(fit, "turn-gain-one-pool"));
  // Each record's geometry is the fitted one.
  for (const RaceGeometry& g : fit.geometries) EXPECT_EQ(g.turn_distance, *fit.turn_gain);

  RecordSet lcm = both;
  lcm.records.erase(std::remove_if(lcm.records.begin(), lcm.records.end(),
                                   [](const Record& r) { return r.pool == "SCM"; }),
                    lcm.records.end());
  EXPECT_TRUE(HasWarning(FitAerobic(lcm, options), "turn-gain-one-pool"));

  // The men's long-course world records: one pool, so the gain is not told
  // from the swimmer's speed (measured here: it runs to 8.2 m a wall and b
  // to its bound).
  const AerobicFitResult wr = FitAerobic(
      ReadRecords(std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_men_freestyle_lcm.csv"),
      options);
  std::printf("[turn gain] men's world records: %.3f +- %.3f m a wall, b = %.3f N/kg\n",
              *wr.turn_gain, *wr.turn_gain_standard_error, wr.model.b);
  EXPECT_NEAR(*wr.turn_gain, 8.212, 5e-4);
  EXPECT_NEAR(*wr.turn_gain_standard_error, 10.717, 5e-3);
  EXPECT_TRUE(HasWarning(wr, "turn-gain-one-pool"));
  EXPECT_TRUE(HasWarning(wr, "parameter-on-bound"));
  EXPECT_TRUE(std::any_of(wr.warnings.begin(), wr.warnings.end(), [](const FitWarning& w) {
    return w.code == "parameters-correlated" &&
           w.message.find("sigma and the turn gain") != std::string::npos;
  }));

  // A gain needs walls, and the turns model.
  RecordSet no_walls;
  no_walls.path = "no_walls.csv";
  for (double d : {25.0, 50.0}) {
    Record r;
    r.distance_m = d;
    r.time_s = RaceMinimumTime(truth, TurnsGeometry(50.0, gain), d);
    r.pool = "LCM";
    r.line = static_cast<int>(no_walls.records.size()) + 2;
    no_walls.records.push_back(r);
  }
  const auto message = [](const RecordSet& set, const AerobicFitOptions& o) {
    try {
      FitAerobic(set, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(no_walls, options).find("needs a record with a turn"), std::string::npos);
  AerobicFitOptions from_rest;
  from_rest.fit_turn_gain = true;
  EXPECT_NE(message(lcm, from_rest).find("fitting the turn gain goes with the turns model"),
            std::string::npos);
}

// The start time fitted to the laps and the turn gain to both pools at
// once: exact races of a swimmer who dives to 15 m in 5.8 s and gains 1.2 m
// a wall, with the 200 m's splits, give both back.
TEST(AerobicFit, TheStartAndTheTurnGainTogether) {
  const AerobicParameters truth{0.32, 1.6, 60.0, 1.2};
  const double gain = 1.2;
  const RaceStart dive{15.0, 5.8, 1.8};
  const RecordSet set = BothPools(truth, gain, dive, /*splits=*/true);
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  options.fit_turn_gain = true;
  options.fit_start = true;
  options.start = RaceStart{15.0, 5.0, dive.speed};
  const AerobicFitResult fit = FitAerobic(set, options);
  ASSERT_TRUE(fit.start_fitted && fit.turn_gain_fitted);
  EXPECT_NEAR(fit.start->time, dive.time, 1e-4);
  EXPECT_NEAR(*fit.turn_gain, gain, 1e-4);
  EXPECT_NEAR(fit.model.b, truth.b, 1e-4 * truth.b);
  EXPECT_LT(fit.split_rms, 1e-3);
  for (const RaceGeometry& g : fit.geometries) EXPECT_EQ(g.turn_distance, *fit.turn_gain);
}

// The start time fitted to the laps of the 200 m world records (Biedermann's
// and Titmus's splits), with the turns: measured here, fails if it moves.
// Race analysis of the men's 100 m final at the 2019 world championships
// gives 5.55 s to 15 m on average (SwimSwam, 2021-02-09).
TEST(AerobicFit, StartFittedToTheWorldRecordSplits) {
  const std::string dir = std::string(SWIMFIT_SOURCE_DIR) + "/records/";
  const struct {
    const char* records;
    const char* race;
    double start_time, split_rms, record_rms;  // measured here (s, s, %)
    struct {
      const char* file;
      double split_rms, last_lap, rms_before_last;  // s, measured here
    } longer_races[2];
  } kSets[] = {{"wr2025_men_freestyle_lcm.csv",
                "biedermann2009_men_200free_lcm.csv",
                5.517,
                0.202,
                0.703,
                {{"sunyang2012_men_400free_lcm.csv", 0.683, 1.442, 0.485},
                 {"sunyang2012_men_1500free_lcm.csv", 0.721, 3.465, 0.352}}},
               {"wr2025_women_freestyle_lcm.csv",
                "titmus2024_women_200free_lcm.csv",
                5.978,
                0.221,
                0.431,
                {{"ledecky2016_women_400free_lcm.csv", 0.458, 0.964, 0.327},
                 {"ledecky2018_women_1500free_lcm.csv", 0.358, 1.568, 0.219}}}};
  for (const auto& set : kSets) {
    SCOPED_TRACE(set.records);
    RecordSet wr = ReadRecords(dir + set.records);
    const Record race = ReadRecords(dir + set.race).records.front();
    for (auto& r : wr.records) {
      if (r.distance_m == race.distance_m) r.splits_s = race.splits_s;  // the same race
    }
    AerobicFitOptions options;
    options.turn_gain = kDefaultTurnGain;
    options.fit_start = true;
    const Record& fifty = wr.records.front();
    options.start = RaceStart{15.0, 5.0, 0.9 * fifty.distance_m / fifty.time_s};
    const AerobicFitResult fit = FitAerobic(wr, options);
    std::printf("[start] %s: %.3f s to 15 m, laps RMS %.3f s, records RMS %.3f %%\n", set.records,
                fit.start->time, fit.split_rms, 100.0 * fit.rms_time_error);
    EXPECT_NEAR(fit.start->time, set.start_time, 0.0005);
    EXPECT_NEAR(fit.split_rms, set.split_rms, 0.0005);
    EXPECT_NEAR(100.0 * fit.rms_time_error, set.record_rms, 0.0005);
    // The 400 m and 1500 m races of the same sex, which the start was not
    // fitted to: their laps against the model's, rescaled to their times.
    for (const auto& longer : set.longer_races) {
      const Record real = ReadRecords(dir + longer.file).records.front();
      const AerobicSplitComparison c = CompareAerobicSplits(fit.model, real, longer.file,
                                                            std::nullopt, fit.turn_gain, fit.start);
      // The model's last lap against theirs: the swimmers sprint home, the
      // optimum slows on the boundary arc.
      const double last_lap =
          (c.rows.back().scaled_model_time - c.rows[c.rows.size() - 2].scaled_model_time) -
          c.rows.back().real_interval;
      std::printf("[start] %s: laps RMS %.3f s, first 50 m %+.3f s, last %+.3f s\n", longer.file,
                  c.rms_shape_interval_error,
                  c.rows.front().scaled_model_time - c.rows.front().real_time, last_lap);
      EXPECT_NEAR(c.rms_shape_interval_error, longer.split_rms, 0.0005) << longer.file;
      EXPECT_NEAR(last_lap, longer.last_lap, 0.0005) << longer.file;
      // The laps before the last one.
      double sum = 0.0, previous = 0.0;
      for (std::size_t i = 0; i + 1 < c.rows.size(); ++i) {
        const double error = (c.rows[i].scaled_model_time - previous) - c.rows[i].real_interval;
        previous = c.rows[i].scaled_model_time;
        sum += error * error;
      }
      const double before_last = std::sqrt(sum / static_cast<double>(c.rows.size() - 1));
      std::printf("[start] %s: laps RMS %.3f s before the last\n", longer.file, before_last);
      EXPECT_NEAR(before_last, longer.rms_before_last, 0.0005) << longer.file;
    }
    if (std::string(set.records).find("_men_") != std::string::npos) {
      // Three 100 m races the start was not fitted to: the model's first lap
      // against theirs (after rescaling, the second lap's error is its
      // opposite).
      const struct {
        const char* file;
        double lap1_error;  // s, measured here
      } kSprints[] = {{"cielo2009_men_100free_lcm.csv", 0.773},
                      {"dressel2019_men_100free_lcm.csv", 0.678},
                      {"chalmers2019_men_100free_lcm.csv", 0.236}};
      for (const auto& sprint : kSprints) {
        const Record real = ReadRecords(dir + sprint.file).records.front();
        const AerobicRacePlan plan = PlanAerobicRace(fit.model, real.distance_m, *ParsePool("50m"),
                                                     fit.turn_gain, fit.start);
        const double lap1 =
            plan.splits[0].time * real.time_s / plan.predicted_time - real.splits_s[0];
        std::printf("[start] %s: first 50 m %+.3f s\n", sprint.file, lap1);
        EXPECT_NEAR(lap1, sprint.lap1_error, 0.0005) << sprint.file;
      }
      // Dressel's own 15 m time, 5.11 s (the same race analysis), in place
      // of the fitted start, the model held: his dive is a third of his first
      // lap's error (0.68 -> 0.46 s).
      const Record dressel = ReadRecords(dir + "dressel2019_men_100free_lcm.csv").records.front();
      const RaceStart his{15.0, 5.11, fit.start->speed};
      const AerobicRacePlan own =
          PlanAerobicRace(fit.model, dressel.distance_m, *ParsePool("50m"), fit.turn_gain, his);
      const double lap1 =
          own.splits[0].time * dressel.time_s / own.predicted_time - dressel.splits_s[0];
      std::printf("[start] Dressel through his own 5.11 s start: first 50 m %+.3f s\n", lap1);
      EXPECT_NEAR(lap1, 0.464, 0.0005);
    }
  }
}

}  // namespace
}  // namespace test_aerobic_fit
}  // namespace swimfit

namespace swimfit {
namespace test_aerobic_fit {
namespace {

using testing_support::Contains;
using testing_support::Describe;
using testing_support::ExpectUserError;
using testing_support::RunCli;
using testing_support::RunResult;
using testing_support::TempDir;

const std::string kWomen =
    std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_women_freestyle_lcm.csv";
const std::string kSydney =
    std::string(SWIMFIT_SOURCE_DIR) + "/records/sydney2000_men_freestyle_lcm.csv";

TEST(AerobicFitCli, JsonIsTheLibrarysFit) {
  const RunResult r = RunCli({"fit", "--records", kWomen, "--model", "aerobic", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  const AerobicFitResult fit = FitAerobic(ReadRecords(kWomen), AerobicFitOptions{});
  EXPECT_EQ(doc["model"]["name"], "aerobic");
  EXPECT_DOUBLE_EQ(doc["model"]["b"].get<double>(), fit.model.b);
  EXPECT_DOUBLE_EQ(doc["model"]["E0"].get<double>(), fit.model.E0);
  EXPECT_DOUBLE_EQ(doc["model"]["sigma"].get<double>(), fit.model.sigma);
  EXPECT_EQ(doc["model"]["sigma_fitted"], true);
  ASSERT_EQ(doc["records"].size(), 6u);
  EXPECT_DOUBLE_EQ(doc["records"][5]["predicted_time"].get<double>(),
                   fit.records[5].predicted_time);
  EXPECT_TRUE(doc["warnings"].is_array());
  EXPECT_TRUE(doc["standard_errors"].contains("sigma"));
}

// The JSON's correlations: one per pair of fitted parameters, named in the
// order b, E0, sigma, a, the turn gain, each the library's and a correlation.
void ExpectCorrelationsAreTheFits(const nlohmann::json& doc, const AerobicFitResult& fit,
                                  const std::vector<std::string>& pairs) {
  ASSERT_TRUE(doc["correlations"].is_object()) << doc["correlations"].dump();
  EXPECT_EQ(doc["correlations"].size(), pairs.size()) << doc["correlations"].dump();
  ASSERT_EQ(fit.pair_correlations.size(), pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    EXPECT_EQ(fit.pair_correlations[k].first, pairs[k]);
    ASSERT_TRUE(doc["correlations"].contains(pairs[k])) << pairs[k];
    const double r = doc["correlations"][pairs[k]].get<double>();
    EXPECT_DOUBLE_EQ(r, fit.pair_correlations[k].second) << pairs[k];
    EXPECT_LE(std::abs(r), 1.0 + 1e-12) << pairs[k];
  }
}

TEST(AerobicFitCli, TheDragFittedWithAPriorIsInTheReportAndTheJson) {
  const RunResult r = RunCli({"fit", "--records", kWomen, "--model", "aerobic-turns",
                              "--drag-prior-sd", "0.05", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  options.drag_prior_sd = 0.05;
  const AerobicFitResult fit = FitAerobic(ReadRecords(kWomen), options);
  EXPECT_EQ(doc["model"]["a_fitted"], true);
  EXPECT_DOUBLE_EQ(doc["model"]["a"].get<double>(), fit.model.a);
  EXPECT_DOUBLE_EQ(doc["model"]["a_prior"]["sd"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(doc["model"]["a_prior"]["record_scale"].get<double>(), fit.record_sd);
  EXPECT_DOUBLE_EQ(doc["standard_errors"]["a"].get<double>(), *fit.drag_standard_error);
  ExpectCorrelationsAreTheFits(doc, fit, {"b_E0", "b_sigma", "b_a", "E0_sigma", "E0_a", "sigma_a"});
  const RunResult text =
      RunCli({"fit", "--records", kWomen, "--model", "aerobic-turns", "--drag-prior-sd", "0.05"});
  ASSERT_EQ(text.exit_code, kExitOk) << Describe(text);
  EXPECT_TRUE(Contains(text.out, "fitted with a Gaussian prior of sd 0.05 /m")) << text.out;
  // Held, the JSON says so.
  const RunResult held = RunCli({"fit", "--records", kWomen, "--model", "aerobic", "--json"});
  ASSERT_EQ(held.exit_code, kExitOk) << Describe(held);
  EXPECT_EQ(nlohmann::json::parse(held.out)["model"]["a_fitted"], false);
}

TEST(AerobicFitCli, TheTurnGainFittedToBothPools) {
  TempDir dir;
  const std::string path = (dir.path() / "both.csv").string();
  testing_support::WriteFile(path,
                             "distance_m,time,pool\n50,25.00,LCM\n100,55.00,LCM\n100,53.50,SCM\n"
                             "200,2:00.00,SCM\n400,4:20.00,LCM\n");
  const RunResult r =
      RunCli({"fit", "--records", path, "--model", "aerobic-turns", "--fit-turn-gain", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  options.fit_turn_gain = true;
  const AerobicFitResult fit = FitAerobic(ReadRecords(path), options);
  EXPECT_EQ(doc["model"]["turn_gain_fitted"], true);
  EXPECT_DOUBLE_EQ(doc["model"]["turn_gain_m"].get<double>(), *fit.turn_gain);
  EXPECT_DOUBLE_EQ(doc["standard_errors"]["turn_gain_m"].get<double>(),
                   *fit.turn_gain_standard_error);
  EXPECT_EQ(doc["records"][2]["pool_length_m"], 25.0);
  ExpectCorrelationsAreTheFits(
      doc, fit, {"b_E0", "b_sigma", "b_turn_gain", "E0_sigma", "E0_turn_gain", "sigma_turn_gain"});
  const RunResult text =
      RunCli({"fit", "--records", path, "--model", "aerobic-turns", "--fit-turn-gain"});
  ASSERT_EQ(text.exit_code, kExitOk) << Describe(text);
  EXPECT_TRUE(Contains(text.out, "m gained at each wall (fitted;")) << text.out;
  EXPECT_TRUE(Contains(text.out, "    100 m    25 m       53.50")) << text.out;
  ExpectUserError(RunCli({"fit", "--records", path, "--model", "aerobic", "--fit-turn-gain"}),
                  kExitUsage, "<command line>", "--fit-turn-gain");
}

TEST(AerobicFitCli, ReportNamesEveryRecordAndTheWarnings) {
  const RunResult r = RunCli({"fit", "--records", kSydney, "--model", "aerobic"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "sigma  = 0 W/kg (held, not fitted)")) << r.out;
  EXPECT_TRUE(Contains(r.out, "[sigma-not-identified]")) << r.out;
  EXPECT_TRUE(Contains(r.out, "1:45.35")) << r.out;
  TempDir dir;
  const RunResult out = RunCli({"fit", "--records", kSydney, "--model", "aerobic", "--sigma", "1.2",
                                "--out", dir.path().string()});
  ASSERT_EQ(out.exit_code, kExitOk) << Describe(out);
  const auto doc = nlohmann::json::parse(testing_support::ReadFile(dir.path() / "fit.json"));
  EXPECT_EQ(doc["model"]["sigma"], 1.2);
  EXPECT_EQ(testing_support::ReadFile(dir.path() / "report.txt"), out.out);
}

TEST(AerobicFitCli, OptionsThatDoNotApplyAreUsageErrors) {
  ExpectUserError(RunCli({"fit", "--records", kWomen, "--model", "keller"}), kExitUsage,
                  "<command line>", "--model must be wang2006, aerobic or aerobic-turns");
  ExpectUserError(RunCli({"fit", "--records", kWomen, "--sigma", "1"}), kExitUsage,
                  "<command line>",
                  "--sigma, --drag-prior-sd, --record-sd, --turn-gain, --start-time, "
                  "--start-speed, --fit-start and --fit-turn-gain are for the aerobic models");
  ExpectUserError(RunCli({"fit", "--records", kWomen, "--drag-prior-sd", "0.05"}), kExitUsage,
                  "<command line>", "--drag-prior-sd");
  ExpectUserError(
      RunCli({"fit", "--records", kWomen, "--model", "aerobic", "--drag-prior-sd", "0"}),
      kExitUsage, "<command line>", "--drag-prior-sd");
  ExpectUserError(RunCli({"fit", "--records", kWomen, "--model", "aerobic", "--record-sd", "0.01"}),
                  kExitUsage, "<command line>", "--record-sd goes with --drag-prior-sd");
  ExpectUserError(RunCli({"fit", "--records", kWomen, "--model", "aerobic", "--drag-prior-sd",
                          "0.05", "--record-sd", "0.5"}),
                  kExitUsage, "<command line>", "--record-sd");
  // Two records and two parameters (sigma held) leave no residual scale to
  // weigh the prior against.
  TempDir dir;
  const std::string two = (dir.path() / "two.csv").string();
  testing_support::WriteFile(two, "distance_m,time\n50,21.98\n100,48.30\n");
  ExpectUserError(
      RunCli({"fit", "--records", two, "--model", "aerobic", "--drag-prior-sd", "0.05"}),
      kExitBadRecords, two, "more records (2) than the parameters");
  ExpectUserError(RunCli({"fit", "--records", kWomen, "--model", "aerobic", "--residual", "time"}),
                  kExitUsage, "<command line>", "--residual");
  ExpectUserError(RunCli({"fit", "fits/wang2006.toml", "--model", "aerobic"}), kExitUsage,
                  "<command line>", "--records");
  ExpectUserError(RunCli({"fit", "--records", kWomen, "--model", "aerobic", "--sigma", "-2"}),
                  kExitUsage, "<command line>", "--sigma");
}

}  // namespace
}  // namespace test_aerobic_fit
}  // namespace swimfit
