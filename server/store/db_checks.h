// Start-up checks of the coordinator's database file (issue 7 items 6 and 8).
//
// A read-only or immutable file used to be accepted and every later write failed as
// "unreachable"; a file with a corrupted page was accepted and written into. The coordinator
// now refuses both at start (exit 3, a database error: server/flags.h) with a message that says
// what is wrong and what to do. Not thread-safe with respect to `db` (call before the connection is
// shared).
#pragma once

#include <string>

#include "absl/status/status.h"
#include "sqlite3.h"

namespace bpmcal::server {

enum class DbCheck { kNone, kQuick, kFull };

// Creates `path` as an empty file with mode 0600 if it does not exist (SQLite then creates
// the -wal and -shm files with the same mode), so jobs and artifacts of one user are not
// readable by others on a shared host. An existing file is left as it is. INTERNAL if the
// file cannot be created (the message names the path and errno's text).
absl::Status CreatePrivateFile(const std::string& path);

// On an open read-write connection: FAILED_PRECONDITION when the database cannot be written
// (read-only or immutable file, read-only mount or directory: probed with BEGIN IMMEDIATE,
// which needs the write lock and the -wal file), then DATA_LOSS when `PRAGMA quick_check`
// (kQuick) or `PRAGMA integrity_check` (kFull) reports damage (the first problems quoted).
// kNone checks writability only. Messages start with `path`.
absl::Status CheckDatabase(sqlite3* db, const std::string& path, DbCheck check);

}  // namespace bpmcal::server
