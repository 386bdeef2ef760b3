// The swimfit command line, end to end: the real binary (SWIMFIT_CLI) run
// through the shell with stdout and stderr captured to files. Every user
// error must give its documented exit code (core/error.hpp), name the file and
// line and the reason on stderr, and print nothing on stdout.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support.hpp"
#include "swimfit/control/optimal.hpp"
#include "swimfit/core/error.hpp"

namespace swimfit {
namespace test_cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace testing_support;

const std::string kSource = SWIMFIT_SOURCE_DIR;
const std::string kSydney = kSource + "/records/sydney2000_men_freestyle_lcm.csv";
const std::string kTokyo = kSource + "/records/tokyo2020_men_freestyle_lcm.csv";

json ParseJson(const RunResult& r) {
  try {
    return json::parse(r.out);
  } catch (const json::exception& e) {
    ADD_FAILURE() << "stdout is not JSON: " << e.what() << "\n" << Describe(r);
    return json();
  }
}

// ---------------------------------------------------------------------------

TEST(CliBasics, Version) {
  const RunResult r = RunCli({"--version"});
  EXPECT_EQ(r.exit_code, kExitOk) << Describe(r);
  // "swimfit X.Y.Z\n": three dot-separated numbers.
  const std::string prefix = "swimfit ";
  ASSERT_EQ(r.out.rfind(prefix, 0), 0u) << Describe(r);
  const std::string version =
      r.out.substr(prefix.size(), r.out.find_last_not_of(" \n") + 1 - prefix.size());
  ASSERT_EQ(std::count(version.begin(), version.end(), '.'), 2) << version;
  ASSERT_EQ(version.find_first_not_of("0123456789."), std::string::npos) << version;
  // The same version as the JSON document carries.
  const RunResult fit = RunCli({"fit", testing_support::kOneCandidateSpec, "--json"});
  ASSERT_EQ(fit.exit_code, kExitOk) << Describe(fit);
  EXPECT_EQ(ParseJson(fit).value("swimfit_version", ""), version);
}

TEST(CliBasics, Help) {
  const RunResult r = RunCli({"--help"});
  EXPECT_EQ(r.exit_code, kExitOk) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "fit")) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "check")) << Describe(r);
}

TEST(CliBasics, NoSubcommandFails) {
  const RunResult r = RunCli({});
  EXPECT_NE(r.exit_code, kExitOk) << Describe(r);
  EXPECT_TRUE(Contains(r.err, "subcommand")) << Describe(r);
}

TEST(CliBasics, AMisspelledSubcommandIsNamedWithTheNearestOne) {
  RunResult r = RunCli({"fitt", "fits/wang2006.toml"});
  EXPECT_GE(r.exit_code, 100) << "a CLI11 parse error code: " << Describe(r);
  EXPECT_TRUE(Contains(r.err, "unknown subcommand 'fitt' (did you mean fit?)")) << Describe(r);
  EXPECT_TRUE(Contains(r.err, "the subcommands are fit, check,")) << Describe(r);
  EXPECT_TRUE(r.out.empty()) << Describe(r);
  r = RunCli({"-v", "plna"});
  EXPECT_TRUE(Contains(r.err, "(did you mean plan?)")) << Describe(r);
  r = RunCli({"xyzzy"});
  EXPECT_TRUE(Contains(r.err, "unknown subcommand 'xyzzy'; the subcommands are")) << Describe(r);
}

// Every subcommand's --help ends with an example and what it needs, and
// each example runs as printed (in a scratch copy of the shipped fits and
// records, with my_swimmer.csv a real record file).
TEST(CliHelp, EveryExampleRunsAsPrinted) {
  TempDir dir;
  const fs::path root = SWIMFIT_SOURCE_DIR;
  fs::copy(root / "fits", dir.path() / "fits");
  fs::copy(root / "records", dir.path() / "records");
  fs::copy_file(root / "records" / "example_club_swimmer_scm.csv", dir.path() / "my_swimmer.csv");
  const std::string cli = Quote(SWIMFIT_CLI);
  const std::string in_dir = "cd " + Quote(dir.path().string()) + " && ";
  ASSERT_EQ(RunShell(in_dir + "(" + cli + " fit fits/wang2006.toml --json > fit.json)").exit_code,
            0);
  // In this order, so that batch finds what synthesize wrote.
  for (const char* name : {"fit", "check", "plot", "plan", "simulate", "synthesize", "batch",
                           "predict", "verify", "splits", "report"}) {
    const RunResult help = RunCli({name, "--help"});
    ASSERT_EQ(help.exit_code, 0) << name;
    const auto at = help.out.find("\nExample:\n  swimfit ");
    ASSERT_NE(at, std::string::npos) << name << " --help has no example:\n" << help.out;
    EXPECT_TRUE(Contains(help.out, "\nNeeds: ")) << name;
    const auto start = at + std::string("\nExample:\n  swimfit ").size();
    const std::string example = help.out.substr(start, help.out.find('\n', start) - start);
    EXPECT_EQ(example.rfind(std::string(name) + " ", 0), 0u) << "the example of " << name;
    const RunResult run = RunShell(in_dir + cli + " " + example);
    EXPECT_EQ(run.exit_code, kExitOk) << "swimfit " << example << "\n" << Describe(run);
  }
  EXPECT_TRUE(fs::exists(dir.path() / "report.html"));
  EXPECT_TRUE(fs::exists(dir.path() / "results.csv"));
}

TEST(CliHelp, TheModelOptionsSayWhatBAndE0AreInASwimmersWords) {
  const RunResult help = RunCli({"plan", "--help"});
  EXPECT_TRUE(Contains(help.out, "the most propulsive force the swimmer can make, per kg"))
      << help.out;
  EXPECT_TRUE(Contains(help.out, "her anaerobic capacity")) << help.out;
  EXPECT_TRUE(Contains(RunCli({"fit", "--help"}).out, "relative (default, the paper's)"));
}

// ---------------------------------------------------------------------------
// Fits that work.

TEST(CliFit, PaperReport) {
  const RunResult r = RunCli({"fit", "fits/wang2006.toml"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "{1,uc,0}")) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "176")) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "winner: {1,uc,0}")) << Describe(r);
  EXPECT_EQ(r.err, "") << Describe(r);
}

// The candidates that hold {1,uc,0}'s proven optimum are solved by placing
// it in them; searching every structure instead (the independent check)
// gives the same report to the digit, with one line more that says so, and
// the same JSON at the precision the report prints.
TEST(CliFit, SearchingEveryStructureGivesThePlacedOptimaReport) {
  const RunResult placed = RunCli({"fit", "fits/wang2006.toml"});
  const RunResult searched = RunCli({"fit", "fits/wang2006.toml", "--search-every-structure"});
  ASSERT_EQ(placed.exit_code, kExitOk) << Describe(placed);
  ASSERT_EQ(searched.exit_code, kExitOk) << Describe(searched);
  const std::string line =
      "  the switch times of every candidate with a free arc but {1,uc,0} searched (grid + "
      "BFGS), not solved at their proven optimum\n";
  const std::size_t at = searched.out.find(line);
  ASSERT_NE(at, std::string::npos) << searched.out;
  EXPECT_FALSE(Contains(placed.out, "switch times searched"));
  EXPECT_EQ(std::string(searched.out).erase(at, line.size()), placed.out);
  const RunResult placed_json = RunCli({"fit", "fits/wang2006.toml", "--json"});
  const RunResult searched_json =
      RunCli({"fit", "fits/wang2006.toml", "--json", "--search-every-structure"});
  const json p = ParseJson(placed_json), q = ParseJson(searched_json);
  ASSERT_EQ(p["candidates"].size(), q["candidates"].size());
  for (std::size_t i = 0; i < p["candidates"].size(); ++i) {
    const json& x = p["candidates"][i];
    const json& y = q["candidates"][i];
    SCOPED_TRACE(x["structure"].get<std::string>());
    // The searched fits stop within Ceres' tolerance of the same minimum:
    // 5e-7 J/kg in E0 apart at most (the report prints 1e-4). The singular
    // families' costs agree to rounding. A bang-bang candidate's search
    // stops short of its family's optimum (by 2.5e-11 of the cost for
    // {1,0,1,0,1,0}), never beyond it.
    EXPECT_NEAR(x["E0"]["value"].get<double>(), y["E0"]["value"].get<double>(), 1e-6);
    const double cost = x["cost"].get<double>();
    if (SwimsTheGlobalOptimum(Structure::Parse(x["structure"].get<std::string>()))) {
      EXPECT_NEAR(cost, y["cost"].get<double>(), 1e-12 * cost);
    } else {
      EXPECT_LE(cost, y["cost"].get<double>() + 1e-14 * cost);
      EXPECT_NEAR(cost, y["cost"].get<double>(), 1e-10 * cost);
    }
    EXPECT_EQ(x["effective_at_records"], y["effective_at_records"]);
  }
  // The singular families share {1,uc,0}'s fit, and say so; searched, each
  // is its own.
  for (std::size_t i = 0; i < p["candidates"].size(); ++i) {
    const json& x = p["candidates"][i];
    const std::string structure = x["structure"].get<std::string>();
    const bool shares = SwimsTheGlobalOptimum(Structure::Parse(structure)) && structure != "1,uc,0";
    EXPECT_EQ(x.contains("shares_fit_of"), shares) << structure;
    if (shares) {
      EXPECT_EQ(x["shares_fit_of"], "1,uc,0");
    }
    EXPECT_FALSE(q["candidates"][i].contains("shares_fit_of")) << structure;
  }
  EXPECT_EQ(p["model"], q["model"]);
  EXPECT_EQ(p["regression"], q["regression"]);
  EXPECT_FALSE(p["solver"]["search_every_structure"].get<bool>());
  EXPECT_TRUE(q["solver"]["search_every_structure"].get<bool>());
  // The aerobic models have no candidates to search.
  const RunResult aerobic = RunCli({"fit", "--records", "records/wr2025_men_freestyle_lcm.csv",
                                    "--model", "aerobic", "--search-every-structure"});
  EXPECT_EQ(aerobic.exit_code, kExitUsage) << Describe(aerobic);
  EXPECT_TRUE(Contains(aerobic.err, "--search-every-structure")) << Describe(aerobic);
}

void ExpectNumber(const json& j, const std::string& key) {
  ASSERT_TRUE(j.contains(key)) << key << " missing in " << j.dump().substr(0, 500);
  EXPECT_TRUE(j[key].is_number()) << key << " = " << j[key].dump();
}

TEST(CliFit, PaperJson) {
  const RunResult r = RunCli({"fit", "fits/wang2006.toml", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const json j = ParseJson(r);
  ASSERT_TRUE(j.is_object());

  ASSERT_TRUE(j.contains("model"));
  for (const char* key : {"a", "b", "Ve", "r", "E0"}) ExpectNumber(j["model"], key);
  EXPECT_DOUBLE_EQ(j["model"]["a"].get<double>(), 0.32);
  EXPECT_NEAR(j["model"]["b"].get<double>(), 1.802483, 5e-7);
  const double E0 = j["model"]["E0"].get<double>();
  EXPECT_GT(E0, 176.0);
  EXPECT_LT(E0, 177.0);

  ASSERT_TRUE(j.contains("E0_interval"));
  ASSERT_TRUE(j["E0_interval"].is_array());
  ASSERT_EQ(j["E0_interval"].size(), 2u);
  EXPECT_TRUE(j["E0_interval"][0].is_number());
  EXPECT_TRUE(j["E0_interval"][1].is_number());
  EXPECT_LT(j["E0_interval"][0].get<double>(), E0);
  EXPECT_GT(j["E0_interval"][1].get<double>(), E0);

  EXPECT_EQ(j.value("structure", ""), "1,uc,0");
  ExpectNumber(j, "critical_time");
  EXPECT_GT(j["critical_time"].get<double>(), 0.0);
  EXPECT_LT(j["critical_time"].get<double>(), 48.30);

  ASSERT_TRUE(j.contains("standard_errors"));
  EXPECT_TRUE(j["standard_errors"].is_object());
  EXPECT_TRUE(j["standard_errors"].contains("E0"));

  ASSERT_TRUE(j.contains("solver"));
  for (const char* stage : {"stage1", "stage2"}) {
    ASSERT_TRUE(j["solver"].contains(stage)) << stage;
    EXPECT_TRUE(j["solver"][stage].is_object()) << stage;
  }

  ASSERT_TRUE(j.contains("records"));
  ASSERT_EQ(j["records"].size(), 3u);
  int stage2 = 0;
  for (const json& rec : j["records"]) {
    for (const char* key : {"distance_m", "time", "stage", "predicted_distance", "relative_error",
                            "predicted_time"}) {
      ExpectNumber(rec, key);
    }
    const double d = rec["distance_m"].get<double>();
    EXPECT_EQ(rec["stage"].get<int>(), d == 50.0 ? 1 : 2) << d;
    if (rec["stage"].get<int>() != 2) continue;
    ++stage2;
    ASSERT_TRUE(rec.contains("plan")) << d;
    for (const char* key : {"t1", "t2", "cruise_speed", "cruise_force"}) {
      ExpectNumber(rec["plan"], key);
    }
    EXPECT_LT(rec["plan"]["t1"].get<double>(), rec["plan"]["t2"].get<double>());
    EXPECT_LT(rec["plan"]["t2"].get<double>(), rec["time"].get<double>());
  }
  EXPECT_EQ(stage2, 2);
}

double FittedB(const RunResult& r) {
  const json j = ParseJson(r);
  if (!j.contains("model")) return 0.0;
  return j["model"].value("b", 0.0);
}

TEST(CliFit, RecalibrateFromARecordFile) {
  const RunResult r =
      RunCli({"fit", "--records", "records/tokyo2020_men_freestyle_lcm.csv", "--json"});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const json j = ParseJson(r);
  EXPECT_EQ(j["records"].size(), 3u);
  // Faster records, a stronger swimmer than Sydney's b = 1.8025.
  const double b = FittedB(r);
  EXPECT_GT(b, 1.81);
  const RunResult report = RunCli({"fit", "--records", "records/tokyo2020_men_freestyle_lcm.csv"});
  EXPECT_EQ(report.exit_code, kExitOk) << Describe(report);
  EXPECT_TRUE(Contains(report.out, "winner:")) << Describe(report);

  const RunResult drag = RunCli(
      {"fit", "--records", "records/tokyo2020_men_freestyle_lcm.csv", "--drag", "0.47", "--json"});
  ASSERT_EQ(drag.exit_code, kExitOk) << Describe(drag);
  const json jd = ParseJson(drag);
  EXPECT_DOUBLE_EQ(jd["model"]["a"].get<double>(), 0.47);
  // More drag needs more force for the same 50 m.
  EXPECT_GT(FittedB(drag), b + 0.1);
}

// ---------------------------------------------------------------------------
// Bad record files.

class CliBadRecords : public ::testing::Test {
 protected:
  // Writes `text` as bad.csv and fits it.
  RunResult FitRecords(const std::string& text) {
    path_ = dir_.Write("bad.csv", text);
    return RunCli({"fit", "--records", path_});
  }
  TempDir dir_;
  std::string path_;
};

TEST_F(CliBadRecords, MissingTimeColumn) {
  const RunResult r = FitRecords("distance_m,athlete\n50,A\n100,B\n200,C\n");
  ExpectUserError(r, kExitBadRecords, path_ + ":1", "missing required column 'time'");
}

TEST_F(CliBadRecords, UnparsableTime) {
  const RunResult r =
      FitRecords("# a comment\ndistance_m,time\n50,21.98\n100,4x8.30\n200,1:45.35\n");
  ExpectUserError(r, kExitBadRecords, path_ + ":4", "'4x8.30' is not a time");
}

TEST_F(CliBadRecords, NegativeTime) {
  const RunResult r = FitRecords("distance_m,time\n50,21.98\n\n100,-48.30\n200,1:45.35\n");
  ExpectUserError(r, kExitBadRecords, path_ + ":4", "negative");
}

TEST_F(CliBadRecords, TimesNotGrowing) {
  // Plausible speeds (1.25 and 2.56 m/s), but 100 m faster than 50 m.
  const RunResult r = FitRecords("distance_m,time\n50,40.00\n100,39.00\n200,1:45.35\n");
  ExpectUserError(r, kExitBadRecords, path_ + ":3", "times must grow with distance");
}

TEST_F(CliBadRecords, DuplicateDistance) {
  const RunResult r = FitRecords("distance_m,time\n50,21.98\n100,48.30\n100,49.00\n");
  ExpectUserError(r, kExitBadRecords, path_ + ":4", "duplicate distance 100 m");
}

TEST_F(CliBadRecords, OnlyOneRecord) {
  const RunResult r = FitRecords("distance_m,time\n50,21.98\n");
  // A problem of the whole file: no line number.
  ExpectUserError(r, kExitBadRecords, path_, "1 record found");
}

// ---------------------------------------------------------------------------
// Bad specs.

class CliBadSpec : public ::testing::Test {
 protected:
  RunResult FitSpecText(const std::string& text) {
    path_ = dir_.Write("bad.toml", text);
    return RunCli({"fit", path_});
  }
  std::string Header() const { return "name = \"x\"\nrecords = \"" + kSydney + "\"\n"; }
  TempDir dir_;
  std::string path_;
};

TEST_F(CliBadSpec, TomlSyntaxError) {
  const RunResult r = FitSpecText(Header() + "[model\na = 0.32\n");
  ExpectUserError(r, kExitBadSpec, path_ + ":3", "TOML syntax error");
}

TEST_F(CliBadSpec, UnknownKey) {
  const RunResult r = FitSpecText(Header() + "[model]\na = 0.32\ndrag = 0.3\n");
  ExpectUserError(r, kExitBadSpec, path_ + ":5", "unknown key 'drag'");
}

TEST_F(CliBadSpec, BadResidual) {
  const RunResult r = FitSpecText(Header() + "[stage2]\nresidual = \"squared\"\n");
  ExpectUserError(r, kExitBadSpec, path_ + ":4", "unknown residual 'squared'");
}

TEST_F(CliBadSpec, MissingRecordsFile) {
  const RunResult r = FitSpecText("name = \"x\"\nrecords = \"no_such_records.csv\"\n");
  ExpectUserError(r, kExitBadSpec, path_ + ":2", "does not exist");
}

// ---------------------------------------------------------------------------
// Records the model cannot explain, and bad options.

// A fit takes one record set. A batch file with a `set` column checks the
// order of times only within each set, so mixing sets could otherwise pair
// set A's 50 m (40 s) with set B's faster 100 m (35 s), an empty E0 interval.
// The fit refuses the mixed file instead (the interval check itself, exit 5,
// is reachable only through the library: test_calibration.cpp).
const char kMixedSets[] =
    "distance_m,time,set\n"
    "50,40.00,A\n"
    "200,150.00,A\n"
    "100,35.00,B\n";

TEST(CliMixedSets, MoreThanOneSetExits3) {
  TempDir dir;
  const std::string path = dir.Write("batch.csv", kMixedSets);
  const RunResult r = RunCli({"fit", "--records", path});
  ExpectUserError(r, kExitBadRecords, path + ":4", "more than one record set");
}

TEST(CliOptions, BadResidual) {
  const RunResult r = RunCli({"fit", "--records", kSydney, "--residual", "squared"});
  EXPECT_EQ(r.exit_code, kExitUsage) << Describe(r);
  EXPECT_EQ(r.out, "") << Describe(r);
  EXPECT_TRUE(Contains(r.err, "--residual")) << Describe(r);
  EXPECT_TRUE(Contains(r.err, "'squared'")) << Describe(r);
}

TEST(CliOptions, BadDrag) {
  for (const char* drag : {"-0.32", "0"}) {
    const RunResult r = RunCli({"fit", "--records", kSydney, "--drag", drag});
    EXPECT_EQ(r.exit_code, kExitUsage) << drag << "\n" << Describe(r);
    EXPECT_EQ(r.out, "") << Describe(r);
    EXPECT_TRUE(Contains(r.err, "--drag")) << Describe(r);
  }
  // Not a number at all: CLI11's own conversion error, with CLI11's own exit
  // code (core/error.hpp: CLI11 uses 100-127; ours stay below).
  const RunResult r = RunCli({"fit", "--records", kSydney, "--drag", "abc"});
  EXPECT_GE(r.exit_code, 100) << Describe(r);
  EXPECT_LE(r.exit_code, 127) << Describe(r);
  EXPECT_EQ(r.out, "") << Describe(r);
  EXPECT_TRUE(Contains(r.err, "--drag")) << Describe(r);
}

// ---------------------------------------------------------------------------
// --out DIR.

std::vector<std::string> Entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(CliOut, WritesReportAndJson) {
  TempDir dir;
  const fs::path out = dir.path() / "results" / "sydney";  // parents are created
  const RunResult r = RunCli({"fit", testing_support::kOneCandidateSpec, "--out", out.string()});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  EXPECT_EQ(Entries(out), (std::vector<std::string>{"fit.json", "report.txt"}))
      << "no temporary files may be left behind";
  EXPECT_EQ(ReadFile(out / "report.txt"), r.out);
  const json j = json::parse(ReadFile(out / "fit.json"));
  EXPECT_EQ(j.value("structure", ""), "1,uc,0");
}

// --csv: the records against the fit, one header row with units and a row
// per record, the same numbers as the JSON at the report's precision.
TEST(CliOut, CsvHoldsTheRecordsTable) {
  TempDir dir;
  const std::string csv = (dir.path() / "records.csv").string();
  const RunResult r = RunCli({"fit", "--records", kSydney, "--json", "--csv", csv});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const json doc = json::parse(r.out);
  const std::string table = ReadFile(csv);
  EXPECT_EQ(table.substr(0, table.find('\n')),
            "distance_m,time_s,stage,predicted_distance_m,distance_error_pct,predicted_time_s,"
            "time_error_pct,structure");
  EXPECT_TRUE(Contains(table, fmt::format("\n100,48.30,2,{:.4f},",
                                          doc["records"][1]["predicted_distance"].get<double>())))
      << table;
  EXPECT_TRUE(
      Contains(table, fmt::format(",{:.3f},", doc["records"][2]["predicted_time"].get<double>())))
      << table;
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 4);

  const std::string women = kSource + "/records/wr2025_women_freestyle_lcm.csv";
  const RunResult a =
      RunCli({"fit", "--records", women, "--model", "aerobic-turns", "--json", "--csv", csv});
  ASSERT_EQ(a.exit_code, kExitOk) << Describe(a);
  const std::string aerobic = ReadFile(csv);
  EXPECT_EQ(aerobic.substr(0, aerobic.find('\n')),
            "distance_m,time_s,pool_length_m,predicted_time_s,time_error_pct,structure");
  EXPECT_TRUE(Contains(
      aerobic, fmt::format("\n1500,920.48,50,{:.3f},",
                           json::parse(a.out)["records"][5]["predicted_time"].get<double>())))
      << aerobic;
  EXPECT_EQ(std::count(aerobic.begin(), aerobic.end(), '\n'), 7);
}

TEST(CliOut, RefusesToOverwriteAnInput) {
  TempDir dir;
  // The records file is called fit.json and lives in the output directory:
  // writing fit.json would destroy the input.
  const fs::path input = dir.path() / "fit.json";
  fs::copy_file(kSydney, input);
  const std::string before = ReadFile(input);
  const RunResult r = RunCli({"fit", "--records", input.string(), "--out", dir.path().string()});
  ExpectUserError(r, kExitOutput, input.string(), "refusing to overwrite an input file");
  EXPECT_EQ(ReadFile(input), before);
  EXPECT_EQ(Entries(dir.path()), std::vector<std::string>{"fit.json"});
}

TEST(CliOut, FailedFitCreatesNothing) {
  TempDir dir;
  const std::string bad = dir.Write("bad.csv", "distance_m,time\n50,21.98\n100,-48.30\n");
  const fs::path out = dir.path() / "out";
  const RunResult r = RunCli({"fit", "--records", bad, "--out", out.string()});
  EXPECT_EQ(r.exit_code, kExitBadRecords) << Describe(r);
  EXPECT_FALSE(fs::exists(out)) << "a failed fit must not create its output directory";

  // A file that reads but cannot be fitted, into an existing directory.
  const std::string batch = dir.Write("batch.csv", kMixedSets);
  fs::create_directories(out);
  const RunResult mixed = RunCli({"fit", "--records", batch, "--out", out.string()});
  EXPECT_EQ(mixed.exit_code, kExitBadRecords) << Describe(mixed);
  EXPECT_TRUE(Entries(out).empty());
}

// ---------------------------------------------------------------------------
// swimfit check.

TEST(CliCheck, PaperSpecPasses) {
  const RunResult r = RunCli({"check", "fits/wang2006.toml"});
  EXPECT_EQ(r.exit_code, kExitOk) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "all fitted values within tolerance")) << Describe(r);
}

// Replaces the first line of `text` that starts with `start` by `line`.
bool ReplaceLine(std::string& text, const std::string& start, const std::string& line) {
  const std::size_t at = text.find("\n" + start);
  if (at == std::string::npos) return false;
  const std::size_t end = text.find('\n', at + 1);
  text.replace(at + 1, end == std::string::npos ? std::string::npos : end - at - 1, line);
  return true;
}

// The first line of `text` that starts with `start` (without its newline),
// or "" if there is none.
std::string LineStartingWith(const std::string& text, const std::string& start) {
  const std::size_t at = text.find("\n" + start);
  if (at == std::string::npos) return "";
  const std::size_t end = text.find('\n', at + 1);
  return text.substr(at + 1, end == std::string::npos ? std::string::npos : end - at - 1);
}

TEST(CliCheck, MovedValueFails) {
  TempDir dir;
  std::string spec = ReadFile(kSource + "/fits/wang2006.toml");
  // Make the records path absolute: the copy lives elsewhere.
  ASSERT_TRUE(ReplaceLine(spec, "records = ", "records = \"" + kSydney + "\""));
  // Move one expected value: r (1.5189...) to 1.6. The first line starting
  // with "r = " is the one in [expected].
  ASSERT_TRUE(ReplaceLine(spec, "r = { value = ", "r = { value = 1.6, tolerance = 1e-8 }"))
      << "no expected r in the spec";
  const std::string path = dir.Write("moved.toml", spec);

  const RunResult r = RunCli({"check", path});
  EXPECT_EQ(r.exit_code, kExitRegression) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "REGRESSION")) << Describe(r);
  // The row of the moved value fails and names it; b, for one, still passes.
  EXPECT_TRUE(Contains(LineStartingWith(r.out, "  r "), "FAIL")) << Describe(r);
  const std::string b_row = LineStartingWith(r.out, "  b ");
  ASSERT_GE(b_row.size(), 3u) << Describe(r);
  EXPECT_EQ(b_row.substr(b_row.size() - 3), " ok") << Describe(r);
}

// Every table the fit prints reaches a CSV: the candidates of stage 2 and
// the drag sweep, each row the JSON's numbers at the report's precision.
TEST(FitCli, CandidatesAndSweepTablesAsCsv) {
  TempDir dir;
  const std::string cand = (dir.path() / "candidates.csv").string();
  const std::string sweep = (dir.path() / "sweep.csv").string();
  const std::string mc = (dir.path() / "mc.csv").string();
  const RunResult r = RunCli({"fit", kOneCandidateSpec, "--json", "--candidates-csv", cand,
                              "--sweep-drag", "0.30:0.34:0.02", "--sweep-csv", sweep,
                              "--monte-carlo", "20", "--monte-carlo-csv", mc});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  const json doc = json::parse(r.out);
  std::istringstream c(ReadFile(cand));
  std::string line;
  std::getline(c, line);
  EXPECT_EQ(
      line.rfind("candidate,E0_jpkg,E0_bound,cost,best,structure_at_100m,structure_at_200m", 0), 0u)
      << line;
  std::size_t rows = 0;
  for (; std::getline(c, line); ++rows) {
    const json& want = doc["candidates"][rows];
    EXPECT_EQ(line.rfind(fmt::format("\"{}\",{:.4f},", want["structure"].get<std::string>(),
                                     want["E0"]["value"].get<double>()),
                         0),
              0u)
        << line;
  }
  EXPECT_EQ(rows, doc["candidates"].size());
  std::istringstream w(ReadFile(sweep));
  std::getline(w, line);
  EXPECT_EQ(line.rfind("a_per_m,status,b_npkg,", 0), 0u) << line;
  rows = 0;
  for (; std::getline(w, line); ++rows) {
    const json& want = doc["drag_sweep"][rows];
    EXPECT_EQ(line.rfind(fmt::format("{:.4f},ok,{:.6f},{:.5f},{:.4f},", want["a"].get<double>(),
                                     want["b"].get<double>(), want["Ve"].get<double>(),
                                     want["E0"].get<double>()),
                         0),
              0u)
        << line;
  }
  EXPECT_EQ(rows, 3u);
  const std::string mc_text = ReadFile(mc);
  EXPECT_EQ(mc_text.rfind("quantity,unit,p2_5,p50,p97_5,std,n\nb,N/kg,", 0), 0u) << mc_text;
  const json& E0 = doc["monte_carlo"]["E0"];
  EXPECT_TRUE(
      Contains(mc_text, fmt::format("\nE0,J/kg,{:.9g},{:.9g},{:.9g},", E0["p2.5"].get<double>(),
                                    E0["p50"].get<double>(), E0["p97.5"].get<double>())))
      << mc_text << "\n"
      << E0.dump();
  EXPECT_TRUE(Contains(mc_text, "\nT_200m,s,")) << mc_text;
  // --sweep-csv wants a sweep.
  ExpectUserError(RunCli({"fit", kOneCandidateSpec, "--sweep-csv", sweep}), kExitUsage,
                  "<command line>", "--sweep-csv goes with --sweep-drag");
}

}  // namespace
}  // namespace test_cli
}  // namespace swimfit
