#include "solver/structure/bed_placement.h"

#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "solver/structure/agglomerate.h"
#include "solver/structure/random.h"

namespace bpmcal {
namespace {

constexpr int kMaxTries = 20000;

// One bead packed at the origin (ExpandAgglomerate: particles in Z-order, bonds by gap).
absl::StatusOr<v1::Scene> PackBead(const v1::BedSpec& spec, std::uint64_t seed,
                                   v1::StructureStats* stats) {
  v1::Scene s;
  *s.add_materials() = spec.base().materials(0);
  *s.mutable_agglomerate() = spec.bead();
  s.mutable_agglomerate()->clear_center_m();
  s.mutable_agglomerate()->set_seed(seed);
  v1::StructureStats own;
  absl::StatusOr<v1::Scene> bead = ExpandAgglomerate(s, &own);
  if (!bead.ok()) return bead.status();
  // An unconverged packing leaves overlaps that explode once the bead is simulated.
  if (!own.packing_converged()) {
    return absl::FailedPreconditionError(
        absl::StrCat("bed.bead: the packing of seed ", seed, " did not converge (largest overlap ",
                     own.max_overlap_m(), " m after ", own.packing_iterations(),
                     " sweeps); lower solid_fraction or particle_count"));
  }
  if (stats != nullptr) *stats = own;
  return bead;
}

}  // namespace

std::uint64_t BedStreamSeed(std::uint64_t seed, std::uint64_t stream) {
  // SplitMix64's k-th output: the state advances by a constant, so output k is direct.
  std::uint64_t state = seed + stream * 0x9E3779B97F4A7C15ULL;
  return SplitMix64(state);
}

absl::StatusOr<std::vector<Vec3>> PlaceBeadCentres(const BedParams& p) {
  const double d = p.bead.diameter_m;
  const double rc = p.die_radius_m - d / 2.0;
  const double z_lo = d / 2.0, z_hi = p.generation_height_m - d / 2.0;
  Xoshiro256 rng(BedStreamSeed(p.seed, 0));
  std::vector<Vec3> centres;
  centres.reserve(p.beads);
  for (std::uint32_t k = 0; k < p.beads; ++k) {
    bool placed = false;
    for (int t = 0; t < kMaxTries && !placed; ++t) {
      const double rad = rc * std::sqrt(rng.Uniform());
      const double phi = 2.0 * M_PI * rng.Uniform();
      const Vec3 c{rad * std::cos(phi), rad * std::sin(phi), rng.Uniform(z_lo, z_hi)};
      placed = true;
      for (const Vec3& o : centres) {
        if (Norm2(c - o) < d * d) {
          placed = false;
          break;
        }
      }
      if (placed) centres.push_back(c);
    }
    if (!placed) {
      return absl::FailedPreconditionError(absl::StrCat(
          "bed: could not place bead ", k, " of ", p.beads, " without overlap after ", kMaxTries,
          " tries; raise bed.generation_height_m (", p.generation_height_m, " m)"));
    }
  }
  return centres;
}

Vec3 RotateUniform(const double u[3], Vec3 v) {
  // Shoemake (1992), "Uniform random rotations": q = (w, x, y, z).
  const double a = std::sqrt(1.0 - u[0]), b = std::sqrt(u[0]);
  const double t1 = 2.0 * M_PI * u[1], t2 = 2.0 * M_PI * u[2];
  const double w = b * std::cos(t2), x = a * std::sin(t1), y = a * std::cos(t1),
               z = b * std::sin(t2);
  // v' = v + 2 w (q × v) + 2 q × (q × v), q the vector part.
  const Vec3 q{x, y, z};
  const Vec3 t = 2.0 * Cross(q, v);
  return v + w * t + Cross(q, t);
}

absl::StatusOr<v1::Scene> PlaceBed(const v1::BedSpec& spec, const BedParams& p,
                                   v1::StructureStats* bead_stats) {
  absl::StatusOr<std::vector<Vec3>> centres = PlaceBeadCentres(p);
  if (!centres.ok()) return centres.status();
  v1::Scene out = spec.base();
  out.mutable_gravity_m_s2()->set_z(-p.gravity_m_s2);
  v1::Scene tmpl;
  if (p.rotated_template) {
    absl::StatusOr<v1::Scene> packed = PackBead(spec, p.bead.seed, bead_stats);
    if (!packed.ok()) return packed.status();
    tmpl = *std::move(packed);
  }
  Xoshiro256 rot(BedStreamSeed(p.seed, 1));
  for (std::uint32_t k = 0; k < p.beads; ++k) {
    const v1::Scene* bead = &tmpl;
    v1::Scene own;
    if (!p.rotated_template) {
      absl::StatusOr<v1::Scene> packed =
          PackBead(spec, BedStreamSeed(p.seed, 2 + k), k == 0 ? bead_stats : nullptr);
      if (!packed.ok()) return packed.status();
      own = *std::move(packed);
      bead = &own;
    }
    const double u[3] = {rot.Uniform(), rot.Uniform(), rot.Uniform()};
    const Vec3 c = (*centres)[k];
    const std::uint32_t first = out.particles_size();
    for (const v1::Particle& src : bead->particles()) {
      const Vec3 x =
          c + RotateUniform(u, {src.position_m().x(), src.position_m().y(), src.position_m().z()});
      v1::Particle* q = out.add_particles();
      q->mutable_position_m()->set_x(x.x);
      q->mutable_position_m()->set_y(x.y);
      q->mutable_position_m()->set_z(x.z);
      q->set_radius_m(src.radius_m());
      q->set_material(0);
      q->set_agglomerate(k);
    }
    for (const v1::Bond& src : bead->bonds()) {
      v1::Bond* b = out.add_bonds();
      *b = src;
      b->set_i(src.i() + first);
      b->set_j(src.j() + first);
    }
  }
  v1::Wall* die = out.add_walls();
  die->set_name("die");
  die->set_material(spec.die_material());
  die->mutable_cylinder()->set_radius_m(p.die_radius_m);
  v1::Wall* floor = out.add_walls();
  floor->set_name("bottom");
  floor->set_material(spec.floor_material());
  floor->mutable_plane()->mutable_normal()->set_z(1.0);
  return out;
}

}  // namespace bpmcal
