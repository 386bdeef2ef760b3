// `swimfit verify` and control/verify.hpp: the verdicts, what the command
// prints, and clear errors.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/control/optimal.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/control/transcription.hpp"
#include "swimfit/control/verify.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/model/arcs.hpp"
#include "swimfit/plotting/figures.hpp"

namespace swimfit {
namespace test_verify {
namespace {

using testing_support::Contains;
using testing_support::Describe;
using testing_support::ExpectUserError;
using testing_support::RunCli;
using testing_support::RunResult;

constexpr double kPaperB = 1.8024826393679267;

TEST(Verify, ThePaperOptimumAgrees) {
  const Verification v = VerifyOptimum({0.32, kPaperB, 176.0, 0.0}, 48.30);
  EXPECT_EQ(v.structure, "1,uc,0");
  EXPECT_EQ(v.verdict, Verdict::kAgrees);
  EXPECT_DOUBLE_EQ(
      v.candidate_distance,
      SolveOptimal(PaperCandidates(), {0.32, kPaperB, 176.0}, 48.30).winner().distance);
  EXPECT_DOUBLE_EQ(v.gap, v.candidate_distance - v.transcription_distance);
}

TEST(Verify, TheAerobicOptimumAgrees) {
  const AerobicParameters p{0.32, kPaperB, 100.0, 1.0};
  const Verification v = VerifyOptimum(p, 250.0);
  EXPECT_EQ(v.structure, "1,uc,B");
  EXPECT_EQ(v.verdict, Verdict::kAgrees);
  EXPECT_DOUBLE_EQ(v.candidate_distance, SolveAerobic(p, 250.0).distance);
}

// A store that runs out below the steady speed: {1,B}, which no
// unrestricted control beats.
TEST(Verify, TheAerobicOptimumAgreesWhenTheStoreRunsOutEarly) {
  const AerobicParameters p{0.32, 1.8, 0.1, 1.5};
  const Verification v = VerifyOptimum(p, 60.0);
  EXPECT_EQ(v.structure, "1,B");
  EXPECT_EQ(v.verdict, Verdict::kAgrees) << v.gap;
}

// The judgement alone, on a solved transcription: a candidate that falls
// short of it by more than the borrowed energy is worth is beaten; one far
// above it leaves the check inconclusive.
TEST(Verify, TheVerdictReadsTheGap) {
  const AerobicParameters p{0.32, kPaperB, 100.0, 1.0};
  const AerobicSolution s = SolveAerobic(p, 120.0);
  const TranscriptionResult tr = SolveTranscription({p.a, p.b, p.E0, p.sigma}, 120.0);
  ASSERT_TRUE(tr.converged);
  const Verification right = JudgeAgainstTranscription(p.a, s.distance, s.Vc, tr);
  EXPECT_EQ(right.verdict, Verdict::kAgrees);
  const Verification short_by_a_cm = JudgeAgainstTranscription(p.a, s.distance - 0.01, s.Vc, tr);
  EXPECT_EQ(short_by_a_cm.verdict, Verdict::kBeaten);
  const Verification too_far = JudgeAgainstTranscription(p.a, s.distance + 0.01, s.Vc, tr);
  EXPECT_EQ(too_far.verdict, Verdict::kInconclusive);
  // A candidate that is not a number agrees with nothing.
  const Verification nan = JudgeAgainstTranscription(p.a, std::nan(""), s.Vc, tr);
  EXPECT_EQ(nan.verdict, Verdict::kInconclusive);
  EXPECT_EQ(JudgeAgainstTranscription(p.a, s.distance, std::nan(""), tr).verdict,
            Verdict::kInconclusive);
  EXPECT_STREQ(VerdictName(Verdict::kBeaten), "beaten");
}

TEST(VerifyCli, TablePerRaceAndExitZero) {
  const RunResult r =
      RunCli({"verify", "--b", "1.8024826393679267", "--E0", "176", "--tf", "21.98,1:45.35"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "{1}")) << r.out;
  EXPECT_TRUE(Contains(r.out, "{1,uc,0}")) << r.out;
  EXPECT_TRUE(Contains(r.out, "105.350")) << r.out;
  EXPECT_TRUE(Contains(r.out, "Every race agrees")) << r.out;
  EXPECT_EQ(r.err, "");
}

TEST(VerifyCli, JsonForTheAerobicModel) {
  const RunResult r =
      RunCli({"verify", "--b", "1.8", "--E0", "100", "--sigma", "1.5", "--tf", "120", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["model"]["sigma"], 1.5);
  EXPECT_EQ(doc["transcription"]["intervals"], 400);
  ASSERT_EQ(doc["races"].size(), 1u);
  const auto& race = doc["races"][0];
  EXPECT_EQ(race["structure"], "1,uc,B");
  EXPECT_EQ(race["verdict"], "agrees");
  EXPECT_DOUBLE_EQ(race["candidate_distance"].get<double>(),
                   SolveAerobic({0.32, 1.8, 100.0, 1.5}, 120.0).distance);
  EXPECT_EQ(doc["verified"], true);
  // --csv: the same race, a header row and a row, at the table's precision.
  testing_support::TempDir dir;
  const std::string csv = (dir.path() / "races.csv").string();
  const RunResult c = RunCli(
      {"verify", "--b", "1.8", "--E0", "100", "--sigma", "1.5", "--tf", "120", "--csv", csv});
  ASSERT_EQ(c.exit_code, kExitOk) << Describe(c);
  const std::string table = testing_support::ReadFile(csv);
  EXPECT_EQ(table.substr(0, table.find('\n')),
            "tf_s,structure,candidate_method,candidate_distance_m,transcription_distance_m,gap_m,"
            "gap_lower_m,gap_upper_m,borrowed_energy_jpkg,verdict");
  EXPECT_TRUE(Contains(table, fmt::format("\n120.000,\"1,uc,B\",aerobic optimum,{:.9f},",
                                          race["candidate_distance"].get<double>())))
      << table;
  EXPECT_TRUE(Contains(table, ",agrees\n")) << table;
}

// Two intervals cannot follow the optimum: the check says so, and fails.
TEST(VerifyCli, TooFewIntervalsAreInconclusive) {
  const RunResult r =
      RunCli({"verify", "--b", "1.8", "--E0", "176", "--tf", "60", "--intervals", "2", "--json"});
  EXPECT_EQ(r.exit_code, kExitVerificationFailed) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["races"][0]["verdict"], "inconclusive");
  EXPECT_EQ(doc["verified"], false);
}

// A fit of the aerobic model carries its sigma to verify; the paper's
// commands refuse it rather than drop sigma.
TEST(VerifyCli, TakesTheSupplyOfAnAerobicFit) {
  testing_support::TempDir dir;
  const std::string women =
      std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_women_freestyle_lcm.csv";
  const RunResult fit = RunCli({"fit", "--records", women, "--model", "aerobic", "--json"});
  ASSERT_EQ(fit.exit_code, kExitOk) << Describe(fit);
  const std::string path = dir.Write("aerobic.json", fit.out);
  const double sigma = nlohmann::json::parse(fit.out)["model"]["sigma"].get<double>();
  const RunResult r = RunCli({"verify", "--fit", path, "--tf", "240", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(doc["model"]["sigma"].get<double>(), sigma);
  EXPECT_EQ(doc["races"][0]["structure"], "1,uc,B");
  // It says where the aerobic model's plan is.
  const RunResult plan = RunCli({"plan", "--fit", path, "--distance", "100"});
  ExpectUserError(plan, kExitBadSpec, path, "a fit of the aerobic model");
  EXPECT_NE(plan.err.find("`swimfit predict --fit`"), std::string::npos) << plan.err;
}

// The structure map's boundaries: without a supply, Tc and the end of the
// {1,0} band at Tc + 1/(2*a*V(Tc)) (control/optimal.hpp); with one, the
// onset of the cruise is where the solver's structure changes.
TEST(StructureMap, BoundariesAreTheSolversOwn) {
  const AerobicParameters p{0.32, kPaperB, 176.0, 0.0};
  const std::vector<StructureMapRow> rows = StructureMapData(p, 2.0, 5);
  ASSERT_EQ(rows.size(), 5u);
  const ModelParameters dry{p.a, p.b, p.E0};
  const double Tc = CriticalTime(dry);
  EXPECT_NEAR(rows[0].critical_time, Tc, 1e-9 * Tc);
  const double V_Tc = FullThrust(p.a, p.b, 0.0, Tc).V;
  EXPECT_NEAR(rows[0].cruise_onset, Tc + 1.0 / (2.0 * p.a * V_Tc), 1e-5);
  for (const auto& row : rows) {
    AerobicParameters q = p;
    q.sigma = row.sigma;
    EXPECT_EQ(SolveAerobic(q, 0.99 * row.critical_time).structure, "1") << row.sigma;
    EXPECT_EQ(
        SolveAerobic(q, row.cruise_onset * (1 + 1e-6)).structure.find("uc") != std::string::npos,
        true)
        << row.sigma;
    EXPECT_EQ(SolveAerobic(q, 0.5 * (row.critical_time + row.cruise_onset)).structure,
              row.sigma > 0.0 ? "1,B" : "1,0")
        << row.sigma;
  }
}

TEST(VerifyCli, PlotsTheStructureMapWithTheRaces) {
  testing_support::TempDir dir;
  const std::string figs = (dir.path() / "figs").string();
  const RunResult r = RunCli(
      {"verify", "--b", "1.8", "--E0", "100", "--sigma", "1.3", "--tf", "30,240", "--plots", figs});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  for (const char* ext : {".csv", ".gp", ".svg", ".png"}) {
    EXPECT_TRUE(std::filesystem::exists(figs + "/structure_map" + ext)) << ext;
  }
  const std::string csv = testing_support::ReadFile(figs + "/structure_map.csv");
  EXPECT_TRUE(Contains(csv, "1,uc,B")) << csv.substr(0, 400);
  ExpectUserError(
      RunCli({"verify", "--b", "1.8", "--E0", "100", "--tf", "30", "--v0", "1", "--plots", figs}),
      kExitUsage, "<command line>", "--v0");
}

TEST(VerifyCli, BadOptionsAreUsageErrors) {
  ExpectUserError(RunCli({"verify", "--b", "1.8", "--E0", "176", "--tf", "60", "--sigma", "-1"}),
                  kExitUsage, "<command line>", "--sigma");
  ExpectUserError(RunCli({"verify", "--b", "1.8", "--E0", "176", "--tf", "60", "--intervals", "1"}),
                  kExitUsage, "<command line>", "--intervals");
  ExpectUserError(RunCli({"verify", "--b", "1.8", "--E0", "176", "--tf", "0"}), kExitUsage,
                  "<command line>", "--tf");
  ExpectUserError(RunCli({"verify", "--b", "1.8", "--E0", "176", "--tf", "1:xx"}), kExitUsage,
                  "<command line>", "--tf");
  ExpectUserError(RunCli({"verify", "--tf", "60"}), kExitUsage, "<command line>", "give the model");
  ExpectUserError(RunCli({"verify", "--b", "1.8", "--E0", "176", "--tf", "60", "--v0", "3"}),
                  kExitUsage, "<command line>", "--v0");
}

}  // namespace
}  // namespace test_verify
}  // namespace swimfit
