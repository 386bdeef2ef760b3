// `swimfit batch`: calibrate every record set of a batch file or directory,
// and `swimfit synthesize`: write a batch file generated from the model.
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "model_source.hpp"
#include "swimfit/batch/batch.hpp"
#include "swimfit/batch/record_stream.hpp"
#include "swimfit/batch/synthetic.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/core/parallel.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/residual_kind.hpp"
#include "swimfit/io/spec.hpp"
#include "uncertainty_options.hpp"

namespace fs = std::filesystem;

namespace swimfit::cli {
namespace {

struct BatchCliOptions {
  std::string input;
  std::string spec_path;
  std::optional<double> drag;
  std::string residual;
  std::string candidates;
  std::string format = "csv";
  std::optional<std::string> out;
  std::optional<std::string> csv;  // --csv FILE: --out FILE in CSV
  int threads = 0;
  long long chunk = 16;  // signed: "-1" is an error
  bool no_progress = false;
  UncertaintyCliOptions uncertainty;
};

Error Usage(const std::string& reason) { return Error(ErrorKind::kUsage, "", 0, reason); }

std::vector<Structure> ParseCandidates(const std::string& text) {
  if (text == "all") return PaperCandidates();
  std::vector<Structure> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t semi = text.find(';', pos);
    const std::string part =
        text.substr(pos, semi == std::string::npos ? std::string::npos : semi - pos);
    pos = semi == std::string::npos ? text.size() + 1 : semi + 1;
    if (part.find_first_not_of(" \t") == std::string::npos) continue;
    try {
      out.push_back(Structure::Parse(part));
    } catch (const std::invalid_argument& e) {
      throw Usage("--candidates: " + std::string(e.what()));
    }
  }
  if (out.empty()) throw Usage("--candidates lists no structure (e.g. \"1,uc,0;1,0\" or all)");
  return out;
}

BatchOptions MakeOptions(const BatchCliOptions& o) {
  BatchOptions b;
  b.spec =
      o.spec_path.empty() ? DefaultSpec(o.input) : ReadSpec(o.spec_path, /*check_records=*/false);
  if (o.drag) {
    RequireInRange(kDragRange, *o.drag, "--drag");
    b.spec.a = *o.drag;
  }
  if (!o.residual.empty()) {
    const auto kind = ParseResidualKind(o.residual);
    if (!kind)
      throw Usage("--residual must be relative, absolute or time, not '" + o.residual + "'");
    b.spec.residual = *kind;
  }
  if (!o.candidates.empty()) {
    b.spec.candidates = ParseCandidates(o.candidates);
  } else if (b.spec.candidates.empty()) {
    // The batch default: the paper's winner only, ~10x faster than all ten.
    b.spec.candidates = {CruiseGlide()};
  }
  if (o.csv && (o.out || o.format != "csv")) {
    throw Usage("--csv FILE is --out FILE in CSV: give one of them, and no --format");
  }
  if (o.format == "csv") {
    b.format = BatchFormat::kCsv;
  } else if (o.format == "jsonl" || o.format == "json") {
    b.format = BatchFormat::kJsonLines;
  } else {
    throw Usage("--format must be csv or jsonl, not '" + o.format + "'");
  }
  if (o.threads < 0 || o.threads > 1024) {
    throw Usage("--threads must be 0 (all cores) or between 1 and 1024");
  }
  if (o.chunk < 1 || o.chunk > static_cast<long long>(kMaxBatchChunk)) {
    throw Usage(fmt::format("--chunk must be between 1 and {}", kMaxBatchChunk));
  }
  b.threads = o.threads;
  b.chunk = static_cast<std::size_t>(o.chunk);
  b.monte_carlo = MonteCarloFromCli(o.uncertainty);
  return b;
}

// A progress line on stderr, redrawn at most ten times a second.
class ProgressBar {
 public:
  void operator()(const BatchSummary& s, double fraction) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(std::lround(fraction * kWidth));
    std::fprintf(stderr, "\r[%s%s] %3.0f%%  %zu sets, %zu failed, %.0f sets/s ",
                 std::string(filled, '#').c_str(), std::string(kWidth - filled, '.').c_str(),
                 100.0 * fraction, s.read, s.failed,
                 s.seconds > 0 ? static_cast<double>(s.read) / s.seconds : 0.0);
    drawn_ = true;
  }
  void Finish() {
    if (drawn_) std::fputs("\r\033[K", stderr);  // clear the bar before the summary
  }

 private:
  std::chrono::steady_clock::time_point last_{};
  bool drawn_ = false;
};

int RunBatchCommand(const BatchCliOptions& o) {
  const BatchOptions options = MakeOptions(o);
  // Opening the input reads its header: a bad file stops here, before any
  // output exists.
  RecordSetStream input(o.input);

  // Written under a unique temporary name and renamed at the end: a reader
  // never sees half a result file, and a failed run leaves the old one.
  std::optional<StreamedOutput> file;
  if (o.out || o.csv) file.emplace(o.out ? *o.out : *o.csv);
  std::FILE* out = file ? file->file() : stdout;
  ProgressBar bar;
  const bool show = !o.no_progress && isatty(fileno(stderr));
  BatchSummary summary;
  try {
    summary = RunBatch(input, options, out,
                       show ? BatchProgress([&bar](const BatchSummary& s, double f) { bar(s, f); })
                            : BatchProgress());
  } catch (...) {
    bar.Finish();
    throw;
  }
  bar.Finish();
  if (file) file->Commit();
  // Every entry of the input is accounted for: read = fitted + failed + skipped.
  const std::vector<SkippedEntry>& skipped = input.skipped();
  std::string text = fmt::format(
      "swimfit batch: {} read = {} fitted + {} failed + {} skipped, in {:.2f} s ({:.0f} sets/s, "
      "{} threads)\n",
      summary.read + skipped.size(), summary.fitted, summary.failed, skipped.size(),
      summary.seconds,
      summary.seconds > 0 ? static_cast<double>(summary.read) / summary.seconds : 0.0,
      ResolveThreads(options.threads));
  for (const SkippedEntry& e : skipped) text += "  skipped " + e.path + ": " + e.reason + "\n";
  std::fputs(ToPrintableText(text).c_str(), stderr);
  return summary.failed > 0 ? kExitBatchFailures : kExitOk;
}

struct SynthCliOptions {
  long long sets = 1000;  // signed: "-1" is an error, not 2^64 - 1 sets
  std::uint64_t seed = 1;
  double noise = 0.0;
  std::vector<double> distances{50.0, 100.0, 200.0};
  double a = 0.32;
  std::optional<std::string> out;
};

int RunSynthesize(const SynthCliOptions& o) {
  if (o.sets < 1) throw Usage(fmt::format("the number of sets must be positive, not {}", o.sets));
  SyntheticOptions s;
  s.sets = static_cast<std::size_t>(o.sets);
  s.seed = o.seed;
  s.time_noise = o.noise;
  s.distances = o.distances;
  s.a = o.a;
  ValidateSyntheticOptions(s);
  if (!o.out) {
    WriteSyntheticCsv(s, stdout);
    return kExitOk;
  }
  StreamedOutput out(*o.out);
  WriteSyntheticCsv(s, out.file());
  out.Commit();
  return kExitOk;
}

}  // namespace

Command AddBatchCommand(CLI::App& app) {
  auto o = std::make_shared<BatchCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "calibrate every record set of a batch file (a 'set' column; rows of a set contiguous) or "
      "of a directory of record files, in parallel; one output row per set, in input order. "
      "Exit code 10 if any set failed.");
  cmd->add_option("input", o->input, "batch record file (CSV with a set column) or directory")
      ->required();
  cmd->add_option("--spec", o->spec_path,
                  "fit spec for the model and stage settings (its records file is not used)");
  cmd->add_option("--drag", o->drag, "drag coefficient a (1/m), default 0.32");
  cmd->add_option("--residual", o->residual,
                  "stage-2 residual: relative (default, the paper's), absolute or time");
  cmd->add_option("--candidates", o->candidates,
                  "candidate structures, e.g. \"1,uc,0;1,0\", or all (the paper's ten). Default: "
                  "1,uc,0 only, for speed (the spec's list if it has one)");
  cmd->add_option("--format", o->format, "output: csv (default) or jsonl (one JSON object a line)");
  cmd->add_option("--out", o->out, "write the results to this file instead of stdout");
  cmd->add_option("--csv", o->csv, "write the results as CSV to this file (--out FILE, CSV)");
  cmd->add_option("--threads", o->threads, "calibration threads, default 0 = all cores");
  cmd->add_option("--chunk", o->chunk, "record sets per work unit, default 16");
  cmd->add_flag("--no-progress", o->no_progress,
                "no progress bar (there is none anyway when stderr is not a terminal)");
  AddUncertaintyOptions(cmd, &o->uncertainty, /*sweep=*/false);
  return {cmd, [o] { return RunBatchCommand(*o); }};
}

Command AddSynthesizeCommand(CLI::App& app) {
  auto o = std::make_shared<SynthCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "synthesize",
      "write a batch file of record sets generated from the model (b, E0 drawn per set; times "
      "T*(d) of {1,uc,0}) for testing and benchmarking `swimfit batch`");
  cmd->add_option("sets", o->sets, "number of record sets")->required();
  cmd->add_option("--seed", o->seed, "seed of the parameter draws, default 1");
  cmd->add_option("--noise", o->noise, "uniform time noise +-this (s), default 0");
  cmd->add_option("--distances", o->distances, "distances (m), default 50 100 200")->delimiter(',');
  cmd->add_option("--drag", o->a, "drag coefficient a (1/m), default 0.32");
  cmd->add_option("--out", o->out, "write to this file instead of stdout");
  return {cmd, [o] { return RunSynthesize(*o); }};
}

}  // namespace swimfit::cli
