// A named warning about a fit, of either model: what a coach should know
// before trusting it. The report and the JSON list them (`warnings`), and
// `fit --strict` turns them into exit code 5.
#ifndef SWIMFIT_CALIBRATION_FIT_WARNING_HPP_
#define SWIMFIT_CALIBRATION_FIT_WARNING_HPP_

#include <string>

namespace swimfit {

struct FitWarning {
  std::string code;     // "record-unreachable", "sigma-not-identified", ...
  std::string record;   // the record it concerns ("400 m"), or empty
  std::string message;  // in words
  int line = 0;         // the record's line in its file, 0 when none
};

}  // namespace swimfit

#endif  // SWIMFIT_CALIBRATION_FIT_WARNING_HPP_
