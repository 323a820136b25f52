#include "common/base/version.h"

#include "bpmcal_version_stamp.h"  // BPMCAL_CODE_VERSION, stamped at every build

namespace bpmcal {
const char* CodeVersion() { return BPMCAL_CODE_VERSION; }
}  // namespace bpmcal
