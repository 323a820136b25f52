#include "server/store/migrations.h"

#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "server/store/sqlite_util.h"

namespace bpmcal::server {

absl::StatusOr<int> ApplyMigrations(sqlite3* db, std::span<const Migration> migrations) {
  absl::StatusOr<int64_t> current = QueryInt(db, "PRAGMA user_version");
  if (!current.ok()) return current.status();
  const int newest = migrations.empty() ? 0 : migrations.back().version;
  if (*current > newest) {
    return absl::FailedPreconditionError(absl::StrCat(
        "database schema version ", *current, " is newer than this coordinator knows (", newest,
        "); use a newer bpmcal-coordinator or another database"));
  }
  for (const Migration& m : migrations) {
    if (m.version <= *current) continue;
    // BEGIN IMMEDIATE: take the write lock up front so a concurrent opener cannot interleave.
    const std::string script = absl::StrCat("BEGIN IMMEDIATE;\n", m.sql,
                                            "\n;PRAGMA user_version = ", m.version, ";\nCOMMIT;");
    char* err = nullptr;
    if (sqlite3_exec(db, script.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      std::string message = err ? err : sqlite3_errmsg(db);
      sqlite3_free(err);
      if (!sqlite3_get_autocommit(db)) sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      return absl::InternalError(absl::StrCat("migration ", m.name, " failed: ", message));
    }
    *current = m.version;
  }
  return static_cast<int>(*current);
}

}  // namespace bpmcal::server
