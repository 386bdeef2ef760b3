#include "swimfit/plotting/svg.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "swimfit/core/text.hpp"

namespace swimfit {
namespace {

// The plot area inside the chart's box (user units).
struct PlotFrame {
  double left, right, top, bottom;
  double x0, x1, y0, y1;  // data ranges
  double X(double x) const { return left + (x - x0) / (x1 - x0) * (right - left); }
  double Y(double y) const { return bottom - (y - y0) / (y1 - y0) * (bottom - top); }
};

// The data's range over finite values, or nullopt.
std::optional<std::pair<double, double>> DataExtent(const std::vector<SvgSeries>& series, bool x) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const SvgSeries& s : series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      const double v = x ? s.x[i] : s.y[i];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!(lo <= hi)) return std::nullopt;
  return std::make_pair(lo, hi);
}

// A range widened to the ticks around it (a point range to a unit around it).
std::pair<double, double> RoundedRange(std::pair<double, double> r) {
  if (!(r.second > r.first)) {
    const double pad = r.first == 0.0 ? 1.0 : 0.05 * std::abs(r.first);
    r = {r.first - pad, r.second + pad};
  }
  const std::vector<double> ticks = NiceTicks(r.first, r.second, 6);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
  return {std::floor(r.first / step + 1e-9) * step, std::ceil(r.second / step - 1e-9) * step};
}

std::string TickLabel(double v, double step, SvgTickFormat format) {
  if (format == SvgTickFormat::kRaceTime) {
    if (v < 0.0) return fmt::format("{:g}", v);
    const double rounded = std::round(v * 10.0) / 10.0;
    const long minutes = static_cast<long>(rounded / 60.0);
    const double seconds = rounded - 60.0 * static_cast<double>(minutes);
    const bool tenths = step < 1.0;
    return minutes > 0 ? fmt::format(tenths ? "{}:{:04.1f}" : "{}:{:02.0f}", minutes, seconds)
                       : fmt::format(tenths ? "{:.1f}" : "{:.0f}", seconds);
  }
  // As many decimals as the step needs.
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return fmt::format("{:.{}f}", std::abs(v) < 1e-12 * step ? 0.0 : v, decimals);
}

}  // namespace

std::string XmlEscape(std::string_view text) {
  const std::string line = ToPrintableLine(text);
  std::string out;
  out.reserve(line.size());
  for (const char c : line) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::vector<double> NiceTicks(double lo, double hi, int count) {
  const double span = hi - lo;
  if (!(span > 0.0) || !std::isfinite(span) || count < 1) return {lo};
  // The step is m·10^e with m of 1, 2, 5 or 10: the one that gives the
  // number of intervals closest to `count`.
  const int e = static_cast<int>(std::floor(std::log10(span / count)));
  const double scale = std::pow(10.0, std::abs(e));
  const auto value = [&](double units) { return e < 0 ? units / scale : units * scale; };
  double m = 1.0;
  for (const double candidate : {2.0, 5.0, 10.0}) {
    if (std::abs(span / value(candidate) - count) < std::abs(span / value(m) - count)) {
      m = candidate;
    }
  }
  const double step = value(m);
  // Tick k is k·m·10^e, computed from integers so that 1.7 is 1.7.
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); value(k * m) <= hi + 1e-9 * step; k += 1.0) {
    ticks.push_back(value(k * m));
    if (ticks.size() > 1000) break;  // at most about 2·count
  }
  return ticks;
}

std::vector<PaceTick> PaceTicks(double v_lo, double v_hi, double metres_per_100) {
  std::vector<PaceTick> out;
  if (!(v_hi > 0.0) || !std::isfinite(v_hi) || !(metres_per_100 > 0.0)) return out;
  const double bottom = std::max(v_lo, v_hi / 2.0);
  const double fastest = metres_per_100 / v_hi, slowest = metres_per_100 / bottom;
  double step = 1.0;
  for (const double s : {1.0, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0, 60.0, 120.0, 300.0, 600.0}) {
    step = s;
    if (std::floor(slowest / s) - std::ceil(fastest / s) + 1.0 <= 6.0) break;
  }
  double previous = std::numeric_limits<double>::infinity();
  for (double k = std::ceil(fastest / step); k * step <= slowest; k += 1.0) {
    const double pace = k * step, speed = metres_per_100 / pace;
    if (previous - speed < 0.1 * (v_hi - v_lo)) continue;
    previous = speed;
    const auto whole = static_cast<long>(std::lround(pace));
    out.push_back(
        {pace, speed,
         whole < 60 ? fmt::format("{}", whole) : fmt::format("{}:{:02d}", whole / 60, whole % 60)});
  }
  return out;
}

std::string RenderSvg(const SvgChart& chart) {
  const double w = chart.width, h = chart.height;
  // The id as [a-z0-9-] only: it goes into an attribute and a url().
  std::string id;
  for (const char c : chart.id) {
    id += (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' ? c : '-';
  }
  if (id.empty()) id = "chart";
  const bool legend = std::any_of(chart.series.begin(), chart.series.end(),
                                  [](const SvgSeries& s) { return !s.label.empty(); });
  PlotFrame f{64.0,
              w - (chart.pace_metres ? 58.0 : 18.0),
              chart.title.empty() ? 16.0 : 40.0,
              h - (legend ? 70.0 : 48.0),
              0,
              1,
              0,
              1};
  const auto xr = chart.x_range ? chart.x_range : DataExtent(chart.series, true);
  const auto yr = chart.y_range ? chart.y_range : DataExtent(chart.series, false);
  std::string out = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {} {}\" role=\"img\" "
      "class=\"chart\" id=\"{}\" font-family=\"sans-serif\" font-size=\"15\">\n",
      chart.width, chart.height, id);
  out += fmt::format("<title>{}</title>\n", XmlEscape(chart.title));
  if (!chart.title.empty()) {
    out += fmt::format(
        "<text x=\"{:g}\" y=\"22\" text-anchor=\"middle\" font-size=\"16\" "
        "font-weight=\"bold\">{}</text>\n",
        w / 2.0, XmlEscape(chart.title));
  }
  out += fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" "
      "stroke=\"#444\"/>\n",
      f.left, f.top, f.right - f.left, f.bottom - f.top);
  if (!xr || !yr) {
    out +=
        fmt::format("<text x=\"{:g}\" y=\"{:g}\" text-anchor=\"middle\">no data</text>\n</svg>\n",
                    w / 2.0, (f.top + f.bottom) / 2.0);
    return out;
  }
  const auto [x0, x1] = chart.x_range ? *chart.x_range : RoundedRange(*xr);
  const auto [y0, y1] = chart.y_range ? *chart.y_range : RoundedRange(*yr);
  f.x0 = x0;
  f.x1 = x1 > x0 ? x1 : x0 + 1.0;
  f.y0 = y0;
  f.y1 = y1 > y0 ? y1 : y0 + 1.0;

  // Grid and ticks.
  const std::vector<double> xt = NiceTicks(f.x0, f.x1, 8);
  const std::vector<double> yt = NiceTicks(f.y0, f.y1, 6);
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (const double t : xt) {
    out += fmt::format(
        "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/>"
        "<text x=\"{0:.1f}\" y=\"{3:.1f}\" text-anchor=\"middle\">{4}</text>\n",
        f.X(t), f.top, f.bottom, f.bottom + 17.0, TickLabel(t, xstep, SvgTickFormat::kNumber));
  }
  for (const double t : yt) {
    out += fmt::format(
        "<line x1=\"{1:.1f}\" y1=\"{0:.1f}\" x2=\"{2:.1f}\" y2=\"{0:.1f}\" stroke=\"#ddd\"/>"
        "<text x=\"{3:.1f}\" y=\"{4:.1f}\" text-anchor=\"end\">{5}</text>\n",
        f.Y(t), f.left, f.right, f.left - 6.0, f.Y(t) + 4.0, TickLabel(t, ystep, chart.y_ticks));
  }
  if (chart.pace_metres) {
    for (const PaceTick& t : PaceTicks(f.y0, f.y1, *chart.pace_metres)) {
      out += fmt::format(
          "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"#444\"/>"
          "<text x=\"{3:.1f}\" y=\"{4:.1f}\" text-anchor=\"start\" class=\"pace\">{5}</text>\n",
          f.Y(t.speed), f.right, f.right + 5.0, f.right + 7.0, f.Y(t.speed) + 4.0, t.label);
    }
    out += fmt::format(
        "<text transform=\"translate({:.1f} {:.1f}) rotate(90)\" text-anchor=\"middle\">pace per "
        "100 {}</text>\n",
        w - 10.0, (f.top + f.bottom) / 2.0, XmlEscape(chart.pace_unit));
  }
  out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n",
                     (f.left + f.right) / 2.0, f.bottom + 36.0, XmlEscape(chart.x_label));
  out += fmt::format(
      "<text transform=\"translate(16 {:.1f}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
      (f.top + f.bottom) / 2.0, XmlEscape(chart.y_label));

  // The series, clipped to the plot area.
  out += fmt::format(
      "<clipPath id=\"{0}-area\"><rect x=\"{1:.1f}\" y=\"{2:.1f}\" width=\"{3:.1f}\" "
      "height=\"{4:.1f}\"/></clipPath>\n<g clip-path=\"url(#{0}-area)\">\n",
      id, f.left, f.top, f.right - f.left, f.bottom - f.top);
  for (const SvgSeries& s : chart.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    const std::string color = XmlEscape(s.color);
    if (s.line) {
      std::string points;
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        points += fmt::format("{:.2f},{:.2f} ", f.X(s.x[i]), f.Y(s.y[i]));
        if (s.steps && i + 1 < n && std::isfinite(s.x[i + 1])) {
          points += fmt::format("{:.2f},{:.2f} ", f.X(s.x[i + 1]), f.Y(s.y[i]));
        }
      }
      if (!points.empty()) {
        points.pop_back();
        out += fmt::format(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2.2\"{}/>\n",
            points, color, s.dashed ? " stroke-dasharray=\"6 4\"" : "");
      }
    }
    if (s.markers) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        out += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"4.5\" fill=\"{}\"/>\n",
                           f.X(s.x[i]), f.Y(s.y[i]), color);
      }
    }
  }
  out += "</g>\n";
  if (legend) {
    double x = f.left;
    const double y = h - 14.0;
    for (const SvgSeries& s : chart.series) {
      if (s.label.empty()) continue;
      const std::string color = XmlEscape(s.color);
      out += s.line ? fmt::format(
                          "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" "
                          "stroke=\"{3}\" stroke-width=\"2.2\"{4}/>",
                          x, y - 4.0, x + 24.0, color, s.dashed ? " stroke-dasharray=\"6 4\"" : "")
                    : fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4.5\" fill=\"{}\"/>",
                                  x + 12.0, y - 4.0, color);
      out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n", x + 30.0, y,
                         XmlEscape(s.label));
      x += 40.0 + 8.5 * static_cast<double>(s.label.size());
    }
  }
  out += "</svg>\n";
  return out;
}

}  // namespace swimfit
