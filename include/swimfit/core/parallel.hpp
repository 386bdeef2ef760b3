// A parallel for over [0, n) with std::thread: the one pattern the
// uncertainty code needs (independent fits, results stored by index).
#ifndef SWIMFIT_CORE_PARALLEL_HPP_
#define SWIMFIT_CORE_PARALLEL_HPP_

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace swimfit {

inline int ResolveThreads(int threads) {
  return threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Calls body(i) for every i, on up to `threads` threads (0: all cores),
// handing out indices dynamically so uneven fits balance. `body` must not
// throw.
template <typename Body>
void ParallelFor(std::size_t n, int threads, const Body& body) {
  const std::size_t t = std::min<std::size_t>(n, static_cast<std::size_t>(ResolveThreads(threads)));
  if (t <= 1) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> workers;
  for (std::size_t w = 0; w < t; ++w) {
    workers.emplace_back([&] {
      for (std::size_t i; (i = next.fetch_add(1)) < n;) body(i);
    });
  }
  for (auto& w : workers) w.join();
}

}  // namespace swimfit

#endif  // SWIMFIT_CORE_PARALLEL_HPP_
