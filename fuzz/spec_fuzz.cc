// Fuzz target: a spec file's text through the parser (protobuf JSON, common/formats/spec_file.h)
// and the validator (ValidateSpec, resource limits included). Properties beyond "no crash,
// no leak, no UB" (checked by ASan/UBSan/LSan):
// - every rejection names a field: ValidateSpec's message starts with "scene" or "scenario";
// - a spec that parses prints to JSON that parses back to an equal message (field values
//   compared with ==, unset fields as their defaults, NaN equal to NaN: protobuf's JSON printer
//   drops -0.0 as a default value, so a -0.0 comes back as +0.0; found by this target on
//   examples/bonded-pair).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "google/protobuf/stubs/logging.h"

#include "common/formats/spec_file.h"
#include "common/formats/validate.h"
#include "google/protobuf/util/field_comparator.h"
#include "google/protobuf/util/message_differencer.h"

namespace {

[[noreturn]] void Violation(const char* what, const std::string& detail) {
  std::fprintf(stderr, "property violated: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

// Protobuf logs every malformed input it parses (e.g. invalid UTF-8 in a string field) to
// stderr; at thousands of inputs a second that is most of the time spent. Refusals are checked
// through the returned statuses instead.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  bpmcal::v1::SimulationSpec spec;
  const absl::Status parsed = bpmcal::ParseJson(text, "", &spec);
  if (!parsed.ok()) {
    if (parsed.message().empty()) Violation("parse error without a message", text);
    return 0;
  }
  const absl::Status valid = bpmcal::ValidateSpec(spec);
  if (!valid.ok()) {
    const std::string msg(valid.message());
    if (msg.rfind("scene", 0) != 0 && msg.rfind("scenario", 0) != 0) {
      Violation("rejection does not name a field", msg);
    }
  }
  bpmcal::v1::SimulationSpec again;
  const absl::Status reparsed = bpmcal::ParseJson(bpmcal::ToJson(spec), "", &again);
  if (!reparsed.ok()) Violation("printed JSON does not parse", std::string(reparsed.message()));
  google::protobuf::util::DefaultFieldComparator comparator;
  comparator.set_treat_nan_as_equal(true);  // "NaN" parses; NaN != NaN would be a false alarm
  google::protobuf::util::MessageDifferencer differencer;
  differencer.set_field_comparator(&comparator);
  // A proto3 scalar holding -0.0 counts as "set" (its bits are not zero) but the JSON printer
  // drops it as a default value; EQUIVALENT compares an unset field as its default, so that
  // -0.0 == +0.0 by value instead of "field missing".
  differencer.set_message_field_comparison(google::protobuf::util::MessageDifferencer::EQUIVALENT);
  if (!differencer.Compare(again, spec)) {
    Violation("JSON round trip changed the spec", spec.ShortDebugString());
  }
  return 0;
}
