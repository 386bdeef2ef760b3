// Parallel loops over independent work items, on oneTBB.
#ifndef SWIMFIT_CORE_PARALLEL_HPP_
#define SWIMFIT_CORE_PARALLEL_HPP_

#include <cstddef>
#include <functional>

namespace swimfit {

// `threads` itself when positive, else the number of cores (at least 1).
int ResolveThreads(int threads);

// Calls body(i) for every i in [0, n), on up to `threads` threads (0: all
// cores), one index per task so that uneven fits balance. The first
// exception a body throws cancels the rest and is rethrown here.
void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& body);

// Calls body(i) for every i in [0, n) as tasks of the calling thread's
// threads: inside a ParallelFor on its threads (one, when it runs on one),
// elsewhere on all cores. For a few independent pieces of work inside a
// computation that may itself be one of many run in parallel. Exceptions
// as ParallelFor. Every body runs even when the work around it is cancelled:
// the loop has a cancellation context of its own.
void ParallelForWithin(std::size_t n, const std::function<void(std::size_t)>& body);

// ParallelForWithin, but every body runs whatever another throws, and the
// exception of the lowest index is rethrown: the error a loop in order would
// give, the same however the tasks ran.
void ParallelForWithinInOrder(std::size_t n, const std::function<void(std::size_t)>& body);

}  // namespace swimfit

#endif  // SWIMFIT_CORE_PARALLEL_HPP_
