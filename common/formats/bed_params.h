// The numbers of a BedSpec (bed.proto) with its defaults applied once, shared by the validator
// (ValidateBedSpec, validate.h) and the bed preparation (solver/structure/bed_placement.h,
// solver/scenario/bed.h), so that both use the same values.
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "bpmcal/v1/bed.pb.h"
#include "common/formats/agglomerate_params.h"

namespace bpmcal {

inline constexpr double kDefaultGravityMS2 = 9.81;
// Default generation height: the cylinder that holds the bead envelopes at this solid fraction
// (loose enough for random sequential placement to succeed quickly, dense enough to keep the
// fall short). Where placement still fails (narrow dies), PrepareBed raises it by 25 % steps.
inline constexpr double kGenerationSolidFraction = 0.25;
// Default settling threshold: this fraction of m g r of a mean particle (a particle moving at
// sqrt(2e-4 g r): ~0.8 mm/s for the paper's 152.5 µm particle).
inline constexpr double kSettleEnergyFraction = 1e-4;
inline constexpr double kDefaultSettleMaxTimeS = 1.0;
inline constexpr double kDefaultSettleCheckIntervalS = 1e-4;
inline constexpr std::uint32_t kMaxBeads = 100000;

struct BedParams {
  std::uint32_t beads = 0;
  AgglomerateParams bead;         // resolved bead recipe (center ignored)
  bool rotated_template = false;  // BEAD_COPIES_ROTATED_TEMPLATE
  double die_radius_m = 0.0;
  double generation_height_m = 0.0;
  double particle_mass_kg = 0.0;  // of one primary particle (material 0)
  double threshold_j = 0.0;       // settling: kinetic energy per particle
  double max_time_s = 0.0, min_time_s = 0.0, check_interval_s = 0.0;
  double bond_viscous_ratio = 0.0;
  double gravity_m_s2 = 0.0;
  std::uint64_t seed = 0;
};

// Resolves and checks `spec`. INVALID_ARGUMENT "bed.<field>: <reason>", e.g.
// "bed.die_diameter_m: must exceed the bead diameter 0.00328 m". Checks the counts, the die
// against the bead, a generation height that can hold the beads (envelope volume at most 0.55
// of the generation cylinder: random sequential addition jams near 0.38 in bulk, so this only
// refuses impossible requests; placement reports its own failure), the settling rule, base's
// materials (density of material 0 > 0, die/floor material indices) and that base holds no
// particles, bonds, walls or agglomerate (the laws themselves: ValidateBedSpec). O(1);
// thread-safe.
absl::StatusOr<BedParams> ResolveBed(const v1::BedSpec& spec);

}  // namespace bpmcal
