// `swimfit fit` and `swimfit check`: calibrate a record set, and the CI
// regression of fitted values.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "figure_options.hpp"
#include "model_source.hpp"
#include "swimfit/calibration/aerobic_fit.hpp"
#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/residual_kind.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/report/aerobic_report.hpp"
#include "swimfit/report/report.hpp"
#include "uncertainty_options.hpp"

namespace fs = std::filesystem;

namespace swimfit::cli {
namespace {

struct FitOptions {
  std::string spec_path;
  std::string records_path;
  std::optional<double> drag;
  std::string residual;
  bool json = false;
  std::optional<std::string> out_dir;
  std::optional<std::string> csv_path;              // --csv: the records table
  std::optional<std::string> candidates_csv_path;   // --candidates-csv: stage 2's table
  std::optional<std::string> sweep_csv_path;        // --sweep-csv: the drag sweep's table
  std::optional<std::string> monte_carlo_csv_path;  // --monte-carlo-csv: its table
  std::optional<std::string> plots_dir;             // --plots: render the fit's figures here
  UncertaintyCliOptions uncertainty;                // --monte-carlo, --sweep-drag
  FigureCliOptions figure;                          // --png-size, --dpi (with --plots)
  std::string model = "wang2006";                   // --model wang2006 | aerobic | aerobic-turns
  std::optional<double> sigma;          // --sigma: hold the aerobic supply (aerobic models)
  AerobicFitCliOptions estimate;        // --drag-prior-sd, --record-sd, --fit-turn-gain
  TurnsOptions turns;                   // --turn-gain, --start-time, --start-speed
  bool fit_start = false;               // --fit-start: the start time from the splits
  bool strict = false;                  // --strict: a warning is an error (exit 5)
  bool search_every_structure = false;  // --search-every-structure: no proven optima
};

// --strict: a warning as an error, before anything is written: the first
// that names a record (with its line), else the first. sigma-not-identified
// is the model's note that it held sigma, not a fault of the records: it
// does not count.
void FailOnWarnings(const std::vector<FitWarning>& all, const std::string& records_path) {
  std::vector<const FitWarning*> warnings;
  for (const FitWarning& w : all) {
    if (w.code != "sigma-not-identified") warnings.push_back(&w);
  }
  if (warnings.empty()) return;
  const FitWarning* first = warnings.front();
  for (const FitWarning* w : warnings) {
    if (w->line > 0) {
      first = w;
      break;
    }
  }
  const std::size_t more = warnings.size() - 1;
  throw Error(ErrorKind::kInfeasible, records_path, first->line,
              fmt::format("--strict: [{}] {}{}", first->code, first->message,
                          more == 0   ? std::string()
                          : more == 1 ? std::string(" (and 1 more warning)")
                                      : fmt::format(" (and {} more warnings)", more)));
}

FitSpec LoadSpec(const FitOptions& o) {
  if (!o.spec_path.empty() && !o.records_path.empty()) {
    throw Error(ErrorKind::kUsage, "", 0, "give either SPEC.toml or --records, not both");
  }
  if (o.spec_path.empty() && o.records_path.empty()) {
    throw Error(ErrorKind::kUsage, "", 0, "give a SPEC.toml or --records FILE.csv");
  }
  FitSpec spec = o.spec_path.empty() ? DefaultSpec(o.records_path) : ReadSpec(o.spec_path);
  if (o.drag) {
    RequireInRange(kDragRange, *o.drag, "--drag");
    spec.a = *o.drag;
    spec.a_source = "given on the command line";
    spec.expected.clear();  // expected values belong to the spec's own a
    spec.expected_structure.reset();
  }
  if (!o.residual.empty()) {
    const auto kind = ParseResidualKind(o.residual);
    if (!kind) {
      throw Error(ErrorKind::kUsage, "", 0,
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

// --model aerobic | aerobic-turns: the joint fit of b, E0 and sigma
// (calibration/aerobic_fit.hpp), from rest or with the turns of each
// record's pool.
int RunAerobicFit(const FitOptions& o) {
  if (!o.spec_path.empty() || o.records_path.empty()) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--model " + o.model + " takes --records FILE.csv, not a spec");
  }
  RenderOptionsFromCli(o.figure, false);  // no figures: --png-size and --dpi are errors
  if (o.candidates_csv_path || o.sweep_csv_path || o.monte_carlo_csv_path) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--candidates-csv, --sweep-csv and --monte-carlo-csv are for --model wang2006 (the "
                "aerobic fit's records table is --csv)");
  }
  if (!o.residual.empty() || o.plots_dir || o.uncertainty.monte_carlo != 0 ||
      !o.uncertainty.sweep_drag.empty() || o.search_every_structure) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--residual, --plots, --monte-carlo, --sweep-drag and --search-every-structure "
                "are for --model wang2006");
  }
  AerobicFitOptions options;
  if (o.drag) {
    RequireInRange(kDragRange, *o.drag, "--drag");
    options.a = *o.drag;
  }
  if (o.sigma) {
    RequireInRange(kSupplyRange, *o.sigma, "--sigma");
    options.sigma = *o.sigma;
  }
  ApplyAerobicFitOptions(o.estimate, o.model == "aerobic-turns", options);
  if (o.model == "aerobic-turns") {
    options.turn_gain = TurnGainOf(o.turns);
  } else if (o.turns.any() || o.fit_start) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--turn-gain, --start-time, --start-speed and --fit-start are for --model "
                "aerobic-turns");
  }
  if (o.turns.start_time && o.fit_start) {
    throw Error(ErrorKind::kUsage, "", 0, "give --start-time or --fit-start, not both");
  }
  options.start = GivenStartOf(o.turns);
  if (o.turns.start_speed && !options.start && !o.fit_start) {
    throw Error(ErrorKind::kUsage, "", 0, "--start-speed goes with --start-time or --fit-start");
  }
  const RecordSet records = ReadRecords(o.records_path);
  if (o.fit_start) {
    options.fit_start = true;
    // The speed held at 15 m: given, or the library's first guess (the laps
    // do not tell it from the start time).
    if (o.turns.start_speed && !records.records.empty()) {
      options.start = FirstStartGuess(records);
      options.start->speed = *o.turns.start_speed;
    }
  }
  RequireOneRecordSet(records, "fit");
  const AerobicFitResult fit = FitAerobic(records, options);
  if (o.strict) FailOnWarnings(fit.warnings, records.path);
  const std::string report = FormatAerobicReport(fit, records.path);
  const std::string json = FormatAerobicJson(fit, records.path);
  OutputSet outputs;
  if (o.csv_path) outputs.Add(*o.csv_path, AerobicRecordsCsv(fit));
  if (o.out_dir) {
    EnsureDirectory(*o.out_dir);
    outputs.Add((fs::path(*o.out_dir) / "report.txt").string(), report);
    outputs.Add((fs::path(*o.out_dir) / "fit.json").string(), json);
  }
  outputs.Commit();
  WriteStdout(o.json ? json : report);
  return kExitOk;
}

int RunFit(const FitOptions& o) {
  if (o.model == "aerobic" || o.model == "aerobic-turns") return RunAerobicFit(o);
  if (o.model != "wang2006") {
    throw Error(ErrorKind::kUsage, "", 0,
                "--model must be wang2006, aerobic or aerobic-turns, not '" +
                    ToPrintableLine(o.model) + "'");
  }
  if (o.sigma || o.estimate.any() || o.turns.any() || o.fit_start) {
    throw Error(ErrorKind::kUsage, "", 0,
                "--sigma, --drag-prior-sd, --record-sd, --turn-gain, --start-time, "
                "--start-speed, --fit-start and --fit-turn-gain are for the aerobic models "
                "(wang2006 has --sweep-drag and the Monte Carlo's --drag-rel-sigma)");
  }
  const RenderOptions render = RenderOptionsFromCli(o.figure, o.plots_dir.has_value());
  if (o.sweep_csv_path && o.uncertainty.sweep_drag.empty()) {
    throw Error(ErrorKind::kUsage, "", 0, "--sweep-csv goes with --sweep-drag FROM:TO:STEP");
  }
  if (o.monte_carlo_csv_path && o.uncertainty.monte_carlo == 0) {
    throw Error(ErrorKind::kUsage, "", 0, "--monte-carlo-csv goes with --monte-carlo N");
  }
  const FitSpec spec = LoadSpec(o);
  const RecordSet records = ReadRecords(spec.records_path);
  SolverOptions solver;
  solver.search_every_structure = o.search_every_structure;
  const FitResult result = Calibrate(spec, records, solver);
  if (o.strict) FailOnWarnings(result.warnings, records.path);
  const Comparisons comparisons = CompareWithSpec(result);
  // Everything is computed before anything is written: no partial output.
  std::string report = FormatReport(result, comparisons);
  std::string json = FormatJson(result, comparisons);
  // Monte Carlo and the drag sweep, appended to the report and the JSON.
  std::string sweep_csv, monte_carlo_csv;
  AppendUncertainty(o.uncertainty, spec, records, &report, &json, &monte_carlo_csv, &sweep_csv);
  OutputSet outputs;  // report, JSON and figures change together
  if (o.csv_path) outputs.Add(*o.csv_path, RecordsCsv(result));
  if (o.candidates_csv_path) outputs.Add(*o.candidates_csv_path, CandidatesCsv(result));
  if (o.sweep_csv_path) outputs.Add(*o.sweep_csv_path, sweep_csv);
  if (o.monte_carlo_csv_path) outputs.Add(*o.monte_carlo_csv_path, monte_carlo_csv);
  if (o.out_dir) {
    EnsureDirectory(*o.out_dir);
    outputs.Add((fs::path(*o.out_dir) / "report.txt").string(), report);
    outputs.Add((fs::path(*o.out_dir) / "fit.json").string(), json);
  }
  if (o.plots_dir) StageFitPlots(result, *o.plots_dir, outputs, render);
  outputs.Commit();
  WriteStdout(o.json ? json : report);
  return kExitOk;
}

// One spec of `swimfit check`: its rows on stdout; true when every value is
// within tolerance. Throws Error for a spec that cannot be checked.
bool CheckOneSpec(const std::string& path) {
  const FitSpec spec = ReadSpec(path);
  if (spec.expected.empty() && !spec.expected_structure) {
    throw Error(ErrorKind::kSpec, path, 0,
                "has no [expected] values: `check` would compare nothing");
  }
  const FitResult result = Calibrate(spec, ReadRecords(spec.records_path));
  const Comparisons c = CompareWithSpec(result);
  for (const auto& row : c.regression) {
    if (!row.known) {
      throw Error(ErrorKind::kSpec, path, row.line,
                  "[expected] names '" + row.name +
                      "', which is not a quantity this fit produces (see the quantity "
                      "names in docs/specs.md)");
    }
  }
  std::string out = fmt::format("{}: {} expected values\n", path, c.regression.size());
  for (const auto& row : c.regression) {
    out += fmt::format("  {:<28} {:5.1f} digits  {}\n", row.name, row.correct_digits,
                       row.pass ? "ok" : "FAIL: " + row.reason);
  }
  if (c.expected_structure_failure) out += "  FAIL: " + *c.expected_structure_failure + "\n";
  WriteStdout(out);
  return c.regression_passed();
}

// Every spec is checked, a bad one reported and the next one tried; the exit
// code is the first bad spec's, else 8 for a regression, else 0.
int RunCheck(const std::vector<std::string>& specs) {
  bool all = true;
  int first_error = kExitOk;
  for (const auto& path : specs) {
    try {
      all = CheckOneSpec(path) && all;
    } catch (const Error& e) {
      std::fprintf(stderr, "swimfit: error: %s\n", ToPrintableText(e.what()).c_str());
      WriteStdout(path + ": not checked (see the error above)\n");
      if (first_error == kExitOk) first_error = e.exit_code();
    }
  }
  if (first_error != kExitOk) {
    WriteStdout("CHECK INCOMPLETE: at least one spec could not be checked\n");
    return first_error;
  }
  WriteStdout(all ? "all fitted values within tolerance\n" : "REGRESSION: fitted values moved\n");
  return all ? kExitOk : kExitRegression;
}

}  // namespace

Command AddFitCommand(CLI::App& app) {
  auto o = std::make_shared<FitOptions>();
  CLI::App* cmd = app.add_subcommand("fit", "fit b and E0 to a record set and print the report");
  cmd->add_option("spec", o->spec_path, "fit spec (fits/*.toml)");
  cmd->add_option("--records", o->records_path, "record file (CSV) to fit with default settings");
  cmd->add_option("--drag", o->drag, "drag coefficient a (1/m), default 0.32");
  cmd->add_option("--residual", o->residual,
                  "stage-2 residual: relative (default, the paper's), absolute or time");
  cmd->add_flag("--json", o->json, "print one JSON document instead of the report");
  cmd->add_option("--out", o->out_dir, "also write report.txt and fit.json into this directory");
  cmd->add_option("--csv", o->csv_path, "also write the records against the fit to this CSV file");
  cmd->add_option("--candidates-csv", o->candidates_csv_path,
                  "also write stage 2's candidates table to this CSV file");
  cmd->add_option("--sweep-csv", o->sweep_csv_path,
                  "with --sweep-drag, also write the sweep's table to this CSV file");
  cmd->add_option("--monte-carlo-csv", o->monte_carlo_csv_path,
                  "with --monte-carlo, also write its table to this CSV file");
  cmd->add_option("--plots", o->plots_dir, "also render the fit's figures into this directory");
  AddFigureOptions(cmd, &o->figure);
  AddUncertaintyOptions(cmd, &o->uncertainty, /*sweep=*/true);
  cmd->add_option("--model", o->model,
                  "wang2006 (the paper's model, default), aerobic (b, E0 and the aerobic "
                  "supply sigma fitted jointly, 50 to 1500 m) or aerobic-turns (the same with "
                  "the turns of each record's pool)");
  cmd->add_option("--sigma", o->sigma, "aerobic models: hold sigma (W/kg) instead of fitting it");
  AddAerobicFitOptions(cmd, o->estimate);
  AddTurnsOptions(cmd, o->turns);
  cmd->add_flag("--strict", o->strict,
                "treat any warning (a record the model cannot fit as it stands) as an error: "
                "exit 5, nothing written");
  cmd->add_flag("--search-every-structure", o->search_every_structure,
                "wang2006: search the switch times of every candidate with a free arc but "
                "{1,uc,0} (grid + BFGS) instead of solving each at its proven optimum (the "
                "optimum of {1,uc,0} placed, a bang-bang family's Lagrange point): the "
                "independent check, slower (the Monte Carlo and the drag sweep keep the "
                "proven optima)");
  cmd->add_flag("--fit-start", o->fit_start,
                "aerobic-turns: fit the start time to the records' splits (the speed held at "
                "--start-speed, default 0.9 x the shortest record's mean speed)");
  return {cmd, [o] { return RunFit(*o); }};
}

Command AddCheckCommand(CLI::App& app) {
  auto specs = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "check", "fit specs and compare with their expected values (CI regression)");
  cmd->add_option("specs", *specs, "fit specs")->required();
  return {cmd, [specs] { return RunCheck(*specs); }};
}

}  // namespace swimfit::cli
