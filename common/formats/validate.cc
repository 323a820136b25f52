// ValidateSpec: every check names the field path and the rule, e.g.
// "scene.particles[3].radius_m: must be > 0" (INVALID_ARGUMENT).
#include <cmath>
#include <string>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "common/formats/agglomerate_params.h"
#include "common/formats/bed_params.h"
#include "common/formats/limits.h"
#include "common/formats/validate.h"

namespace bpmcal {
namespace {

absl::Status Bad(const std::string& field, const std::string& rule) {
  return absl::InvalidArgumentError(absl::StrCat(field, ": ", rule));
}

bool Finite(const v1::Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

absl::Status CheckContactLaw(const v1::ContactLaw& law, const std::string& path) {
  if (!(law.restitution() > 0.0 && law.restitution() <= 1.0)) {
    return Bad(path + ".restitution", "must be in (0, 1]");
  }
  if (!(law.sliding_friction() >= 0.0) || !std::isfinite(law.sliding_friction())) {
    return Bad(path + ".sliding_friction", "must be >= 0");
  }
  if (!(law.rolling_friction() >= 0.0) || !std::isfinite(law.rolling_friction())) {
    return Bad(path + ".rolling_friction", "must be >= 0");
  }
  return absl::OkStatus();
}

absl::Status CheckBondLaw(const v1::BondLaw& b) {
  const std::string p = "scene.bond_law";
  if (!(b.youngs_modulus_pa() > 0.0) || !std::isfinite(b.youngs_modulus_pa())) {
    return Bad(p + ".youngs_modulus_pa", "must be > 0");
  }
  if (!(b.poisson_ratio() >= 0.0 && b.poisson_ratio() < 0.5)) {
    return Bad(p + ".poisson_ratio", "must be in [0, 0.5)");
  }
  if (!(b.viscous_ratio() >= 0.0)) return Bad(p + ".viscous_ratio", "must be >= 0");
  if (b.elastic_only()) return absl::OkStatus();
  if (!(b.yield_strain() > 0.0)) return Bad(p + ".yield_strain", "must be > 0");
  if (!(b.softening_ratio() <= 0.0)) return Bad(p + ".softening_ratio", "must be <= 0");
  if (!(b.interlocking_ratio() >= 0.0)) return Bad(p + ".interlocking_ratio", "must be >= 0");
  if (b.has_tension_yield_strain() && !(b.tension_yield_strain() > 0.0)) {
    return Bad(p + ".tension_yield_strain", "must be > 0");
  }
  if (b.has_tension_softening_ratio() && !(b.tension_softening_ratio() <= 0.0)) {
    return Bad(p + ".tension_softening_ratio", "must be <= 0");
  }
  if (b.has_tension_interlocking_ratio() && !(b.tension_interlocking_ratio() >= 0.0)) {
    return Bad(p + ".tension_interlocking_ratio", "must be >= 0");
  }
  if (b.has_break_strain() && !(b.break_strain() > 0.0)) {
    return Bad(p + ".break_strain", "must be > 0");
  }
  return absl::OkStatus();
}

absl::Status CheckScenario(const v1::Scenario& sc, int particles_or_minus1) {
  if (!(sc.time_step_s() > 0.0) || !std::isfinite(sc.time_step_s())) {
    return Bad("scenario.time_step_s", "must be > 0");
  }
  if (!(sc.verlet_skin_ratio() >= 0.0) || !std::isfinite(sc.verlet_skin_ratio())) {
    return Bad("scenario.verlet_skin_ratio", "must be >= 0 (0 = default 0.1)");
  }
  const v1::StopRules& st = sc.stop();
  if (!(st.max_force_n() >= 0.0)) return Bad("scenario.stop.max_force_n", "must be >= 0");
  if (!(st.max_displacement_m() >= 0.0)) {
    return Bad("scenario.stop.max_displacement_m", "must be >= 0");
  }
  if (!(st.max_strain() >= 0.0)) return Bad("scenario.stop.max_strain", "must be >= 0");
  if (!(st.max_time_s() >= 0.0)) return Bad("scenario.stop.max_time_s", "must be >= 0");
  const v1::Outputs& o = sc.outputs();
  if (!(o.bond_stats_interval_s() >= 0.0)) {
    return Bad("scenario.outputs.bond_stats_interval_s", "must be >= 0");
  }
  if (!(o.vtk_interval_s() >= 0.0)) return Bad("scenario.outputs.vtk_interval_s", "must be >= 0");
  const v1::BondHistogram& h = o.bond_histogram();
  if ((h.min_pa() != 0.0 || h.max_pa() != 0.0) && !(h.max_pa() > h.min_pa())) {
    return Bad("scenario.outputs.bond_histogram.max_pa", "must be > min_pa");
  }
  if (h.bins() > 100000) return Bad("scenario.outputs.bond_histogram.bins", "must be <= 100000");
  switch (sc.protocol_case()) {
    case v1::Scenario::kCompaction: {
      const v1::Compaction& c = sc.compaction();
      if (!(c.piston_velocity_m_s() > 0.0) || !std::isfinite(c.piston_velocity_m_s())) {
        return Bad("scenario.compaction.piston_velocity_m_s", "must be > 0");
      }
      if (!(c.initial_gap_m() >= 0.0))
        return Bad("scenario.compaction.initial_gap_m", "must be >= 0");
      if (!(c.trigger_force_n() >= 0.0)) {
        return Bad("scenario.compaction.trigger_force_n", "must be >= 0");
      }
      if (!(c.die_diameter_m() >= 0.0))
        return Bad("scenario.compaction.die_diameter_m", "must be >= 0");
      if (!(c.bed_height_m() >= 0.0))
        return Bad("scenario.compaction.bed_height_m", "must be >= 0");
      if (!(c.sample_displacement_m() >= 0.0)) {
        return Bad("scenario.compaction.sample_displacement_m", "must be >= 0");
      }
      if (st.max_force_n() == 0.0 && st.max_displacement_m() == 0.0 && st.max_strain() == 0.0 &&
          st.max_time_s() == 0.0) {
        return Bad("scenario.stop", "a compaction needs at least one stop rule");
      }
      break;
    }
    case v1::Scenario::kDynamic: {
      const v1::DynamicRun& d = sc.dynamic();
      if (!(d.end_time_s() > 0.0) || !std::isfinite(d.end_time_s())) {
        return Bad("scenario.dynamic.end_time_s", "must be > 0");
      }
      for (int k = 0; k < d.output_times_s_size(); ++k) {
        const double t = d.output_times_s(k);
        if (!(t >= 0.0) || !std::isfinite(t)) {
          return Bad(absl::StrCat("scenario.dynamic.output_times_s[", k, "]"), "must be >= 0");
        }
        if (k > 0 && !(t >= d.output_times_s(k - 1))) {
          return Bad(absl::StrCat("scenario.dynamic.output_times_s[", k, "]"), "must be ascending");
        }
      }
      const v1::Settle& settle = d.settle();
      if (!(settle.kinetic_energy_per_particle_j() >= 0.0) ||
          !std::isfinite(settle.kinetic_energy_per_particle_j())) {
        return Bad("scenario.dynamic.settle.kinetic_energy_per_particle_j", "must be >= 0");
      }
      if (!(settle.min_time_s() >= 0.0) || !std::isfinite(settle.min_time_s()))
        return Bad("scenario.dynamic.settle.min_time_s", "must be >= 0");
      if (!(settle.check_interval_s() >= 0.0) || !std::isfinite(settle.check_interval_s()))
        return Bad("scenario.dynamic.settle.check_interval_s", "must be >= 0");
      if (particles_or_minus1 >= 0) {
        for (int k = 0; k < d.particles_size(); ++k) {
          if (d.particles(k) >= static_cast<std::uint32_t>(particles_or_minus1)) {
            return Bad(absl::StrCat("scenario.dynamic.particles[", k, "]"),
                       absl::StrCat("no such particle (the scene has ", particles_or_minus1, ")"));
          }
        }
      }
      break;
    }
    default:
      return Bad("scenario", "set compaction or dynamic");
  }
  return absl::OkStatus();
}

// The building blocks of physics.md §2.6: finite values, and no two rules for one motion.
absl::Status CheckMotion(const v1::Particle& p, const std::string& path) {
  const auto is_zero = [](const v1::Vec3& v) {
    return v.x() == 0.0 && v.y() == 0.0 && v.z() == 0.0;
  };
  const auto same = [](const v1::Vec3& a, const v1::Vec3& b) {
    return a.x() == b.x() && a.y() == b.y() && a.z() == b.z();
  };
  for (const auto& [field, v] :
       {std::pair<const char*, const v1::Vec3*>{".prescribed_velocity_m_s",
                                                &p.prescribed_velocity_m_s()},
        {".prescribed_angular_velocity_rad_s", &p.prescribed_angular_velocity_rad_s()},
        {".external_force_n", &p.external_force_n()},
        {".external_moment_n_m", &p.external_moment_n_m()}}) {
    if (!Finite(*v)) return Bad(path + field, "must be finite");
  }
  if (p.fixed()) {
    if (p.has_prescribed_velocity_m_s() || p.has_prescribed_angular_velocity_rad_s()) {
      return Bad(path + ".fixed", "a fixed particle cannot have a prescribed velocity or spin");
    }
    if (!is_zero(p.velocity_m_s())) return Bad(path + ".velocity_m_s", "must be 0 when fixed");
    if (!is_zero(p.angular_velocity_rad_s())) {
      return Bad(path + ".angular_velocity_rad_s", "must be 0 when fixed");
    }
  }
  if (p.has_prescribed_velocity_m_s() && !is_zero(p.velocity_m_s()) &&
      !same(p.velocity_m_s(), p.prescribed_velocity_m_s())) {
    return Bad(path + ".velocity_m_s", "must be unset or equal to prescribed_velocity_m_s");
  }
  if (p.has_prescribed_angular_velocity_rad_s() && !is_zero(p.angular_velocity_rad_s()) &&
      !same(p.angular_velocity_rad_s(), p.prescribed_angular_velocity_rad_s())) {
    return Bad(path + ".angular_velocity_rad_s",
               "must be unset or equal to prescribed_angular_velocity_rad_s");
  }
  return absl::OkStatus();
}

}  // namespace

namespace internal {

absl::Status ValidateScene(const v1::Scene& s, bool needs_wall_law) {
  if (s.materials_size() == 0) return Bad("scene.materials", "at least one material is needed");
  for (int m = 0; m < s.materials_size(); ++m) {
    const v1::Material& mat = s.materials(m);
    const std::string p = absl::StrCat("scene.materials[", m, "]");
    if (!(mat.youngs_modulus_pa() > 0.0) || !std::isfinite(mat.youngs_modulus_pa())) {
      return Bad(p + ".youngs_modulus_pa", "must be > 0");
    }
    if (!(mat.poisson_ratio() >= 0.0 && mat.poisson_ratio() < 0.5)) {
      return Bad(p + ".poisson_ratio", "must be in [0, 0.5)");
    }
  }
  const std::uint32_t nm = s.materials_size();
  if (s.has_agglomerate() && s.particles_size() > 0) {
    return Bad("scene.agglomerate", "allowed only when scene.particles is empty");
  }
  if (auto st = CheckContactLaw(s.particle_contact(), "scene.particle_contact"); !st.ok())
    return st;
  if (needs_wall_law || s.walls_size() > 0) {
    if (auto st = CheckContactLaw(s.wall_contact(), "scene.wall_contact"); !st.ok()) return st;
  }
  if (s.bonds_size() > 0 || s.has_agglomerate()) {
    if (auto st = CheckBondLaw(s.bond_law()); !st.ok()) return st;
  }
  if (!Finite(s.gravity_m_s2())) return Bad("scene.gravity_m_s2", "must be finite");
  // Law switches (physics.md §2.5): values outside the enums (JSON integers) are refused.
  if (!v1::Compatibility_IsValid(s.compatibility()))
    return Bad("scene.compatibility", "unknown value");
  if (!v1::TangentialLimit_IsValid(s.tangential_limit()))
    return Bad("scene.tangential_limit", "unknown value");
  if (!v1::WallContactRule_IsValid(s.wall_contact_rule()))
    return Bad("scene.wall_contact_rule", "unknown value");
  if (!v1::ContactArm_IsValid(s.contact_arm())) return Bad("scene.contact_arm", "unknown value");
  if (!v1::BondedContact_IsValid(s.bonded_contact()))
    return Bad("scene.bonded_contact", "unknown value");
  if (!(s.overlap_warning_ratio() >= 0.0) || !std::isfinite(s.overlap_warning_ratio())) {
    return Bad("scene.overlap_warning_ratio", "must be >= 0 (0 = default 0.5)");
  }
  const std::uint32_t n = s.particles_size();
  for (std::uint32_t i = 0; i < n; ++i) {
    const v1::Particle& p = s.particles(i);
    const std::string path = absl::StrCat("scene.particles[", i, "]");
    if (!(p.radius_m() > 0.0) || !std::isfinite(p.radius_m())) {
      return Bad(path + ".radius_m", "must be > 0");
    }
    if (p.material() >= nm) {
      return Bad(path + ".material", absl::StrCat("no such material (", nm, " defined)"));
    }
    if (!(s.materials(p.material()).density_kg_m3() > 0.0)) {
      return Bad(absl::StrCat("scene.materials[", p.material(), "].density_kg_m3"),
                 "must be > 0 (used by a particle)");
    }
    if (!Finite(p.position_m())) return Bad(path + ".position_m", "must be finite");
    if (!Finite(p.velocity_m_s())) return Bad(path + ".velocity_m_s", "must be finite");
    if (!Finite(p.angular_velocity_rad_s())) {
      return Bad(path + ".angular_velocity_rad_s", "must be finite");
    }
    if (auto st = CheckMotion(p, path); !st.ok()) return st;
  }
  for (int b = 0; b < s.bonds_size(); ++b) {
    const v1::Bond& bd = s.bonds(b);
    const std::string path = absl::StrCat("scene.bonds[", b, "]");
    if (bd.i() >= n) return Bad(path + ".i", absl::StrCat("no such particle (", n, " defined)"));
    if (bd.j() >= n) return Bad(path + ".j", absl::StrCat("no such particle (", n, " defined)"));
    if (bd.i() == bd.j()) return Bad(path + ".j", "must differ from i");
    const double rb = bd.radius_m() > 0.0 ? bd.radius_m() : s.default_bond_radius_m();
    if (!(bd.radius_m() >= 0.0)) return Bad(path + ".radius_m", "must be >= 0");
    if (!(rb > 0.0)) {
      return Bad(path + ".radius_m", "must be > 0 (or set scene.default_bond_radius_m)");
    }
    const double rmin = std::min(s.particles(bd.i()).radius_m(), s.particles(bd.j()).radius_m());
    if (rb > rmin * (1.0 + 1e-12)) {
      return Bad(path + ".radius_m", "must be <= the smaller particle radius");
    }
    if (!(bd.initial_length_m() >= 0.0)) return Bad(path + ".initial_length_m", "must be >= 0");
    const v1::Vec3& a = s.particles(bd.i()).position_m();
    const v1::Vec3& c = s.particles(bd.j()).position_m();
    if (a.x() == c.x() && a.y() == c.y() && a.z() == c.z()) {
      return Bad(path, "its particles are at the same position");
    }
  }
  for (int w = 0; w < s.walls_size(); ++w) {
    const v1::Wall& wall = s.walls(w);
    const std::string path = absl::StrCat("scene.walls[", w, "]");
    if (wall.material() >= nm) {
      return Bad(path + ".material", absl::StrCat("no such material (", nm, " defined)"));
    }
    if (!Finite(wall.velocity_m_s())) return Bad(path + ".velocity_m_s", "must be finite");
    if (wall.has_plane()) {
      const v1::Vec3& nrm = wall.plane().normal();
      if (!Finite(nrm) || (nrm.x() == 0.0 && nrm.y() == 0.0 && nrm.z() == 0.0)) {
        return Bad(path + ".plane.normal", "must be finite and not zero");
      }
      if (!Finite(wall.plane().point_m())) return Bad(path + ".plane.point_m", "must be finite");
    } else if (wall.has_cylinder()) {
      if (!(wall.cylinder().radius_m() > 0.0))
        return Bad(path + ".cylinder.radius_m", "must be > 0");
      const v1::Vec3& v = wall.velocity_m_s();
      if (v.x() != 0.0 || v.y() != 0.0 || v.z() != 0.0) {
        return Bad(path + ".velocity_m_s", "must be zero for a cylinder");
      }
    } else {
      return Bad(path, "set plane or cylinder");
    }
  }
  if (s.has_domain()) {
    const v1::Vec3& lo = s.domain().min_m();
    const v1::Vec3& hi = s.domain().max_m();
    if (!(hi.x() > lo.x() && hi.y() > lo.y() && hi.z() > lo.z())) {
      return Bad("scene.domain.max_m", "must exceed min_m on every axis");
    }
  }
  return absl::OkStatus();
}

}  // namespace internal

absl::Status ValidateSpec(const v1::SimulationSpec& spec) {
  if (auto st = CheckKnownEnums(spec); !st.ok()) return st;
  if (spec.has_bed_prepare()) {
    if (spec.has_scene() || spec.has_scenario() || !spec.bed_sha256().empty()) {
      return Bad("bed_prepare", "a bed preparation has no scene, scenario or bed_sha256");
    }
    absl::Status st = ValidateBedSpec(spec.bed_prepare());
    if (st.ok()) return st;
    std::string msg(st.message());
    if (absl::StartsWith(msg, "bed.")) msg = "bed_prepare." + msg.substr(4);
    return absl::Status(st.code(), msg);
  }
  // Before anything proportional to the counts is checked or built (issue 7 item 2).
  if (auto st = CheckResourceLimits(spec); !st.ok()) return st;
  const bool compaction = spec.scenario().protocol_case() == v1::Scenario::kCompaction;
  if (auto st = internal::ValidateScene(spec.scene(), compaction); !st.ok()) return st;
  if (compaction && spec.scenario().compaction().piston_material() >=
                        static_cast<std::uint32_t>(spec.scene().materials_size())) {
    return Bad("scenario.compaction.piston_material", "no such material");
  }
  if (!spec.scene().has_agglomerate() && spec.scene().particles_size() == 0) {
    return Bad("scene.particles", "the scene has no particles (and no agglomerate)");
  }
  int particles = spec.scene().particles_size();
  if (spec.scene().has_agglomerate()) {
    if (spec.scene().bonds_size() > 0) {
      return Bad("scene.agglomerate",
                 "scene.bonds must be empty (bonds are generated by gap range)");
    }
    absl::StatusOr<AgglomerateParams> agglomerate = ResolveAgglomerate(spec.scene().agglomerate());
    if (!agglomerate.ok()) return agglomerate.status();
    if (!(spec.scene().materials(0).density_kg_m3() > 0.0)) {
      return Bad("scene.materials[0].density_kg_m3", "must be > 0 (used by the agglomerate)");
    }
    particles = static_cast<int>(agglomerate->count);
  }
  if (auto st = CheckScenario(spec.scenario(), particles); !st.ok()) return st;
  return internal::CheckTimeStep(spec.scenario().time_step_s(), internal::SpecStabilityLimit(spec),
                                 spec.scenario().force_time_step());
}

absl::Status ValidateBedSpec(const v1::BedSpec& spec) {
  if (auto st = CheckKnownEnums(spec); !st.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("bed.", st.message()));
  }
  absl::StatusOr<BedParams> params = ResolveBed(spec);
  if (!params.ok()) return params.status();
  // The laws as ValidateScene checks them, with the bed's field paths.
  if (auto st = internal::ValidateScene(spec.base(), /*needs_wall_law=*/true); !st.ok()) {
    std::string msg(st.message());
    if (absl::StartsWith(msg, "scene.")) msg = "bed.base." + msg.substr(6);
    return absl::InvalidArgumentError(msg);
  }
  if (!spec.base().has_bond_law()) {
    return Bad("bed.base.bond_law", "is needed (the beads are bonded)");
  }
  if (auto st = CheckBondLaw(spec.base().bond_law()); !st.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("bed.base.", st.message().substr(6)));
  }
  return absl::OkStatus();
}

absl::Status ValidateBedCompactionTemplate(const v1::SimulationSpec& spec) {
  if (auto st = CheckKnownEnums(spec); !st.ok()) return st;
  const v1::Scene& scene = spec.scene();
  if (scene.particles_size() > 0 || scene.bonds_size() > 0 || scene.walls_size() > 0 ||
      scene.has_agglomerate()) {
    return Bad("scene",
               "must hold only materials and laws (the bed gives particles, bonds, walls)");
  }
  if (spec.has_bed_prepare()) return Bad("bed_prepare", "must be unset in a compaction");
  if (spec.scenario().protocol_case() != v1::Scenario::kCompaction) {
    return Bad("scenario.compaction", "a bed is compacted: the scenario must be a compaction");
  }
  if (auto st = internal::ValidateScene(scene, /*needs_wall_law=*/true); !st.ok()) return st;
  if (spec.scenario().compaction().piston_material() >=
      static_cast<std::uint32_t>(scene.materials_size())) {
    return Bad("scenario.compaction.piston_material", "no such material");
  }
  return CheckScenario(spec.scenario(), -1);
}

}  // namespace bpmcal
