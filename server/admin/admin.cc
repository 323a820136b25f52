#include "server/admin/admin.h"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "server/store/sqlite_util.h"

namespace bpmcal::server {
namespace {

// As the store's: rides out a checkpoint or the coordinator's longest write group.
constexpr int kBusyTimeoutMs = 10000;
// SQLITE_BUSY from backup_step is retried this long (a checkpoint holding the lock).
constexpr auto kBackupBusyBudget = std::chrono::seconds(30);
constexpr int64_t kMsPerDay = 86400000;
// Job states that never change again (bpmcal.v1.JobState).
constexpr const char* kFinishedStates = "(3, 4, 5)";  // SUCCEEDED, FAILED, CANCELLED
constexpr const char* kLiveStates = "(1, 2)";         // QUEUED, LEASED

absl::StatusOr<TableCounts> CountRows(sqlite3* db) {
  TableCounts c;
  const std::pair<const char*, int64_t*> tables[] = {
      {"SELECT COUNT(*) FROM jobs", &c.jobs},
      {"SELECT COUNT(*) FROM results", &c.results},
      {"SELECT COUNT(*) FROM curve_points", &c.curve_points},
      {"SELECT COUNT(*) FROM events", &c.events},
      {"SELECT COUNT(*) FROM artifacts", &c.artifacts},
      {"SELECT COUNT(*) FROM job_artifacts", &c.job_artifacts}};
  for (const auto& [sql, out] : tables) {
    absl::StatusOr<int64_t> n = QueryInt(db, sql);
    if (!n.ok()) return n.status();
    *out = *n;
  }
  return c;
}

absl::Status FsyncPath(const std::string& path, int flags) {
  const int fd = open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return absl::InternalError(absl::StrCat("open ", path, " for fsync failed"));
  const int rc = fsync(fd);
  close(fd);
  return rc == 0 ? absl::OkStatus() : absl::InternalError(absl::StrCat("fsync ", path));
}

absl::Status CopyOnline(sqlite3* src, sqlite3* dst) {
  sqlite3_backup* b = sqlite3_backup_init(dst, "main", src, "main");
  if (b == nullptr) return absl::InternalError(absl::StrCat("backup: ", sqlite3_errmsg(dst)));
  const auto deadline = std::chrono::steady_clock::now() + kBackupBusyBudget;
  int rc;
  // -1 = every page in one step: one read transaction, so one consistent snapshot.
  while ((rc = sqlite3_backup_step(b, -1)) == SQLITE_BUSY || rc == SQLITE_LOCKED) {
    if (std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // a retry pause, not a sync
  }
  sqlite3_backup_finish(b);
  if (rc != SQLITE_DONE) {
    return absl::InternalError(absl::StrCat("backup: ", sqlite3_errstr(rc)));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<TableCounts> BackupDatabase(const std::string& db_path,
                                           const std::string& out_path) {
  std::error_code ec;
  if (std::filesystem::exists(out_path, ec)) {
    return absl::FailedPreconditionError(absl::StrCat("--out ", out_path, " exists"));
  }
  if (!std::filesystem::exists(db_path, ec)) {
    return absl::NotFoundError(absl::StrCat("--db ", db_path, ": no such file"));
  }
  const std::string part = out_path + ".part";
  std::filesystem::remove(part, ec);
  absl::StatusOr<TableCounts> counts;
  {
    absl::StatusOr<SqliteDb> src = OpenDb(db_path, SQLITE_OPEN_READONLY, kBusyTimeoutMs);
    if (!src.ok()) return src.status();
    absl::StatusOr<SqliteDb> dst =
        OpenDb(part, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, kBusyTimeoutMs);
    if (!dst.ok()) return dst.status();
    absl::Status s = CopyOnline(src->get(), dst->get());
    if (s.ok()) s = Exec(dst->get(), "PRAGMA journal_mode=DELETE");
    if (s.ok()) {
      absl::StatusOr<Statement> st = Statement::Prepare(dst->get(), "PRAGMA integrity_check");
      if (!st.ok()) {
        s = st.status();
      } else {
        absl::StatusOr<bool> row = st->Step();
        if (!row.ok()) {
          s = row.status();
        } else if (!*row || st->ColumnText(0) != "ok") {
          s = absl::InternalError(
              absl::StrCat("integrity_check of the copy: ", *row ? st->ColumnText(0) : "no row"));
        }
      }
    }
    if (s.ok()) {
      counts = CountRows(dst->get());
      if (!counts.ok()) s = counts.status();
    }
    if (!s.ok()) {
      dst->reset();
      std::filesystem::remove(part, ec);
      return s;
    }
  }
  if (absl::Status s = FsyncPath(part, O_RDONLY); !s.ok()) return s;
  std::filesystem::rename(part, out_path, ec);
  if (ec) return absl::InternalError(absl::StrCat("rename to ", out_path, ": ", ec.message()));
  std::filesystem::path dir = std::filesystem::absolute(out_path).parent_path();
  FsyncPath(dir.string(), O_RDONLY | O_DIRECTORY).IgnoreError();  // best effort
  return counts;
}

absl::StatusOr<PruneReport> PruneDatabase(const std::string& db_path, int retain_days,
                                          int64_t now_ms, bool dry_run) {
  if (retain_days < 1) return absl::InvalidArgumentError("--retain-days: must be >= 1");
  PruneReport report;
  report.cutoff_ms = now_ms - static_cast<int64_t>(retain_days) * kMsPerDay;
  absl::StatusOr<SqliteDb> opened = OpenDb(db_path, SQLITE_OPEN_READWRITE, kBusyTimeoutMs);
  if (!opened.ok()) return opened.status();
  sqlite3* db = opened->get();
  const std::string old_jobs =
      absl::StrCat("SELECT id FROM jobs WHERE state IN ", kFinishedStates, " AND updated_ms < ",
                   report.cutoff_ms,
                   " AND (campaign_id IS NULL OR campaign_id NOT IN "
                   "(SELECT id FROM campaigns WHERE status IN ('created', 'running')))");
  const std::string old_artifacts =
      absl::StrCat("SELECT sha256 FROM artifacts a WHERE created_ms < ", report.cutoff_ms,
                   " AND NOT EXISTS (SELECT 1 FROM jobs j WHERE j.state IN ", kLiveStates,
                   " AND instr(j.spec, CAST(a.sha256 AS BLOB)) > 0)"
                   // A bed of a campaign that may still compact it (migrations/0009).
                   " AND NOT EXISTS (SELECT 1 FROM campaign_beds b JOIN campaigns c ON c.id ="
                   " b.campaign_id WHERE b.bed_sha256 = a.sha256 AND c.status IN"
                   " ('running', 'paused'))"
                   // A file of a job that stays (links of pruned jobs go with them).
                   " AND NOT EXISTS (SELECT 1 FROM job_artifacts l WHERE l.sha256 = a.sha256"
                   " AND l.job_id NOT IN (",
                   old_jobs, "))");
  auto count = [db](const std::string& sql, int64_t* out) {
    absl::StatusOr<int64_t> n = QueryInt(db, sql.c_str());
    if (n.ok()) *out += *n;
    return n.status();
  };
  TableCounts& d = report.deleted;
  if (dry_run) {
    const std::string in = absl::StrCat(" WHERE job_id IN (", old_jobs, ")");
    for (const auto& [sql, out] : std::vector<std::pair<std::string, int64_t*>>{
             {absl::StrCat("SELECT COUNT(*) FROM (", old_jobs, ")"), &d.jobs},
             {absl::StrCat("SELECT COUNT(*) FROM results", in), &d.results},
             {absl::StrCat("SELECT COUNT(*) FROM curve_points", in), &d.curve_points},
             {absl::StrCat("SELECT COUNT(*) FROM events", in), &d.events},
             {absl::StrCat("SELECT COUNT(*) FROM job_artifacts", in), &d.job_artifacts},
             {absl::StrCat("SELECT COUNT(*) FROM (", old_artifacts, ")"), &d.artifacts}}) {
      if (absl::Status s = count(sql, out); !s.ok()) return s;
    }
    return report;
  }
  if (absl::Status s = Exec(db, "CREATE TEMP TABLE prune_ids (id TEXT PRIMARY KEY)"); !s.ok()) {
    return s;
  }
  const std::string fill = absl::StrCat("INSERT INTO prune_ids ", old_jobs, " LIMIT ", kPruneChunk);
  const std::pair<const char*, int64_t*> deletes[] = {
      {"DELETE FROM curve_points WHERE job_id IN (SELECT id FROM prune_ids)", &d.curve_points},
      {"DELETE FROM results WHERE job_id IN (SELECT id FROM prune_ids)", &d.results},
      {"DELETE FROM events WHERE job_id IN (SELECT id FROM prune_ids)", &d.events},
      {"DELETE FROM job_artifacts WHERE job_id IN (SELECT id FROM prune_ids)", &d.job_artifacts},
      {"DELETE FROM jobs WHERE id IN (SELECT id FROM prune_ids)", &d.jobs}};
  while (true) {
    absl::Status s = Exec(db, "BEGIN IMMEDIATE");
    if (s.ok()) s = Exec(db, "DELETE FROM prune_ids");
    if (s.ok()) s = Exec(db, fill.c_str());
    const int64_t chunk = s.ok() ? sqlite3_changes(db) : 0;
    for (const auto& [sql, out] : deletes) {
      if (!s.ok() || chunk == 0) break;
      s = Exec(db, sql);
      if (s.ok()) *out += sqlite3_changes(db);
    }
    if (s.ok()) s = Exec(db, "COMMIT");
    if (!s.ok()) {
      if (!sqlite3_get_autocommit(db)) Exec(db, "ROLLBACK").IgnoreError();
      return s;
    }
    if (chunk < kPruneChunk) break;
  }
  // Artifacts last: a job deleted above no longer holds one (only live jobs do anyway).
  absl::Status s = Exec(db, "BEGIN IMMEDIATE");
  if (s.ok()) {
    s = Exec(db,
             absl::StrCat("DELETE FROM artifacts WHERE sha256 IN (", old_artifacts, ")").c_str());
  }
  if (s.ok()) d.artifacts += sqlite3_changes(db);
  if (s.ok()) s = Exec(db, "COMMIT");
  if (!s.ok()) {
    if (!sqlite3_get_autocommit(db)) Exec(db, "ROLLBACK").IgnoreError();
    return s;
  }
  return report;
}

bool IsAdminCommand(const std::string& name) { return name == "backup" || name == "prune"; }

namespace {

std::string CountsText(const TableCounts& c) {
  return absl::StrCat("jobs=", c.jobs, " results=", c.results, " curve_points=", c.curve_points,
                      " events=", c.events, " artifacts=", c.artifacts,
                      " job_artifacts=", c.job_artifacts);
}

}  // namespace

int RunAdminCommand(int argc, char** argv) {
  const std::string command = argv[0];
  std::string db, out;
  int retain_days = 0;
  bool dry_run = false;
  auto usage = [&](const std::string& why) {
    std::fprintf(
        stderr,
        "bpmcal-coordinator %s: %s\nusage: bpmcal-coordinator backup --db PATH --out FILE\n"
        "       bpmcal-coordinator prune --db PATH --retain-days N [--dry-run]\n",
        command.c_str(), why.c_str());
    return 2;  // usage error: the same code in every bpmcal program
  };
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i], value;
    bool inline_value = false;
    if (size_t eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      inline_value = true;
    }
    if (arg == "--dry-run" && command == "prune" && !inline_value) {
      dry_run = true;
      continue;
    }
    const bool takes_value = arg == "--db" || (arg == "--out" && command == "backup") ||
                             (arg == "--retain-days" && command == "prune");
    if (!takes_value) return usage(absl::StrCat("unknown argument '", argv[i], "'"));
    if (!inline_value) {
      if (i + 1 >= argc) return usage(absl::StrCat(arg, ": needs a value"));
      value = argv[++i];
    }
    if (arg == "--db") db = value;
    if (arg == "--out") out = value;
    if (arg == "--retain-days" && (!absl::SimpleAtoi(value, &retain_days) || retain_days < 1)) {
      return usage(
          absl::StrCat("--retain-days: must be a whole number of days >= 1, got '", value, "'"));
    }
  }
  if (db.empty()) return usage("--db: required");
  if (command == "backup") {
    if (out.empty()) return usage("--out: required");
    absl::StatusOr<TableCounts> c = BackupDatabase(db, out);
    if (!c.ok()) {
      std::fprintf(stderr, "bpmcal-coordinator backup: %s\n",
                   std::string(c.status().message()).c_str());
      return c.status().code() == absl::StatusCode::kFailedPrecondition ? 1 : 3;
    }
    std::printf("backup %s: integrity ok, %s\n", out.c_str(), CountsText(*c).c_str());
    return 0;
  }
  if (retain_days < 1) return usage("--retain-days: required");
  const int64_t now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
  absl::StatusOr<PruneReport> r = PruneDatabase(db, retain_days, now_ms, dry_run);
  if (!r.ok()) {
    std::fprintf(stderr, "bpmcal-coordinator prune: %s\n",
                 std::string(r.status().message()).c_str());
    return 3;
  }
  std::printf("prune %s: %s older than %d days: %s\n", db.c_str(),
              dry_run ? "would delete" : "deleted", retain_days, CountsText(r->deleted).c_str());
  return 0;
}

}  // namespace bpmcal::server
