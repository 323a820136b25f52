// Request validation at the edge (architecture.md principle 7): every error is
// INVALID_ARGUMENT whose message starts with the field path and says why, e.g.
// "spec.scenario.time_step_s: must be > 0".
#pragma once

#include <string>

#include "absl/status/status.h"
#include "bpmcal/v1/scenario.pb.h"
#include "google/protobuf/message.h"

namespace bpmcal::server {

// INVALID_ARGUMENT naming the first enum field (recursively, in field-number order) whose
// value is not one the schema defines (proto3 enums are open, so the wire accepts any).
absl::Status CheckKnownEnums(const google::protobuf::Message& message);

// bpmcal::ValidateSpec (the solver's rules) with `prefix` (e.g. "spec.") before the field
// path of its INVALID_ARGUMENT message: "spec.scenario.time_step_s: must be > 0".
absl::Status ValidateSimulationSpec(const v1::SimulationSpec& spec, const std::string& prefix);

// "" is allowed; otherwise 1..128 characters of [A-Za-z0-9._:@-] (ids appear in logs, lease
// ids and file names, so no spaces, slashes or control characters).
absl::Status CheckIdentifier(const std::string& value, const std::string& field, bool required);

// sha256: 64 lower-case hex digits.
absl::Status CheckSha256(const std::string& value, const std::string& field);

}  // namespace bpmcal::server
