#include "solver/backend/cuda/scene_input.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/formats/scene_laws.h"

namespace bpmcal::cuda {
namespace {

Vec3 ToVec(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

absl::StatusOr<BatchMemberInput> MemberFromScene(const v1::Scene& scene,
                                                 const MemberRunOptions& options) {
  BatchMemberInput m;
  m.time_step_s = options.time_step_s;
  m.skin_m = options.skin_m;
  m.domain_min = options.domain_min;
  m.domain_max = options.domain_max;
  m.gravity = ToVec(scene.gravity_m_s2());
  m.rules = ResolveLawRules(scene);
  const std::size_t nm = scene.materials_size();
  m.n_materials = static_cast<std::uint32_t>(nm);
  const std::size_t n = scene.particles_size();
  for (std::size_t i = 0; i < n; ++i) {
    const v1::Particle& p = scene.particles(i);
    if (p.material() >= nm) {
      return absl::InvalidArgumentError(absl::StrCat("scene.particles[", i, "].material"));
    }
    const double r = p.radius_m();
    const double rho = scene.materials(p.material()).density_kg_m3();
    m.x.push_back(ToVec(p.position_m()));
    m.v.push_back(ToVec(p.velocity_m_s()));
    m.w.push_back(ToVec(p.angular_velocity_rad_s()));
    m.radius.push_back(r);
    m.mass.push_back(rho * (4.0 / 3.0) * M_PI * r * r * r);
    m.material.push_back(p.material());
  }
  m.pp.resize(nm * nm);
  for (std::size_t a = 0; a < nm; ++a) {
    for (std::size_t b = 0; b < nm; ++b) {
      m.pp[a * nm + b] = MakePairContactParams(scene.materials(a), scene.materials(b),
                                               scene.particle_contact(), m.rules);
    }
  }
  for (int w = 0; w < scene.walls_size(); ++w) {
    const v1::Wall& in = scene.walls(w);
    DevWall wall;
    wall.material = in.material();
    if (wall.material >= nm) {
      return absl::InvalidArgumentError(absl::StrCat("scene.walls[", w, "].material"));
    }
    if (in.has_cylinder()) {
      wall.kind = 1;
      wall.point = ToVec(in.cylinder().axis_point_m());
      wall.radius = in.cylinder().radius_m();
    } else {
      wall.point = ToVec(in.plane().point_m());
      const Vec3 nrm = ToVec(in.plane().normal());
      wall.normal = nrm / Norm(nrm);
      wall.velocity = ToVec(in.velocity_m_s());
    }
    m.walls.push_back(wall);
  }
  m.pw.resize(m.walls.size() * nm);
  for (std::size_t w = 0; w < m.walls.size(); ++w) {
    for (std::size_t a = 0; a < nm; ++a) {
      m.pw[w * nm + a] = MakePairContactParams(
          scene.materials(a), scene.materials(m.walls[w].material), scene.wall_contact(), m.rules);
    }
  }
  m.bond_params = MakeBondParams(scene.bond_law());
  for (int b = 0; b < scene.bonds_size(); ++b) {
    const v1::Bond& in = scene.bonds(b);
    const std::uint32_t i = in.i(), j = in.j();
    if (i >= n || j >= n || i == j) {
      return absl::InvalidArgumentError(absl::StrCat("scene.bonds[", b, "]: bad particle index"));
    }
    const double dist = Norm(m.x[i] - m.x[j]);
    const double rb = in.radius_m() > 0.0 ? in.radius_m() : scene.default_bond_radius_m();
    const double l0 = in.initial_length_m() > 0.0 ? in.initial_length_m() : dist;
    const double m_eff = m.mass[i] * m.mass[j] / (m.mass[i] + m.mass[j]);
    m.bond_i.push_back(i);
    m.bond_j.push_back(j);
    m.bond_shape.push_back(MakeBondShape(m.bond_params, rb, l0, m_eff));
  }
  return m;
}

}  // namespace bpmcal::cuda
