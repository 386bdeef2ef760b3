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
};

// `text` safe inside XML or HTML text and attribute values: & < > " ' as
// entities, control characters as spaces, invalid UTF-8 as U+FFFD.
std::string XmlEscape(std::string_view text);

// Round-number ticks covering [lo, hi]: about `count` of them at a step of
// 1, 2 or 5 times a power of ten. lo < hi, both finite.
std::vector<double> NiceTicks(double lo, double hi, int count);

// The chart as one <svg> element (viewBox, no fixed size, so that it fills
// its container). Non-finite points are skipped. A chart with no finite
// point draws its frame and says "no data".
std::string RenderSvg(const SvgChart& chart);

}  // namespace swimfit

#endif  // SWIMFIT_PLOTTING_SVG_HPP_
