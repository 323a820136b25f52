#include "server/service/validate.h"

#include "absl/strings/str_cat.h"
#include "common/formats/validate.h"

namespace bpmcal::server {
namespace {

absl::Status Invalid(const std::string& field, const std::string& why) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", why));
}

}  // namespace

absl::Status CheckKnownEnums(const google::protobuf::Message& message) {
  return bpmcal::CheckKnownEnums(message);
}

// One set of spec rules: THE validator (common/formats/validate.h), the same function the
// worker runs inside RunSimulation, so the coordinator refuses exactly what a worker would
// refuse, before any worker is bothered. Every message starts with a field path.
absl::Status ValidateSimulationSpec(const v1::SimulationSpec& spec, const std::string& prefix) {
  absl::Status s = bpmcal::ValidateSpec(spec);
  if (s.ok()) return s;
  return absl::Status(s.code(), absl::StrCat(prefix, s.message()));
}

absl::Status CheckIdentifier(const std::string& value, const std::string& field, bool required) {
  if (value.empty()) return required ? Invalid(field, "required") : absl::OkStatus();
  if (value.size() > 128) return Invalid(field, "longer than 128 characters");
  for (char c : value) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == ':' || c == '@' || c == '-';
    if (!ok) return Invalid(field, "may contain only letters, digits and . _ : @ -");
  }
  return absl::OkStatus();
}

absl::Status CheckSha256(const std::string& value, const std::string& field) {
  bool ok = value.size() == 64;
  for (char c : value) ok = ok && ((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'));
  return ok ? absl::OkStatus() : Invalid(field, "must be 64 lower-case hex digits");
}

}  // namespace bpmcal::server
