#include "swimfit/planning/compare_splits.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "swimfit/core/error.hpp"

namespace swimfit {

std::optional<Pool> PoolOfRecord(const Record& record) {
  if (record.pool.empty()) return std::nullopt;
  return ParsePool(record.pool);
}

RaceSplitComparison CompareSplits(const ModelParameters& p, const Record& record,
                                  const std::string& file, const std::optional<Pool>& pool,
                                  const PlanOptions& options) {
  if (record.splits_s.empty()) {
    throw Error(ErrorKind::kRecords, file, record.line,
                fmt::format("the {:g} m record has no splits to compare", record.distance_m));
  }
  RaceSplitComparison out;
  out.record = record;
  out.pool = pool ? *pool : PoolOfRecord(record).value_or(*ParsePool("50m"));
  const double D = record.distance_m;
  std::vector<double> real = record.splits_s;
  // The finish is a split too (so the last lap is compared) unless the file
  // already ends with it.
  if (std::fabs(real.back() - record.time_s) > 1e-9) real.push_back(record.time_s);
  const double n = static_cast<double>(real.size());
  // Splits every 50 (pool unit) when they fit the race that way, as official
  // results give them; otherwise evenly over the race.
  const double fifty = 50.0 * out.pool.unit_m;
  if (std::fabs(n * fifty - D) <= 1e-9 * D) {
    out.split_every_m = fifty;
  } else {
    out.split_every_m = D / n;
  }
  out.plan = MinimumTimePlan(p, D, out.pool, options);
  const std::vector<Split> model = SplitsAt(out.plan.solution.arcs, p.a, p.b,
                                            SplitDistances(D, out.split_every_m), out.pool.unit_m);
  if (model.size() != real.size()) {
    throw Error(ErrorKind::kRecords, file, record.line,
                fmt::format("{} splits cannot be placed evenly on the {:g} m race",
                            record.splits_s.size(), D));
  }
  const double scale = record.time_s / out.plan.time;
  double previous_real = 0.0, previous_scaled = 0.0;
  double sum_sq = 0.0, sum_sq_shape = 0.0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    SplitComparisonRow row;
    row.distance_m = model[i].distance_m;
    row.distance_in_unit = model[i].distance_in_unit;
    row.real_time = real[i];
    row.model_time = model[i].time;
    row.real_interval = real[i] - previous_real;
    row.model_interval = model[i].interval;
    row.level_error = row.model_time - row.real_time;
    row.scaled_model_time = row.model_time * scale;
    row.shape_error = row.scaled_model_time - row.real_time;
    const double scaled_interval = row.scaled_model_time - previous_scaled;
    sum_sq += std::pow(row.model_interval - row.real_interval, 2);
    sum_sq_shape += std::pow(scaled_interval - row.real_interval, 2);
    out.max_abs_level_error = std::max(out.max_abs_level_error, std::fabs(row.level_error));
    out.max_abs_shape_error = std::max(out.max_abs_shape_error, std::fabs(row.shape_error));
    previous_real = real[i];
    previous_scaled = row.scaled_model_time;
    out.rows.push_back(row);
  }
  out.final_error = out.plan.time - record.time_s;
  out.rms_interval_error = std::sqrt(sum_sq / n);
  out.rms_shape_interval_error = std::sqrt(sum_sq_shape / n);
  return out;
}

}  // namespace swimfit
