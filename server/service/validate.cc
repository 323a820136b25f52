#include "server/service/validate.h"

#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/formats/validate.h"

namespace bpmcal::server {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

absl::Status Invalid(const std::string& field, const std::string& why) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", why));
}

absl::Status CheckEnumsAt(const Message& m, const std::string& path) {
  const Reflection* r = m.GetReflection();
  std::vector<const FieldDescriptor*> fields;
  r->ListFields(m, &fields);
  for (const FieldDescriptor* f : fields) {
    const std::string name = path.empty() ? f->name() : absl::StrCat(path, ".", f->name());
    const bool is_enum = f->cpp_type() == FieldDescriptor::CPPTYPE_ENUM;
    const bool is_message = f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE;
    if (!is_enum && !is_message) continue;
    const int n = f->is_repeated() ? r->FieldSize(m, f) : 1;
    for (int i = 0; i < n; ++i) {
      const std::string at = f->is_repeated() ? absl::StrCat(name, "[", i, "]") : name;
      if (is_enum) {
        const int v = f->is_repeated() ? r->GetRepeatedEnumValue(m, f, i) : r->GetEnumValue(m, f);
        if (f->enum_type()->FindValueByNumber(v) == nullptr) {
          return Invalid(at, absl::StrCat("unknown ", f->enum_type()->name(), " value ", v));
        }
      } else {
        const Message& sub =
            f->is_repeated() ? r->GetRepeatedMessage(m, f, i) : r->GetMessage(m, f);
        if (absl::Status s = CheckEnumsAt(sub, at); !s.ok()) return s;
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status CheckKnownEnums(const Message& message) { return CheckEnumsAt(message, ""); }

// One set of spec rules: the solver's own (solver/scenario/validate.cc), so the coordinator
// refuses exactly what a worker would refuse, before any worker is bothered.
absl::Status ValidateSimulationSpec(const v1::SimulationSpec& spec, const std::string& prefix) {
  absl::Status s = bpmcal::ValidateSpec(spec);
  if (s.ok() || s.code() != absl::StatusCode::kInvalidArgument) return s;
  return absl::InvalidArgumentError(absl::StrCat(prefix, s.message()));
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
