#include "swimfit/core/parallel.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

namespace swimfit {

int ResolveThreads(int threads) {
  return threads > 0 ? threads
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& body) {
  const int t =
      static_cast<int>(std::min<std::size_t>(n, static_cast<std::size_t>(ResolveThreads(threads))));
  // One thread too runs in an arena of its own, so that a ParallelForWithin
  // inside it stays on that thread.
  tbb::task_arena arena(std::max(t, 1));
  arena.execute([&] { ParallelForWithin(n, body); });
}

void ParallelForWithin(std::size_t n, const std::function<void(std::size_t)>& body) {
  // A context of its own: a loop nested in work that is cancelled (a batch
  // pipeline whose reader threw) would otherwise inherit the cancellation,
  // skip the bodies it had not started and return as if it had run them.
  // Its own exceptions still cancel it and are rethrown here.
  tbb::task_group_context context(tbb::task_group_context::isolated);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, n, 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) body(i);
      },
      tbb::simple_partitioner(), context);
}

void ParallelForWithinInOrder(std::size_t n, const std::function<void(std::size_t)>& body) {
  std::vector<std::exception_ptr> failures(n);
  ParallelForWithin(n, [&](std::size_t i) {
    try {
      body(i);
    } catch (...) {
      failures[i] = std::current_exception();
    }
  });
  for (const std::exception_ptr& failure : failures) {
    if (failure) std::rethrow_exception(failure);
  }
}

}  // namespace swimfit
