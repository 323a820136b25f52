#include "solver/scenario/threads.h"

#include <omp.h>

#include <algorithm>

namespace bpmcal {

int UsableCores() {
  // libgomp derives omp_get_num_procs() from sched_getaffinity, so taskset/cpusets count.
  return std::max(1, omp_get_num_procs());
}

int ThreadLimit(int max_threads) {
  const int requested = max_threads > 0 ? max_threads : omp_get_max_threads();
  return std::max(1, std::min(requested, UsableCores()));
}

int ThreadsForRun(int max_threads, int64_t interactions) {
  const int64_t useful = 1 + std::max<int64_t>(0, interactions) / kInteractionsPerThread;
  return static_cast<int>(
      std::max<int64_t>(1, std::min<int64_t>(ThreadLimit(max_threads), useful)));
}

}  // namespace bpmcal
