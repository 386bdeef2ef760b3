// Record files: parsing, provenance, and every error a user can make.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

#include "support.hpp"
#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"

namespace swimfit {
namespace test_records {
namespace {

namespace fs = std::filesystem;
using namespace testing_support;

const std::string kSource = SWIMFIT_SOURCE_DIR;

// Parses `text` expecting an Error of kind kRecords on `line` whose
// reason contains `phrase`.
void ExpectRecordsError(const std::string& text, int line, const std::string& phrase) {
  try {
    ParseRecords(text, "mem.csv");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRecords) << e.what();
    EXPECT_EQ(e.exit_code(), kExitBadRecords);
    EXPECT_EQ(e.file(), "mem.csv");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(e.reason().find(phrase), std::string::npos)
        << "reason '" << e.reason() << "' lacks '" << phrase << "'";
  }
}

void ExpectTimeError(const std::string& text, const std::string& phrase) {
  try {
    const double t = ParseTime(text);
    ADD_FAILURE() << "'" << text << "' parsed as " << t;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(phrase), std::string::npos)
        << "reason '" << e.what() << "' lacks '" << phrase << "'";
  }
}

// ---------------------------------------------------------------------------
// ParseTime

TEST(ParseTime, Seconds) {
  EXPECT_DOUBLE_EQ(ParseTime("21.98"), 21.98);
  EXPECT_DOUBLE_EQ(ParseTime("48.30"), 48.30);
  EXPECT_DOUBLE_EQ(ParseTime("48"), 48.0);
  EXPECT_DOUBLE_EQ(ParseTime("  48.3 "), 48.3);
  EXPECT_DOUBLE_EQ(ParseTime("105.35"), 105.35);
}

TEST(ParseTime, MinutesAndHours) {
  EXPECT_DOUBLE_EQ(ParseTime("1:45.35"), 105.35);
  EXPECT_DOUBLE_EQ(ParseTime("0:48.30"), 48.30);
  EXPECT_DOUBLE_EQ(ParseTime("15:31.02"), 931.02);
  EXPECT_DOUBLE_EQ(ParseTime("1:02:03.50"), 3723.5);
  EXPECT_DOUBLE_EQ(ParseTime("1:02:03.5"), 3723.5);
}

// FormatRaceTime writes what ParseTime reads, to the hundredth; beyond the
// minutes a long long holds it gives seconds (the conversion to minutes would be
// undefined there), and "never" for a time that is not finite.
TEST(ParseTime, ReadsWhatFormatRaceTimeWrites) {
  for (double t : {21.98, 59.994, 105.35, 931.02, 3723.5, 36000.0, 1e9}) {
    EXPECT_NEAR(ParseTime(FormatRaceTime(t)), t, 0.005 + 1e-12 * t) << FormatRaceTime(t);
  }
  EXPECT_EQ(FormatRaceTime(3723.5), "1:02:03.50");
  EXPECT_EQ(FormatRaceTime(1e300), "1e+300");
  EXPECT_EQ(FormatRaceTime(std::numeric_limits<double>::max()), "1.79769e+308");
  EXPECT_EQ(FormatRaceTime(std::numeric_limits<double>::infinity()), "never");
}

TEST(ParseTime, Rejects) {
  ExpectTimeError("1:75.00", "seconds must be below 60");
  ExpectTimeError("1:60", "seconds must be below 60");
  ExpectTimeError("1:75:00.00", "minutes must be below 60");
  ExpectTimeError("-21.98", "negative");
  ExpectTimeError("", "empty");
  ExpectTimeError("   ", "empty");
  ExpectTimeError("abc", "'abc' is not a time");
  ExpectTimeError("1:7x.35",
                  "time '1:7x.35' is not a time (expected seconds such as 48.30 or "
                  "m:ss.hh such as 1:45.35)");
  ExpectTimeError("21.98s", "not a time");
  ExpectTimeError("21.98 x", "not a time");
  ExpectTimeError("2e1", "not a time");
  ExpectTimeError("inf", "not a time");
  ExpectTimeError("nan", "not a time");
  ExpectTimeError("21.", "not a time");
  ExpectTimeError(".5", "not a time");
  ExpectTimeError("1::05", "not a time");
  ExpectTimeError("1:2:3:4", "not a time");
  ExpectTimeError("+21.98", "not a time");
  ExpectTimeError("0", "zero");
  ExpectTimeError("0:00.00", "zero");
}

// ---------------------------------------------------------------------------
// Good paths

TEST(Records, QuotedFieldsCommentsAndMinutes) {
  const std::string text =
      "# a comment line\n"
      "\n"
      "distance_m,time,athlete,competition\n"
      "# comment between rows\n"
      "200,1:45.35,Pieter van den Hoogenband,\"2000 Olympic Games, Sydney\"\n"
      "\n"
      "50,21.98,\"Gary Hall Jr., Anthony Ervin\",\"He said \"\"tie\"\"\"\n"
      "100,48.30,Pieter van den Hoogenband,\n";
  const RecordSet rs = ParseRecords(text, "mem.csv");
  EXPECT_EQ(rs.path, "mem.csv");
  ASSERT_EQ(rs.records.size(), 3u);
  // Sorted by distance, each with the line it came from.
  EXPECT_DOUBLE_EQ(rs.records[0].distance_m, 50.0);
  EXPECT_DOUBLE_EQ(rs.records[0].time_s, 21.98);
  EXPECT_EQ(rs.records[0].athlete, "Gary Hall Jr., Anthony Ervin");
  EXPECT_EQ(rs.records[0].competition, "He said \"tie\"");
  EXPECT_EQ(rs.records[0].line, 7);
  EXPECT_DOUBLE_EQ(rs.records[1].distance_m, 100.0);
  EXPECT_EQ(rs.records[1].line, 8);
  EXPECT_EQ(rs.records[1].competition, "");
  EXPECT_DOUBLE_EQ(rs.records[2].distance_m, 200.0);
  EXPECT_DOUBLE_EQ(rs.records[2].time_s, 105.35);
  EXPECT_EQ(rs.records[2].time_text, "1:45.35");
  EXPECT_EQ(rs.records[2].competition, "2000 Olympic Games, Sydney");
  EXPECT_EQ(rs.records[2].line, 5);
  ASSERT_NE(rs.Find(100.0), nullptr);
  EXPECT_EQ(rs.Find(100.0)->line, 8);
  EXPECT_EQ(rs.Find(400.0), nullptr);
}

// Dates come out as ISO 8601 wherever the file leaves no doubt; one that
// could be day or month first stays as written; a recognised form that is
// no calendar date is an error on its line.
TEST(Records, DatesReadAsIso) {
  std::string text = "set,distance_m,time,date\n";
  const std::vector<std::string> given = {"2009-07-28", "28.07.2009", "1.8.2009",   "2009/07/28",
                                          "28/07/2009", "07/28/2009", "07/08/2009", "2009",
                                          "",           "29.02.2024"};
  for (std::size_t i = 0; i < given.size(); ++i) {
    text += "s" + std::to_string(i) + ",50,25.00," + given[i] + "\n";
  }
  const RecordSet rs = ParseRecords(text, "mem.csv");
  std::vector<std::string> dates;
  for (const Record& r : rs.records) dates.push_back(r.date);
  EXPECT_EQ(dates, (std::vector<std::string>{"2009-07-28", "2009-07-28", "2009-08-01", "2009-07-28",
                                             "2009-07-28", "2009-07-28", "07/08/2009", "2009", "",
                                             "2024-02-29"}));
  ExpectRecordsError("distance_m,time,date\n50,25.00,2009-07-28\n100,55.00,31.02.2009\n", 3,
                     "date '31.02.2009' is not a calendar date");
  ExpectRecordsError("distance_m,time,date\n50,25.00,29.02.2023\n", 2, "not a calendar date");
  ExpectRecordsError("distance_m,time,date\n50,25.00,2009-13-01\n", 2, "not a calendar date");
  ExpectRecordsError("distance_m,time,date\n50,25.00,13/13/2009\n", 2, "not a calendar date");
  ExpectRecordsError("distance_m,time,date\n50,25.00,0/5/2009\n", 2, "not a calendar date");
}

TEST(Records, AQuotedFieldIsOneLine) {
  // Commas and doubled quotes inside quotes are data...
  const RecordSet rs = ParseRecords(
      "distance_m,time,athlete\n50,21.98,\"Hall Jr., Gary \"\"the Shark\"\"\"\n100,48.30,x\n",
      "mem.csv");
  ASSERT_EQ(rs.records.size(), 2u);
  EXPECT_EQ(rs.records[0].athlete, "Hall Jr., Gary \"the Shark\"");
  // ...but an unbalanced quote does not swallow the records after it.
  ExpectRecordsError(
      "distance_m,time,athlete\n50,21.98,\"Hall\n100,48.30,van den Hoogenband\n200,1:45.35,x\n", 2,
      "a quoted field is not closed on this line");
}

TEST(Records, CrlfBomAndNoFinalNewline) {
  const std::string text =
      "\xEF\xBB\xBF"
      "distance_m,time\r\n50,21.98\r\n100,48.30";
  const RecordSet rs = ParseRecords(text, "mem.csv");
  ASSERT_EQ(rs.records.size(), 2u);
  EXPECT_EQ(rs.records[1].line, 3);
  EXPECT_DOUBLE_EQ(rs.records[1].time_s, 48.30);
}

TEST(Records, OldMacLineEndings) {
  const RecordSet rs = ParseRecords("# c\rdistance_m,time\r50,21.98\r100,48.30\r", "mem.csv");
  ASSERT_EQ(rs.records.size(), 2u);
  EXPECT_EQ(rs.records[0].line, 3);
  EXPECT_EQ(rs.records[1].line, 4);
}

TEST(Records, YardsAreConvertedToMetres) {
  const RecordSet rs =
      ParseRecords("distance_yd,time,pool\n50,18.47,scy\n100,39.90,SCY\n", "mem.csv");
  ASSERT_EQ(rs.records.size(), 2u);
  EXPECT_DOUBLE_EQ(rs.records[0].distance_m, 45.72);
  EXPECT_DOUBLE_EQ(rs.records[1].distance_m, 91.44);
  EXPECT_EQ(rs.records[0].pool, "SCY");  // normalised to upper case
  EXPECT_NE(rs.Find(91.44), nullptr);
}

TEST(Records, ColumnNamesIgnoreCaseAndSpaces) {
  const RecordSet rs = ParseRecords(" Distance_M , TIME \n50 , 21.98 \n", "mem.csv");
  ASSERT_EQ(rs.records.size(), 1u);
  EXPECT_DOUBLE_EQ(rs.records[0].time_s, 21.98);
  EXPECT_EQ(rs.records[0].time_text, "21.98");
}

TEST(Records, Splits) {
  const RecordSet rs = ParseRecords(
      "distance_m,time,athlete,splits\n"
      "200,1:42.00,Paul Biedermann,24.23;50.12;1:16.30;1:42.00\n"
      "100,46.91,Cesar Cielo,22.17 46.91\n",
      "mem.csv");
  ASSERT_EQ(rs.records.size(), 2u);
  ASSERT_EQ(rs.records[0].splits_s.size(), 2u);
  EXPECT_DOUBLE_EQ(rs.records[0].splits_s[0], 22.17);
  ASSERT_EQ(rs.records[1].splits_s.size(), 4u);
  EXPECT_DOUBLE_EQ(rs.records[1].splits_s[2], 76.30);
  EXPECT_DOUBLE_EQ(rs.records[1].splits_s[3], 102.00);
}

TEST(Records, SetsInBatchFile) {
  const RecordSet rs = ParseRecords(
      "set,distance_m,time\n"
      "2012,100,47.52\n"
      "2016,50,21.40\n"
      "2012,50,21.34\n"
      "2016,100,47.58\n",
      "mem.csv");
  ASSERT_EQ(rs.records.size(), 4u);
  // Sets in order of first appearance, each sorted by distance.
  EXPECT_EQ(rs.records[0].set, "2012");
  EXPECT_DOUBLE_EQ(rs.records[0].time_s, 21.34);
  EXPECT_EQ(rs.records[1].set, "2012");
  EXPECT_DOUBLE_EQ(rs.records[1].time_s, 47.52);
  EXPECT_EQ(rs.records[2].set, "2016");
  EXPECT_DOUBLE_EQ(rs.records[2].time_s, 21.40);
  EXPECT_EQ(rs.records[3].line, 5);
}

TEST(Records, ShippedSydneyFile) {
  const RecordSet rs = ReadRecords(kSource + "/records/sydney2000_men_freestyle_lcm.csv");
  ASSERT_EQ(rs.records.size(), 3u);
  EXPECT_DOUBLE_EQ(rs.records[0].distance_m, 50.0);
  EXPECT_DOUBLE_EQ(rs.records[0].time_s, 21.98);
  EXPECT_EQ(rs.records[0].athlete, "Gary Hall Jr., Anthony Ervin");
  EXPECT_EQ(rs.records[0].date, "2000-09-22");
  EXPECT_EQ(rs.records[0].source, "olympedia.org/results/8336");
  EXPECT_EQ(rs.records[0].pool, "LCM");
  EXPECT_EQ(rs.records[0].competition, "2000 Olympic Games, Sydney");
  EXPECT_DOUBLE_EQ(rs.records[1].time_s, 48.30);
  EXPECT_EQ(rs.records[1].athlete, "Pieter van den Hoogenband");
  EXPECT_EQ(rs.records[1].source, "olympedia.org/results/8352");
  EXPECT_DOUBLE_EQ(rs.records[2].distance_m, 200.0);
  EXPECT_DOUBLE_EQ(rs.records[2].time_s, 105.35);
  EXPECT_EQ(rs.records[2].date, "2000-09-18");
  EXPECT_EQ(rs.records[2].source, "olympedia.org/results/8368");
}

TEST(Records, AllShippedFilesRead) {
  struct Expected {
    const char* file;
    double t50, t100, t200;
    const char* sex;
  };
  const Expected files[] = {
      {"sydney2000_men_freestyle_lcm.csv", 21.98, 48.30, 105.35, "M"},
      {"london2012_men_freestyle_lcm.csv", 21.34, 47.52, 103.14, "M"},
      {"rio2016_men_freestyle_lcm.csv", 21.40, 47.58, 104.65, "M"},
      {"tokyo2020_men_freestyle_lcm.csv", 21.07, 47.02, 104.22, "M"},
      {"london2012_women_freestyle_lcm.csv", 24.05, 53.00, 113.61, "F"},
      {"rio2016_women_freestyle_lcm.csv", 24.07, 52.70, 113.73, "F"},
      {"tokyo2020_women_freestyle_lcm.csv", 23.81, 51.96, 113.50, "F"},
  };
  for (const Expected& f : files) {
    SCOPED_TRACE(f.file);
    const RecordSet rs = ReadRecords(kSource + "/records/" + f.file);
    ASSERT_EQ(rs.records.size(), 3u);
    EXPECT_DOUBLE_EQ(rs.records[0].time_s, f.t50);
    EXPECT_DOUBLE_EQ(rs.records[1].time_s, f.t100);
    EXPECT_DOUBLE_EQ(rs.records[2].time_s, f.t200);
    for (const Record& r : rs.records) {
      EXPECT_EQ(r.sex, f.sex);
      EXPECT_EQ(r.pool, "LCM");
      EXPECT_EQ(r.stroke, "freestyle");
      EXPECT_FALSE(r.source.empty());
      EXPECT_FALSE(r.competition.empty());
    }
  }
  // Every shipped file, including any added later, reads without error.
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kSource + "/records")) {
    if (entry.path().extension() != ".csv") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(ReadRecords(entry.path().string()));
    ++count;
  }
  EXPECT_GE(count, 7);
}

// ---------------------------------------------------------------------------
// Errors

TEST(RecordsErrors, UnreadableFile) {
  TempDir dir;
  const std::string missing = (dir.path() / "nope.csv").string();
  try {
    ReadRecords(missing);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRecords);
    EXPECT_EQ(e.file(), missing);
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(e.reason().find("does not exist"), std::string::npos) << e.reason();
  }
  try {
    ReadRecords(dir.path().string());
    ADD_FAILURE() << "no error for a directory";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRecords);
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(e.reason().find("directory"), std::string::npos) << e.reason();
  }
}

TEST(RecordsErrors, EmptyFile) {
  TempDir dir;
  const std::string path = dir.Write("empty.csv", "");
  try {
    ReadRecords(path);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kRecords);
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(e.reason().find("empty"), std::string::npos) << e.reason();
  }
  ExpectRecordsError("", 0, "empty");
  ExpectRecordsError("\n  \n", 0, "empty");
  ExpectRecordsError("# only a comment\n\n", 0, "no header row");
}

TEST(RecordsErrors, ReadRecordsReportsLinesOfTheFile) {
  TempDir dir;
  const std::string path = dir.Write("bad.csv", "# c\ndistance_m,time\n50,21.98\n100,4x.30\n");
  try {
    ReadRecords(path);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(e.reason().find("'4x.30' is not a time"), std::string::npos) << e.reason();
    EXPECT_NE(std::string(e.what()).find(path + ":4: "), std::string::npos) << e.what();
  }
}

TEST(RecordsErrors, HeaderProblems) {
  ExpectRecordsError("# c\ntime,athlete\n21.98,x\n", 2, "missing required column 'distance_m'");
  ExpectRecordsError("distance_m,athlete\n50,x\n", 1, "missing required column 'time'");
  // A file without its header: the first data row is read as one.
  ExpectRecordsError("50,21.98\n100,48.30\n", 1, "is the header row missing?");
  ExpectRecordsError("distance_m,time,Time\n50,21.98,21.98\n", 1, "duplicate column 'time'");
  ExpectRecordsError("distance_m,distance_yd,time\n50,50,21.98\n", 1,
                     "both 'distance_m' and 'distance_yd'");
}

// What spreadsheets and their users write.
TEST(RecordsSpreadsheet, ANameNearAKnownColumnGetsAHint) {
  ExpectRecordsError("distance,time\n50,21.98\n", 1,
                     "unknown column 'distance': did you mean distance_m (or distance_yd");
  ExpectRecordsError("Distance,Time\n50,21.98\n", 1,
                     "unknown column 'Distance': did you mean distance_m");
  ExpectRecordsError("distance_m,time_s\n50,21.98\n", 1, "'time_s': did you mean time?");
  ExpectRecordsError("distance_m,Time (s)\n50,21.98\n", 1, "'Time (s)': did you mean time?");
  ExpectRecordsError("distance_m,time,athelete\n50,21.98,x\n", 1, "did you mean athlete?");
  ExpectRecordsError("distance_m,time,name\n50,21.98,x\n", 1, "'name': did you mean athlete?");
}

TEST(RecordsSpreadsheet, OtherUnknownAndUnnamedColumnsAreIgnoredAndNamed) {
  const RecordSet set = ParseRecords(
      "distance_m,time,notes,,\n50,21.98,felt good,,\n100,48.30,,,\n,,,,\n,,,,\n", "mem.csv");
  ASSERT_EQ(set.records.size(), 2u);
  EXPECT_DOUBLE_EQ(set.records[1].time_s, 48.30);
  const std::vector<std::string> ignored{"notes", "column 4", "column 5"};
  EXPECT_EQ(set.ignored_columns, ignored);
  // A row may leave out the unnamed columns at its end.
  EXPECT_EQ(ParseRecords("distance_m,time,,\n50,21.98\n100,48.30,,\n", "mem.csv").records.size(),
            2u);
  // The fits say what was left out.
  FitSpec one_candidate = DefaultSpec("mem.csv");
  one_candidate.candidates = {CruiseGlide()};
  const FitResult fit = Calibrate(
      one_candidate,
      ParseRecords("distance_m,time,notes\n50,21.98,a\n100,48.30,b\n200,1:45.35,c\n", "mem.csv"));
  const auto w = std::find_if(fit.warnings.begin(), fit.warnings.end(),
                              [](const FitWarning& x) { return x.code == "columns-ignored"; });
  ASSERT_NE(w, fit.warnings.end());
  EXPECT_NE(w->message.find("column 'notes' was not read"), std::string::npos) << w->message;
  // An unnamed column with a value in it is not a spreadsheet's leftover.
  ExpectRecordsError("distance_m,,time\n50,x,21.98\n", 2,
                     "column 2 has no name in the header (line 1) but holds 'x' here");
}

TEST(RecordsSpreadsheet, EmptyRowsAreSkippedLikeBlankLines) {
  const RecordSet set =
      ParseRecords(",,\ndistance_m,time\n,\n50,21.98\n , \n100,48.30\n,\n", "mem.csv");
  ASSERT_EQ(set.records.size(), 2u);
  EXPECT_EQ(set.records[0].line, 4);
  EXPECT_EQ(set.records[1].line, 6);
}

TEST(RecordsSpreadsheet, SemicolonsWithDecimalCommasAreRead) {
  const RecordSet set = ParseRecords(
      "distance_m;time;athlete;splits\n50;21,98;\"Doe, J.\";\n100;48,30;x;23,10\n"
      "200;1:45,35;y;\"24,5;51,0;1:18,0\"\n",
      "mem.csv");
  ASSERT_EQ(set.records.size(), 3u);
  EXPECT_DOUBLE_EQ(set.records[0].time_s, 21.98);
  EXPECT_EQ(set.records[0].athlete, "Doe, J.");
  EXPECT_DOUBLE_EQ(set.records[1].time_s, 48.30);
  EXPECT_EQ(set.records[1].time_text, "48,30");
  EXPECT_DOUBLE_EQ(set.records[2].time_s, 105.35);
  const std::vector<double> splits{24.5, 51.0, 78.0};
  EXPECT_EQ(set.records[2].splits_s, splits);
  // A comma file stays a comma file, though a field holds a semicolon.
  EXPECT_EQ(
      ParseRecords("distance_m,time,athlete\n50,21.98,\"a;b\"\n", "mem.csv").records[0].athlete,
      "a;b");
}

TEST(RecordsSpreadsheet, ADecimalCommaInACommaFileGetsTheDecimalPoint) {
  // Unquoted, it splits the field: the count is off, and the message says why.
  ExpectRecordsError("distance_m,time\n50,21.98\n100,1:07,2\n", 3,
                     "'1:07,2' looks like a decimal comma: write 1:07.2 with a decimal point");
  // Quoted, it reaches the time.
  ExpectRecordsError("distance_m,time\n50,21.98\n100,\"1:07,2\"\n", 3,
                     "write 1:07.2 with a decimal point");
}

TEST(RecordsErrors, NoRecords) {
  ExpectRecordsError("# c\ndistance_m,time\n# nothing else\n", 2, "no records");
}

TEST(RecordsErrors, FieldCount) {
  ExpectRecordsError("distance_m,time,athlete\n50,21.98,x\n100,48.30,van den Hoogenband, P.\n", 3,
                     "row has 4 fields but the header (line 1) has 3 columns");
  ExpectRecordsError("distance_m,time,athlete\n50,21.98\n", 2, "row has 2 fields");
}

TEST(RecordsErrors, MalformedCsv) {
  ExpectRecordsError("distance_m,time,athlete\n50,21.98,\"x\"y\n", 2, "malformed CSV");
  ExpectRecordsError("distance_m,time,athlete\n50,21.98,x\n100,48.30,\"open\n", 3,
                     "not closed on this line");
  ExpectRecordsError("distance_m,time,athlete\n50,21.98,x\n100,48.30,\"open", 3, "never closed");
}

TEST(RecordsErrors, BadDistance) {
  ExpectRecordsError("distance_m,time\n50,21.98\n1OO,48.30\n", 3, "distance '1OO' is not a number");
  ExpectRecordsError("distance_m,time\n-50,21.98\n", 2, "distance '-50' is negative");
  ExpectRecordsError("distance_m,time\n0,21.98\n", 2, "distance '0' is zero");
  ExpectRecordsError("distance_m,time\ninf,21.98\n", 2, "is not a number");
  ExpectRecordsError("distance_m,time\nnan,21.98\n", 2, "is not a number");
  ExpectRecordsError("distance_m,time\n,21.98\n", 2, "distance is empty");
  ExpectRecordsError("distance_m,time\n20000,5:00:00\n", 2, "above 10000 m");
  ExpectRecordsError("distance_yd,time\n11000,3:00:00\n", 2, "11000 yd is above 10000 m");
}

TEST(RecordsErrors, BadTime) {
  ExpectRecordsError("distance_m,time\n50,21.98\n200,1:7x.35\n", 3,
                     "time '1:7x.35' is not a time (expected seconds such as 48.30 or m:ss.hh "
                     "such as 1:45.35)");
  ExpectRecordsError("distance_m,time\n200,1:75.00\n", 2, "seconds must be below 60");
  ExpectRecordsError("distance_m,time\n50,-21.98\n", 2, "negative");
  ExpectRecordsError("distance_m,time\n50,0.00\n", 2, "zero");
  ExpectRecordsError("distance_m,time\n50,\n", 2, "time is empty");
  ExpectRecordsError("distance_m,time\n50,inf\n", 2, "not a time");
  ExpectRecordsError("distance_m,time\n50,21.98 s\n", 2, "not a time");
}

TEST(RecordsErrors, AbsurdSpeeds) {
  ExpectRecordsError("distance_m,time\n50,21.98\n100,18.00\n", 3, "faster than 3 m/s");
  // 200 yd written as metres, or a time in minutes: too slow.
  ExpectRecordsError("distance_m,time\n50,21.98\n100,600\n", 3, "slower than 0.2 m/s");
  ExpectRecordsError("distance_yd,time\n50,10.00\n", 2, "mean speed 4.57 m/s");
}

TEST(RecordsErrors, UnknownPool) {
  ExpectRecordsError("distance_m,time,pool\n50,21.98,LCM\n100,48.30,OWS\n", 3,
                     "unknown pool 'OWS'");
}

TEST(RecordsErrors, DuplicateDistance) {
  ExpectRecordsError("distance_m,time\n50,21.98\n100,48.30\n50,22.10\n", 4,
                     "duplicate distance 50 m (lines 2 and 4)");
  ExpectRecordsError("set,distance_m,time\na,50,21.98\nb,50,22.10\na,50,22.00\n", 4,
                     "duplicate distance 50 m in set 'a' (lines 2 and 4)");
}

// A swimmer's long- and short-course bests at one distance are two races:
// the distance may come once per pool, and times grow with distance within
// a pool only (the turns make a 25 m pool faster).
TEST(Records, OneDistanceInTwoPools) {
  const RecordSet set = ParseRecords(
      "distance_m,time,pool\n100,55.00,LCM\n50,25.00,LCM\n100,53.50,SCM\n200,1:56.00,SCM\n",
      "mem.csv");
  ASSERT_EQ(set.records.size(), 4u);
  EXPECT_EQ(set.records[0].distance_m, 50.0);
  EXPECT_EQ(set.records[1].distance_m, 100.0);
  EXPECT_EQ(set.records[2].distance_m, 100.0);
  EXPECT_NE(set.records[1].pool, set.records[2].pool);
  ExpectRecordsError("distance_m,time,pool\n100,55.00,LCM\n100,53.50,SCM\n100,54.00,LCM\n", 4,
                     "duplicate distance 100 m (lines 2 and 4), both in the LCM pool");
  // Without a pool on both, one distance is one race.
  ExpectRecordsError("distance_m,time,pool\n100,55.00,LCM\n100,53.50,\n", 3,
                     "duplicate distance 100 m (lines 2 and 3): line 3 names no pool");
  ExpectRecordsError("distance_m,time,pool\n100,1:10.00,SCM\n200,1:56.00,LCM\n200,1:09.00,SCM\n", 4,
                     "time 1:09.00 for 200 m is not longer than 1:10.00 for 100 m (line 2)");
}

TEST(RecordsErrors, TimesMustGrowWithDistance) {
  ExpectRecordsError("distance_m,time\n50,21.98\n100,1:10.00\n200,1:09.00\n", 4,
                     "time 1:09.00 for 200 m is not longer than 1:10.00 for 100 m (line 3)");
  ExpectRecordsError("distance_m,time\n200,1:10.00\n100,1:10.00\n", 2, "is not longer than");
  // Within a set only: another set may hold faster times.
  EXPECT_NO_THROW(
      ParseRecords("set,distance_m,time\nm,100,48.30\nw,50,24.05\nm,50,21.98\n", "mem.csv"));
  ExpectRecordsError("set,distance_m,time\nm,100,1:10.00\nw,50,24.05\nm,200,1:09.50\n", 4,
                     "in set 'm' is not longer than");
}

TEST(RecordsErrors, BadSplits) {
  ExpectRecordsError("distance_m,time,splits\n200,1:42.00,24.23;50.12;50.00;1:42.00\n", 2,
                     "split 3 (50.00 s) is not after split 2 (50.12 s)");
  // A split typed as m:ss is shown in seconds too, beside the one it is compared with.
  ExpectRecordsError("distance_m,time,splits\n200,1:42.00,24.23;50.12;1:15.40;1:15.10;1:42.00\n", 2,
                     "split 4 (1:15.10 = 75.10 s) is not after split 3 (75.40 s)");
  ExpectRecordsError("distance_m,time,splits\n100,46.91,22.17;47.50\n", 2,
                     "split 2 (47.50 s) is after the final time 46.91 s");
  ExpectRecordsError("distance_m,time,splits\n100,46.91,22.1x\n", 2,
                     "split 1: time '22.1x' is not a time");
}

}  // namespace
}  // namespace test_records
}  // namespace swimfit
