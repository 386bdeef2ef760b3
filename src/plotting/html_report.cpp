#include "swimfit/plotting/html_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <vector>

#include "swimfit/calibration/aerobic_fit.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/control/race.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/fit_json.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/planning/aerobic_plan.hpp"
#include "swimfit/planning/compare_splits.hpp"
#include "swimfit/planning/split_sheet.hpp"
#include "swimfit/plotting/svg.hpp"
#include "swimfit/report/prediction.hpp"
#include "swimfit_version.hpp"

namespace swimfit {
namespace {

// A model this far from a record (percent of its time) gets a note beside
// the warnings: the page's times are the model's, not the swimmer's.
constexpr double kMisfitNotePercent = 3.0;

// Inline, so that the page needs nothing else. Each section prints on its
// own A4 page; on a phone the tables are set tighter, and scroll sideways
// rather than shrink when they still do not fit.
constexpr const char* kPageStyle = R"css(
body { font-family: "DejaVu Sans", Verdana, sans-serif; color: #111; line-height: 1.45;
       max-width: 50rem; margin: 0 auto; padding: 0.8rem; }
h1 { font-size: 1.5rem; margin: 0.2rem 0; overflow-wrap: anywhere; }
h2 { font-size: 1.2rem; border-bottom: 2px solid #1f5fbf; padding-bottom: 0.15rem; }
.sub { color: #444; margin: 0 0 0.6rem 0; overflow-wrap: anywhere; }
.scroll { overflow-x: auto; }
table { border-collapse: collapse; width: 100%; margin: 0.5rem 0; font-variant-numeric: tabular-nums; }
th, td { padding: 0.2rem 0.5rem; border-bottom: 1px solid #ccc; text-align: right; white-space: nowrap; }
th:first-child, td:first-child { text-align: left; }
tr.value td { border-bottom: none; padding-top: 0.45rem; font-weight: bold; }
td.words { text-align: left; white-space: normal; color: #333; padding-top: 0; }
svg.chart { width: 100%; height: auto; display: block; margin: 0.4rem 0; }
.warning { background: #fff4d6; border-left: 4px solid #d18b00; padding: 0.3rem 0.6rem; margin: 0.4rem 0; }
.note { color: #444; font-size: 0.92rem; }
footer { color: #666; font-size: 0.85rem; margin-top: 1rem; }
@media (max-width: 30rem) {
  body { padding: 0.5rem; }
  table { font-size: 0.86rem; }
  th, td { padding: 0.15rem 0.25rem; }
}
@page { size: A4; margin: 14mm; }
@media print {
  body { max-width: none; padding: 0; font-size: 10.5pt; }
  section { break-after: page; }
  section:last-of-type { break-after: auto; }
  table, svg.chart { break-inside: avoid; }
  svg.chart { max-height: 80mm; }
}
)css";

// The standard race distances of a pool's unit.
std::vector<double> StandardRaceDistances(const Pool& pool) {
  return pool.unit == "yd" ? std::vector<double>{50, 100, 200, 500, 1000, 1650}
                           : std::vector<double>{50, 100, 200, 400, 800, 1500};
}

}  // namespace

std::string HtmlReport(const std::string& fit_json, const std::string& path,
                       const HtmlReportOptions& options) try {
  const FitModel fit = ParseFitModelWithSupply(fit_json, path);
  const nlohmann::json doc = nlohmann::json::parse(fit_json);
  const Pool pool = [&] {
    if (options.pool) return *options.pool;
    // The pool code of each record (the paper's model's fit), else the
    // length of the pool the aerobic model with turns swam it in.
    std::vector<std::string> codes;
    if (doc.contains("records") && doc["records"].is_array()) {
      for (const auto& r : doc["records"]) {
        const auto code = r.is_object() ? r.find("pool") : r.end();
        const auto length = r.is_object() ? r.find("pool_length_m") : r.end();
        if (code != r.end() && code->is_string()) {
          codes.push_back(code->get<std::string>());
        } else if (length != r.end() && length->is_number()) {
          // The pool of that length (ParsePool's own lengths).
          std::string name;
          for (const char* pool_name : {"50m", "25m", "25yd"}) {
            if (std::abs(ParsePool(pool_name)->length_m - length->get<double>()) < 1e-9) {
              name = pool_name;
            }
          }
          codes.push_back(name);
        } else {
          codes.push_back("");
        }
      }
    }
    return ParsePool(CommonText(codes)).value_or(*ParsePool("50m"));
  }();
  const std::string unit = pool.unit;
  const AerobicParameters p{fit.model.a, fit.model.b, fit.model.E0, fit.sigma};
  const bool paper = !fit.aerobic;
  const std::string model_name = fit.turn_gain ? "aerobic-turns"
                                 : fit.aerobic ? "aerobic"
                                               : "wang2006";
  const RaceGeometry geometry =
      fit.turn_gain ? TurnsGeometry(pool.length_m, *fit.turn_gain, fit.start) : RaceGeometry{};
  const auto time_for = [&](double distance_m) { return RaceMinimumTime(p, geometry, distance_m); };
  // The paper's model is for 200 m or less, the aerobic one for 1500 m.
  const double longest_m = paper ? kPaperLongestRace : kLongestValidatedRace;

  // The records of the document, as the fit evaluated them.
  struct Row {
    double distance_m, time, model;
    std::string pool, athlete;
    double pool_length_m;     // NaN when the fit did not swim it in a pool
    double course;            // the distance as the record file gave it
    std::string course_unit;  // "m", or "yd" for a distance_yd file
  };
  std::vector<Row> records;
  std::set<std::string> athletes;
  if (doc.contains("records") && doc["records"].is_array()) {
    for (const auto& r : doc["records"]) {
      if (!r.is_object() || !r.contains("distance_m") || !r.contains("time")) continue;
      if (!r["distance_m"].is_number() || !r["time"].is_number()) continue;
      Row row{r["distance_m"].get<double>(),
              r["time"].get<double>(),
              std::nan(""),
              "",
              "",
              std::nan(""),
              r["distance_m"].get<double>(),
              "m"};
      // Yards stay yards: the fit's JSON gives each record's own distance.
      if (r.contains("distance") && r["distance"].is_number() && r.contains("unit") &&
          r["unit"] == "yd") {
        row.course = r["distance"].get<double>();
        row.course_unit = "yd";
      }
      if (r.contains("predicted_time") && r["predicted_time"].is_number()) {
        row.model = r["predicted_time"].get<double>();
      }
      if (r.contains("pool_length_m") && r["pool_length_m"].is_number()) {
        row.pool_length_m = r["pool_length_m"].get<double>();
        row.pool = fmt::format("{:g} m", row.pool_length_m);
      }
      if (r.contains("athlete") && r["athlete"].is_string() &&
          !r["athlete"].get<std::string>().empty()) {
        row.athlete = r["athlete"].get<std::string>();
        athletes.insert(row.athlete);
      }
      records.push_back(row);
    }
  }
  std::string subject = athletes.size() == 1 ? *athletes.begin() : std::string();
  if (subject.empty() && doc.contains("records_file") && doc["records_file"].is_string()) {
    // The records file's name without its folders and extension.
    std::string stem = doc["records_file"].get<std::string>();
    const std::size_t slash = stem.find_last_of('/');
    if (slash != std::string::npos) stem = stem.substr(slash + 1);
    const std::size_t dot = stem.rfind('.');
    subject = dot == std::string::npos || dot == 0 ? stem : stem.substr(0, dot);
  }
  if (subject.empty()) subject = path;

  // The race shown: asked for, or the longest record that fits the pool.
  double distance = options.distance.value_or(0.0);
  if (!options.distance) {
    for (const Row& r : records) {
      const double d = r.distance_m / pool.unit_m;
      if (r.distance_m <= longest_m + 1e-9 && WholeLengths(d, pool).has_value())
        distance = std::max(distance, d);
    }
    if (distance == 0.0)
      distance = WholeLengths(100.0, pool).has_value() ? 100.0 : 2.0 * pool.length_in_unit();
  }
  const AerobicRacePlan plan = PlanAerobicRace(p, distance, pool, fit.turn_gain, fit.start);
  if (options.target) RequireSwimmableTarget(*options.target, distance, pool);
  const double target = options.target.value_or(plan.predicted_time);
  const SplitSheet sheet = OptimalSplitSheet(plan, target);

  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += fmt::format("<title>swimfit report: {}</title>\n<style>{}</style>\n</head>\n<body>\n",
                      XmlEscape(subject), kPageStyle);

  // 1. The model.
  html += fmt::format("<section id=\"model\">\n<h1>swimfit report: {}</h1>\n", XmlEscape(subject));
  html +=
      fmt::format("<p class=\"sub\">Fit file {}; model {}; predictions for a {:g} {} pool.</p>\n",
                  XmlEscape(path), XmlEscape(model_name), pool.length_in_unit(), XmlEscape(unit));
  // Each parameter on a line, what it means below it: readable at any width.
  html += "<h2>The swimmer in the model</h2>\n<table>\n";
  const auto param = [&](const std::string& name, const std::string& value,
                         const std::string& words) {
    html += fmt::format(
        "<tr class=\"value\"><td>{}</td><td>{}</td></tr>\n<tr><td class=\"words\" "
        "colspan=\"2\">{}</td></tr>\n",
        XmlEscape(name), XmlEscape(value), XmlEscape(words));
  };
  param("drag a", fmt::format("{:.3g} /m", p.a),
        std::string("How hard the water holds her back: the drag per kilogram is a times the "
                    "speed squared ") +
            (fit.a_fitted ? "(fitted to her records, with a prior from active-drag measurements)."
                          : "(fixed, from active-drag measurements)."));
  param("force b", fmt::format("{:.4f} N/kg", p.b),
        "Her maximal propulsive force per kilogram: how fast she can accelerate.");
  param("terminal speed Ve", fmt::format("{:.3f} m/s", std::sqrt(p.b / p.a)),
        "The speed at which full force only balances the drag: her top speed.");
  param("anaerobic store E0", fmt::format("{:.1f} J/kg", p.E0),
        "The energy she can spend beyond her aerobic supply, once per race.");
  if (!paper) {
    param("aerobic supply sigma", fmt::format("{:.3f} W/kg", p.sigma),
          "The power her aerobic system keeps delivering, however long the race.");
    param("steady speed", fmt::format("{:.3f} m/s", std::cbrt(p.sigma / p.a)),
          "The speed the aerobic supply alone sustains: what long races tend towards.");
  }
  if (fit.turn_gain) {
    param("turn gain",
          fit.turn_gain_fitted ? fmt::format("{:.2f} m a wall", *fit.turn_gain)
                               : fmt::format("{:g} m a wall", *fit.turn_gain),
          std::string("The distance each turn's push-off carries her for nothing") +
              (fit.turn_gain_fitted ? " (fitted to her records)." : " (held, not fitted)."));
  }
  if (fit.start) {
    param("start",
          fmt::format("15 m in {:.2f} s, then {:.2f} m/s", fit.start->time, fit.start->speed),
          "The dive and underwater phase to 15 m, as race analysis measures it.");
  }
  html += "</table>\n</section>\n";

  // 2. The records against the model.
  html += "<section id=\"records\">\n<h2>Her records against the model</h2>\n";
  const bool named = !athletes.empty();
  html += fmt::format(
      "<div class=\"scroll\"><table>\n<tr><th>distance</th>{}<th>pool</th>"
      "<th>record</th><th>model</th><th>difference</th></tr>\n",
      named ? "<th>swimmer</th>" : "");
  for (const Row& r : records) {
    const double diff = r.model - r.time;
    html += fmt::format(
        "<tr><td>{:g} {}</td>{}<td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", r.course,
        r.course_unit,
        named ? "<td class=\"words\">" + XmlEscape(r.athlete) + "</td>" : std::string(),
        r.pool.empty() ? "-" : XmlEscape(r.pool), FormatRaceTime(r.time),
        std::isfinite(r.model) ? FormatRaceTime(r.model) : "-",
        std::isfinite(diff) ? fmt::format("{:+.2f} s ({:+.1f} %)", diff, 100.0 * diff / r.time)
                            : std::string("-"));
  }
  html += "</table></div>\n";
  {
    SvgChart chart;
    chart.id = "speed-distance";
    chart.title = subject + ": mean speed of each race";
    // A yard file's races on a yard axis (the speeds stay in m/s).
    const bool yards =
        !records.empty() && std::all_of(records.begin(), records.end(),
                                        [](const Row& r) { return r.course_unit == "yd"; });
    const double axis_m = yards ? kMetresPerYard : 1.0;
    chart.x_label = yards ? "race distance (yd)" : "race distance (m)";
    chart.y_label = "mean speed (m/s)";
    chart.pace_metres = 100.0 * axis_m;
    chart.pace_unit = yards ? "yd" : "m";
    double max_m = 0.0;
    SvgSeries recs{"records", {}, {}, "#c0392b", false, true};
    for (const Row& r : records) {
      recs.x.push_back(yards ? r.course : r.distance_m);
      recs.y.push_back(r.distance_m / r.time);
      max_m = std::max(max_m, r.distance_m);
    }
    max_m = std::min(std::max(max_m, plan.distance_m), longest_m);
    // The model in the report's pool, and, with turns, in each other pool
    // the records were swum in (dashed, its pool in the legend), so that
    // each record sits by its own curve.
    std::vector<double> pools{pool.length_m};
    if (fit.turn_gain) {
      for (const Row& r : records) {
        if (std::isfinite(r.pool_length_m) &&
            std::find(pools.begin(), pools.end(), r.pool_length_m) == pools.end()) {
          pools.push_back(r.pool_length_m);
        }
      }
    }
    const double upper = std::ceil(1.05 * max_m / axis_m / 100.0) * 100.0;  // axis units
    chart.x_range = std::make_pair(0.0, upper);
    for (std::size_t k = 0; k < pools.size(); ++k) {
      const RaceGeometry g =
          fit.turn_gain ? TurnsGeometry(pools[k], *fit.turn_gain, fit.start) : RaceGeometry{};
      SvgSeries curve{
          fit.turn_gain ? fmt::format("model, {:g} m pool", pools[k]) : std::string("model"),
          {},
          {},
          k == 0 ? "#1f5fbf" : "#5f8fdf"};
      curve.dashed = k > 0;
      const int n = 80;
      for (int i = 0; i <= n; ++i) {
        const double x = 50.0 + (upper - 50.0) * i / n;  // axis units
        const double d = x * axis_m;
        curve.x.push_back(x);
        curve.y.push_back(d / RaceMinimumTime(p, g, d));
      }
      chart.series.push_back(curve);
    }
    chart.series.push_back(recs);
    html += RenderSvg(chart);
  }
  html +=
      "<p class=\"note\">The model's times of the records are the fit's, each in the record's "
      "own pool where the model turns; the curves are the model's best race of every "
      "distance.</p>\n</section>\n";

  // 3. Predictions.
  html += fmt::format("<section id=\"predictions\">\n<h2>Predicted times in a {:g} {} pool</h2>\n",
                      pool.length_in_unit(), XmlEscape(unit));
  html += fmt::format(
      "<div class=\"scroll\"><table>\n<tr><th>race</th><th>time</th><th>pace per "
      "100 {}</th></tr>\n",
      XmlEscape(unit));
  for (const double d : StandardRaceDistances(pool)) {
    if (d * pool.unit_m > longest_m + 1e-9) continue;
    const double t = time_for(d * pool.unit_m);
    html += fmt::format("<tr><td>{:g} {}</td><td>{}</td><td>{}</td></tr>\n", d, XmlEscape(unit),
                        FormatRaceTime(t), FormatRaceTime(100.0 * t / d));
  }
  html += "</table></div>\n";
  html += paper ? "<p class=\"note\">The paper's model has no aerobic supply: it is restricted to "
                  "races of 200 m or less.</p>\n"
                : "<p class=\"note\">Between the shortest and the longest record a prediction is "
                  "as good as the model follows the records (on the world records about 0.5 % "
                  "for the women and 1.2 % for the men with turns); beyond them, less.</p>\n";
  html += "</section>\n";

  // 4. One race and its split sheet.
  // Every length while the sheet still fits its A4 page with the figure (16
  // rows: a 400 m in a 25 m pool), then every 50, every 100 beyond 800.
  const double every = sheet.lengths.size() <= 16 ? sheet.pool.length_in_unit()
                       : sheet.distance > 800.0   ? 100.0
                                                  : 50.0;
  const std::vector<GoalSplit> rows = SplitsEvery(sheet.lengths, every);
  html +=
      fmt::format("<section id=\"race\">\n<h2>The {:g} {}: her optimal race, split by split</h2>\n",
                  sheet.distance, XmlEscape(unit));
  html += fmt::format(
      "<p>The model swims it in <strong>{}</strong> ({} per 100 {}). The sheet is the model's "
      "optimal race scaled to {}{}.</p>\n",
      FormatRaceTime(plan.predicted_time), FormatRaceTime(plan.pace_per_100), XmlEscape(unit),
      FormatRaceTime(target),
      options.target ? fmt::format(", the goal time ({:+.1f} % on the model's)",
                                   100.0 * (target - plan.predicted_time) / plan.predicted_time)
                     : std::string(", its own time"));
  {
    SvgChart chart;
    chart.id = "race-speed";
    chart.title = fmt::format("{}: {:g} {}, speed of each length", subject, sheet.distance, unit);
    chart.x_label = fmt::format("distance ({})", unit);
    chart.y_label = "mean speed over the length (m/s)";
    chart.pace_metres = 100.0 * pool.unit_m;
    chart.pace_unit = pool.unit;
    SvgSeries laps{"at the goal time", {}, {}, "#1f5fbf"};
    laps.steps = true;
    double from = 0.0;
    for (const GoalSplit& s : sheet.lengths) {
      laps.x.push_back(from);
      laps.y.push_back((s.distance - from) * pool.unit_m / s.lap);
      from = s.distance;
    }
    if (!laps.x.empty()) {  // the last length's level to the finish
      laps.x.push_back(from);
      laps.y.push_back(laps.y.back());
    }
    // From 10 % below the slowest length to 5 % above the fastest: rounding
    // of the sheet's hundredths must not look like pacing.
    const auto [slowest, fastest] = std::minmax_element(laps.y.begin(), laps.y.end());
    if (slowest != laps.y.end()) {
      chart.y_range = std::make_pair(std::floor(0.9 * *slowest * 10.0) / 10.0,
                                     std::ceil(1.05 * *fastest * 10.0) / 10.0);
    }
    chart.series = {laps};
    html += RenderSvg(chart);
  }
  html += fmt::format(
      "<div class=\"scroll\"><table>\n<tr><th>distance</th><th>cumulative</th>"
      "<th>split</th><th>pace per 100 {}</th></tr>\n",
      XmlEscape(unit));
  for (const GoalSplit& s : rows) {
    html += fmt::format("<tr><td>{:g} {}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", s.distance,
                        XmlEscape(unit), FormatRaceTime(s.time), FormatRaceTime(s.lap),
                        FormatRaceTime(s.pace_per_100));
  }
  html += "</table></div>\n";
  // In a short-course pool, the 50s as well, while the page has room.
  if (every < 50.0 && sheet.fifties.size() > 1 && sheet.lengths.size() <= 8) {
    html += fmt::format(
        "<div class=\"scroll\"><table>\n<tr><th>every 50 {0}</th><th>cumulative</th>"
        "<th>split</th><th>pace per 100 {0}</th></tr>\n",
        XmlEscape(unit));
    for (const GoalSplit& s : sheet.fifties) {
      html += fmt::format("<tr><td>{:g} {}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                          s.distance, XmlEscape(unit), FormatRaceTime(s.time),
                          FormatRaceTime(s.lap), FormatRaceTime(s.pace_per_100));
    }
    html += "</table></div>\n";
  }
  html += fit.turn_gain && fit.start
              ? "<p class=\"note\">With the dive and the turns of the fit.</p>\n"
              : "<p class=\"note\">The model starts from rest with no dive, so its first split is "
                "slower than a real race's.</p>\n";
  html += "</section>\n";

  // 5. Her real races, lap by lap, against the model's optimal ones scaled
  // to her times: the shape of her pacing, whatever its level.
  if (options.races) {
    const std::vector<AerobicSplitComparison> comparisons =
        CompareFitSplits(fit, *options.races, options.races_path, std::nullopt, pool);
    for (std::size_t k = 0; k < comparisons.size(); ++k) {
      const AerobicSplitComparison& c = comparisons[k];
      const Record& r = c.record;
      const std::string race_unit = c.pool.unit;
      const double race_distance = r.distance_m / c.pool.unit_m;
      const std::string when = (r.competition.empty() ? std::string() : ", " + r.competition) +
                               (r.date.empty() ? std::string() : ", " + r.date);
      html += fmt::format(
          "<section id=\"real-race-{}\">\n<h2>{}{:g} {} in a {} pool{}: the real race against "
          "the optimal one</h2>\n",
          k + 1, r.athlete.empty() ? std::string() : XmlEscape(r.athlete) + ", ", race_distance,
          XmlEscape(race_unit), XmlEscape(c.pool.name), XmlEscape(when));
      // The lap the model's shape misses most.
      double previous_scaled = 0.0, worst_error = 0.0, worst_at = 0.0;
      std::vector<double> scaled_laps;
      for (const SplitComparisonRow& row : c.rows) {
        const double lap = row.scaled_model_time - previous_scaled;
        previous_scaled = row.scaled_model_time;
        scaled_laps.push_back(lap);
        if (std::abs(row.real_interval - lap) > std::abs(worst_error)) {
          worst_error = row.real_interval - lap;
          worst_at = row.distance_in_unit;
        }
      }
      html += fmt::format(
          "<p>She swam it in <strong>{}</strong>; the model's optimal race takes {} ({:+.2f} "
          "s). Scaled to her time, the model's laps differ from hers by {:.2f} s on average "
          "(RMS); most at the lap to {:g} {}, where she was {:.2f} s {}.</p>\n",
          FormatRaceTime(r.time_s), FormatRaceTime(c.model_time), c.final_error,
          c.rms_shape_interval_error, worst_at, XmlEscape(race_unit), std::abs(worst_error),
          worst_error < 0.0 ? "faster" : "slower");
      {
        SvgChart chart;
        chart.id = fmt::format("real-race-chart-{}", k + 1);
        chart.title =
            fmt::format("{}: {:g} {}, time of each split", r.athlete.empty() ? subject : r.athlete,
                        race_distance, race_unit);
        chart.x_label = fmt::format("distance ({})", race_unit);
        chart.y_label = "split time (s)";
        SvgSeries hers{"her race", {}, {}, "#202020"};
        hers.markers = true;
        SvgSeries model{"the optimal race, scaled to her time", {}, {}, "#1f5fbf"};
        model.markers = true;
        model.dashed = true;
        for (std::size_t i = 0; i < c.rows.size(); ++i) {
          hers.x.push_back(c.rows[i].distance_in_unit);
          hers.y.push_back(c.rows[i].real_interval);
          model.x.push_back(c.rows[i].distance_in_unit);
          model.y.push_back(scaled_laps[i]);
        }
        chart.series = {hers, model};
        html += RenderSvg(chart);
      }
      html +=
          "<div class=\"scroll\"><table>\n<tr><th>distance</th><th>her time</th><th>her "
          "split</th><th>optimal split</th><th>difference</th></tr>\n";
      double previous_real = 0.0;
      for (std::size_t i = 0; i < c.rows.size(); ++i) {
        const SplitComparisonRow& row = c.rows[i];
        html += fmt::format(
            "<tr><td>{:g} {}</td><td>{}</td><td>{}</td><td>{:.2f}</td><td>{:+.2f}</td></tr>\n",
            row.distance_in_unit, XmlEscape(race_unit), FormatRaceTime(row.real_time),
            FormatRaceTime(LapToHundredth(row.real_time, previous_real)), scaled_laps[i],
            row.real_interval - scaled_laps[i]);
        previous_real = row.real_time;
      }
      html += "</table></div>\n";
      html += fmt::format(
          "<p class=\"note\">{} A negative difference is a split she swam faster "
          "than the optimal race's shape.</p>\n</section>\n",
          XmlEscape(c.model_note));
    }
  }

  // 6. Warnings and what the model leaves out.
  html += "<section id=\"limits\">\n<h2>Warnings</h2>\n";
  bool any = false;
  if (doc.contains("warnings") && doc["warnings"].is_array()) {
    for (const auto& w : doc["warnings"]) {
      if (!w.is_object()) continue;
      const std::string code =
          w.contains("code") && w["code"].is_string() ? w["code"].get<std::string>() : "";
      const std::string message =
          w.contains("message") && w["message"].is_string() ? w["message"].get<std::string>() : "";
      html += fmt::format("<p class=\"warning\"><strong>{}</strong>: {}</p>\n", XmlEscape(code),
                          XmlEscape(message));
      any = true;
    }
  }
  // How far the model is from her records: no warning says the fit is bad,
  // but a reader must not take the model's times for hers.
  const Row* worst = nullptr;
  for (const Row& r : records) {
    if (!std::isfinite(r.model)) continue;
    if (!worst ||
        std::abs(r.model - r.time) / r.time > std::abs(worst->model - worst->time) / worst->time) {
      worst = &r;
    }
  }
  const double misfit = worst ? 100.0 * (worst->model - worst->time) / worst->time : 0.0;
  if (std::abs(misfit) >= kMisfitNotePercent) {
    html += fmt::format(
        "<p class=\"warning\"><strong>misfit</strong>: the model misses her records by up to "
        "{:+.1f} % ({} {}: {} against {}). Its times on this page are the model's best races, "
        "not hers: read them as the model's shape of her pacing, not as predictions to the "
        "hundredth.</p>\n",
        misfit, FormatNumber(worst->course), XmlEscape(worst->course_unit),
        FormatRaceTime(worst->model), FormatRaceTime(worst->time));
    any = true;
  }
  if (!any) html += "<p>None: the fit raised no warning.</p>\n";
  html += "<h2>What the model leaves out</h2>\n<ul>\n";
  if (paper) {
    html +=
        "<li>Aerobic supply: the paper's model spends a fixed anaerobic store only, so it is "
        "for races of 200 m or less. Fitted to records it is too fast at 100 m and too slow "
        "at 200 m.</li>\n";
  }
  html += fit.start ? "<li>The dive as physics: the start is the measured section to 15 m as a "
                      "whole.</li>\n"
                    : "<li>The dive: the model starts from rest in the water.</li>\n";
  html += fit.turn_gain ? fmt::format("<li>Turns beyond a gain of {:.2f} m at each wall.</li>\n",
                                      *fit.turn_gain)
                        : std::string("<li>Turns: the model swims one straight length.</li>\n");
  if (!paper) {
    html +=
        "<li>An end spurt: with a constant aerobic supply the optimal race does not finish "
        "faster than it swam the laps before; real 400 m to 1500 m races often do.</li>\n";
  }
  html +=
      "<li>Fatigue of the maximal force: only the energy store runs down.</li>\n"
      "<li>Strokes other than freestyle: the drag a is a freestyle value.</li>\n</ul>\n";
  html += fmt::format("<footer>swimfit {} &middot; {}</footer>\n</section>\n</body>\n</html>\n",
                      SWIMFIT_VERSION, XmlEscape(path));
  return html;
} catch (const SlowerThanAnySwimmer& e) {
  throw Error(ErrorKind::kInfeasible, path, 0,
              std::string("its model's races cannot be drawn: ") + e.what());
}

}  // namespace swimfit
