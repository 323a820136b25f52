#include "client/spec_io.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "solver/io/result_writers.h"
#include "solver/io/spec_file.h"

namespace bpmcal::client {

absl::StatusOr<v1::SimulationSpec> LoadSpec(const std::string& spec_path,
                                            const std::string& scenario_path) {
  if (scenario_path.empty()) return LoadSpecFile(spec_path);
  return LoadSceneAndScenario(spec_path, scenario_path);
}

absl::Status WriteResultFolder(const v1::SimulationResult& result, const std::string& dir) {
  namespace fs = std::filesystem;
  // Write into a sibling "<dir>.tmp-<pid>" and rename it into place, so that `dir` either
  // holds a complete set of files or is left as it was.
  const fs::path target = fs::absolute(fs::path(dir)).lexically_normal();
  const fs::path staging = target.parent_path() / absl::StrCat(".", target.filename().string(),
                                                               ".tmp-", getpid());
  std::error_code ec;
  fs::remove_all(staging, ec);
  if (!fs::create_directories(staging, ec) && ec) {
    return absl::PermissionDeniedError(absl::StrCat(staging.string(), ": ", ec.message()));
  }
  absl::Status s = WriteCurveCsv(result, (staging / "curve.csv").string());
  if (s.ok()) s = WriteBondStatsCsv(result, (staging / "bond_stats.csv").string());
  if (s.ok() && result.states_size() > 0) {
    s = WriteStatesCsv(result, (staging / "states.csv").string(), (staging / "walls.csv").string());
  }
  if (s.ok()) s = WriteSummaryJson(result, {}, (staging / "summary.json").string());
  if (s.ok() && fs::exists(target, ec)) {
    // Replace an earlier output folder of the same name.
    fs::remove_all(target, ec);
    if (ec) s = absl::PermissionDeniedError(absl::StrCat(target.string(), ": ", ec.message()));
  }
  if (s.ok()) {
    fs::rename(staging, target, ec);
    if (ec) s = absl::PermissionDeniedError(absl::StrCat(target.string(), ": ", ec.message()));
  }
  if (!s.ok()) fs::remove_all(staging, ec);
  return s;
}

}  // namespace bpmcal::client
