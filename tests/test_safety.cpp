// Hostile and careless input, end to end: no input may run a command, crash
// the tool, or cost the user a file. Each test is one class of defect; the
// cases inside it are the instances a user or an attacker would try.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "support.hpp"
#include "swimfit/batch/record_stream.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/input_file.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/plotting/gnuplot.hpp"

namespace swimfit {
namespace test_safety {
namespace {

using namespace testing_support;
namespace fs = std::filesystem;

const std::string kRepo = SWIMFIT_SOURCE_DIR;

// Every file under `dir` (recursively), for "nothing was created" checks.
std::vector<std::string> Tree(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    out.push_back(fs::relative(it->path(), dir).string());
  }
  return out;
}

// ---------------------------------------------------------------------------
// Text helpers.

TEST(Utf8, FindsTheFirstIllFormedByte) {
  EXPECT_TRUE(IsValidUtf8("M\xc3\xbcller \xf0\x9d\x84\x9e"));  // ü, U+1D11E
  EXPECT_EQ(FindInvalidUtf8("M\xfcller"), 1u);                 // Latin-1 ü
  EXPECT_EQ(FindInvalidUtf8("ab\xc0\xaf"), 2u);                // overlong '/'
  EXPECT_EQ(FindInvalidUtf8("\xed\xa0\x80"), 0u);              // a surrogate
  EXPECT_EQ(FindInvalidUtf8("\xf4\x90\x80\x80"), 0u);          // above U+10FFFF
  EXPECT_EQ(FindInvalidUtf8("x\xe2\x82"), 1u);                 // truncated
  EXPECT_EQ(FindInvalidUtf8("\xc4\xbf"), std::string::npos);   // U+013F is valid
}

TEST(Utf8, ReplacesEachBadByteAndSaysSo) {
  bool replaced = false;
  EXPECT_EQ(ToValidUtf8("M\xfcller", &replaced), "M\xef\xbf\xbdller");
  EXPECT_TRUE(replaced);
  EXPECT_EQ(ToValidUtf8("M\xc3\xbcller", &replaced), "M\xc3\xbcller");
  EXPECT_FALSE(replaced);
  EXPECT_EQ(ToPrintableLine(std::string("a\nb\0c\x7f", 6)), "a b c ");
}

// ---------------------------------------------------------------------------
// No text of the user's reaches gnuplot in a form it interprets.

const std::vector<std::string>& HostileTexts(const std::string& marker) {
  static std::vector<std::string> texts;
  texts = {
      "x `touch " + marker + "` y",
      "system(\"touch " + marker + "\")",
      "' . system('touch " + marker + "') . '",
      "\" . system(\"touch " + marker + "\") . \"",
      "line one\n!touch " + marker + "\nline three",
      "@cmd and \\` and \\' and \\\\",
      std::string("nul \0 `touch ", 13) + marker + "`",
      "caf\xc3\xa9 M\xfcller \xe2\x80\x94 \\",
  };
  return texts;
}

TEST(GnuplotSafety, StringsAreInertLiterals) {
  for (const std::string& text : HostileTexts("/tmp/swimfit_never")) {
    const std::string quoted = GnuplotString(text);
    EXPECT_NO_THROW(CheckScriptInert("set title " + quoted + "\n")) << quoted;
    EXPECT_EQ(quoted.find('\n'), std::string::npos) << quoted;
    EXPECT_EQ(quoted.find('\0'), std::string::npos);
    EXPECT_TRUE(IsValidUtf8(quoted)) << quoted;
  }
  EXPECT_EQ(GnuplotString("it's"), "'it'.\"'\".'s'");
  EXPECT_EQ(GnuplotString("a\nb"), "'a'.\"\\n\".'b'");
  EXPECT_EQ(GnuplotString("'"), "\"'\"");
  EXPECT_EQ(GnuplotString(""), "''");
}

TEST(GnuplotSafety, TheCheckRejectsEveryWayToRunACommand) {
  for (const char* bad : {"set title \"`id`\"\n", "print `id`\n", "x = system('id')\n", "!id\n",
                          "set xrange [0:1]; !id\n", "eval 'print 1'\n", "load 'a.gp'\n",
                          "@macro\n", "set title 'open\n", "set title \"open\n",
                          "# comment \\\nprint 1\n", "call 'x'\n", "shell\n"}) {
    EXPECT_THROW(CheckScriptInert(bad), std::logic_error) << bad;
  }
  EXPECT_NO_THROW(CheckScriptInert("set title 'it''s `not` run' . \"\\n\" . 'ok'\n# a comment\n"));
}

// Runs each hostile text through a spec's description into fit --plots and
// plot --out, and checks that gnuplot ran (the figures are there) and that no
// command did.
TEST(GnuplotSafety, HostileSpecDescriptionsRunNothing) {
  TempDir dir;
  const fs::path marker = dir.path() / "PWNED";
  const std::string records = kRepo + "/records/sydney2000_men_freestyle_lcm.csv";
  int i = 0;
  for (const std::string& text : HostileTexts(marker.string())) {
    // TOML is UTF-8 without NUL: such a spec is rejected before any figure.
    if (text.find('\0') != std::string::npos || !IsValidUtf8(text)) continue;
    std::string toml_text;
    for (char c : text) {
      if (c == '"' || c == '\\') toml_text += '\\';
      if (c == '\n') {
        toml_text += "\\n";
        continue;
      }
      toml_text += c;
    }
    const std::string spec = dir.Write(
        "spec" + std::to_string(i) + ".toml",
        "name = \"hostile\"\ndescription = \"" + toml_text + "\"\nrecords = \"" + records + "\"\n");
    const fs::path figs = dir.path() / ("figs" + std::to_string(i));
    if (i == 0) {  // the same figures as plot's: one run shows the route is the same
      const RunResult fit = RunCli({"fit", spec, "--plots", (figs / "fit").string()});
      EXPECT_EQ(fit.exit_code, 0) << Describe(fit);
    }
    const RunResult plot = RunCli({"plot", spec, "--out", (figs / "plot").string()});
    EXPECT_EQ(plot.exit_code, 0) << Describe(plot);
    EXPECT_TRUE(fs::exists(figs / "plot" / "fit.svg")) << text;
    EXPECT_FALSE(fs::exists(marker)) << "a command ran for: " << text;
    for (const auto& name : Tree(figs)) {
      EXPECT_NE(fs::path(name).filename(), "PWNED") << "a command ran for: " << text;
    }
    ++i;
  }
}

// The athlete column of a one-swimmer record file becomes the figures'
// label too: each hostile text (those a CSV field can hold) as her name.
TEST(GnuplotSafety, HostileAthleteNamesRunNothing) {
  TempDir dir;
  const fs::path marker = dir.path() / "PWNED";
  int i = 0;
  for (const std::string& text : HostileTexts(marker.string())) {
    if (text.find_first_of(std::string("\n\r\0", 3)) != std::string::npos || !IsValidUtf8(text)) {
      continue;
    }
    std::string field = "\"";
    for (char c : text) field += c == '"' ? std::string("\"\"") : std::string(1, c);
    field += "\"";
    const std::string records =
        dir.Write("swimmer" + std::to_string(i) + ".csv", "distance_m,time,athlete\n50,29.80," +
                                                              field + "\n100,1:05.40," + field +
                                                              "\n200,2:22.90," + field + "\n");
    const fs::path figs = dir.path() / ("figs" + std::to_string(i));
    const RunResult plot = RunCli({"plot", "--records", records, "--out", figs.string()});
    EXPECT_EQ(plot.exit_code, 0) << Describe(plot);
    EXPECT_TRUE(fs::exists(figs / "fit.svg")) << text;
    EXPECT_FALSE(fs::exists(marker)) << "a command ran for: " << text;
    for (const auto& name : Tree(figs)) {
      EXPECT_NE(fs::path(name).filename(), "PWNED") << "a command ran for: " << text;
    }
    ++i;
  }
  EXPECT_GE(i, 5);
}

// The file name of a fit JSON becomes the figures' label.
TEST(GnuplotSafety, HostileFileNamesRunNothing) {
  TempDir dir;
  const RunResult fit = RunCli({"fit", kOneCandidateSpec, "--json"});
  ASSERT_EQ(fit.exit_code, 0) << Describe(fit);
  // A relative marker: gnuplot runs inside the figures' directory.
  int i = 0;
  for (const std::string& name : std::vector<std::string>{
           "fit `touch PWNED`.json", "fit $(touch PWNED).json", "fit system('touch PWNED').json",
           "fit '\" quotes.json", "fit\nnewline.json", "caf\xc3\xa9 \xfc.json"}) {
    const std::string path = dir.Write(name, fit.out);
    const fs::path figs = dir.path() / ("figs" + std::to_string(i++));
    const RunResult plan =
        RunCli({"plan", "--fit", path, "--distance", "100", "--plots", figs.string()});
    EXPECT_EQ(plan.exit_code, 0) << Describe(plan);
    EXPECT_TRUE(fs::exists(figs / "plan.svg")) << name;
    for (const auto& file : Tree(dir.path())) {
      EXPECT_NE(fs::path(file).filename(), "PWNED") << "a command ran for: " << name;
    }
  }
}

// ---------------------------------------------------------------------------
// Crashes become errors with their exit codes.

const std::string kSydney = "records/sydney2000_men_freestyle_lcm.csv";

TEST(CrashSafety, AFailedCeresSolveIsASolverError) {
  const RunResult r = RunCli({"fit", "--records", kSydney, "--drag", "0.47", "--residual", "time"});
  ExpectUserError(r, kExitSolverFailure, kSydney, "stage 2 for");
  // Ceres' own log lines stay silent: the one message is swimfit's.
  EXPECT_EQ(r.err.find("trust_region"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.rfind("swimfit: error: ", 0), 0u) << r.err;
}

TEST(CrashSafety, GridStepsOutsideTheIntervalAreSpecErrors) {
  TempDir dir;
  const std::string spec = ReadFile(kRepo + "/fits/wang2006.toml");
  const auto with_step = [&](const std::string& step) {
    std::string text = spec;
    const std::string from = "grid_step = 1.0";
    text.replace(text.find(from), from.size(), "grid_step = " + step);
    const std::string rec = "\"../records/";
    text.replace(text.find(rec), rec.size(), "\"" + kRepo + "/records/");
    return dir.Write("g" + std::to_string(std::hash<std::string>{}(step)) + ".toml", text);
  };
  const std::string big = with_step("1000");
  ExpectUserError(RunCli({"fit", big}), kExitBadSpec, big, "leaves no grid point");
  for (const char* tiny : {"1e-12", "1e-300", "-1", "0"}) {
    const std::string path = with_step(tiny);
    const RunResult r = RunCli({"fit", path});
    EXPECT_EQ(r.exit_code, kExitBadSpec) << tiny << "\n" << Describe(r);
    EXPECT_NE(r.err.find("stage2.grid_step"), std::string::npos) << r.err;
  }
}

TEST(CrashSafety, InvalidUtf8BecomesValidJsonAndSaysSo) {
  TempDir dir;
  const std::string records =
      dir.Write("latin1.csv",
                "distance_m,time,athlete\n50,21.98,M\xfcller\n100,48.30,M\xfcller\n"
                "200,1:45.35,M\xfcller\n");
  const RunResult text = RunCli({"fit", "--records", records});
  EXPECT_EQ(text.exit_code, 0) << Describe(text);
  const RunResult json = RunCli({"fit", "--records", records, "--json"});
  ASSERT_EQ(json.exit_code, 0) << Describe(json);
  EXPECT_TRUE(IsValidUtf8(json.out));
  EXPECT_NE(json.out.find("\"invalid_utf8_replaced\": true"), std::string::npos);
  EXPECT_NE(json.out.find("M\xef\xbf\xbdller"), std::string::npos);
  // A batch set id and a failing set's reason, in JSON lines.
  const std::string batch =
      dir.Write("batch.csv",
                "set,distance_m,time\nM\xfcller,50,21.98\nM\xfcller,100,48.30\n"
                "M\xfcller,200,1:45.35\nbad\xff,50,21.98\nbad\xff,100,x\n");
  const fs::path out = dir.path() / "out.jsonl";
  const RunResult r = RunCli({"batch", batch, "--format", "jsonl", "--out", out.string()});
  EXPECT_EQ(r.exit_code, kExitBatchFailures) << Describe(r);
  const std::string rows = ReadFile(out);
  EXPECT_TRUE(IsValidUtf8(rows));
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 2) << rows;
  EXPECT_EQ(Tree(dir.path()).size(), 3u) << "a temporary was left";
}

TEST(CrashSafety, SynthesizeRejectsBadOptions) {
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"synthesize", "3", "--distances", "-50,100"},
                                             {"synthesize", "3", "--distances", "0,100"},
                                             {"synthesize", "3", "--distances", "100,100"},
                                             {"synthesize", "3", "--drag", "1e300"},
                                             {"synthesize", "3", "--noise", "-1"},
                                             {"synthesize", "-1"},
                                             {"synthesize", "0"}}) {
    const RunResult r = RunCli(args);
    EXPECT_EQ(r.exit_code, kExitUsage) << Describe(r);
    EXPECT_EQ(r.out, "");
  }
}

// ---------------------------------------------------------------------------
// Out-of-range values are user errors (2 on the command line, 4 in a file).

TEST(RangeSafety, ModelParametersOutOfRange) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"plan", "--b", "1.8", "--E0", "1e-300", "--distance", "100"},
           {"plan", "--a", "1e12", "--b", "1.8", "--E0", "100", "--distance", "100"},
           {"simulate", "--a", "1e12", "--b", "1.8", "--E0", "100", "--distance", "100",
            "--strategy", "even"},
           {"simulate", "--b", "1.8", "--E0", "1e-300", "--distance", "100", "--strategy", "even"},
           {"plan", "--b", "1e9", "--E0", "100", "--distance", "100"},
           {"plan", "--b", "1.8", "--E0", "100", "--distance", "1e8"},
           {"simulate", "--b", "1.8", "--E0", "100", "--distance", "1e9", "--strategy", "even"},
           {"plan", "--b", "1.8", "--E0", "100", "--distance", "100", "--resolution", "-1"},
           {"fit", "--records", kSydney, "--drag", "0"},
           {"batch", kSydney, "--chunk", "-1"},
           {"batch", kSydney, "--threads", "-3"},
       }) {
    const RunResult r = RunCli(args);
    EXPECT_EQ(r.exit_code, kExitUsage) << ::testing::PrintToString(args) << "\n" << Describe(r);
    EXPECT_NE(r.err.find("swimfit: error: <command line>: "), std::string::npos) << r.err;
  }
}

TEST(RangeSafety, FitFileValuesOutOfRange) {
  TempDir dir;
  const RunResult fit = RunCli({"fit", kOneCandidateSpec, "--json"});
  ASSERT_EQ(fit.exit_code, 0);
  for (const std::string bad : {"1e400", "-5", "1e-300", "\"x\""}) {
    std::string text = fit.out;
    const std::string key = "\"E0\": ";
    const std::size_t at = text.find(key, text.find("\"model\": {")) + key.size();
    text.replace(at, text.find_first_of(",\n}", at) - at, bad);
    const std::string path = dir.Write("fit.json", text);
    const RunResult r = RunCli({"plan", "--fit", path, "--distance", "100"});
    ExpectUserError(r, kExitBadSpec, path, bad == "1e400" ? "number overflow" : "model.E0");
  }
}

TEST(RangeSafety, LongRacesAreBoundedWork) {
  // The longest race in range, without and with a trajectory.
  const RunResult plan = RunCli({"plan", "--b", "1.8", "--E0", "100", "--distance", "25000"});
  EXPECT_EQ(plan.exit_code, 0) << Describe(plan);
  const RunResult fine = RunCli({"plan", "--b", "1.8", "--E0", "100", "--distance", "25000",
                                 "--resolution", "0.000001", "--json"});
  EXPECT_EQ(fine.exit_code, kExitUsage) << Describe(fine);
  const RunResult sim = RunCli(
      {"simulate", "--b", "1.8", "--E0", "100", "--distance", "25000", "--strategy", "even"});
  EXPECT_EQ(sim.exit_code, 0) << Describe(sim);
}

TEST(RangeSafety, StructuresHaveAtMostEightArcs) {
  TempDir dir;
  const std::string spec =
      dir.Write("s.toml", "records = \"" + kRepo + "/" + kSydney +
                              "\"\n[stage2]\ncandidates = [\"1,0,1,0,1,0,1,0,1,0,1,0,1,0,1,0\"]\n");
  ExpectUserError(RunCli({"fit", spec}), kExitBadSpec, spec + ":3", "at most 8");
}

// ---------------------------------------------------------------------------
// No input is overwritten, no output is left half-written.

TEST(OutputSafety, NoCommandOverwritesAnInput) {
  TempDir dir;
  const std::string sydney = ReadFile(kRepo + "/" + kSydney);
  // batch DIR --out DIR/a.csv
  const fs::path in = dir.path() / "in";
  fs::create_directory(in);
  WriteFile(in / "a.csv", sydney);
  RunResult r = RunCli({"batch", in.string(), "--out", (in / "a.csv").string()});
  ExpectUserError(r, kExitOutput, (in / "a.csv").string(), "input");
  EXPECT_EQ(ReadFile(in / "a.csv"), sydney);
  // fit --records DIR/fit.csv --plots DIR: the records are named as a figure.
  const std::string fit_csv = dir.Write("fit.csv", sydney);
  r = RunCli({"fit", "--records", fit_csv, "--plots", dir.path().string()});
  ExpectUserError(r, kExitOutput, fit_csv, "input");
  EXPECT_EQ(ReadFile(fit_csv), sydney);
  // fit --out DIR where the records are DIR/report.txt.
  const std::string report = dir.Write("report.txt", sydney);
  r = RunCli({"fit", "--records", report, "--out", dir.path().string()});
  ExpectUserError(r, kExitOutput, report, "input");
  // plan --plots with the fit JSON named plan.csv; simulate --csv over the profile.
  const RunResult json = RunCli({"fit", kOneCandidateSpec, "--json"});
  const std::string plan_csv = dir.Write("plan.csv", json.out);
  r = RunCli({"plan", "--fit", plan_csv, "--distance", "100", "--plots", dir.path().string()});
  ExpectUserError(r, kExitOutput, plan_csv, "input");
  EXPECT_EQ(ReadFile(plan_csv), json.out);
  const std::string profile = dir.Write("profile.csv", "t,u\n0,1\n");
  r = RunCli({"simulate", "--b", "1.8", "--E0", "100", "--distance", "50", "--strategy", "profile",
              "--profile", profile, "--csv", profile});
  ExpectUserError(r, kExitOutput, profile, "input");
  EXPECT_EQ(ReadFile(profile), "t,u\n0,1\n");
  // Nothing else was created.
  for (const auto& name : Tree(dir.path())) {
    EXPECT_NE(name.front(), '.') << "temporary left: " << name;
  }
}

TEST(OutputSafety, AFailedSetKeepsTheOldFiles) {
  TempDir dir;
  WriteFile(dir.path() / "report.txt", "old report");
  fs::create_directory(dir.path() / "fit.json");  // the second file cannot be written
  const RunResult r = RunCli({"fit", kOneCandidateSpec, "--out", dir.path().string()});
  EXPECT_EQ(r.exit_code, kExitOutput) << Describe(r);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(ReadFile(dir.path() / "report.txt"), "old report");
  EXPECT_EQ(Tree(dir.path()).size(), 2u) << ::testing::PrintToString(Tree(dir.path()));
  // Figures are a set too: gnuplot fails, the old figures stay, no new script.
  const fs::path figs = dir.path() / "figs";
  ASSERT_EQ(RunCli({"plot", kOneCandidateSpec, "--out", figs.string()}).exit_code, 0);
  const std::string old_png = ReadFile(figs / "fit.png");
  fs::remove(figs / "fit.gp");
  const RunResult bad = RunCliLine("plot " + kOneCandidateSpec + " --out " + Quote(figs.string()),
                                   "SWIMFIT_GNUPLOT=/bin/false");
  EXPECT_EQ(bad.exit_code, kExitOutput) << Describe(bad);
  EXPECT_EQ(ReadFile(figs / "fit.png"), old_png);
  EXPECT_FALSE(fs::exists(figs / "fit.gp"));
  for (const auto& name : Tree(figs)) EXPECT_NE(name.front(), '.') << "temporary: " << name;
}

TEST(OutputSafety, WriteErrorsOnStdoutAreOutputErrors) {
  if (!fs::is_character_file("/dev/full")) GTEST_SKIP() << "no /dev/full device here";
  for (const std::string& args : std::vector<std::string>{
           "fit " + kOneCandidateSpec, "fit " + kOneCandidateSpec + " --json",
           "plan --b 1.8 --E0 100 --distance 100", "plan --b 1.8 --E0 100 --distance 100 --json",
           "simulate --b 1.8 --E0 100 --distance 100 --strategy even", "check " + kOneCandidateSpec,
           "synthesize 10", "batch " + kSydney}) {
    // The inner redirection wins over RunShell's capture of stdout.
    const RunResult r = RunShell("cd " + Quote(kRepo) + " && { " + Quote(SWIMFIT_CLI) + " " + args +
                                 " > /dev/full; }");
    EXPECT_EQ(r.exit_code, kExitOutput) << args << "\n" << Describe(r);
    EXPECT_NE(r.err.find("<stdout>"), std::string::npos) << r.err;
  }
}

TEST(OutputSafety, OutputOptionsMayNotBeEmpty) {
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"fit", kOneCandidateSpec, "--out", ""},
           {"fit", kOneCandidateSpec, "--plots", ""},
           {"plan", "--b", "1.8", "--E0", "100", "--distance", "100", "--csv", ""},
           {"batch", kSydney, "--out", ""},
           {"synthesize", "3", "--out", ""}}) {
    const RunResult r = RunCli(args);
    EXPECT_EQ(r.exit_code, kExitOutput) << ::testing::PrintToString(args) << Describe(r);
    EXPECT_NE(r.err.find("empty"), std::string::npos) << r.err;
  }
}

TEST(OutputSafety, ConcurrentBatchRunsDoNotCorruptTheirTarget) {
  TempDir dir;
  const std::string input = (dir.path() / "in.csv").string();
  ASSERT_EQ(RunCli({"synthesize", "400", "--out", input}).exit_code, 0);
  const std::string out = (dir.path() / "out.csv").string();
  const std::string one = Quote(SWIMFIT_CLI) + " batch " + Quote(input) + " --out " + Quote(out);
  const RunResult r = RunShell("(" + one + " & " + one + " & wait)");
  EXPECT_EQ(r.exit_code, 0) << Describe(r);
  const std::string rows = ReadFile(out);
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 401) << "a header and 400 rows";
  EXPECT_EQ(Tree(dir.path()).size(), 2u) << ::testing::PrintToString(Tree(dir.path()));
}

// True while process `pid` runs (a zombie, killed but not yet reaped by
// whoever inherited it, does not).
bool Running(int pid) {
  const std::string stat = ReadFile("/proc/" + std::to_string(pid) + "/stat");
  const std::size_t paren = stat.rfind(')');
  return paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] != 'Z';
}

// A gnuplot that never finishes, and prints its pid.
std::string WriteSlowGnuplot(const TempDir& dir) {
  const std::string path =
      dir.Write("slow-gnuplot", "#!/bin/sh\necho $$ >> " + Quote((dir.path() / "pids").string()) +
                                    "\nexec sleep 600\n");
  fs::permissions(path, fs::perms::owner_all);
  return path;
}

TEST(OutputSafety, AHungGnuplotIsStoppedAtItsTimeout) {
  TempDir dir;
  const std::string gnuplot = WriteSlowGnuplot(dir);
  const fs::path figs = dir.path() / "figs";
  const RunResult r =
      RunCliLine("plot " + kOneCandidateSpec + " --out " + Quote(figs.string()),
                 "SWIMFIT_GNUPLOT=" + Quote(gnuplot) + " SWIMFIT_GNUPLOT_TIMEOUT=0.5");
  EXPECT_EQ(r.exit_code, kExitOutput) << Describe(r);
  EXPECT_NE(r.err.find("did not finish within 0.5 s"), std::string::npos) << r.err;
  EXPECT_TRUE(Tree(figs).empty()) << ::testing::PrintToString(Tree(figs));
  std::istringstream pids(ReadFile(dir.path() / "pids"));
  for (int pid; pids >> pid;) EXPECT_FALSE(Running(pid)) << "gnuplot " << pid << " still runs";
}

TEST(OutputSafety, AnInterruptLeavesNoTemporaryAndNoChild) {
  TempDir dir;
  // During gnuplot (the signal waits until it has started, however slow the
  // fit before it): SIGTERM kills the child and removes every temporary.
  const std::string gnuplot = WriteSlowGnuplot(dir);
  const fs::path figs = dir.path() / "figs";
  const RunResult r = RunShell("cd " + Quote(kRepo) + " && (SWIMFIT_GNUPLOT=" + Quote(gnuplot) +
                               " " + Quote(SWIMFIT_CLI) + " plot " + kOneCandidateSpec + " --out " +
                               Quote(figs.string()) + " & p=$!; for i in $(seq 1200); do [ -s " +
                               Quote((dir.path() / "pids").string()) +
                               " ] && break; sleep 0.05; done; sleep 0.2; kill -TERM $p; wait $p; "
                               "echo $?)");
  EXPECT_EQ(r.out, "143\n") << Describe(r);  // 128 + SIGTERM: died by the signal
  EXPECT_TRUE(Tree(figs).empty()) << ::testing::PrintToString(Tree(figs));
  std::istringstream pids(ReadFile(dir.path() / "pids"));
  int count = 0;
  for (int pid; pids >> pid; ++count) EXPECT_FALSE(Running(pid)) << "gnuplot " << pid;
  EXPECT_GT(count, 0) << "gnuplot never started";
  // During a batch: the old result stays, no temporary is left. The signal
  // comes once the batch's temporary exists (it streams its rows there), on
  // enough sets that it cannot have finished by then.
  const std::string input = (dir.path() / "in.csv").string();
  {
    // The paper's records, 50,000 times (written here: synthesize would take
    // longer than the batch under the sanitizers).
    std::string sets = "set,distance_m,time\n";
    for (int i = 0; i < 50000; ++i) {
      sets += fmt::format("s{0:05},50,21.98\ns{0:05},100,48.30\ns{0:05},200,1:45.35\n", i);
    }
    WriteFile(input, sets);
  }
  const fs::path out = dir.path() / "out" / "fits.csv";
  fs::create_directory(out.parent_path());
  WriteFile(out, "old result\n");
  const std::string out_dir = Quote(out.parent_path().string());
  const RunResult b = RunShell(
      "(" + Quote(SWIMFIT_CLI) + " batch " + Quote(input) + " --out " + Quote(out.string()) +
      " 2>/dev/null & p=$!; for i in $(seq 2000); do [ $(ls -A " + out_dir +
      " | wc -l) -gt 1 ] && break; sleep 0.005; done; kill -INT $p; wait $p; echo $?)");
  EXPECT_EQ(b.out, "130\n") << Describe(b);
  EXPECT_EQ(ReadFile(out), "old result\n");
  EXPECT_EQ(Tree(out.parent_path()).size(), 1u)
      << ::testing::PrintToString(Tree(out.parent_path()));
}

TEST(OutputSafety, SynthesizeWritesAtomically) {
  TempDir dir;
  const std::string missing = (dir.path() / "no" / "x.csv").string();
  ExpectUserError(RunCli({"synthesize", "5", "--out", missing}), kExitOutput, missing,
                  "does not exist");
  EXPECT_TRUE(Tree(dir.path()).empty());
}

// ---------------------------------------------------------------------------
// One reader: the same failure gets the same message wherever it is given.

TEST(ReaderSafety, OneMessageForEachKindOfBadFile) {
  TempDir dir;
  fs::create_directory(dir.path() / "adir");
  fs::create_symlink(dir.path() / "loop1", dir.path() / "loop2");
  fs::create_symlink(dir.path() / "loop2", dir.path() / "loop1");
  fs::create_symlink(dir.path() / "nothing", dir.path() / "dangling");
  ASSERT_EQ(::mkfifo((dir.path() / "fifo").c_str(), 0600), 0);
  const std::vector<std::pair<std::string, std::string>> cases{
      {(dir.path() / "adir").string(), "is a directory, not a file"},
      {(dir.path() / "loop1").string(), "is a symbolic link loop"},
      {(dir.path() / "dangling").string(), "symbolic link to a file that does not exist"},
      {(dir.path() / "missing").string(), "does not exist"},
      {(dir.path() / "fifo").string(), "is not a regular file"},
      {"/dev/zero", "is not a regular file"},
  };
  for (const auto& [path, reason] : cases) {
    ExpectUserError(RunCli({"fit", "--records", path}), kExitBadRecords, path, reason);
    ExpectUserError(RunCli({"fit", path}), kExitBadSpec, path, reason);
    ExpectUserError(RunCli({"plan", "--fit", path, "--distance", "100"}), kExitBadSpec, path,
                    reason);
    ExpectUserError(RunCli({"simulate", "--b", "1.8", "--E0", "100", "--distance", "100",
                            "--strategy", "profile", "--profile", path}),
                    kExitBadProfile, path, reason);
    if (path.find("adir") == std::string::npos) {
      ExpectUserError(RunCli({"batch", path}), kExitBadRecords, path, reason);
    }
  }
}

TEST(ReaderSafety, NulBytesAreRejectedWithTheirLine) {
  TempDir dir;
  const std::string csv =
      dir.Write("nul.csv", std::string("distance_m,time,athlete\n50,21.98,Hall\0Jr\n", 41));
  ExpectUserError(RunCli({"fit", "--records", csv}), kExitBadRecords, csv + ":2", "NUL byte");
  const std::string toml = dir.Write(
      "nul.toml", "records = \"" + kRepo + "/" + kSydney + "\"\ndescription = \"a\\u0000b\"\n");
  ExpectUserError(RunCli({"fit", toml}), kExitBadSpec, toml + ":2", "NUL character");
}

TEST(ReaderSafety, RecordFileDefects) {
  TempDir dir;
  const auto file = [&](const std::string& name, const std::string& text) {
    return dir.Write(name, text);
  };
  const std::string empty_split =
      file("splits.csv",
           "distance_m,time,splits\n50,21.98,\n100,48.30,\n200,1:42.00,24.23;;1:16.30;1:42.00\n");
  ExpectUserError(RunCli({"fit", "--records", empty_split}), kExitBadRecords, empty_split + ":4",
                  "split 2 is empty");
  const std::string quote =
      file("quote.csv", "distance_m,time,athlete\n50,21.98,\"Hall\n100,48.30,x\n200,1:45.35,x\n");
  ExpectUserError(RunCli({"fit", "--records", quote}), kExitBadRecords, quote + ":2",
                  "not closed on this line");
  const std::string yd =
      file("yd.csv", "distance_yd,time,pool,splits\n200,1:42.00,LCM,50.0;1:42.00\n");
  ExpectUserError(RunCli({"fit", "--records", yd}), kExitBadRecords, yd + ":2",
                  "measured in metres");
  ExpectUserError(RunCli({"plan", "--b", "1.8", "--E0", "100", "--compare-splits", yd}),
                  kExitBadRecords, yd + ":2", "measured in metres");
  const std::string m = file("m.csv", "distance_m,time,pool\n200,1:42.00,SCY\n");
  ExpectUserError(RunCli({"fit", "--records", m}), kExitBadRecords, m + ":2", "measured in yards");
  const std::string toml = file("u013f.toml", "\xc4\xbf = 1\n");
  ExpectUserError(RunCli({"fit", toml}), kExitBadSpec, toml + ":1",
                  "non-ASCII character outside a string or comment");
  // Inside strings (all four kinds) and comments they are text.
  const std::string fine =
      file("fine.toml",
           "# Gr\xc3\xbc\xc3\x9f"
           "e \xe2\x80\x94 comment\nrecords = \"" +
               kRepo + "/" + kSydney +
               "\"\ndescription = \"caf\xc3\xa9 \\\" \xc4\xbf\"\nname = 'M\xc3\xbcller'\n"
               "[model]\na_source = \"\"\"\xe2\x80\x94\"\"\"\"\n");
  const RunResult ok = RunCli({"fit", fine});
  EXPECT_EQ(ok.exit_code, 0) << Describe(ok);
  const std::string after = file("after.toml", "name = \"a\" \xe2\x80\x83\n");  // an em space
  ExpectUserError(RunCli({"fit", after}), kExitBadSpec, after + ":1", "non-ASCII character");
  // What libFuzzer found reaching toml++'s undefined behaviour: a quote in a
  // bare value, a backslash before a non-ASCII character, blanks between.
  for (const std::string& text :
       {std::string("a=1\"\xc2\xa7\n"), std::string("a=1'\xc2\xa7\n"),
        std::string("s = \"\"\"\\\xc3\xa9\"\"\"\n"), std::string("s = \"\"\"\\ \xc3\xa9\"\"\"\n"),
        std::string("s = \"\xc3\xa9\\")}) {
    const std::string path = file("ub.toml", text);
    const RunResult r = RunCli({"fit", path});
    EXPECT_EQ(r.exit_code, kExitBadSpec) << ::testing::PrintToString(text) << Describe(r);
  }
  // A line-ending backslash before a non-ASCII character is a TOML string.
  const std::string trimmed =
      file("trim.toml", "records = \"" + kRepo + "/" + kSydney +
                            "\"\ndescription = \"\"\"Gro\\\n  \xc3\x9f\"\"\"\n");
  const RunResult t = RunCli({"fit", trimmed});
  EXPECT_EQ(t.exit_code, 0) << Describe(t);
  EXPECT_NE(t.out.find("Gro\xc3\x9f"), std::string::npos) << t.out.substr(0, 400);
  const std::string latin = file("latin.toml", "description = \"M\xfcller\"\n");
  ExpectUserError(RunCli({"fit", latin}), kExitBadSpec, latin + ":1", "invalid UTF-8");
}

TEST(ReaderSafety, NonAsciiSpecTextKeepsItsMeaning) {
  TempDir dir;
  const std::string spec =
      dir.Write("s.toml", "# \xc3\xa9t\xc3\xa9 'not a string\nrecords = '" + kRepo + "/" + kSydney +
                              "'\nname = 'M\xc3\xbcller \\ \"x\" \xf0\x9f\x8f\x8a'\n"
                              "description = '''line \xc2\xa7\nC:\\path''''\n"
                              "[model]\na_source = \"caf\xc3\xa9 \\t \\u00e9\"\n");
  const FitSpec s = ReadSpec(spec);
  EXPECT_EQ(s.name, "M\xc3\xbcller \\ \"x\" \xf0\x9f\x8f\x8a");
  EXPECT_EQ(s.description, "line \xc2\xa7\nC:\\path'");
  EXPECT_EQ(s.a_source, "caf\xc3\xa9 \t \xc3\xa9");
}

TEST(ReaderSafety, ProfilesReadLikeRecordFiles) {
  TempDir dir;
  const auto simulate = [&](const std::string& text) {
    return RunCli({"simulate", "--b", "1.8", "--E0", "100", "--distance", "50", "--strategy",
                   "profile", "--profile", dir.Write("p.csv", text)});
  };
  for (const std::string& good : std::vector<std::string>{
           std::string("\xEF\xBB\xBFt,u\n0,1\n"), std::string("t,u\r0,1\r"),
           std::string("\"t\",\"u\"\n0,1\n"), std::string("# pacing\nt,u\r\n0,1\r\n10,0.9\r\n")}) {
    const RunResult r = simulate(good);
    EXPECT_EQ(r.exit_code, 0) << ::testing::PrintToString(good) << Describe(r);
  }
  for (const std::string bad :
       {"t,u\n0x0,1\n", "t,u\n0,inf\n", "t,u\n0,1\n10,nan\n", "t,u\n0,+1\n", "t,u\n0,\"1\n"}) {
    const RunResult r = simulate(bad);
    EXPECT_EQ(r.exit_code, kExitBadProfile) << ::testing::PrintToString(bad) << Describe(r);
  }
}

TEST(ReaderSafety, AFailedOpenLeaksNoDescriptor) {
  const auto open_fds = [] {
    return std::distance(fs::directory_iterator("/proc/self/fd"), fs::directory_iterator());
  };
  TempDir dir;
  const std::string bad = dir.Write("bad.csv", "no,header,here\n1,2,3\n");
  const auto before = open_fds();
  for (int i = 0; i < 100; ++i) {
    EXPECT_THROW(RecordSetStream stream(bad), Error);
  }
  EXPECT_EQ(open_fds(), before);
}

TEST(ReaderSafety, ManySetIdsAreRejectedInLinearTime) {
  TempDir dir;
  std::string text = "set,distance_m,time\n";
  for (int i = 0; i < 100000; ++i) text += "s" + std::to_string(i) + ",50,21.98\n";
  const std::string path = dir.Write("ids.csv", text);
  // Quadratic grouping took minutes here; ctest's timeout is the bound.
  ExpectUserError(RunCli({"fit", "--records", path}), kExitBadRecords, path + ":3",
                  "more than one record set");
}

// ---------------------------------------------------------------------------
// Batch: every set of the input gets exactly one row; the rest is listed.

TEST(BatchSafety, EveryEntryIsAccountedFor) {
  TempDir dir;
  const fs::path in = dir.path() / "in";
  fs::create_directory(in);
  const std::string sydney = ReadFile(kRepo + "/" + kSydney);
  WriteFile(in / "a.csv", sydney);
  WriteFile(in / "B.CSV", sydney);
  WriteFile(in / "multi.csv",
            "set,distance_m,time\ngood,50,21.98\ngood,100,48.30\ngood,200,1:45.35\n"
            "bad,50,21.98\nbad,100,x\nalso,50,21.34\nalso,100,47.52\nalso,200,1:43.14\n");
  WriteFile(in / "README.md", "notes\n");
  fs::create_symlink(in / "nothing.csv", in / "dangling.csv");
  ASSERT_EQ(::mkfifo((in / "fifo.csv").c_str(), 0600), 0);
  fs::create_directory(in / "sub");
  const RunResult r = RunCli({"batch", in.string()});
  EXPECT_EQ(r.exit_code, kExitBatchFailures) << Describe(r);
  // Rows: a, B, multi/good, multi/bad, multi/also, dangling, fifo = 7 and a header.
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 8) << r.out;
  EXPECT_NE(r.err.find("9 read = 4 fitted + 3 failed + 2 skipped"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("README.md: not a record file"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sub: a directory"), std::string::npos) << r.err;
}

// A bad line in the middle of a batch cancels the pipeline while sets are
// being fitted, each with the stage-2 fits of all ten candidates running as
// tasks of its thread: they finish, and the run ends with the line's error,
// no crash, no output and no temporary left.
TEST(BatchSafety, ABadLineMidRunEndsCleanlyWhileCandidatesAreFitted) {
  TempDir dir;
  const fs::path in = dir.path() / "in.csv";
  ASSERT_EQ(RunCli({"synthesize", "3000", "--out", in.string()}).exit_code, 0);
  std::string text = ReadFile(in);
  std::size_t at = 0;
  for (int line = 0; line < 1201; ++line) at = text.find('\n', at) + 1;
  text.insert(at, std::string(3u << 20, 'x') + "\n");
  const std::string bad = dir.Write("bad.csv", text);
  const std::string out = (dir.path() / "res.csv").string();
  for (int run = 0; run < 3; ++run) {
    const RunResult r = RunCli({"batch", bad, "--candidates", "all", "--out", out, "--no-progress",
                                "--chunk", "16", "--threads", "2"});
    EXPECT_EQ(r.exit_code, kExitBadRecords) << Describe(r);
    EXPECT_NE(r.err.find("bad.csv:1202: the line is longer than the limit"), std::string::npos)
        << r.err;
    EXPECT_EQ(Tree(dir.path()).size(), 2u) << ::testing::PrintToString(Tree(dir.path()));
  }
}

TEST(BatchSafety, BatchSpecNeedsNoRecordsFile) {
  TempDir dir;
  const std::string spec = dir.Write("s.toml", "records = \"missing.csv\"\n[model]\na = 0.32\n");
  const RunResult r = RunCli({"batch", kSydney, "--spec", spec});
  EXPECT_EQ(r.exit_code, 0) << Describe(r);
}

// ---------------------------------------------------------------------------
// check: every spec, and only specs that check something.

TEST(CheckSafety, BadSpecsAreSpecErrorsAndTheRestIsChecked) {
  TempDir dir;
  const std::string records = "records = \"" + kRepo + "/" + kSydney + "\"\n";
  const std::string typo =
      dir.Write("typo.toml", records + "[expected]\nEO = { value = 176, tolerance = 1 }\n");
  const std::string none = dir.Write("none.toml", records);
  RunResult r = RunCli({"check", typo});
  EXPECT_EQ(r.exit_code, kExitBadSpec) << Describe(r);
  EXPECT_NE(r.err.find("swimfit: error: " + typo + ":3: [expected] names 'EO'"), std::string::npos)
      << r.err;
  r = RunCli({"check", none});
  EXPECT_EQ(r.exit_code, kExitBadSpec) << Describe(r);
  EXPECT_NE(r.err.find(none + ": has no [expected] values"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("within tolerance"), std::string::npos) << r.out;
  r = RunCli({"check", none, "fits/wang2006.toml"});
  EXPECT_EQ(r.exit_code, kExitBadSpec) << Describe(r);
  EXPECT_NE(r.out.find("fits/wang2006.toml: "), std::string::npos) << "the good spec was checked";
}

// ---------------------------------------------------------------------------
// A property over the documented ranges (core/limits.hpp): at every corner
// and the middle of the box of a, b, E0, at the shortest and longest race,
// every command ends with a documented code (never 1, never a signal), prints
// no NaN or infinity, writes JSON that parses, and finishes in bounded time.

// The text output prints every number the JSON holds (where JSON writes an
// absent value and a NaN alike as null), so it is the one checked for them.
bool HasNonFinite(const std::string& text) {
  for (const char* word : {"nan", "NaN", " inf", "-inf", "(inf", "infinity"}) {
    if (text.find(word) != std::string::npos) return true;
  }
  return false;
}

// The eight corners of the (a, b, E0) box and a swimmer in its middle.
struct ModelPoint {
  double a, b, E0;
};
std::vector<ModelPoint> BoxPoints() {
  std::vector<ModelPoint> out;
  for (double a : {kDragRange.lo, kDragRange.hi}) {
    for (double b : {kForceRange.lo, kForceRange.hi}) {
      for (double E0 : {kEnergyRange.lo, kEnergyRange.hi}) out.push_back({a, b, E0});
    }
  }
  out.push_back({0.32, 1.8, 100.0});
  return out;
}

class PropertySafety : public ::testing::TestWithParam<ModelPoint> {};

TEST_P(PropertySafety, EveryCommandEndsWellOverTheRaceDistances) {
  const ModelPoint& p = GetParam();
  const std::string model = fmt::format(" --a {} --b {} --E0 {}", p.a, p.b, p.E0);
  for (const std::string& d : {std::string("50"), fmt::format("{}", kDistanceRange.hi)}) {
    for (const std::string& command :
         {std::string("plan"), std::string("plan --json"), std::string("simulate --strategy even"),
          std::string("simulate --strategy all-out"),
          std::string("simulate --strategy positive-split --percent 5 --json")}) {
      const std::string args = command + model + " --distance " + d;
      const auto start = std::chrono::steady_clock::now();
      const RunResult r = RunCliLine(args);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      EXPECT_TRUE(r.exit_code == 0 || r.exit_code == kExitUsage || r.exit_code == kExitBadProfile)
          << args << "\n"
          << Describe(r);
      EXPECT_LT(seconds, 30.0) << args;  // a hang, not a speed target
      if (r.exit_code != 0) continue;
      if (command.find("--json") != std::string::npos) {
        EXPECT_TRUE(nlohmann::json::accept(r.out)) << args;
      } else {
        EXPECT_FALSE(HasNonFinite(r.out)) << args << "\n" << r.out.substr(0, 3000);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Box, PropertySafety, ::testing::ValuesIn(BoxPoints()));

TEST(PropertySafetyFit, FitOverTheDragRange) {
  for (const std::string& a : {fmt::format("{}", kDragRange.lo), std::string("0.1"),
                               std::string("1"), fmt::format("{}", kDragRange.hi)}) {
    for (const char* residual : {"relative", "absolute", "time"}) {
      const RunResult r =
          RunCli({"fit", "--records", kSydney, "--drag", a, "--residual", residual, "--json"});
      EXPECT_TRUE(r.exit_code == 0 || r.exit_code == kExitSolverFailure ||
                  r.exit_code == kExitInfeasible)
          << a << " " << residual << "\n"
          << Describe(r);
      if (r.exit_code == 0) {
        EXPECT_TRUE(nlohmann::json::accept(r.out));
      }
    }
  }
}

// ---------------------------------------------------------------------------
// The output layer.

class OutputTest : public ::testing::Test {
 protected:
  static void WriteOne(const std::string& path, std::string_view contents) {
    OutputSet set;
    set.Add(path, contents);
    set.Commit();
  }
  std::vector<std::string> Files() const { return Tree(dir_); }
  TempDir tmp_;
  const fs::path& dir_ = tmp_.path();
};

// ---------------------------------------------------------------------------
// The output layer: atomic files, sets that change together, inputs kept

TEST_F(OutputTest, WriteFileAtomically) {
  const fs::path out = dir_ / "out.json";
  WriteOne(out.string(), "first");
  EXPECT_EQ(ReadFile(out), "first");
  struct stat st;
  ASSERT_EQ(::stat(out.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  WriteOne(out.string(), std::string("second\0with nul", 15));
  EXPECT_EQ(ReadFile(out), std::string("second\0with nul", 15));
  // No temporary file is left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1);
}

TEST_F(OutputTest, WriteFileAtomicallyErrors) {
  const std::string bad = (dir_ / "no_such_dir" / "out.json").string();
  try {
    WriteOne(bad, "x");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kOutput);
    EXPECT_EQ(e.exit_code(), kExitOutput);
    EXPECT_EQ(e.file(), bad);
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(e.reason().find("does not exist"), std::string::npos) << e.reason();
  }
  try {
    WriteOne(dir_.string(), "x");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kOutput);
    EXPECT_NE(e.reason().find("is a directory"), std::string::npos) << e.reason();
  }
}

TEST_F(OutputTest, EnsureDirectory) {
  const fs::path nested = dir_ / "a" / "b" / "c";
  EnsureDirectory(nested.string());
  EXPECT_TRUE(fs::is_directory(nested));
  EnsureDirectory(nested.string());  // existing: fine
  const fs::path file = dir_ / "plain";
  std::ofstream(file) << "x";
  try {
    EnsureDirectory(file.string());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kOutput);
    EXPECT_EQ(e.file(), file.string());
    EXPECT_NE(e.reason().find("not a directory"), std::string::npos) << e.reason();
  }
  try {
    EnsureDirectory((file / "sub").string());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kOutput);
    EXPECT_NE(e.reason().find("cannot create the directory"), std::string::npos) << e.reason();
  }
}

TEST_F(OutputTest, AnInputIsNeverOverwrittenWhateverItsName) {
  const std::string records = (dir_ / "records.csv").string();
  WriteFile(records, "distance_m,time\n50,21.98\n");
  fs::create_symlink(records, dir_ / "link.csv");
  fs::create_hard_link(records, dir_ / "hard.csv");
  (void)ReadInputFile(records, ErrorKind::kRecords);
  for (const std::string& target :
       {records, (dir_ / "link.csv").string(), (dir_ / "hard.csv").string(),
        (dir_ / "." / "records.csv").string()}) {
    try {
      WriteOne(target, "x");
      ADD_FAILURE() << "overwrote " << target;
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_code(), kExitOutput);
      EXPECT_NE(e.reason().find("input"), std::string::npos) << e.reason();
    }
  }
  EXPECT_EQ(ReadFile(records), "distance_m,time\n50,21.98\n");
}

// An input deleted in a long-lived process (the Python module, this suite)
// frees its inode, and the next file created may get it: that file is new,
// not the input, and may be written. The input itself stays protected,
// edited or not, and so does its name.
TEST_F(OutputTest, ANewFileOnADeletedInputsInodeIsNoInput) {
  const fs::path input = dir_ / "records.csv";
  WriteFile(input.string(), "distance_m,time\n50,21.98\n");
  (void)ReadInputFile(input.string(), ErrorKind::kRecords);
  WriteFile(input.string(), "distance_m,time\n50,22.00\n");  // edited in place
  EXPECT_TRUE(IsKnownInput(input.string()));
  EXPECT_THROW(WriteOne(input.string(), "x"), Error);
  struct stat st;
  ASSERT_EQ(::stat(input.c_str(), &st), 0);
  const ino_t inode = st.st_ino;
  fs::remove(input);
  std::optional<fs::path> reused;
  for (int i = 0; i < 100 && !reused; ++i) {
    const fs::path candidate = dir_ / fmt::format("report{}.txt", i);
    WriteFile(candidate.string(), "old");
    ASSERT_EQ(::stat(candidate.c_str(), &st), 0);
    if (st.st_ino == inode) reused = candidate;
  }
  // The input's own name stays an input's, whatever file it names now.
  WriteFile(input.string(), "a new file under the input's name");
  EXPECT_TRUE(IsKnownInput(input.string()));
  if (!reused) GTEST_SKIP() << "the file system gave the freed inode to none of 100 new files";
  struct statx sx;
  if (::statx(AT_FDCWD, reused->c_str(), 0, STATX_BTIME, &sx) != 0 ||
      !(sx.stx_mask & STATX_BTIME)) {
    GTEST_SKIP() << "the file system gives no birth time: the inode alone decides, and refuses";
  }
  EXPECT_FALSE(IsKnownInput(reused->string())) << *reused;
  WriteOne(reused->string(), "new report");
  EXPECT_EQ(ReadFile(*reused), "new report");
}

TEST_F(OutputTest, ASetChangesTogetherOrNotAtAll) {
  WriteOne((dir_ / "report.txt").string(), "old report");
  WriteOne((dir_ / "fit.json").string(), "old json");
  {
    OutputSet set;
    set.Add((dir_ / "report.txt").string(), "new report");
    EXPECT_THROW(set.Add((dir_ / "missing_dir" / "fit.json").string(), "new json"), Error);
    // The set is abandoned: nothing of it is renamed.
  }
  EXPECT_EQ(ReadFile(dir_ / "report.txt"), "old report");
  EXPECT_EQ(ReadFile(dir_ / "fit.json"), "old json");
  EXPECT_EQ(Files().size(), 2u) << "temporaries left";
  // A commit that fails (a target became a directory after it was staged)
  // changes no file and leaves no temporary.
  OutputSet set;
  set.Add((dir_ / "report.txt").string(), "new report");
  set.Add((dir_ / "zz").string(), "new zz");
  fs::create_directory(dir_ / "zz");
  fs::create_directory(dir_ / "zz" / "occupied");
  EXPECT_THROW(set.Commit(), Error);
  EXPECT_EQ(ReadFile(dir_ / "report.txt"), "old report");
  EXPECT_EQ(Files().size(), 4u) << "temporaries or backups left: "
                                << ::testing::PrintToString(Files());
}

TEST_F(OutputTest, TemporariesAreUniquePerWriter) {
  const std::string target = (dir_ / "out.csv").string();
  OutputSet a, b;
  a.Add(target, "a");
  b.Add(target, "b");
  EXPECT_NE(a.TemporaryName(target), b.TemporaryName(target));
  StreamedOutput s1(target), s2(target);
  std::fputs("one", s1.file());
  std::fputs("two", s2.file());
  s1.Commit();
  EXPECT_EQ(ReadFile(target), "one");
  s2.Commit();
  EXPECT_EQ(ReadFile(target), "two");
}

TEST_F(OutputTest, AnAbandonedStreamLeavesNothing) {
  {
    StreamedOutput s((dir_ / "big.csv").string());
    std::fputs("partial", s.file());
  }
  EXPECT_TRUE(Files().empty());
}

}  // namespace
}  // namespace test_safety
}  // namespace swimfit
