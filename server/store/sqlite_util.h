// Small RAII helpers over the SQLite C API. Errors become absl::Status with SQLite's message.
// Not thread-safe: a Statement belongs to one connection, used by one thread at a time.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "sqlite3.h"

namespace bpmcal::server {

struct SqliteCloser {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
using SqliteDb = std::unique_ptr<sqlite3, SqliteCloser>;

// Opens `path` with `flags` (SQLITE_OPEN_*), sets busy_timeout (ms). INTERNAL on failure.
absl::StatusOr<SqliteDb> OpenDb(const std::string& path, int flags, int busy_timeout_ms);

// Runs one or more statements without results.
absl::Status Exec(sqlite3* db, const char* sql);

// First column of the first row as an integer (e.g. a PRAGMA); NOT_FOUND when no row.
absl::StatusOr<int64_t> QueryInt(sqlite3* db, const char* sql);

// A prepared statement. Bind indices are 1-based (SQLite's convention).
class Statement {
 public:
  Statement() = default;
  static absl::StatusOr<Statement> Prepare(sqlite3* db, const char* sql);

  Statement& Bind(int i, int64_t v);
  Statement& Bind(int i, double v);
  Statement& Bind(int i, std::string_view text);       // TEXT
  Statement& BindBlob(int i, std::string_view bytes);  // BLOB (copied by SQLite)
  Statement& BindNull(int i);
  // TEXT, or NULL when empty (for optional columns such as idempotency_key).
  Statement& BindTextOrNull(int i, std::string_view text);

  // Steps once: true = a row is available, false = done. INTERNAL on error.
  absl::StatusOr<bool> Step();
  // Steps to completion (for statements without results), then resets for reuse.
  absl::Status Run();
  void Reset();

  int64_t ColumnInt(int i) const;
  double ColumnDouble(int i) const;
  std::string ColumnText(int i) const;  // "" for NULL
  std::string ColumnBlob(int i) const;
  bool ColumnIsNull(int i) const;

 private:
  struct Finalizer {
    void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
  };
  std::unique_ptr<sqlite3_stmt, Finalizer> stmt_;
};

}  // namespace bpmcal::server
