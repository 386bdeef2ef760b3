#include "swimfit/uncertainty/drag_sweep.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "swimfit/core/json.hpp"
#include "swimfit/core/parallel.hpp"
#include "swimfit/core/text.hpp"

namespace swimfit {

std::vector<double> DragGrid(double from, double to, double step) {
  if (!(from > 0.0) || !(to >= from) || !(step > 0.0) || !std::isfinite(from + to + step)) {
    throw std::invalid_argument(fmt::format(
        "drag grid {:g}:{:g}:{:g} must have 0 < from <= to and step > 0", from, to, step));
  }
  const double count = std::floor((to - from) / step + 1e-3) + 1.0;
  if (count > 1e5) throw std::invalid_argument("drag grid has more than 10^5 points");
  std::vector<double> out;
  // k*step from `from`, not repeated addition: no drift over many points.
  for (long k = 0; k < static_cast<long>(count); ++k)
    out.push_back(from + static_cast<double>(k) * step);
  return out;
}

std::vector<double> ParseDragGrid(const std::string& text) {
  double v[3];
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t colon = text.find(':', pos);
    if ((i < 2) != (colon != std::string::npos)) {
      throw std::invalid_argument("drag grid '" + text +
                                  "' is not FROM:TO:STEP (e.g. 0.25:0.50:0.01)");
    }
    const std::string part =
        text.substr(pos, colon == std::string::npos ? std::string::npos : colon - pos);
    std::size_t used = 0;
    try {
      v[i] = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (part.empty() || used != part.size()) {
      throw std::invalid_argument("drag grid '" + text + "': '" + part + "' is not a number");
    }
    pos = colon + 1;
  }
  return DragGrid(v[0], v[1], v[2]);
}

std::vector<DragSweepPoint> SweepDrag(const FitSpec& spec, const RecordSet& records,
                                      const std::vector<double>& drags, const SolverOptions& solver,
                                      int threads) {
  std::vector<DragSweepPoint> points(drags.size());
  ParallelFor(drags.size(), threads, [&](std::size_t i) {
    DragSweepPoint& p = points[i];
    p.a = drags[i];
    try {
      FitSpec s = spec;
      s.a = drags[i];
      p.fit = CalibrateLean(s, records, solver);
      p.ok = true;
    } catch (const std::exception& e) {
      p.reason = e.what();
    }
  });
  return points;
}

std::string FormatDragSweepReport(const std::vector<DragSweepPoint>& points) {
  std::string out = "\nSweep of the drag coefficient a (b and E0* refitted at each a)\n";
  out += fmt::format("  {:>8} {:>10} {:>9} {:>11} {:>23} {:>12} {:>9}  {}\n", "a (1/m)", "b (N/kg)",
                     "Ve (m/s)", "E0* (J/kg)", "E0 interval (J/kg)", "cost", "Tc (s)", "structure");
  for (const auto& p : points) {
    if (!p.ok) {
      out += fmt::format("  {:>8.4f}  failed: {}\n", p.a, p.reason);
      continue;
    }
    out += fmt::format(
        "  {:>8.4f} {:>10.6f} {:>9.5f} {:>11.4f} {:>23} {:>12.5e} {:>9.3f}  {{{}}}{}\n", p.a,
        p.fit.b, p.fit.Ve, p.fit.E0, fmt::format("({:.3f}, {:.3f})", p.fit.E0_lo, p.fit.E0_hi),
        p.fit.cost, p.fit.critical_time, p.fit.structure, p.fit.E0_on_bound ? " on a bound" : "");
  }
  return out;
}

std::string DragSweepCsv(const std::vector<DragSweepPoint>& points) {
  std::string out =
      "a_per_m,status,b_npkg,Ve_mps,E0_jpkg,E0_lo_jpkg,E0_hi_jpkg,E0_on_bound,cost,Tc_s,structure,"
      "reason\n";
  for (const auto& p : points) {
    if (!p.ok) {
      out += fmt::format("{:.4f},failed,,,,,,,,,,{}\n", p.a, CsvCell(ToPrintableLine(p.reason)));
      continue;
    }
    out += fmt::format("{:.4f},ok,{:.6f},{:.5f},{:.4f},{:.3f},{:.3f},{},{:.6e},{:.3f},\"{}\",\n",
                       p.a, p.fit.b, p.fit.Ve, p.fit.E0, p.fit.E0_lo, p.fit.E0_hi,
                       p.fit.E0_on_bound ? "true" : "false", p.fit.cost, p.fit.critical_time,
                       p.fit.structure);
  }
  return out;
}

std::string DragSweepJson(const std::vector<DragSweepPoint>& points) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& p : points) {
    nlohmann::json j = {{"a", p.a}, {"ok", p.ok}};
    if (!p.ok) {
      j["reason"] = p.reason;
    } else {
      j.update({{"b", p.fit.b},
                {"Ve", p.fit.Ve},
                {"r", p.fit.r},
                {"E0", p.fit.E0},
                {"E0_interval", {p.fit.E0_lo, p.fit.E0_hi}},
                {"E0_on_bound", p.fit.E0_on_bound},
                {"structure", p.fit.structure},
                {"cost", p.fit.cost},
                {"critical_time", p.fit.critical_time}});
    }
    arr.push_back(j);
  }
  return DumpJson(arr, -1);
}

}  // namespace swimfit
