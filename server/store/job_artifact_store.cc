#include "server/store/job_artifact_store.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "server/store/sqlite_util.h"

namespace bpmcal::server {

absl::Status JobArtifactStore::Put(const std::string& job_id, const std::string& lease_id,
                                   const std::string& name, const std::string& sha256,
                                   const std::string& kind,
                                   std::shared_ptr<const std::string> bytes, int64_t now_ms) {
  // The lease's other files: one worker uploads a lease's files one after another, so the
  // check and the insert below do not race in practice; a second concurrent uploader of the
  // same lease could pass the cap by at most one file.
  int64_t held = 0;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    absl::StatusOr<Statement> st = Statement::Prepare(
        db,
        "SELECT COALESCE(SUM(a.size_bytes), 0) FROM job_artifacts l JOIN artifacts a "
        "ON a.sha256 = l.sha256 WHERE l.job_id = ?1 AND l.lease_id = ?2 AND l.name <> ?3");
    if (!st.ok()) return st.status();
    st->Bind(1, job_id).Bind(2, lease_id).Bind(3, name);
    absl::StatusOr<bool> row = st->Step();
    if (!row.ok()) return row.status();
    if (*row) held = st->ColumnInt(0);
    return absl::OkStatus();
  });
  if (!s.ok()) return s;
  const int64_t size = static_cast<int64_t>(bytes->size());
  if (held + size > kMaxJobArtifactBytes) {
    return absl::ResourceExhaustedError(
        absl::StrCat("name: the files of lease ", lease_id, " would pass ", kMaxJobArtifactBytes,
                     " bytes together (", held, " held, ", size, " more)"));
  }
  WriteBatch batch;
  // Relaxed (no fsync of its own): the worker reports the result only after its files, and the
  // result's durable commit persists every earlier WAL frame; a power loss before it loses
  // the files and the result together, and the job runs again.
  batch.durability = Durability::kRelaxed;
  batch.mutations.push_back(InsertArtifact{sha256, kind, std::move(bytes), now_ms});
  batch.mutations.push_back(SqlMutation{[=](sqlite3* db) -> absl::Status {
    absl::StatusOr<Statement> st = Statement::Prepare(
        db,
        "INSERT OR REPLACE INTO job_artifacts (job_id, lease_id, name, sha256, created_ms) "
        "VALUES (?1, ?2, ?3, ?4, ?5)");
    if (!st.ok()) return st.status();
    st->Bind(1, job_id).Bind(2, lease_id).Bind(3, name).Bind(4, sha256).Bind(5, now_ms);
    return st->Run();
  }});
  return store_->Submit(std::move(batch)).get();
}

absl::StatusOr<std::vector<JobArtifactRecord>> JobArtifactStore::ListRecorded(
    const std::string& job_id) {
  std::vector<JobArtifactRecord> out;
  absl::Status s = store_->Read([&](sqlite3* db) -> absl::Status {
    absl::StatusOr<Statement> st = Statement::Prepare(
        db,
        "SELECT l.name, a.kind, l.sha256, a.size_bytes FROM job_artifacts l "
        "JOIN results r ON r.job_id = l.job_id AND r.lease_id = l.lease_id "
        "JOIN artifacts a ON a.sha256 = l.sha256 WHERE l.job_id = ?1 ORDER BY l.name");
    if (!st.ok()) return st.status();
    st->Bind(1, job_id);
    while (true) {
      absl::StatusOr<bool> row = st->Step();
      if (!row.ok()) return row.status();
      if (!*row) return absl::OkStatus();
      out.push_back({st->ColumnText(0), st->ColumnText(1), st->ColumnText(2), st->ColumnInt(3)});
    }
  });
  if (!s.ok()) return s;
  return out;
}

}  // namespace bpmcal::server
