// The storage interface the job queue is written against. SqliteStore is the real one;
// tests use an in-memory fake. Thread safety: every method may be called concurrently.
#pragma once

#include <cstdint>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/store/records.h"

namespace bpmcal::server {

class JobStore {
 public:
  virtual ~JobStore() = default;

  // Queues `batch`. Batches are applied in the order Submit was called (callers that need
  // an order must call Submit under their own lock). The future becomes ready when the batch
  // is committed with its durability; it carries the batch's error, in which case nothing of
  // the batch was applied.
  virtual std::shared_future<absl::Status> Submit(WriteBatch batch) = 0;

  // ---- reads: see committed data only ----
  // Jobs in QUEUED or LEASED state (what the queue keeps in memory), ordered by seq.
  virtual absl::StatusOr<std::vector<JobRecord>> LoadActiveJobs() = 0;
  virtual absl::StatusOr<std::vector<WorkerRecord>> LoadWorkers() = 0;
  // Largest job seq ever used (0 for an empty database).
  virtual absl::StatusOr<int64_t> MaxJobSeq() = 0;
  virtual absl::StatusOr<std::optional<JobRecord>> FindJob(const std::string& id) = 0;
  virtual absl::StatusOr<std::optional<JobRecord>> FindJobByIdempotencyKey(
      const std::string& key) = 0;
  // The serialized spec of job `id`; NOT_FOUND if there is no such job.
  virtual absl::StatusOr<std::string> LoadSpec(const std::string& id) = 0;
};

}  // namespace bpmcal::server
