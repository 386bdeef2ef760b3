// A goal-time split sheet: the target time of a race cut into the times to
// swim at every length and every 50, for `swimfit splits`. The even,
// negative and positive sheets are pace profiles; the optimal sheet is a
// fitted swimmer's own optimal race (planning/aerobic_plan.hpp) scaled to the
// target.
#ifndef SWIMFIT_PLANNING_SPLIT_SHEET_HPP_
#define SWIMFIT_PLANNING_SPLIT_SHEET_HPP_

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "swimfit/planning/aerobic_plan.hpp"
#include "swimfit/planning/plan.hpp"

namespace swimfit {

enum class SplitStrategy { kOptimal, kEven, kNegative, kPositive };

// "optimal", "even", "negative", "positive"; nullopt for anything else.
std::optional<SplitStrategy> ParseSplitStrategy(std::string_view text);
const char* ToString(SplitStrategy strategy);

struct GoalSplit {
  double distance = 0.0;      // in the pool's unit, from the start
  double time = 0.0;          // s, cumulative, to the hundredth
  double lap = 0.0;           // s since the previous split: a difference of cumulative times
  double pace_per_100 = 0.0;  // s per 100 of the pool's unit over this lap
};

struct SplitSheet {
  double distance = 0.0;  // in the pool's unit
  Pool pool;
  double target = 0.0;  // s
  SplitStrategy strategy = SplitStrategy::kEven;
  double percent = 0.0;  // negative and positive: the back half's speed this % above or below
  // The optimal sheet: the fitted model's own time for the race, and whether
  // its race has turns (a turns fit) and a dive (a fitted or given start).
  std::optional<double> model_time;
  bool turns = false;
  bool dive = false;
  std::vector<GoalSplit> lengths;  // every length, the finish included
  std::vector<GoalSplit> fifties;  // every 50, and the finish when it is not on a 50
  // The halves of the race, when it has an even number of lengths.
  std::optional<double> front_half, back_half;
};

// The sheet of a pace profile for `distance` (a positive whole number of
// lengths of `pool`) in `target` seconds. Each half is swum at an even
// speed, the back half's BackHalfSpeedRatio times the front half's (the
// shapes `simulate` swims): `percent` % faster (negative), the same (even)
// or `percent` % slower (positive). Every time is to the hundredth
// and the laps add up to the target. Throws std::invalid_argument for a
// distance that is not a whole number of lengths, a target that is not a
// swimmable time (a mean speed outside kMeanRaceSpeedRange), a percent
// outside kSplitPercentRange, or kOptimal (which needs a fitted model:
// OptimalSplitSheet).
SplitSheet PaceProfileSplitSheet(double distance, const Pool& pool, double target,
                                 SplitStrategy strategy, double percent);

// The rows of a sheet's `lengths` every `every` of the pool's unit (and the
// finish), each lap the difference of the cumulative times to the
// hundredth: a sheet's `fifties` are its lengths every 50.
std::vector<GoalSplit> SplitsEvery(const std::vector<GoalSplit>& lengths, double every);

// Throws std::invalid_argument unless `target` (s) for `distance` (in the
// pool's unit) is a goal some swimmer could swim: a mean speed within
// kMeanRaceSpeedRange (10 s for a 200 m is a typing slip, not a sheet).
void RequireSwimmableTarget(double target, double distance, const Pool& pool);

// The optimal sheet: the plan's optimal race (its splits at every length)
// scaled to `target` (positive; a goal the user gives is checked with
// RequireSwimmableTarget first), the laps in the plan's proportions.
SplitSheet OptimalSplitSheet(const AerobicRacePlan& plan, double target);

// m:ss.hh with the minutes always shown ("0:29.80"): a split sheet's
// cumulative column, which a spreadsheet reads as a time.
std::string SheetClock(double t);

// The sheet as a coach reads it: per length and per 50, cumulative (m:ss.hh)
// and lap, with the pace per 100.
std::string FormatSplitSheet(const SplitSheet& sheet);
// One header row (units in the column names), a row per length and then a
// row per 50: every,distance_<unit>,cumulative_s,lap_s,pace_per_100_s,
// cumulative,lap (the last two as m:ss.hh).
std::string SplitSheetCsv(const SplitSheet& sheet);
// distance, distance_m, pool, target, strategy, percent, model_time, turns,
// dive, front_half, back_half, lengths and fifties: {distance, distance_m,
// time, lap, pace_per_100}.
nlohmann::json SplitSheetJson(const SplitSheet& sheet);

}  // namespace swimfit

#endif  // SWIMFIT_PLANNING_SPLIT_SHEET_HPP_
