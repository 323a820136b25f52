#include "common/formats/staged_dir.h"

#include <stdlib.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <vector>

#include "absl/strings/str_cat.h"

namespace bpmcal {
namespace fs = std::filesystem;
namespace {

bool ExistsAndNotEmptyDir(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) return false;
  return !fs::is_directory(p, ec) || !fs::is_empty(p, ec);
}

absl::StatusOr<std::string> MakeTemp(const fs::path& final_path, const char* tag) {
  fs::path parent = final_path.parent_path();
  if (parent.empty()) parent = ".";
  std::string pattern =
      (parent / absl::StrCat(".", final_path.filename().string(), tag, "-XXXXXX")).string();
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  if (::mkdtemp(buf.data()) == nullptr) {
    return absl::PermissionDeniedError(
        absl::StrCat(pattern, ": cannot create folder: ", std::strerror(errno)));
  }
  return std::string(buf.data());
}

}  // namespace

absl::StatusOr<StagedDir> StagedDir::Create(const std::string& final_dir, bool overwrite) {
  fs::path final_path = fs::path(final_dir).lexically_normal();
  if (final_path.filename().empty()) final_path = final_path.parent_path();  // "out/" -> "out"
  if (!overwrite && ExistsAndNotEmptyDir(final_path)) {
    return absl::FailedPreconditionError(
        absl::StrCat(final_dir, ": exists and is not empty (use --overwrite to replace it)"));
  }
  // Parent folders are created (like mkdir -p) so "--out out/run1" works in a fresh clone.
  if (const fs::path parent = final_path.parent_path(); !parent.empty()) {
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec) {
      return absl::PermissionDeniedError(
          absl::StrCat(parent.string(), ": cannot create folder: ", ec.message()));
    }
  }
  absl::StatusOr<std::string> temp = MakeTemp(final_path, ".partial");
  if (!temp.ok()) return temp.status();
  return StagedDir(final_path.string(), *temp, overwrite);
}

StagedDir::StagedDir(StagedDir&& other) noexcept
    : final_(std::move(other.final_)),
      temp_(std::move(other.temp_)),
      overwrite_(other.overwrite_),
      committed_(other.committed_) {
  other.committed_ = true;  // the moved-from object owns nothing
}

StagedDir::~StagedDir() {
  if (committed_ || temp_.empty()) return;
  std::error_code ec;
  fs::remove_all(temp_, ec);  // best effort; nothing to report from a destructor
}

absl::Status StagedDir::Commit() {
  std::error_code ec;
  std::string old;
  if (ExistsAndNotEmptyDir(final_)) {
    if (!overwrite_) {
      committed_ = true;  // the finished output stays in temp_, as the message says
      return absl::FailedPreconditionError(absl::StrCat(
          final_, ": appeared while running and is not empty; output left in ", temp_));
    }
    absl::StatusOr<std::string> aside = MakeTemp(final_, ".old");
    if (!aside.ok()) return aside.status();
    old = *aside;
    fs::rename(final_, old, ec);  // replaces the empty folder mkdtemp made
    if (ec) {
      return absl::InternalError(absl::StrCat(final_, ": cannot move aside: ", ec.message()));
    }
  }
  fs::rename(temp_, final_, ec);  // POSIX rename replaces an empty target folder
  if (ec) {
    return absl::InternalError(
        absl::StrCat(final_, ": cannot rename ", temp_, " into place: ", ec.message()));
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
  return absl::OkStatus();
}

}  // namespace bpmcal
