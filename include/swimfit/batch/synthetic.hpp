// Synthetic record sets generated from the model itself, with known a, b and
// E0: the ground truth for the batch tests and the benchmarks.
//
// Set i draws b uniformly in [b_min, b_max] and the critical distance
// Dmax = E0/b uniformly in [dmax_min, dmax_max] (E0 = b*Dmax). Dmax in
// (50, 100) m keeps the set inside the paper's regime: the 50 m sprint is
// swum at full thrust (stage 1's assumption needs Dmax >= 50) and the 100 m is
// not (the feasible E0 interval needs Dmax < 100). The default upper end of
// 92 m also keeps the 100 m record out of the {1,0} gap just after Tc
// (control/optimal.hpp). Times are the model's minimum times T*(d) under
// {1,uc,0}, plus, if asked, uniform noise of +-time_noise seconds.
#ifndef SWIMFIT_BATCH_SYNTHETIC_HPP_
#define SWIMFIT_BATCH_SYNTHETIC_HPP_

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "swimfit/control/optimal.hpp"
#include "swimfit/io/records.hpp"

namespace swimfit {

struct SyntheticOptions {
  std::size_t sets = 1000;
  std::vector<double> distances{50.0, 100.0, 200.0};  // m, the shortest is the sprint
  double a = 0.32;
  double b_min = 1.4, b_max = 2.2;          // N/kg
  double dmax_min = 60.0, dmax_max = 92.0;  // m
  double time_noise = 0.0;                  // s, uniform +-time_noise on every time
  std::uint64_t seed = 1;
  int threads = 0;  // WriteSyntheticCsv: 0 = all cores
};

struct SyntheticSet {
  std::string id;                   // "s000042"
  ModelParameters truth;            // a, b, E0 the times come from
  std::vector<double> exact_times;  // T*(d), before noise
  std::vector<Record> records;      // with noise, set = id
};

// Throws Error(kUsage) unless sets, distances (2 to
// kMaxSyntheticDistances, distinct, each in kDistanceRange), a (kDragRange)
// and the noise (0 to 10 s) are valid. WriteSyntheticCsv checks first.
void ValidateSyntheticOptions(const SyntheticOptions& options);

// Set `index` of the stream: depends only on (options, index), so any slice
// of a large synthetic file can be regenerated on its own.
SyntheticSet MakeSyntheticSet(const SyntheticOptions& options, std::size_t index);

// A batch file: header "set,distance_m,time", then every set's rows, times
// with 9 decimals (1e-9 s: exact for the tests). Generated in parallel in
// blocks, written in order.
void WriteSyntheticCsv(const SyntheticOptions& options, std::FILE* out);

}  // namespace swimfit

#endif  // SWIMFIT_BATCH_SYNTHETIC_HPP_
