#include "server/campaign/bed_configs.h"

#include <limits>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "common/formats/bed_params.h"
#include "common/formats/validate.h"

namespace bpmcal::server::campaign {
namespace {

absl::Status Bad(const std::string& field, const std::string& why) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", why));
}

}  // namespace

std::vector<uint64_t> BedSeeds(const v1::BedConfigurations& beds) {
  if (beds.seeds_size() > 0) return {beds.seeds().begin(), beds.seeds().end()};
  std::vector<uint64_t> out;
  if (beds.count() > kMaxBedConfigurations) return out;
  for (uint32_t k = 0; k < beds.count(); ++k) out.push_back(beds.spec().seed() + k);
  return out;
}

v1::BedSpec BedRecipe(const v1::BedConfigurations& beds, int k) {
  v1::BedSpec recipe = beds.spec();
  recipe.set_seed(BedSeeds(beds).at(static_cast<size_t>(k)));
  return recipe;
}

absl::Status BedExperimentCheck(const v1::CampaignExperiment& ce, const std::string& at) {
  const v1::BedConfigurations& b = ce.beds();
  if (ce.experiment().kind() != v1::EXPERIMENT_KIND_BED) {
    return Bad(at + "experiment.kind",
               "a bed experiment compares stress-strain curves: EXPERIMENT_KIND_BED required");
  }
  if (!ce.replicates().seed_path().empty() || ce.replicates().seeds_size() > 0) {
    return Bad(at + "replicates",
               "must be empty for a bed experiment (its replicates are beds.count or beds.seeds)");
  }
  if (b.count() == 0 && b.seeds_size() == 0) {
    return Bad(at + "beds.count", "at least 1 configuration required (count or seeds)");
  }
  if (b.count() > kMaxBedConfigurations || b.seeds_size() > int{kMaxBedConfigurations}) {
    return Bad(at + (b.count() > kMaxBedConfigurations ? "beds.count" : "beds.seeds"),
               absl::StrCat("at most ", kMaxBedConfigurations, " configurations"));
  }
  if (b.count() != 0 && b.seeds_size() != 0 && b.count() != static_cast<uint32_t>(b.seeds_size())) {
    return Bad(at + "beds.count",
               absl::StrCat(b.count(), " configurations but ", b.seeds_size(), " seeds"));
  }
  if (b.seeds_size() == 0 &&
      b.spec().seed() > std::numeric_limits<uint64_t>::max() - (b.count() - 1)) {
    return Bad(at + "beds.spec.seed", "seed + count - 1 overflows 64 bits");
  }
  std::set<uint64_t> seen;
  for (int k = 0; k < b.seeds_size(); ++k) {
    if (!seen.insert(b.seeds(k)).second) {
      return Bad(absl::StrCat(at, "beds.seeds[", k, "]"),
                 absl::StrCat("seed ", b.seeds(k), " is used twice (the same bed)"));
    }
  }
  if (!b.has_spec()) return Bad(at + "beds.spec", "required (the bed recipe)");
  if (absl::Status s = ValidateBedSpec(b.spec()); !s.ok()) {
    std::string msg(s.message());
    if (absl::StartsWith(msg, "bed.")) msg = msg.substr(4);
    return absl::Status(s.code(), absl::StrCat(at, "beds.spec.", msg));
  }
  const int materials = ce.scenario().scene().materials_size();
  for (const auto& [field, index] :
       {std::pair<const char*, uint32_t>{"die_material", b.spec().die_material()},
        {"floor_material", b.spec().floor_material()}}) {
    if (index >= static_cast<uint32_t>(materials)) {
      return Bad(at + "scenario.scene.materials",
                 absl::StrCat("the bed's ", field, " ", index, " is not in the compaction scene (",
                              materials, " materials)"));
    }
  }
  return absl::OkStatus();
}

void FillBedScenes(v1::CampaignSpec* spec) {
  for (v1::CampaignExperiment& ce : *spec->mutable_experiments()) {
    if (!ce.has_beds()) continue;
    if (ce.scenario().has_scene() && ce.scenario().scene().ByteSizeLong() > 0) continue;
    v1::Scene* scene = ce.mutable_scenario()->mutable_scene();
    *scene = ce.beds().spec().base();
    // The bed settled under the recipe's gravity; its compaction keeps it.
    const double g = ce.beds().spec().gravity_m_s2();
    scene->mutable_gravity_m_s2()->set_z(-(g > 0 ? g : kDefaultGravityMS2));
  }
}

}  // namespace bpmcal::server::campaign
