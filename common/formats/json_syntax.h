// A strict JSON (RFC 8259) syntax check run before protobuf's JSON parser, for two reasons:
// protobuf 3.21 reports syntax errors without a line or column, and it accepts a trailing
// comma ({"a": 1,}) that other JSON tools refuse, so a file that works here would fail
// elsewhere. Field names and values are protobuf's business; only the syntax is checked.
#pragma once

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace bpmcal {

// OK when `text` is one JSON value (any whitespace around it). Otherwise INVALID_ARGUMENT
// "line L, column C: REASON" for the first error, with 1-based line and column (columns count
// bytes; a tab is one column). Refuses trailing commas, comments, single quotes, control
// characters in strings, bad escapes, leading zeros, NaN/Infinity, nesting deeper than 200.
// Pure function; thread-safe.
absl::Status CheckJsonSyntax(absl::string_view text);

// `s` as a JSON string literal (RFC 8259 §7): quotes around it; ", \ and the control
// characters escaped (\n, \r, \t by name, the rest as \u00XX); other bytes, UTF-8 included,
// copied as they are. Pure function; thread-safe.
std::string JsonQuote(std::string_view s);

}  // namespace bpmcal
