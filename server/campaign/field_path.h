// Setting scenario fields by path with protobuf reflection, so a campaign can fit any numeric
// field of SimulationSpec without code per field.
//
// Path syntax: segments separated by '.', each a field name (proto snake_case or its JSON
// lowerCamelCase), optionally followed by "[i]" to pick element i of a repeated message field.
// Intermediate singular messages are created on write; repeated elements must already exist.
// Errors are INVALID_ARGUMENT whose message names the path and the offending segment.
// Thread safety: pure functions over the message passed in.
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "google/protobuf/message.h"

namespace bpmcal::server::campaign {

enum class FieldKind { kFloating, kInteger };

// Checks that `path` resolves to a singular field of `kind` in `message`'s type (and, for
// indexed segments, that the element exists in `message`). Does not modify anything.
absl::Status CheckFieldPath(const google::protobuf::Message& message, const std::string& path,
                            FieldKind kind);

// Writes `value` into the double/float field at `path` (float: rounded to float).
absl::Status SetFloatingField(google::protobuf::Message* message, const std::string& path,
                              double value);

// Writes `value` into the (u)int32/(u)int64 field at `path`; INVALID_ARGUMENT if it does not fit.
absl::Status SetIntegerField(google::protobuf::Message* message, const std::string& path,
                             uint64_t value);

}  // namespace bpmcal::server::campaign
