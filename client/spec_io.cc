#include "client/spec_io.h"

#include <filesystem>

#include "absl/strings/str_cat.h"
#include "common/formats/result_writers.h"
#include "common/formats/spec_file.h"
#include "common/formats/staged_dir.h"

namespace bpmcal::client {

absl::StatusOr<v1::SimulationSpec> LoadSpec(const std::string& spec_path,
                                            const std::string& scenario_path) {
  if (scenario_path.empty()) return LoadSpecFile(spec_path);
  return LoadSceneAndScenario(spec_path, scenario_path);
}

std::string DefaultJobName(const std::string& spec_path) {
  const std::filesystem::path path(spec_path);
  const std::string stem = path.stem().string();
  if (stem == "spec") {
    const std::string folder =
        std::filesystem::absolute(path).lexically_normal().parent_path().filename().string();
    if (!folder.empty()) return folder;
  }
  return stem;
}

absl::Status CheckOutputFolder(const std::string& dir, bool overwrite) {
  // StagedDir::Create applies the rule (FAILED_PRECONDITION for an existing non-empty folder
  // unless overwrite); the staged temporary is removed again when it goes out of scope.
  absl::StatusOr<StagedDir> staged = StagedDir::Create(dir, overwrite);
  return staged.status();
}

absl::Status WriteResultFolder(const v1::SimulationResult& result, const v1::SimulationSpec* spec,
                               const std::string& dir, bool overwrite,
                               const std::vector<std::pair<std::string, std::string>>* extra) {
  absl::StatusOr<StagedDir> staged = StagedDir::Create(dir, overwrite);
  if (!staged.ok()) return staged.status();
  const std::string base = staged->path() + "/";
  absl::Status s = WriteCurveCsv(result, base + "curve.csv");
  if (s.ok()) s = WriteBondStatsCsv(result, base + "bond_stats.csv");
  if (s.ok() && result.states_size() > 0) {
    s = WriteStatesCsv(result, base + "states.csv", base + "walls.csv");
  }
  if (s.ok()) s = WriteSummaryJson(result, {}, base + "summary.json");
  if (s.ok() && spec != nullptr) s = WriteFileAtomically(base + "spec.json", bpmcal::ToJson(*spec));
  for (size_t k = 0; s.ok() && extra != nullptr && k < extra->size(); ++k) {
    const std::string& name = (*extra)[k].first;
    if (const size_t slash = name.find('/'); slash != std::string::npos) {
      std::error_code ec;
      std::filesystem::create_directories(base + name.substr(0, slash), ec);
      if (ec) s = absl::InternalError(absl::StrCat(name, ": cannot create folder: ", ec.message()));
    }
    if (s.ok()) s = WriteFileAtomically(base + name, (*extra)[k].second);
  }
  if (s.ok()) s = staged->Commit();
  return s;  // on error the staged folder is removed by ~StagedDir; `dir` is untouched
}

}  // namespace bpmcal::client
