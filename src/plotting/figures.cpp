#include "swimfit/plotting/figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include "swimfit/control/trajectory.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/plotting/svg.hpp"

namespace swimfit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Gnuplot commands shared by every panel: light grid, key in a box.
const char* const kStyle =
    "set grid lc rgb \"#d0d0d0\" lw 1\n"
    "set key box opaque samplen 3 spacing 1.2\n"
    "set border lw 1.2\n";

// Escapes the characters gnuplot's enhanced text mode would interpret, for
// text that is not ours (a spec's description) or must print literally.
std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '&' || c == '^' || c == '_' || c == '@' || c == '~' || c == '{' || c == '}') {
      out += '\\';
    }
    out += c;
  }
  return out;
}

// A title: `what` (enhanced markup allowed) on the first line, the escaped
// label on the second when there is one.
std::string Title(const std::string& what, const std::string& label) {
  return label.empty() ? what : what + "\n" + Escape(label);
}

// The swimmer whose records these are, when every record names the same one
// (a set of world records by several swimmers has none).
std::string AthleteOf(const FitResult& fit) {
  std::vector<std::string> names;
  for (const RecordResult& r : fit.record_results) names.push_back(r.record.athlete);
  return CommonText(names);
}

// The title's second line: the spec's description (or name), and the swimmer
// unless the description already names her.
std::string FitLabel(const FitResult& fit) {
  const std::string base = fit.spec.description.empty() ? fit.spec.name : fit.spec.description;
  const std::string athlete = AthleteOf(fit);
  if (athlete.empty() || base.find(athlete) != std::string::npos) return base;
  return base.empty() ? athlete : athlete + ": " + base;
}

std::string Paper(const Structure& s) { return Escape(s.ToPaperString()); }

std::string ModelLine(const FitResult& fit) {
  return fmt::format(
      "a = {:.3g} /m, b = {:.4f} N/kg, E_0 = {:.2f} J/kg, structure {}, "
      "T_c = {:.2f} s",
      fit.model.a, fit.model.b, fit.model.E0, Paper(fit.winner().structure), fit.critical_time);
}

// The distance column a figure plots against: distance_m, or for a yard
// course distance_yd beside it (the data keep both).
std::string DistanceColumn(const std::string& prefix, const Pool& pool) {
  return prefix + (pool.unit == "yd" ? "distance_yd" : "distance_m");
}

// Columns t, D, V, u, E of a sampled trajectory, each prefixed (and the
// distance in yards too for a yard pool).

void AddTrajectory(CsvTable& table, const std::string& prefix,
                   const std::vector<TrajectorySample>& samples, const Pool& pool) {
  std::vector<double> t, D, D_course, V, u, E;
  for (const auto& s : samples) {
    t.push_back(s.t);
    D.push_back(s.D);
    D_course.push_back(s.D / pool.unit_m);
    V.push_back(s.V);
    u.push_back(s.u);
    E.push_back(s.E);
  }
  table.AddColumn(prefix + "t_s", t);
  table.AddColumn(prefix + "distance_m", D);
  if (pool.unit == "yd") table.AddColumn(prefix + "distance_yd", D_course);
  table.AddColumn(prefix + "speed_m_per_s", V);
  table.AddColumn(prefix + "force_u", u);
  table.AddColumn(prefix + "energy_J_per_kg", E);
}

// The winner at profile_tf among the fit's candidates, as in the fit's plans.
CandidateSolution ProfileSolution(const FitResult& fit, const FigureOptions& options) {
  return SolveOptimalWinner(FitCandidates(fit), fit.model, options.profile_tf, options.solver);
}

// `text` broken into lines of at most `width` characters at spaces (a word
// longer than that stays whole), for titles a figure's width must hold.
std::string Wrap(const std::string& text, std::size_t width) {
  std::string out, line;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    start = end + 1;
  }
  return out + line;
}

// Vertical dashed lines at a solution's switch times.
std::string SwitchTimeArrows(const CandidateSolution& s) {
  std::string out;
  const auto switches = s.SwitchTimes();
  for (std::size_t i = 0; i < switches.size(); ++i) {
    out += fmt::format(
        "set arrow from {0:.12g}, graph 0 to {0:.12g}, graph 1 nohead dt 2 "
        "lc rgb \"#808080\"\n",
        switches[i]);
  }
  return out;
}

// Vertical dashed lines at the splits, with their cumulative times.
// A race time as swimmers read it: "38.23 s", or m:ss.hh from a minute on.
std::string RaceTimeLabel(double t) {
  return t < 60.0 ? fmt::format("{:.2f} s", t) : FormatRaceTime(t);
}

std::string SplitMarks(const std::vector<Split>& splits, bool labels, double unit_m) {
  std::string out;
  // One label per split would overlap beyond a dozen: label every k-th.
  const std::size_t every = std::max<std::size_t>(1, (splits.size() + 9) / 10);
  // Beyond 20 lengths the lines would grey the panel: only the labelled ones.
  const bool all_lines = splits.size() <= 20;
  for (std::size_t i = 0; i < splits.size(); ++i) {
    const Split& s = splits[i];
    if (!std::isfinite(s.time)) continue;
    const bool labelled = i % every == every - 1 || i + 1 == splits.size();
    if (!all_lines && !labelled) continue;
    out += fmt::format(
        "set arrow from {0:.12g}, graph 0 to {0:.12g}, graph 1 nohead dt 3 "
        "lc rgb \"#606060\"\n",
        s.distance_m / unit_m);
    if (labels && labelled) {
      out += fmt::format(
          "set label \"{}\" at {:.12g}, graph 0.92 right offset -0.5,0 "
          "font \",11\" tc rgb \"#404040\"\n",
          RaceTimeLabel(s.time), s.distance_m / unit_m);
    }
  }
  return out;
}

// "margins L,R,B,T spacing 0,S" for a multiplot laid out at the figure's
// own size, in fractions of it, kept in pixels on a PNG of another size
// (the script's mx and my).
std::string MultiplotMargins(double left, double right, double bottom, double top, double spacing) {
  return fmt::format("margins {:g}*mx,1-{:g}*mx,{:g}*my,1-{:g}*my spacing 0,{:g}*my", left,
                     1.0 - right, bottom, 1.0 - top, spacing);
}

// The lap times, centred in their laps just below the cumulative times
// (SplitMarks), in the speed curve's colour, as the split table prints them
// (LapToHundredth). Beyond 20 laps only every k-th.
std::string LapTimeLabels(const std::vector<Split>& splits, double unit_m) {
  std::string out;
  const std::size_t every = std::max<std::size_t>(1, (splits.size() + 19) / 20);
  double start = 0.0, previous_time = 0.0;
  for (std::size_t i = 0; i < splits.size(); ++i) {
    const Split& s = splits[i];
    const double middle = 0.5 * (start + s.distance_m) / unit_m;
    const double lap = LapToHundredth(s.time, previous_time);
    start = s.distance_m;
    previous_time = s.time;
    if (!std::isfinite(lap) || i % every != every - 1) continue;
    out += fmt::format(
        "set label \"{}\" at {:.12g}, graph 0.845 center font \",10\" tc rgb \"#1f5f9f\"\n",
        lap < 60.0 ? fmt::format("{:.2f}", lap) : FormatRaceTime(lap), middle);
  }
  return out;
}

// The pace per 100 (in the pool's unit) on the right of a speed axis that
// spans [0, top] m/s: tics at round paces (PaceTicks), each at its speed.
std::string PaceAxis(double top, const Pool& pool) {
  std::string tics;
  for (const PaceTick& t : PaceTicks(0.0, top, 100.0 * pool.unit_m)) {
    tics += fmt::format("{}\"{}\" {:.12g}", tics.empty() ? "" : ", ", t.label, t.speed);
  }
  if (tics.empty()) return "";  // no round pace in the range (a speed of 0)
  return fmt::format(
      "set ytics nomirror\nset y2range [0:{:.12g}]\nset y2tics ({}) nomirror\n"
      "set y2label \"pace per 100 {}\"\n",
      top, tics, pool.unit);
}

// The panels below a speed panel have no pace axis.
const char* const kNoPaceAxis = "unset y2tics\nunset y2label\nset ytics mirror\n";

// "1.661 m/s (1:00.21 per 100 m)": a speed and its pace in the pool's unit.
std::string SpeedAndPace(double V, const Pool& pool) {
  return fmt::format("{:.3f} m/s ({})", V, FormatPacePer100(V, pool.unit_m, pool.unit));
}

// "set yrange [lo - pad : hi + headroom * pad]" over the finite values of
// `lists`, from zero when `from_zero` (a gap or an error, with its zero
// line), pad = max(pad_fraction * (hi - lo), min_pad); the headroom leaves
// the key above the curves.
std::string PaddedYRange(std::initializer_list<const std::vector<double>*> lists, bool from_zero,
                         double pad_fraction, double min_pad, double headroom) {
  double lo = from_zero ? 0.0 : std::numeric_limits<double>::infinity();
  double hi = from_zero ? 0.0 : -std::numeric_limits<double>::infinity();
  for (const auto* list : lists) {
    for (const double v : *list) {
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!(lo <= hi)) lo = hi = 0.0;
  const double pad = std::max(pad_fraction * (hi - lo), min_pad);
  return fmt::format("set yrange [{:.12g}:{:.12g}]\n", lo - pad, hi + headroom * pad);
}

// Top of a speed axis: room above the fastest sample for labels and keys.
double SpeedTop(const std::vector<TrajectorySample>& a, const std::vector<TrajectorySample>& b) {
  double top = 0.0;
  for (const auto* list : {&a, &b}) {
    for (const auto& s : *list) top = std::max(top, s.V);
  }
  return top > 0.0 ? 1.3 * top : 1.0;
}

std::string PlanSummary(const RacePlan& plan) {
  return fmt::format("{:g} {} in a {} pool: T* = {}, structure {}",
                     plan.distance_m / plan.pool.unit_m, plan.pool.unit, plan.pool.name,
                     RaceTimeLabel(plan.time), Paper(plan.structure));
}

}  // namespace

const std::vector<Structure>& FitCandidates(const FitResult& fit) {
  return fit.spec.candidates.empty() ? PaperCandidates() : fit.spec.candidates;
}

std::vector<SwitchTimePoint> SwitchTimesAgainstTf(const ModelParameters& p,
                                                  const std::vector<Structure>& candidates,
                                                  double lo, double hi, double step,
                                                  const SolverOptions& options) {
  std::vector<SwitchTimePoint> out;
  if (!(step > 0.0) || !(hi >= lo)) return out;
  // Counted steps, not accumulated ones, so that hi is hit exactly.
  const long n = std::lround(std::floor((hi - lo) / step + 1e-9));
  for (long i = 0; i <= n; ++i) {
    const double tf = i == n && std::fabs(lo + static_cast<double>(n) * step - hi) < 1e-9
                          ? hi
                          : lo + static_cast<double>(i) * step;
    const OptimalSolution solved = SolveOptimal(candidates, p, tf, options);
    const CandidateSolution& w = solved.winner();
    const std::vector<double> switches = w.SwitchTimes();
    SwitchTimePoint point;
    point.tf = tf;
    point.effective = w.effective;
    point.t1 = switches.size() > 0 ? switches[0] : kNaN;
    point.t2 = switches.size() > 1 ? switches[1] : kNaN;
    if (w.effective == FullGlide()) point.t2 = point.t1;
    point.distance = w.distance;
    out.push_back(point);
  }
  return out;
}

std::vector<TrajectorySample> SampleArcs(const std::vector<TrajectoryArc<double>>& arcs, double a,
                                         double b, double samples_per_second) {
  std::vector<TrajectorySample> out;
  for (const auto& arc : arcs) {
    const double length = arc.t_end - arc.t_start;
    if (!(length > 0.0)) continue;
    const int inside = static_cast<int>(std::ceil(length * std::max(samples_per_second, 0.0)));
    const int n = std::max(inside, 1);
    for (int i = 0; i <= n; ++i) {
      const double t = i == n ? arc.t_end : arc.t_start + length * i / n;
      TrajectorySample s = StateAt(arcs, a, b, t);
      // StateAt gives a switch time to the arc that starts there; this sample
      // belongs to the arc that ends there.
      s.u = arc.u;
      out.push_back(s);
    }
  }
  return out;
}

std::vector<CurvePoint> FitCurve(const FitResult& fit, double t_max, int points,
                                 const SolverOptions& options) {
  std::vector<CurvePoint> out;
  const Structure& structure = fit.winner().structure;
  for (int i = 1; i <= points; ++i) {
    const double t = t_max * i / points;
    out.push_back({t, SolveCandidate(structure, fit.model, t, options).distance});
  }
  return out;
}

std::vector<StructureMapRow> StructureMapData(const AerobicParameters& p, double sigma_max,
                                              int rows) {
  std::vector<StructureMapRow> out;
  for (int i = 0; i < rows; ++i) {
    AerobicParameters q = p;
    q.sigma = sigma_max * i / (rows - 1);
    StructureMapRow row;
    row.sigma = q.sigma;
    row.critical_time = AerobicCriticalTime(q);
    if (!std::isfinite(row.critical_time)) {
      row.cruise_onset = row.critical_time;
      out.push_back(row);
      continue;
    }
    const auto has_cruise = [&](double tf) { return SolveAerobic(q, tf).cruise; };
    double lo = row.critical_time, hi = row.critical_time + 1.0;
    while (!has_cruise(hi)) {
      lo = hi;
      hi = row.critical_time + 2.0 * (hi - row.critical_time);
    }
    for (int k = 0; k < 60 && hi - lo > 1e-9 * hi; ++k) {
      const double mid = 0.5 * (lo + hi);
      (has_cruise(mid) ? hi : lo) = mid;
    }
    row.cruise_onset = hi;
    out.push_back(row);
  }
  return out;
}

Figure StructureMapFigure(const AerobicParameters& p, double sigma_max, double tf_max,
                          const std::vector<MarkedRace>& races, const std::string& label) {
  const std::vector<StructureMapRow> rows = StructureMapData(p, sigma_max, 41);
  Figure f;
  f.name = "structure_map";
  f.description = "optimal structure of the aerobic model over (sigma, tf), from rest";
  f.height = 760;
  std::vector<double> sigma, Tc, onset, top, race_tf, race_sigma;
  std::vector<std::string> race_structure;
  for (const auto& r : rows) {
    sigma.push_back(r.sigma);
    Tc.push_back(std::min(r.critical_time, tf_max));
    onset.push_back(std::min(r.cruise_onset, tf_max));
    top.push_back(tf_max);
  }
  for (const auto& r : races) {
    race_tf.push_back(r.tf);
    race_sigma.push_back(r.sigma);
    race_structure.push_back(r.structure);
  }
  f.data.AddColumn("sigma_W_per_kg", sigma);
  f.data.AddColumn("critical_time_s", Tc);
  f.data.AddColumn("cruise_onset_s", onset);
  f.data.AddColumn("tf_max_s", top);
  f.data.AddColumn("race_sigma_W_per_kg", race_sigma);
  f.data.AddColumn("race_tf_s", race_tf);
  f.data.AddTextColumn("race_structure", race_structure);
  std::string body = kStyle;
  body += fmt::format(
      "set title {} font \",14\"\n",
      GnuplotString(Title(fmt::format("Optimal structure over the aerobic supply and the race "
                                      "time\nb = {:.4f} N/kg, E0 = {:.1f} J/kg, a = {:g} /m, "
                                      "from rest",
                                      p.b, p.E0, p.a),
                          label)));
  body += fmt::format("set xrange [0:{:.12g}]\nset yrange [0:{:.12g}]\n", sigma_max, tf_max);
  body +=
      "set xlabel \"aerobic supply {/Symbol s} (W/kg)\"\n"
      "set ylabel \"race time t_f (s)\"\n"
      "set key below box opaque\nset bmargin 10\n"
      "set style fill transparent solid 0.35 noborder\n";
  body += fmt::format(
      "plot datafile using \"sigma_W_per_kg\":(0):\"critical_time_s\" with filledcurves "
      "lc rgb \"#1f77b4\" title {}, \\\n"
      "     datafile using \"sigma_W_per_kg\":\"critical_time_s\":\"cruise_onset_s\" with "
      "filledcurves lc rgb \"#ff7f0e\" title {}, \\\n"
      "     datafile using \"sigma_W_per_kg\":\"cruise_onset_s\":\"tf_max_s\" with "
      "filledcurves lc rgb \"#2ca02c\" title {}, \\\n"
      "     datafile using \"race_sigma_W_per_kg\":\"race_tf_s\" with points pt 7 ps 1.4 "
      "lc rgb \"#000000\" title {}\n",
      GnuplotString(Escape("{1}: full thrust to the finish")),
      GnuplotString(Escape("{1,B}: full thrust, then the supply alone")),
      GnuplotString(Escape("{1,uc,B}: full thrust, cruise, then the supply alone")),
      GnuplotString("races verified"));
  f.body = body;
  return f;
}

Figure SwitchTimesFigure(const FitResult& fit, const FigureOptions& options) {
  const std::vector<Structure> winner_only{fit.winner().structure};
  const auto& candidates = options.switch_all_candidates ? FitCandidates(fit) : winner_only;
  const auto points =
      SwitchTimesAgainstTf(fit.model, candidates, options.switch_tf_lo, options.switch_tf_hi,
                           options.switch_tf_step, options.solver);
  Figure f;
  f.name = "fig1_switch_times";
  f.description = "optimal switch times t1*, t2* against the race time tf (paper's Figure 1)";
  std::vector<double> tf, t1, t2, D;
  std::vector<std::string> structure;
  for (const auto& p : points) {
    tf.push_back(p.tf);
    t1.push_back(p.t1);
    t2.push_back(p.t2);
    D.push_back(p.distance);
    structure.push_back(p.effective.ToString());
  }
  f.data.AddColumn("tf_s", tf);
  f.data.AddColumn("t1_s", t1);
  f.data.AddColumn("t2_s", t2);
  f.data.AddColumn("distance_m", D);
  f.data.AddTextColumn("structure", structure);

  const double Tc = fit.critical_time;
  std::string body = kStyle;
  body +=
      fmt::format("set multiplot layout 2,1 {} title {} font \",14\"\n",
                  MultiplotMargins(0.10, 0.96, 0.09, 0.84, 0.07),
                  GnuplotString(Title("Optimal switch times t_1^*, t_2^* against the race time t_f "
                                      "(after Wang \\& Wang 2006, Fig. 1)",
                                      FitLabel(fit)) +
                                "\n" + ModelLine(fit)));
  body += fmt::format("set xrange [{:.12g}:{:.12g}]\n", options.switch_tf_lo, options.switch_tf_hi);
  // Where the winner is not {1,uc,0} ({1} below Tc, {1,0} just above it),
  // shade and name the band: the paper's Figure 1 shows {1,uc,0} only. t1*
  // rises steeply to Tc at the band's edge; the t1* axis is scaled to the
  // {1,uc,0} part so that the shape the paper shows stays readable.
  double t1_top = 0.0;
  double band_lo = NAN, band_hi = NAN;
  for (const auto& p : points) {
    if (p.effective == CruiseGlide()) {
      if (std::isfinite(p.t1)) t1_top = std::max(t1_top, p.t1);
    } else {
      if (!(p.tf >= band_lo)) band_lo = p.tf;
      band_hi = p.tf;
    }
  }
  if (std::isfinite(band_lo)) {
    body += fmt::format(
        "set object 1 rect from {:.12g}, graph 0 to {:.12g}, graph 1 behind "
        "fc rgb \"#eeeeee\" fs solid noborder\n",
        std::max(options.switch_tf_lo, band_lo - 0.5 * options.switch_tf_step),
        band_hi + 0.5 * options.switch_tf_step);
  }
  if (Tc > options.switch_tf_lo && Tc < options.switch_tf_hi) {
    body += fmt::format(
        "set arrow from {0:.12g}, graph 0 to {0:.12g}, graph 1 nohead dt 2 "
        "lc rgb \"#808080\"\n"
        "set label 1 \"T_c = {0:.2f} s\" at {0:.12g}, graph 0.6 offset 0.5,0\n",
        Tc);
  }
  // t2* and t1* differ by a factor of 40: one panel each, or t1* is a flat
  // line at the bottom of t2*'s axis.
  body +=
      "set ylabel \"t_2^* (s)\"\n"
      "set format x \"\"\n"
      "set key top left\n"
      "plot datafile using \"tf_s\":\"t2_s\" with linespoints pt 1 ps 0.8 pi 8 lw 2 "
      "lc rgb \"#d62728\" title \"t_2^*: cruise ends, energy exhausted (+)\", \\\n"
      "     datafile using \"tf_s\":\"tf_s\" with lines dt 2 lw 1 lc rgb \"#404040\" "
      "title \"t_f (the race's end)\"\n";
  body +=
      "unset label 1\n"
      "set format x \"%g\"\n"
      "set xlabel \"race time t_f (s)\"\n"
      "set ylabel \"t_1^* (s)\"\n";
  if (t1_top > 0.0 && std::isfinite(band_lo)) {
    body += fmt::format("set yrange [0:{:.12g}]\n", 1.25 * t1_top);
    body += fmt::format("set label 2 {} at {:.12g}, graph 0.6 offset 0.5,0 font \",11\"\n",
                        GnuplotString(Escape("shaded: {1} or {1,0} wins, not {1,uc,0}")),
                        band_hi + 0.04 * (options.switch_tf_hi - options.switch_tf_lo));
  }
  body +=
      ""
      "set key top right\n"
      "plot datafile using \"tf_s\":\"t1_s\" with linespoints pt 6 ps 0.8 pi 8 lw 2 "
      "lc rgb \"#1f77b4\" title \"t_1^*: full thrust ends (O)\"\n"
      "unset multiplot\n";
  f.body = body;
  f.height = 750;
  return f;
}

namespace {

// Figures 2 and 3 share their layout: one quantity of the optimal trajectory
// at profile_tf against time, the switch times marked and labelled.
Figure ProfileFigure(const FitResult& fit, const FigureOptions& options, bool force) {
  const CandidateSolution s = ProfileSolution(fit, options);
  Figure f;
  f.name = force ? "fig2_force" : "fig3_speed";
  f.description = fmt::format("optimal {} at tf = {:.2f} s (paper's Figure {})",
                              force ? "normalised force u*(t)" : "speed V*(t)", options.profile_tf,
                              force ? 2 : 3);
  AddTrajectory(f.data, "",
                SampleArcs(s.arcs, fit.model.a, fit.model.b, options.samples_per_second),
                options.pool);
  const double Ve = fit.model.Ve();
  std::string body = kStyle;
  body +=
      fmt::format("set title {} font \",14\"\n",
                  GnuplotString(Title(fmt::format("Optimal {} at t_f = {}, {} (after Wang \\& Wang "
                                                  "2006, Fig. {})",
                                                  force ? "force u*(t)" : "speed V*(t)",
                                                  RaceTimeLabel(options.profile_tf),
                                                  Paper(s.effective), force ? 2 : 3),
                                      FitLabel(fit)) +
                                "\n" + ModelLine(fit)));
  body += fmt::format("set xrange [0:{:.12g}]\n", options.profile_tf);
  body += force ? std::string("set yrange [-0.05:1.2]\n")
                : fmt::format("set yrange [0:{:.12g}]\n", 1.18 * Ve) +
                      PaceAxis(1.18 * Ve, options.pool);
  body += "set xlabel \"time t (s)\"\n";
  body += force ? "set ylabel \"normalised force u (1 = maximal thrust b)\"\n"
                : "set ylabel \"speed V (m/s)\"\n";
  body += SwitchTimeArrows(s);
  const auto sw = s.SwitchTimes();
  // The first switch is near the start, the last near the finish: labels to
  // the right of the first and to the left of the others.
  for (std::size_t i = 0; i < sw.size(); ++i) {
    body += fmt::format("set label \"t_{}^* = {:.2f} s\" at {:.12g}, graph 0.95 {} offset {},0\n",
                        i + 1, sw[i], sw[i], i == 0 ? "left" : "right", i == 0 ? 0.7 : -0.7);
  }
  std::string legend = (force ? "u*(t), " : "V*(t), ") + Paper(s.effective);
  if (s.CruiseSpeed() > 0.0) {
    legend += force ? fmt::format(": cruise force u_c = {:.3f}", s.CruiseForce())
                    : ": V_c = " + SpeedAndPace(s.CruiseSpeed(), options.pool);
  }
  if (!force) legend += fmt::format(", D* = {:.2f} m", s.distance);
  // The speed's key below the cruise, clear of the pace axis.
  body += force ? "set key center center\n" : "set key bottom right\n";
  body += fmt::format(
      "plot datafile using \"t_s\":\"{}\" with lines lw 2.5 lc rgb \"#1f77b4\" "
      "title {}",
      force ? "force_u" : "speed_m_per_s", GnuplotString(legend));
  if (!force) {
    body += fmt::format(", \\\n     {:.12g} with lines dt 2 lw 1.5 lc rgb \"#d62728\" title {}", Ve,
                        GnuplotString("terminal speed V_e = " + SpeedAndPace(Ve, options.pool)));
  }
  body += "\n";
  f.body = body;
  return f;
}

}  // namespace

Figure ForceFigure(const FitResult& fit, const FigureOptions& options) {
  return ProfileFigure(fit, options, true);
}

Figure SpeedFigure(const FitResult& fit, const FigureOptions& options) {
  return ProfileFigure(fit, options, false);
}

Figure FitFigure(const FitResult& fit, const FigureOptions& options) {
  double longest = 0.0;
  for (const auto& r : fit.record_results) longest = std::max(longest, r.record.time_s);
  const double t_max = 1.1 * longest;
  const auto curve = FitCurve(fit, t_max, options.fit_curve_points, options.solver);
  Figure f;
  f.name = "fit";
  f.description = "records and the fitted model's D*(t), with relative residuals";
  // A yard file's records and curve read in yards (the data keep metres too).
  const bool yards = !fit.record_results.empty() && fit.record_results.front().record.yards;
  const double unit_m = yards ? kMetresPerYard : 1.0;
  const char* unit = yards ? "yd" : "m";
  std::vector<double> ct, cD, cD_course, rt, rd, rd_course, rD, rel, stage;
  std::vector<std::string> labels;
  for (const auto& p : curve) {
    ct.push_back(p.t);
    cD.push_back(p.D);
    cD_course.push_back(p.D / unit_m);
  }
  for (const auto& r : fit.record_results) {
    rt.push_back(r.record.time_s);
    rd.push_back(r.record.distance_m);
    rd_course.push_back(CourseDistance(r.record));
    rD.push_back(r.predicted_distance);
    rel.push_back(100.0 * r.relative_error);
    stage.push_back(r.stage);
    labels.push_back(DistanceLabel(r.record));
  }
  f.data.AddColumn("curve_t_s", ct);
  f.data.AddColumn("curve_distance_m", cD);
  if (yards) f.data.AddColumn("curve_distance_yd", cD_course);
  f.data.AddColumn("record_t_s", rt);
  f.data.AddColumn("record_distance_m", rd);
  if (yards) f.data.AddColumn("record_distance_yd", rd_course);
  f.data.AddColumn("model_distance_m", rD);
  f.data.AddColumn("relative_error_percent", rel);
  f.data.AddColumn("stage", stage);
  f.data.AddTextColumn("record", labels);

  double max_err = 0.0;
  for (double e : rel) max_err = std::max(max_err, std::fabs(e));
  const double err_range = std::max(1.0, 1.3 * max_err);
  std::string body = kStyle;
  body += fmt::format("set multiplot title {} font \",14\"\n",
                      GnuplotString(Title("Fit: records against the model's maximal distance D*(t)",
                                          FitLabel(fit)) +
                                    "\n" + ModelLine(fit)));
  body += fmt::format("set xrange [0:{:.12g}]\n", t_max);
  // The upper panel takes two thirds of the height: the residuals need less.
  body += "set lmargin 10\nset rmargin 3\nset size 1,0.56\nset origin 0,0.32\n";
  body += fmt::format(
      "set ylabel \"distance D ({0})\"\nset format x \"\"\nset key top left\n"
      "set offsets 0,0,graph 0.08,0\n"
      "plot datafile using \"curve_t_s\":\"curve_distance_{0}\" with lines lw 2.5 "
      "lc rgb \"#1f77b4\" title \"model D*(t) at the fitted b, E_0\"",
      unit);
  // One point style per role in the fit, listed only when a record has it.
  struct Role {
    int stage;
    const char* style;
    const char* title;
  };
  for (const Role& role : {Role{1, "pt 7 ps 1.6 lc rgb \"#2ca02c\"", "record, stage 1 (fits b)"},
                           Role{2, "pt 5 ps 1.5 lc rgb \"#d62728\"", "record, stage 2 (fits E_0)"},
                           Role{0, "pt 9 ps 1.6 lc rgb \"#ff7f0e\"", "record, not fitted"}}) {
    if (std::find(stage.begin(), stage.end(), role.stage) == stage.end()) continue;
    body += fmt::format(
        ", \\\n     datafile using \"record_t_s\":(column(\"stage\") == {} ? "
        "column(\"record_distance_{}\") : NaN) with points {} title \"{}\"",
        role.stage, unit, role.style, role.title);
  }
  body += fmt::format(
      ", \\\n     datafile using \"record_t_s\":\"record_distance_{}\":\"record\" with labels "
      "offset 0,1.3 font \",11\" notitle\n",
      unit);
  body += "set offsets 0,0,0,0\nset size 1,0.28\nset origin 0,0.02\n";
  body += fmt::format("set yrange [{:.6g}:{:.6g}]\n", -err_range, err_range);
  // Race times as swimmers read them: in seconds under a minute, mm:ss
  // tics beyond.
  body += t_max < 60.0 ? "set format x \"%g\"\nset xlabel \"time t (s)\"\n"
                       : "set xtics time format \"%tM:%02.0tS\"\nset xlabel \"time t (m:ss)\"\n";
  body +=
      "set ylabel \"(D* - D)/D (%)\"\nset key bottom left\n"
      "plot 0 with lines lc rgb \"#404040\" notitle, \\\n"
      "     datafile using \"record_t_s\":\"relative_error_percent\" with impulses lw 3 "
      "lc rgb \"#d62728\" notitle, \\\n"
      "     datafile using \"record_t_s\":\"relative_error_percent\" with points pt 7 "
      "ps 1.2 lc rgb \"#d62728\" title \"relative residual of each record\", \\\n"
      "     datafile using \"record_t_s\":\"relative_error_percent\":"
      "(abs(column(\"relative_error_percent\")) < 0.005 ? \"0.00 %\" : "
      "sprintf(\"%+.2f %%\", column(\"relative_error_percent\"))) with labels left "
      "offset 1,0 font \",11\" notitle\n"
      "unset multiplot\n";
  f.body = body;
  f.height = 800;
  return f;
}

Figure PlanFigure(const RacePlan& plan, const std::string& label, double samples_per_second) {
  const ModelParameters& p = plan.model;
  Figure f;
  f.name = "plan";
  f.description = "minimum-time plan: speed, force and energy against distance, splits marked";
  const auto samples = SampleArcs(plan.solution.arcs, p.a, p.b, samples_per_second);
  AddTrajectory(f.data, "", samples, plan.pool);
  std::vector<double> sd, st, si;
  for (const auto& s : plan.lap_splits) {
    sd.push_back(s.distance_m);
    st.push_back(s.time);
    si.push_back(s.interval);
  }
  f.data.AddColumn("split_distance_m", sd);
  if (plan.pool.unit == "yd") {
    std::vector<double> course;
    for (double d : sd) course.push_back(d / plan.pool.unit_m);
    f.data.AddColumn("split_distance_yd", course);
  }
  f.data.AddColumn("split_time_s", st);
  f.data.AddColumn("split_interval_s", si);

  std::string summary = PlanSummary(plan);
  if (plan.has_cruise) {
    const Pool& pool = plan.pool;  // distances in its unit
    summary += fmt::format(
        "\nfull thrust to {:.1f} {} ({:.2f} s), cruise at {} (u_c = {:.3f}),\n"
        "energy out at {:.1f} {}, glide {:.2f} s",
        plan.full_thrust_end_distance / pool.unit_m, pool.unit, plan.full_thrust_end_time,
        SpeedAndPace(plan.cruise_speed, pool), plan.cruise_force,
        plan.exhaustion_distance / pool.unit_m, pool.unit, plan.glide_duration);
  }
  std::string body = kStyle;
  body += fmt::format(
      "set multiplot layout 3,1 {} title {} font "
      "\",14\"\n",
      MultiplotMargins(0.10, 0.90, 0.07, 0.83, 0.035),
      GnuplotString(Title("Minimum-time race plan", label) + "\n" + summary));
  // Distances in the pool's unit: a yard race reads in yards.
  const std::string x = DistanceColumn("", plan.pool);
  body += fmt::format("set xrange [0:{:.12g}]\n", plan.distance_m / plan.pool.unit_m);
  body += SplitMarks(plan.lap_splits, true, plan.pool.unit_m);
  body += LapTimeLabels(plan.lap_splits, plan.pool.unit_m);
  // Headroom above the fastest speed for the split labels.
  const double plan_top = SpeedTop(samples, {});
  body += fmt::format("set yrange [0:{:.12g}]\n", plan_top);
  body += PaceAxis(plan_top, plan.pool);
  body += fmt::format(
      "set format x \"\"\nset ylabel \"speed V (m/s)\"\nset key bottom right\n"
      "plot datafile using \"{}\":\"speed_m_per_s\" with lines lw 2.5 "
      "lc rgb \"#1f77b4\" title \"speed; at each split its time, in each lap its lap time "
      "(blue)\"\n",
      x);
  body += fmt::format(
      "unset label\n{}set yrange [-0.05:1.2]\nset ylabel \"force u\"\nset key bottom right\n"
      "plot datafile using \"{}\":\"force_u\" with lines lw 2.5 lc rgb \"#ff7f0e\" "
      "title \"normalised force u (1 = maximal thrust)\"\n",
      kNoPaceAxis, x);
  body += fmt::format("set yrange [0:{:.12g}]\n", 1.08 * p.E0);
  body += fmt::format(
      "set format x \"%g\"\nset xlabel \"distance ({})\"\nset ylabel \"energy E (J/kg)\"\n"
      "set key top right\n"
      "plot datafile using \"{}\":\"energy_J_per_kg\" with lines lw 2.5 "
      "lc rgb \"#2ca02c\" title \"anaerobic energy left\"\n"
      "unset multiplot\n",
      plan.pool.unit, x);
  f.body = body;
  f.height = 850;
  return f;
}

Figure PacingFigure(const RacePlan& plan, const SimulationResult& simulated,
                    const std::string& label, double samples_per_second) {
  const ModelParameters& p = plan.model;
  Figure f;
  f.name = "pacing";
  f.description = "optimal plan against a simulated pacing strategy (CVODES)";
  const auto optimal = SampleArcs(plan.solution.arcs, p.a, p.b, samples_per_second);
  AddTrajectory(f.data, "optimal_", optimal, plan.pool);
  AddTrajectory(f.data, "simulated_", simulated.trajectory, plan.pool);
  // How far behind the plan the strategy is at each distance it reaches:
  // its time there minus the plan's (TimeAtDistance, the arcs' closed-form
  // inverses). It ends at the seconds lost. At the wall both are at t = 0
  // (where the full-thrust inverse from rest is 0/0).
  std::vector<double> delta;
  for (const TrajectorySample& s : simulated.trajectory) {
    const double d = std::min(s.D, plan.distance_m);
    delta.push_back(d > 0.0 ? s.t - TimeAtDistance(plan.solution.arcs, p.a, p.b, d) : s.t);
  }
  f.data.AddColumn("delta_time_s", delta);

  const std::string sim_name =
      simulated.description.empty() ? StrategyName(simulated.strategy.kind) : simulated.description;
  const std::string sim_result =
      simulated.finished
          ? fmt::format("{} ({:.2f} s lost)", RaceTimeLabel(simulated.finish_time),
                        simulated.seconds_lost)
          : fmt::format("{:.1f} {} reached", simulated.distance_reached / plan.pool.unit_m,
                        plan.pool.unit);
  const std::string subtitle =
      fmt::format("{:g} {} in a {} pool: optimal plan {}, simulated {}\n{}",
                  plan.distance_m / plan.pool.unit_m, plan.pool.unit, plan.pool.name,
                  RaceTimeLabel(plan.time), sim_result, Escape(Wrap("simulated: " + sim_name, 90)));
  const std::string opt_title = fmt::format("optimal plan {}", Paper(plan.structure));
  const std::string sim_title =
      "simulated " + StrategyName(simulated.strategy.kind) +
      (simulated.energy_ran_out
           ? fmt::format(" (energy out at {:.1f} {})",
                         simulated.exhaustion_distance / plan.pool.unit_m, plan.pool.unit)
           : "");
  // Only the top panel has a key: the same two curves are in every panel.
  // Distances in the pool's unit: a yard race reads in yards.
  auto two = [&](const std::string& y, bool key) {
    return fmt::format(
        "plot datafile using \"{3}\":\"optimal_{0}\" with lines lw 2.5 "
        "lc rgb \"#1f77b4\" {1}, \\\n"
        "     datafile using \"{4}\":\"simulated_{0}\" with lines lw 2.5 dt 2 "
        "lc rgb \"#d62728\" {2}\n",
        y, key ? "title " + GnuplotString(opt_title) : std::string("notitle"),
        key ? "title " + GnuplotString(sim_title) : std::string("notitle"),
        DistanceColumn("optimal_", plan.pool), DistanceColumn("simulated_", plan.pool));
  };
  std::string body = kStyle;
  body += fmt::format(
      "set multiplot layout 4,1 {} title {} font "
      "\",14\"\n",
      MultiplotMargins(0.10, 0.90, 0.06, 0.85, 0.03),
      GnuplotString(Title("Pacing: the optimal plan against a simulated strategy (CVODES)", label) +
                    "\n" + subtitle));
  body += fmt::format("set xrange [0:{:.12g}]\n", plan.distance_m / plan.pool.unit_m);
  body += SplitMarks(plan.lap_splits, false, plan.pool.unit_m);
  const double pacing_top = SpeedTop(optimal, simulated.trajectory);
  body += fmt::format("set yrange [0:{:.12g}]\n", pacing_top);
  body += PaceAxis(pacing_top, plan.pool);
  body += "set format x \"\"\nset ylabel \"speed V (m/s)\"\nset key bottom center\n";
  body += two("speed_m_per_s", true);
  body +=
      std::string("unset key\n") + kNoPaceAxis + "set yrange [-0.05:1.2]\nset ylabel \"force u\"\n";
  body += two("force_u", false);
  // The simulated energy may end below 0 by the integrator's tolerance.
  body += fmt::format("set yrange [{:.12g}:{:.12g}]\n",
                      std::min(0.0, simulated.energy_left) - 0.04 * p.E0, 1.08 * p.E0);
  body += "set ylabel \"energy E (J/kg)\"\n";
  body += two("energy_J_per_kg", false);
  // The gap to the plan, from 0 (or below, where the strategy is ahead) to
  // its largest, with the zero line.
  body += PaddedYRange({&delta}, true, 0.08, 0.01, 4.0);
  body += fmt::format(
      "set format x \"%g\"\nset xlabel \"distance ({})\"\n"
      "set ylabel \"behind the plan (s)\"\nset key top left\n"
      "plot 0 with lines lw 1 lc rgb \"#808080\" notitle, \\\n"
      "     datafile using \"{}\":\"delta_time_s\" with lines lw 2.5 lc rgb \"#9467bd\" "
      "title {}\n",
      plan.pool.unit, DistanceColumn("simulated_", plan.pool),
      GnuplotString(simulated.finished
                        ? fmt::format("time behind the optimal plan: {:+.2f} s at the finish",
                                      simulated.seconds_lost)
                        : std::string("time behind the optimal plan at the same distance")));
  body += "unset multiplot\n";
  f.body = body;
  f.height = 1050;
  return f;
}

Figure SplitComparisonFigure(const SplitComparison& c, const std::string& name,
                             const std::string& label) {
  const Pool& pool = c.pool;
  const Record& r = c.record;
  Figure f;
  f.name = name;
  f.description = "real splits against the model's (--compare-splits)";
  std::vector<double> d, d_unit, real, model, real_lap, model_lap, scaled_lap, level, shape;
  double previous_scaled = 0.0;
  for (const SplitComparisonRow& row : c.rows) {
    d.push_back(row.distance_m);
    d_unit.push_back(row.distance_in_unit);
    real.push_back(row.real_time);
    model.push_back(row.model_time);
    real_lap.push_back(row.real_interval);
    model_lap.push_back(row.model_interval);
    scaled_lap.push_back(row.scaled_model_time - previous_scaled);
    previous_scaled = row.scaled_model_time;
    level.push_back(row.level_error);
    shape.push_back(row.shape_error);
  }
  f.data.AddColumn("split_distance_m", d);
  if (pool.unit == "yd") f.data.AddColumn("split_distance_yd", d_unit);
  f.data.AddColumn("real_time_s", real);
  f.data.AddColumn("model_time_s", model);
  f.data.AddColumn("real_interval_s", real_lap);
  f.data.AddColumn("model_interval_s", model_lap);
  f.data.AddColumn("scaled_model_interval_s", scaled_lap);
  f.data.AddColumn("level_error_s", level);
  f.data.AddColumn("shape_error_s", shape);

  const std::string x = pool.unit == "yd" ? "split_distance_yd" : "split_distance_m";
  const double every = c.split_every_m / pool.unit_m;
  // The record's own text is the user's: escaped for enhanced text.
  const std::string who = r.athlete.empty() ? std::string() : Escape(r.athlete) + ", ";
  const std::string stroke = r.stroke.empty() ? std::string() : " " + Escape(r.stroke);
  const std::string subtitle = fmt::format(
      "{}{:g} {}{} in a {} pool: real {}, model T* = {} ({:+.2f} s)\nsplits every {:g} {}; {}", who,
      r.distance_m / pool.unit_m, pool.unit, stroke, pool.name, RaceTimeLabel(r.time_s),
      RaceTimeLabel(c.model_time), c.final_error, every, pool.unit, c.model_brief);
  std::string body = kStyle;
  body += fmt::format(
      "set multiplot layout 2,1 {} title {} font "
      "\",14\"\n",
      MultiplotMargins(0.10, 0.96, 0.09, 0.80, 0.05),
      GnuplotString(Title("Real splits against the model", label) + "\n" + subtitle));
  // A tic at every split, or at every 2nd, 4th, 5th, ... when there are more
  // than 12 (a 1500 m race has 30), so that the labels do not run together.
  double tic = every;
  for (const double k : {1.0, 2.0, 4.0, 5.0, 10.0, 20.0, 40.0, 50.0, 100.0}) {
    tic = every * k;
    if (static_cast<double>(c.rows.size()) / k <= 12.0) break;
  }
  body +=
      fmt::format("set xrange [0:{:.12g}]\nset xtics {:.12g}\n", r.distance_m / pool.unit_m, tic);
  body += PaddedYRange({&real_lap, &model_lap, &scaled_lap}, false, 0.25, 0.2, 1.6);
  // Each split's interval at the split's end; the real ones labelled.
  if (c.rows.size() <= 16) {
    for (const SplitComparisonRow& row : c.rows) {
      body += fmt::format(
          "set label \"{:.2f}\" at {:.12g}, {:.12g} center offset 0,1.1 font \",10\" "
          "tc rgb \"#202020\"\n",
          row.real_interval, row.distance_in_unit, row.real_interval);
    }
  }
  body += fmt::format(
      "set format x \"\"\nset ylabel \"split interval (s)\"\nset key top center horizontal width "
      "-3\n"
      "plot datafile using \"{0}\":\"real_interval_s\" with linespoints lw 2.5 pt 7 ps 1.2 "
      "lc rgb \"#202020\" title \"real\", \\\n"
      "     datafile using \"{0}\":\"model_interval_s\" with linespoints lw 2.5 pt 5 "
      "lc rgb \"#1f77b4\" title \"model\", \\\n"
      "     datafile using \"{0}\":\"scaled_model_interval_s\" with linespoints lw 2 dt 2 "
      "pt 4 lc rgb \"#ff7f0e\" title \"model, scaled (shape)\"\n",
      x);
  body += "unset label\n";
  body += PaddedYRange({&level, &shape}, true, 0.1, 0.05, 2.5);
  body += fmt::format(
      "set format x \"%g\"\nset xlabel \"distance ({1})\"\n"
      "set ylabel \"model - real, cumulative (s)\"\nset key top center horizontal width -3\n"
      "plot 0 with lines lw 1 lc rgb \"#808080\" notitle, \\\n"
      "     datafile using \"{0}\":\"level_error_s\" with linespoints lw 2.5 pt 5 "
      "lc rgb \"#1f77b4\" title \"model\", \\\n"
      "     datafile using \"{0}\":\"shape_error_s\" with linespoints lw 2 dt 2 pt 4 "
      "lc rgb \"#ff7f0e\" title \"model, scaled to the real final time\"\n"
      "unset multiplot\n",
      x, pool.unit);
  f.body = body;
  f.height = 800;
  return f;
}

std::vector<Figure> SplitComparisonFigures(const std::vector<SplitComparison>& comparisons,
                                           const std::string& label) {
  std::vector<Figure> out;
  for (std::size_t i = 0; i < comparisons.size(); ++i) {
    const SplitComparison& c = comparisons[i];
    const std::string name = comparisons.size() == 1
                                 ? std::string("splits")
                                 : fmt::format("splits_{}_{:g}{}", i + 1,
                                               c.record.distance_m / c.pool.unit_m, c.pool.unit);
    out.push_back(SplitComparisonFigure(c, name, label));
  }
  return out;
}

std::vector<Figure> RaceFigures(const ModelParameters& p, const std::string& label,
                                const FigureOptions& options) {
  PlanOptions plan_options;
  plan_options.resolution = 0.0;  // the figures sample the arcs themselves
  const RacePlan plan = MinimumTimePlan(p, options.race_distance_m, options.pool, plan_options);
  SimulationOptions sim;
  sim.distance_m = options.race_distance_m;
  sim.pool = options.pool;
  sim.resolution = 1.0 / options.samples_per_second;
  const SimulationResult simulated = Simulate(p, options.comparison, sim);
  std::vector<Figure> out;
  out.push_back(PlanFigure(plan, label, options.samples_per_second));
  out.push_back(PacingFigure(plan, simulated, label, options.samples_per_second));
  return out;
}

FigureOptions FigureOptionsFor(const FitResult& fit) {
  FigureOptions o;
  const Record* shortest = nullptr;
  double longest_time = 0.0;
  for (const RecordResult& rr : fit.record_results) {
    longest_time = std::max(longest_time, rr.record.time_s);
    if (rr.stage == 2 && (!shortest || rr.record.distance_m < shortest->distance_m)) {
      shortest = &rr.record;
    }
  }
  if (!shortest) return o;
  o.profile_tf = fit.spec.plan_times.empty() ? shortest->time_s : fit.spec.plan_times.front();
  const Record* race = shortest;
  for (const RecordResult& rr : fit.record_results) {
    if (std::abs(rr.record.time_s - o.profile_tf) < 5e-3) race = &rr.record;
  }
  o.race_distance_m = race->distance_m;
  if (const std::optional<Pool> pool = ParsePool(race->pool)) o.pool = *pool;  // LCM, SCM, SCY
  o.switch_tf_lo = std::round(0.91 * shortest->time_s);
  o.switch_tf_hi = std::max(std::round(longest_time), o.switch_tf_lo + 1.0);
  return o;
}

std::vector<Figure> FitFigures(const FitResult& fit, const FigureOptions& options) {
  std::vector<Figure> out;
  out.push_back(SwitchTimesFigure(fit, options));
  out.push_back(ForceFigure(fit, options));
  out.push_back(SpeedFigure(fit, options));
  out.push_back(FitFigure(fit, options));
  for (auto& f : RaceFigures(fit.model, FitLabel(fit), options)) out.push_back(std::move(f));
  return out;
}

}  // namespace swimfit
