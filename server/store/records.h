// Domain records the queue keeps and the store persists. Plain values; times are Unix ms.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/service.pb.h"

struct sqlite3;

namespace bpmcal::server {

// One job's row, without its spec blob (specs can be large and are read only when leased).
struct JobRecord {
  std::string id;   // "job-<seq>"
  int64_t seq = 0;  // submission order, FIFO dispatch
  v1::JobState state = v1::JOB_STATE_QUEUED;
  std::string name;
  std::string campaign_id;
  std::string idempotency_key;  // "" = none
  v1::JobRequirements requirements;
  uint32_t attempts = 0;  // leases handed out so far
  uint32_t max_attempts = 3;
  std::string lease_id;   // current lease; "" when not leased
  std::string worker_id;  // current or last lease holder
  int64_t lease_expires_ms = 0;
  bool cancel_requested = false;
  std::string error;  // last error
  v1::JobProgress progress;
  int64_t created_ms = 0;
  int64_t updated_ms = 0;
};

struct WorkerRecord {
  std::string id;
  std::string hostname;
  v1::Capabilities capabilities;
  int64_t registered_ms = 0;
  int64_t last_seen_ms = 0;
};

// ---- mutations: the only ways the queue changes the database ----

struct InsertJob {
  JobRecord job;
  std::string spec_blob;  // serialized bpmcal.v1.SimulationSpec
};
// Overwrites every mutable column of the job (state, lease, attempts, error, progress, ...).
struct UpdateJob {
  JobRecord job;
};
struct InsertResult {
  std::string job_id;
  std::string lease_id;
  std::shared_ptr<const v1::SimulationResult> result;  // curve rows are written from it
  std::string result_blob;                             // its serialization
  int64_t created_ms = 0;
};
struct UpsertWorker {
  WorkerRecord worker;
};
struct AppendEvent {
  int64_t time_ms = 0;
  std::string kind;
  std::string job_id;
  std::string worker_id;
  std::string lease_id;
  std::string message;
};
struct InsertArtifact {
  std::string sha256;
  std::string kind;
  std::shared_ptr<const std::string> bytes;
  int64_t created_ms = 0;
};

// Statements of another store module (server/store/campaign_store.cc) run on the writer
// connection inside the batch's transaction, so the single-writer rule holds for them too.
struct SqlMutation {
  std::function<absl::Status(sqlite3*)> apply;
};

using Mutation = std::variant<InsertJob, UpdateJob, InsertResult, UpsertWorker, AppendEvent,
                              InsertArtifact, SqlMutation>;

enum class Durability {
  // Committed (atomic, survives a process crash) but not fsynced: WAL with synchronous=NORMAL.
  // A power loss may undo it; used for leases and heartbeats, which at-least-once execution
  // tolerates (the job simply runs again).
  kRelaxed,
  // fsynced before the caller is answered: synchronous=FULL. Submissions, results, terminal
  // states.
  kDurable,
};

// Applied atomically: all of it or none.
struct WriteBatch {
  std::vector<Mutation> mutations;
  Durability durability = Durability::kDurable;
};

}  // namespace bpmcal::server
