// The race around the aerobic optimum (control/race.hpp): the start and the
// turns, their bookkeeping, and a fit through them.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "swimfit/calibration/aerobic_fit.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/control/race.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/model/arcs.hpp"

namespace swimfit {
namespace test_race {
namespace {

const AerobicParameters kSwimmer{0.32, 1.8, 80.0, 1.5};

// The fitted model is kSwimmer to `relative` in each parameter.
void ExpectTheSwimmer(const AerobicParameters& fitted, double relative) {
  EXPECT_NEAR(fitted.b, kSwimmer.b, relative * kSwimmer.b);
  EXPECT_NEAR(fitted.E0, kSwimmer.E0, relative * kSwimmer.E0);
  EXPECT_NEAR(fitted.sigma, kSwimmer.sigma, relative * kSwimmer.sigma);
}

RaceGeometry LongCourse() {
  RaceGeometry g;
  g.pool_length = 50.0;
  g.start_distance = 15.0;
  g.start_time = 5.6;
  g.start_speed = 1.9;
  g.turn_distance = 3.0;
  g.turn_time = 0.0;
  return g;
}

TEST(Race, TurnsPerPool) {
  RaceGeometry lcm;
  EXPECT_EQ(TurnCount(lcm, 50.0), 0);
  EXPECT_EQ(TurnCount(lcm, 100.0), 1);
  EXPECT_EQ(TurnCount(lcm, 1500.0), 29);
  RaceGeometry scm;
  scm.pool_length = 25.0;
  EXPECT_EQ(TurnCount(scm, 100.0), 3);
  const RaceGeometry g = LongCourse();
  const FreeSwim f = FreeSwimOf(g, 400.0);
  EXPECT_DOUBLE_EQ(f.distance, 400.0 - 15.0 - 7 * 3.0);
  EXPECT_DOUBLE_EQ(f.fixed_time, 5.6);
  EXPECT_THROW(FreeSwimOf(g, 10.0), std::invalid_argument);
}

TEST(Race, NoGeometryIsTheModelsRaceFromRest) {
  const RaceGeometry none;
  for (double d : {50.0, 400.0}) {
    EXPECT_DOUBLE_EQ(RaceMinimumTime(kSwimmer, none, d), AerobicMinimumTime(kSwimmer, d));
  }
  const AerobicSolution s = SolveRace(kSwimmer, none, 200.0, 120.0);
  EXPECT_DOUBLE_EQ(s.distance, SolveAerobic(kSwimmer, 120.0).distance);
}

TEST(Race, MinimumTimeAndDistanceAgree) {
  const RaceGeometry g = LongCourse();
  for (double d : {50.0, 100.0, 400.0, 1500.0}) {
    const double T = RaceMinimumTime(kSwimmer, g, d);
    const AerobicSolution s = SolveRace(kSwimmer, g, d, T);
    EXPECT_NEAR(
        RaceDistance<double>(g, d, s, kSwimmer.a, kSwimmer.b, kSwimmer.E0, kSwimmer.sigma, T), d,
        1e-8 * d)
        << d << " m";
    // The dive and the push-offs make every race faster than from rest.
    EXPECT_LT(T, AerobicMinimumTime(kSwimmer, d)) << d << " m";
  }
  EXPECT_THROW(SolveRace(kSwimmer, g, 100.0, 5.0), std::invalid_argument);
}

TEST(Race, DistanceDerivativesAreExact) {
  using J = ceres::Jet<double, 4>;
  const RaceGeometry g = LongCourse();
  const double d = 400.0, T = 230.0;
  const AerobicSolution s = SolveRace(kSwimmer, g, d, T);
  const J D = RaceDistance<J>(g, d, s, kSwimmer.a, J(kSwimmer.b, 0), J(kSwimmer.E0, 1),
                              J(kSwimmer.sigma, 2), J(T, 3));
  const auto moved = [&](int i, double h) {
    AerobicParameters q = kSwimmer;
    double t = T;
    (i == 0 ? q.b : i == 1 ? q.E0 : i == 2 ? q.sigma : t) += h;
    const AerobicSolution m = SolveRace(q, g, d, t);
    return RaceDistance<double>(g, d, m, q.a, q.b, q.E0, q.sigma, t);
  };
  for (int i = 0; i < 4; ++i) {
    const double h = 1e-6;
    const double fd = (moved(i, h) - moved(i, -h)) / (2.0 * h);
    EXPECT_NEAR(D.v[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "parameter " << i;
  }
}

// A swimmer's exact race times through a start and turns: the fit with the
// same geometry gets her back.
TEST(Race, FitThroughTheGeometryRecoversTheSwimmer) {
  const RaceGeometry g = LongCourse();
  RecordSet set;
  set.path = "synthetic.csv";
  for (double d : {50.0, 100.0, 200.0, 400.0, 800.0, 1500.0}) {
    Record r;
    r.distance_m = d;
    r.time_s = RaceMinimumTime(kSwimmer, g, d);
    set.records.push_back(r);
  }
  AerobicFitOptions options;
  options.geometry = g;
  const AerobicFitResult fit = FitAerobic(set, options);
  ExpectTheSwimmer(fit.model, 1e-6);
  for (const auto& r : fit.records) EXPECT_NEAR(r.predicted_time, r.time_s, 1e-6);
}

// The turns model: each wall's push-off carries the swimmer turn_gain
// metres, so a race is the free swimming of the rest from rest.
TEST(Race, TurnsModelIsTheFreeSwimmingOfTheRest) {
  const double gain = kDefaultTurnGain;
  for (double L : {50.0, 25.0, 22.86}) {
    SCOPED_TRACE(L);
    const RaceGeometry g = TurnsGeometry(L, gain);
    EXPECT_EQ(g.start_distance, 0.0);
    EXPECT_EQ(g.turn_time, 0.0);
    for (double d : {2 * L, 8 * L, 16 * L}) {
      const int walls = static_cast<int>(std::lround(d / L)) - 1;
      EXPECT_EQ(TurnCount(g, d), walls);
      EXPECT_DOUBLE_EQ(RaceMinimumTime(kSwimmer, g, d),
                       AerobicMinimumTime(kSwimmer, d - walls * gain));
    }
  }
  // The same race is faster in a short pool: twice the walls.
  EXPECT_LT(RaceMinimumTime(kSwimmer, TurnsGeometry(25.0, gain), 200.0),
            RaceMinimumTime(kSwimmer, TurnsGeometry(50.0, gain), 200.0) - 1.0);
}

// Where the race is at a split: the walls before it have been pushed off
// from, the one at it not yet.
TEST(Race, TimeAtASplitCountsTheWallsBehind) {
  const double gain = 2.0;
  const RaceGeometry g = TurnsGeometry(50.0, gain);
  const double d = 200.0;
  const double T = RaceMinimumTime(kSwimmer, g, d);
  const AerobicSolution free = SolveRace(kSwimmer, g, d, T);
  EXPECT_DOUBLE_EQ(RaceTimeAtDistance(kSwimmer, g, d, free, 50.0),
                   AerobicTimeAtDistance(kSwimmer, free, 50.0));
  EXPECT_DOUBLE_EQ(RaceTimeAtDistance(kSwimmer, g, d, free, 75.0),
                   AerobicTimeAtDistance(kSwimmer, free, 75.0 - gain));
  EXPECT_DOUBLE_EQ(RaceTimeAtDistance(kSwimmer, g, d, free, 150.0),
                   AerobicTimeAtDistance(kSwimmer, free, 150.0 - 2 * gain));
  EXPECT_NEAR(RaceTimeAtDistance(kSwimmer, g, d, free, d), T, 1e-9 * T);
  // Through a start: its time, then the free swimming.
  const RaceGeometry lc = LongCourse();
  const double T2 = RaceMinimumTime(kSwimmer, lc, d);
  const AerobicSolution free2 = SolveRace(kSwimmer, lc, d, T2);
  EXPECT_DOUBLE_EQ(RaceTimeAtDistance(kSwimmer, lc, d, free2, 100.0),
                   lc.start_time + AerobicTimeAtDistance(kSwimmer, free2, 100.0 - 15.0 - 3.0));
  EXPECT_THROW(RaceTimeAtDistance(kSwimmer, lc, d, free2, 10.0), std::invalid_argument);
  EXPECT_THROW(RaceTimeAtDistance(kSwimmer, g, d, free, 201.0), std::invalid_argument);
}

// Records made by the turns model in their own pools, long and short
// course in one file: the turns fit gets the swimmer back, and a record
// without a pool is an error on its line.
TEST(Race, TurnsFitRecoversTheSwimmerAcrossPools) {
  const double gain = kDefaultTurnGain;
  RecordSet set;
  set.path = "synthetic.csv";
  int line = 2;
  for (double d : {50.0, 100.0, 200.0, 400.0, 800.0, 1500.0}) {
    Record r;
    r.distance_m = d;
    r.pool = d <= 200.0 ? "SCM" : "LCM";
    r.line = line++;
    r.time_s = RaceMinimumTime(kSwimmer, TurnsGeometry(d <= 200.0 ? 25.0 : 50.0, gain), d);
    set.records.push_back(r);
  }
  AerobicFitOptions options;
  options.turn_gain = gain;
  const AerobicFitResult fit = FitAerobic(set, options);
  ExpectTheSwimmer(fit.model, 1e-6);
  ASSERT_EQ(fit.geometries.size(), 6u);
  EXPECT_EQ(fit.geometries[0].pool_length, 25.0);
  EXPECT_EQ(fit.geometries[5].pool_length, 50.0);
  EXPECT_LT(fit.rms_time_error, 1e-7);
  // The model from rest, with no turns, cannot tell the pools apart: it
  // refuses the mix, on the first record in another pool.
  try {
    FitAerobic(set);
    ADD_FAILURE() << "a model without turns fitted two pools";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRecords);
    EXPECT_NE(std::string(e.what()).find("mixes pools"), std::string::npos) << e.what();
  }

  set.records[3].pool.clear();
  try {
    FitAerobic(set, options);
    ADD_FAILURE() << "a record without a pool was fitted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRecords);
    EXPECT_EQ(e.line(), 5);
    EXPECT_NE(std::string(e.what()).find("pool"), std::string::npos) << e.what();
  }
}

// kSwimmer's exact long-course records, 50-1500 m, through the turns and
// `start`, with the exact laps of her 200 m.
RecordSet ExactLongCourseRecords(double gain, const RaceStart& start) {
  RecordSet set;
  set.path = "synthetic.csv";
  int line = 2;
  for (double d : {50.0, 100.0, 200.0, 400.0, 800.0, 1500.0}) {
    const RaceGeometry g = TurnsGeometry(50.0, gain, start);
    Record r;
    r.distance_m = d;
    r.pool = "LCM";
    r.line = line++;
    r.time_s = RaceMinimumTime(kSwimmer, g, d);
    if (d == 200.0) {
      const AerobicSolution free = SolveRace(kSwimmer, g, d, r.time_s);
      for (double at : {50.0, 100.0, 150.0}) {
        r.splits_s.push_back(RaceTimeAtDistance(kSwimmer, g, d, free, at));
      }
      r.splits_s.push_back(r.time_s);
    }
    set.records.push_back(r);
  }
  return set;
}

// A swimmer's exact records and the exact laps of her 200 m, through a
// start and turns: the alternating fit, the start's speed held at hers,
// gets her and her start time back.
TEST(Race, StartFittedToSplitsRecoversTheSwimmer) {
  const double gain = kDefaultTurnGain;
  const RaceStart start{15.0, 5.8, 1.9};
  RecordSet set = ExactLongCourseRecords(gain, start);
  AerobicFitOptions options;
  options.turn_gain = gain;
  options.fit_start = true;
  options.start = RaceStart{15.0, 5.0, start.speed};  // the first guess of the time
  const AerobicFitResult fit = FitAerobic(set, options);
  ASSERT_TRUE(fit.start_fitted);
  EXPECT_NEAR(fit.start->time, start.time, 1e-4);
  EXPECT_EQ(fit.start->speed, start.speed);
  ExpectTheSwimmer(fit.model, 1e-4);
  EXPECT_EQ(fit.split_laps, 4);
  EXPECT_LT(fit.split_rms, 1e-3);
  EXPECT_GE(fit.start_rounds, 2);

  // Splits that do not fall at the walls (three on a 200 m race) are an
  // error on their line.
  {
    RecordSet uneven = set;
    uneven.records[2].splits_s = {30.0, 70.0, uneven.records[2].time_s};
    try {
      FitAerobic(uneven, options);
      ADD_FAILURE() << "splits between the walls were fitted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kRecords);
      EXPECT_EQ(e.line(), uneven.records[2].line);
      EXPECT_NE(std::string(e.what()).find("walls"), std::string::npos) << e.what();
    }
  }
  // A last split that is not the final time makes the finish one split more.
  {
    RecordSet short_last = set;
    short_last.records[2].splits_s.back() -= 0.2;
    try {
      FitAerobic(short_last, options);
      ADD_FAILURE() << "a last split short of the final time was fitted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("is not the final time"), std::string::npos) << e.what();
    }
  }
  // A record beyond 1500 m is fitted, with a warning.
  {
    RecordSet longer = set;
    Record r = longer.records.back();
    r.distance_m = 3000.0;
    r.line += 1;
    r.time_s = RaceMinimumTime(kSwimmer, TurnsGeometry(50.0, gain, start), 3000.0);
    longer.records.push_back(r);
    AerobicFitOptions given = options;
    given.fit_start = false;
    given.start = start;
    const AerobicFitResult f = FitAerobic(longer, given);
    int beyond = 0;
    for (const auto& w : f.warnings) beyond += w.code == "record-beyond-1500m" ? 1 : 0;
    EXPECT_EQ(beyond, 1);
    for (const auto& w : fit.warnings) EXPECT_NE(w.code, "record-beyond-1500m");
  }
  // Without splits there is nothing to fit the start to.
  for (auto& r : set.records) r.splits_s.clear();
  try {
    FitAerobic(set, options);
    ADD_FAILURE() << "a start was fitted without splits";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRecords);
    EXPECT_NE(std::string(e.what()).find("splits"), std::string::npos) << e.what();
  }
  // The start goes with the turns model.
  options.turn_gain.reset();
  EXPECT_THROW(FitAerobic(set, options), Error);
}

// A start speed the model cannot swim on from (above the terminal speed the
// records allow): an error when fitting the start, a warning when given.
TEST(Race, AStartAboveTheTerminalSpeedIsNamed) {
  const double gain = kDefaultTurnGain;
  const RaceStart start{15.0, 5.8, 1.9};
  const RecordSet set = ExactLongCourseRecords(gain, start);
  AerobicFitOptions fast;
  fast.turn_gain = gain;
  fast.fit_start = true;
  fast.start = RaceStart{15.0, 5.0, 1.05 * TerminalSpeed(kSwimmer.a, kSwimmer.b)};
  try {
    FitAerobic(set, fast);
    ADD_FAILURE() << "a start above the terminal speed was fitted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(std::string(e.what()).find("terminal speed"), std::string::npos) << e.what();
  }
  fast.fit_start = false;
  const AerobicFitResult pinned = FitAerobic(set, fast);
  int warned = 0;
  for (const auto& w : pinned.warnings) warned += w.code == "start-speed-at-terminal-speed";
  EXPECT_EQ(warned, 1);
  fast.start = start;
  for (const auto& w : FitAerobic(set, fast).warnings) {
    EXPECT_NE(w.code, "start-speed-at-terminal-speed");
  }
}

}  // namespace
}  // namespace test_race
}  // namespace swimfit
