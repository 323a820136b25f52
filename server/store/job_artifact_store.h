// JobArtifactStore: files a job's run produced beside its result (VTK snapshots), in the
// job_artifacts table of migrations/0008_job_artifacts.sql over SqliteStore. The bytes live in
// the content-addressed artifacts table (one copy per distinct content); a link row names them
// for one (job, lease, file name). Writes go through SqliteStore's single writer (one relaxed
// batch per file, made durable by the result's commit after it), reads through its read-only
// connections. Thread-safe; `store` must outlive
// this.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/store/sqlite_store.h"

namespace bpmcal::server {

// Most bytes the files of one lease may hold together (the worker's own budget, --vtk-mib,
// is smaller by default; this protects the database from a worker that ignores it).
inline constexpr int64_t kMaxJobArtifactBytes = int64_t{1} << 30;

struct JobArtifactRecord {
  std::string name;  // e.g. "vtk/particles_000003.vtp"
  std::string kind;  // e.g. "vtk"
  std::string sha256;
  int64_t size_bytes = 0;
};

class JobArtifactStore {
 public:
  explicit JobArtifactStore(SqliteStore* store) : store_(store) {}

  // Stores `bytes` under `sha256` (kept if already there) and links it as `name` of the job's
  // lease, replacing that lease's earlier file of the same name; one transaction.
  // RESOURCE_EXHAUSTED when the lease's files would pass kMaxJobArtifactBytes together. The
  // caller has checked the lease, the name and the hash (the service layer does).
  absl::Status Put(const std::string& job_id, const std::string& lease_id, const std::string& name,
                   const std::string& sha256, const std::string& kind,
                   std::shared_ptr<const std::string> bytes, int64_t now_ms);

  // The files of the lease whose result was recorded for `job_id`, by name; empty when the job
  // has no result (or its run wrote none). INTERNAL on a store failure.
  absl::StatusOr<std::vector<JobArtifactRecord>> ListRecorded(const std::string& job_id);

 private:
  SqliteStore* const store_;
};

}  // namespace bpmcal::server
