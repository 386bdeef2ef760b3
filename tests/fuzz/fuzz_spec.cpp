// Fuzzes the fit-spec reader: ReadSpec() on the input written to a file.
//
// The spec is <scratch>/fits/spec.toml. ReadSpec only probes the records
// file (it must exist and open), and checks the rest of the spec only after
// that probe, so the scratch directory mirrors the repository: records/ holds
// an (empty) file for every records/*.csv of the repository, and fits/ a
// records.csv, so the seeds' "../records/X.csv" and a bare "records.csv"
// resolve.
//
// Expected rejection: Error(kSpec, path, line) with a line in the file.
// On acceptance the spec must hold what the reader validates: positive finite
// numbers, non-negative tolerances, decimals in 0..10, canonical structures,
// a records file that exists, [expected]/[published] in file order.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/io/spec.hpp"

namespace {

namespace fs = std::filesystem;
using swimfit::Error;
using swimfit::ErrorKind;
using swimfit::fuzz::Finding;

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

void CheckPositive(const std::vector<double>& v, const char* what) {
  for (double x : v) {
    if (!PositiveFinite(x)) Finding("ReadSpec accepted %s containing %g", what, x);
  }
}

void CheckCanonical(const std::string& s, const char* what) {
  std::string again;
  try {
    again = swimfit::Structure::Parse(s).ToString();
  } catch (const std::invalid_argument& e) {
    Finding("ReadSpec accepted %s '%s' that Structure::Parse rejects: %s", what, s.c_str(),
            e.what());
  }
  if (again != s)
    Finding("ReadSpec kept %s '%s', not canonical ('%s')", what, s.c_str(), again.c_str());
}

void CheckSpec(const swimfit::FitSpec& spec, const std::string& path) {
  if (spec.path != path) Finding("ReadSpec: spec.path '%s'", spec.path.c_str());
  std::error_code ec;
  if (spec.records_path.empty() || !fs::exists(spec.records_path, ec) ||
      fs::is_directory(spec.records_path, ec)) {
    Finding("ReadSpec accepted records path '%s'", spec.records_path.c_str());
  }
  if (!PositiveFinite(spec.a)) Finding("ReadSpec accepted a = %g", spec.a);
  CheckPositive(spec.stage1_distances, "stage1.distances");
  CheckPositive(spec.stage2_distances, "stage2.distances");
  CheckPositive(spec.plan_times, "report.plan_times");
  if (spec.grid_step && !PositiveFinite(*spec.grid_step)) {
    Finding("ReadSpec accepted grid_step = %g", *spec.grid_step);
  }
  if (spec.reference_E0 && !PositiveFinite(*spec.reference_E0)) {
    Finding("ReadSpec accepted reference_E0 = %g", *spec.reference_E0);
  }
  for (const auto& c : spec.candidates) {
    if (c.size() == 0 || c[0] != swimfit::ArcKind::kFull) {
      Finding("ReadSpec accepted candidate '%s'", c.ToString().c_str());
    }
    for (std::size_t i = 1; i < c.size(); ++i) {
      if (c[i] == c[i - 1]) Finding("ReadSpec accepted candidate '%s'", c.ToString().c_str());
    }
    CheckCanonical(c.ToString(), "a candidate");
  }
  if (spec.expected_structure) CheckCanonical(*spec.expected_structure, "expected.structure");
  if (spec.published_structure) CheckCanonical(*spec.published_structure, "published.structure");
  int line = 0;
  for (const auto& e : spec.expected) {
    if (!std::isfinite(e.value) || !std::isfinite(e.tolerance) || e.tolerance < 0.0) {
      Finding("ReadSpec accepted expected.%s = %g +- %g", e.name.c_str(), e.value, e.tolerance);
    }
    if (e.line < line) Finding("ReadSpec: [expected] not in file order at '%s'", e.name.c_str());
    line = e.line;
  }
  line = 0;
  for (const auto& p : spec.published) {
    if (!std::isfinite(p.value) || p.decimals < 0 || p.decimals > 10) {
      Finding("ReadSpec accepted published.%s = %g (decimals %d)", p.name.c_str(), p.value,
              p.decimals);
    }
    if (p.line < line) Finding("ReadSpec: [published] not in file order at '%s'", p.name.c_str());
    line = p.line;
  }
}

// The scratch directory's layout (see the top of the file).
std::string SetUp() {
  auto& scratch = swimfit::fuzz::Scratch::Get("spec");
  const fs::path fits = scratch.dir() / "fits";
  const fs::path records = scratch.dir() / "records";
  std::error_code ec;
  fs::create_directories(fits, ec);
  fs::create_directories(records, ec);
  scratch.Write("fits/records.csv", "", 0);
  for (fs::directory_iterator it(fs::path(SWIMFIT_SOURCE_DIR) / "records", ec), end;
       !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ".csv") {
      scratch.Write("records/" + it->path().filename().string(), "", 0);
    }
  }
  return (fits / "spec.toml").string();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = SetUp();
  auto& scratch = swimfit::fuzz::Scratch::Get("spec");
  scratch.Write("fits/spec.toml", data, size);
  const std::string text(reinterpret_cast<const char*>(data), size);
  const int fd = swimfit::fuzz::LowestFreeFd();
  try {
    const swimfit::FitSpec spec = swimfit::ReadSpec(path);
    CheckSpec(spec, path);
  } catch (const Error& e) {
    swimfit::fuzz::CheckInputError(e, ErrorKind::kSpec, path, swimfit::fuzz::LineBound(text),
                                   "ReadSpec");
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("ReadSpec", e);
  }
  if (swimfit::fuzz::LowestFreeFd() != fd) Finding("ReadSpec leaked file descriptor %d", fd);
  return 0;
}
