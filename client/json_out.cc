#include "client/json_out.h"

#include <charconv>
#include <cmath>
#include <cstdint>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "bpmcal/v1/service.pb.h"
#include "common/formats/json_syntax.h"
#include "google/protobuf/descriptor.h"

namespace bpmcal::client {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

std::string Quote(const std::string& s) { return JsonQuote(s); }

std::string Number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

// "StopReason" -> "STOP_REASON_".
std::string EnumPrefix(const std::string& type_name) {
  std::string out;
  for (size_t k = 0; k < type_name.size(); ++k) {
    const char c = type_name[k];
    if (k > 0 && absl::ascii_isupper(c)) out.push_back('_');
    out.push_back(absl::ascii_toupper(c));
  }
  return out + "_";
}

void AppendMessage(const Message& m, int indent, std::string* out);

void AppendScalar(const Message& m, const FieldDescriptor* f, int index, int indent,
                  std::string* out) {
  const Reflection* r = m.GetReflection();
  const bool rep = f->is_repeated();
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32:
      absl::StrAppend(out, rep ? r->GetRepeatedInt32(m, f, index) : r->GetInt32(m, f));
      break;
    case FieldDescriptor::CPPTYPE_INT64:
      absl::StrAppend(out, rep ? r->GetRepeatedInt64(m, f, index) : r->GetInt64(m, f));
      break;
    case FieldDescriptor::CPPTYPE_UINT32:
      absl::StrAppend(out, rep ? r->GetRepeatedUInt32(m, f, index) : r->GetUInt32(m, f));
      break;
    case FieldDescriptor::CPPTYPE_UINT64:
      absl::StrAppend(out, rep ? r->GetRepeatedUInt64(m, f, index) : r->GetUInt64(m, f));
      break;
    case FieldDescriptor::CPPTYPE_DOUBLE:
      absl::StrAppend(out, Number(rep ? r->GetRepeatedDouble(m, f, index) : r->GetDouble(m, f)));
      break;
    case FieldDescriptor::CPPTYPE_FLOAT:
      absl::StrAppend(out, Number(rep ? r->GetRepeatedFloat(m, f, index) : r->GetFloat(m, f)));
      break;
    case FieldDescriptor::CPPTYPE_BOOL:
      absl::StrAppend(
          out, (rep ? r->GetRepeatedBool(m, f, index) : r->GetBool(m, f)) ? "true" : "false");
      break;
    case FieldDescriptor::CPPTYPE_ENUM:
      absl::StrAppend(out,
                      Quote(EnumWord(rep ? *r->GetRepeatedEnum(m, f, index) : *r->GetEnum(m, f))));
      break;
    case FieldDescriptor::CPPTYPE_STRING: {
      const std::string v = rep ? r->GetRepeatedString(m, f, index) : r->GetString(m, f);
      absl::StrAppend(out,
                      Quote(f->type() == FieldDescriptor::TYPE_BYTES ? absl::Base64Escape(v) : v));
      break;
    }
    case FieldDescriptor::CPPTYPE_MESSAGE:
      AppendMessage(rep ? r->GetRepeatedMessage(m, f, index) : r->GetMessage(m, f), indent, out);
      break;
  }
}

void AppendMessage(const Message& m, int indent, std::string* out) {
  const Reflection* r = m.GetReflection();
  const auto* d = m.GetDescriptor();
  const std::string pad(indent + 2, ' ');
  bool first = true;
  out->push_back('{');
  for (int k = 0; k < d->field_count(); ++k) {
    const FieldDescriptor* f = d->field(k);
    const bool presence =
        f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE || f->containing_oneof() != nullptr;
    if (!f->is_repeated() && presence && !r->HasField(m, f)) continue;
    absl::StrAppend(out, first ? "\n" : ",\n", pad, Quote(f->json_name()), ": ");
    first = false;
    if (f->is_repeated()) {
      const int n = r->FieldSize(m, f);
      if (n == 0) {
        out->append("[]");
        continue;
      }
      out->push_back('[');
      for (int i = 0; i < n; ++i) {
        absl::StrAppend(out, i ? ",\n" : "\n", pad, "  ");
        AppendScalar(m, f, i, indent + 4, out);
      }
      absl::StrAppend(out, "\n", pad, "]");
    } else {
      AppendScalar(m, f, 0, indent + 2, out);
    }
  }
  if (!first) absl::StrAppend(out, "\n", std::string(indent, ' '));
  out->push_back('}');
}

}  // namespace

std::string EnumWord(const google::protobuf::EnumValueDescriptor& value) {
  if (value.type() == v1::JobState_descriptor() && value.number() == v1::JOB_STATE_LEASED) {
    return "running";  // a live lease is what users call running (the CLI shows RUNNING)
  }
  std::string name = value.name();
  const std::string prefix = EnumPrefix(value.type()->name());
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  return absl::AsciiStrToLower(name);
}

std::string ToJson(const Message& message) {
  std::string out;
  AppendMessage(message, 0, &out);
  out.push_back('\n');
  return out;
}

std::string ToJsonObject(const std::vector<std::pair<std::string, const Message*>>& members) {
  std::string out = "{";
  for (size_t k = 0; k < members.size(); ++k) {
    absl::StrAppend(&out, k ? ",\n" : "\n", "  ", Quote(members[k].first), ": ");
    AppendMessage(*members[k].second, 2, &out);
  }
  out += members.empty() ? "}\n" : "\n}\n";
  return out;
}

}  // namespace bpmcal::client
