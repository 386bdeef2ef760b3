// Hostile and careless input, end to end: no input may run a command, crash
// the tool, or cost the user a file. Each test is one class of defect; the
// cases inside it are the instances a user or an attacker would try.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <cstdio>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "support.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/input_file.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/plotting/gnuplot.hpp"

namespace swimfit {
namespace {

using namespace testing_support;
namespace fs = std::filesystem;

const std::string kRepo = SWIMFIT_SOURCE_DIR;

// Every file under `dir` (recursively), for "nothing was created" checks.
std::vector<std::string> Tree(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    out.push_back(fs::relative(it->path(), dir).string());
  }
  return out;
}

// ---------------------------------------------------------------------------
// Text helpers.

TEST(Utf8, FindsTheFirstIllFormedByte) {
  EXPECT_TRUE(IsValidUtf8("M\xc3\xbcller \xf0\x9d\x84\x9e"));  // ü, U+1D11E
  EXPECT_EQ(FindInvalidUtf8("M\xfcller"), 1u);                  // Latin-1 ü
  EXPECT_EQ(FindInvalidUtf8("ab\xc0\xaf"), 2u);                 // overlong '/'
  EXPECT_EQ(FindInvalidUtf8("\xed\xa0\x80"), 0u);               // a surrogate
  EXPECT_EQ(FindInvalidUtf8("\xf4\x90\x80\x80"), 0u);           // above U+10FFFF
  EXPECT_EQ(FindInvalidUtf8("x\xe2\x82"), 1u);                  // truncated
  EXPECT_EQ(FindInvalidUtf8("\xc4\xbf"), std::string::npos);    // U+013F is valid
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
  for (const char* bad : {"set title \"`id`\"\n", "print `id`\n", "x = system('id')\n",
                          "!id\n", "set xrange [0:1]; !id\n", "eval 'print 1'\n", "load 'a.gp'\n",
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
    const RunResult fit = RunCli({"fit", spec, "--plots", (figs / "fit").string()});
    EXPECT_EQ(fit.exit_code, 0) << Describe(fit);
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

// The file name of a fit JSON becomes the figures' label.
TEST(GnuplotSafety, HostileFileNamesRunNothing) {
  TempDir dir;
  const RunResult fit = RunCli({"fit", "fits/wang2006.toml", "--json"});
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
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), InputKind::kOutput);
    EXPECT_EQ(e.exit_code(), kExitOutput);
    EXPECT_EQ(e.file(), bad);
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(e.reason().find("does not exist"), std::string::npos) << e.reason();
  }
  try {
    WriteOne(dir_.string(), "x");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), InputKind::kOutput);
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
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), InputKind::kOutput);
    EXPECT_EQ(e.file(), file.string());
    EXPECT_NE(e.reason().find("not a directory"), std::string::npos) << e.reason();
  }
  try {
    EnsureDirectory((file / "sub").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.kind(), InputKind::kOutput);
    EXPECT_NE(e.reason().find("cannot create the directory"), std::string::npos) << e.reason();
  }
}

TEST_F(OutputTest, AnInputIsNeverOverwrittenWhateverItsName) {
  const std::string records = (dir_ / "records.csv").string();
  WriteFile(records, "distance_m,time\n50,21.98\n");
  fs::create_symlink(records, dir_ / "link.csv");
  fs::create_hard_link(records, dir_ / "hard.csv");
  (void)ReadInputFile(records, InputKind::kRecords);
  for (const std::string& target :
       {records, (dir_ / "link.csv").string(), (dir_ / "hard.csv").string(),
        (dir_ / "." / "records.csv").string()}) {
    try {
      WriteOne(target, "x");
      ADD_FAILURE() << "overwrote " << target;
    } catch (const InputError& e) {
      EXPECT_EQ(e.exit_code(), kExitOutput);
      EXPECT_NE(e.reason().find("input"), std::string::npos) << e.reason();
    }
  }
  EXPECT_EQ(ReadFile(records), "distance_m,time\n50,21.98\n");
}

TEST_F(OutputTest, ASetChangesTogetherOrNotAtAll) {
  WriteOne((dir_ / "report.txt").string(), "old report");
  WriteOne((dir_ / "fit.json").string(), "old json");
  {
    OutputSet set;
    set.Add((dir_ / "report.txt").string(), "new report");
    EXPECT_THROW(set.Add((dir_ / "missing_dir" / "fit.json").string(), "new json"), InputError);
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
  EXPECT_THROW(set.Commit(), InputError);
  EXPECT_EQ(ReadFile(dir_ / "report.txt"), "old report");
  EXPECT_EQ(Files().size(), 4u) << "temporaries or backups left: " << ::testing::PrintToString(Files());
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
}  // namespace swimfit
