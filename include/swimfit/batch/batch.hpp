// `swimfit batch`: calibrate many record sets in parallel, streaming the
// results in input order.
//
// Pipeline (bounded memory): the calling thread reads sets from a
// RecordSetStream and packs them into chunks; `threads` workers calibrate
// chunks; a writer thread emits finished chunks strictly in input order. At
// most `window` chunks are in flight (read, fitting or waiting to be written),
// so memory is fixed by threads*chunk, not by the number of sets: a slow set
// stalls the reader, not the heap.
//
// Every set read gives exactly one output row: "ok" with the fitted values,
// or "failed" with the reason (malformed set, infeasible records, solver
// failure). The run goes on after a failure.
#ifndef SWIMFIT_BATCH_BATCH_HPP_
#define SWIMFIT_BATCH_BATCH_HPP_

#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "swimfit/batch/record_stream.hpp"
#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/uncertainty/monte_carlo.hpp"

namespace swimfit {

enum class BatchFormat {
  kCsv,        // header + one row per set
  kJsonLines,  // one JSON object per line per set
};

struct BatchOptions {
  // a, stage distances, residual and candidates are used; the spec's records
  // path, [expected], [published], plans and reference E0 are not.
  FitSpec spec;
  SolverOptions solver;
  BatchFormat format = BatchFormat::kCsv;
  int threads = 0;         // calibration workers; 0 = all cores
  std::size_t chunk = 16;  // sets per work unit
  // Monte Carlo per set (run on the set's worker, seeded the same for every
  // set so a set's intervals do not depend on where it is in the input).
  std::optional<MonteCarloOptions> monte_carlo;
};

// What became of one set: one output row.
struct SetOutcome {
  std::size_t index = 0;
  std::string id;
  bool ok = false;
  std::string reason;                    // when !ok
  std::vector<double> distances, times;  // the records (m, s)
  FitSummary fit;                        // when ok
  std::optional<MonteCarloResult> monte_carlo;
};

struct BatchSummary {
  std::size_t read = 0, fitted = 0, failed = 0;
  double seconds = 0.0;  // wall time
};

// Calibrates one set (never throws: failures are outcomes).
SetOutcome FitSet(const BatchItem& item, const BatchOptions& options);

// The CSV header line (with '\n'), empty for JSON lines.
std::string BatchHeader(const BatchOptions& options);
// One row (with '\n').
std::string FormatOutcome(const SetOutcome& outcome, const BatchOptions& options);

// Called by the writer thread after each chunk it writes: counts so far and
// the fraction of the input read (0..1).
using BatchProgress = std::function<void(const BatchSummary&, double fraction)>;

// Runs the batch, writing to `out` (flushed at the end). Throws Error
// when the input cannot be read at all (e.g. a bad header: nothing is then
// written) or kOutput when writing fails; set failures are in the summary.
BatchSummary RunBatch(RecordSetStream& input, const BatchOptions& options, std::FILE* out,
                      const BatchProgress& progress = {});

}  // namespace swimfit

#endif  // SWIMFIT_BATCH_BATCH_HPP_
