#include "solver/cli/plot_command.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <vector>

namespace bpmcal {
namespace {

namespace fs = std::filesystem;

bool IsExecutable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

}  // namespace

std::string FindPlotTool() {
  if (const char* env = std::getenv("BPMCAL_PLOT"); env != nullptr && env[0] != '\0') {
    return IsExecutable(env) ? env : "";
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> candidates;
  if (!ec) {
    candidates.push_back(exe.parent_path() / "bpmcal-plot");
    candidates.push_back(exe.parent_path() / ".." / "share" / "bpmcal" / "bpmcal-plot");
  }
#ifdef BPMCAL_SOURCE_DIR
  candidates.push_back(fs::path(BPMCAL_SOURCE_DIR) / "tools" / "bpmcal-plot");
#endif
  for (const fs::path& c : candidates) {
    if (IsExecutable(c)) return c.lexically_normal().string();
  }
  return "";
}

int RunPlotTool(const std::string& run_dir, const std::string& plot_dir, std::string* error) {
  const std::string tool = FindPlotTool();
  if (tool.empty()) {
    *error =
        "the plotting tool bpmcal-plot was not found (beside this binary, in "
        "../share/bpmcal/, or in the source tree); set BPMCAL_PLOT to its path";
    return -1;
  }
  std::vector<std::string> args = {tool, "run", run_dir};
  if (!plot_dir.empty()) {
    args.push_back("--out");
    args.push_back(plot_dir);
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    *error = std::string("fork: ") + std::strerror(errno);
    return -1;
  }
  if (pid == 0) {
    ::execv(tool.c_str(), argv.data());
    _exit(127);  // exec failed: most likely its interpreter (/usr/bin/python3) is missing
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status)) {
    *error = tool + " was killed by a signal";
    return -1;
  }
  if (WEXITSTATUS(status) == 127) {
    *error = tool +
             " could not be started: it needs /usr/bin/python3 with matplotlib "
             "(apt-get install python3-matplotlib; scripts/install-deps.sh)";
    return -1;
  }
  return WEXITSTATUS(status);
}

}  // namespace bpmcal
