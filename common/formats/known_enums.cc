// CheckKnownEnums (validate.h): proto3 enums are open, so a number the schema does not define
// parses from JSON and from the wire; every consumer must refuse it the same way.
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/formats/validate.h"

namespace bpmcal {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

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
          return absl::InvalidArgumentError(
              absl::StrCat(at, ": unknown ", f->enum_type()->name(), " value ", v));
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

}  // namespace bpmcal
