#include "common/formats/agglomerate_params.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"

namespace bpmcal {
namespace {

absl::Status Bad(const char* field, const std::string& reason) {
  return absl::InvalidArgumentError(absl::StrCat("scene.agglomerate.", field, ": ", reason));
}

bool Finite(const v1::Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

double Diameter(const v1::AgglomerateSpec& spec) {
  return spec.diameter_m() == 0.0 ? kDefaultAgglomerateDiameterM : spec.diameter_m();
}

double ParticleRadius(const v1::AgglomerateSpec& spec) {
  return spec.particle_radius_m() == 0.0 ? kDefaultAgglomerateParticleRadiusM
                                         : spec.particle_radius_m();
}

double SolidFraction(const v1::AgglomerateSpec& spec) {
  return spec.size_case() == v1::AgglomerateSpec::kSolidFraction ? spec.solid_fraction()
                                                                 : kDefaultAgglomerateSolidFraction;
}

}  // namespace

double ImpliedAgglomerateCount(const v1::AgglomerateSpec& spec) {
  if (spec.size_case() == v1::AgglomerateSpec::kParticleCount) return spec.particle_count();
  const double diameter = Diameter(spec), r = ParticleRadius(spec);
  if (!(diameter > 0.0) || !(r > 0.0)) return 0.0;
  // physics.md §1: N = round(phi (D_a / 2r)^3)
  return std::round(SolidFraction(spec) * std::pow(diameter / (2.0 * r), 3));
}

absl::StatusOr<AgglomerateParams> ResolveAgglomerate(const v1::AgglomerateSpec& spec) {
  AgglomerateParams out;
  // 0 means "default" for the plain fields; a negative or non-finite value is an error.
  const double diameter = Diameter(spec);
  if (!(diameter > 0.0) || !std::isfinite(diameter)) return Bad("diameter_m", "must be > 0");
  const double r = ParticleRadius(spec);
  if (!(r > 0.0) || !(r < diameter / 2.0))
    return Bad("particle_radius_m", "must be > 0 and < diameter_m/2");
  const double ratio3 = std::pow(diameter / (2.0 * r), 3);  // envelope volume / particle volume
  double count = 0.0;
  switch (spec.size_case()) {
    case v1::AgglomerateSpec::kParticleCount:
      count = spec.particle_count();
      if (count < 1) return Bad("particle_count", "must be >= 1");
      if (count / ratio3 >= kMaxSolidFraction)
        return Bad("particle_count",
                   absl::StrCat(spec.particle_count(), " spheres give a solid fraction of ",
                                count / ratio3, ", which no packing reaches (max 0.7405)"));
      break;
    case v1::AgglomerateSpec::kSolidFraction:
    case v1::AgglomerateSpec::SIZE_NOT_SET: {
      const double phi = SolidFraction(spec);
      if (!(phi > 0.0) || !(phi < kMaxSolidFraction))
        return Bad("solid_fraction", "must be > 0 and < 0.7405 (densest sphere packing)");
      count = ImpliedAgglomerateCount(spec);
      if (count < 1) return Bad("solid_fraction", "gives fewer than 1 particle");
      break;
    }
  }
  if (count > kMaxAgglomerateParticles)
    return Bad(spec.size_case() == v1::AgglomerateSpec::kParticleCount ? "particle_count"
                                                                       : "solid_fraction",
               absl::StrCat("gives ", count, " particles, more than the limit ",
                            kMaxAgglomerateParticles));
  if (spec.overlap_tolerance_m() < 0.0 || std::isnan(spec.overlap_tolerance_m()))
    return Bad("overlap_tolerance_m", "must be > 0 (0 = default 1e-7)");
  const double gap_min = spec.has_bond_gap_min_m() ? spec.bond_gap_min_m() : kDefaultBondGapMinM;
  const double gap_max = spec.has_bond_gap_max_m() ? spec.bond_gap_max_m() : kDefaultBondGapMaxM;
  if (!std::isfinite(gap_min)) return Bad("bond_gap_min_m", "must be finite");
  if (!std::isfinite(gap_max) || !(gap_max >= gap_min))
    return Bad("bond_gap_max_m", "must be finite and >= bond_gap_min_m");
  if (!(gap_max > -2.0 * r))
    return Bad("bond_gap_max_m", "must be > -2 particle_radius_m (no pair could bond)");
  const double rb =
      spec.bond_radius_m() == 0.0 ? kDefaultAgglomerateBondRadiusM : spec.bond_radius_m();
  if (!(rb > 0.0) || !(rb <= r))
    return Bad("bond_radius_m", "must be > 0 and <= particle_radius_m");
  if (!Finite(spec.center_m())) return Bad("center_m", "must be finite");

  out.diameter_m = diameter;
  out.particle_radius_m = r;
  out.count = static_cast<std::uint32_t>(count);
  out.seed = spec.seed();
  out.overlap_tolerance_m = spec.overlap_tolerance_m() == 0.0 ? kDefaultAgglomerateToleranceM
                                                              : spec.overlap_tolerance_m();
  out.max_iterations =
      spec.max_iterations() == 0 ? kDefaultAgglomerateMaxIterations : spec.max_iterations();
  out.gap_min_m = gap_min;
  out.gap_max_m = gap_max;
  out.bond_radius_m = rb;
  out.center_m[0] = spec.center_m().x();
  out.center_m[1] = spec.center_m().y();
  out.center_m[2] = spec.center_m().z();
  return out;
}

}  // namespace bpmcal
