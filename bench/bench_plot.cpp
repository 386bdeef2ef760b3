// Figures of a fit (README, "Speed": all figures of a fit in under a second).
// The fit itself is done once, outside the timing: `swimfit fit --plots`
// pays for it anyway, and BM_Calibration times it.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"
#include "swimfit/plotting/figures.hpp"
#include "swimfit/plotting/gnuplot.hpp"

namespace swimfit {
namespace {

namespace fs = std::filesystem;

const FitResult& Fit() {
  static const FitResult fit = [] {
    const FitSpec spec = ReadSpec(std::string(SWIMFIT_SOURCE_DIR) + "/fits/wang2006.toml");
    return Calibrate(spec, ReadRecords(spec.records_path));
  }();
  return fit;
}

// CPU time (user + system) of the children waited for so far.
double ChildCpuSeconds() {
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string BenchDir() {
  return (fs::temp_directory_path() / ("swimfit_bench_plot_" + std::to_string(::getpid())))
      .string();
}

// The data of all six figures (solvers, sampling, CSV and scripts), no gnuplot.
void BM_FitFigureData(benchmark::State& state) {
  const FitResult& fit = Fit();
  for (auto _ : state) {
    const auto figures = FitFigures(fit);
    std::size_t bytes = 0;
    for (const auto& f : figures) bytes += f.data.ToCsv().size() + GnuplotScript(f).size();
    benchmark::DoNotOptimize(bytes);
  }
}
BENCHMARK(BM_FitFigureData)->Unit(benchmark::kMillisecond);

// Figure 1 alone with every candidate solved at every tf (--all-candidates).
void BM_Figure1AllCandidates(benchmark::State& state) {
  const FitResult& fit = Fit();
  FigureOptions options;
  options.switch_all_candidates = true;
  for (auto _ : state) benchmark::DoNotOptimize(SwitchTimesFigure(fit, options).data.columns());
}
BENCHMARK(BM_Figure1AllCandidates)->Unit(benchmark::kMillisecond)->Iterations(2);

// Everything `swimfit plot` does after the fit: data, CSV, scripts, gnuplot
// rendering SVG and PNG of all six figures. Wall time (gnuplot runs in child
// processes, in parallel).
void BM_AllFiguresOfAFit(benchmark::State& state) {
  const FitResult& fit = Fit();
  const std::string dir = BenchDir();
  const double before = ChildCpuSeconds();
  for (auto _ : state) RenderFigures(FitFigures(fit), dir);
  // gnuplot's CPU time, which the wall time hides when the machine is busy:
  // on an idle machine with n cores the wall time is about this over n, plus
  // the data.
  state.counters["gnuplot_cpu_ms"] = benchmark::Counter(1e3 * (ChildCpuSeconds() - before) /
                                                        static_cast<double>(state.iterations()));
  std::error_code ec;
  fs::remove_all(dir, ec);
}
BENCHMARK(BM_AllFiguresOfAFit)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

}  // namespace
}  // namespace swimfit
