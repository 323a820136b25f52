// The read side the gRPC handlers use beyond the job queue: listings, results and artifacts.
// SqliteStore is the real one (read-only connections; committed data only); handler unit tests
// use tests/server/memory_store.h. Thread safety: every method may be called concurrently.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/store/records.h"

namespace bpmcal::server {

struct JobFilter {
  v1::JobState state = v1::JOB_STATE_UNSPECIFIED;  // UNSPECIFIED = any
  std::string campaign_id;                         // "" = any
  uint32_t limit = 100;
};

struct StoredResult {
  std::string lease_id;
  std::string result_blob;  // serialized bpmcal.v1.SimulationResult
};

struct Artifact {
  std::string kind;
  std::string bytes;
};

class ReadStore {
 public:
  virtual ~ReadStore() = default;

  // The job `id`, or nullopt when there is none. INTERNAL / UNAVAILABLE on a store failure.
  virtual absl::StatusOr<std::optional<JobRecord>> FindJob(const std::string& id) = 0;
  // Jobs matching `filter`, newest first (by seq), at most filter.limit.
  virtual absl::StatusOr<std::vector<JobRecord>> ListJobs(const JobFilter& filter) = 0;
  // The recorded result of `job_id`; NOT_FOUND if the job has none.
  virtual absl::StatusOr<StoredResult> GetResult(const std::string& job_id) = 0;
  // The artifact with this content hash, or nullopt.
  virtual absl::StatusOr<std::optional<Artifact>> GetArtifact(const std::string& sha256) = 0;
};

}  // namespace bpmcal::server
