#include "swimfit/calibration/record_checks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string>

#include "swimfit/core/error.hpp"
#include "swimfit/core/text.hpp"

namespace swimfit {
namespace {

// The first record whose field differs from an earlier non-empty one, with
// that earlier one; an empty field is unknown and differs from nothing.
template <typename Field>
std::pair<const Record*, const Record*> FirstDifference(const RecordSet& set, Field field) {
  const Record* first = nullptr;
  for (const Record& r : set.records) {
    const std::string_view v = TrimBlanks(field(r));
    if (v.empty()) continue;
    if (!first) {
      first = &r;
    } else if (!EqualIgnoringAsciiCase(v, TrimBlanks(field(*first)))) {
      return {first, &r};
    }
  }
  return {nullptr, nullptr};
}

}  // namespace

void RequireOneStrokeAndPool(const RecordSet& records, bool turns) {
  const auto [stroke_a, stroke_b] =
      FirstDifference(records, [](const Record& r) -> const std::string& { return r.stroke; });
  if (stroke_b) {
    throw Error(ErrorKind::kRecords, records.path, stroke_b->line,
                fmt::format("the set mixes strokes: '{}' here and '{}' on line {}; the model "
                            "calibrates one stroke at a time",
                            ToPrintableLine(stroke_b->stroke), ToPrintableLine(stroke_a->stroke),
                            stroke_a->line));
  }
  if (turns) return;
  const auto [pool_a, pool_b] =
      FirstDifference(records, [](const Record& r) -> const std::string& { return r.pool; });
  if (pool_b) {
    throw Error(
        ErrorKind::kRecords, records.path, pool_b->line,
        fmt::format("the set mixes pools: '{}' here and '{}' on line {}; a model without "
                    "turns cannot tell a 25 m from a 50 m pool time: fit one pool, or "
                    "--model aerobic-turns, which turns at each record's own walls",
                    ToPrintableLine(pool_b->pool), ToPrintableLine(pool_a->pool), pool_a->line));
  }
}

std::vector<FitWarning> SpeedOrderWarnings(const RecordSet& records) {
  std::vector<FitWarning> out;
  // Compared in place, case-insensitively, without a lower-cased copy of
  // each pool for every pair of records.
  const auto same_pool = [](const Record& x, const Record& y) {
    const std::string_view p = TrimBlanks(x.pool), q = TrimBlanks(y.pool);
    return p.empty() || q.empty() || EqualIgnoringAsciiCase(p, q);
  };
  const auto time = [](const Record& r) { return FormatRaceTime(r.time_s); };
  for (std::size_t i = 0; i < records.records.size(); ++i) {
    const Record& r = records.records[i];
    const double v = r.distance_m / r.time_s;
    const auto label = [&r] { return DistanceLabel(r); };
    // Records are sorted by distance: the shorter ones come first.
    const Record* next_shorter = nullptr;
    for (std::size_t j = 0; j < i; ++j) {
      const Record& s = records.records[j];
      if (!same_pool(r, s) || !(s.distance_m < r.distance_m)) continue;
      next_shorter = &s;
      if (v > (s.distance_m / s.time_s) * (1.0 + 1e-9)) {
        out.push_back(
            {"record-faster-than-shorter", label(),
             fmt::format("{} in {} ({:.3f} m/s) is faster per metre than {} "
                         "in {} ({:.3f} m/s): longer races are slower; check both "
                         "times",
                         label(), time(r), v, DistanceLabel(s), time(s), s.distance_m / s.time_s),
             r.line});
        next_shorter = nullptr;
        break;
      }
    }
    if (next_shorter) {
      const double shorter_v = next_shorter->distance_m / next_shorter->time_s;
      if (v < (1.0 - kSpeedDropLimit) * shorter_v) {
        out.push_back(
            {"record-much-slower-than-shorter", label(),
             fmt::format("{} in {} ({:.3f} m/s) is {:.0f} % slower per metre than {} in "
                         "{} ({:.3f} m/s), where bests drop 3 to 12 %: check the time (m:ss.hh)",
                         label(), time(r), v, 100.0 * (1.0 - v / shorter_v),
                         DistanceLabel(*next_shorter), time(*next_shorter), shorter_v),
             r.line});
      }
    }
  }
  return out;
}

std::optional<FitWarning> StrokeWarning(const RecordSet& records, double a) {
  for (const Record& r : records.records) {
    const std::string stroke = AsciiLower(TrimBlanks(r.stroke));
    if (stroke.empty() || stroke == "freestyle" || stroke == "free") continue;
    return FitWarning{"stroke-not-freestyle", "",
                      fmt::format("the records are {}, and the drag a = {:g} /m is a freestyle "
                                  "value (Kolmogorov & Duplishcheva 1992): give --drag for the "
                                  "stroke, or read b and E0 as freestyle-equivalent",
                                  ToPrintableLine(r.stroke), a),
                      r.line};
  }
  return std::nullopt;
}

std::optional<FitWarning> IgnoredColumnsWarning(const RecordSet& records) {
  if (records.ignored_columns.empty()) return std::nullopt;
  std::string names;
  for (const auto& c : records.ignored_columns) {
    names += (names.empty() ? "'" : ", '") + ToPrintableLine(c) + "'";
  }
  return FitWarning{"columns-ignored", "",
                    fmt::format("the record file's column{} {} {} not read: the reader does not "
                                "know {} (known columns are listed in docs/records.md)",
                                records.ignored_columns.size() == 1 ? "" : "s", names,
                                records.ignored_columns.size() == 1 ? "was" : "were",
                                records.ignored_columns.size() == 1 ? "it" : "them"),
                    0};
}

}  // namespace swimfit
