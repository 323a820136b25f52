#include "common/formats/result_checks.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"

namespace bpmcal {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

absl::Status NotFinite(const std::string& path, double v) {
  return absl::InvalidArgumentError(absl::StrCat(path, ": not finite (", v, ")"));
}

// Walks `m` by reflection so that a field added to result.proto later is checked too.
absl::Status CheckMessage(const Message& m, const std::string& path) {
  const google::protobuf::Descriptor* d = m.GetDescriptor();
  const Reflection* r = m.GetReflection();
  for (int f = 0; f < d->field_count(); ++f) {
    const FieldDescriptor* fd = d->field(f);
    const std::string name = absl::StrCat(path, ".", fd->name());
    const auto type = fd->cpp_type();
    if (type != FieldDescriptor::CPPTYPE_DOUBLE && type != FieldDescriptor::CPPTYPE_FLOAT &&
        type != FieldDescriptor::CPPTYPE_MESSAGE) {
      continue;
    }
    if (fd->is_repeated()) {
      const int n = r->FieldSize(m, fd);
      for (int k = 0; k < n; ++k) {
        const std::string item = absl::StrCat(name, "[", k, "]");
        if (type == FieldDescriptor::CPPTYPE_MESSAGE) {
          if (auto st = CheckMessage(r->GetRepeatedMessage(m, fd, k), item); !st.ok()) return st;
        } else {
          const double v = type == FieldDescriptor::CPPTYPE_DOUBLE ? r->GetRepeatedDouble(m, fd, k)
                                                                   : r->GetRepeatedFloat(m, fd, k);
          if (!std::isfinite(v)) return NotFinite(item, v);
        }
      }
      continue;
    }
    if (type == FieldDescriptor::CPPTYPE_MESSAGE) {
      if (!r->HasField(m, fd)) continue;
      if (auto st = CheckMessage(r->GetMessage(m, fd), name); !st.ok()) return st;
      continue;
    }
    const double v =
        type == FieldDescriptor::CPPTYPE_DOUBLE ? r->GetDouble(m, fd) : r->GetFloat(m, fd);
    if (!std::isfinite(v)) return NotFinite(name, v);
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status CheckResultFinite(const v1::SimulationResult& result) {
  return CheckMessage(result, "result");
}

absl::Status CheckResultSize(const v1::SimulationResult& result, std::uint64_t max_bytes) {
  const std::uint64_t bytes = result.ByteSizeLong();
  if (bytes <= max_bytes) return absl::OkStatus();
  return absl::ResourceExhaustedError(
      absl::StrCat("result: ", bytes, " bytes serialized, more than the message limit ", max_bytes,
                   " bytes (", result.states_size(), " state samples, ", result.bond_stats_size(),
                   " bond-statistics samples, ", result.curve_size(),
                   " curve points); record fewer output times, particles or samples"));
}

}  // namespace bpmcal
