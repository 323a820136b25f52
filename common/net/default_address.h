// The coordinator's default address, shared by bpmcal-coordinator (--listen), bpmcal-worker
// and the bpmcal CLI (--server), so that all three meet without flags on one machine.
//
// The default is a per-user Unix domain socket, not a TCP port: on a shared host a loopback
// port is open to every local user (issue 7 item 8: anyone could list, cancel and submit
// jobs, register as a worker and record a forged result). The socket is created mode 0600
// in a directory only its user can enter, so the kernel's file permissions are the access
// control; TCP (loopback or not) is used only when asked for, with tokens (docs/service.md).
#pragma once

#include <string>

namespace bpmcal::net {

// "unix:<dir>/bpmcal.sock" with <dir> = `xdg_runtime_dir` when non-empty (systemd's per-user
// /run/user/<uid>, mode 0700), else "/tmp/bpmcal-<uid>". Pure: the caller passes
// getenv("XDG_RUNTIME_DIR") (may be null) and getuid().
std::string DefaultLocalAddress(const char* xdg_runtime_dir, unsigned uid);

// DefaultLocalAddress of the calling process's environment and real user id.
std::string DefaultLocalAddress();

// True for a "unix:" (or "unix://") target; `path` (may be null) receives the socket path.
bool IsUnixAddress(const std::string& address, std::string* path);

}  // namespace bpmcal::net
