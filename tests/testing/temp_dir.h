// THE temporary folder of the tests (one helper; tests/io, tests/server and tests/integration
// use it). Header-only, standard library only.
#pragma once

#include <stdlib.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

namespace bpmcal::test_util {

// A new empty folder "<$TMPDIR or /tmp>/<prefix>-XXXXXX" (mkdtemp: unique, mode 0700), removed
// with everything in it on destruction unless the environment has BPMCAL_KEEP_TEST_DIRS=1 (to
// look at a failed test's files). path() is empty if the folder could not be made. Not
// copyable; one owner.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "bpmcal-test") {
    const char* base = std::getenv("TMPDIR");
    std::string pattern =
        std::string(base != nullptr && *base ? base : "/tmp") + "/" + prefix + "-XXXXXX";
    path_ = ::mkdtemp(pattern.data()) != nullptr ? pattern : std::string();
  }
  ~TempDir() {
    const char* keep = std::getenv("BPMCAL_KEEP_TEST_DIRS");
    if (keep != nullptr && std::string(keep) == "1") return;
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

  // Writes `text` to `name` inside the folder and returns its path.
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(File(name), std::ios::binary) << text;
    return File(name);
  }

  // Names of the entries in the folder, sorted.
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path_))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  std::string path_;
};

}  // namespace bpmcal::test_util
