#include "server/store/sqlite_store.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"
#include "server/store/migrations.h"
#include "spdlog/spdlog.h"

namespace bpmcal::server {
namespace {

// Long enough to ride out a checkpoint or a person's sqlite3 shell holding a read lock.
constexpr int kBusyTimeoutMs = 10000;
// Upper bound of batches in one group: bounds the latency of the first caller in a group.
constexpr size_t kMaxGroup = 4096;
// WAL size (pages of 4 KiB) that triggers a background checkpoint; SQLite's own default
// auto-checkpoint threshold.
constexpr int kCheckpointPages = 1000;

constexpr char kJobColumns[] =
    "id, seq, state, name, campaign_id, idempotency_key, req_backend, req_min_memory, "
    "attempts, max_attempts, lease_id, lease_owner, lease_expires_ms, cancel_requested, "
    "error, progress, created_ms, updated_ms";

JobRecord ReadJob(const Statement& st) {
  JobRecord j;
  j.id = st.ColumnText(0);
  j.seq = st.ColumnInt(1);
  j.state = static_cast<v1::JobState>(st.ColumnInt(2));
  j.name = st.ColumnText(3);
  j.campaign_id = st.ColumnText(4);
  j.idempotency_key = st.ColumnText(5);
  j.requirements.set_backend(static_cast<v1::Backend>(st.ColumnInt(6)));
  j.requirements.set_min_device_memory_bytes(static_cast<uint64_t>(st.ColumnInt(7)));
  j.attempts = static_cast<uint32_t>(st.ColumnInt(8));
  j.max_attempts = static_cast<uint32_t>(st.ColumnInt(9));
  j.lease_id = st.ColumnText(10);
  j.worker_id = st.ColumnText(11);
  j.lease_expires_ms = st.ColumnInt(12);
  j.cancel_requested = st.ColumnInt(13) != 0;
  j.error = st.ColumnText(14);
  j.progress.ParseFromString(st.ColumnBlob(15));
  j.created_ms = st.ColumnInt(16);
  j.updated_ms = st.ColumnInt(17);
  return j;
}

absl::StatusOr<std::vector<JobRecord>> ReadJobs(Statement& st) {
  std::vector<JobRecord> jobs;
  while (true) {
    absl::StatusOr<bool> row = st.Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    jobs.push_back(ReadJob(st));
  }
  return jobs;
}

}  // namespace

class SqliteStore::Writer {
 public:
  static absl::StatusOr<std::unique_ptr<Writer>> Create(SqliteDb db) {
    auto w = std::unique_ptr<Writer>(new Writer(std::move(db)));
    struct {
      Statement* st;
      const char* sql;
    } const kStatements[] = {
        {&w->insert_job_,
         "INSERT INTO jobs (id, seq, name, campaign_id, spec, state, req_backend, "
         "req_min_memory, attempts, max_attempts, lease_id, lease_owner, lease_expires_ms, "
         "cancel_requested, error, progress, idempotency_key, created_ms, updated_ms) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, "
         "?18, ?19)"},
        {&w->update_job_,
         "UPDATE jobs SET state = ?2, attempts = ?3, max_attempts = ?4, lease_id = ?5, "
         "lease_owner = ?6, lease_expires_ms = ?7, cancel_requested = ?8, error = ?9, "
         "progress = ?10, updated_ms = ?11 WHERE id = ?1"},
        {&w->insert_result_,
         "INSERT INTO results (job_id, lease_id, result, steps, wall_time_s, model_time_s, "
         "stop_reason, created_ms) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)"},
        {&w->insert_curve_,
         "INSERT INTO curve_points (job_id, idx, time_s, displacement_m, piston_force_n, "
         "bottom_force_n, strain, stress_pa) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)"},
        {&w->upsert_worker_,
         "INSERT INTO workers (id, hostname, capabilities, registered_ms, last_seen_ms) "
         "VALUES (?1, ?2, ?3, ?4, ?5) ON CONFLICT (id) DO UPDATE SET hostname = ?2, "
         "capabilities = ?3, registered_ms = ?4, last_seen_ms = ?5"},
        {&w->insert_event_,
         "INSERT INTO events (time_ms, kind, job_id, worker_id, lease_id, message) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6)"},
        {&w->insert_artifact_,
         "INSERT OR IGNORE INTO artifacts (sha256, kind, size_bytes, bytes, created_ms) "
         "VALUES (?1, ?2, ?3, ?4, ?5)"},
    };
    for (const auto& s : kStatements) {
      absl::StatusOr<Statement> st = Statement::Prepare(w->db_.get(), s.sql);
      if (!st.ok()) return st.status();
      *s.st = std::move(*st);
    }
    return w;
  }

  sqlite3* db() { return db_.get(); }

  absl::Status SetDurability(Durability d) {
    if (current_ == d) return absl::OkStatus();
    absl::Status s = Exec(db_.get(), d == Durability::kDurable ? "PRAGMA synchronous = FULL"
                                                               : "PRAGMA synchronous = NORMAL");
    if (s.ok()) current_ = d;
    return s;
  }

  absl::Status Apply(const Mutation& m) {
    return std::visit([this](const auto& x) { return Do(x); }, m);
  }

 private:
  explicit Writer(SqliteDb db) : db_(std::move(db)) {}

  absl::Status Do(const InsertJob& m) {
    const JobRecord& j = m.job;
    insert_job_.Bind(1, j.id).Bind(2, j.seq).Bind(3, j.name).BindTextOrNull(4, j.campaign_id);
    insert_job_.BindBlob(5, m.spec_blob).Bind(6, static_cast<int64_t>(j.state));
    insert_job_.Bind(7, static_cast<int64_t>(j.requirements.backend()));
    insert_job_.Bind(8, static_cast<int64_t>(j.requirements.min_device_memory_bytes()));
    insert_job_.Bind(9, static_cast<int64_t>(j.attempts));
    insert_job_.Bind(10, static_cast<int64_t>(j.max_attempts));
    insert_job_.BindTextOrNull(11, j.lease_id).BindTextOrNull(12, j.worker_id);
    insert_job_.Bind(13, j.lease_expires_ms).Bind(14, int64_t{j.cancel_requested});
    insert_job_.Bind(15, j.error).BindBlob(16, j.progress.SerializeAsString());
    insert_job_.BindTextOrNull(17, j.idempotency_key).Bind(18, j.created_ms);
    insert_job_.Bind(19, j.updated_ms);
    return insert_job_.Run();
  }

  absl::Status Do(const UpdateJob& m) {
    const JobRecord& j = m.job;
    update_job_.Bind(1, j.id).Bind(2, static_cast<int64_t>(j.state));
    update_job_.Bind(3, static_cast<int64_t>(j.attempts));
    update_job_.Bind(4, static_cast<int64_t>(j.max_attempts));
    update_job_.BindTextOrNull(5, j.lease_id).BindTextOrNull(6, j.worker_id);
    update_job_.Bind(7, j.lease_expires_ms).Bind(8, int64_t{j.cancel_requested});
    update_job_.Bind(9, j.error).BindBlob(10, j.progress.SerializeAsString());
    update_job_.Bind(11, j.updated_ms);
    absl::Status s = update_job_.Run();
    if (s.ok() && sqlite3_changes(db_.get()) != 1) {
      return absl::NotFoundError(absl::StrCat("update of unknown job ", j.id));
    }
    return s;
  }

  absl::Status Do(const InsertResult& m) {
    const v1::RunFacts& f = m.result->facts();
    insert_result_.Bind(1, m.job_id).Bind(2, m.lease_id).BindBlob(3, m.result_blob);
    insert_result_.Bind(4, static_cast<int64_t>(f.steps())).Bind(5, f.wall_time_s());
    insert_result_.Bind(6, f.model_time_s()).Bind(7, static_cast<int64_t>(f.stop_reason()));
    insert_result_.Bind(8, m.created_ms);
    if (absl::Status s = insert_result_.Run(); !s.ok()) return s;
    for (int i = 0; i < m.result->curve_size(); ++i) {
      const v1::CurvePoint& p = m.result->curve(i);
      insert_curve_.Bind(1, m.job_id).Bind(2, int64_t{i}).Bind(3, p.time_s());
      insert_curve_.Bind(4, p.displacement_m()).Bind(5, p.piston_force_n());
      insert_curve_.Bind(6, p.bottom_force_n()).Bind(7, p.strain()).Bind(8, p.stress_pa());
      if (absl::Status s = insert_curve_.Run(); !s.ok()) return s;
    }
    return absl::OkStatus();
  }

  absl::Status Do(const UpsertWorker& m) {
    const WorkerRecord& w = m.worker;
    upsert_worker_.Bind(1, w.id).Bind(2, w.hostname);
    upsert_worker_.BindBlob(3, w.capabilities.SerializeAsString());
    upsert_worker_.Bind(4, w.registered_ms).Bind(5, w.last_seen_ms);
    return upsert_worker_.Run();
  }

  absl::Status Do(const AppendEvent& m) {
    insert_event_.Bind(1, m.time_ms).Bind(2, m.kind).BindTextOrNull(3, m.job_id);
    insert_event_.BindTextOrNull(4, m.worker_id).BindTextOrNull(5, m.lease_id);
    insert_event_.Bind(6, m.message);
    return insert_event_.Run();
  }

  absl::Status Do(const InsertArtifact& m) {
    insert_artifact_.Bind(1, m.sha256).Bind(2, m.kind);
    insert_artifact_.Bind(3, static_cast<int64_t>(m.bytes->size())).BindBlob(4, *m.bytes);
    insert_artifact_.Bind(5, m.created_ms);
    return insert_artifact_.Run();
  }

  absl::Status Do(const SqlMutation& m) { return m.apply(db_.get()); }

  SqliteDb db_;
  std::optional<Durability> current_;
  Statement insert_job_, update_job_, insert_result_, insert_curve_, upsert_worker_, insert_event_,
      insert_artifact_;
};

absl::StatusOr<std::unique_ptr<SqliteStore>> SqliteStore::Open(const std::string& path,
                                                               StoreOptions options) {
  const DbCheck check = options.check;
  if (absl::Status s = CreatePrivateFile(path); !s.ok()) return s;
  absl::StatusOr<SqliteDb> db = OpenDb(
      path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, kBusyTimeoutMs);
  if (!db.ok()) return db.status();
  if (absl::Status s = CheckDatabase(db->get(), path, check); !s.ok()) return s;
  // WAL: readers do not block the writer; the mode is persistent in the file.
  // journal_size_limit: truncate the WAL back to its limit whenever it is reset, so one burst
  // does not leave a huge -wal file behind (StoreOptions::wal_limit_bytes).
  const int64_t wal_limit = std::max<int64_t>(options.wal_limit_bytes, 1 << 20);
  const std::string size_limit = absl::StrCat("PRAGMA journal_size_limit = ", wal_limit);
  for (const char* pragma : {"PRAGMA journal_mode = WAL", "PRAGMA synchronous = FULL",
                             "PRAGMA foreign_keys = ON", size_limit.c_str()}) {
    if (absl::Status s = Exec(db->get(), pragma); !s.ok()) {
      return absl::InternalError(absl::StrCat(path, ": ", s.message()));
    }
  }
  const int64_t page_size = QueryInt(db->get(), "PRAGMA page_size").value_or(4096);
  absl::StatusOr<int> version = ApplyMigrations(db->get(), EmbeddedMigrations());
  if (!version.ok()) {
    return absl::Status(version.status().code(),
                        absl::StrCat(path, ": ", version.status().message()));
  }
  return std::unique_ptr<SqliteStore>(new SqliteStore(
      path, std::move(*db), *version, wal_limit / std::max<int64_t>(page_size, 512)));
}

SqliteStore::SqliteStore(std::string path, SqliteDb writer_db, int schema_version,
                         int64_t wal_limit_pages)
    : path_(std::move(path)), schema_version_(schema_version), wal_limit_pages_(wal_limit_pages) {
  absl::StatusOr<std::unique_ptr<Writer>> w = Writer::Create(std::move(writer_db));
  if (w.ok()) {
    writer_ = std::move(*w);
  } else {
    spdlog::critical("event=store_error db={} error=\"{}\"", path_, w.status().ToString());
  }
  thread_ = std::thread([this] { WriterLoop(); });
  absl::StatusOr<SqliteDb> cp =
      OpenDb(path_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, kBusyTimeoutMs);
  // A connection learns that the file is in WAL mode only when it first reads it; until then
  // sqlite3_wal_checkpoint_v2 is a no-op that returns OK (log = -1). Issue 7's 1.47 GB WAL:
  // the background checkpoints never ran. Reading the journal mode attaches it to the WAL.
  if (cp.ok()) {
    absl::StatusOr<Statement> mode = Statement::Prepare(cp->get(), "PRAGMA journal_mode");
    absl::StatusOr<bool> row = mode.ok() ? mode->Step() : absl::StatusOr<bool>(mode.status());
    if (!row.ok() || !*row || mode->ColumnText(0) != "wal") {
      cp = absl::InternalError(
          absl::StrCat("checkpointer connection is not in WAL mode: ",
                       row.ok() ? mode->ColumnText(0) : row.status().ToString()));
    }
  }
  if (writer_ && cp.ok()) {
    // Replaces the writer's auto-checkpoint (which is itself a WAL hook).
    sqlite3_wal_hook(writer_->db(), &SqliteStore::OnWalCommit, this);
    checkpointer_ =
        std::thread([this, db = std::move(*cp)]() mutable { CheckpointLoop(std::move(db)); });
  } else if (!cp.ok()) {
    spdlog::warn("event=no_checkpointer db={} error=\"{}\" fallback=sqlite_auto_checkpoint", path_,
                 cp.status().ToString());
  }
}

int SqliteStore::OnWalCommit(void* self, sqlite3*, const char*, int pages) {
  auto* store = static_cast<SqliteStore*>(self);
  if (pages >= kCheckpointPages) {
    std::lock_guard<std::mutex> lock(store->mu_);
    store->checkpoint_wanted_ = true;
    if (pages >= store->wal_limit_pages_) store->checkpoint_truncate_ = true;
    store->checkpoint_cv_.notify_one();
  }
  return SQLITE_OK;
}

void SqliteStore::CheckpointLoop(SqliteDb db) {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    checkpoint_cv_.wait(lock, [this] { return stopping_ || checkpoint_wanted_; });
    if (stopping_) return;
    checkpoint_wanted_ = false;
    const bool truncate = checkpoint_truncate_;
    checkpoint_truncate_ = false;
    lock.unlock();
    // PASSIVE: copies what no reader still needs, never blocks the writer. TRUNCATE (the WAL
    // passed its limit): waits for readers (busy timeout), holds off the writer while it copies
    // everything, then truncates the -wal file to zero bytes.
    const int rc = sqlite3_wal_checkpoint_v2(
        db.get(), nullptr, truncate ? SQLITE_CHECKPOINT_TRUNCATE : SQLITE_CHECKPOINT_PASSIVE,
        nullptr, nullptr);
    if (rc != SQLITE_OK && rc != SQLITE_BUSY) {
      spdlog::warn("event=checkpoint_failed db={} error=\"{}\"", path_, sqlite3_errmsg(db.get()));
    }
    lock.lock();
    if (rc == SQLITE_OK) ++stats_.checkpoints;
    if (rc == SQLITE_OK && truncate) ++stats_.truncations;
    // A starved TRUNCATE (BUSY) is retried at the next commit that still finds the WAL large.
  }
}

SqliteStore::~SqliteStore() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  checkpoint_cv_.notify_all();
  thread_.join();
  if (checkpointer_.joinable()) checkpointer_.join();
  // Fold the WAL back into the main file so a clean shutdown leaves one self-contained file.
  if (writer_)
    sqlite3_wal_checkpoint_v2(writer_->db(), nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
}

std::shared_future<absl::Status> SqliteStore::Submit(WriteBatch batch) {
  Pending p{std::move(batch), {}};
  std::shared_future<absl::Status> f = p.done.get_future().share();
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_ || !writer_) {
      p.done.set_value(absl::UnavailableError("store is closing"));
      return f;
    }
    pending_.push_back(std::move(p));
  }
  cv_.notify_one();
  return f;
}

void SqliteStore::WriterLoop() {
  while (true) {
    std::vector<Pending> group;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return stopping_ || !pending_.empty(); });
      if (pending_.empty()) return;  // stopping and drained
      while (!pending_.empty() && group.size() < kMaxGroup) {
        group.push_back(std::move(pending_.front()));
        pending_.pop_front();
      }
    }
    Durability d = Durability::kRelaxed;
    for (const Pending& p : group) {
      if (p.batch.durability == Durability::kDurable) d = Durability::kDurable;
    }
    std::vector<absl::Status> results(group.size());
    sqlite3* db = writer_->db();
    const auto commit_start = std::chrono::steady_clock::now();
    absl::Status s = writer_->SetDurability(d);
    if (s.ok()) s = Exec(db, "BEGIN IMMEDIATE");
    if (s.ok()) {
      for (size_t i = 0; i < group.size(); ++i) {
        Exec(db, "SAVEPOINT batch").IgnoreError();
        for (const Mutation& m : group[i].batch.mutations) {
          results[i] = writer_->Apply(m);
          if (!results[i].ok()) break;
        }
        if (!results[i].ok()) Exec(db, "ROLLBACK TO batch").IgnoreError();
        Exec(db, "RELEASE batch").IgnoreError();
      }
      s = Exec(db, "COMMIT");
      if (!s.ok() && !sqlite3_get_autocommit(db)) Exec(db, "ROLLBACK").IgnoreError();
    }
    commit_seconds_.Observe(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - commit_start).count());
    {  // before answering, so a caller that saw its commit also sees it counted
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.groups;
      stats_.batches += group.size();
    }
    for (size_t i = 0; i < group.size(); ++i) {
      absl::Status r = s.ok() ? results[i] : s;
      if (!r.ok()) spdlog::error("event=write_failed db={} error=\"{}\"", path_, r.ToString());
      group[i].done.set_value(std::move(r));
    }
  }
}

absl::Status SqliteStore::Read(const std::function<absl::Status(sqlite3*)>& fn) {
  return WithReader<bool>([&](sqlite3* db) -> absl::StatusOr<bool> {
           absl::Status s = fn(db);
           if (!s.ok()) return s;
           return true;
         })
      .status();
}

SqliteStore::WriteStats SqliteStore::GetWriteStats() {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

template <typename T, typename Fn>
absl::StatusOr<T> SqliteStore::WithReader(Fn&& fn) {
  SqliteDb db;
  {
    std::lock_guard<std::mutex> lock(readers_mu_);
    if (!idle_readers_.empty()) {
      db = std::move(idle_readers_.back());
      idle_readers_.pop_back();
    }
  }
  if (!db) {
    absl::StatusOr<SqliteDb> opened =
        OpenDb(path_, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, kBusyTimeoutMs);
    if (!opened.ok()) return opened.status();
    db = std::move(*opened);
  }
  absl::StatusOr<T> out = fn(db.get());
  std::lock_guard<std::mutex> lock(readers_mu_);
  idle_readers_.push_back(std::move(db));
  return out;
}

absl::StatusOr<std::vector<JobRecord>> SqliteStore::LoadActiveJobs() {
  return WithReader<std::vector<JobRecord>>(
      [](sqlite3* db) -> absl::StatusOr<std::vector<JobRecord>> {
        const std::string sql =
            absl::StrCat("SELECT ", kJobColumns, " FROM jobs WHERE state IN (1, 2) ORDER BY seq");
        absl::StatusOr<Statement> st = Statement::Prepare(db, sql.c_str());
        if (!st.ok()) return st.status();
        return ReadJobs(*st);
      });
}

absl::StatusOr<std::vector<JobRecord>> SqliteStore::ListJobs(const JobFilter& filter) {
  return WithReader<std::vector<JobRecord>>(
      [&](sqlite3* db) -> absl::StatusOr<std::vector<JobRecord>> {
        const std::string sql = absl::StrCat(
            "SELECT ", kJobColumns,
            " FROM jobs WHERE (?1 = 0 OR state = ?1) AND (?2 = '' OR campaign_id = ?2) "
            "ORDER BY seq DESC LIMIT ?3");
        absl::StatusOr<Statement> st = Statement::Prepare(db, sql.c_str());
        if (!st.ok()) return st.status();
        st->Bind(1, static_cast<int64_t>(filter.state)).Bind(2, filter.campaign_id);
        st->Bind(3, static_cast<int64_t>(filter.limit));
        return ReadJobs(*st);
      });
}

absl::StatusOr<std::vector<WorkerRecord>> SqliteStore::LoadWorkers() {
  return WithReader<std::vector<WorkerRecord>>(
      [](sqlite3* db) -> absl::StatusOr<std::vector<WorkerRecord>> {
        absl::StatusOr<Statement> st = Statement::Prepare(
            db,
            "SELECT id, hostname, capabilities, registered_ms, last_seen_ms FROM workers "
            "ORDER BY id");
        if (!st.ok()) return st.status();
        std::vector<WorkerRecord> out;
        while (true) {
          absl::StatusOr<bool> row = st->Step();
          if (!row.ok()) return row.status();
          if (!*row) break;
          WorkerRecord w;
          w.id = st->ColumnText(0);
          w.hostname = st->ColumnText(1);
          w.capabilities.ParseFromString(st->ColumnBlob(2));
          w.registered_ms = st->ColumnInt(3);
          w.last_seen_ms = st->ColumnInt(4);
          out.push_back(std::move(w));
        }
        return out;
      });
}

absl::StatusOr<int64_t> SqliteStore::MaxJobSeq() {
  return WithReader<int64_t>(
      [](sqlite3* db) { return QueryInt(db, "SELECT coalesce(max(seq), 0) FROM jobs"); });
}

absl::StatusOr<std::optional<JobRecord>> SqliteStore::FindJob(const std::string& id) {
  return WithReader<std::optional<JobRecord>>(
      [&](sqlite3* db) -> absl::StatusOr<std::optional<JobRecord>> {
        const std::string sql = absl::StrCat("SELECT ", kJobColumns, " FROM jobs WHERE id = ?1");
        absl::StatusOr<Statement> st = Statement::Prepare(db, sql.c_str());
        if (!st.ok()) return st.status();
        st->Bind(1, id);
        absl::StatusOr<std::vector<JobRecord>> jobs = ReadJobs(*st);
        if (!jobs.ok()) return jobs.status();
        if (jobs->empty()) return std::optional<JobRecord>();
        return std::optional<JobRecord>(std::move(jobs->front()));
      });
}

absl::StatusOr<std::optional<JobRecord>> SqliteStore::FindJobByIdempotencyKey(
    const std::string& key) {
  return WithReader<std::optional<JobRecord>>(
      [&](sqlite3* db) -> absl::StatusOr<std::optional<JobRecord>> {
        const std::string sql =
            absl::StrCat("SELECT ", kJobColumns, " FROM jobs WHERE idempotency_key = ?1");
        absl::StatusOr<Statement> st = Statement::Prepare(db, sql.c_str());
        if (!st.ok()) return st.status();
        st->Bind(1, key);
        absl::StatusOr<std::vector<JobRecord>> jobs = ReadJobs(*st);
        if (!jobs.ok()) return jobs.status();
        if (jobs->empty()) return std::optional<JobRecord>();
        return std::optional<JobRecord>(std::move(jobs->front()));
      });
}

absl::StatusOr<std::string> SqliteStore::LoadSpec(const std::string& id) {
  return WithReader<std::string>([&](sqlite3* db) -> absl::StatusOr<std::string> {
    absl::StatusOr<Statement> st = Statement::Prepare(db, "SELECT spec FROM jobs WHERE id = ?1");
    if (!st.ok()) return st.status();
    st->Bind(1, id);
    absl::StatusOr<bool> row = st->Step();
    if (!row.ok()) return row.status();
    if (!*row) return absl::NotFoundError(absl::StrCat("job ", id, " not found"));
    return st->ColumnBlob(0);
  });
}

absl::StatusOr<StoredResult> SqliteStore::GetResult(const std::string& job_id) {
  return WithReader<StoredResult>([&](sqlite3* db) -> absl::StatusOr<StoredResult> {
    absl::StatusOr<Statement> st =
        Statement::Prepare(db, "SELECT lease_id, result FROM results WHERE job_id = ?1");
    if (!st.ok()) return st.status();
    st->Bind(1, job_id);
    absl::StatusOr<bool> row = st->Step();
    if (!row.ok()) return row.status();
    if (!*row) return absl::NotFoundError(absl::StrCat("job ", job_id, " has no result"));
    return StoredResult{st->ColumnText(0), st->ColumnBlob(1)};
  });
}

absl::StatusOr<std::optional<Artifact>> SqliteStore::GetArtifact(const std::string& sha256) {
  return WithReader<std::optional<Artifact>>(
      [&](sqlite3* db) -> absl::StatusOr<std::optional<Artifact>> {
        absl::StatusOr<Statement> st =
            Statement::Prepare(db, "SELECT kind, bytes FROM artifacts WHERE sha256 = ?1");
        if (!st.ok()) return st.status();
        st->Bind(1, sha256);
        absl::StatusOr<bool> row = st->Step();
        if (!row.ok()) return row.status();
        if (!*row) return std::optional<Artifact>();
        return std::optional<Artifact>(Artifact{st->ColumnText(0), st->ColumnBlob(1)});
      });
}

}  // namespace bpmcal::server
