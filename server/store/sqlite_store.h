// SqliteStore: the coordinator's database. The only writer of the SQLite file.
//
// Concurrency contract
// - One writer connection, owned by one writer thread. Submit() queues a batch; the writer
//   thread takes every batch queued so far and applies them in ONE transaction
//   (BEGIN IMMEDIATE ... COMMIT: group commit), each batch inside its own SAVEPOINT so a
//   failing batch is rolled back alone. A group is committed with synchronous=FULL if any of
//   its batches asks for Durability::kDurable, else NORMAL. Callers are answered (their
//   future made ready) only after the commit returned, i.e. after the fsync for FULL.
//   Measured on the 2-core dev VM (python sqlite3, WAL, one-row commits): FULL 0.21 ms when
//   the disk was quiet, 5.3 ms while other builds loaded it; NORMAL 0.03 ms. A single
//   sequential client is therefore bound by one fsync per result; grouping is what lets many
//   workers share each fsync.
// - Reads use a pool of read-only connections (WAL readers never block the writer) and see
//   committed data only.
// - WAL checkpoints run on a separate checkpointer thread and connection (PASSIVE, started
//   when the WAL passes kCheckpointPages after a commit), not inside a commit: SQLite's
//   auto-checkpoint would make the commit that crosses the threshold also copy and fsync the
//   database file, a latency spike on a result's reply.
// - All methods are thread-safe. The destructor drains queued batches, then closes.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "common/metrics/metrics.h"
#include "server/store/db_checks.h"
#include "server/store/job_store.h"
#include "server/store/read_store.h"
#include "server/store/sqlite_util.h"

namespace bpmcal::server {

struct StoreOptions {
  DbCheck check = DbCheck::kQuick;  // start-up check (db_checks.h)
  // Bound of the -wal file. PASSIVE checkpoints start at 1000 pages (4 MiB) after a commit;
  // they never block but can be starved by a steady stream of commits and reads, and the
  // WAL then grows without bound (1.47 GB in issue 7's 930-job run). Once a commit leaves
  // the WAL above this size, the checkpointer runs a TRUNCATE checkpoint instead (it waits
  // for readers and briefly holds off the writer, then empties the file), and
  // journal_size_limit truncates the file to this size whenever SQLite resets it.
  int64_t wal_limit_bytes = 64 << 20;
};

class SqliteStore final : public JobStore, public ReadStore {
 public:
  // Opens (creating if missing, mode 0600) the database at `path`, checks it (db_checks.h:
  // writable, then `check`), sets WAL, busy_timeout and applies the embedded migrations.
  // FAILED_PRECONDITION if the file cannot be written or the schema is newer than this
  // binary's; DATA_LOSS if the check finds damage; INTERNAL for an unreadable file or a
  // failing migration.
  static absl::StatusOr<std::unique_ptr<SqliteStore>> Open(const std::string& path,
                                                           StoreOptions options = {});
  ~SqliteStore() override;

  std::shared_future<absl::Status> Submit(WriteBatch batch) override;
  absl::StatusOr<std::vector<JobRecord>> LoadActiveJobs() override;
  absl::StatusOr<std::vector<WorkerRecord>> LoadWorkers() override;
  absl::StatusOr<int64_t> MaxJobSeq() override;
  absl::StatusOr<std::optional<JobRecord>> FindJob(const std::string& id) override;
  absl::StatusOr<std::optional<JobRecord>> FindJobByIdempotencyKey(const std::string& key) override;
  absl::StatusOr<std::string> LoadSpec(const std::string& id) override;

  // ReadStore (read_store.h).
  absl::StatusOr<std::vector<JobRecord>> ListJobs(const JobFilter& filter) override;
  absl::StatusOr<StoredResult> GetResult(const std::string& job_id) override;
  absl::StatusOr<std::optional<Artifact>> GetArtifact(const std::string& sha256) override;
  // Runs `fn` on a read-only connection (committed data only), for other store modules
  // (server/store/campaign_store.cc). `fn` must not keep the connection.
  absl::Status Read(const std::function<absl::Status(sqlite3*)>& fn);
  // Number of write groups committed and batches applied (for logs and tests of grouping).
  struct WriteStats {
    uint64_t groups = 0;
    uint64_t batches = 0;
    uint64_t checkpoints = 0;  // completed background checkpoints
    uint64_t truncations = 0;  // of them, TRUNCATE checkpoints (the WAL passed its limit)
  };
  WriteStats GetWriteStats();
  // Seconds per write group, BEGIN IMMEDIATE to the end of COMMIT (the fsync included for a
  // durable group). Thread-safe.
  metrics::Histogram::Snapshot CommitLatency() const { return commit_seconds_.Read(); }
  int schema_version() const { return schema_version_; }

 private:
  struct Pending {
    WriteBatch batch;
    std::promise<absl::Status> done;
  };
  class Writer;  // the writer connection and its prepared statements

  SqliteStore(std::string path, SqliteDb writer_db, int schema_version, int64_t wal_limit_pages);
  void WriterLoop();
  void CheckpointLoop(SqliteDb db);
  static int OnWalCommit(void* self, sqlite3* db, const char* name, int pages);
  // Runs fn(sqlite3*) on an idle read-only connection (opening one if none is idle).
  template <typename T, typename Fn>
  absl::StatusOr<T> WithReader(Fn&& fn);

  const std::string path_;
  const int schema_version_;
  const int64_t wal_limit_pages_;
  std::unique_ptr<Writer> writer_;

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Pending> pending_;  // guarded by mu_
  bool stopping_ = false;        // guarded by mu_
  WriteStats stats_;             // guarded by mu_
  metrics::Histogram commit_seconds_{metrics::LatencyBoundsSeconds()};

  std::mutex readers_mu_;
  std::vector<SqliteDb> idle_readers_;  // guarded by readers_mu_

  std::condition_variable checkpoint_cv_;  // with mu_
  bool checkpoint_wanted_ = false;         // guarded by mu_
  bool checkpoint_truncate_ = false;       // guarded by mu_; the WAL passed wal_limit_pages_

  // Last: started after everything above is initialised.
  std::thread thread_;
  std::thread checkpointer_;
};

}  // namespace bpmcal::server
