// `swimfit verify`: the candidate-structure optimum that swimfit plans and
// fits with, against an unrestricted direct transcription solved by IPOPT
// (control/verify.hpp), at given race times and parameters.
#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "figure_options.hpp"
#include "model_source.hpp"
#include "swimfit/control/verify.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/json.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/model/arcs.hpp"
#include "swimfit/plotting/figures.hpp"
#include "swimfit/plotting/gnuplot.hpp"

namespace swimfit::cli {
namespace {

struct VerifyCommandOptions {
  ModelSource model;
  std::optional<double> sigma;  // else the fit file's, else 0
  double V0 = 0.0;
  std::vector<std::string> tf;
  int intervals = TranscriptionOptions{}.intervals;
  bool json = false;
  std::optional<std::string> csv_path;   // --csv: the races table
  std::optional<std::string> plots_dir;  // --plots: the structure map with the races on it
  FigureCliOptions figure;
};

int RunVerify(const VerifyCommandOptions& o) {
  const RenderOptions render = RenderOptionsFromCli(o.figure, o.plots_dir.has_value());
  const LoadedModel loaded = LoadModel(o.model, /*aerobic=*/true);
  const double sigma = o.sigma.value_or(loaded.sigma);
  RequireInRange(kSupplyRange, sigma, "--sigma");
  if (!(o.V0 >= 0.0) || !(o.V0 < TerminalSpeed(loaded.model.a, loaded.model.b))) {
    throw Error(ErrorKind::kUsage, "", 0,
                fmt::format("--v0 = {} must lie in [0, Ve) with Ve = {} m/s, the terminal speed",
                            FormatNumber(o.V0), FormatNumber(loaded.model.Ve())));
  }
  if (o.intervals < kMinTranscriptionIntervals || o.intervals > kMaxTranscriptionIntervals) {
    throw Error(ErrorKind::kUsage, "", 0,
                fmt::format("--intervals = {} is outside [{}, {}]", o.intervals,
                            kMinTranscriptionIntervals, kMaxTranscriptionIntervals));
  }
  std::vector<double> times;
  for (const std::string& text : o.tf) {
    times.push_back(ParseTimeOption(text, "--tf"));
    RequireInRange(kRaceTimeRange, times.back(), "--tf");
  }
  const AerobicParameters p{loaded.model.a, loaded.model.b, loaded.model.E0, sigma};
  TranscriptionOptions options;
  options.intervals = o.intervals;
  std::vector<Verification> results;
  for (double tf : times) {
    try {
      results.push_back(VerifyOptimum(p, tf, options, o.V0));
    } catch (const std::runtime_error& e) {
      throw Error(ErrorKind::kSolver, "", 0, e.what());
    }
  }
  bool all_agree = true;
  for (const auto& v : results) all_agree = all_agree && v.verdict == Verdict::kAgrees;

  std::string out;
  if (o.json) {
    nlohmann::json doc;
    doc["model"] = {{"a", p.a}, {"b", p.b}, {"E0", p.E0}, {"sigma", p.sigma}};
    doc["V0"] = o.V0;
    doc["model_source"] = loaded.description;
    doc["transcription"] = {{"solver", "IPOPT"},
                            {"intervals", options.intervals},
                            {"clustering", options.clustering},
                            {"max_step_s", options.max_step}};
    nlohmann::json races = nlohmann::json::array();
    for (const auto& v : results) {
      races.push_back({{"tf", v.tf},
                       {"structure", v.structure},
                       {"candidate_method", v.method},
                       {"candidate_distance", v.candidate_distance},
                       {"transcription_distance", v.transcription_distance},
                       {"gap", v.gap},
                       {"borrowed_energy", v.borrowed_energy},
                       {"allowance", v.allowance},
                       {"shortfall_limit", v.shortfall_limit},
                       {"ipopt_iterations", v.transcription.iterations},
                       {"ipopt_status", v.transcription.status},
                       {"verdict", VerdictName(v.verdict)}});
    }
    doc["races"] = races;
    doc["verified"] = all_agree;
    out = DumpJson(doc, 2) + "\n";
  } else {
    out = fmt::format(
        "Candidate-structure optimum against an unrestricted direct transcription\n"
        "  model: a = {} /m, b = {} N/kg, E0 = {} J/kg, sigma = {} W/kg ({}), from V0 = {} m/s\n"
        "  transcription: IPOPT, u piecewise constant on {} intervals clustered at both ends,\n"
        "                 RK4 steps of at most {} s, E >= 0 at every node\n\n",
        FormatNumber(p.a), FormatNumber(p.b), FormatNumber(p.E0), FormatNumber(p.sigma),
        ToPrintableLine(loaded.description), FormatNumber(o.V0), options.intervals,
        FormatNumber(options.max_step));
    out += fmt::format("  {:>9}  {:<9} {:>16} {:>16} {:>11} {:>11} {:>11}  {}\n", "tf (s)",
                       "structure", "candidate (m)", "transcribed (m)", "gap (m)", "gap >= (m)",
                       "gap <= (m)", "verdict");
    for (const auto& v : results) {
      out +=
          fmt::format("  {:>9.3f}  {:<9} {:>16.9f} {:>16.9f} {:>11.2e} {:>11.2e} {:>11.2e}  {}\n",
                      v.tf, "{" + v.structure + "}", v.candidate_distance, v.transcription_distance,
                      v.gap, -v.allowance, v.shortfall_limit, VerdictName(v.verdict));
    }
    out += fmt::format(
        "\ngap = candidate - transcribed. The transcription may exceed the candidate only by what\n"
        "the energy it borrows between its nodes is worth (gap >=), and fall short only by its\n"
        "discretisation (gap <=). {}\n",
        all_agree ? "Every race agrees: no unrestricted control swims farther."
                  : "Not every race agrees (exit code 11).");
  }
  OutputSet outputs;  // the figure, then stdout: nothing is written on an error
  if (o.csv_path) {
    std::string csv =
        "tf_s,structure,candidate_method,candidate_distance_m,transcription_distance_m,gap_m,"
        "gap_lower_m,gap_upper_m,borrowed_energy_jpkg,verdict\n";
    for (const auto& v : results) {
      csv +=
          fmt::format("{:.3f},\"{}\",{},{:.9f},{:.9f},{:.3e},{:.3e},{:.3e},{:.3e},{}\n", v.tf,
                      v.structure, v.method, v.candidate_distance, v.transcription_distance, v.gap,
                      -v.allowance, v.shortfall_limit, v.borrowed_energy, VerdictName(v.verdict));
    }
    outputs.Add(*o.csv_path, csv);
  }
  if (o.plots_dir) {
    if (o.V0 > 0.0) {
      throw Error(ErrorKind::kUsage, "", 0, "--plots draws the map of races from rest: drop --v0");
    }
    std::vector<MarkedRace> marked;
    double tf_max = 0.0;
    for (const auto& v : results) {
      marked.push_back({v.tf, p.sigma, v.structure});
      tf_max = std::max(tf_max, v.tf);
    }
    const double Tc_dry = AerobicCriticalTime({p.a, p.b, p.E0, 0.0});
    tf_max = 1.2 * std::max(tf_max, 2.0 * Tc_dry);
    const double sigma_max = std::max(3.0, 1.5 * p.sigma);
    StageFigures({StructureMapFigure(p, sigma_max, tf_max, marked, loaded.description)},
                 *o.plots_dir, outputs, render);
  }
  outputs.Commit();
  WriteStdout(out);
  return all_agree ? kExitOk : kExitVerificationFailed;
}

}  // namespace

Command AddVerifyCommand(CLI::App& app) {
  auto o = std::make_shared<VerifyCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "verify",
      "check the candidate-structure optimum against an unrestricted IPOPT transcription at "
      "given race times");
  AddModelOptions(sub, o->model);
  sub->add_option("--sigma", o->sigma,
                  "aerobic supply sigma (W/kg); default: the fit file's, else 0 (Wang & Wang)");
  sub->add_option("--v0", o->V0, "speed at the start (m/s), default 0: from rest");
  sub->add_option("--tf", o->tf, "race times (s or m:ss.hh), comma-separated")
      ->required()
      ->delimiter(',');
  sub->add_option("--intervals", o->intervals, "pieces of the transcribed control, default 400");
  sub->add_flag("--json", o->json, "print one JSON document instead of the table");
  sub->add_option("--csv", o->csv_path, "also write the races table to this CSV file");
  sub->add_option("--plots", o->plots_dir,
                  "render the structure map over (sigma, tf) with the races on it into this "
                  "directory");
  AddFigureOptions(sub, &o->figure);
  return Command{sub, [o] { return RunVerify(*o); }};
}

}  // namespace swimfit::cli
