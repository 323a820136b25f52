#include "common/formats/system_resolve.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/formats/scene_laws.h"

namespace bpmcal {
namespace {

Vec3 ToVec(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

MaterialProps ToMaterial(const v1::Material& m) {
  return {m.youngs_modulus_pa(), m.poisson_ratio(), m.density_kg_m3()};
}

}  // namespace

absl::StatusOr<SystemSpec> ResolveScene(const v1::Scene& scene) {
  SystemSpec s;
  s.gravity = ToVec(scene.gravity_m_s2());
  s.rules = ResolveLawRules(scene);
  const std::size_t nm = scene.materials_size();
  for (const v1::Material& m : scene.materials()) s.materials.push_back(ToMaterial(m));

  const std::size_t n = scene.particles_size();
  ParticleArrays& pa = s.particles;
  pa.Resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const v1::Particle& p = scene.particles(i);
    if (p.material() >= nm) {
      return absl::InvalidArgumentError(
          absl::StrCat("scene.particles[", i, "].material: no such material"));
    }
    const double r = p.radius_m();
    const double rho = scene.materials(p.material()).density_kg_m3();
    const double mass = rho * (4.0 / 3.0) * M_PI * r * r * r;
    pa.position[i] = ToVec(p.position_m());
    pa.velocity[i] = ToVec(p.velocity_m_s());
    pa.spin[i] = ToVec(p.angular_velocity_rad_s());
    pa.radius[i] = r;
    pa.mass[i] = mass;
    pa.inv_mass[i] = 1.0 / mass;
    pa.inv_inertia[i] = 1.0 / (0.4 * mass * r * r);  // solid sphere: I = (2/5) m r²
    pa.material[i] = p.material();
    pa.agglomerate[i] = p.agglomerate();
    // Building blocks of physics.md §2.6 (ValidateSpec has refused contradictory settings).
    std::uint8_t motion = kMotionFree;
    if (p.fixed()) {
      motion |= kMotionFixed;
      pa.velocity[i] = pa.spin[i] = Vec3{};
    }
    if (p.has_prescribed_velocity_m_s()) {
      motion |= kMotionPrescribedVelocity;
      pa.prescribed_velocity[i] = pa.velocity[i] = ToVec(p.prescribed_velocity_m_s());
    }
    if (p.has_prescribed_angular_velocity_rad_s()) {
      motion |= kMotionPrescribedSpin;
      pa.prescribed_spin[i] = pa.spin[i] = ToVec(p.prescribed_angular_velocity_rad_s());
    }
    if (p.has_external_force_n() || p.has_external_moment_n_m()) {
      motion |= kMotionExternalLoad;
      pa.external_force[i] = ToVec(p.external_force_n());
      pa.external_moment[i] = ToVec(p.external_moment_n_m());
    }
    pa.motion[i] = motion;
  }

  // Contact constants per material pair.
  s.pp_params.resize(nm * nm);
  for (std::size_t a = 0; a < nm; ++a) {
    for (std::size_t b = 0; b < nm; ++b) {
      s.pp_params[a * nm + b] = MakePairContactParams(scene.materials(a), scene.materials(b),
                                                      scene.particle_contact(), s.rules);
    }
  }

  // Walls.
  for (int w = 0; w < scene.walls_size(); ++w) {
    const v1::Wall& in = scene.walls(w);
    SpecWall wall;
    wall.name = in.name();
    wall.material = in.material();
    if (wall.material >= nm) {
      return absl::InvalidArgumentError(
          absl::StrCat("scene.walls[", w, "].material: no such material"));
    }
    if (in.has_cylinder()) {
      wall.kind = SpecWall::kCylinder;
      wall.point = ToVec(in.cylinder().axis_point_m());
      wall.radius = in.cylinder().radius_m();
    } else {
      wall.kind = SpecWall::kPlane;
      wall.point = ToVec(in.plane().point_m());
      const Vec3 nrm = ToVec(in.plane().normal());
      const double len = Norm(nrm);
      if (!(len > 0.0)) {
        return absl::InvalidArgumentError(
            absl::StrCat("scene.walls[", w, "].plane.normal: must not be zero"));
      }
      wall.normal = nrm / len;
      wall.velocity = ToVec(in.velocity_m_s());
    }
    s.walls.push_back(wall);
  }
  s.pw_params.resize(s.walls.size() * nm);
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    const v1::Material& mw = scene.materials(s.walls[w].material);
    for (std::size_t a = 0; a < nm; ++a) {
      s.pw_params[w * nm + a] =
          MakePairContactParams(scene.materials(a), mw, scene.wall_contact(), s.rules);
    }
  }

  // Bonds.
  s.bond_params = MakeBondParams(scene.bond_law());
  const std::size_t nb = scene.bonds_size();
  BondArraysSpec& ba = s.bonds;
  ba.i.resize(nb);
  ba.j.resize(nb);
  ba.shape.resize(nb);
  ba.axis0.resize(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    const v1::Bond& in = scene.bonds(b);
    const std::uint32_t i = in.i(), j = in.j();
    if (i >= n || j >= n || i == j) {
      return absl::InvalidArgumentError(absl::StrCat("scene.bonds[", b, "]: bad particle index"));
    }
    const Vec3 d = pa.position[i] - pa.position[j];
    const double dist = Norm(d);
    const double rb = in.radius_m() > 0.0 ? in.radius_m() : scene.default_bond_radius_m();
    const double l0 = in.initial_length_m() > 0.0 ? in.initial_length_m() : dist;
    const double m_eff = pa.mass[i] * pa.mass[j] / (pa.mass[i] + pa.mass[j]);
    ba.i[b] = i;
    ba.j[b] = j;
    ba.shape[b] = MakeBondShape(s.bond_params, rb, l0, m_eff);
    ba.axis0[b] = {d.x / dist, d.y / dist, d.z / dist};
  }
  return s;
}

}  // namespace bpmcal
