#include "swimfit/uncertainty/monte_carlo.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <stdexcept>

#include "swimfit/core/json.hpp"
#include "swimfit/core/parallel.hpp"
#include "swimfit/core/random.hpp"

namespace swimfit {
namespace {

// What one sample's fit gives.
struct Sample {
  bool ok = false;
  std::string failure;
  FitSummary fit;  // when ok
};

double Percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::nan("");
  const double h = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

nlohmann::json DistributionJson(const Distribution& d) {
  return {{"n", d.n},       {"mean", d.mean}, {"std", d.std},
          {"p2.5", d.p2_5}, {"p50", d.p50},   {"p97.5", d.p97_5}};
}

}  // namespace

Distribution Summarize(std::vector<double> values) {
  Distribution d;
  d.n = values.size();
  if (values.empty()) {
    d.mean = d.std = d.p2_5 = d.p50 = d.p97_5 = std::nan("");
    return d;
  }
  std::sort(values.begin(), values.end());
  d.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  double ss = 0.0;
  for (double v : values) ss += (v - d.mean) * (v - d.mean);
  d.std = values.size() > 1 ? std::sqrt(ss / static_cast<double>(values.size() - 1)) : 0.0;
  d.p2_5 = Percentile(values, 0.025);
  d.p50 = Percentile(values, 0.5);
  d.p97_5 = Percentile(values, 0.975);
  return d;
}

MonteCarloResult RunMonteCarlo(const FitSpec& spec, const RecordSet& records,
                               const MonteCarloOptions& o, const SolverOptions& solver) {
  if (o.samples < 1) throw std::invalid_argument("Monte Carlo needs at least one sample");
  if (!(o.time_half_width >= 0.0) || !(o.time_sigma >= 0.0) || !(o.drag_rel_sigma >= 0.0) ||
      !std::isfinite(o.time_half_width + o.time_sigma + o.drag_rel_sigma)) {
    throw std::invalid_argument("Monte Carlo widths must be finite and non-negative");
  }

  const std::size_t n = static_cast<std::size_t>(o.samples);
  const std::size_t m = records.records.size();
  // Every perturbation first, in sample order, from one engine: the draws do
  // not depend on the order the fits run in.
  std::mt19937_64 rng(o.seed);
  std::vector<double> dt(n * m), drag(n);
  for (std::size_t s = 0; s < n; ++s) {
    for (std::size_t j = 0; j < m; ++j) {
      dt[s * m + j] = o.time_sigma > 0.0 ? o.time_sigma * StandardNormal(rng)
                                         : Uniform(rng, -o.time_half_width, o.time_half_width);
    }
    double a = spec.a;
    if (o.drag_rel_sigma > 0.0) {
      do {
        a = spec.a * (1.0 + o.drag_rel_sigma * StandardNormal(rng));
      } while (!(a > 0.0));
    }
    drag[s] = a;
  }

  std::vector<Sample> samples(n);
  std::mutex progress_mutex;
  std::size_t done = 0;
  ParallelFor(n, o.threads, [&](std::size_t s) {
    Sample& out = samples[s];
    try {
      FitSpec sspec = spec;
      sspec.a = drag[s];
      RecordSet perturbed = records;
      for (std::size_t j = 0; j < m; ++j) perturbed.records[j].time_s += dt[s * m + j];
      out.fit = CalibrateLean(sspec, perturbed, solver);
      out.ok = true;
    } catch (const std::exception& e) {
      out.failure = e.what();
    }
    if (o.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      o.progress(++done, n);
    }
  });

  MonteCarloResult result;
  result.options = o;
  result.samples = n;
  std::vector<double> a, b, Ve, r, E0;
  std::vector<std::vector<double>> times(m);
  std::map<std::string, std::size_t> winners;
  for (const Sample& s : samples) {
    if (!s.ok) {
      if (result.failed++ == 0) result.first_failure = s.failure;
      continue;
    }
    a.push_back(s.fit.a);
    b.push_back(s.fit.b);
    Ve.push_back(s.fit.Ve);
    r.push_back(s.fit.r);
    E0.push_back(s.fit.E0);
    ++winners[s.fit.structure];
    for (std::size_t j = 0; j < m && j < s.fit.predicted_times.size(); ++j) {
      times[j].push_back(s.fit.predicted_times[j]);
    }
  }
  result.a = Summarize(std::move(a));
  result.b = Summarize(std::move(b));
  result.Ve = Summarize(std::move(Ve));
  result.r = Summarize(std::move(r));
  result.E0 = Summarize(std::move(E0));
  for (std::size_t j = 0; j < m; ++j) {
    result.distances.push_back(records.records[j].distance_m);
    result.predicted_time.push_back(Summarize(std::move(times[j])));
  }
  result.winners.assign(winners.begin(), winners.end());
  std::sort(result.winners.begin(), result.winners.end(),
            [](const auto& x, const auto& y) { return x.second > y.second; });
  return result;
}

std::string DescribeMonteCarlo(const MonteCarloOptions& o) {
  const std::string time = o.time_sigma > 0.0 ? fmt::format("Gaussian sigma {:g} s", o.time_sigma)
                                              : fmt::format("uniform +-{:g} s", o.time_half_width);
  const std::string drag = o.drag_rel_sigma > 0.0
                               ? fmt::format("a*(1 + {:g} z), z ~ N(0,1)", o.drag_rel_sigma)
                               : std::string("fixed");
  return fmt::format("times {}, drag {}; {} samples, seed {}", time, drag, o.samples, o.seed);
}

std::string FormatMonteCarloReport(const MonteCarloResult& mc) {
  std::string out = "\nMonte Carlo uncertainty (" + DescribeMonteCarlo(mc.options) + ")\n";
  // Said beside the numbers, because the residual-scatter standard error of
  // the fit measures something else and can be thousands of times wider.
  out += fmt::format(
      "  what it measures: how far the records' timing{} alone moves the fit; the model's misfit\n"
      "  is not in it (the fit's standard error and the E0 each record implies alone are)\n",
      mc.options.drag_rel_sigma > 0.0 ? " and the drag's uncertainty" : "");
  out += fmt::format("  {} of {} samples fitted", mc.samples - mc.failed, mc.samples);
  if (mc.failed) out += fmt::format("; first failure: {}", mc.first_failure);
  out += "\n";
  out += fmt::format("  {:<16} {:>12} {:>12} {:>12} {:>12}\n", "quantity", "2.5 %", "median",
                     "97.5 %", "std");
  const auto row = [&](const std::string& name, const Distribution& d) {
    out += fmt::format("  {:<16} {:>12.6g} {:>12.6g} {:>12.6g} {:>12.4g}\n", name, d.p2_5, d.p50,
                       d.p97_5, d.std);
  };
  if (mc.options.drag_rel_sigma > 0.0) row("a (1/m)", mc.a);
  row("b (N/kg)", mc.b);
  row("Ve (m/s)", mc.Ve);
  row("r (1/s)", mc.r);
  row("E0 (J/kg)", mc.E0);
  for (std::size_t j = 0; j < mc.distances.size(); ++j) {
    row(fmt::format("T*({:g} m) (s)", mc.distances[j]), mc.predicted_time[j]);
  }
  out += "  winning structure:";
  for (const auto& [s, count] : mc.winners) out += fmt::format(" {{{}}} {}", s, count);
  out += "\n";
  return out;
}

std::string MonteCarloCsv(const MonteCarloResult& mc) {
  std::string out = "quantity,unit,p2_5,p50,p97_5,std,n\n";
  const auto row = [&](const std::string& name, const char* unit, const Distribution& d) {
    out += fmt::format("{},{},{:.9g},{:.9g},{:.9g},{:.4g},{}\n", name, unit, d.p2_5, d.p50, d.p97_5,
                       d.std, d.n);
  };
  if (mc.options.drag_rel_sigma > 0.0) row("a", "1/m", mc.a);
  row("b", "N/kg", mc.b);
  row("Ve", "m/s", mc.Ve);
  row("r", "1/s", mc.r);
  row("E0", "J/kg", mc.E0);
  for (std::size_t j = 0; j < mc.distances.size(); ++j) {
    row(fmt::format("T_{:g}m", mc.distances[j]), "s", mc.predicted_time[j]);
  }
  return out;
}

std::string MonteCarloJson(const MonteCarloResult& mc) {
  nlohmann::json j;
  j["samples"] = mc.samples;
  j["failed"] = mc.failed;
  if (mc.failed) j["first_failure"] = mc.first_failure;
  j["seed"] = mc.options.seed;
  j["time_noise"] =
      mc.options.time_sigma > 0.0
          ? nlohmann::json{{"kind", "gaussian"}, {"sigma_s", mc.options.time_sigma}}
          : nlohmann::json{{"kind", "uniform"}, {"half_width_s", mc.options.time_half_width}};
  j["drag_rel_sigma"] = mc.options.drag_rel_sigma;
  j["a"] = DistributionJson(mc.a);
  j["b"] = DistributionJson(mc.b);
  j["Ve"] = DistributionJson(mc.Ve);
  j["r"] = DistributionJson(mc.r);
  j["E0"] = DistributionJson(mc.E0);
  nlohmann::json times = nlohmann::json::array();
  for (std::size_t k = 0; k < mc.distances.size(); ++k) {
    nlohmann::json t = DistributionJson(mc.predicted_time[k]);
    t["distance_m"] = mc.distances[k];
    times.push_back(t);
  }
  j["predicted_time_s"] = times;
  nlohmann::json w = nlohmann::json::object();
  for (const auto& [s, count] : mc.winners) w[s] = count;
  j["winners"] = w;
  return DumpJson(j, -1);
}

}  // namespace swimfit
