// `swimfit predict`: the rules of thumb from the command line, the numbers
// the library gives, and clear errors for what they cannot fit.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "support.hpp"
#include "swimfit/calibration/aerobic_fit.hpp"
#include "swimfit/calibration/baselines.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/control/race.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/io/fit_json.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/model/arcs.hpp"
#include "swimfit/ode/cvodes_integrator.hpp"
#include "swimfit/planning/aerobic_plan.hpp"
#include "swimfit/planning/compare_splits.hpp"
#include "swimfit/planning/plan.hpp"

namespace swimfit {
namespace test_predict {
namespace {

using testing_support::Contains;
using testing_support::Describe;
using testing_support::ExpectUserError;
using testing_support::RunCli;
using testing_support::RunResult;

const std::string kMen = std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_men_freestyle_lcm.csv";

TEST(PredictCli, JsonCarriesEveryMethodAndTheLibrarysNumbers) {
  const RunResult r = RunCli({"predict", "--records", kMen, "--distances", "400,1500", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["methods"].size(), 4u);
  const RecordSet set = ReadRecords(kMen);
  const auto& records = set.records;
  // The model first, then the three rules.
  const auto& model = doc["methods"][0];
  EXPECT_EQ(model["method"], "model");
  const AerobicFitResult fit = FitAerobic(set, AerobicFitOptions{});
  EXPECT_DOUBLE_EQ(model["parameters"]["sigma"].get<double>(), fit.model.sigma);
  EXPECT_DOUBLE_EQ(model["predictions"][0]["predicted_time"].get<double>(),
                   AerobicMinimumTime(fit.model, 400.0));
  // The spread: 100 to 800 m each predicted from the other five, as in
  // test_aerobic_fit (RMS 1.406 %), and the band around each prediction.
  EXPECT_NEAR(model["leave_one_out_rms"].get<double>(), 0.01406, 5e-5);
  const double t400 = model["predictions"][0]["predicted_time"].get<double>();
  EXPECT_DOUBLE_EQ(model["predictions"][0]["band_high"].get<double>(),
                   t400 * (1.0 + model["leave_one_out_rms"].get<double>()));
  const RiegelFit riegel = FitRiegel(records);
  const auto& first = doc["methods"][1];
  EXPECT_EQ(first["method"], "riegel");
  EXPECT_DOUBLE_EQ(first["parameters"]["k"].get<double>(), riegel.k);
  ASSERT_EQ(first["predictions"].size(), 2u);
  EXPECT_DOUBLE_EQ(first["predictions"][1]["distance_m"].get<double>(), 1500.0);
  EXPECT_DOUBLE_EQ(first["predictions"][1]["predicted_time"].get<double>(), riegel.Predict(1500));
  EXPECT_DOUBLE_EQ(first["predictions"][1]["pace_per_100"].get<double>(),
                   riegel.Predict(1500) / 15.0);
  EXPECT_DOUBLE_EQ(first["predictions"][1]["record_time"].get<double>(), 14 * 60 + 30.67);
  const auto& cs = doc["methods"][2]["parameters"];
  EXPECT_DOUBLE_EQ(cs["critical_speed_pace_per_100"].get<double>(),
                   100.0 / cs["critical_speed"].get<double>());
}

// Timing noise: refits to record times moved within +-0.005 s give a band
// around each prediction, the same for the same seed.
TEST(PredictCli, MonteCarloBandsAroundEveryPrediction) {
  const std::vector<std::string> args{"predict",  "--records",     kMen, "--distances",
                                      "400,1500", "--monte-carlo", "6",  "--json"};
  const RunResult r = RunCli(args);
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  for (const auto& method : doc["methods"]) {
    EXPECT_EQ(method["monte_carlo"]["draws"], 6);
    EXPECT_EQ(method["monte_carlo"]["failed"], 0);
    for (const auto& p : method["predictions"]) {
      const double t = p["predicted_time"].get<double>();
      EXPECT_LE(p["mc_low"].get<double>(), p["mc_high"].get<double>());
      // 5 ms of noise on every record moves no prediction by a second.
      EXPECT_NEAR(p["mc_low"].get<double>(), t, 1.0) << method["method"];
      EXPECT_NEAR(p["mc_high"].get<double>(), t, 1.0) << method["method"];
    }
  }
  EXPECT_EQ(RunCli(args).out, r.out) << "same seed, same bands";
  ExpectUserError(RunCli({"predict", "--records", kMen, "--monte-carlo", "-1"}), kExitUsage,
                  "<command line>", "-1 Monte Carlo draws is outside");
}

TEST(PredictCli, TableShowsTheRecordBesideThePredictions) {
  const RunResult r = RunCli({"predict", "--records", kMen, "--method", "critical-speed"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "critical-speed")) << r.out;
  EXPECT_TRUE(Contains(r.out, "14:30.67")) << r.out;  // the 1500 m record itself
  EXPECT_TRUE(Contains(r.out, "per 100 m")) << r.out;
}

TEST(PredictCli, BadInputIsAClearError) {
  ExpectUserError(RunCli({"predict", "--records", kMen, "--method", "magic"}), kExitUsage,
                  "<command line>", "unknown method 'magic'");
  ExpectUserError(RunCli({"predict", "--records", kMen, "--distances", "0"}), kExitUsage,
                  "<command line>", "distances = 0 is outside");
  const std::string one =
      std::string(SWIMFIT_SOURCE_DIR) + "/records/cielo2009_men_100free_lcm.csv";
  ExpectUserError(RunCli({"predict", "--records", one, "--method", "riegel"}), kExitBadRecords, one,
                  "distinct distances");
  // Sprint records hold sigma at 0, and the model's 25 km is slower than
  // any swimmer's (its time grows like sqrt(a*d^3/E0)): named, with the
  // distance to leave out. The 1500 m it still swims.
  const std::string sprints =
      std::string(SWIMFIT_SOURCE_DIR) + "/records/london2012_men_freestyle_lcm.csv";
  ExpectUserError(RunCli({"predict", "--records", sprints, "--distances", "1500,25000"}),
                  kExitInfeasible, sprints,
                  "model: 25000 m, fitted to these records: with these parameters the race is "
                  "slower than any swimmer's");
  const RunResult swum = RunCli({"predict", "--records", sprints, "--distances", "1500"});
  EXPECT_EQ(swum.exit_code, kExitOk) << Describe(swum);
}

}  // namespace
}  // namespace test_predict
}  // namespace swimfit

namespace swimfit {
namespace test_predict {
namespace {

using testing_support::Contains;
using testing_support::Describe;
using testing_support::ExpectUserError;
using testing_support::RunCli;
using testing_support::RunResult;

// The optimal splits of a fitted model: where CVODES, integrating the same
// control with no closed form, says the swimmer is at each split time.
TEST(PredictFromFit, SplitsAreWhereTheSwimmerIs) {
  const AerobicParameters p{0.32, 1.5622, 55.0, 1.3424};
  const AerobicRacePlan plan = PlanAerobicRace(p, 400.0, *ParsePool("50m"));
  ASSERT_EQ(plan.splits.size(), 8u);
  EXPECT_EQ(plan.optimum.structure, "1,uc,B");
  EXPECT_DOUBLE_EQ(plan.splits.back().time, plan.predicted_time);
  const AerobicSolution& s = plan.optimum;
  const std::vector<ControlPiece> pieces{
      {s.t1, 1.0, false}, {s.t2, CruiseForce(p.a, p.b, s.Vc), false}, {s.tf, 0.0, true}};
  std::vector<double> times;
  double laps = 0.0;
  for (const auto& split : plan.splits) {
    times.push_back(split.time);
    laps += split.lap;
  }
  EXPECT_NEAR(laps, plan.predicted_time, 1e-9);
  const auto states = CvodesIntegrator().Sample(OdeModel{p.a, p.b, p.E0, p.sigma}, pieces, times);
  for (std::size_t i = 0; i < states.size(); ++i) {
    EXPECT_NEAR(states[i].D, plan.splits[i].distance, 1e-6) << "split " << i;
  }
  // In a 25 yd pool: a split every length, in yards.
  const AerobicRacePlan yards = PlanAerobicRace(p, 100.0, *ParsePool("25yd"));
  ASSERT_EQ(yards.splits.size(), 4u);
  EXPECT_DOUBLE_EQ(yards.distance_m, 91.44);
  EXPECT_THROW(PlanAerobicRace(p, 110.0, *ParsePool("50m")), std::invalid_argument);
}

TEST(PredictFromFit, JsonHasTheTimeThePaceAndTheSplits) {
  testing_support::TempDir dir;
  const std::string women =
      std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_women_freestyle_lcm.csv";
  const RunResult fit = RunCli({"fit", "--records", women, "--model", "aerobic", "--json"});
  ASSERT_EQ(fit.exit_code, kExitOk) << Describe(fit);
  const std::string path = dir.Write("fit.json", fit.out);
  const RunResult r =
      RunCli({"predict", "--fit", path, "--distance", "200", "--pool", "25m", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  const auto model = nlohmann::json::parse(fit.out)["model"];
  const AerobicParameters p{model["a"], model["b"], model["E0"], model["sigma"]};
  EXPECT_EQ(doc["model"]["name"], "aerobic");
  EXPECT_DOUBLE_EQ(doc["predicted_time"].get<double>(), AerobicMinimumTime(p, 200.0));
  EXPECT_DOUBLE_EQ(doc["pace_per_100"].get<double>(), doc["predicted_time"].get<double>() / 2.0);
  ASSERT_EQ(doc["splits"].size(), 8u);
  EXPECT_DOUBLE_EQ(doc["splits"][7]["time"].get<double>(), doc["predicted_time"].get<double>());
  EXPECT_DOUBLE_EQ(doc["splits"][0]["distance_m"].get<double>(), 25.0);
  const RunResult text = RunCli({"predict", "--fit", path, "--distance", "200"});
  ASSERT_EQ(text.exit_code, kExitOk) << Describe(text);
  EXPECT_TRUE(Contains(text.out, "per 100 m")) << text.out;
  EXPECT_TRUE(Contains(text.out, "no dive and no turns")) << text.out;
}

// Real races against the model's optimal splits, the model fitted to the
// world records of the swimmer's sex and its splits rescaled to her final
// time: the RMS error per 50 m lap, measured here (fails if it moves). The
// first 50 m is 1.6-1.9 s too slow (the model has no dive) and the other
// laps too even (no turns). The turns alone make it worse (1.4-2.0 s): they
// speed up every lap but the first, which the dive should make the fastest.
TEST(PredictFromFit, SplitsOfRealRacesMeasured) {
  const std::string dir = std::string(SWIMFIT_SOURCE_DIR) + "/records/";
  // From rest, and with the turns (kDefaultTurnGain a wall).
  const struct {
    const char* world_records;
    const char* race;
    bool turns;
    double rms;  // s, measured
  } kRaces[] = {
      {"wr2025_men_freestyle_lcm.csv", "biedermann2009_men_200free_lcm.csv", false, 0.98},
      {"wr2025_women_freestyle_lcm.csv", "titmus2024_women_200free_lcm.csv", false, 1.11},
      {"wr2025_men_freestyle_lcm.csv", "cielo2009_men_100free_lcm.csv", false, 1.57},
      {"wr2025_men_freestyle_lcm.csv", "biedermann2009_men_200free_lcm.csv", true, 1.37},
      {"wr2025_women_freestyle_lcm.csv", "titmus2024_women_200free_lcm.csv", true, 1.54},
      {"wr2025_men_freestyle_lcm.csv", "cielo2009_men_100free_lcm.csv", true, 1.98},
      {"wr2025_men_freestyle_lcm.csv", "sunyang2012_men_400free_lcm.csv", false, 1.054},
      {"wr2025_men_freestyle_lcm.csv", "sunyang2012_men_1500free_lcm.csv", false, 0.845},
      {"wr2025_women_freestyle_lcm.csv", "ledecky2016_women_400free_lcm.csv", false, 1.004},
      {"wr2025_women_freestyle_lcm.csv", "ledecky2018_women_1500free_lcm.csv", false, 0.687},
      {"wr2025_men_freestyle_lcm.csv", "sunyang2012_men_400free_lcm.csv", true, 1.324},
      {"wr2025_men_freestyle_lcm.csv", "sunyang2012_men_1500free_lcm.csv", true, 0.960},
      {"wr2025_women_freestyle_lcm.csv", "ledecky2016_women_400free_lcm.csv", true, 1.329},
      {"wr2025_women_freestyle_lcm.csv", "ledecky2018_women_1500free_lcm.csv", true, 0.865}};
  for (const auto& race : kRaces) {
    SCOPED_TRACE(std::string(race.race) + (race.turns ? " with turns" : ""));
    AerobicFitOptions options;
    std::optional<double> gain;
    if (race.turns) gain = options.turn_gain = kDefaultTurnGain;
    const AerobicFitResult fit = FitAerobic(ReadRecords(dir + race.world_records), options);
    const Record real = ReadRecords(dir + race.race).records.front();
    const AerobicRacePlan plan =
        PlanAerobicRace(fit.model, real.distance_m, *ParsePool("50m"), gain);
    ASSERT_EQ(plan.splits.size(), real.splits_s.size());
    const double scale = real.time_s / plan.predicted_time;
    double sum = 0.0, previous_real = 0.0, previous_model = 0.0;
    for (std::size_t i = 0; i < plan.splits.size(); ++i) {
      const double model = plan.splits[i].time * scale;
      const double error = (model - previous_model) - (real.splits_s[i] - previous_real);
      sum += error * error;
      previous_model = model;
      previous_real = real.splits_s[i];
    }
    const double rms = std::sqrt(sum / static_cast<double>(plan.splits.size()));
    std::printf("[splits%s] %s: RMS %.3f s per 50 m lap\n", race.turns ? ", turns" : "", race.race,
                rms);
    EXPECT_NEAR(rms, race.rms, 0.005);
    // The library's comparison (predict --fit --compare-splits) computes the same.
    const AerobicSplitComparison c =
        CompareAerobicSplits(fit.model, real, race.race, std::nullopt, gain);
    EXPECT_NEAR(c.rms_shape_interval_error, rms, 1e-12);
    EXPECT_EQ(c.model_time, plan.predicted_time);
    EXPECT_EQ(c.rows.size(), plan.splits.size());
  }
}

TEST(PredictFromFit, BadOptionsAreUsageErrors) {
  const std::string fit =
      std::string(SWIMFIT_SOURCE_DIR) + "/tests/fuzz/corpus/fit_json/wang2006.json";
  ExpectUserError(RunCli({"predict", "--fit", fit}), kExitUsage, "<command line>",
                  "--fit needs --distance");
  ExpectUserError(RunCli({"predict", "--fit", fit, "--distance", "100", "--pool", "33m"}),
                  kExitUsage, "<command line>", "--pool");
  ExpectUserError(RunCli({"predict", "--fit", fit, "--distance", "110"}), kExitUsage,
                  "<command line>", "whole number of pool lengths");
  ExpectUserError(RunCli({"predict", "--fit", fit, "--records", kMen, "--distance", "100"}),
                  kExitUsage, "<command line>", "not both");
  ExpectUserError(RunCli({"predict"}), kExitUsage, "<command line>", "--records");
  ExpectUserError(RunCli({"predict", "--fit", fit, "--distance", "100", "--monte-carlo", "5"}),
                  kExitUsage, "<command line>", "--monte-carlo");
}

// --csv: the table for a spreadsheet, one header row with units, times to
// the hundredth, laps that add up; never over an input.
TEST(PredictCli, CsvHoldsTheTable) {
  testing_support::TempDir dir;
  const std::string csv = (dir.path() / "predictions.csv").string();
  const RunResult r = RunCli({"predict", "--records", kMen, "--method", "riegel", "--distances",
                              "400,1500", "--csv", csv, "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  const std::string table = testing_support::ReadFile(csv);
  const auto first = doc["methods"][0]["predictions"][0];
  EXPECT_EQ(table.substr(0, table.find('\n')),
            "method,distance_m,predicted_time_s,predicted_time,pace_per_100m_s,record_time_s,"
            "band_low_s,band_high_s,mc_low_s,mc_high_s");
  EXPECT_TRUE(
      Contains(table, fmt::format("\nriegel,400,{:.2f},", first["predicted_time"].get<double>())))
      << table;
  EXPECT_TRUE(Contains(
      table, fmt::format(",{:.2f},{:.2f},{:.2f},,\n", first["record_time"].get<double>(),
                         first["band_low"].get<double>(), first["band_high"].get<double>())))
      << table;
  int rows = 0;
  for (char c : table) rows += c == '\n';
  EXPECT_EQ(rows, 1 + 2);

  const RunResult fit = RunCli({"fit", "--records", kMen, "--model", "aerobic-turns", "--json"});
  ASSERT_EQ(fit.exit_code, kExitOk) << Describe(fit);
  const std::string path = dir.Write("fit.json", fit.out);
  const std::string splits = (dir.path() / "splits.csv").string();
  const RunResult race = RunCli(
      {"predict", "--fit", path, "--distance", "200", "--pool", "25m", "--csv", splits, "--json"});
  ASSERT_EQ(race.exit_code, kExitOk) << Describe(race);
  const double predicted = nlohmann::json::parse(race.out)["predicted_time"].get<double>();
  std::istringstream lines(testing_support::ReadFile(splits));
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "distance_m,time_s,lap_s,time,lap");
  double sum = 0.0, last = 0.0;
  int n = 0;
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::stringstream cellstream(line);
    for (std::string c; std::getline(cellstream, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 5u) << line;
    last = std::stod(cells[1]);
    sum += std::stod(cells[2]);
    ++n;
  }
  EXPECT_EQ(n, 8);
  EXPECT_NEAR(last, std::round(predicted * 100.0) / 100.0, 1e-9);
  EXPECT_NEAR(sum, last, 1e-9);
  ExpectUserError(RunCli({"predict", "--fit", path, "--distance", "200", "--csv", path}),
                  kExitOutput, path, "");
}

// With turns, a record is shown beside the predictions of its own pool
// only: a 25 m pool best is another race than a 50 m pool prediction.
TEST(PredictCli, RecordsOfAnotherPoolAreNotComparedWithTheTurnsModel) {
  const std::string club =
      std::string(SWIMFIT_SOURCE_DIR) + "/records/example_club_swimmer_scm.csv";
  for (const char* pool : {"25m", "50m"}) {
    const RunResult r =
        RunCli({"predict", "--records", club, "--model", "aerobic-turns", "--method", "model",
                "--distances", "100", "--pool", pool, "--json"});
    ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
    const auto row = nlohmann::json::parse(r.out)["methods"][0]["predictions"][0];
    EXPECT_EQ(row.contains("record_time"), std::string(pool) == "25m") << pool << row.dump();
  }
}

// Long- and short-course bests of one swimmer, the turn gain fitted: each
// prediction's record is the one of its pool, and the model's parameters
// are the library's fit.
TEST(PredictCli, BothPoolsWithTheTurnGainFitted) {
  testing_support::TempDir dir;
  const std::string path = (dir.path() / "both.csv").string();
  testing_support::WriteFile(path,
                             "distance_m,time,pool\n50,25.00,LCM\n100,55.00,LCM\n100,53.50,SCM\n"
                             "200,2:00.00,SCM\n400,4:20.00,LCM\n");
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  options.fit_turn_gain = true;
  const AerobicFitResult fit = FitAerobic(ReadRecords(path), options);
  for (const char* pool : {"25m", "50m"}) {
    SCOPED_TRACE(pool);
    const RunResult r =
        RunCli({"predict", "--records", path, "--model", "aerobic-turns", "--fit-turn-gain",
                "--method", "model", "--distances", "100", "--pool", pool, "--json"});
    ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
    const auto method = nlohmann::json::parse(r.out)["methods"][0];
    EXPECT_DOUBLE_EQ(method["parameters"]["turn_gain_m"].get<double>(), *fit.turn_gain);
    EXPECT_DOUBLE_EQ(method["parameters"]["b"].get<double>(), fit.model.b);
    const auto row = method["predictions"][0];
    EXPECT_DOUBLE_EQ(row["record_time"].get<double>(), std::string(pool) == "25m" ? 53.5 : 55.0);
  }
  ExpectUserError(RunCli({"predict", "--records", path, "--fit-turn-gain"}), kExitUsage,
                  "<command line>", "--fit-turn-gain is for --model aerobic-turns");
  // The drag fitted with a prior, as the library fits it.
  const RunResult drag =
      RunCli({"predict", "--records", kMen, "--model", "aerobic-turns", "--drag-prior-sd", "0.05",
              "--method", "model", "--distances", "400", "--json"});
  ASSERT_EQ(drag.exit_code, kExitOk) << Describe(drag);
  AerobicFitOptions prior;
  prior.turn_gain = kDefaultTurnGain;
  prior.drag_prior_sd = 0.05;
  const AerobicFitResult men = FitAerobic(ReadRecords(kMen), prior);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(drag.out)["methods"][0]["parameters"]["a"].get<double>(),
                   men.model.a);
  ExpectUserError(RunCli({"predict", "--records", kMen, "--record-sd", "0.01"}), kExitUsage,
                  "<command line>", "--record-sd goes with --drag-prior-sd");
  ExpectUserError(RunCli({"predict", "--fit", path, "--distance", "100", "--fit-turn-gain"}),
                  kExitUsage, "<command line>", "go with --records");
}

// From a file that mixes pools the rules, which know no pools, take the
// predicted pool's records; asked for all four methods, a rule those cannot
// fit is left out and named; asked for by name, it is an error. The
// leave-one-out spread holds out both records of a distance swum in two
// pools, so that neither predicts its twin.
TEST(PredictCli, MixedPoolsRulesAndLeaveOneOut) {
  testing_support::TempDir dir;
  const std::string path = (dir.path() / "both.csv").string();
  testing_support::WriteFile(path,
                             "distance_m,time,pool\n50,25.00,LCM\n100,55.00,LCM\n100,53.50,SCM\n"
                             "200,2:00.00,SCM\n400,4:20.00,LCM\n");
  const RunResult r = RunCli({"predict", "--records", path, "--model", "aerobic-turns", "--pool",
                              "25m", "--distances", "100", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["skipped"].size(), 1u);
  EXPECT_EQ(doc["skipped"][0]["method"], "energy-balance");
  for (const auto& m : doc["methods"]) {
    EXPECT_EQ(m["records_used"].get<int>(), m["method"] == "model" ? 5 : 2) << m["method"];
  }
  // A rule alone, without the turns model: the record beside its 25 m
  // prediction is the 25 m pool's.
  const RunResult riegel = RunCli({"predict", "--records", path, "--method", "riegel", "--pool",
                                   "25m", "--distances", "100", "--json"});
  ASSERT_EQ(riegel.exit_code, kExitOk) << Describe(riegel);
  const auto rdoc = nlohmann::json::parse(riegel.out);
  EXPECT_EQ(rdoc["pool"], "25m");
  EXPECT_DOUBLE_EQ(rdoc["methods"][0]["predictions"][0]["record_time"].get<double>(), 53.5);
  ExpectUserError(RunCli({"predict", "--records", path, "--model", "aerobic-turns", "--pool", "25m",
                          "--method", "energy-balance"}),
                  kExitBadRecords, path, "the rules take the 2 records of the 25m pool only");
  // The model's spread: 100 m (both pools) from the other three, then 200 m.
  const RecordSet all = ReadRecords(path);
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  double sum = 0.0;
  int n = 0;
  for (double held : {100.0, 200.0}) {
    RecordSet rest = all;
    rest.records.clear();
    for (const Record& x : all.records) {
      if (x.distance_m != held) rest.records.push_back(x);
    }
    const AerobicFitResult fit = FitAerobic(rest, options);
    for (const Record& x : all.records) {
      if (x.distance_m != held) continue;
      const double L = *PoolLengthMetres(x.pool);
      const double e =
          (RaceMinimumTime(fit.model, TurnsGeometry(L, kDefaultTurnGain), held) - x.time_s) /
          x.time_s;
      sum += e * e;
      ++n;
    }
  }
  ASSERT_EQ(n, 3);
  for (const auto& m : doc["methods"]) {
    if (m["method"] == "model") {
      EXPECT_NEAR(m["leave_one_out_rms"].get<double>(), std::sqrt(sum / n), 1e-12);
    }
  }
}

// The closing note describes the methods shown, and only those.
TEST(PredictCli, TheNoteDescribesTheMethodsShown) {
  const RunResult rule = RunCli({"predict", "--records", kMen, "--method", "riegel"});
  ASSERT_EQ(rule.exit_code, kExitOk) << Describe(rule);
  EXPECT_TRUE(Contains(rule.out, "The rule fits a curve through the records")) << rule.out;
  EXPECT_FALSE(Contains(rule.out, "optimal-pacing model")) << rule.out;
  const RunResult model = RunCli({"predict", "--records", kMen, "--method", "model"});
  ASSERT_EQ(model.exit_code, kExitOk) << Describe(model);
  EXPECT_TRUE(Contains(model.out, "starting from rest, with no dive and no turns.\n")) << model.out;
  EXPECT_FALSE(Contains(model.out, "rule")) << model.out;
  const RunResult all = RunCli({"predict", "--records", kMen});
  ASSERT_EQ(all.exit_code, kExitOk) << Describe(all);
  EXPECT_TRUE(Contains(all.out, "no turns; the three rules fit a curve")) << all.out;
}

// A fit of the paper's model predicts too (sigma 0, from rest), and says so.
TEST(PredictFromFit, PaperFitIsNamed) {
  const std::string fit =
      std::string(SWIMFIT_SOURCE_DIR) + "/tests/fuzz/corpus/fit_json/wang2006.json";
  const RunResult r = RunCli({"predict", "--fit", fit, "--distance", "100", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["model"]["name"], "wang2006");
  EXPECT_EQ(doc["model"]["sigma"].get<double>(), 0.0);
  EXPECT_FALSE(doc.contains("turns"));
}

// The turns model from the command line: its fit file names the model and
// the turn gain, and the pool of the predicted race sets its time.
TEST(PredictFromFit, TurnsFitPredictsEachPool) {
  testing_support::TempDir dir;
  const RunResult fit = RunCli({"fit", "--records", kMen, "--model", "aerobic-turns", "--json"});
  ASSERT_EQ(fit.exit_code, kExitOk) << Describe(fit);
  const auto doc = nlohmann::json::parse(fit.out);
  EXPECT_EQ(doc["model"]["name"], "aerobic-turns");
  EXPECT_DOUBLE_EQ(doc["model"]["turn_gain_m"].get<double>(), kDefaultTurnGain);
  EXPECT_EQ(doc["records"][5]["turns"], 29);  // 1500 m in a 50 m pool
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  const AerobicFitResult library = FitAerobic(ReadRecords(kMen), options);
  EXPECT_DOUBLE_EQ(doc["model"]["E0"].get<double>(), library.model.E0);
  const AerobicParameters p = library.model;
  const std::string path = dir.Write("fit.json", fit.out);
  const struct {
    const char* pool;
    double length_m;
    double distance;  // in the pool's unit
    int turns;
  } kPools[] = {{"50m", 50.0, 200.0, 3}, {"25m", 25.0, 200.0, 7}, {"25yd", 22.86, 200.0, 7}};
  for (const auto& pool : kPools) {
    SCOPED_TRACE(pool.pool);
    const RunResult r =
        RunCli({"predict", "--fit", path, "--distance", "200", "--pool", pool.pool, "--json"});
    ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
    const auto out = nlohmann::json::parse(r.out);
    const double distance_m = out["distance_m"].get<double>();
    EXPECT_EQ(out["turns"], pool.turns);
    EXPECT_DOUBLE_EQ(
        out["predicted_time"].get<double>(),
        RaceMinimumTime(p, TurnsGeometry(pool.length_m, kDefaultTurnGain), distance_m));
    EXPECT_NEAR(out["predicted_time"].get<double>(),
                AerobicMinimumTime(p, distance_m - pool.turns * kDefaultTurnGain), 1e-9);
  }
}

// The one-step form: the leave-one-out spread of the model with turns.
TEST(PredictCli, TurnsLeaveOneOutIsTheLibrarys) {
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  const AerobicParameters p = FitAerobic(ReadRecords(kMen), options).model;
  const RunResult one =
      RunCli({"predict", "--records", kMen, "--method", "model", "--model", "aerobic-turns",
              "--distances", "100,400", "--pool", "25m", "--json"});
  ASSERT_EQ(one.exit_code, kExitOk) << Describe(one);
  EXPECT_EQ(nlohmann::json::parse(one.out)["pool"], "25m");
  const auto m = nlohmann::json::parse(one.out)["methods"][0];
  EXPECT_DOUBLE_EQ(m["parameters"]["turn_gain_m"].get<double>(), kDefaultTurnGain);
  EXPECT_DOUBLE_EQ(m["predictions"][0]["predicted_time"].get<double>(),
                   RaceMinimumTime(p, TurnsGeometry(25.0, kDefaultTurnGain), 100.0));
  // Each held-out record in its own (50 m) pool, whatever --pool says: the
  // leave-one-out RMS of AerobicFit.LeaveOneDistanceOutOnTheWorldRecords.
  EXPECT_NEAR(m["leave_one_out_rms"].get<double>(), 0.01168, 0.00001);
}

// The one-step form through a given start: the library's fit and race.
TEST(PredictCli, GivenStartIsInTheFitAndTheRace) {
  const RunResult r =
      RunCli({"predict", "--records", kMen, "--method", "model", "--model", "aerobic-turns",
              "--start-time", "5.55", "--start-speed", "2.1", "--distances", "100,400", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto m = nlohmann::json::parse(r.out)["methods"][0];
  EXPECT_DOUBLE_EQ(m["parameters"]["start"]["time"].get<double>(), 5.55);
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  options.start = RaceStart{15.0, 5.55, 2.1};
  const AerobicFitResult fit = FitAerobic(ReadRecords(kMen), options);
  EXPECT_DOUBLE_EQ(m["parameters"]["b"].get<double>(), fit.model.b);
  EXPECT_DOUBLE_EQ(
      m["predictions"][1]["predicted_time"].get<double>(),
      RaceMinimumTime(fit.model, TurnsGeometry(50.0, kDefaultTurnGain, options.start), 400.0));
  ExpectUserError(
      RunCli({"predict", "--records", kMen, "--model", "aerobic-turns", "--start-time", "5.55"}),
      kExitUsage, "<command line>", "--start-time needs --start-speed");
}

// A start fitted to the records' splits: in the fit file, and in the race
// the prediction plans.
TEST(PredictFromFit, FittedStartIsInTheFitAndThePrediction) {
  testing_support::TempDir dir;
  std::string csv = "distance_m,time,pool,splits\n";
  for (const auto& r : ReadRecords(kMen).records) {
    csv += fmt::format("{},{},LCM,{}\n", r.distance_m, r.time_text,
                       r.distance_m == 200.0 ? "24.23;50.12;1:16.30;1:42.00" : "");
  }
  const std::string records = dir.Write("men.csv", csv);
  const RunResult fit = RunCli({"fit", "--records", records, "--model", "aerobic-turns",
                                "--fit-start", "--start-speed", "2.0", "--json"});
  ASSERT_EQ(fit.exit_code, kExitOk) << Describe(fit);
  const auto doc = nlohmann::json::parse(fit.out);
  const auto start = doc["model"]["start"];
  EXPECT_EQ(start["time_fitted"], true);
  EXPECT_DOUBLE_EQ(start["speed"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(start["distance_m"].get<double>(), 15.0);
  EXPECT_EQ(doc["fit"]["splits"]["laps"], 4);
  // The library's fit of the same records.
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  options.fit_start = true;
  const RecordSet set = ReadRecords(records);
  // The command's first guess: 15 m at the 50 m's mean speed.
  options.start = RaceStart{15.0, 15.0 / (set.records[0].distance_m / set.records[0].time_s), 2.0};
  const AerobicFitResult library = FitAerobic(set, options);
  EXPECT_DOUBLE_EQ(start["time"].get<double>(), library.start->time);
  EXPECT_DOUBLE_EQ(doc["fit"]["splits"]["rms_lap_error"].get<double>(), library.split_rms);

  const std::string path = dir.Write("fit.json", fit.out);
  const RunResult r = RunCli({"predict", "--fit", path, "--distance", "400", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto out = nlohmann::json::parse(r.out);
  EXPECT_EQ(out["model"]["name"], "aerobic-turns");
  EXPECT_DOUBLE_EQ(out["model"]["start"]["time"].get<double>(), library.start->time);
  EXPECT_DOUBLE_EQ(
      out["predicted_time"].get<double>(),
      RaceMinimumTime(library.model, TurnsGeometry(50.0, kDefaultTurnGain, library.start), 400.0));
}

// --compare-splits: real races beside the fit's optimal race of their
// distance, in their pool, with the fit's turns; the library's numbers.
TEST(PredictFromFit, CompareSplitsIsTheLibrarysComparison) {
  testing_support::TempDir dir;
  const RunResult fit = RunCli({"fit", "--records", kMen, "--model", "aerobic-turns", "--json"});
  ASSERT_EQ(fit.exit_code, kExitOk) << Describe(fit);
  const std::string path = dir.Write("fit.json", fit.out);
  const std::string race =
      std::string(SWIMFIT_SOURCE_DIR) + "/records/sunyang2012_men_400free_lcm.csv";
  const std::string csv = (dir.path() / "laps.csv").string();
  const RunResult r =
      RunCli({"predict", "--fit", path, "--compare-splits", race, "--json", "--csv", csv});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["model"]["name"], "aerobic-turns");
  ASSERT_EQ(doc["comparisons"].size(), 1u);
  const auto& c = doc["comparisons"][0];
  const FitModel model = ReadFitModelWithSupply(path);
  const AerobicParameters p{model.model.a, model.model.b, model.model.E0, model.sigma};
  const Record real = ReadRecords(race).records.front();
  const AerobicSplitComparison library =
      CompareAerobicSplits(p, real, race, std::nullopt, model.turn_gain, model.start);
  EXPECT_DOUBLE_EQ(c["model_time"].get<double>(), library.model_time);
  EXPECT_DOUBLE_EQ(c["model_time"].get<double>(),
                   RaceMinimumTime(p, TurnsGeometry(50.0, *model.turn_gain), 400.0));
  EXPECT_DOUBLE_EQ(c["rms_shape_interval_error"].get<double>(), library.rms_shape_interval_error);
  EXPECT_EQ(c["turns"], 7);
  ASSERT_EQ(c["rows"].size(), 8u);
  double laps = 0.0;
  for (const auto& row : c["rows"]) laps += row["model_interval"].get<double>();
  EXPECT_NEAR(laps, library.model_time, 1e-9);
  EXPECT_DOUBLE_EQ(c["rows"][7]["real_time"].get<double>(), 220.14);
  // The table for a spreadsheet: a header and a row a split.
  const std::string table = testing_support::ReadFile(csv);
  int rows = 0;
  for (char ch : table) rows += ch == '\n';
  EXPECT_EQ(rows, 1 + 8) << table;
  EXPECT_TRUE(Contains(table, "Sun Yang")) << table;

  const RunResult text = RunCli({"predict", "--fit", path, "--compare-splits", race});
  ASSERT_EQ(text.exit_code, kExitOk) << Describe(text);
  EXPECT_TRUE(Contains(text.out, "Real splits against the model: " + race + ":11")) << text.out;
  EXPECT_TRUE(Contains(text.out, "The model turns at every wall (1.8 m gained a push-off)"))
      << text.out;

  // Nothing to compare, a race the pool cannot hold, an input as output.
  ExpectUserError(RunCli({"predict", "--fit", path, "--compare-splits", race, "--distance", "200"}),
                  kExitBadRecords, race, "no record of 200 m with splits");
  ExpectUserError(RunCli({"predict", "--fit", path, "--compare-splits", kMen}), kExitBadRecords,
                  kMen, "no record has splits");
  const std::string odd =
      dir.Write("odd.csv", "distance_m,time,pool,splits\n75,40.00,LCM,12.00;25.00\n");
  ExpectUserError(RunCli({"predict", "--fit", path, "--compare-splits", odd}), kExitBadRecords,
                  odd + ":2", "whole number of pool lengths");
  // A split missing, or a last split that is not the final time: an error
  // naming the line. Splits every 100 m are placed.
  const std::string missing =
      dir.Write("missing.csv", "distance_m,time,pool,splits\n200,2:10.00,LCM,30.00;1:37.00\n");
  ExpectUserError(RunCli({"predict", "--fit", path, "--compare-splits", missing}), kExitBadRecords,
                  missing + ":2",
                  "2 splits and the finish on the 200 m race fall every 66.6667 m: splits fall "
                  "every 25 or 50 m, every length or every 100 m");
  const std::string hundreds = dir.Write(
      "hundreds.csv", "distance_m,time,pool,splits\n400,4:20.00,LCM,1:03.00;2:10.00;3:16.00\n");
  const RunResult placed =
      RunCli({"predict", "--fit", path, "--compare-splits", hundreds, "--json"});
  ASSERT_EQ(placed.exit_code, kExitOk) << Describe(placed);
  EXPECT_DOUBLE_EQ(
      nlohmann::json::parse(placed.out)["comparisons"][0]["split_every_m"].get<double>(), 100.0);
  const std::string typo = dir.Write(
      "typo.csv", "distance_m,time,pool,splits\n200,2:10.00,SCM,30.00;1:03.00;1:37.00;2:09.00\n");
  const std::string paper =
      std::string(SWIMFIT_SOURCE_DIR) + "/tests/fuzz/corpus/fit_json/wang2006.json";
  ExpectUserError(RunCli({"plan", "--fit", paper, "--compare-splits", typo}), kExitBadRecords,
                  typo + ":2",
                  "4 splits and the finish on the 200 m race fall every 40 m: splits fall every "
                  "25 or 50 m, every length or every 100 m (is a split missing, or is the last "
                  "one not the final time?)");
  const std::string before = testing_support::ReadFile(race);
  ExpectUserError(RunCli({"predict", "--fit", path, "--compare-splits", race, "--csv", race}),
                  kExitOutput, race, "refusing to overwrite an input file");
  EXPECT_EQ(testing_support::ReadFile(race), before);
  ExpectUserError(RunCli({"predict", "--fit", path}), kExitUsage, "<command line>",
                  "--fit needs --distance or --compare-splits");
}

TEST(PredictFromFit, TurnsBadInputIsAClearError) {
  ExpectUserError(
      RunCli({"fit", "--records", kMen, "--model", "aerobic-turns", "--turn-gain", "12"}),
      kExitUsage, "<command line>", "--turn-gain");
  ExpectUserError(RunCli({"fit", "--records", kMen, "--model", "aerobic", "--turn-gain", "1"}),
                  kExitUsage, "<command line>", "are for --model aerobic-turns");
  ExpectUserError(
      RunCli({"predict", "--records", kMen, "--model", "aerobic-turns", "--distances", "75"}),
      kExitUsage, "<command line>", "whole number of 50 m lengths");
  ExpectUserError(RunCli({"predict", "--records", kMen, "--model", "magic"}), kExitUsage,
                  "<command line>", "--model must be aerobic or aerobic-turns");
  ExpectUserError(RunCli({"predict", "--records", kMen, "--pool", "25yd"}), kExitUsage,
                  "<command line>", "--records predicts races in metres");
  // A record without its pool.
  testing_support::TempDir dir;
  const std::string no_pool =
      dir.Write("no_pool.csv", "distance_m,time\n50,25.00\n100,55.00\n200,2:00.00\n");
  ExpectUserError(RunCli({"fit", "--records", no_pool, "--model", "aerobic-turns"}),
                  kExitBadRecords, no_pool + ":2", "pool");
  // The start: with the turns model, both numbers, splits to fit it to.
  ExpectUserError(RunCli({"fit", "--records", kMen, "--model", "aerobic", "--start-time", "6"}),
                  kExitUsage, "<command line>", "are for --model aerobic-turns");
  ExpectUserError(
      RunCli({"fit", "--records", kMen, "--model", "aerobic-turns", "--start-time", "6"}),
      kExitUsage, "<command line>", "--start-time needs --start-speed");
  ExpectUserError(RunCli({"fit", "--records", kMen, "--model", "aerobic-turns", "--start-time",
                          "0.2", "--start-speed", "2"}),
                  kExitUsage, "<command line>", "--start-time");
  ExpectUserError(RunCli({"fit", "--records", kMen, "--model", "aerobic-turns", "--fit-start"}),
                  kExitBadRecords, kMen, "splits");
  // A turns fit file without its turn gain.
  const std::string fit = dir.Write(
      "fit.json",
      R"({"model": {"name": "aerobic-turns", "a": 0.32, "b": 2.0, "E0": 80.0, "sigma": 1.4}})");
  ExpectUserError(RunCli({"predict", "--fit", fit, "--distance", "100"}), kExitBadSpec, fit,
                  "model.turn_gain_m");
  const std::string bad_start = dir.Write(
      "bad_start.json",
      R"({"model": {"name": "aerobic-turns", "a": 0.32, "b": 2.0, "E0": 80.0, "sigma": 1.4,
          "turn_gain_m": 1.8, "start": {"distance_m": 15, "time": 5.5, "speed": 9.0}}})");
  ExpectUserError(RunCli({"predict", "--fit", bad_start, "--distance", "100"}), kExitBadSpec,
                  bad_start, "model.start.speed");
  // A fit whose swimmer is slower than any: the least store, no supply, a
  // dive (her races take about sqrt(a*d^3/E0): 1500 m in 29 hours). Named,
  // and nothing written.
  const std::string no_swimmer = dir.Write(
      "no_swimmer.json",
      R"({"model": {"name": "aerobic-turns", "a": 0.32, "b": 1.68, "E0": 0.1, "sigma": 0.0,
          "turn_gain_m": 1.8, "start": {"distance_m": 15, "time": 5.5, "speed": 1.9}}})");
  const std::string csv = (dir.path() / "no_swimmer.csv").string();
  ExpectUserError(
      RunCli({"predict", "--fit", no_swimmer, "--distance", "1500", "--csv", csv}), kExitInfeasible,
      no_swimmer,
      "its model cannot swim 1500 m in a 50m pool: with these parameters the race is slower "
      "than any swimmer's, below 0.2 m/s on average");
  EXPECT_FALSE(std::filesystem::exists(csv));
  // So do its split sheet and a comparison with a race of hers.
  ExpectUserError(RunCli({"splits", "--fit", no_swimmer, "--strategy", "optimal", "--distance",
                          "400", "--target", "4:00.00"}),
                  kExitInfeasible, no_swimmer,
                  "its model cannot swim 400 m in a 50m pool: with these parameters the race is "
                  "slower than any swimmer's");
  const std::string races =
      dir.Write("races.csv",
                "distance_m,time,pool,splits\n400,4:00.00,LCM,1:00.00;2:00.00;3:00.00;4:00.00\n");
  ExpectUserError(RunCli({"predict", "--fit", no_swimmer, "--compare-splits", races}),
                  kExitInfeasible, races + ":2",
                  "the fit's model for the 400 m race in a 50m pool: with these parameters the "
                  "race is slower than any swimmer's");
}

}  // namespace
}  // namespace test_predict
}  // namespace swimfit
