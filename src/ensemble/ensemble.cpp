// The oneTBB side of liedyn/ensemble.hpp: the only translation unit that
// includes TBB, so the header (and its users) need no TBB include path.
#include "liedyn/ensemble.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include "liedyn/core/error.hpp"

namespace liedyn {

int ensembleThreads(const EnsembleOptions& options) {
  if (options.threads < 0) {
    detail::throwInvalid("runEnsemble: threads = ", options.threads,
                         " must be >= 1, or 0 for every core the process may use");
  }
  if (options.grain == 0) detail::throwInvalid("runEnsemble: grain must be >= 1 member per task");
  return options.threads == 0 ? tbb::info::default_concurrency() : options.threads;
}

namespace internal {

void parallelForEach(std::size_t n, const EnsembleOptions& options,
                     const std::function<void(std::size_t)>& body) {
  const int threads = ensembleThreads(options);
  if (threads == 1 || n <= 1) {  // in index order on the calling thread, no pool
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  // An arena of exactly `threads` slots (the calling thread is one of them),
  // whatever the global TBB default; simple_partitioner with the grain keeps
  // tasks at `grain` members, so that flights of unequal length balance.
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n, options.grain),
        [&](const tbb::blocked_range<std::size_t>& r) {
          for (std::size_t i = r.begin(); i != r.end(); ++i) body(i);
        },
        tbb::simple_partitioner());
  });
}

}  // namespace internal
}  // namespace liedyn
