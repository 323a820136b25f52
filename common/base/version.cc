#include "common/base/version.h"

#ifndef BPMCAL_CODE_VERSION
#define BPMCAL_CODE_VERSION "unknown"
#endif

namespace bpmcal {
const char* CodeVersion() { return BPMCAL_CODE_VERSION; }
}  // namespace bpmcal
