// What `swimfit fit --model aerobic` prints: the readable report and the
// JSON document of a joint fit of the aerobic model.
#ifndef SWIMFIT_REPORT_AEROBIC_REPORT_HPP_
#define SWIMFIT_REPORT_AEROBIC_REPORT_HPP_

#include <string>

#include "swimfit/calibration/aerobic_fit.hpp"

namespace swimfit {

// The report: parameters with their standard errors and what each means,
// every record against the model, the warnings, and the model's limits.
std::string FormatAerobicReport(const AerobicFitResult& fit, const std::string& records_path);

// One JSON document: model (name "aerobic" or "aerobic-turns", a, b, E0,
// sigma, Ve, steady_speed, and turn_gain_m for the turns model), records_file, records, fit,
// standard_errors, correlations, warnings. SI units.
std::string FormatAerobicJson(const AerobicFitResult& fit, const std::string& records_path);

// The records against the fit, for a spreadsheet: one header row with units,
// a row per record (distance_m, time_s, pool_length_m (empty from rest),
// predicted_time_s, time_error_pct, structure).
std::string AerobicRecordsCsv(const AerobicFitResult& fit);

}  // namespace swimfit

#endif  // SWIMFIT_REPORT_AEROBIC_REPORT_HPP_
