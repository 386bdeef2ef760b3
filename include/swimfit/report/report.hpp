// What a fit prints: the readable report, the JSON document, and the
// comparisons with expected (regression) and published (paper) values.
#ifndef SWIMFIT_REPORT_REPORT_HPP_
#define SWIMFIT_REPORT_REPORT_HPP_

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "swimfit/calibration/calibrate.hpp"

namespace swimfit {

// One [expected] value against the fit: CI regression.
struct RegressionRow {
  std::string name;
  double expected = 0.0;
  double tolerance = 0.0;
  double actual = 0.0;
  // Log relative error, as in Ceres' examples/nist.cc: the number of correct
  // significant digits, capped at 15 (exact).
  double correct_digits = 0.0;
  bool pass = false;
  bool known = true;   // false: the name is not a quantity the fit produces
  int line = 0;        // of the name in the spec
  std::string reason;  // for a failure: what moved, or that the name is unknown
};

// One [published] value against the fit, at the printed precision.
struct PublishedRow {
  std::string name;
  double printed = 0.0;
  int decimals = 2;
  double computed = 0.0;
  bool matches = false;  // |computed - printed| <= 0.5*10^-decimals
  bool known = true;     // the name is one FitQuantities() produces
  std::string note;      // from the spec
  // Where the computed value misses: the replays under which it matches
  // ("with b = 1.7974 = a*Ve^2, Ve rounded to 2.37 as printed").
  std::string replay;
};

struct Comparisons {
  std::vector<RegressionRow> regression;
  std::optional<std::string> expected_structure_failure;  // set when it differs
  std::vector<PublishedRow> published;
  // FitQuantities of the fit, in its order: what the regression compares
  // and the JSON prints, computed once for both.
  std::vector<std::pair<std::string, double>> quantities;
  bool regression_passed() const;
};

Comparisons CompareWithSpec(const FitResult& result);

// What the report says under stage 2's winner, none when all is well: the
// local minima of the cost when there are several, a local solve the global
// scan corrected, a minimum the scan could not certify, and, for the time
// residual on the upper bound, the records whose time stops depending on E0.
std::vector<std::string> Stage2Notes(const FitResult& result);

// When the paper's grid method lands more than one step from the continuous
// fit: a sentence with both E0 and both costs.
std::optional<std::string> GridDisagreement(const FitResult& result);

// The readable report (stdout by default).
std::string FormatReport(const FitResult& result, const Comparisons& comparisons);

// One JSON document: model, E0_interval, structure, critical_time,
// standard_errors, solver, records (with plans), candidates, grid,
// comparisons (CompareWithSpec of the same fit, whose quantities it
// prints; FitQuantities of the fit when they are empty). SI units.
std::string FormatJson(const FitResult& result, const Comparisons& comparisons);

// The records against the fit, for a spreadsheet: one header row with
// units, a row per record (distance_m, time_s, stage, predicted_distance_m,
// distance_error_pct, predicted_time_s, time_error_pct, structure), at the
// report's precision.
std::string RecordsCsv(const FitResult& result);

// The stage-2 candidates table, as the report prints it, for a spreadsheet:
// candidate,E0_jpkg,E0_bound (lower, upper or empty),cost,best (1 for the
// winner) and one column per stage-2 record, structure_at_<d>m, with what
// the candidate is there.
std::string CandidatesCsv(const FitResult& result);

// A fit's warnings as the JSON lists them: {code, record and line (or
// null), message}.
nlohmann::json WarningsJson(const std::vector<FitWarning>& warnings);

}  // namespace swimfit

#endif  // SWIMFIT_REPORT_REPORT_HPP_
