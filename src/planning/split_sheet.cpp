#include "swimfit/planning/split_sheet.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "swimfit/core/limits.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/planning/simulate.hpp"

namespace swimfit {
namespace {

// The number of lengths of a race; throws unless it is a positive whole number.
int LengthCount(double distance, const Pool& pool) {
  const std::optional<int> n = WholeLengths(distance, pool);
  if (!n) throw std::invalid_argument("the race distance must be a whole number of pool lengths");
  return *n;
}

// The sheet from the exact cumulative times at every length: each time to
// the hundredth (the finish at the target's hundredth), the laps as their
// differences so that they add up to the target, the 50s and the halves.
void FillSheet(const std::vector<double>& cumulative, SplitSheet* sheet) {
  const double length = sheet->pool.length_in_unit();
  const int n = static_cast<int>(cumulative.size());
  double previous = 0.0;
  for (int i = 1; i <= n; ++i) {
    GoalSplit s;
    s.distance = i == n ? sheet->distance : i * length;
    s.time = RoundToHundredth(i == n ? sheet->target : cumulative[static_cast<std::size_t>(i - 1)]);
    s.lap = RoundToHundredth(s.time - previous);
    s.pace_per_100 = 100.0 * s.lap / length;
    previous = s.time;
    sheet->lengths.push_back(s);
  }
  sheet->fifties = SplitsEvery(sheet->lengths, 50.0);
  if (n % 2 == 0) {
    sheet->front_half = sheet->lengths[static_cast<std::size_t>(n / 2 - 1)].time;
    sheet->back_half = RoundToHundredth(sheet->lengths.back().time - *sheet->front_half);
  }
}

}  // namespace

std::string SheetClock(double t) {
  return t < 60.0 ? fmt::format("0:{:05.2f}", t) : FormatRaceTime(t);
}

std::vector<GoalSplit> SplitsEvery(const std::vector<GoalSplit>& lengths, double every) {
  std::vector<GoalSplit> out;
  double previous_time = 0.0, previous_distance = 0.0;
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    const double k = lengths[i].distance / every;
    if (i + 1 != lengths.size() && std::abs(k - std::round(k)) > 1e-9) continue;
    GoalSplit s = lengths[i];
    s.lap = RoundToHundredth(s.time - previous_time);
    s.pace_per_100 = 100.0 * s.lap / (s.distance - previous_distance);
    previous_time = s.time;
    previous_distance = s.distance;
    out.push_back(s);
  }
  return out;
}

void RequireSwimmableTarget(double target, double distance, const Pool& pool) {
  if (!(target > 0.0) || !std::isfinite(target)) {
    throw std::invalid_argument("the target time must be positive");
  }
  const double speed = distance * pool.unit_m / target;
  if (!kMeanRaceSpeedRange.Contains(speed)) {
    throw std::invalid_argument(fmt::format(
        "the target {} for {:g} {} is a mean speed of {:.2f} m/s, outside the {:g} to {:g} m/s "
        "of any race: check the time (m:ss.hh)",
        FormatRaceTime(target), distance, pool.unit, speed, kMeanRaceSpeedRange.lo,
        kMeanRaceSpeedRange.hi));
  }
}

std::optional<SplitStrategy> ParseSplitStrategy(std::string_view text) {
  if (text == "optimal") return SplitStrategy::kOptimal;
  if (text == "even") return SplitStrategy::kEven;
  if (text == "negative") return SplitStrategy::kNegative;
  if (text == "positive") return SplitStrategy::kPositive;
  return std::nullopt;
}

const char* ToString(SplitStrategy strategy) {
  switch (strategy) {
    case SplitStrategy::kOptimal:
      return "optimal";
    case SplitStrategy::kEven:
      return "even";
    case SplitStrategy::kNegative:
      return "negative";
    case SplitStrategy::kPositive:
      return "positive";
  }
  return "even";
}

SplitSheet PaceProfileSplitSheet(double distance, const Pool& pool, double target,
                                 SplitStrategy strategy, double percent) {
  if (strategy == SplitStrategy::kOptimal) {
    throw std::invalid_argument("the optimal split sheet needs a fitted model");
  }
  const int n = LengthCount(distance, pool);
  RequireSwimmableTarget(target, distance, pool);
  const std::string bad = OutOfRange(kSplitPercentRange, percent, "the split difference");
  if (!bad.empty()) throw std::invalid_argument(bad);
  SplitSheet sheet;
  sheet.distance = distance;
  sheet.pool = pool;
  sheet.target = target;
  sheet.strategy = strategy;
  sheet.percent = strategy == SplitStrategy::kEven ? 0.0 : percent;
  // Each half at an even speed, the back half's `ratio` times the front
  // half's, as `simulate` swims them: the front half takes target·ratio/(1 + ratio).
  const double ratio =
      strategy == SplitStrategy::kEven
          ? 1.0
          : BackHalfSpeedRatio(strategy == SplitStrategy::kNegative, sheet.percent);
  const double front = target * ratio / (1.0 + ratio);
  std::vector<double> cumulative;
  for (int i = 1; i <= n; ++i) {
    const double x = static_cast<double>(i) / n;  // fraction of the race
    cumulative.push_back(x <= 0.5 ? 2.0 * x * front : front + 2.0 * (x - 0.5) * (target - front));
  }
  FillSheet(cumulative, &sheet);
  return sheet;
}

SplitSheet OptimalSplitSheet(const AerobicRacePlan& plan, double target) {
  if (!(target > 0.0) || !std::isfinite(target)) {
    throw std::invalid_argument("the target time must be positive");
  }
  SplitSheet sheet;
  sheet.distance = plan.distance;
  sheet.pool = plan.pool;
  sheet.target = target;
  sheet.strategy = SplitStrategy::kOptimal;
  sheet.model_time = plan.predicted_time;
  sheet.turns = plan.turn_gain.has_value();
  sheet.dive = plan.start.has_value();
  const int n = LengthCount(plan.distance, plan.pool);
  // The plan has a split at every length (every 50 in a 50 m pool).
  if (plan.splits.size() != static_cast<std::size_t>(n)) {
    throw std::invalid_argument("the plan has no split at every length");
  }
  std::vector<double> cumulative;
  for (const AerobicSplit& s : plan.splits) {
    cumulative.push_back(s.time * target / plan.predicted_time);
  }
  FillSheet(cumulative, &sheet);
  return sheet;
}

std::string FormatSplitSheet(const SplitSheet& s) {
  const std::string unit = s.pool.unit;
  std::string out = fmt::format("Goal splits: {:g} {} in a {:g} {} pool in {}, ", s.distance, unit,
                                s.pool.length_in_unit(), unit, FormatRaceTime(s.target));
  switch (s.strategy) {
    case SplitStrategy::kEven:
      out += "even pace\n";
      break;
    case SplitStrategy::kNegative:
      out += fmt::format("negative split, the back half's speed {:g} % above the front half's\n",
                         s.percent);
      break;
    case SplitStrategy::kPositive:
      out += fmt::format("positive split, the back half's speed {:g} % below the front half's\n",
                         s.percent);
      break;
    case SplitStrategy::kOptimal:
      out += "the swimmer's optimal race\n";
      break;
  }
  const auto table = [&](const std::vector<GoalSplit>& rows, const std::string& title) {
    std::string t = fmt::format("\n{}\n  {:>10}  {:>10}  {:>8}  {:>8}\n", title, "distance",
                                "cumulative", "split", "per 100");
    for (const GoalSplit& r : rows) {
      t += fmt::format("  {:>7g} {:<2}  {:>10}  {:>8}  {:>8}\n", r.distance, unit,
                       SheetClock(r.time), FormatRaceTime(r.lap), FormatRaceTime(r.pace_per_100));
    }
    return t;
  };
  const bool same = s.lengths.size() == s.fifties.size();
  out +=
      table(s.lengths, same ? fmt::format("Every {:g} {}", s.pool.length_in_unit(), unit)
                            : fmt::format("Every length ({:g} {})", s.pool.length_in_unit(), unit));
  if (!same) out += table(s.fifties, fmt::format("Every 50 {}", unit));
  if (s.front_half && s.back_half) {
    out += fmt::format("\nFront half {}, back half {}.\n", FormatRaceTime(*s.front_half),
                       FormatRaceTime(*s.back_half));
  }
  if (s.strategy == SplitStrategy::kOptimal) {
    const double faster = 100.0 * (*s.model_time - s.target) / *s.model_time;
    out += fmt::format(
        "\nThe fitted model swims this race in {}; the target is {:.1f} % {} than that.\n",
        FormatRaceTime(*s.model_time), std::abs(faster), faster >= 0.0 ? "faster" : "slower");
    if (s.turns && s.dive) {
      out +=
          "The shape is the model's optimal race with its dive and its turns, scaled to the "
          "target.\n";
    } else {
      out += fmt::format(
          "The shape is the model's optimal race {}, scaled to the target.\nIts first lap is "
          "slower than a real race's: fit --model aerobic-turns --fit-start\ngives {}.\n",
          s.turns ? "with its turns but from rest (no dive)"
                  : "from rest with no dive and no turns",
          s.turns ? "it a dive" : "it a dive and turns");
    }
  } else {
    out += s.strategy == SplitStrategy::kEven ? "\nA pace profile: every length at the same pace."
                                              : "\nA pace profile: each half at an even pace.";
    out +=
        " The dive and the turns are not in\nit, so a real first length is faster; with --fit, "
        "--strategy optimal gives the swimmer's own shape.\n";
  }
  return out;
}

std::string SplitSheetCsv(const SplitSheet& s) {
  const std::string unit = s.pool.unit;
  std::string out = fmt::format(
      "every,distance_{},cumulative_s,lap_s,pace_per_100{}_s,cumulative,lap\n", unit, unit);
  const auto rows = [&](const std::vector<GoalSplit>& splits, const char* every) {
    for (const GoalSplit& r : splits) {
      out += fmt::format("{},{:g},{:.2f},{:.2f},{:.2f},{},{}\n", every, r.distance, r.time, r.lap,
                         r.pace_per_100, SheetClock(r.time), FormatRaceTime(r.lap));
    }
  };
  rows(s.lengths, "length");
  rows(s.fifties, "50");
  return out;
}

nlohmann::json SplitSheetJson(const SplitSheet& s) {
  const auto rows = [&](const std::vector<GoalSplit>& splits) {
    nlohmann::json a = nlohmann::json::array();
    for (const GoalSplit& r : splits) {
      a.push_back({{"distance", r.distance},
                   {"distance_m", r.distance * s.pool.unit_m},
                   {"time", r.time},
                   {"lap", r.lap},
                   {"pace_per_100", r.pace_per_100}});
    }
    return a;
  };
  const auto optional = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  return {{"distance", s.distance},
          {"distance_m", s.distance * s.pool.unit_m},
          {"pool", s.pool.name},
          {"target", s.target},
          {"strategy", ToString(s.strategy)},
          {"percent", s.percent},
          {"model_time", optional(s.model_time)},
          {"turns", s.turns},
          {"dive", s.dive},
          {"front_half", optional(s.front_half)},
          {"back_half", optional(s.back_half)},
          {"lengths", rows(s.lengths)},
          {"fifties", rows(s.fifties)}};
}

}  // namespace swimfit
