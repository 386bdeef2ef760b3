// Benchmarks of `swimfit plan` and `swimfit simulate` (README, "Speed"):
// targets: a plan under 1 ms, a CVODES simulation of a 1500 m race under 50 ms.
#include <benchmark/benchmark.h>

#include "swimfit/planning/plan.hpp"
#include "swimfit/planning/simulate.hpp"

namespace swimfit {
namespace {

const ModelParameters kModel{0.32, 1.8024826393679263, 176.3212468134553};

// The whole plan: T*(D) by root finding over the exact {1,uc,0} solution,
// splits in a 25 m pool and the trajectory at 0.1 s.
void BM_Plan100m(benchmark::State& state) {
  const Pool pool = *ParsePool("25m");
  for (auto _ : state) benchmark::DoNotOptimize(MinimumTimePlan(kModel, 100.0, pool).time);
}
BENCHMARK(BM_Plan100m)->Unit(benchmark::kMicrosecond);

void BM_Plan1500m(benchmark::State& state) {
  const Pool pool = *ParsePool("25m");
  for (auto _ : state) benchmark::DoNotOptimize(MinimumTimePlan(kModel, 1500.0, pool).time);
}
BENCHMARK(BM_Plan1500m)->Unit(benchmark::kMicrosecond);

// CVODES, 1500 m in a 25 m pool (90 split crossings), the best even pace;
// range(0) = 1 also samples the trajectory at 0.1 s (a second run).
void BM_Simulate1500mEvenPace(benchmark::State& state) {
  SimulationOptions options;
  options.distance_m = 1500.0;
  options.pool = *ParsePool("25m");
  options.resolution = state.range(0) ? 0.1 : 0.0;
  Strategy even;
  even.kind = StrategyKind::kEvenPace;
  for (auto _ : state) benchmark::DoNotOptimize(Simulate(kModel, even, options).finish_time);
}
BENCHMARK(BM_Simulate1500mEvenPace)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Simulate100mAllOut(benchmark::State& state) {
  SimulationOptions options;
  options.distance_m = 100.0;
  options.resolution = 0.0;
  Strategy all_out;
  for (auto _ : state) benchmark::DoNotOptimize(Simulate(kModel, all_out, options).finish_time);
}
BENCHMARK(BM_Simulate100mAllOut)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace swimfit
