#include "server/store/db_checks.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "server/store/sqlite_util.h"

namespace bpmcal::server {
namespace {

// How many problem lines of a damaged file the message quotes.
constexpr int kQuotedProblems = 5;

}  // namespace

absl::Status CreatePrivateFile(const std::string& path) {
  if (path.empty() || path[0] == ':' || path.rfind("file:", 0) == 0) return absl::OkStatus();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd >= 0) {
    ::close(fd);
    return absl::OkStatus();
  }
  if (errno == EEXIST) return absl::OkStatus();
  return absl::InternalError(absl::StrCat(path, ": cannot create: ", std::strerror(errno)));
}

absl::Status CheckDatabase(sqlite3* db, const std::string& path, DbCheck check) {
  const std::string how =
      "; the coordinator must write its database: fix the file's mode/owner, its immutable "
      "attribute (lsattr/chattr -i), the mount or the directory's permissions, or pass a "
      "writable --db";
  if (sqlite3_db_readonly(db, "main") == 1) {
    return absl::FailedPreconditionError(
        absl::StrCat(path, ": the database opened read-only", how));
  }
  // The write lock plus the WAL file: fails on an immutable file even for root.
  if (absl::Status s = Exec(db, "BEGIN IMMEDIATE"); !s.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat(path, ": the database cannot be written (", s.message(), ")", how));
  }
  if (absl::Status s = Exec(db, "ROLLBACK"); !s.ok()) {
    return absl::FailedPreconditionError(absl::StrCat(path, ": ", s.message()));
  }
  if (check == DbCheck::kNone) return absl::OkStatus();
  const char* pragma = check == DbCheck::kFull ? "PRAGMA integrity_check" : "PRAGMA quick_check";
  absl::StatusOr<Statement> st = Statement::Prepare(db, pragma);
  if (!st.ok()) {
    return absl::DataLossError(absl::StrCat(path, ": ", pragma, " cannot run (",
                                            st.status().message(),
                                            "); restore the file from a backup"));
  }
  std::vector<std::string> problems;
  int rows = 0;
  while (true) {
    absl::StatusOr<bool> row = st->Step();
    if (!row.ok()) {
      problems.push_back(std::string(row.status().message()));
      break;
    }
    if (!*row) break;
    ++rows;
    const std::string line = st->ColumnText(0);
    if (line != "ok" && problems.size() < kQuotedProblems) problems.push_back(line);
  }
  if (problems.empty() && rows == 1) return absl::OkStatus();
  return absl::DataLossError(absl::StrCat(
      path, ": ", pragma, " found damage (", absl::StrJoin(problems, "; "),
      "); the file is not used. Restore it from a backup, or salvage it with the sqlite3 shell's "
      ".recover into a new file"));
}

}  // namespace bpmcal::server
