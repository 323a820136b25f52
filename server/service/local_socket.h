// The coordinator's per-user Unix domain socket (issue 7 item 8; common/net/default_address.h).
// Thread-compatible; called once at start-up.
#pragma once

#include <string>

#include "absl/status/status.h"

namespace bpmcal::server {

// Before listening on a Unix socket at `socket_path`: creates its directory (mode 0700) if
// missing, then refuses (FAILED_PRECONDITION, naming the directory and the fix) a directory
// that is a symlink, is not a directory, or that another user could use to put a socket of
// their own in its place: owned by someone other than this user, or writable by group or
// others without being owned by root with the sticky bit.
absl::Status PrepareSocketDirectory(const std::string& socket_path);

// After listening: restricts the socket file to its owner (0600; connect(2) needs write
// permission, so no other user can reach the coordinator). INTERNAL if chmod fails.
absl::Status RestrictSocket(const std::string& socket_path);

}  // namespace bpmcal::server
