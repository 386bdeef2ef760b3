#include "swimfit/calibration/record_checks.hpp"

#include <fmt/format.h>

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
    const std::string v = AsciiLower(TrimBlanks(field(r)));
    if (v.empty()) continue;
    if (!first) {
      first = &r;
    } else if (v != AsciiLower(TrimBlanks(field(*first)))) {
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

}  // namespace swimfit
