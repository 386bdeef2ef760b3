// `swimfit fit` and `swimfit check`: calibrate a record set, and the CI
// regression of fitted values.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "uncertainty_options.hpp"  // issue 4: --monte-carlo, --sweep-drag
#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/calibration/residual_kind.hpp"
#include "swimfit/io/atomic_write.hpp"
#include "swimfit/io/error.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/report.hpp"
#include "swimfit/io/spec.hpp"

namespace fs = std::filesystem;

namespace swimfit::cli {
namespace {

struct FitOptions {
  std::string spec_path;
  std::string records_path;
  std::optional<double> drag;
  std::string residual;
  bool json = false;
  std::string out_dir;
  std::string plots_dir;  // --plots: render the fit's figures here
  // --- issue 4, uncertainty (uncertainty_options.hpp) ---
  UncertaintyCliOptions uncertainty;
  // --- end issue 4 ---
};

FitSpec LoadSpec(const FitOptions& o) {
  if (!o.spec_path.empty() && !o.records_path.empty()) {
    throw InputError(InputKind::kUsage, "", 0, "give either SPEC.toml or --records, not both");
  }
  if (o.spec_path.empty() && o.records_path.empty()) {
    throw InputError(InputKind::kUsage, "", 0, "give a SPEC.toml or --records FILE.csv");
  }
  FitSpec spec = o.spec_path.empty() ? DefaultSpec(o.records_path) : ReadSpec(o.spec_path);
  if (o.drag) {
    if (!(*o.drag > 0.0) || !std::isfinite(*o.drag)) {
      throw InputError(InputKind::kUsage, "", 0,
                       fmt::format("--drag {} is not a positive drag coefficient (1/m)", *o.drag));
    }
    spec.a = *o.drag;
    spec.a_source = "given on the command line";
    spec.expected.clear();  // expected values belong to the spec's own a
    spec.expected_structure.reset();
  }
  if (!o.residual.empty()) {
    const auto kind = ParseResidualKind(o.residual);
    if (!kind) {
      throw InputError(InputKind::kUsage, "", 0,
                       "--residual must be relative, absolute or time, not '" + o.residual + "'");
    }
    if (*kind != spec.residual) {
      spec.expected.clear();
      spec.expected_structure.reset();
    }
    spec.residual = *kind;
  }
  return spec;
}

// Refuses to write over any file the user gave as input.
void CheckNotAnInput(const fs::path& target, const std::vector<std::string>& inputs) {
  std::error_code ec;
  for (const auto& in : inputs) {
    if (in.empty()) continue;
    if (fs::exists(target, ec) && fs::equivalent(target, in, ec)) {
      throw InputError(InputKind::kOutput, target.string(), 0,
                       "refusing to overwrite an input file");
    }
  }
}

int RunFit(const FitOptions& o) {
  const FitSpec spec = LoadSpec(o);
  const RecordSet records = ReadRecords(spec.records_path);
  const FitResult result = Calibrate(spec, records);
  const Comparisons comparisons = Compare(result);
  // Everything is computed before anything is written: no partial output.
  std::string report = FormatReport(result, comparisons);
  std::string json = FormatJson(result, comparisons);
  // --- issue 4: Monte Carlo and the drag sweep, appended to report and JSON ---
  AppendUncertainty(o.uncertainty, spec, records, &report, &json);
  // --- end issue 4 ---
  if (!o.out_dir.empty()) {
    EnsureDirectory(o.out_dir);
    const std::vector<std::string> inputs{spec.path, spec.records_path};
    const fs::path report_path = fs::path(o.out_dir) / "report.txt";
    const fs::path json_path = fs::path(o.out_dir) / "fit.json";
    CheckNotAnInput(report_path, inputs);
    CheckNotAnInput(json_path, inputs);
    WriteFileAtomically(report_path.string(), report);
    WriteFileAtomically(json_path.string(), json);
  }
  if (!o.plots_dir.empty()) WriteFitPlots(result, o.plots_dir);
  std::fputs(o.json ? json.c_str() : report.c_str(), stdout);
  return kExitOk;
}

int RunCheck(const std::vector<std::string>& specs) {
  bool all = true;
  for (const auto& path : specs) {
    const FitSpec spec = ReadSpec(path);
    const FitResult result = Calibrate(spec, ReadRecords(spec.records_path));
    const Comparisons c = Compare(result);
    std::printf("%s: %zu expected values\n", path.c_str(), c.regression.size());
    for (const auto& row : c.regression) {
      std::printf("  %-28s %5.1f digits  %s\n", row.name.c_str(), row.correct_digits,
                  row.pass ? "ok" : ("FAIL: " + row.reason).c_str());
    }
    if (c.expected_structure_failure) std::printf("  FAIL: %s\n", c.expected_structure_failure->c_str());
    all = all && c.regression_passed();
  }
  std::printf("%s\n", all ? "all fitted values within tolerance" : "REGRESSION: fitted values moved");
  return all ? kExitOk : kExitRegression;
}

}  // namespace

Command AddFitCommand(CLI::App& app) {
  auto o = std::make_shared<FitOptions>();
  CLI::App* cmd = app.add_subcommand("fit", "fit b and E0 to a record set and print the report");
  cmd->add_option("spec", o->spec_path, "fit spec (fits/*.toml)");
  cmd->add_option("--records", o->records_path, "record file (CSV) to fit with default settings");
  cmd->add_option("--drag", o->drag, "drag coefficient a (1/m), default 0.32");
  cmd->add_option("--residual", o->residual, "stage-2 residual: relative, absolute or time");
  cmd->add_flag("--json", o->json, "print one JSON document instead of the report");
  cmd->add_option("--out", o->out_dir, "also write report.txt and fit.json into this directory");
  cmd->add_option("--plots", o->plots_dir, "also render the fit's figures into this directory");
  AddUncertaintyOptions(cmd, &o->uncertainty, /*sweep=*/true);  // issue 4
  return {cmd, [o] { return RunFit(*o); }};
}

Command AddCheckCommand(CLI::App& app) {
  auto specs = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd =
      app.add_subcommand("check", "fit specs and compare with their expected values (CI regression)");
  cmd->add_option("specs", *specs, "fit specs")->required();
  return {cmd, [specs] { return RunCheck(*specs); }};
}

}  // namespace swimfit::cli

