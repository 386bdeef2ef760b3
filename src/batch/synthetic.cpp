#include "swimfit/batch/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "swimfit/control/structure.hpp"
#include "swimfit/uncertainty/random.hpp"

namespace swimfit {

SyntheticSet MakeSyntheticSet(const SyntheticOptions& o, std::size_t index) {
  std::mt19937_64 rng(MixSeed(o.seed, index));
  SyntheticSet s;
  s.id = fmt::format("s{:07d}", index);
  s.truth.a = o.a;
  s.truth.b = Uniform(rng, o.b_min, o.b_max);
  s.truth.E0 = s.truth.b * Uniform(rng, o.dmax_min, o.dmax_max);
  static const Structure kCruiseGlide = Structure::Parse("1,uc,0");
  std::vector<double> distances = o.distances;
  std::sort(distances.begin(), distances.end());
  for (double d : distances) {
    const double t = MinimumTime(kCruiseGlide, s.truth, d);
    if (!std::isfinite(t)) throw std::invalid_argument(fmt::format("{:g} m is out of reach", d));
    s.exact_times.push_back(t);
    Record r;
    r.distance_m = d;
    // Always draw, so that the truth of set i is the same with and without noise.
    const double noise = Uniform(rng, -1.0, 1.0) * o.time_noise;
    r.time_s = t + noise;
    r.time_text = fmt::format("{:.9f}", r.time_s);
    r.set = s.id;
    s.records.push_back(std::move(r));
  }
  return s;
}

void WriteSyntheticCsv(const SyntheticOptions& o, std::FILE* out) {
  std::fputs("set,distance_m,time\n", out);
  const int threads = o.threads > 0 ? o.threads
                                    : std::max(1u, std::thread::hardware_concurrency());
  // Blocks keep memory flat however many sets are asked for.
  constexpr std::size_t kBlock = 8192;
  std::vector<std::string> text(kBlock);
  for (std::size_t first = 0; first < o.sets; first += kBlock) {
    const std::size_t n = std::min(kBlock, o.sets - first);
    std::vector<std::thread> workers;
    for (int w = 0; w < threads; ++w) {
      workers.emplace_back([&, w] {
        for (std::size_t i = w; i < n; i += threads) {
          const SyntheticSet s = MakeSyntheticSet(o, first + i);
          std::string& t = text[i];
          t.clear();
          for (const Record& r : s.records) {
            t += fmt::format("{},{:g},{}\n", s.id, r.distance_m, r.time_text);
          }
        }
      });
    }
    for (auto& w : workers) w.join();
    for (std::size_t i = 0; i < n; ++i) std::fwrite(text[i].data(), 1, text[i].size(), out);
  }
}

}  // namespace swimfit
