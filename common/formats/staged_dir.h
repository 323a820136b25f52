// "Nothing half-written": an output folder is built in a hidden temporary sibling and renamed
// into place only when complete.
#pragma once

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace bpmcal {

class StagedDir {
 public:
  // Creates "<parent>/.<name>.partial-XXXXXX" next to `final_dir`, creating missing parent
  // folders first.
  // FAILED_PRECONDITION if final_dir exists and is not an empty folder, unless `overwrite`;
  // INTERNAL / PERMISSION_DENIED naming the path if the temporary cannot be made.
  static absl::StatusOr<StagedDir> Create(const std::string& final_dir, bool overwrite);

  StagedDir(StagedDir&& other) noexcept;
  StagedDir& operator=(StagedDir&&) = delete;
  StagedDir(const StagedDir&) = delete;
  // Removes the temporary folder and everything in it unless Commit() succeeded.
  ~StagedDir();

  // The folder to write into while the output is incomplete.
  const std::string& path() const { return temp_; }

  // Moves the temporary folder to final_dir (replacing an old one when overwrite was given:
  // the old folder is renamed aside first and deleted after the new one is in place). Each
  // rename is atomic within one file system. Call at most once.
  absl::Status Commit();

 private:
  StagedDir(std::string final_dir, std::string temp, bool overwrite)
      : final_(std::move(final_dir)), temp_(std::move(temp)), overwrite_(overwrite) {}
  std::string final_;
  std::string temp_;
  bool overwrite_ = false;
  bool committed_ = false;
};

}  // namespace bpmcal
