// The pool and job JSON the dashboard pages read (docs/dashboard.md "Endpoints"). Thread-safe
// (the queue and the store are).
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "server/queue/job_queue.h"
#include "server/store/read_store.h"

namespace bpmcal::server::http {

// Window over which GET /api/pool counts finished jobs for jobs_per_s.
inline constexpr int64_t kRateWindowMs = 60000;

// GET /api/pool: {"now_ms", "workers": [id, hostname, backend, device, device_memory_bytes,
// threads, max_batch, version, status ("alive" | "stopped" | "lost"), last_seen_ms,
// jobs: [id, name, fraction, steps_per_s]], "queue": {queued, leased (live jobs now),
// submitted, started, succeeded, failed, cancelled, requeued, leases_expired (since the
// coordinator started)}, "workers_alive", "jobs_per_s": jobs that ended SUCCEEDED or FAILED in
// the last kRateWindowMs (by their update time, `now_ms` the Unix time in ms) / 60 s}.
// A store failure is returned as is.
absl::StatusOr<std::string> PoolJson(JobQueue& queue, ReadStore& store, int64_t now_ms);

// GET /api/jobs/{id}: {"job": {id, name, state, campaign_id, attempts, max_attempts,
// worker_id, error, fraction, created_ms, updated_ms}, "result": null until SUCCEEDED, else
// {"curve": {time_s, displacement_m, piston_force_n, strain, stress_pa} (arrays),
// "bond_stats": {displacement_m, intact, quasi_broken_compression, quasi_broken_tension,
// removed} (arrays, one entry per sample), "facts": RunFacts as protobuf JSON}}.
// NOT_FOUND for an unknown job.
absl::StatusOr<std::string> JobJson(ReadStore& store, const std::string& id);

}  // namespace bpmcal::server::http
