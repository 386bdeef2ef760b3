// What a record set must hold for a fit to mean anything, beyond what the
// record reader checks line by line: one stroke, and one pool where the model
// has no turns. Both fits run these checks.
#ifndef SWIMFIT_CALIBRATION_RECORD_CHECKS_HPP_
#define SWIMFIT_CALIBRATION_RECORD_CHECKS_HPP_

#include <optional>
#include <vector>

#include "swimfit/calibration/fit_warning.hpp"
#include "swimfit/io/records.hpp"

namespace swimfit {

// Throws Error(kRecords, path, line) at the first record whose stroke differs
// from an earlier one's (case-insensitive; an empty stroke is unknown and
// matches any), and, unless `turns` (a model that turns at each record's own
// pool's walls), at the first whose pool differs from an earlier one's: to a
// model without turns a 25 m and a 50 m pool time are different races.
void RequireOneStrokeAndPool(const RecordSet& records, bool turns);

// The records' mean speeds against each other, each record against the next
// shorter one in the same pool (an unnamed pool matches any):
//   record-faster-than-shorter      faster per metre than a shorter record;
//   record-much-slower-than-shorter more than kSpeedDropLimit slower per metre
//                                   than the next shorter record (real bests
//                                   drop 3-12 % a step; a 200 m typed as
//                                   5:27.9 for 1:47.9 drops 59 %).
inline constexpr double kSpeedDropLimit = 0.25;
std::vector<FitWarning> SpeedOrderWarnings(const RecordSet& records);

// stroke-not-freestyle: the records name a stroke other than freestyle, and
// the drag coefficient a (0.32 /m, Kolmogorov & Duplishcheva 1992) is a
// freestyle value. Nothing for freestyle or an unnamed stroke.
std::optional<FitWarning> StrokeWarning(const RecordSet& records, double a);

// columns-ignored: the record file had columns the reader does not know, or
// unnamed ones (RecordSet::ignored_columns), so that what it left out is
// said, not only skipped.
std::optional<FitWarning> IgnoredColumnsWarning(const RecordSet& records);

}  // namespace swimfit

#endif  // SWIMFIT_CALIBRATION_RECORD_CHECKS_HPP_
