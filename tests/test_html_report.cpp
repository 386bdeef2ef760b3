// The HTML report and its SVG charts: self-contained (no script, nothing
// fetched), every number from the library, user text escaped, and `swimfit
// report` with clear errors. How the page renders is checked in headless
// Chromium by tests/render.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "support.hpp"
#include "swimfit/calibration/aerobic_fit.hpp"
#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/control/race.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/fit_json.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/planning/aerobic_plan.hpp"
#include "swimfit/planning/compare_splits.hpp"
#include "swimfit/planning/split_sheet.hpp"
#include "swimfit/plotting/html_report.hpp"
#include "swimfit/plotting/svg.hpp"
#include "swimfit/report/aerobic_report.hpp"
#include "swimfit/report/report.hpp"
#include "yard_swimmer.hpp"

namespace swimfit {
namespace test_html_report {
namespace {

using testing_support::Contains;
using testing_support::Describe;
using testing_support::ExpectUserError;
using testing_support::RunCli;
using testing_support::RunResult;

int Count(const std::string& text, const std::string& part) {
  int n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) {
    ++n;
  }
  return n;
}

const std::string kWomen =
    std::string(SWIMFIT_SOURCE_DIR) + "/records/wr2025_women_freestyle_lcm.csv";

std::string WomenTurnsFit(AerobicFitResult* out = nullptr) {
  AerobicFitOptions options;
  options.turn_gain = kDefaultTurnGain;
  const RecordSet set = ReadRecords(kWomen);
  const AerobicFitResult fit = FitAerobic(set, options);
  if (out) *out = fit;
  return FormatAerobicJson(fit, set.path);
}

TEST(Svg, TicksAreRoundAndCoverTheRange) {
  EXPECT_EQ(NiceTicks(0.0, 10.0, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(NiceTicks(1.53, 1.97, 4), (std::vector<double>{1.6, 1.7, 1.8, 1.9}));
  const std::vector<double> t = NiceTicks(25.0, 1575.0, 8);
  ASSERT_GE(t.size(), 4u);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 200.0);
  EXPECT_EQ(NiceTicks(3.0, 3.0, 5), (std::vector<double>{3.0}));
}

TEST(Svg, TextIsEscapedAndTheChartHasItsSeries) {
  SvgChart chart;
  chart.id = "a b<";  // not [a-z0-9-]: made safe
  chart.title = "<script>alert('x')</script> & \"quotes\"\x01";
  chart.series.push_back({"line", {0, 1, 2}, {1, 3, 2}});
  chart.series.push_back({"dots", {0.5, std::nan("")}, {2, 2}, "#c0392b", false, true});
  const std::string svg = RenderSvg(chart);
  EXPECT_FALSE(Contains(svg, "<script")) << svg;
  EXPECT_TRUE(
      Contains(svg, "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;quotes&quot;"));
  EXPECT_TRUE(Contains(svg, "id=\"a-b-\"")) << svg;
  EXPECT_EQ(Count(svg, "<polyline"), 1);
  EXPECT_EQ(Count(svg, "<circle"), 2);  // one finite dot and its legend mark
  EXPECT_EQ(XmlEscape("a\xff"), "a\xEF\xBF\xBD");
  SvgChart empty;
  EXPECT_TRUE(Contains(RenderSvg(empty), "no data"));
}

TEST(HtmlReport, SelfContainedWithTheLibrarysNumbers) {
  AerobicFitResult fit;
  const std::string doc = WomenTurnsFit(&fit);
  HtmlReportOptions options;
  options.pool = *ParsePool("25m");
  const std::string html = HtmlReport(doc, "women.json", options);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(Count(html, "<section"), 5);
  EXPECT_EQ(Count(html, "<svg"), 2);
  // Nothing runs and nothing is fetched: no script, no link, no source, no
  // url() but the charts' own clip paths.
  for (const char* part : {"<script", "<link", "src=", "<img", "@import", "url(h", "url(/"}) {
    EXPECT_FALSE(Contains(html, part)) << part;
  }
  EXPECT_TRUE(IsValidUtf8(html));
  // The predicted 400 m in the 25 m pool, as the library computes it.
  const AerobicParameters& p = fit.model;
  const double t400 = RaceMinimumTime(p, TurnsGeometry(25.0, kDefaultTurnGain), 400.0);
  EXPECT_TRUE(Contains(html, "<td>400 m</td><td>" + FormatRaceTime(t400) + "</td>")) << t400;
  // The race is the longest record (1500 m), its sheet every 100 m, ending
  // at the model's time.
  const AerobicRacePlan plan =
      PlanAerobicRace(p, 1500.0, *ParsePool("25m"), kDefaultTurnGain, std::nullopt);
  const SplitSheet sheet = OptimalSplitSheet(plan, plan.predicted_time);
  EXPECT_TRUE(Contains(html, "The 1500 m: her optimal race")) << html.substr(0, 400);
  EXPECT_TRUE(Contains(html, "<td>1500 m</td><td>" + FormatRaceTime(sheet.lengths.back().time)));
  EXPECT_TRUE(Contains(html, "<td>100 m</td><td>" + FormatRaceTime(sheet.lengths[3].time)));
  EXPECT_FALSE(Contains(html, "<td>50 m</td><td>" + FormatRaceTime(sheet.lengths[1].time)));
  EXPECT_TRUE(Contains(html, "print"));  // the A4 print rules
  // A race of 16 lengths or fewer gets a row per length.
  options.distance = 200.0;
  const std::string short_race = HtmlReport(doc, "women.json", options);
  const AerobicRacePlan p200 =
      PlanAerobicRace(p, 200.0, *ParsePool("25m"), kDefaultTurnGain, std::nullopt);
  const SplitSheet s200 = OptimalSplitSheet(p200, p200.predicted_time);
  EXPECT_TRUE(Contains(short_race, "<td>25 m</td><td>" + FormatRaceTime(s200.lengths[0].time)));
  EXPECT_TRUE(Contains(short_race, "<td>175 m</td><td>" + FormatRaceTime(s200.lengths[6].time)));
}

// A yard file's records read in yards: the table and the speed chart's axis.
TEST(HtmlReport, AYardFitReadsInYards) {
  const FitResult fit = testing_support::YardSwimmerFit();
  HtmlReportOptions options;
  options.pool = *ParsePool("25yd");
  const std::string html = HtmlReport(FormatJson(fit, CompareWithSpec(fit)), "scy.json", options);
  EXPECT_TRUE(Contains(html, "<tr><td>50 yd</td>")) << html;
  EXPECT_TRUE(Contains(html, "<tr><td>200 yd</td>")) << html;
  EXPECT_FALSE(Contains(html, "<tr><td>45.72 m</td>")) << html;
  EXPECT_TRUE(Contains(html, "race distance (yd)")) << html;
  EXPECT_FALSE(Contains(html, "race distance (m)")) << html;
  // Both speed charts carry the pace per 100 yd on their right.
  std::size_t charts = 0;
  for (std::size_t at = 0; (at = html.find("pace per 100 yd</text>", at)) != std::string::npos;
       ++at) {
    ++charts;
  }
  EXPECT_EQ(charts, 2u) << html;
}

// The round paces beside a speed axis: each at the speed that swims 100 of
// the unit in that time, the fastest first, none crowding the one above it.
TEST(HtmlReport, PaceTicksSitAtTheirSpeeds) {
  for (const double per : {100.0, 100.0 * kMetresPerYard}) {
    const std::vector<PaceTick> ticks = PaceTicks(0.9, 1.8, per);
    ASSERT_GE(ticks.size(), 3u);
    for (std::size_t i = 0; i < ticks.size(); ++i) {
      EXPECT_NEAR(ticks[i].speed * ticks[i].pace, per, 1e-9);
      EXPECT_GE(ticks[i].speed, 0.9);
      EXPECT_LE(ticks[i].speed, 1.8);
      if (i > 0) {
        EXPECT_GE(ticks[i - 1].speed - ticks[i].speed, 0.1 * 0.9 - 1e-12);
      }
    }
  }
  // 41.7 s to 1:23.3 per 100 m: every 10 s, but 1:10 (1.43 m/s) would sit
  // within 10 % of the axis (0.24 m/s) of 1:00 (1.67 m/s).
  std::vector<std::string> labels;
  for (const PaceTick& t : PaceTicks(0.0, 2.4, 100.0)) labels.push_back(t.label);
  EXPECT_EQ(labels, (std::vector<std::string>{"50", "1:00", "1:20"}));
  EXPECT_TRUE(PaceTicks(0.0, 0.0, 100.0).empty());
}

TEST(HtmlReport, AGoalTimeScalesTheSheetAndUserTextIsEscaped) {
  // The paper's fit, with an athlete's name that is markup.
  const RunResult fit = RunCli({"fit", testing_support::kOneCandidateSpec, "--json"});
  ASSERT_EQ(fit.exit_code, kExitOk) << Describe(fit);
  nlohmann::json doc = nlohmann::json::parse(fit.out);
  for (auto& r : doc["records"]) r["athlete"] = "<img src=x onerror=alert(1)>";
  HtmlReportOptions options;
  options.distance = 200.0;
  options.target = 120.0;
  const std::string html = HtmlReport(doc.dump(), "hostile.json", options);
  EXPECT_FALSE(Contains(html, "<img")) << "markup from a record file";
  EXPECT_TRUE(Contains(html, "&lt;img src=x onerror=alert(1)&gt;"));
  EXPECT_TRUE(Contains(html, "<td>200 m</td><td>2:00.00</td>"));
  EXPECT_TRUE(Contains(html, "200 m or less"));  // the paper's model's limit
  EXPECT_FALSE(Contains(html, "<td>400 m</td>"));
  options.distance = 110.0;
  EXPECT_THROW(HtmlReport(doc.dump(), "x.json", options), std::invalid_argument);
  EXPECT_THROW(HtmlReport("{\"not\": \"a fit\"}", "x.json"), Error);
}

// Her real races: a section each, her laps against the optimal race scaled
// to her time, the library's comparison; a name that is markup is text.
TEST(HtmlReport, HerRealRaceAgainstTheOptimalOne) {
  const std::string doc = WomenTurnsFit();
  const std::string file =
      std::string(SWIMFIT_SOURCE_DIR) + "/records/ledecky2016_women_400free_lcm.csv";
  RecordSet races = ReadRecords(file);
  races.records.push_back(races.records.front());
  races.records.back().athlete = "<script>x</script>";
  HtmlReportOptions options;
  options.races = races;
  options.races_path = file;
  const std::string html = HtmlReport(doc, "women.json", options);
  EXPECT_EQ(Count(html, "<section id=\"real-race-"), 2);
  EXPECT_FALSE(Contains(html, "<script>"));
  EXPECT_TRUE(Contains(html, "&lt;script&gt;x&lt;/script&gt;, 400 m in a 50m pool"));
  const FitModel fit = ParseFitModelWithSupply(doc, "women.json");
  const AerobicSplitComparison c =
      CompareAerobicSplits(AerobicParameters{fit.model.a, fit.model.b, fit.model.E0, fit.sigma},
                           races.records[0], file, std::nullopt, fit.turn_gain, fit.start);
  EXPECT_TRUE(
      Contains(html, fmt::format("differ from hers by {:.2f} s", c.rms_shape_interval_error)))
      << html;
  // Her first lap is her fastest against the model's shape: she dived, it did not.
  EXPECT_TRUE(Contains(html, "most at the lap to 50 m, where she was")) << html;
  EXPECT_TRUE(Contains(html, "<tr><td>400 m</td><td>3:56.46</td><td>28.92</td>")) << html;
  EXPECT_TRUE(Contains(html, "An end spurt"));
  // No race with splits: an error naming the file.
  options.races = ReadRecords(kWomen);
  options.races_path = kWomen;
  EXPECT_THROW(HtmlReport(doc, "women.json", options), Error);
}

// Over the corners of the valid parameter box, with and without the aerobic
// supply and the turns: a page, or a clear rejection of the race, never a
// crash, a hang or a non-finite number on the page.
// A club swimmer's short-course bests: the page is for her pool unless told
// otherwise, gives the 50s beside the lengths, and says how far the model
// is from her records (+14.8 % at 200 m), though the fit raised no warning.
TEST(HtmlReport, HerOwnPoolAndHowFarTheModelIsFromHer) {
  const RunResult fit =
      RunCli({"fit", "--records", "records/example_club_swimmer_scm.csv", "--json"});
  ASSERT_EQ(fit.exit_code, kExitOk) << Describe(fit);
  const nlohmann::json doc = nlohmann::json::parse(fit.out);
  ASSERT_TRUE(doc["warnings"].empty());
  double worst = 0.0;
  for (const auto& r : doc["records"]) {
    const double e =
        (r["predicted_time"].get<double>() - r["time"].get<double>()) / r["time"].get<double>();
    if (std::abs(e) > std::abs(worst)) worst = e;
  }
  const std::string html = HtmlReport(fit.out, "her.json");
  EXPECT_TRUE(Contains(html, "predictions for a 25 m pool")) << html;
  EXPECT_TRUE(Contains(html, fmt::format("misses her records by up to {:+.1f} %", 100.0 * worst)))
      << html;
  EXPECT_FALSE(Contains(html, "None: the fit raised no warning")) << html;
  EXPECT_TRUE(Contains(html, "<th>every 50 m</th>")) << html;
  HtmlReportOptions options;
  options.pool = *ParsePool("50m");
  const std::string lcm = HtmlReport(fit.out, "her.json", options);
  EXPECT_TRUE(Contains(lcm, "predictions for a 50 m pool"));
  EXPECT_FALSE(Contains(lcm, "<th>every 50 m</th>"));
  // The paper's records fit within 3 % nowhere either: the note is there too,
  // and a fit that meets its records has none (the women's, from rest, with
  // the aerobic model).
  const RunResult aerobic = RunCli({"fit", "--records", "records/wr2025_women_freestyle_lcm.csv",
                                    "--model", "aerobic", "--json"});
  ASSERT_EQ(aerobic.exit_code, kExitOk) << Describe(aerobic);
  const std::string close = HtmlReport(aerobic.out, "women.json");
  EXPECT_FALSE(Contains(close, "misses her records")) << close;
}

// A drag and a turn gain the fit estimated are called fitted; held ones are
// not.
TEST(HtmlReport, SaysWhatTheFitEstimated) {
  testing_support::TempDir dir;
  const std::string both = (dir.path() / "both.csv").string();
  testing_support::WriteFile(both,
                             "distance_m,time,pool\n50,25.00,LCM\n100,55.00,LCM\n100,53.50,SCM\n"
                             "200,2:00.00,SCM\n400,4:20.00,LCM\n");
  const RunResult fitted = RunCli({"fit", "--records", both, "--model", "aerobic-turns",
                                   "--fit-turn-gain", "--drag-prior-sd", "0.05", "--json"});
  ASSERT_EQ(fitted.exit_code, kExitOk) << Describe(fitted);
  const std::string html = HtmlReport(fitted.out, "both.json");
  EXPECT_TRUE(Contains(html, "(fitted to her records, with a prior from active-drag")) << html;
  EXPECT_TRUE(Contains(html, "carries her for nothing (fitted to her records).")) << html;
  const RunResult held = RunCli({"fit", "--records", both, "--model", "aerobic-turns", "--json"});
  ASSERT_EQ(held.exit_code, kExitOk) << Describe(held);
  const std::string plain = HtmlReport(held.out, "both.json");
  EXPECT_TRUE(Contains(plain, "(fixed, from active-drag measurements).")) << plain;
  EXPECT_TRUE(Contains(plain, "carries her for nothing (held, not fitted).")) << plain;
  // A flag that is not a boolean is a spec error, named.
  nlohmann::json bad = nlohmann::json::parse(held.out);
  bad["model"]["a_fitted"] = "yes";
  try {
    HtmlReport(bad.dump(), "bad.json");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kSpec);
    EXPECT_TRUE(Contains(e.what(), "model.a_fitted must be true or false")) << e.what();
  }
}

// Every corner gives a page, but for those whose swimmer is slower than
// any (the report says so): the least store with no supply (its races
// take sqrt(a*d^3/E0), 400 m on 0.1 J/kg in 4 hours), and
// a terminal speed sqrt(b/a) below the slowest race's mean speed.
TEST(HtmlReport, EveryCornerOfTheParameterBoxGivesAPage) {
  int pages = 0, refused = 0;
  for (const double a : {kDragRange.lo, 0.32, kDragRange.hi}) {
    for (const double b : {kForceRange.lo, 1.8, kForceRange.hi}) {
      for (const double E0 : {kEnergyRange.lo, 176.0, kEnergyRange.hi}) {
        for (const double sigma : {0.0, 1.5, kSupplyRange.hi}) {
          for (const bool turns : {false, true}) {
            nlohmann::json doc;
            doc["model"] = {{"a", a}, {"b", b}, {"E0", E0}, {"sigma", sigma}};
            if (sigma > 0.0 || turns) doc["model"]["name"] = turns ? "aerobic-turns" : "aerobic";
            if (turns) doc["model"]["turn_gain_m"] = kDefaultTurnGain;
            doc["records"] = nlohmann::json::array(
                {{{"distance_m", 50.0}, {"time", 25.0}}, {{"distance_m", 400.0}, {"time", 260.0}}});
            const std::string where =
                fmt::format("a {} b {} E0 {} sigma {} turns {}", a, b, E0, sigma, turns);
            std::string html;
            try {
              html = HtmlReport(doc.dump(), "corner.json");
            } catch (const Error& e) {
              const bool no_swimmer = (E0 == kEnergyRange.lo && sigma == 0.0) ||
                                      TerminalSpeed(a, b) < kMeanRaceSpeedRange.lo;
              if (no_swimmer && e.kind() == ErrorKind::kInfeasible &&
                  Contains(e.what(),
                           "corner.json: its model's races cannot be drawn: with these "
                           "parameters the race is slower than any swimmer's")) {
                ++refused;
              } else {
                ADD_FAILURE() << where << ": " << e.what();
              }
              continue;
            } catch (const std::exception& e) {
              ADD_FAILURE() << where << ": " << e.what();
              continue;
            }
            ++pages;
            EXPECT_TRUE(IsValidUtf8(html)) << where;
            for (const char* bad : {">nan", ">inf", "nan<", "inf<", "never"}) {
              EXPECT_FALSE(Contains(html, bad)) << where << ": " << bad;
            }
            EXPECT_EQ(Count(html, "<svg"), 2) << where;
          }
        }
      }
    }
  }
  // The least store with no supply: 3 a x 3 b x 2. The terminal speed: a at
  // its largest and b at its least, 3 E0 x 3 sigma x 2, two of them also
  // among the first.
  EXPECT_EQ(refused, 18 + 16);
  EXPECT_EQ(pages, 3 * 3 * 3 * 3 * 2 - refused);
}

TEST(ReportCli, WritesThePageAndNamesBadInput) {
  testing_support::TempDir dir;
  const std::string out = (dir.path() / "report.html").string();
  const RunResult r = RunCli({"report", testing_support::kOneCandidateSpec, "--html", out});
  ASSERT_EQ(r.exit_code, kExitOk) << Describe(r);
  EXPECT_TRUE(Contains(r.out, "wrote")) << r.out;
  const std::string html = testing_support::ReadFile(out);
  EXPECT_EQ(Count(html, "<svg"), 2);
  EXPECT_TRUE(Contains(html, "Gary Hall Jr."));  // the 50 m record's athletes name the page

  const std::string fit = dir.Write(
      "fit.json", RunCli({"fit", "--records", kWomen, "--model", "aerobic-turns", "--json"}).out);
  const RunResult yards = RunCli(
      {"report", fit, "--html", out, "--pool", "25yd", "--distance", "500", "--target", "4:40"});
  ASSERT_EQ(yards.exit_code, kExitOk) << Describe(yards);
  EXPECT_TRUE(Contains(testing_support::ReadFile(out), "<td>500 yd</td><td>4:40.00</td>"));

  ExpectUserError(RunCli({"report", fit, "--html", fit}), kExitOutput, fit, "");
  EXPECT_TRUE(Contains(testing_support::ReadFile(fit), "\"model\""))
      << "the input is never overwritten";
  const std::string bad = dir.Write("bad.json", "{\"records\": []}\n");
  ExpectUserError(RunCli({"report", bad, "--html", out}), kExitBadSpec, bad, "model");
  ExpectUserError(RunCli({"report", fit, "--html", out, "--distance", "110"}), kExitUsage,
                  "<command line>", "whole number of pool lengths");
  ExpectUserError(RunCli({"report", fit, "--html", out, "--pool", "33m"}), kExitUsage,
                  "<command line>", "--pool");
  ExpectUserError(RunCli({"report", fit, "--html", out, "--target", "soon"}), kExitUsage,
                  "<command line>", "--target");
}

}  // namespace
}  // namespace test_html_report
}  // namespace swimfit
