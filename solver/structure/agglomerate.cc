#include "solver/structure/agglomerate.h"

#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "solver/model/agglomerate_defaults.h"
#include "solver/structure/bonds.h"
#include "solver/structure/packing.h"
#include "solver/structure/spatial_order.h"
#include "solver/structure/stats.h"

namespace bpmcal {
namespace {

// Defaults of scene.proto's AgglomerateSpec comments (the paper's bead, physics.md §1).
constexpr double kDefaultDiameterM = kAgglomerateDefaultDiameterM;
constexpr double kDefaultParticleRadiusM = kAgglomerateDefaultParticleRadiusM;
constexpr double kDefaultSolidFraction = kAgglomerateDefaultSolidFraction;
constexpr double kDefaultToleranceM = 1e-7;
constexpr std::uint32_t kDefaultMaxIterations = 100000;
constexpr double kDefaultGapMinM = -1e-7;
constexpr double kDefaultGapMaxM = 5e-5;
constexpr double kDefaultBondRadiusM = 122.5e-6;
// Densest packing of equal spheres (Kepler, FCC): pi / sqrt(18). A random packing stays well
// below (random close packing ~0.64, less in a small container), so requests at or above this
// can never converge and are refused up front.
constexpr double kMaxSolidFraction = 0.7405;
// Generation is bounded (agglomerate_defaults.h): the validator refuses larger requests
// before anything is generated, this guards direct callers.
constexpr std::uint64_t kMaxParticles = kMaxAgglomerateParticles;

struct Resolved {
  PackingParams packing;
  double gap_min_m = 0.0;
  double gap_max_m = 0.0;
  double bond_radius_m = 0.0;
};

absl::Status Bad(const char* field, const std::string& reason) {
  return absl::InvalidArgumentError(absl::StrCat("scene.agglomerate.", field, ": ", reason));
}

bool Finite(const v1::Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

absl::StatusOr<Resolved> Resolve(const v1::AgglomerateSpec& spec) {
  Resolved out;
  // 0 means "default" for the plain fields; a negative or non-finite value is an error.
  const double diameter = spec.diameter_m() == 0.0 ? kDefaultDiameterM : spec.diameter_m();
  if (!(diameter > 0.0) || !std::isfinite(diameter)) return Bad("diameter_m", "must be > 0");
  const double r =
      spec.particle_radius_m() == 0.0 ? kDefaultParticleRadiusM : spec.particle_radius_m();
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
      const double phi = spec.size_case() == v1::AgglomerateSpec::kSolidFraction
                             ? spec.solid_fraction()
                             : kDefaultSolidFraction;
      if (!(phi > 0.0) || !(phi < kMaxSolidFraction))
        return Bad("solid_fraction", "must be > 0 and < 0.7405 (densest sphere packing)");
      count = AgglomerateCountFromFraction(phi, diameter, r);
      if (count < 1) return Bad("solid_fraction", "gives fewer than 1 particle");
      break;
    }
  }
  if (count > kMaxParticles)
    return Bad(spec.size_case() == v1::AgglomerateSpec::kParticleCount ? "particle_count"
                                                                       : "solid_fraction",
               absl::StrCat("gives ", count, " particles, more than the limit ", kMaxParticles));
  if (spec.overlap_tolerance_m() < 0.0 || std::isnan(spec.overlap_tolerance_m()))
    return Bad("overlap_tolerance_m", "must be > 0 (0 = default 1e-7)");
  const double gap_min = spec.has_bond_gap_min_m() ? spec.bond_gap_min_m() : kDefaultGapMinM;
  const double gap_max = spec.has_bond_gap_max_m() ? spec.bond_gap_max_m() : kDefaultGapMaxM;
  if (!std::isfinite(gap_min)) return Bad("bond_gap_min_m", "must be finite");
  if (!std::isfinite(gap_max) || !(gap_max >= gap_min))
    return Bad("bond_gap_max_m", "must be finite and >= bond_gap_min_m");
  if (!(gap_max > -2.0 * r))
    return Bad("bond_gap_max_m", "must be > -2 particle_radius_m (no pair could bond)");
  const double rb = spec.bond_radius_m() == 0.0 ? kDefaultBondRadiusM : spec.bond_radius_m();
  if (!(rb > 0.0) || !(rb <= r))
    return Bad("bond_radius_m", "must be > 0 and <= particle_radius_m");
  if (!Finite(spec.center_m())) return Bad("center_m", "must be finite");

  out.packing.center_m = {spec.center_m().x(), spec.center_m().y(), spec.center_m().z()};
  out.packing.envelope_radius_m = diameter / 2.0;
  out.packing.particle_radius_m = r;
  out.packing.count = static_cast<std::uint32_t>(count);
  out.packing.seed = spec.seed();
  out.packing.overlap_tolerance_m =
      spec.overlap_tolerance_m() == 0.0 ? kDefaultToleranceM : spec.overlap_tolerance_m();
  out.packing.max_iterations =
      spec.max_iterations() == 0 ? kDefaultMaxIterations : spec.max_iterations();
  out.gap_min_m = gap_min;
  out.gap_max_m = gap_max;
  out.bond_radius_m = rb;
  return out;
}

}  // namespace

absl::StatusOr<v1::Scene> ExpandAgglomerate(const v1::Scene& scene, v1::StructureStats* stats) {
  return ExpandAgglomerate(scene, stats, ExpandControl{});
}

absl::StatusOr<v1::Scene> ExpandAgglomerate(const v1::Scene& scene, v1::StructureStats* stats,
                                            const ExpandControl& control) {
  if (!scene.has_agglomerate()) {
    if (stats != nullptr) *stats = StatsOfParticles(scene);
    return scene;
  }
  if (scene.particles_size() > 0)
    return absl::InvalidArgumentError(
        "scene.agglomerate: allowed only when scene.particles is empty");
  if (scene.bonds_size() > 0)
    return absl::InvalidArgumentError(
        "scene.agglomerate: scene.bonds must be empty (bonds are generated by gap range)");
  absl::StatusOr<Resolved> resolved = Resolve(scene.agglomerate());
  if (!resolved.ok()) return resolved.status();

  PackingParams packing = resolved->packing;
  packing.cancelled = control.cancelled;
  if (control.on_sweep) {
    packing.on_sweep = [&control, max = packing.max_iterations](std::uint32_t sweeps,
                                                                 double overlap) {
      control.on_sweep(sweeps, max, overlap);
    };
  }
  PackingResult packed = PackSpheresInSphere(packing);
  if (packed.cancelled) {
    return absl::CancelledError(absl::StrCat("scene.agglomerate: generation cancelled after ",
                                             packed.iterations, " sweeps"));
  }
  const double r = resolved->packing.particle_radius_m;
  // Store the particles in Z-order (cells of one diameter): see spatial_order.h for why.
  {
    const std::vector<std::uint32_t> order = MortonOrder(packed.positions_m, 2.0 * r);
    std::vector<Vec3> sorted(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) sorted[k] = packed.positions_m[order[k]];
    packed.positions_m = std::move(sorted);
  }
  const std::vector<double> radii(packed.positions_m.size(), r);
  const std::vector<GeneratedBond> bonds =
      BondsByGap(packed.positions_m, radii, resolved->gap_min_m, resolved->gap_max_m);

  v1::Scene out = scene;
  out.clear_agglomerate();
  out.mutable_particles()->Reserve(static_cast<int>(packed.positions_m.size()));
  for (const Vec3& x : packed.positions_m) {
    v1::Particle* p = out.add_particles();
    p->mutable_position_m()->set_x(x.x);
    p->mutable_position_m()->set_y(x.y);
    p->mutable_position_m()->set_z(x.z);
    p->set_radius_m(r);
    p->set_material(0);
    p->set_agglomerate(0);
  }
  out.mutable_bonds()->Reserve(static_cast<int>(bonds.size()));
  for (const GeneratedBond& b : bonds) {
    v1::Bond* bond = out.add_bonds();
    bond->set_i(b.i);
    bond->set_j(b.j);
    bond->set_radius_m(resolved->bond_radius_m);
    bond->set_initial_length_m(b.length_m);
  }
  if (stats != nullptr) {
    *stats = StatsOfParticles(out, resolved->packing.envelope_radius_m);
    stats->set_packing_iterations(packed.iterations);
    stats->set_packing_converged(packed.converged);
  }
  return out;
}

}  // namespace bpmcal
