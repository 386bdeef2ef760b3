// Batch throughput: `build/bench/swimfit_bench --benchmark_filter=Batch`.
// 10^5 and 10^6 sets are timed with the CLI instead (README, "Speed"):
//   build/swimfit synthesize 1000000 --out /tmp/big.csv
//   /usr/bin/time -v build/swimfit batch /tmp/big.csv > /dev/null
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "swimfit/batch/batch.hpp"
#include "swimfit/batch/record_stream.hpp"
#include "swimfit/batch/synthetic.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/io/spec.hpp"

namespace swimfit {
namespace {

// A synthetic batch file per (sets, records per set), made once per process.
const std::string& SyntheticFile(std::size_t sets, std::size_t records) {
  static std::map<std::pair<std::size_t, std::size_t>, std::string> files;
  auto& path = files[{sets, records}];
  if (path.empty()) {
    path = (std::filesystem::temp_directory_path() /
            ("swimfit_bench_" + std::to_string(::getpid()) + "_" + std::to_string(sets) + "x" +
             std::to_string(records) + ".csv"))
               .string();
    SyntheticOptions s;
    s.sets = sets;
    s.time_noise = 0.005;
    // 50 m sprint, then longer races up to 400 m.
    const std::vector<double> all{50, 100, 150, 200, 300, 400, 250, 350};
    s.distances.assign(all.begin(), all.begin() + records);
    std::FILE* f = std::fopen(path.c_str(), "wb");
    WriteSyntheticCsv(s, f);
    std::fclose(f);
  }
  return path;
}

BatchOptions Options() {
  BatchOptions o;
  o.spec = DefaultSpec("");
  o.spec.candidates = {CruiseGlide()};
  return o;
}

void RunOnce(benchmark::State& state, const std::string& path, const BatchOptions& o) {
  std::FILE* null = std::fopen("/dev/null", "wb");
  std::size_t sets = 0;
  for (auto _ : state) {
    RecordSetStream input(path);
    const BatchSummary s = RunBatch(input, o, null);
    if (s.failed) state.SkipWithError("a synthetic set failed");
    sets += s.read;
  }
  std::fclose(null);
  state.counters["sets/s"] =
      benchmark::Counter(static_cast<double>(sets), benchmark::Counter::kIsRate);
}

// The target: >= 100,000 sets/s on 2 cores with {1,uc,0} only.
void BM_BatchThroughput(benchmark::State& state) {
  BatchOptions o = Options();
  o.threads = static_cast<int>(state.range(1));
  RunOnce(state, SyntheticFile(static_cast<std::size_t>(state.range(0)), 3), o);
}
BENCHMARK(BM_BatchThroughput)
    ->ArgNames({"sets", "threads"})
    ->Args({10000, 1})
    ->Args({10000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// Cost against the number of sets: should be linear (constant sets/s).
void BM_BatchSets(benchmark::State& state) {
  RunOnce(state, SyntheticFile(static_cast<std::size_t>(state.range(0)), 3), Options());
}
BENCHMARK(BM_BatchSets)
    ->ArgName("sets")
    ->Arg(1000)
    ->Arg(3000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// Cost against the records per set (2000 sets): each stage-2 record adds one
// residual, i.e. one {1,uc,0} solve per Ceres evaluation, plus a MinimumTime.
void BM_BatchRecordsPerSet(benchmark::State& state) {
  RunOnce(state, SyntheticFile(2000, static_cast<std::size_t>(state.range(0))), Options());
}
BENCHMARK(BM_BatchRecordsPerSet)
    ->ArgName("records")
    ->DenseRange(2, 8, 2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// The reader alone (parse and group, no fits): the ceiling the pipeline could
// reach if calibration were free.
void BM_BatchReadOnly(benchmark::State& state) {
  const std::string& path = SyntheticFile(10000, 3);
  std::size_t sets = 0;
  for (auto _ : state) {
    RecordSetStream input(path);
    BatchItem item;
    while (input.Next(&item)) ++sets;
  }
  state.counters["sets/s"] =
      benchmark::Counter(static_cast<double>(sets), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BatchReadOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

// One set end to end on one thread: FitSet + formatting, for the per-set cost.
void BM_BatchFitOneSet(benchmark::State& state) {
  RecordSetStream input(SyntheticFile(1000, 3));
  BatchItem item;
  input.Next(&item);
  const BatchOptions o = Options();
  for (auto _ : state) benchmark::DoNotOptimize(FormatOutcome(FitSet(item, o), o));
}
BENCHMARK(BM_BatchFitOneSet)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace swimfit
