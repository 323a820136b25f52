#include "server/service/local_socket.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "absl/strings/str_cat.h"

namespace bpmcal::server {

absl::Status PrepareSocketDirectory(const std::string& socket_path) {
  const std::string dir = std::filesystem::path(socket_path).parent_path().string();
  if (dir.empty()) return absl::OkStatus();  // relative name in the working directory
  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) {
    return absl::FailedPreconditionError(
        absl::StrCat(dir, ": cannot create the socket directory: ", std::strerror(errno)));
  }
  struct stat st;
  if (::lstat(dir.c_str(), &st) != 0) {
    return absl::FailedPreconditionError(absl::StrCat(dir, ": ", std::strerror(errno)));
  }
  const auto refuse = [&](const char* why) {
    return absl::FailedPreconditionError(
        absl::StrCat(dir, ": ", why,
                     "; another user could replace the coordinator's socket there. Remove it "
                     "or choose another --listen unix:PATH"));
  };
  if (S_ISLNK(st.st_mode)) return refuse("the socket directory is a symbolic link");
  if (!S_ISDIR(st.st_mode)) return refuse("not a directory");
  const bool ours = st.st_uid == ::geteuid();
  const bool shared_writable = (st.st_mode & (S_IWGRP | S_IWOTH)) != 0;
  if (!ours && st.st_uid != 0) return refuse("the socket directory belongs to another user");
  if (shared_writable && !(st.st_uid == 0 && (st.st_mode & S_ISVTX))) {
    return refuse("the socket directory is writable by other users");
  }
  return absl::OkStatus();
}

absl::Status RestrictSocket(const std::string& socket_path) {
  if (::chmod(socket_path.c_str(), 0600) != 0) {
    return absl::InternalError(
        absl::StrCat(socket_path, ": cannot restrict the socket to 0600: ", std::strerror(errno)));
  }
  return absl::OkStatus();
}

}  // namespace bpmcal::server
