#include "swimfit/planning/simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "swimfit/core/error.hpp"
#include "swimfit/core/input_file.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/record_rows.hpp"

namespace swimfit {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A profile that has not finished after this many optimal race times never
// will in any useful sense (a glide covers only ln(1 + a*V0*t)/a).
constexpr double kHorizonFactor = 100.0;

[[noreturn]] void Fail(const std::string& file, int line, const std::string& reason) {
  throw Error(ErrorKind::kProfile, file, line, reason);
}

// A number, all of the field (blanks around it allowed), finite.
double ParseNumber(std::string_view field, const std::string& file, int line, const char* what) {
  const std::string_view t = TrimBlanks(field);
  const std::optional<double> v = ParseFiniteNumber(t);
  if (!v) Fail(file, line, fmt::format("{} '{}' is not a number", what, ToPrintableLine(t)));
  return *v;
}

// The shape of a named strategy as a speed law with one free speed V1: the
// first target; the second half's target is ratio * V1.
std::vector<SpeedTarget> ShapeTargets(double V1, double ratio, double distance_m) {
  if (ratio == 1.0) return {{0.0, V1}};
  return {{0.0, V1}, {0.5 * distance_m, ratio * V1}};
}

double ShapeRatio(const Strategy& s) {
  switch (s.kind) {
    case StrategyKind::kNegativeSplit:
      return BackHalfSpeedRatio(true, s.split_percent);
    case StrategyKind::kPositiveSplit:
      return BackHalfSpeedRatio(false, s.split_percent);
    default:
      return 1.0;
  }
}

// Solves f(V1) = 0 for an increasing f on [lo, hi] with f(lo) < 0 < f(hi).
template <typename F>
double SolveSpeed(F f, double lo, double hi) {
  std::uintmax_t max_iter = 200;
  const auto [x_lo, x_hi] = boost::math::tools::toms748_solve(
      f, lo, hi, f(lo), f(hi), boost::math::tools::eps_tolerance<double>(52), max_iter);
  return 0.5 * (x_lo + x_hi);
}

// u at time t of a run: the control of the last switch at or before t.
double ControlAt(const PacingRun& run, double t) {
  double u = run.events.empty() ? 0.0 : run.events.front().u;
  for (const auto& e : run.events) {
    if (e.state.t <= t) u = e.u;
  }
  return u;
}

}  // namespace

double BackHalfSpeedRatio(bool negative_split, double percent) {
  return negative_split ? 1.0 + percent / 100.0 : 1.0 - percent / 100.0;
}

std::optional<StrategyKind> ParseStrategyKind(std::string_view text) {
  const std::string t = AsciiLower(TrimBlanks(text));
  if (t == "all-out" || t == "allout") return StrategyKind::kAllOut;
  if (t == "even" || t == "even-pace") return StrategyKind::kEvenPace;
  if (t == "negative-split") return StrategyKind::kNegativeSplit;
  if (t == "positive-split") return StrategyKind::kPositiveSplit;
  if (t == "profile") return StrategyKind::kTimeProfile;
  return std::nullopt;
}

std::string StrategyName(StrategyKind kind) {
  switch (kind) {
    case StrategyKind::kAllOut:
      return "all-out";
    case StrategyKind::kEvenPace:
      return "even";
    case StrategyKind::kNegativeSplit:
      return "negative-split";
    case StrategyKind::kPositiveSplit:
      return "positive-split";
    case StrategyKind::kTimeProfile:
      return "profile (t -> u)";
    case StrategyKind::kSpeedProfile:
      return "profile (distance -> speed)";
  }
  return "?";
}

Strategy ParseProfile(std::string_view text, const std::string& path) {
  Strategy s;
  s.source = path;
  bool have_header = false;
  bool by_time = true;
  std::vector<std::pair<double, double>> rows;
  std::vector<int> row_lines;
  // The record files' CSV layer (libcsv, RFC 4180): a BOM, any line ends,
  // quoted fields and comment lines are read as they are in records.
  std::vector<CsvRow> csv;
  try {
    CsvRowSplitter splitter(path);
    text = StripByteOrderMark(text);
    std::size_t pos = 0;
    for (std::string_view l; !(l = NextPhysicalLine(text, &pos)).empty();) {
      splitter.FeedLine(l, &csv);
    }
    splitter.Finish(&csv);
  } catch (const Error& e) {
    Fail(path, e.line(), e.reason());
  }
  for (const CsvRow& row : csv) {
    const int line = row.line;
    const std::vector<std::string>& fields = row.fields;
    if (!have_header) {
      std::string shown;
      for (std::size_t i = 0; i < fields.size(); ++i) shown += (i ? "," : "") + fields[i];
      shown = ToPrintableLine(shown);
      if (fields.size() != 2) {
        Fail(path, line,
             "the header must be 't,u' (time -> force) or 'distance_m,speed' (distance -> "
             "target speed), got '" +
                 shown + "'");
      }
      const std::string c0 = AsciiLower(TrimBlanks(fields[0]));
      const std::string c1 = AsciiLower(TrimBlanks(fields[1]));
      if ((c0 == "t" || c0 == "time" || c0 == "t_s") && c1 == "u") {
        by_time = true;
      } else if ((c0 == "distance_m" || c0 == "distance") &&
                 (c1 == "speed" || c1 == "speed_mps" || c1 == "v")) {
        by_time = false;
      } else {
        Fail(path, line,
             "unknown header '" + shown +
                 "': want 't,u' (time -> force) or 'distance_m,speed' (distance -> target speed)");
      }
      have_header = true;
      continue;
    }
    if (fields.size() != 2) {
      Fail(path, line, fmt::format("expected 2 fields, got {}", fields.size()));
    }
    const double x = ParseNumber(fields[0], path, line, by_time ? "time" : "distance");
    const double y = ParseNumber(fields[1], path, line, by_time ? "u" : "speed");
    if (rows.empty() && x != 0.0) {
      Fail(path, line,
           fmt::format("the first row must be at {} = 0, not {}", by_time ? "t" : "distance", x));
    }
    if (!rows.empty() && !(x > rows.back().first)) {
      Fail(path, line,
           fmt::format("{} {} is {} the previous row's {} (line {}): rows must be sorted by "
                       "strictly increasing {}",
                       by_time ? "time" : "distance", x,
                       x == rows.back().first ? "a duplicate of" : "before", rows.back().first,
                       row_lines.back(), by_time ? "time" : "distance"));
    }
    if (by_time && !(y >= 0.0 && y <= 1.0)) {
      Fail(path, line,
           fmt::format("u = {} is outside [0, 1] (u is the force as a fraction of "
                       "the maximal force b)",
                       y));
    }
    if (!by_time && !(y >= 0.0)) {
      Fail(path, line, fmt::format("target speed {} m/s is negative", y));
    }
    rows.emplace_back(x, y);
    row_lines.push_back(line);
  }
  if (!have_header) Fail(path, 0, "empty profile: no header and no rows");
  if (rows.empty()) Fail(path, 0, "the profile has a header but no rows");
  if (by_time) {
    s.kind = StrategyKind::kTimeProfile;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      s.time_profile.push_back({i + 1 < rows.size() ? rows[i + 1].first : kInf, rows[i].second});
    }
  } else {
    s.kind = StrategyKind::kSpeedProfile;
    for (const auto& [d, v] : rows) s.speed_profile.push_back({d, v});
  }
  return s;
}

Strategy ReadProfile(const std::string& path) {
  return ParseProfile(ReadInputFile(path, ErrorKind::kProfile), path);
}

IdealPace SwimSpeedTargets(const ModelParameters& p, const std::vector<SpeedTarget>& targets,
                           double distance_m) {
  const double a = p.a, b = p.b;
  IdealPace out;
  double V = 0.0, x = 0.0;
  for (std::size_t i = 0; i < targets.size() && x < distance_m; ++i) {
    const double to =
        i + 1 < targets.size() ? std::min(targets[i + 1].from_distance, distance_m) : distance_m;
    const double Vt = targets[i].speed;
    double remaining = to - x;
    if (remaining <= 0.0) continue;
    if (V < Vt) {  // full thrust up to Vt (eq. 28 from V)
      const double tau = FullThrustDurationToSpeed(a, b, V, Vt);
      const ArcEnd<double> up = FullThrust(a, b, V, tau);
      if (up.D >= remaining) {
        const double tau_d = FullThrustDurationToDistance(a, b, V, remaining);
        const ArcEnd<double> part = FullThrust(a, b, V, tau_d);
        out.time += tau_d;
        out.energy += part.E;
        V = part.V;
        x = to;
        continue;
      }
      out.time += tau;
      out.energy += up.E;
      x += up.D;
      V = Vt;
    } else if (V > Vt) {  // glide down to Vt (eq. 32, u = 0)
      const double tau = Vt > 0.0 ? GlideDurationToSpeed(a, V, Vt) : kInf;
      const ArcEnd<double> down = Glide(a, V, tau);
      if (!(Vt > 0.0) || down.D >= remaining) {
        const double tau_d = GlideDurationToDistance(a, V, remaining);
        out.time += tau_d;
        V = Glide(a, V, tau_d).V;
        x = to;
        continue;
      }
      out.time += tau;
      x += down.D;
      V = Vt;
    }
    remaining = to - x;
    if (remaining > 0.0) {  // the cruise at Vt, u = a*Vt^2/b (eq. 34)
      if (!(Vt > 0.0)) {
        out.time = kInf;
        return out;
      }
      const double tau = remaining / Vt;
      out.time += tau;
      out.energy += Cruise(a, Vt, tau).E;
      x = to;
    }
  }
  return out;
}

std::optional<double> EvenPaceSpeed(const ModelParameters& p, double distance_m,
                                    double target_time) {
  const double hi = p.Ve() * (1.0 - 1e-12);
  auto f = [&](double V) { return target_time - SwimSpeedTargets(p, {{0.0, V}}, distance_m).time; };
  const double lo = distance_m / target_time;  // time(lo) > D/lo = target
  if (!(lo < hi) || f(hi) < 0.0) return std::nullopt;
  return SolveSpeed(f, lo, hi);
}

Strategy OptimalControlProfile(const RacePlan& plan) {
  Strategy s;
  s.kind = StrategyKind::kTimeProfile;
  s.source = "the optimal plan";
  for (const auto& arc : plan.solution.arcs) {
    if (arc.t_end > arc.t_start) s.time_profile.push_back({arc.t_end, arc.u});
  }
  if (s.time_profile.empty()) s.time_profile.push_back({plan.time, 1.0});
  s.time_profile.back().t_end = kInf;  // the last arc's u holds past the finish
  return s;
}

namespace {

// A pacing law and how the result describes it.
struct StrategyLaw {
  PacingLaw law;
  std::string description;
};

// Even pace and the split shapes: the first half's target speed V1 for the
// target time, or without one the fastest whose energy lasts to the finish.
// "1.6303 m/s, 1:01.34 per 100 m": a target speed and its pace.
std::string TargetSpeed(double V, const Pool& pool) {
  return fmt::format("{:.4f} m/s, {}", V, FormatPacePer100(V, pool.unit_m, pool.unit));
}

StrategyLaw ShapedLaw(const ModelParameters& p, const Strategy& strategy, double D,
                      double optimal_time, const Pool& pool) {
  const std::string& src = strategy.source;
  const double Ve = p.Ve();
  if (!(strategy.split_percent >= 0.0 && strategy.split_percent < 100.0)) {
    Fail(src, 0, fmt::format("split percentage {} is outside [0, 100)", strategy.split_percent));
  }
  const double ratio = ShapeRatio(strategy);
  const double hi = Ve * (1.0 - 1e-9) / std::max(1.0, ratio);
  double V1 = 0.0;
  std::string aim;
  if (strategy.target_time) {
    const double T = *strategy.target_time;
    if (!(std::isfinite(T) && T > 0.0)) {
      Fail(src, 0, fmt::format("target time {} s is not positive and finite", T));
    }
    if (T < optimal_time) {
      Fail(src, 0,
           fmt::format("target time {:.2f} s for {:.6g} m cannot be reached: the optimal "
                       "plan needs {:.2f} s and no pacing is faster",
                       T, D, optimal_time));
    }
    auto f = [&](double V) { return T - SwimSpeedTargets(p, ShapeTargets(V, ratio, D), D).time; };
    const double lo = D / (T * std::max(1.0, ratio));
    if (!(lo < hi) || f(hi) < 0.0) {
      Fail(src, 0,
           fmt::format("target time {:.2f} s cannot be reached with this pacing: "
                       "it would need a speed at or above Ve = {:.4f} m/s",
                       T, Ve));
    }
    V1 = SolveSpeed(f, lo, hi);
    aim = fmt::format("target {:.2f} s", T);
  } else {
    // The fastest pace of this shape whose energy lasts to the finish.
    auto g = [&](double V) {
      return SwimSpeedTargets(p, ShapeTargets(V, ratio, D), D).energy - p.E0;
    };
    const double spare = -g(hi);
    if (spare >= 0.0) {
      // The energy lasts even with the faster half at the terminal speed: a
      // sprint. No target can go above Ve, so the store is not used up.
      V1 = hi;
      aim = fmt::format(
          "capped: the {} target is held just under the terminal speed Ve = {:.4f} m/s, the "
          "fastest any target can be, and {:.2f} J/kg are left at the finish",
          ratio > 1.0   ? "second half's"
          : ratio < 1.0 ? "first half's"
                        : "pace's",
          Ve, spare);
    } else {
      V1 = SolveSpeed(g, 1e-6 * hi, hi);
      aim = "fastest pace whose energy lasts to the finish";
    }
  }
  StrategyLaw out;
  out.law.speed_targets = ShapeTargets(V1, ratio, D);
  if (ratio == 1.0) {
    out.description = fmt::format("even pace at {} ({})", TargetSpeed(V1, pool), aim);
  } else {
    out.description =
        fmt::format("{} {:g}%: {}, then {} from {:g} {} ({})", StrategyName(strategy.kind),
                    strategy.split_percent, TargetSpeed(V1, pool), TargetSpeed(ratio * V1, pool),
                    0.5 * D / pool.unit_m, pool.unit, aim);
  }
  return out;
}

StrategyLaw LawOf(const ModelParameters& p, const Strategy& strategy, double D, double optimal_time,
                  const Pool& pool) {
  const std::string& src = strategy.source;
  StrategyLaw out;
  switch (strategy.kind) {
    case StrategyKind::kAllOut:
      // u = 1 throughout; the pacing sets u = 0 once E = 0.
      out.law.time_pieces = {{kInf, 1.0}};
      out.description = "all-out: full thrust until the energy runs out, then glide";
      break;
    case StrategyKind::kTimeProfile:
      out.law.time_pieces = strategy.time_profile;
      out.description =
          fmt::format("profile {} (t -> u, {} rows)", src, out.law.time_pieces.size());
      break;
    case StrategyKind::kSpeedProfile:
      for (const auto& t : strategy.speed_profile) {
        if (!(t.speed < p.Ve())) {
          Fail(src, 0,
               fmt::format("target speed {} m/s from {} m cannot be reached: it is not below the "
                           "terminal speed Ve = {:.4f} m/s",
                           t.speed, t.from_distance, p.Ve()));
        }
      }
      out.law.speed_targets = strategy.speed_profile;
      out.description = fmt::format("profile {} (distance -> target speed, {} rows)", src,
                                    out.law.speed_targets.size());
      break;
    case StrategyKind::kEvenPace:
    case StrategyKind::kNegativeSplit:
    case StrategyKind::kPositiveSplit:
      out = ShapedLaw(p, strategy, D, optimal_time, pool);
      break;
  }
  return out;
}

// Every lap and every 50 (in the pool's unit), once each, in order.
std::vector<double> CrossingDistances(double D, const Pool& pool) {
  std::vector<double> crossings = SplitDistances(D, pool.length_m);
  const std::vector<double> fifties = SplitDistances(D, 50.0 * pool.unit_m);
  crossings.insert(crossings.end(), fifties.begin(), fifties.end());
  std::sort(crossings.begin(), crossings.end());
  crossings.erase(std::unique(crossings.begin(), crossings.end(),
                              [](double x, double y) { return std::fabs(x - y) < 1e-9; }),
                  crossings.end());
  return crossings;
}

// The splits every `every` metres, from the run's crossings.
std::vector<Split> SplitsOf(const PacingRun& run, double D, double every, double unit_m) {
  std::vector<Split> out;
  double previous = 0.0;
  for (const double d : SplitDistances(D, every)) {
    for (const auto& c : run.crossings) {
      if (std::fabs(c.D - d) <= 1e-9 * std::max(1.0, d)) {
        out.push_back({d, d / unit_m, c.t, c.t - previous, c.V});
        previous = c.t;
        break;
      }
    }
  }
  return out;
}

// The trajectory every `resolution` seconds: a second run, now that its
// length is known, with the samples (CVODES dense output, no restarts at the
// samples).
std::vector<TrajectorySample> SampleTrajectory(const ModelParameters& p, const PacingLaw& law,
                                               const PacingRun& run, double stop_distance,
                                               double horizon, double resolution,
                                               const CvodesOptions& cvodes) {
  const IntegratedState& end = run.final_state;
  CheckTrajectorySamples(end.t, resolution);
  std::vector<double> times;
  for (std::size_t i = 0; static_cast<double>(i) * resolution < end.t; ++i) {
    times.push_back(static_cast<double>(i) * resolution);
  }
  const PacingRun sampled =
      SimulatePacing(p.a, p.b, p.E0, law, stop_distance, horizon, times, {}, cvodes);
  std::vector<TrajectorySample> out;
  for (const auto& s : sampled.samples) {
    if (s.t >= end.t) break;
    out.push_back({s.t, s.D, s.V, ControlAt(run, s.t), s.E});
  }
  out.push_back({end.t, end.D, end.V, ControlAt(run, end.t), end.E});
  return out;
}

}  // namespace

SimulationResult Simulate(const ModelParameters& p, const Strategy& strategy,
                          const SimulationOptions& options) {
  ValidateParameters(p);
  const double D = options.distance_m;
  if (!(std::isfinite(D) && D > 0.0)) {
    throw Error(ErrorKind::kUsage, "", 0,
                fmt::format("race distance {} m is not positive and finite", D));
  }
  if (options.time_limit && !(std::isfinite(*options.time_limit) && *options.time_limit > 0.0)) {
    throw Error(ErrorKind::kUsage, "", 0,
                fmt::format("time limit {} s is not positive and finite", *options.time_limit));
  }
  SimulationResult r;
  r.strategy = strategy;
  r.optimal_time = MinimumRaceTime(p, D);
  const std::string& src = strategy.source;
  const StrategyLaw strategy_law = LawOf(p, strategy, D, r.optimal_time, options.pool);
  const PacingLaw& law = strategy_law.law;
  r.description = strategy_law.description;
  r.targets = law.speed_targets;

  const bool time_mode = options.time_limit.has_value();
  // A target time far beyond the optimum is still a finish to wait for.
  const double horizon = time_mode ? *options.time_limit
                                   : std::max(kHorizonFactor * r.optimal_time,
                                              2.0 * strategy.target_time.value_or(0.0));
  const double stop_distance = time_mode ? kInf : D;
  const std::vector<double> crossings =
      time_mode ? std::vector<double>{} : CrossingDistances(D, options.pool);
  try {
    r.run =
        SimulatePacing(p.a, p.b, p.E0, law, stop_distance, horizon, {}, crossings, options.cvodes);
  } catch (const std::invalid_argument& e) {
    Fail(src, 0, e.what());
  }
  if (strategy.kind == StrategyKind::kAllOut && !r.run.events.empty()) {
    r.run.events.front().what = "full thrust (all-out)";
  }
  const IntegratedState& end = r.run.final_state;
  if (!time_mode && !r.run.reached_distance) {
    Fail(src, 0,
         fmt::format("this pacing does not finish {:.6g} m: after {:.0f} s ({:.3g} times the "
                     "optimal {:.2f} s) it has covered {:.2f} m{}",
                     D, horizon, horizon / r.optimal_time, r.optimal_time, end.D,
                     r.run.exhausted
                         ? fmt::format(" (energy ran out at {:.2f} m)", r.run.exhausted->D)
                         : std::string()));
  }
  if (options.resolution > 0.0 && std::isfinite(options.resolution)) {
    r.trajectory =
        SampleTrajectory(p, law, r.run, stop_distance, horizon, options.resolution, options.cvodes);
  }

  r.finished = r.run.reached_distance;
  r.distance_reached = end.D;
  r.energy_left = std::max(0.0, end.E);
  if (r.run.exhausted) {
    r.energy_ran_out = true;
    r.exhaustion_time = r.run.exhausted->t;
    r.exhaustion_distance = r.run.exhausted->D;
  }
  if (time_mode) {
    r.seconds_lost = *options.time_limit - MinimumRaceTime(p, std::max(end.D, 1e-9));
    r.metres_short = MaximumDistance(p, *options.time_limit) - end.D;
  } else {
    r.finish_time = end.t;
    r.seconds_lost = r.finish_time - r.optimal_time;
    r.lap_splits = SplitsOf(r.run, D, options.pool.length_m, options.pool.unit_m);
    r.fifty_splits = SplitsOf(r.run, D, 50.0 * options.pool.unit_m, options.pool.unit_m);
  }
  return r;
}

}  // namespace swimfit
