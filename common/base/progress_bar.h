// The one progress-bar style of every bpmcal tool (bpmcal-sim and the bpmcal CLI).
#pragma once

#include <string>

namespace bpmcal {

// "[####------]": `width` cells (>= 0; negative means 0) filled by `fraction` (clamped to
// [0, 1], rounded down). Pure, thread-safe.
std::string ProgressBar(double fraction, int width);

}  // namespace bpmcal
