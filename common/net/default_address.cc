#include "common/net/default_address.h"

#include <unistd.h>

#include <cstdlib>

namespace bpmcal::net {

std::string DefaultLocalAddress(const char* xdg_runtime_dir, unsigned uid) {
  const std::string dir = xdg_runtime_dir != nullptr && xdg_runtime_dir[0] != '\0'
                              ? std::string(xdg_runtime_dir)
                              : "/tmp/bpmcal-" + std::to_string(uid);
  return "unix:" + dir + "/bpmcal.sock";
}

std::string DefaultLocalAddress() {
  return DefaultLocalAddress(std::getenv("XDG_RUNTIME_DIR"), static_cast<unsigned>(getuid()));
}

bool IsUnixAddress(const std::string& address, std::string* path) {
  std::string rest;
  if (address.rfind("unix://", 0) == 0) {
    rest = address.substr(7);
  } else if (address.rfind("unix:", 0) == 0) {
    rest = address.substr(5);
  } else {
    return false;
  }
  if (path != nullptr) *path = rest;
  return !rest.empty();
}

}  // namespace bpmcal::net
