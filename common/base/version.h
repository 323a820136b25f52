// The code version recorded in every run's facts ("0.1.0+<git describe>").
#pragma once

namespace bpmcal {
// Static string; thread-safe.
const char* CodeVersion();
}  // namespace bpmcal
