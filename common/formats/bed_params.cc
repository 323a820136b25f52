#include "common/formats/bed_params.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"

namespace bpmcal {
namespace {

absl::Status Bad(const std::string& field, const std::string& rule) {
  return absl::InvalidArgumentError(absl::StrCat("bed.", field, ": ", rule));
}

bool NonNegative(double v) { return v >= 0.0 && std::isfinite(v); }

}  // namespace

absl::StatusOr<BedParams> ResolveBed(const v1::BedSpec& spec) {
  BedParams p;
  if (spec.bead_count() < 1 || spec.bead_count() > kMaxBeads)
    return Bad("bead_count", absl::StrCat("must be in [1, ", kMaxBeads, "]"));
  p.beads = spec.bead_count();
  absl::StatusOr<AgglomerateParams> bead = ResolveAgglomerate(spec.bead());
  if (!bead.ok()) {
    return absl::InvalidArgumentError(
        absl::StrReplaceAll(bead.status().message(), {{"scene.agglomerate", "bed.bead"}}));
  }
  p.bead = *bead;
  if (!v1::BeadCopies_IsValid(spec.copies())) return Bad("copies", "unknown value");
  p.rotated_template = spec.copies() == v1::BEAD_COPIES_ROTATED_TEMPLATE;
  const double d_a = p.bead.diameter_m;
  if (!(spec.die_diameter_m() > d_a) || !std::isfinite(spec.die_diameter_m()))
    return Bad("die_diameter_m", absl::StrCat("must exceed the bead diameter ", d_a, " m"));
  p.die_radius_m = spec.die_diameter_m() / 2.0;
  const double bead_volume = p.beads * M_PI / 6.0 * d_a * d_a * d_a;
  const double area = M_PI * p.die_radius_m * p.die_radius_m;
  if (!NonNegative(spec.generation_height_m())) return Bad("generation_height_m", "must be >= 0");
  p.generation_height_m = spec.generation_height_m() > 0.0
                              ? spec.generation_height_m()
                              : std::max(d_a, bead_volume / (kGenerationSolidFraction * area));
  // The centres' cylinder (radius R - D_a/2, height h - D_a) must hold the envelopes.
  if (p.generation_height_m < d_a || bead_volume > 0.55 * area * p.generation_height_m)
    return Bad("generation_height_m",
               absl::StrCat("too low to place ", p.beads, " beads without overlap (",
                            p.generation_height_m, " m; the envelopes need more than ",
                            bead_volume / (0.55 * area), " m)"));

  const v1::Scene& base = spec.base();
  if (base.particles_size() > 0 || base.bonds_size() > 0 || base.walls_size() > 0 ||
      base.has_agglomerate())
    return Bad("base", "holds only materials and laws (no particles, bonds, walls, agglomerate)");
  if (base.materials_size() == 0) return Bad("base.materials", "at least one material is needed");
  const std::uint32_t nm = base.materials_size();
  if (spec.die_material() >= nm) return Bad("die_material", "no such material");
  if (spec.floor_material() >= nm) return Bad("floor_material", "no such material");
  const double rho = base.materials(0).density_kg_m3();
  if (!(rho > 0.0) || !std::isfinite(rho))
    return Bad("base.materials[0].density_kg_m3", "must be > 0 (used by the beads)");
  const double r = p.bead.particle_radius_m;
  p.particle_mass_kg = rho * 4.0 / 3.0 * M_PI * r * r * r;

  if (!NonNegative(spec.gravity_m_s2())) return Bad("gravity_m_s2", "must be >= 0");
  p.gravity_m_s2 = spec.gravity_m_s2() > 0.0 ? spec.gravity_m_s2() : kDefaultGravityMS2;
  const v1::SettlingRule& s = spec.settling();
  if (!NonNegative(s.kinetic_energy_per_particle_j()))
    return Bad("settling.kinetic_energy_per_particle_j", "must be >= 0");
  if (!NonNegative(s.max_time_s())) return Bad("settling.max_time_s", "must be >= 0");
  if (!NonNegative(s.min_time_s())) return Bad("settling.min_time_s", "must be >= 0");
  if (!NonNegative(s.check_interval_s())) return Bad("settling.check_interval_s", "must be >= 0");
  if (!NonNegative(s.bond_viscous_ratio()))
    return Bad("settling.bond_viscous_ratio", "must be >= 0");
  p.threshold_j = s.kinetic_energy_per_particle_j() > 0.0
                      ? s.kinetic_energy_per_particle_j()
                      : kSettleEnergyFraction * p.particle_mass_kg * p.gravity_m_s2 * r;
  p.max_time_s = s.max_time_s() > 0.0 ? s.max_time_s() : kDefaultSettleMaxTimeS;
  p.min_time_s = s.min_time_s() > 0.0 ? s.min_time_s()
                                      : std::sqrt(2.0 * p.generation_height_m / p.gravity_m_s2);
  if (!(p.min_time_s < p.max_time_s))
    return Bad("settling.max_time_s",
               absl::StrCat("must exceed min_time_s (", p.min_time_s, " s as resolved)"));
  p.check_interval_s =
      s.check_interval_s() > 0.0 ? s.check_interval_s() : kDefaultSettleCheckIntervalS;
  p.bond_viscous_ratio = s.bond_viscous_ratio();
  if (!NonNegative(spec.time_step_s())) return Bad("time_step_s", "must be >= 0");
  p.seed = spec.seed();
  return p;
}

}  // namespace bpmcal
