#include "swimfit/planning/compare_splits.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "swimfit/control/aerobic.hpp"
#include "swimfit/core/error.hpp"

namespace swimfit {
namespace {

constexpr const char* kNoDiveNoTurns = "the model has no dive and no turns";

// The record's splits with the finish (so that the last lap is compared,
// unless the file already ends with it), where they fall, and the pool.
struct PlacedSplits {
  std::vector<double> real;       // cumulative (s)
  std::vector<double> distances;  // m, the finish included
  Pool pool;
  double every_m = 0.0;
};

PlacedSplits PlaceSplits(const Record& record, const std::string& file,
                         const std::optional<Pool>& pool) {
  if (record.splits_s.empty()) {
    throw Error(ErrorKind::kRecords, file, record.line,
                fmt::format("the {:g} m record has no splits to compare", record.distance_m));
  }
  PlacedSplits out;
  out.pool = pool ? *pool : PoolOfRecord(record).value_or(*ParsePool("50m"));
  const double D = record.distance_m;
  out.real = record.splits_s;
  if (std::fabs(out.real.back() - record.time_s) > 1e-9) out.real.push_back(record.time_s);
  const double n = static_cast<double>(out.real.size());
  // Evenly spaced: every 50 (pool unit) as official results give them, every
  // length, every 25 (race analysis) or every 100; any whole number of 25s
  // or of lengths. Any other spacing is a missing split or a last split that
  // is not the final time, and placing it would move every split.
  const double fifty = 50.0 * out.pool.unit_m, quarter = 25.0 * out.pool.unit_m;
  out.every_m = D / n;
  for (const double step : {fifty, out.pool.length_m, quarter}) {
    if (std::fabs(n * step - D) <= 1e-9 * D) out.every_m = step;  // exactly, as given
  }
  const auto whole = [&](double step) {
    const double k = out.every_m / step;
    return k >= 1.0 - 1e-9 && std::fabs(k - std::round(k)) <= 1e-9 * k;
  };
  if (whole(quarter) || whole(out.pool.length_m)) {
    out.distances = SplitDistances(D, out.every_m);
    if (out.distances.size() == out.real.size()) return out;
  }
  const double unit = out.pool.unit_m;
  const std::size_t given = record.splits_s.size();
  throw Error(
      ErrorKind::kRecords, file, record.line,
      fmt::format("{} split{}{} on the {:g} {unit} race fall every {:g} {unit}: splits "
                  "fall every 25 or 50 {unit}, every length or every 100 {unit} (is a "
                  "split missing, or is the last one not the final time?)",
                  given, given == 1 ? "" : "s", out.real.size() > given ? " and the finish" : "",
                  D / unit, out.every_m / unit, fmt::arg("unit", out.pool.unit)));
}

// The rows and the errors, from the model's cumulative times at the splits
// (model[i] at placed.distances[i], the last the finish).
void Compare(const PlacedSplits& placed, const std::vector<double>& model, double model_time,
             SplitComparison& out) {
  const Record& record = out.record;
  out.pool = placed.pool;
  out.split_every_m = placed.every_m;
  out.model_time = model_time;
  const double n = static_cast<double>(model.size());
  const double scale = record.time_s / model_time;
  double previous_real = 0.0, previous_model = 0.0, previous_scaled = 0.0;
  double sum_sq = 0.0, sum_sq_shape = 0.0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    SplitComparisonRow row;
    row.distance_m = placed.distances[i];
    row.distance_in_unit = placed.distances[i] / placed.pool.unit_m;
    row.real_time = placed.real[i];
    row.model_time = model[i];
    row.real_interval = placed.real[i] - previous_real;
    row.model_interval = model[i] - previous_model;
    row.level_error = row.model_time - row.real_time;
    row.scaled_model_time = row.model_time * scale;
    row.shape_error = row.scaled_model_time - row.real_time;
    const double scaled_interval = row.scaled_model_time - previous_scaled;
    sum_sq += std::pow(row.model_interval - row.real_interval, 2);
    sum_sq_shape += std::pow(scaled_interval - row.real_interval, 2);
    out.max_abs_level_error = std::max(out.max_abs_level_error, std::fabs(row.level_error));
    out.max_abs_shape_error = std::max(out.max_abs_shape_error, std::fabs(row.shape_error));
    previous_real = placed.real[i];
    previous_model = model[i];
    previous_scaled = row.scaled_model_time;
    out.rows.push_back(row);
  }
  out.final_error = model_time - record.time_s;
  out.rms_interval_error = std::sqrt(sum_sq / n);
  out.rms_shape_interval_error = std::sqrt(sum_sq_shape / n);
}

}  // namespace

std::optional<Pool> PoolOfRecord(const Record& record) {
  if (record.pool.empty()) return std::nullopt;
  return ParsePool(record.pool);
}

std::vector<RaceWithSplits> RacesWithSplits(const RecordSet& races, const std::string& file,
                                            std::optional<double> distance, const Pool& pool) {
  std::vector<RaceWithSplits> out;
  for (const Record& r : races.records) {
    if (r.splits_s.empty()) continue;
    const Pool race_pool = PoolOfRecord(r).value_or(pool);
    if (distance && std::fabs(*distance * race_pool.unit_m - r.distance_m) > 1e-9 * r.distance_m) {
      continue;
    }
    out.push_back({&r, race_pool});
  }
  if (out.empty()) {
    throw Error(ErrorKind::kRecords, file, 0,
                distance ? fmt::format("no record of {:g} {} with splits", *distance, pool.unit)
                         : std::string("no record has splits (column `splits`)"));
  }
  return out;
}

RaceSplitComparison CompareSplits(const ModelParameters& p, const Record& record,
                                  const std::string& file, const std::optional<Pool>& pool,
                                  const PlanOptions& options) {
  const PlacedSplits placed = PlaceSplits(record, file, pool);
  RaceSplitComparison out;
  out.record = record;
  out.plan = MinimumTimePlan(p, record.distance_m, placed.pool, options);
  const std::vector<Split> model =
      SplitsAt(out.plan.solution.arcs, p.a, p.b, placed.distances, placed.pool.unit_m);
  std::vector<double> times;
  for (const Split& s : model) times.push_back(s.time);
  out.model_note =
      "The model has no dive start, no turns and no underwater phase: its first length starts "
      "from rest at the wall.";
  out.model_brief = kNoDiveNoTurns;
  Compare(placed, times, out.plan.time, out);
  return out;
}

AerobicSplitComparison CompareAerobicSplits(const AerobicParameters& p, const Record& record,
                                            const std::string& file,
                                            const std::optional<Pool>& pool,
                                            std::optional<double> turn_gain,
                                            const std::optional<RaceStart>& start) {
  const PlacedSplits placed = PlaceSplits(record, file, pool);
  AerobicSplitComparison out;
  out.record = record;
  const double D = record.distance_m;
  try {
    out.plan = PlanAerobicRace(p, D / placed.pool.unit_m, placed.pool, turn_gain, start);
  } catch (const SlowerThanAnySwimmer& e) {
    throw Error(ErrorKind::kInfeasible, file, record.line,
                fmt::format("the fit's model for the {:g} m race in a {} pool: {}", D,
                            placed.pool.name, e.what()));
  } catch (const std::invalid_argument& e) {
    throw Error(ErrorKind::kRecords, file, record.line,
                fmt::format("the {:g} m race in a {} pool: {}", D, placed.pool.name, e.what()));
  }
  const RaceGeometry geometry = GeometryOf(out.plan);
  std::vector<double> times;
  for (std::size_t i = 0; i < placed.distances.size(); ++i) {
    const bool finish = i + 1 == placed.distances.size();
    double t = 0.0;
    try {
      t = finish ? out.plan.predicted_time
                 : RaceTimeAtDistance(p, geometry, D, out.plan.optimum, placed.distances[i]);
    } catch (const std::invalid_argument& e) {
      throw Error(ErrorKind::kRecords, file, record.line,
                  fmt::format("the split at {:g} m: {}", placed.distances[i], e.what()));
    }
    times.push_back(t);
  }
  out.model_brief = !turn_gain ? kNoDiveNoTurns
                    : !start   ? "the model turns at every wall, from rest"
                               : "the model dives and turns at every wall";
  if (!turn_gain) {
    out.model_note =
        "The model has no dive start and no turns: its race starts from rest at the wall.";
  } else if (!start) {
    out.model_note = fmt::format(
        "The model turns at every wall ({:g} m gained a push-off) but has no dive: its race "
        "starts from rest at the wall.",
        *turn_gain);
  } else {
    out.model_note = fmt::format(
        "The model turns at every wall ({:g} m gained a push-off) and dives: {:g} m in {:.2f} s, "
        "taking over at {:.2f} m/s.",
        *turn_gain, start->distance, start->time, start->speed);
  }
  Compare(placed, times, out.plan.predicted_time, out);
  return out;
}

}  // namespace swimfit
