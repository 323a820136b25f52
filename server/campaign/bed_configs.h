// Bed experiments of a campaign (campaign.proto BedConfigurations, docs/campaigns.md "Bed
// experiments"): the seeds of the N configurations, each configuration's recipe, the checks of
// the block, and the default compaction scene. Pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "bpmcal/v1/campaign.pb.h"

namespace bpmcal::server::campaign {

// Most configurations of one bed experiment (the paper used 10 per bed size).
inline constexpr uint32_t kMaxBedConfigurations = 1000;

// The seeds of the configurations: `seeds` when given, else spec.seed + k for k = 0..count-1.
// Empty for a block that BedExperimentCheck refuses for its counts.
std::vector<uint64_t> BedSeeds(const v1::BedConfigurations& beds);

// The recipe of configuration `k` (beds.spec with seed BedSeeds(beds)[k]); k in range.
v1::BedSpec BedRecipe(const v1::BedConfigurations& beds, int k);

// Checks experiment `ce` (which has `beds`) at field prefix `at` ("spec.experiments[0]."):
// kind EXPERIMENT_KIND_BED, no `replicates`, 1..kMaxBedConfigurations configurations (count,
// seeds or both agreeing; distinct seeds; spec.seed + count - 1 without overflow), the recipe
// (ValidateBedSpec, its messages "bed.<field>" as "<at>beds.spec.<field>"), and the bed's die
// and floor materials present in the compaction scene. INVALID_ARGUMENT "<field>: <reason>".
absl::Status BedExperimentCheck(const v1::CampaignExperiment& ce, const std::string& at);

// A bed experiment whose scenario.scene is empty gets the recipe's base scene (materials and
// laws) and gravity (0, 0, -g) with the recipe's g as its compaction scene, so that parameters
// resolve in it. Others are left as they are.
void FillBedScenes(v1::CampaignSpec* spec);

}  // namespace bpmcal::server::campaign
