// Schema migrations: numbered SQL scripts (migrations/NNNN_name.sql), embedded in the binary.
//
// Migration N runs in ONE transaction that also sets PRAGMA user_version = N, so a crash
// mid-migration leaves the database at its previous version, never half-upgraded.
#pragma once

#include <span>

#include "absl/status/statusor.h"
#include "sqlite3.h"

namespace bpmcal::server {

struct Migration {
  int version;       // from 1, strictly increasing (holes allowed, never filled later)
  const char* name;  // file name, e.g. "0001_init.sql"
  const char* sql;
};

// The migrations compiled into this binary, ordered by version (generated at build time).
std::span<const Migration> EmbeddedMigrations();

// Brings `db` (an open read-write connection, not inside a transaction) up to the newest
// migration. Returns the resulting user_version. FAILED_PRECONDITION if the database's
// user_version is newer than the newest known migration (a newer coordinator wrote it);
// INTERNAL naming the migration file if a script fails (that step is rolled back).
// Not thread-safe with other users of `db`.
absl::StatusOr<int> ApplyMigrations(sqlite3* db, std::span<const Migration> migrations);

}  // namespace bpmcal::server
