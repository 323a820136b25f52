// Writing a whole text file with errors as absl::Status.
#pragma once

#include <string>

#include "absl/status/status.h"

namespace bpmcal {

// Creates or truncates `path` and writes `text` to it. PERMISSION_DENIED naming the path when
// it cannot be created, INTERNAL when the write fails (e.g. disk full). Thread-safe for
// distinct paths.
absl::Status WriteTextFile(const std::string& path, const std::string& text);

}  // namespace bpmcal
