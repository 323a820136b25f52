// Request validation at the edge (architecture.md principle 7): every error is
// INVALID_ARGUMENT whose message starts with the field path and says why, e.g.
// "spec.scenario.time_step_s: must be > 0".
#pragma once

#include <string>

#include "absl/status/status.h"
#include "bpmcal/v1/scenario.pb.h"
#include "google/protobuf/message.h"

namespace bpmcal::server {

// bpmcal::CheckKnownEnums (common/formats/validate.h) for a whole request: INVALID_ARGUMENT
// naming the first enum field whose value the schema does not define.
absl::Status CheckKnownEnums(const google::protobuf::Message& message);

// bpmcal::ValidateSpec (THE validator, common/formats/validate.h) with `prefix` (e.g. "spec.")
// before the field path of its message, code unchanged: INVALID_ARGUMENT
// "spec.scenario.time_step_s: must be > 0", or FAILED_PRECONDITION for Δt above the limit.
absl::Status ValidateSimulationSpec(const v1::SimulationSpec& spec, const std::string& prefix);

// "" is allowed; otherwise 1..128 characters of [A-Za-z0-9._:@-] (ids appear in logs, lease
// ids and file names, so no spaces, slashes or control characters).
absl::Status CheckIdentifier(const std::string& value, const std::string& field, bool required);

// sha256: 64 lower-case hex digits.
absl::Status CheckSha256(const std::string& value, const std::string& field);

}  // namespace bpmcal::server
