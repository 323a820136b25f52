// JSON output of the bpmcal CLI (--json): for jq and scripts, so numbers are JSON numbers
// (protobuf's own JSON writes 64-bit integers as strings) and enum values are the words the
// CLI accepts ("running", "succeeded", "cpu", "force"; protobuf writes "JOB_STATE_LEASED").
// Field names are protobuf's lowerCamelCase JSON names.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "google/protobuf/message.h"

namespace bpmcal::client {

// `message` as an indented JSON object, newline-terminated. Every scalar and repeated field
// is printed (defaults too); unset sub-messages and oneof members are left out. Doubles in
// shortest round-trip form (std::to_chars); NaN and infinities as null. Bytes as base64.
// Pure; thread-safe.
std::string ToJson(const google::protobuf::Message& message);

// One object whose members are the given messages: {"job": {...}, "facts": {...}}.
std::string ToJsonObject(
    const std::vector<std::pair<std::string, const google::protobuf::Message*>>& members);

// The word for an enum value: the value name without its type's prefix, lower case
// (JOB_STATE_SUCCEEDED -> "succeeded", BACKEND_CPU -> "cpu"); JOB_STATE_LEASED -> "running".
std::string EnumWord(const google::protobuf::EnumValueDescriptor& value);

}  // namespace bpmcal::client
