#include "server/service/validate.h"

#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"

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
        const Message& sub = f->is_repeated() ? r->GetRepeatedMessage(m, f, i) : r->GetMessage(m, f);
        if (absl::Status s = CheckEnumsAt(sub, at); !s.ok()) return s;
      }
    }
  }
  return absl::OkStatus();
}

bool Positive(double v) { return std::isfinite(v) && v > 0; }

}  // namespace

absl::Status CheckKnownEnums(const Message& message) { return CheckEnumsAt(message, ""); }

// The edge checks the coordinator can do without the solver; the solver's own
// bpmcal::ValidateSpec (solver/scenario/run.h) repeats and extends them on the worker.
absl::Status ValidateSimulationSpec(const v1::SimulationSpec& spec, const std::string& prefix) {
  const std::string sc = prefix + "scenario";
  const std::string sn = prefix + "scene";
  if (!spec.has_scenario()) return Invalid(sc, "required");
  const v1::Scenario& scenario = spec.scenario();
  if (!Positive(scenario.time_step_s())) {
    return Invalid(sc + ".time_step_s", absl::StrCat("must be > 0, got ", scenario.time_step_s()));
  }
  switch (scenario.protocol_case()) {
    case v1::Scenario::kCompaction:
      if (!Positive(scenario.compaction().piston_velocity_m_s())) {
        return Invalid(sc + ".compaction.piston_velocity_m_s", "must be > 0");
      }
      break;
    case v1::Scenario::kDynamic:
      if (!Positive(scenario.dynamic().end_time_s())) {
        return Invalid(sc + ".dynamic.end_time_s", "must be > 0");
      }
      break;
    default:
      return Invalid(sc, "one of compaction or dynamic is required");
  }
  if (!spec.has_scene()) return Invalid(sn, "required");
  const v1::Scene& scene = spec.scene();
  if (scene.particles_size() == 0 && !scene.has_agglomerate()) {
    return Invalid(sn + ".particles", "empty, and no scene.agglomerate to generate them");
  }
  if (scene.materials_size() == 0) return Invalid(sn + ".materials", "at least one is required");
  for (int i = 0; i < scene.particles_size(); ++i) {
    const v1::Particle& p = scene.particles(i);
    const std::string at = absl::StrCat(sn, ".particles[", i, "]");
    if (!Positive(p.radius_m())) return Invalid(at + ".radius_m", "must be > 0");
    if (static_cast<int>(p.material()) >= scene.materials_size()) {
      return Invalid(at + ".material", absl::StrCat("index ", p.material(), " out of range (",
                                                    scene.materials_size(), " materials)"));
    }
  }
  return absl::OkStatus();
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
