#include "server/campaign/spec_check.h"

#include <cmath>
#include <set>

#include "absl/strings/str_cat.h"
#include "server/campaign/bed_configs.h"
#include "server/campaign/field_path.h"
#include "server/campaign/optimizer.h"

namespace bpmcal::server::campaign {
namespace {

bool ValidId(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-')) {
      return false;
    }
  }
  return true;
}

absl::Status Bad(const std::string& field, const std::string& why) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", why));
}

absl::Status CheckCurve(const v1::ExperimentCurve& c, const std::string& at) {
  if (c.x_size() < 2) {
    return Bad(at + "x", "at least 2 points required (import the experiment's source first)");
  }
  if (c.mean_size() != c.x_size()) {
    return Bad(at + "mean", absl::StrCat(c.mean_size(), " values for ", c.x_size(), " x values"));
  }
  if (c.std_size() != 0 && c.std_size() != c.x_size()) {
    return Bad(at + "std", absl::StrCat(c.std_size(), " values for ", c.x_size(), " x values"));
  }
  for (int k = 0; k < c.x_size(); ++k) {
    if (!std::isfinite(c.x(k)) || !std::isfinite(c.mean(k)) ||
        (c.std_size() && !std::isfinite(c.std(k)))) {
      return Bad(absl::StrCat(at, "x[", k, "]"), "point is not a finite number");
    }
    if (k > 0 && !(c.x(k) > c.x(k - 1))) {
      return Bad(absl::StrCat(at, "x[", k, "]"), "x must increase strictly");
    }
  }
  return absl::OkStatus();
}

}  // namespace

int ReplicateCount(const v1::CampaignExperiment& experiment) {
  if (experiment.has_beds()) return static_cast<int>(BedSeeds(experiment.beds()).size());
  return experiment.replicates().seed_path().empty()
             ? 1
             : std::max(1, experiment.replicates().seeds_size());
}

uint32_t MaxTrials(const v1::CampaignSpec& spec, size_t free_count) {
  if (spec.stop().max_evaluations() > 0) return spec.stop().max_evaluations();
  return static_cast<uint32_t>(200 * free_count);
}

absl::Status ValidateCampaignSpec(const v1::CampaignSpec& spec) {
  if (spec.name().size() > 256) return Bad("spec.name", "longer than 256 characters");
  if (spec.experiments_size() == 0) return Bad("spec.experiments", "at least one required");
  std::set<std::string> ids;
  for (int e = 0; e < spec.experiments_size(); ++e) {
    const v1::CampaignExperiment& ce = spec.experiments(e);
    const std::string at = absl::StrCat("spec.experiments[", e, "].");
    const v1::Experiment& x = ce.experiment();
    if (!ValidId(x.id()))
      return Bad(at + "experiment.id", "1..64 characters of [A-Za-z0-9_.-] required");
    if (!ids.insert(x.id()).second)
      return Bad(at + "experiment.id", absl::StrCat("'", x.id(), "' is used twice"));
    if (!std::isfinite(x.weight()) || x.weight() < 0) {
      return Bad(at + "experiment.weight", "must be a finite number >= 0 (0 means 1)");
    }
    if (absl::Status s = CheckCurve(x.curve(), at + "experiment.curve."); !s.ok()) return s;
    if (!ce.has_scenario()) return Bad(at + "scenario", "required");
    if (!ce.scenario().scenario().has_compaction()) {
      return Bad(at + "scenario.scenario.compaction", "a campaign's scenario must be a compaction");
    }
    const v1::Replicates& r = ce.replicates();
    if (ce.has_beds()) {
      if (absl::Status s = BedExperimentCheck(ce, at); !s.ok()) return s;
    } else if (!r.seed_path().empty()) {
      if (r.seeds_size() == 0)
        return Bad(at + "replicates.seeds", "at least one seed for seed_path");
      absl::Status s = CheckFieldPath(ce.scenario(), r.seed_path(), FieldKind::kInteger);
      if (!s.ok()) return Bad(at + "replicates.seed_path", std::string(s.message()));
    } else if (r.seeds_size() != 0) {
      return Bad(at + "replicates.seed_path", "required when seeds are given");
    }
  }
  absl::StatusOr<ParameterSpace> space = ParameterSpace::Create(spec);
  if (!space.ok()) return space.status();
  const v1::Objective& o = spec.objective();
  if (!std::isfinite(o.failure_penalty()) || o.failure_penalty() < 0) {
    return Bad("spec.objective.failure_penalty", "must be a finite number >= 0");
  }
  const v1::Optimizer& opt = spec.optimizer();
  if (!std::isfinite(opt.tol_x())) return Bad("spec.optimizer.tol_x", "must be a finite number");
  if (!std::isfinite(opt.tol_fun()))
    return Bad("spec.optimizer.tol_fun", "must be a finite number");
  if (opt.algorithm() == v1::ALGORITHM_GRID) {
    if (opt.grid_points() < 2) return Bad("spec.optimizer.grid_points", "must be >= 2 for GRID");
    double n =
        std::pow(static_cast<double>(opt.grid_points()), static_cast<double>(space->free_count()));
    if (n > 1e6) return Bad("spec.optimizer.grid_points", "the grid has more than 1e6 points");
  }
  if ((opt.algorithm() == v1::ALGORITHM_LHS || opt.algorithm() == v1::ALGORITHM_MULTI_START) &&
      (opt.samples() < 1 || opt.samples() > 100000)) {
    return Bad("spec.optimizer.samples", "must be 1..100000 for LHS and MULTI_START");
  }
  if (opt.concurrency() > kMaxConcurrency) {
    return Bad("spec.optimizer.concurrency",
               absl::StrCat("must be <= ", kMaxConcurrency, " (trials at once)"));
  }
  if (!std::isfinite(spec.stop().max_wall_time_s()) || spec.stop().max_wall_time_s() < 0) {
    return Bad("spec.stop.max_wall_time_s", "must be a finite number >= 0");
  }
  if (spec.max_attempts() > 100) return Bad("spec.max_attempts", "must be <= 100");
  return absl::OkStatus();
}

absl::StatusOr<v1::SimulationSpec> BuildScenario(const v1::CampaignExperiment& experiment,
                                                 const ParameterSpace& space,
                                                 const std::vector<double>& values, int replicate,
                                                 const std::string& bed_sha256) {
  v1::SimulationSpec spec = experiment.scenario();
  if (absl::Status s = space.Apply(values, &spec); !s.ok()) return s;
  if (experiment.has_beds()) {
    spec.set_bed_sha256(bed_sha256);
    return spec;
  }
  const v1::Replicates& r = experiment.replicates();
  if (!r.seed_path().empty() && replicate < r.seeds_size()) {
    if (absl::Status s = SetIntegerField(&spec, r.seed_path(), r.seeds(replicate)); !s.ok())
      return s;
  }
  return spec;
}

}  // namespace bpmcal::server::campaign
