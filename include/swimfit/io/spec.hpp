// Fit specs: fits/*.toml, what to calibrate on what, and what to expect.
//
// Example (fits/wang2006.toml is the full one):
//
//   name = "wang2006"
//   description = "Wang & Wang (2006), Sydney 2000 men's freestyle"
//   records = "../records/sydney2000_men_freestyle_lcm.csv"  # relative to this file
//
//   [model]
//   a = 0.32                      # drag coefficient (1/m)
//   a_source = "Kolmogorov & Duplishcheva 1992, via Wang & Wang 2006"
//
//   [stage1]                      # fit b under full thrust
//   distances = [50]              # default: the shortest record
//
//   [stage2]                      # fit E0 over the optimal-control distances
//   distances = [100, 200]        # default: every record but stage 1's
//   residual = "relative"         # relative | absolute | time
//   candidates = ["1,0", "1,uc,0"]  # default: the paper's ten
//   grid_step = 1.0               # also run the paper's grid method (J/kg)
//
//   [report]
//   reference_E0 = 176.0          # also evaluate the records at this E0
//   plan_times = [48.30]          # print the optimal plan at these tf (s)
//
//   [expected]                    # CI regression: value and absolute tolerance
//   b = { value = 1.80248, tolerance = 1e-5 }
//   structure = "1,uc,0"
//
//   [published]                   # printed values to compare against
//   Ve = { value = 2.37, decimals = 2, note = "..." }
//
// Quantity names in [expected] and [published] are the ones listed by
// FitQuantities() (calibration/calibrate.hpp) produces.
#ifndef SWIMFIT_IO_SPEC_HPP_
#define SWIMFIT_IO_SPEC_HPP_

#include <optional>
#include <string>
#include <vector>

#include "swimfit/control/structure.hpp"
#include "swimfit/io/residual_kind.hpp"

namespace swimfit {

struct ExpectedValue {
  std::string name;
  double value = 0.0;
  double tolerance = 0.0;  // absolute
  int line = 0;            // where in the spec, for messages
};

struct PublishedValue {
  std::string name;
  double value = 0.0;
  int decimals = 2;  // the printed precision: compare at 0.5*10^-decimals
  std::string note;  // why the computed value may differ, if it does
  int line = 0;
};

struct FitSpec {
  std::string path;  // the spec file itself
  std::string name;
  std::string description;
  std::string records_path;  // resolved against the spec's directory
  double a = 0.32;           // drag coefficient (1/m)
  std::string a_source;
  std::vector<double> stage1_distances;  // empty: the shortest record
  std::vector<double> stage2_distances;  // empty: all records not in stage 1
  ResidualKind residual = ResidualKind::kRelative;
  std::vector<Structure> candidates;   // empty: PaperCandidates()
  std::optional<double> grid_step;     // the paper's grid method, if set
  std::optional<double> reference_E0;  // evaluate records at this E0 too
  std::vector<double> plan_times;      // plans to print (s)
  std::optional<std::string> expected_structure;
  std::vector<ExpectedValue> expected;
  std::optional<std::string> published_structure;
  std::vector<PublishedValue> published;
};

// Reads and validates a spec. Throws Error(kSpec, path, line, reason) for
// a file that cannot be read (core/input_file.hpp), invalid UTF-8, TOML
// syntax errors, wrong types, unknown keys, a value outside its valid range
// (core/limits.hpp), an unknown residual kind, a malformed structure, a
// negative tolerance, or (when `check_records`) a missing or unreadable
// records file. `check_records` is false where the spec gives only settings
// (`batch --spec`).
FitSpec ReadSpec(const std::string& path, bool check_records = true);

// A spec with defaults for `swimfit fit --records FILE`.
FitSpec DefaultSpec(const std::string& records_path);

}  // namespace swimfit

#endif  // SWIMFIT_IO_SPEC_HPP_
