#include "swimfit/report/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "swimfit/core/json.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/planning/compare_splits.hpp"
#include "swimfit/planning/plan_format.hpp"
#include "swimfit_version.hpp"

namespace swimfit {
namespace {

using Quantities = std::map<std::string, double>;

Quantities ToMap(const std::vector<std::pair<std::string, double>>& q) {
  return Quantities(q.begin(), q.end());
}

double CorrectDigits(double actual, double expected) {
  const double err = std::abs(actual - expected);
  if (err == 0.0) return 15.0;
  const double scale = expected != 0.0 ? std::abs(expected) : 1.0;
  return std::clamp(-std::log10(err / scale), 0.0, 15.0);
}

bool MatchesPrinted(double computed, double printed, int decimals) {
  // Printed to `decimals` places: the true value lies within half a unit of
  // the last place (a little slack for the binary representation).
  return std::abs(computed - printed) <= 0.5 * std::pow(10.0, -decimals) * (1.0 + 1e-9);
}

double Round(double x, int decimals) {
  const double f = std::pow(10.0, decimals);
  return std::round(x * f) / f;
}

std::string FormatE0(const FittedValue& v) {
  std::string s = fmt::format("{:.4f}", v.value);
  if (v.on_lower_bound) s += " (on the lower bound)";
  if (v.on_upper_bound) s += " (on the upper bound)";
  return s;
}

// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom.
double StudentT975(int dof) {
  const boost::math::students_t t(static_cast<double>(dof));
  return boost::math::quantile(boost::math::complement(t, 0.025));
}

double HalfWidth95(const FittedValue& v) {
  return v.standard_error ? StudentT975(v.degrees_of_freedom) * *v.standard_error : 0.0;
}

// A fitted value's residual-scatter spread in words: what it measures, and
// its 95 % t-interval (or the note saying why there is none).
std::string SpreadText(const FittedValue& v, const char* unit, double feasible_width) {
  if (!v.standard_error) return v.uncertainty_note;
  const int dof = v.degrees_of_freedom;
  const double half = HalfWidth95(v);
  std::string s = fmt::format(
      "standard error {} {} from the residual scatter (the records' misfit, not timing noise); "
      "95 % interval ±{} {} (Student's t = {:.2f}, {} degree{} of freedom)",
      FormatSpread(*v.standard_error), unit, FormatSpread(half), unit, StudentT975(dof), dof,
      dof == 1 ? "" : "s");
  if (feasible_width > 0.0 && 2.0 * half > feasible_width) {
    s += ", wider than the whole feasible interval";
  }
  return s;
}

void AppendImplied(std::string& out, const FitResult& r) {
  if (r.implied.empty()) return;
  out += fmt::format(
      "\nWhat each stage-2 record says alone (the E0 at which {} swims it in its "
      "time, a and b as fitted)\n",
      r.winner().structure.ToPaperString());
  double lowest = std::numeric_limits<double>::infinity(), highest = -lowest, moved = 0.0;
  for (const ImpliedEnergy& e : r.implied) {
    const RecordResult* rr = nullptr;
    for (const auto& x : r.record_results) {
      if (x.record.distance_m == e.record.distance_m) rr = &x;
    }
    const std::string misfit = rr ? fmt::format("; at E0* the model swims it {:.3f} % {}",
                                                100.0 * std::abs(rr->relative_error),
                                                rr->relative_error >= 0.0 ? "too far" : "short")
                                  : "";
    const std::string head =
        fmt::format("  {} in {}: ", DistanceLabel(e.record), FormatRaceTime(e.record.time_s));
    if (!e.E0) {
      out += head + (e.outside < 0
                         ? fmt::format("no E0 of its range ({:.2f}, {:.2f}) J/kg is low enough: "
                                       "the model swims it farther at every store",
                                       e.range.first, e.range.second)
                         : fmt::format("no E0 reaches it: even full thrust from rest falls short"));
      out += misfit + "\n";
      continue;
    }
    // The time's last printed digit: 0.01 s, so +-0.005 s.
    const double timing = 0.005 * std::abs(e.per_second);
    moved = std::max(moved, timing);
    lowest = std::min(lowest, *e.E0);
    highest = std::max(highest, *e.E0);
    std::string where;
    if (*e.E0 > r.E0_interval.second) where = ", above the feasible interval";
    out += head + fmt::format("E0 = {:.2f} J/kg{} (its time to 0.01 s moves it ±{} J/kg){}\n",
                              *e.E0, where, FormatSpread(timing), misfit);
  }
  if (r.implied.size() > 1 && std::isfinite(lowest) && highest > lowest) {
    out += fmt::format(
        "  Alone they imply E0 from {:.2f} to {:.2f} J/kg, and their timing moves each by at most "
        "±{} J/kg:\n  the spread is the model's misfit, which E0*'s standard error measures, not a "
        "measurement error.\n",
        lowest, highest, FormatSpread(moved));
  }
}

// The records at these distances (m), as their file names them: "100 m,
// 200 m" or "100 yd, 200 yd".
std::string Labels(const RecordSet& records, const std::vector<double>& distances) {
  std::string s;
  for (double d : distances) {
    const Record* r = records.Find(d);
    s += (s.empty() ? "" : ", ") + (r ? DistanceLabel(*r) : fmt::format("{:g} m", d));
  }
  return s;
}

void AppendPlan(std::string& out, const CandidateSolution& plan, const ModelParameters& model) {
  out += fmt::format("    structure {} (candidate {}), D* = {:.4f} m in {:.2f} s\n",
                     plan.effective.ToPaperString(), plan.structure.ToPaperString(), plan.distance,
                     plan.tf);
  for (const auto& arc : plan.arcs) {
    if (arc.t_end - arc.t_start < plan.collapse_tolerance) continue;
    const char* what = arc.kind == ArcKind::kFull     ? "full thrust"
                       : arc.kind == ArcKind::kCruise ? "cruise"
                                                      : "glide";
    out += fmt::format(
        "    {:<12} u = {:.4f}  t {:8.4f} -> {:8.4f} s  V {:.4f} -> {:.4f} m/s  "
        "D {:8.3f} -> {:8.3f} m  E {:8.3f} -> {:8.3f} J/kg\n",
        what, arc.u, arc.t_start, arc.t_end, arc.V_start, arc.V_end, arc.D_start, arc.D_end,
        arc.E_start, arc.E_end);
  }
  const double Vc = plan.CruiseSpeed();
  if (Vc > 0.0) {
    out += fmt::format(
        "    Pontryagin check: glide lasts {:.4f} s (1/(2 a Vc) = {:.4f} s); "
        "dD*/dE0 = 1/(3 a Vc^2) = {:.4f} m per J/kg\n",
        plan.arcs.back().t_end - plan.arcs.back().t_start, 1.0 / (2.0 * model.a * Vc),
        1.0 / (3.0 * model.a * Vc * Vc));
  }
}

// The course's unit of a fit's records: "m", or "yd" for a distance_yd file,
// and its length in metres.
struct Course {
  const char* unit = "m";
  double unit_m = 1.0;
};
Course CourseOf(const RecordSet& records) {
  if (records.records.empty()) return {};
  const Record& first = records.records.front();
  return {CourseUnit(first), first.yards ? kMetresPerYard : 1.0};
}

// Distances in the records' own unit: a yard file's report reads in yards.
void AppendRecords(std::string& out, const std::vector<RecordResult>& results) {
  const bool yards = !results.empty() && results.front().record.yards;
  const double unit_m = yards ? kMetresPerYard : 1.0;
  const char* unit = yards ? "yd" : "m";
  out += fmt::format("    {:>8} {:>9} {:>5} {:>11} {:>9} {:>10} {:>10}\n",
                     fmt::format("d ({})", unit), "t (s)", "stage", fmt::format("D*(t) ({})", unit),
                     "err (%)", "T*(d) (s)", "structure");
  for (const auto& rr : results) {
    out += fmt::format("    {:>8g} {:>9.2f} {:>5} {:>11.4f} {:>9.3f} {:>10.3f} {:>10}\n",
                       CourseDistance(rr.record), rr.record.time_s,
                       rr.stage == 0 ? "-" : std::to_string(rr.stage),
                       rr.predicted_distance / unit_m, 100.0 * rr.relative_error, rr.predicted_time,
                       rr.plan ? rr.plan->effective.ToPaperString() : "");
  }
}

nlohmann::json CandidatePlanJson(const CandidateSolution& plan) {
  const std::vector<double> sw = plan.SwitchTimes();
  nlohmann::json arcs = nlohmann::json::array();
  for (const auto& arc : plan.arcs) {
    arcs.push_back({{"kind", arc.kind == ArcKind::kFull     ? "1"
                             : arc.kind == ArcKind::kCruise ? "uc"
                                                            : "0"},
                    {"t_start", arc.t_start},
                    {"t_end", arc.t_end},
                    {"u", arc.u},
                    {"V_start", arc.V_start},
                    {"V_end", arc.V_end},
                    {"D_start", arc.D_start},
                    {"D_end", arc.D_end},
                    {"E_start", arc.E_start},
                    {"E_end", arc.E_end}});
  }
  nlohmann::json j = {{"structure", plan.structure.ToString()},
                      {"effective_structure", plan.effective.ToString()},
                      {"switch_times", sw},
                      {"t1", sw.size() > 0 ? nlohmann::json(sw[0]) : nlohmann::json(nullptr)},
                      {"t2", sw.size() > 1 ? nlohmann::json(sw[1]) : nlohmann::json(nullptr)},
                      {"cruise_speed", plan.CruiseSpeed()},
                      {"cruise_force", plan.CruiseForce()},
                      {"distance", plan.distance},
                      {"energy_left", plan.energy_left},
                      {"method", plan.method},
                      {"arcs", arcs}};
  return j;
}

PlanOptions NoTrajectory() {
  PlanOptions options;
  options.resolution = 0.0;  // the comparison needs the splits, not the samples
  return options;
}

nlohmann::json StatusJson(const SolverStatus& s) {
  return {{"termination", s.termination},
          {"message", s.message},
          {"usable", s.usable},
          {"iterations", s.iterations},
          {"initial_cost", s.initial_cost},
          {"final_cost", s.final_cost}};
}

nlohmann::json FittedJson(const FittedValue& v) {
  return {{"value", v.value},
          {"standard_error", v.standard_error ? nlohmann::json(*v.standard_error) : nullptr},
          {"degrees_of_freedom", v.standard_error ? nlohmann::json(v.degrees_of_freedom) : nullptr},
          {"half_width_95", v.standard_error ? nlohmann::json(HalfWidth95(v)) : nullptr},
          {"uncertainty_note", v.uncertainty_note},
          {"on_lower_bound", v.on_lower_bound},
          {"on_upper_bound", v.on_upper_bound}};
}

nlohmann::json RecordsJson(const std::vector<RecordResult>& results) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& rr : results) {
    nlohmann::json j = {{"distance_m", rr.record.distance_m},
                        {"distance", CourseDistance(rr.record)},
                        {"unit", CourseUnit(rr.record)},
                        {"time", rr.record.time_s},
                        {"time_text", rr.record.time_text},
                        {"line", rr.record.line},
                        {"athlete", rr.record.athlete},
                        {"pool", rr.record.pool},
                        {"stage", rr.stage},
                        {"predicted_distance", rr.predicted_distance},
                        {"relative_error", rr.relative_error},
                        {"predicted_time", rr.predicted_time}};
    if (rr.plan && rr.stage != 1) j["plan"] = CandidatePlanJson(*rr.plan);
    out.push_back(j);
  }
  return out;
}

std::string MinimumText(const EnergyMinimum& m, const std::pair<double, double>& interval) {
  std::string where;
  if (m.on_bound) {
    where = std::abs(m.E0 - interval.first) < std::abs(m.E0 - interval.second)
                ? ", on the lower bound"
                : ", on the upper bound";
  }
  return fmt::format("E0 = {:.4f} J/kg (cost {:.5e}{})", m.E0, m.cost, where);
}

nlohmann::json SearchJson(const GlobalEnergySearch& s) {
  nlohmann::json minima = nlohmann::json::array();
  for (const auto& m : s.minima) {
    minima.push_back({{"E0", m.E0}, {"cost", m.cost}, {"on_bound", m.on_bound}});
  }
  return {{"evaluations", s.evaluations},
          {"gap", std::isfinite(s.gap) ? nlohmann::json(s.gap) : nlohmann::json(nullptr)},
          {"monotone", s.monotone},
          {"bracket", {s.bracket.first, s.bracket.second}},
          {"certified", s.certified()},
          {"local_minima", minima},
          {"moved_from_local", s.moved},
          {"local", {{"E0", s.local.E0}, {"cost", s.local.cost}}}};
}

}  // namespace

std::vector<std::string> Stage2Notes(const FitResult& r) {
  std::vector<std::string> notes;
  const CandidateFit& w = r.winner();
  if (w.search) {
    const GlobalEnergySearch& s = *w.search;
    if (s.minima.size() > 1) {
      std::string list;
      for (const auto& m : s.minima) {
        list += (list.empty() ? "" : "; ") + MinimumText(m, r.E0_interval);
      }
      notes.push_back(fmt::format(
          "the cost has {} local minima over the feasible interval: {}; the fit is the lowest",
          s.minima.size(), list));
    }
    if (s.moved) {
      notes.push_back(fmt::format(
          "Ceres from the interval's midpoint stopped at the local minimum {}; the global scan "
          "found the lower one",
          MinimumText(s.local, r.E0_interval)));
    }
    if (!s.certified()) {
      notes.push_back(
          std::isfinite(s.gap)
              ? fmt::format("the global scan ({} evaluations) could not exclude a cost up to "
                            "{:.3e} below the fit's outside ({:.4f}, {:.4f}) J/kg: the minimum "
                            "may not be global",
                            s.evaluations, s.gap, s.bracket.first, s.bracket.second)
              : fmt::format("the global scan ({} evaluations) cannot certify the minimum: a "
                            "residual {} between its samples",
                            s.evaluations,
                            s.monotone ? "was undefined" : "turned back (not monotone in E0)"));
    }
  }
  std::string restarted;
  for (const CandidateFit& c : r.candidates) {
    if (c.restarted_from_local) {
      restarted += fmt::format("{}{} (from {:.4f})", restarted.empty() ? "" : ", ",
                               c.structure.ToPaperString(), *c.restarted_from_local);
    }
  }
  if (!restarted.empty()) {
    notes.push_back(fmt::format(
        "the structures whose inner optimum is a search are fitted locally; these stopped from "
        "the midpoint at a higher local minimum and were started again from the global E0 of "
        "the best structure solved exactly: {}",
        restarted));
  }
  // The time residual of a record stops depending on E0 where the store
  // covers the whole record at full thrust (T* is then the full-thrust
  // time): on the upper bound that is why the cost keeps falling there.
  if (w.E0.on_upper_bound && r.spec.residual == ResidualKind::kTime) {
    for (double d : r.stage2_distances) {
      const double flat = r.model.b * d;  // full thrust spends b per metre
      if (flat >= r.E0_interval.second) continue;
      notes.push_back(fmt::format(
          "with E0 >= b x {:g} m = {:.4f} J/kg the {:g} m is swum at full thrust throughout, so "
          "its time stops depending on E0; above that only the longer records place E0, their "
          "cost falls all the way to the bound, and the data do not determine E0 (the relative "
          "residual does not have this flat part)",
          d, flat, d));
    }
  }
  return notes;
}

std::optional<std::string> GridDisagreement(const FitResult& r) {
  if (!r.grid) return std::nullopt;
  const double gap = std::abs(r.grid->E0 - r.model.E0);
  if (gap <= r.grid->step * (1.0 + 1e-9)) return std::nullopt;
  return fmt::format(
      "the grid's E0 = {:g} J/kg and the continuous fit's {:.4f} J/kg are {:.4f} J/kg apart, more "
      "than one step: the grid's cost {:.5e} against the fit's {:.5e}",
      r.grid->E0, r.model.E0, gap, r.grid->cost, r.winner().cost);
}

bool Comparisons::regression_passed() const {
  if (expected_structure_failure) return false;
  return std::all_of(regression.begin(), regression.end(),
                     [](const RegressionRow& r) { return r.pass; });
}

Comparisons CompareWithSpec(const FitResult& result) {
  Comparisons c;
  // With the solver options the fit was solved with (its plans' own).
  c.quantities = FitQuantities(result, result.plans_options);
  const Quantities q = ToMap(c.quantities);
  const FitSpec& spec = result.spec;
  for (const auto& e : spec.expected) {
    RegressionRow row;
    row.name = e.name;
    row.expected = e.value;
    row.tolerance = e.tolerance;
    row.line = e.line;
    const auto it = q.find(e.name);
    if (it == q.end()) {
      row.known = false;
      row.reason =
          fmt::format("{}:{}: '{}' is not a quantity this fit produces", spec.path, e.line, e.name);
    } else {
      row.actual = it->second;
      row.correct_digits = CorrectDigits(row.actual, row.expected);
      row.pass = std::abs(row.actual - row.expected) <= row.tolerance;
      if (!row.pass) {
        row.reason =
            fmt::format("{} moved: expected {:.10g} ± {:.3g}, got {:.10g} (off by {:.3g})", e.name,
                        e.value, e.tolerance, row.actual, row.actual - row.expected);
      }
    }
    c.regression.push_back(row);
  }
  const std::string structure = result.winner().structure.ToString();
  if (spec.expected_structure && *spec.expected_structure != structure) {
    c.expected_structure_failure =
        fmt::format("structure moved: expected {}, got {}", *spec.expected_structure, structure);
  }

  // Replays for the published values that miss: the paper may have computed
  // with a rounded intermediate.
  std::vector<std::pair<std::string, Quantities>> replays;
  auto published = [&](const std::string& name) -> const PublishedValue* {
    for (const auto& p : spec.published)
      if (p.name == name) return &p;
    return nullptr;
  };
  if (const PublishedValue* Ve = published("Ve")) {
    const double b = result.model.a * std::pow(Round(result.stage1.Ve, Ve->decimals), 2);
    replays.emplace_back(
        fmt::format("with b = a*Ve^2 = {:.4f} N/kg, Ve rounded to {:.{}f} m/s as printed", b,
                    Round(result.stage1.Ve, Ve->decimals), Ve->decimals),
        ToMap(DerivedQuantities(result, b)));
  }
  if (const PublishedValue* b = published("b")) {
    replays.emplace_back(fmt::format("with the printed b = {:.{}f} N/kg", b->value, b->decimals),
                         ToMap(DerivedQuantities(result, b->value)));
  }
  for (const auto& p : spec.published) {
    PublishedRow row;
    row.name = p.name;
    row.printed = p.value;
    row.decimals = p.decimals;
    row.note = p.note;
    const auto it = q.find(p.name);
    if (it == q.end()) {
      row.known = false;
    } else {
      row.computed = it->second;
      row.matches = MatchesPrinted(row.computed, p.value, p.decimals);
      if (!row.matches) {
        for (const auto& [label, values] : replays) {
          const auto r = values.find(p.name);
          if (r != values.end() && MatchesPrinted(r->second, p.value, p.decimals)) {
            row.replay += (row.replay.empty() ? "" : "; ") +
                          fmt::format("{:.{}f} {}", r->second, p.decimals + 2, label);
          }
        }
      }
    }
    c.published.push_back(row);
  }
  return c;
}

std::string RecordsCsv(const FitResult& r) {
  std::string out =
      "distance_m,time_s,stage,predicted_distance_m,distance_error_pct,predicted_time_s,"
      "time_error_pct,structure\n";
  for (const auto& rr : r.record_results) {
    out += fmt::format(
        "{:g},{:.2f},{},{:.4f},{},{:.3f},{},\"{}\"\n", rr.record.distance_m, rr.record.time_s,
        rr.stage, rr.predicted_distance, FormatFixed(100.0 * rr.relative_error, 3),
        rr.predicted_time,
        FormatFixed(100.0 * (rr.predicted_time - rr.record.time_s) / rr.record.time_s, 3),
        rr.plan ? rr.plan->effective.ToString() : "");
  }
  return out;
}

std::string CandidatesCsv(const FitResult& r) {
  std::string out = "candidate,E0_jpkg,E0_bound,cost,best";
  for (const double d : r.stage2_distances) out += fmt::format(",structure_at_{:g}m", d);
  out += "\n";
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    const CandidateFit& f = r.candidates[i];
    out += fmt::format("\"{}\",{:.4f},{},{:.6e},{}", f.structure.ToString(), f.E0.value,
                       f.E0.on_lower_bound   ? "lower"
                       : f.E0.on_upper_bound ? "upper"
                                             : "",
                       f.cost, i == r.best ? 1 : 0);
    for (const Structure& e : f.effective) out += fmt::format(",\"{}\"", e.ToString());
    out += "\n";
  }
  return out;
}

nlohmann::json WarningsJson(const std::vector<FitWarning>& warnings) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& w : warnings) {
    out.push_back(
        {{"code", w.code},
         {"record", w.record.empty() ? nlohmann::json(nullptr) : nlohmann::json(w.record)},
         {"line", w.line > 0 ? nlohmann::json(w.line) : nlohmann::json(nullptr)},
         {"message", w.message}});
  }
  return out;
}

std::string FormatReport(const FitResult& r, const Comparisons& c) {
  std::string out;
  const FitSpec& spec = r.spec;
  out += fmt::format("swimfit {} — calibration of the Wang & Wang (2006) sprint-swimming model\n",
                     SWIMFIT_VERSION);
  if (!spec.name.empty()) out += fmt::format("fit: {}", spec.name);
  if (!spec.description.empty()) out += fmt::format(" — {}", spec.description);
  if (!spec.name.empty() || !spec.description.empty()) out += "\n";
  out += fmt::format("records: {} ({} records)\n", r.records.path, r.records.records.size());

  out += fmt::format("drag a = {:g} /m{}\n\n", r.model.a,
                     spec.a_source.empty() ? "" : " (" + spec.a_source + ")");

  out += fmt::format("Stage 1: b from the {} record(s) under full thrust (eq. 30)\n",
                     Labels(r.records, r.stage1.distances));
  out += fmt::format("  b  = {:.6f} N/kg  [{}]\n", r.stage1.b.value,
                     SpreadText(r.stage1.b, "N/kg", 0.0));
  const Course course = CourseOf(r.records);
  out += fmt::format("  Ve = sqrt(b/a)   = {:.6f} m/s ({})\n", r.stage1.Ve,
                     FormatPacePer100(r.stage1.Ve, course.unit_m, course.unit));
  out += fmt::format("  r  = 2 sqrt(a b) = {:.6f} /s\n", r.stage1.r);
  out +=
      fmt::format("  solver: {} after {} iterations, cost {:.3e}\n\n", r.stage1.status.termination,
                  r.stage1.status.iterations, r.stage1.status.final_cost);

  out += fmt::format("Stage 2: E0 from the {} records, {} residuals\n",
                     Labels(r.records, r.stage2_distances), ToString(spec.residual));
  out += fmt::format("  feasible E0 interval: ({:.4f}, {:.4f}) J/kg\n", r.E0_interval.first,
                     r.E0_interval.second);
  out += fmt::format("  {:<18} {:>28} {:>12}  {}\n", "candidate", "E0* (J/kg)", "cost",
                     "is, at each record");
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    const CandidateFit& f = r.candidates[i];
    std::string eff;
    for (const auto& e : f.effective) eff += (eff.empty() ? "" : " ") + e.ToPaperString();
    out += fmt::format("  {:<18} {:>28} {:>12.5e}  {}{}\n", f.structure.ToPaperString(),
                       FormatE0(f.E0), f.cost, eff, i == r.best ? "   <- best" : "");
  }
  const CandidateFit& w = r.winner();
  out +=
      fmt::format("  winner: {}, E0* = {} J/kg [{}]\n", w.structure.ToPaperString(), FormatE0(w.E0),
                  SpreadText(w.E0, "J/kg", r.E0_interval.second - r.E0_interval.first));
  out +=
      fmt::format("  solver: {} after {} iterations\n", w.status.termination, w.status.iterations);
  if (r.plans_options.search_every_structure) {
    out +=
        "  the switch times of every candidate with a free arc but {1,uc,0} searched (grid + "
        "BFGS), not solved at their proven optimum\n";
  }
  for (const std::string& note : Stage2Notes(r)) out += "  " + note + "\n";
  if (r.grid) {
    out +=
        fmt::format("  the paper's grid method (step {:g} J/kg, {} points): {}, E0* = {:g} J/kg\n",
                    r.grid->step, r.grid->points, r.grid->structure.ToPaperString(), r.grid->E0);
    if (auto disagreement = GridDisagreement(r)) out += "  " + *disagreement + "\n";
  }
  out += fmt::format(
      "\nCritical time Tc = {:.4f} s (full thrust spends E0*), Dmax = E0*/b = {:.4f} m\n",
      r.critical_time, r.critical_distance);
  out += fmt::format("\nRecords at the fitted E0* = {:.4f} J/kg ({})\n", r.model.E0,
                     w.structure.ToPaperString());
  AppendRecords(out, r.record_results);
  AppendImplied(out, r);
  if (!r.warnings.empty()) {
    out += "\nWarnings:\n";
    for (const auto& warning : r.warnings) {
      out += fmt::format("  [{}] {}\n", warning.code, warning.message);
    }
  }
  // Records that carry real splits: the model's minimum-time splits beside
  // them, at the fitted parameters.
  for (const auto& rr : r.record_results) {
    if (rr.record.splits_s.empty()) continue;
    out += "\n" + FormatSplitComparison(CompareSplits(r.model, rr.record, r.records.path,
                                                      std::nullopt, NoTrajectory()),
                                        r.records.path);
  }
  if (r.reference_results) {
    const ModelParameters ref{r.model.a, r.model.b, *spec.reference_E0};
    out +=
        fmt::format("\nRecords at the reference E0 = {:g} J/kg (Tc = {:.4f} s, Dmax = {:.4f} m)\n",
                    *spec.reference_E0, CriticalTime(ref), CriticalDistance(ref));
    AppendRecords(out, *r.reference_results);
  }
  for (const auto& plan : r.plans) {
    out +=
        fmt::format("\nOptimal plan at tf = {:.2f} s (E0* = {:.4f} J/kg)\n", plan.tf, r.model.E0);
    AppendPlan(out, plan, r.model);
  }
  if (!c.published.empty() || spec.published_structure) {
    out += "\nComparison with the published values\n";
    out +=
        fmt::format("  {:<28} {:>10} {:>14}  {}\n", "quantity", "printed", "computed", "verdict");
    if (spec.published_structure) {
      const std::string got = w.structure.ToString();
      out += fmt::format("  {:<28} {:>10} {:>14}  {}\n", "structure", *spec.published_structure,
                         got, got == *spec.published_structure ? "matches" : "DIFFERS");
    }
    for (const auto& p : c.published) {
      if (!p.known) {
        out += fmt::format("  {:<28} {:>10.{}f} {:>14}  unknown quantity name\n", p.name, p.printed,
                           p.decimals, "-");
        continue;
      }
      out += fmt::format("  {:<28} {:>10.{}f} {:>14.{}f}  {}\n", p.name, p.printed, p.decimals,
                         p.computed, p.decimals + 2,
                         p.matches ? "matches at the printed precision" : "DIFFERS");
      if (!p.matches && !p.replay.empty()) out += fmt::format("      reproduced: {}\n", p.replay);
      if (!p.note.empty() && (!p.matches || p.name == "E0"))
        out += fmt::format("      why: {}\n", p.note);
    }
  }
  if (!c.regression.empty() || spec.expected_structure) {
    out += "\nRegression against the spec's expected values\n";
    for (const auto& row : c.regression) {
      out += fmt::format("  {:<28} {:>16.10g} {:>16.10g}  tol {:<8.1e} {:>5.1f} digits  {}\n",
                         row.name, row.expected, row.actual, row.tolerance, row.correct_digits,
                         row.pass ? "ok" : "FAIL: " + row.reason);
    }
    if (c.expected_structure_failure) out += "  " + *c.expected_structure_failure + "\n";
    out += c.regression_passed() ? "  all expected values within tolerance\n"
                                 : "  REGRESSION: some values moved\n";
  }
  return out;
}

std::string FormatJson(const FitResult& r, const Comparisons& c) {
  nlohmann::json j;
  j["swimfit_version"] = SWIMFIT_VERSION;
  j["spec"] = {
      {"path", r.spec.path}, {"name", r.spec.name}, {"residual", ToString(r.spec.residual)}};
  j["records_file"] = r.records.path;
  // The course's unit: distances given in yards are reported in yards too
  // (records[].distance), beside their conversion (distance_m).
  const Course course = CourseOf(r.records);
  j["unit"] = course.unit;
  j["ignored_columns"] = r.records.ignored_columns;
  j["model"] = {{"a", r.model.a},    {"b", r.model.b},
                {"Ve", r.stage1.Ve}, {"Ve_pace_per_100", 100.0 * course.unit_m / r.stage1.Ve},
                {"r", r.stage1.r},   {"E0", r.model.E0}};
  j["E0_interval"] = {r.E0_interval.first, r.E0_interval.second};
  j["structure"] = r.winner().structure.ToString();
  j["critical_time"] = r.critical_time;
  j["critical_distance"] = r.critical_distance;
  j["standard_errors"] = {
      {"b", r.stage1.b.standard_error ? nlohmann::json(*r.stage1.b.standard_error) : nullptr},
      {"E0",
       r.winner().E0.standard_error ? nlohmann::json(*r.winner().E0.standard_error) : nullptr}};
  j["fitted"] = {{"b", FittedJson(r.stage1.b)}, {"E0", FittedJson(r.winner().E0)}};
  j["solver"] = {{"stage1", StatusJson(r.stage1.status)},
                 {"stage2", StatusJson(r.winner().status)},
                 {"search_every_structure", r.plans_options.search_every_structure}};
  nlohmann::json candidates = nlohmann::json::array();
  for (const auto& f : r.candidates) {
    nlohmann::json eff = nlohmann::json::array();
    for (const auto& e : f.effective) eff.push_back(e.ToString());
    candidates.push_back({{"structure", f.structure.ToString()},
                          {"E0", FittedJson(f.E0)},
                          {"cost", f.cost},
                          {"effective_at_records", eff},
                          {"solver", StatusJson(f.status)}});
    if (f.search) candidates.back()["global_search"] = SearchJson(*f.search);
    if (f.shares_fit_of) candidates.back()["shares_fit_of"] = f.shares_fit_of->ToString();
  }
  j["candidates"] = candidates;
  j["stage2_notes"] = Stage2Notes(r);
  if (r.grid) {
    const auto disagreement = GridDisagreement(r);
    j["grid"] = {{"step", r.grid->step},
                 {"points", r.grid->points},
                 {"structure", r.grid->structure.ToString()},
                 {"E0", r.grid->E0},
                 {"cost", r.grid->cost},
                 {"disagreement", disagreement ? nlohmann::json(*disagreement) : nullptr}};
  }
  j["records"] = RecordsJson(r.record_results);
  for (std::size_t i = 0; i < r.record_results.size(); ++i) {
    const RecordResult& rr = r.record_results[i];
    if (rr.record.splits_s.empty()) continue;
    j["records"][i]["splits_comparison"] = SplitComparisonJson(
        CompareSplits(r.model, rr.record, r.records.path, std::nullopt, NoTrajectory()),
        r.records.path);
  }
  j["warnings"] = WarningsJson(r.warnings);
  nlohmann::json implied = nlohmann::json::array();
  for (const ImpliedEnergy& e : r.implied) {
    implied.push_back({{"distance_m", e.record.distance_m},
                       {"time", e.record.time_s},
                       {"E0", e.E0 ? nlohmann::json(*e.E0) : nullptr},
                       {"outside", e.outside < 0   ? nlohmann::json("below")
                                   : e.outside > 0 ? nlohmann::json("above")
                                                   : nlohmann::json(nullptr)},
                       {"range", {e.range.first, e.range.second}},
                       {"E0_per_second", e.E0 ? nlohmann::json(e.per_second) : nullptr}});
  }
  j["implied_E0"] = implied;
  if (r.reference_results) {
    j["reference"] = {{"E0", *r.spec.reference_E0}, {"records", RecordsJson(*r.reference_results)}};
  }
  nlohmann::json plans = nlohmann::json::array();
  for (const auto& p : r.plans) plans.push_back(CandidatePlanJson(p));
  j["plans"] = plans;
  nlohmann::json quantities = nlohmann::json::object();
  for (const auto& [name, value] :
       c.quantities.empty() ? FitQuantities(r, r.plans_options) : c.quantities) {
    quantities[name] = value;
  }
  j["quantities"] = quantities;
  nlohmann::json regression = nlohmann::json::array();
  for (const auto& row : c.regression) {
    regression.push_back({{"name", row.name},
                          {"expected", row.expected},
                          {"tolerance", row.tolerance},
                          {"actual", row.actual},
                          {"correct_digits", row.correct_digits},
                          {"pass", row.pass}});
  }
  j["regression"] = {{"passed", c.regression_passed()}, {"values", regression}};
  nlohmann::json published = nlohmann::json::array();
  for (const auto& p : c.published) {
    published.push_back({{"name", p.name},
                         {"printed", p.printed},
                         {"decimals", p.decimals},
                         {"computed", p.known ? nlohmann::json(p.computed) : nullptr},
                         {"matches", p.matches},
                         {"reproduced_by", p.replay},
                         {"note", p.note}});
  }
  j["published"] = published;
  return DumpJson(j, 2);
}

}  // namespace swimfit
