#include "swimfit/batch/synthetic.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "swimfit/control/structure.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/parallel.hpp"
#include "swimfit/core/random.hpp"

namespace swimfit {

void ValidateSyntheticOptions(const SyntheticOptions& o) {
  const auto fail = [](const std::string& reason) {
    throw Error(ErrorKind::kUsage, "", 0, reason);
  };
  if (o.sets < 1 || o.sets > kMaxSyntheticSets) {
    fail(fmt::format("the number of sets must be between 1 and {}", kMaxSyntheticSets));
  }
  if (const std::string r = OutOfRange(kDragRange, o.a, "--drag"); !r.empty()) fail(r);
  if (!(o.time_noise >= 0.0 && o.time_noise <= 10.0)) {
    fail(fmt::format("--noise = {} must be between 0 and 10 s", o.time_noise));
  }
  if (o.distances.size() < 2 || o.distances.size() > kMaxSyntheticDistances) {
    fail(fmt::format("--distances needs between 2 and {} distances", kMaxSyntheticDistances));
  }
  std::vector<double> sorted = o.distances;
  for (double d : sorted) {
    if (const std::string r = OutOfRange(kDistanceRange, d, "--distances"); !r.empty()) fail(r);
  }
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
    fail("--distances lists a distance twice");
  }
}

SyntheticSet MakeSyntheticSet(const SyntheticOptions& o, std::size_t index) {
  std::mt19937_64 rng(MixSeed(o.seed, index));
  SyntheticSet s;
  s.id = fmt::format("s{:07d}", index);
  s.truth.a = o.a;
  s.truth.b = Uniform(rng, o.b_min, o.b_max);
  s.truth.E0 = s.truth.b * Uniform(rng, o.dmax_min, o.dmax_max);
  std::vector<double> distances = o.distances;
  std::sort(distances.begin(), distances.end());
  for (double d : distances) {
    const double t = MinimumTime(CruiseGlide(), s.truth, d);
    if (!std::isfinite(t)) {
      throw Error(ErrorKind::kUsage, "", 0,
                  fmt::format("--distances: {:g} m is out of the model's reach", d));
    }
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
  ValidateSyntheticOptions(o);
  std::fputs("set,distance_m,time\n", out);
  // Blocks keep memory flat however many sets are asked for.
  constexpr std::size_t kBlock = 8192;
  std::vector<std::string> text(kBlock);
  for (std::size_t first = 0; first < o.sets; first += kBlock) {
    const std::size_t n = std::min(kBlock, o.sets - first);
    ParallelFor(n, o.threads, [&](std::size_t i) {
      const SyntheticSet s = MakeSyntheticSet(o, first + i);
      std::string& t = text[i];
      t.clear();
      for (const Record& r : s.records) {
        t += fmt::format("{},{:g},{}\n", s.id, r.distance_m, r.time_text);
      }
    });
    for (std::size_t i = 0; i < n; ++i) std::fwrite(text[i].data(), 1, text[i].size(), out);
  }
}

}  // namespace swimfit
