#include "server/campaign/parameter_space.h"

#include <cmath>
#include <map>

#include "absl/strings/str_cat.h"
#include "server/campaign/field_path.h"

namespace bpmcal::server::campaign {
namespace {

bool ValidName(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

}  // namespace

absl::StatusOr<ParameterSpace> ParameterSpace::Create(const v1::CampaignSpec& spec) {
  ParameterSpace ps;
  std::map<std::string, int> by_name;
  for (int i = 0; i < spec.parameters_size(); ++i) {
    const v1::Parameter& p = spec.parameters(i);
    const std::string at = absl::StrCat("spec.parameters[", i, "].");
    auto bad = [&](const std::string& field, const std::string& why) {
      return absl::InvalidArgumentError(absl::StrCat(at, field, ": ", why));
    };
    if (!ValidName(p.name())) return bad("name", "1..64 characters of [A-Za-z0-9_] required");
    if (!by_name.emplace(p.name(), i).second) {
      return bad("name", absl::StrCat("'", p.name(), "' is used twice"));
    }
    if (p.path().empty()) return bad("path", "required");
    for (int e = 0; e < spec.experiments_size(); ++e) {
      absl::Status s =
          CheckFieldPath(spec.experiments(e).scenario(), p.path(), FieldKind::kFloating);
      if (!s.ok()) {
        return bad("path", absl::StrCat(s.message(), " (in experiments[", e, "].scenario)"));
      }
    }
    Param param;
    param.path = p.path();
    param.log = p.scale() == v1::PARAMETER_SCALE_LOG;
    ps.names_.push_back(p.name());
    if (!p.tied_to().empty()) {
      ps.params_.push_back(param);  // source resolved below
      continue;
    }
    if (!std::isfinite(p.start())) return bad("start", "must be a finite number");
    if (p.fixed()) {
      param.fixed_value = p.start();
      ps.params_.push_back(param);
      continue;
    }
    if (!std::isfinite(p.lower())) return bad("lower", "must be a finite number");
    if (!std::isfinite(p.upper())) return bad("upper", "must be a finite number");
    if (!(p.lower() < p.upper())) {
      return bad("upper", absl::StrCat("must be > lower (", p.lower(), "), got ", p.upper()));
    }
    if (p.start() < p.lower() || p.start() > p.upper()) {
      return bad("start",
                 absl::StrCat(p.start(), " is outside [", p.lower(), ", ", p.upper(), "]"));
    }
    if (param.log && !(p.lower() > 0)) return bad("lower", "must be > 0 for a log-scale parameter");
    param.free_index = static_cast<int>(ps.free_.size());
    ps.free_.push_back(i);
    auto u = [&](double v) { return param.log ? std::log10(v) : v; };
    ps.start_u_.push_back(u(p.start()));
    ps.lower_u_.push_back(u(p.lower()));
    ps.upper_u_.push_back(u(p.upper()));
    ps.params_.push_back(param);
  }
  for (int i = 0; i < spec.parameters_size(); ++i) {
    const v1::Parameter& p = spec.parameters(i);
    if (p.tied_to().empty()) continue;
    const std::string at = absl::StrCat("spec.parameters[", i, "].tied_to: ");
    auto it = by_name.find(p.tied_to());
    if (it == by_name.end()) {
      return absl::InvalidArgumentError(absl::StrCat(at, "no parameter named '", p.tied_to(), "'"));
    }
    if (it->second == i || !spec.parameters(it->second).tied_to().empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat(at, "'", p.tied_to(), "' must be another parameter that is not tied"));
    }
    ps.params_[i].source = it->second;
  }
  if (ps.free_.empty()) {
    return absl::InvalidArgumentError("spec.parameters: at least one free parameter required");
  }
  return ps;
}

std::vector<double> ParameterSpace::Values(const std::vector<double>& u) const {
  std::vector<double> v(params_.size());
  for (size_t i = 0; i < params_.size(); ++i) {
    const Param& p = params_[i];
    if (p.free_index >= 0) {
      const double x = u[p.free_index];
      v[i] = p.log ? std::pow(10.0, x) : x;
    } else if (p.source < 0) {
      v[i] = p.fixed_value;
    }
  }
  for (size_t i = 0; i < params_.size(); ++i) {
    if (params_[i].source >= 0) v[i] = v[params_[i].source];
  }
  return v;
}

std::vector<double> ParameterSpace::ToU(const std::vector<double>& free_values) const {
  std::vector<double> u(free_values.size());
  for (size_t k = 0; k < free_.size() && k < free_values.size(); ++k) {
    u[k] = params_[free_[k]].log ? std::log10(free_values[k]) : free_values[k];
  }
  return u;
}

absl::Status ParameterSpace::Apply(const std::vector<double>& values,
                                   v1::SimulationSpec* spec) const {
  for (size_t i = 0; i < params_.size(); ++i) {
    if (absl::Status s = SetFloatingField(spec, params_[i].path, values[i]); !s.ok()) return s;
  }
  return absl::OkStatus();
}

std::vector<double> FminsearchInitialStep(const std::vector<double>& x0) {
  std::vector<double> dx(x0.size());
  for (size_t i = 0; i < x0.size(); ++i) dx[i] = x0[i] != 0.0 ? 0.05 * x0[i] : 0.00025;
  return dx;
}

}  // namespace bpmcal::server::campaign
