// Validation of a campaign spec at the edge (architecture.md principle 7) and the one place a
// job's SimulationSpec is built from an experiment's template. Errors are INVALID_ARGUMENT
// whose message starts with the field path ("spec.parameters[0].upper: ...").
// Thread safety: pure functions.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/campaign.pb.h"
#include "server/campaign/parameter_space.h"

namespace bpmcal::server::campaign {

// Everything the campaign engine relies on: parameters (ParameterSpace::Create), experiments
// (unique valid ids, a curve with x strictly increasing and as many finite means (and stds,
// if any) as x values, weight >= 0, scenario present, seeds with a valid integer seed_path),
// objective, optimizer and stop criteria. The physics of each scenario is checked by the
// caller (server/service: the solver's ValidateSpec on BuildScenario's output).
absl::Status ValidateCampaignSpec(const v1::CampaignSpec& spec);

// The number of replicates of an experiment (seeds, or 1 without seed_path; for a bed
// experiment its configurations, bed_configs.h).
int ReplicateCount(const v1::CampaignExperiment& experiment);

// The SimulationSpec of replicate `replicate` of `experiment` at parameter values `values`
// (ParameterSpace::Values order). A bed experiment's replicate compacts the prepared bed
// `bed_sha256` (the spec names it; the worker merges it), which the caller passes; "" leaves it
// unset (validation before the beds exist). Errors only for a spec that ValidateCampaignSpec
// refused.
absl::StatusOr<v1::SimulationSpec> BuildScenario(const v1::CampaignExperiment& experiment,
                                                 const ParameterSpace& space,
                                                 const std::vector<double>& values, int replicate,
                                                 const std::string& bed_sha256 = "");

// The evaluation budget: stop.max_evaluations, or 200 x free parameters when 0 (fminsearch's
// default MaxFunEvals).
uint32_t MaxTrials(const v1::CampaignSpec& spec, size_t free_count);

}  // namespace bpmcal::server::campaign
