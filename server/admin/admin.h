// Maintenance commands of bpmcal-coordinator, safe while the coordinator serves the same
// database (docs/service.md "Backups and retention"):
//   backup --db PATH --out FILE          online copy (SQLite backup API), checked
//   prune --db PATH --retain-days N [--dry-run]
//                                        delete finished jobs older than N days with their
//                                        results, curve points and events; unreferenced
//                                        artifacts older than N days
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"

namespace bpmcal::server {

// Row counts of a database (a backup's report).
struct TableCounts {
  int64_t jobs = 0;
  int64_t results = 0;
  int64_t curve_points = 0;
  int64_t events = 0;
  int64_t artifacts = 0;
  int64_t job_artifacts = 0;  // links of a job's files (migrations/0008_job_artifacts.sql)
};

// Copies `db_path` to `out_path` with the SQLite online backup API in one step, i.e. one
// read transaction: the copy is the database as of one commit, and WAL readers never block
// the coordinator's writer. The copy is written as `out_path`.part, switched to
// journal_mode=DELETE (one self-contained file), checked with PRAGMA integrity_check,
// fsynced and renamed into place. FAILED_PRECONDITION if `out_path` exists (a backup is never
// overwritten); INTERNAL for SQLite errors or a failed integrity check (nothing is left at
// `out_path` then). Returns the copy's row counts.
absl::StatusOr<TableCounts> BackupDatabase(const std::string& db_path, const std::string& out_path);

struct PruneReport {
  TableCounts deleted;  // rows deleted (or, for a dry run, that would be)
  int64_t cutoff_ms = 0;
};

// Retention: deletes every job that ended (SUCCEEDED, FAILED, CANCELLED) before
// now_ms - retain_days, unless it belongs to a campaign still created/running, together with
// its result, curve points, events and file links; then every artifact uploaded before the cutoff
// that no QUEUED or LEASED job's spec names (by its sha256) and no kept job links as a file. Runs
// in transactions of at most kPruneChunk jobs, so the coordinator's writer waits at most one short
// chunk. INVALID_ARGUMENT for retain_days < 1; INTERNAL for SQLite errors (chunks already committed
// stay deleted; running it again continues).
absl::StatusOr<PruneReport> PruneDatabase(const std::string& db_path, int retain_days,
                                          int64_t now_ms, bool dry_run);
// A chunk of 25 jobs with 4000 curve rows each took ~0.36 s on the 2-core dev VM under load
// (500 such jobs pruned in 7.3 s), far below the coordinator's 10 s busy timeout.
inline constexpr int kPruneChunk = 25;

// True for "backup" and "prune".
bool IsAdminCommand(const std::string& name);
// Runs `argv[0]` (a command IsAdminCommand accepts) with its flags; prints a one-line report
// on stdout, errors on stderr. Exit status: 0 ok, 1 usage error, 2 database error.
int RunAdminCommand(int argc, char** argv);

}  // namespace bpmcal::server
