// The one rule for how many OpenMP threads a CPU run uses. RunSimulation applies it; bpmcal-sim
// and bpmcal-worker pass their --threads through it (never omp_get_max_threads() directly), so
// a job gets the same team on either path. docs/performance.md "Threads" has the measurements
// behind it.
#pragma once

#include <cstdint>

namespace bpmcal {

// Interactions (particles + bonds) per thread below which another thread costs more in team
// barriers than it saves: each step has several barriers, and on a shared machine a barrier
// waits for a descheduled thread for a whole scheduler slice (ms), against µs of work.
inline constexpr int64_t kInteractionsPerThread = 2000;

// Cores this process may run on (the affinity mask: taskset, cgroup cpusets, Slurm), >= 1.
int UsableCores();

// Team size for a run of `interactions` particles + bonds. `max_threads` is an upper bound
// (0 = no bound beyond the machine: OMP_NUM_THREADS if set, else the usable cores):
//   min(max_threads, usable cores, 1 + interactions / kInteractionsPerThread), at least 1.
// More threads than usable cores are never used: oversubscribed OpenMP barriers turned a 2.7 s
// job into 104 s on a 2-core machine. Negative max_threads are treated as 0. Thread-safe.
int ThreadsForRun(int max_threads, int64_t interactions);

// The bound itself, without the size rule: min(max_threads or OMP default, usable cores).
// What a worker advertises as its thread count. Thread-safe.
int ThreadLimit(int max_threads);

}  // namespace bpmcal
