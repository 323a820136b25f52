#include "common/net/server_address.h"

#include <algorithm>
#include <cctype>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace bpmcal::net {
namespace {

bool AllDigits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

absl::StatusOr<std::string> CheckPort(const std::string& address, const std::string& port) {
  int n = 0;
  if (!AllDigits(port) || !absl::SimpleAtoi(port, &n) || n < 1 || n > 65535) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--server ", address, ": the port must be an integer in [1, 65535], got \"", port, "\""));
  }
  return port;
}

}  // namespace

absl::StatusOr<std::string> NormalizeServerAddress(const std::string& address) {
  if (address.empty()) return absl::InvalidArgumentError("--server: must not be empty");
  // gRPC target URIs are the user's explicit choice.
  if (address.find("://") != std::string::npos || address.rfind("unix:", 0) == 0 ||
      address.rfind("ipv4:", 0) == 0 || address.rfind("ipv6:", 0) == 0) {
    return address;
  }
  const std::string default_port = std::to_string(kDefaultPort);
  if (AllDigits(address)) {  // "7400"
    auto port = CheckPort(address, address);
    if (!port.ok()) return port.status();
    return absl::StrCat("127.0.0.1:", *port);
  }
  if (address[0] == '[') {  // "[v6]" or "[v6]:port"
    const size_t close = address.find(']');
    if (close == std::string::npos || close == 1) {
      return absl::InvalidArgumentError(absl::StrCat("--server ", address, ": bad IPv6 address"));
    }
    const std::string rest = address.substr(close + 1);
    if (rest.empty()) return absl::StrCat(address, ":", default_port);
    if (rest[0] != ':') {
      return absl::InvalidArgumentError(absl::StrCat("--server ", address, ": bad IPv6 address"));
    }
    auto port = CheckPort(address, rest.substr(1));
    if (!port.ok()) return port.status();
    return address;
  }
  const size_t colon = address.rfind(':');
  if (colon == std::string::npos) return absl::StrCat(address, ":", default_port);  // "host"
  if (address.find(':') != colon) {  // several colons, no brackets: a bare IPv6 address
    return absl::StrCat("[", address, "]:", default_port);
  }
  auto port = CheckPort(address, address.substr(colon + 1));
  if (!port.ok()) return port.status();
  const std::string host = address.substr(0, colon);
  return absl::StrCat(host.empty() ? "127.0.0.1" : host, ":", *port);  // ":7400"
}

absl::Status WaitUntilReachable(grpc::Channel& channel, const std::string& address,
                                std::chrono::milliseconds timeout) {
  // A refused connection shows as TRANSIENT_FAILURE at once and is reported after `timeout`.
  // A connection still CONNECTING may be a slow handshake on a loaded host (gRPC allows 20 s),
  // or a silent firewall; it gets up to kSlowConnect before it is reported.
  constexpr auto kSlowConnect = std::chrono::seconds(15);
  const auto start = std::chrono::steady_clock::now();
  grpc_connectivity_state state = channel.GetState(/*try_to_connect=*/true);
  for (;;) {
    if (state == GRPC_CHANNEL_READY) return absl::OkStatus();
    const auto elapsed = std::chrono::steady_clock::now() - start;
    if ((elapsed >= timeout && state != GRPC_CHANNEL_CONNECTING) || elapsed >= kSlowConnect) {
      break;
    }
    const auto step = state == GRPC_CHANNEL_CONNECTING ? std::chrono::milliseconds(200)
                                                       : std::chrono::milliseconds(50);
    channel.WaitForStateChange(state, std::chrono::system_clock::now() + step);
    state = channel.GetState(/*try_to_connect=*/true);
  }
  // The bound that applied: `timeout` for a refused connection, kSlowConnect for a stuck one.
  const double waited = state == GRPC_CHANNEL_CONNECTING
                            ? std::chrono::duration<double>(kSlowConnect).count()
                            : timeout.count() / 1000.0;
  return absl::UnavailableError(absl::StrFormat(
      "cannot reach the coordinator at %s within %.1f s: is bpmcal-coordinator running on %s? "
      "(set --server or BPMCAL_SERVER; with TLS, --tls-ca)",
      address, waited, address));
}

}  // namespace bpmcal::net
