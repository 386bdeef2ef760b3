// Charts as inline SVG, for the self-contained HTML report: lines and
// points on linear axes with round-number ticks, written by swimfit itself
// (no external program), every piece of text XML-escaped.
#ifndef SWIMFIT_PLOTTING_SVG_HPP_
#define SWIMFIT_PLOTTING_SVG_HPP_

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace swimfit {

struct SvgSeries {
  std::string label;  // in the legend
  std::vector<double> x, y;
  std::string color = "#1f5fbf";  // a CSS colour of swimfit's own
  bool line = true;               // join the points
  bool markers = false;           // a dot at each point
  bool dashed = false;
  // A step line: each y holds from its x to the next x (lap speeds).
  bool steps = false;
};

enum class SvgTickFormat { kNumber, kRaceTime };  // 1.5 | 1:05.3

struct SvgChart {
  std::string id = "chart";  // unique within the page: [a-z0-9-] (names its clip path)
  std::string title;         // may hold user text (an athlete's name): escaped
  std::string x_label, y_label;
  std::vector<SvgSeries> series;
  // User units: the SVG scales to its box, the 15-unit text with it (600
  // keeps it readable on a phone).
  int width = 600, height = 360;
  // The axes' ranges; by default the data's, widened to round ticks.
  std::optional<std::pair<double, double>> x_range, y_range;
  SvgTickFormat y_ticks = SvgTickFormat::kNumber;
  // A speed axis (y in m/s) gets the pace per 100 on its right: the metres in
  // 100 of the course's unit (100, or 91.44 for yards) and that unit's name.
  std::optional<double> pace_metres;
  std::string pace_unit = "m";
};

// `text` safe inside XML or HTML text and attribute values: & < > " ' as
// entities, control characters as spaces, invalid UTF-8 as U+FFFD.
std::string XmlEscape(std::string_view text);

// Round-number ticks covering [lo, hi]: about `count` of them at a step of
// 1, 2 or 5 times a power of ten. lo < hi, both finite.
std::vector<double> NiceTicks(double lo, double hi, int count);

// Round paces for a speed axis over [v_lo, v_hi] m/s (v_hi > 0): tics at
// whole paces per 100 (`metres_per_100` metres: 100, or 91.44 in yards) from
// the fastest speed down to max(v_lo, v_hi / 2) (pace is 1/V: slower paces
// crowd the bottom), none closer than 10 % of the axis to the one above it.
// Labels as swimmers read paces: "55", "1:05".
struct PaceTick {
  double pace = 0.0;   // s per 100
  double speed = 0.0;  // m/s
  std::string label;
};
std::vector<PaceTick> PaceTicks(double v_lo, double v_hi, double metres_per_100);

// The chart as one <svg> element (viewBox, no fixed size, so that it fills
// its container). Non-finite points are skipped. A chart with no finite
// point draws its frame and says "no data".
std::string RenderSvg(const SvgChart& chart);

}  // namespace swimfit

#endif  // SWIMFIT_PLOTTING_SVG_HPP_
