// Google Benchmark suite: `build/bench/swimfit_bench` (see README, "Speed").
#include <benchmark/benchmark.h>

#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/control/optimal.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/model/arcs.hpp"
#include "swimfit/ode/cvodes_integrator.hpp"

namespace swimfit {
namespace {

constexpr double kA = 0.32;
constexpr double kB = 1.8024826393679267;  // fitted to 50 m in 21.98 s

void BM_FullThrust(benchmark::State& state) {
  double tau = 21.98;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tau);  // opaque input: no constant folding
    benchmark::DoNotOptimize(FullThrust(kA, kB, 0.3, tau));
  }
}
BENCHMARK(BM_FullThrust);

void BM_FullThrustDurationToDistance(benchmark::State& state) {
  double d = 50.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(d);
    benchmark::DoNotOptimize(FullThrustDurationToDistance(kA, kB, 0.0, d));
  }
}
BENCHMARK(BM_FullThrustDurationToDistance);

void BM_Glide(benchmark::State& state) {
  double tau = 0.7;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tau);
    benchmark::DoNotOptimize(Glide(kA, 2.27, tau));
  }
}
BENCHMARK(BM_Glide);

// D*(tf) of {1,uc,0}: the Pontryagin solution.
void BM_OptimalDistanceCruiseGlide(benchmark::State& state) {
  const ModelParameters p{kA, kB, 176.0};
  for (auto _ : state) benchmark::DoNotOptimize(SolveCruiseGlide(p, 48.30).distance);
}
BENCHMARK(BM_OptimalDistanceCruiseGlide);

// A generic candidate's global solve (grid + BFGS), for comparison.
void BM_OptimalDistanceGeneric(benchmark::State& state) {
  const ModelParameters p{kA, kB, 176.0};
  const Structure s = PaperCandidates()[static_cast<std::size_t>(state.range(0))];
  state.SetLabel(s.ToPaperString());
  for (auto _ : state) benchmark::DoNotOptimize(SolveCandidate(s, p, 48.30).distance);
}
BENCHMARK(BM_OptimalDistanceGeneric)->DenseRange(2, 9);

FitSpec WangSpec() { return ReadSpec(std::string(SWIMFIT_SOURCE_DIR) + "/fits/wang2006.toml"); }

// Both stages; range(0) = 1: all ten candidates, 0: {1,uc,0} only. No grid,
// no reference evaluations, no plans: the calibration itself.
void BM_Calibration(benchmark::State& state) {
  FitSpec spec = WangSpec();
  const RecordSet records = ReadRecords(spec.records_path);
  spec.grid_step.reset();
  spec.reference_E0.reset();
  spec.plan_times.clear();
  if (state.range(0) == 0) spec.candidates = {CruiseGlide()};
  state.SetLabel(state.range(0) ? "all ten candidates" : "{1,uc,0} only");
  for (auto _ : state) benchmark::DoNotOptimize(Calibrate(spec, records).model.E0);
}
BENCHMARK(BM_Calibration)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The lean calibration of {1,uc,0} (both stages, the predicted times, no
// standard errors or plans): what batch runs and Monte Carlo do per set.
// The certified TinySolver fit (calibration/cruise_glide_fit.hpp).
void BM_CalibrationLean(benchmark::State& state) {
  FitSpec spec = WangSpec();
  const RecordSet records = ReadRecords(spec.records_path);
  spec.grid_step.reset();
  spec.reference_E0.reset();
  spec.plan_times.clear();
  spec.candidates = {CruiseGlide()};
  for (auto _ : state) {
    benchmark::DoNotOptimize(CalibrateLean(spec, records).E0);
  }
}
BENCHMARK(BM_CalibrationLean)->Unit(benchmark::kMicrosecond);

// The lean {1,uc,0} evaluation of one record: D*(tf) and its derivatives.
void BM_CruiseGlideOptimum(benchmark::State& state) {
  const ModelParameters p{kA, kB, 176.0};
  double tf = 48.30;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tf);
    benchmark::DoNotOptimize(CruiseGlideOptimum(p, tf).distance);
  }
}
BENCHMARK(BM_CruiseGlideOptimum);

// The paper's grid method (step 1 J/kg) against the continuous fit, {1,uc,0}.
void BM_GridMethod(benchmark::State& state) {
  const std::vector<Record> records = ReadRecords(WangSpec().records_path).records;
  const std::vector<Record> longer(records.begin() + 1, records.end());
  const ModelParameters model{kA, kB, 0.0};
  const std::vector<Structure> cands{CruiseGlide()};
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        FitEnergyOnGrid(cands, model, longer, ResidualKind::kRelative, {90.124, 202.719}, 1.0).E0);
  }
}
BENCHMARK(BM_GridMethod)->Unit(benchmark::kMicrosecond);

void BM_ContinuousFit(benchmark::State& state) {
  const std::vector<Record> records = ReadRecords(WangSpec().records_path).records;
  const std::vector<Record> longer(records.begin() + 1, records.end());
  const ModelParameters model{kA, kB, 0.0};
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        FitEnergy(CruiseGlide(), model, longer, ResidualKind::kRelative, {90.124, 202.719})
            .E0.value);
  }
}
BENCHMARK(BM_ContinuousFit)->Unit(benchmark::kMicrosecond);

// The same {1,uc,0} trajectory at tf = 48.30 s: closed form against CVODES.
void BM_TrajectoryCvodes(benchmark::State& state) {
  const ModelParameters p{kA, kB, 176.0};
  const CandidateSolution sol = SolveCruiseGlide(p, 48.30);
  std::vector<ControlPiece> pieces;
  for (const auto& arc : sol.arcs) {
    if (arc.t_end > arc.t_start) pieces.push_back({arc.t_end, arc.u});
  }
  const CvodesIntegrator cvodes;
  for (auto _ : state) benchmark::DoNotOptimize(cvodes.Integrate(kA, kB, 176.0, pieces, 48.30).D);
}
BENCHMARK(BM_TrajectoryCvodes)->Unit(benchmark::kMicrosecond);

void BM_TrajectoryClosedForm(benchmark::State& state) {
  const ModelParameters p{kA, kB, 176.0};
  const CandidateSolution sol = SolveCruiseGlide(p, 48.30);
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        EvaluateStructure<double>(sol.structure, sol.fractions.data(), kA, kB, 176.0, 48.30));
  }
}
BENCHMARK(BM_TrajectoryClosedForm);

}  // namespace
}  // namespace swimfit
