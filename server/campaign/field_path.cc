#include "server/campaign/field_path.h"

#include <limits>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "google/protobuf/descriptor.h"

namespace bpmcal::server::campaign {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

struct Segment {
  std::string name;
  int index = -1;  // -1: no [i]
};

absl::StatusOr<std::vector<Segment>> Split(const std::string& path) {
  if (path.empty()) return absl::InvalidArgumentError("empty path");
  std::vector<Segment> out;
  for (absl::string_view part : absl::StrSplit(path, '.')) {
    Segment seg;
    const size_t open = part.find('[');
    if (open == absl::string_view::npos) {
      seg.name = std::string(part);
    } else {
      if (part.back() != ']')
        return absl::InvalidArgumentError(absl::StrCat("bad segment '", part, "'"));
      seg.name = std::string(part.substr(0, open));
      absl::string_view idx = part.substr(open + 1, part.size() - open - 2);
      if (!absl::SimpleAtoi(idx, &seg.index) || seg.index < 0) {
        return absl::InvalidArgumentError(absl::StrCat("bad index in '", part, "'"));
      }
    }
    if (seg.name.empty())
      return absl::InvalidArgumentError(absl::StrCat("empty segment in '", path, "'"));
    out.push_back(std::move(seg));
  }
  return out;
}

const FieldDescriptor* FindField(const google::protobuf::Descriptor* d, const std::string& name) {
  if (const FieldDescriptor* f = d->FindFieldByName(name)) return f;
  for (int i = 0; i < d->field_count(); ++i) {
    if (d->field(i)->json_name() == name) return d->field(i);
  }
  return nullptr;
}

bool IsFloating(const FieldDescriptor* f) {
  return f->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE ||
         f->cpp_type() == FieldDescriptor::CPPTYPE_FLOAT;
}
bool IsInteger(const FieldDescriptor* f) {
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32:
    case FieldDescriptor::CPPTYPE_UINT32:
    case FieldDescriptor::CPPTYPE_INT64:
    case FieldDescriptor::CPPTYPE_UINT64:
      return true;
    default:
      return false;
  }
}

// Walks to the message holding the last segment. With `mutable_root`, creates intermediate
// singular messages; else only reads (`root`). Returns the leaf descriptor.
absl::StatusOr<const FieldDescriptor*> Walk(const Message& root, Message* mutable_root,
                                            const std::string& path, FieldKind kind,
                                            Message** leaf_owner) {
  absl::StatusOr<std::vector<Segment>> segs = Split(path);
  if (!segs.ok())
    return absl::InvalidArgumentError(absl::StrCat("'", path, "': ", segs.status().message()));
  const Message* cur = &root;
  Message* mcur = mutable_root;
  for (size_t i = 0; i < segs->size(); ++i) {
    const Segment& s = (*segs)[i];
    const FieldDescriptor* f = FindField(cur->GetDescriptor(), s.name);
    if (f == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("'", path, "': ", cur->GetDescriptor()->name(),
                                                     " has no field '", s.name, "'"));
    }
    const bool last = i + 1 == segs->size();
    if (last) {
      if (s.index >= 0 || f->is_repeated()) {
        return absl::InvalidArgumentError(
            absl::StrCat("'", path, "': '", s.name, "' must be a singular scalar field"));
      }
      if ((kind == FieldKind::kFloating && !IsFloating(f)) ||
          (kind == FieldKind::kInteger && !IsInteger(f))) {
        return absl::InvalidArgumentError(absl::StrCat(
            "'", path, "': '", s.name, "' is not ",
            kind == FieldKind::kFloating ? "a floating-point" : "an integer", " field"));
      }
      if (leaf_owner) *leaf_owner = mcur;
      return f;
    }
    if (f->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE) {
      return absl::InvalidArgumentError(
          absl::StrCat("'", path, "': '", s.name, "' is not a message field"));
    }
    if (f->is_repeated()) {
      if (s.index < 0) {
        return absl::InvalidArgumentError(
            absl::StrCat("'", path, "': '", s.name, "' is repeated, write '", s.name, "[i]'"));
      }
      const int size = cur->GetReflection()->FieldSize(*cur, f);
      if (s.index >= size) {
        return absl::InvalidArgumentError(absl::StrCat("'", path, "': ", s.name, "[", s.index,
                                                       "] does not exist (", size, " elements)"));
      }
      cur = &cur->GetReflection()->GetRepeatedMessage(*cur, f, s.index);
      if (mcur) mcur = mcur->GetReflection()->MutableRepeatedMessage(mcur, f, s.index);
    } else {
      if (s.index >= 0) {
        return absl::InvalidArgumentError(
            absl::StrCat("'", path, "': '", s.name, "' is not repeated"));
      }
      if (mcur) {
        mcur = mcur->GetReflection()->MutableMessage(mcur, f);
        cur = mcur;
      } else {
        cur = &cur->GetReflection()->GetMessage(*cur, f);
      }
    }
  }
  return absl::InternalError("unreachable");
}

}  // namespace

absl::Status CheckFieldPath(const Message& message, const std::string& path, FieldKind kind) {
  return Walk(message, nullptr, path, kind, nullptr).status();
}

absl::Status SetFloatingField(Message* message, const std::string& path, double value) {
  Message* owner = nullptr;
  absl::StatusOr<const FieldDescriptor*> f =
      Walk(*message, message, path, FieldKind::kFloating, &owner);
  if (!f.ok()) return f.status();
  if ((*f)->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) {
    owner->GetReflection()->SetDouble(owner, *f, value);
  } else {
    owner->GetReflection()->SetFloat(owner, *f, static_cast<float>(value));
  }
  return absl::OkStatus();
}

absl::Status SetIntegerField(Message* message, const std::string& path, uint64_t value) {
  Message* owner = nullptr;
  absl::StatusOr<const FieldDescriptor*> f =
      Walk(*message, message, path, FieldKind::kInteger, &owner);
  if (!f.ok()) return f.status();
  const auto* r = owner->GetReflection();
  auto too_big = [&] {
    return absl::InvalidArgumentError(absl::StrCat("'", path, "': ", value, " does not fit"));
  };
  switch ((*f)->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT32:
      if (value > static_cast<uint64_t>(std::numeric_limits<int32_t>::max())) return too_big();
      r->SetInt32(owner, *f, static_cast<int32_t>(value));
      break;
    case FieldDescriptor::CPPTYPE_UINT32:
      if (value > std::numeric_limits<uint32_t>::max()) return too_big();
      r->SetUInt32(owner, *f, static_cast<uint32_t>(value));
      break;
    case FieldDescriptor::CPPTYPE_INT64:
      if (value > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) return too_big();
      r->SetInt64(owner, *f, static_cast<int64_t>(value));
      break;
    default:
      r->SetUInt64(owner, *f, value);
  }
  return absl::OkStatus();
}

}  // namespace bpmcal::server::campaign
