#include "solver/scenario/protocol.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "common/formats/system_resolve.h"
#include "common/formats/validate.h"
#include "solver/scenario/outputs.h"
#include "solver/structure/agglomerate.h"

namespace bpmcal {
namespace {

struct Extent {
  Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  Vec3 hi{-lo.x, -lo.y, -lo.z};
  double bottom = std::numeric_limits<double>::infinity();  // lowest particle bottom z
  double top = -std::numeric_limits<double>::infinity();    // highest particle top z
  double r_min = std::numeric_limits<double>::infinity();
  double r_max = 0.0;
  double v_max = 0.0;
};

Extent Measure(const v1::Scene& s) {
  Extent e;
  for (const v1::Particle& p : s.particles()) {
    const v1::Vec3& x = p.position_m();
    e.lo = {std::min(e.lo.x, x.x()), std::min(e.lo.y, x.y()), std::min(e.lo.z, x.z())};
    e.hi = {std::max(e.hi.x, x.x()), std::max(e.hi.y, x.y()), std::max(e.hi.z, x.z())};
    e.bottom = std::min(e.bottom, x.z() - p.radius_m());
    e.top = std::max(e.top, x.z() + p.radius_m());
    e.r_min = std::min(e.r_min, p.radius_m());
    e.r_max = std::max(e.r_max, p.radius_m());
    for (const v1::Vec3* v : {&p.velocity_m_s(), &p.prescribed_velocity_m_s()}) {
      e.v_max = std::max(e.v_max, std::sqrt(v->x() * v->x() + v->y() * v->y() + v->z() * v->z()));
    }
  }
  return e;
}

v1::Wall* AddPlane(v1::Scene* s, const std::string& name, std::uint32_t material, double z,
                   double nz) {
  v1::Wall* w = s->add_walls();
  w->set_name(name);
  w->set_material(material);
  w->mutable_plane()->mutable_point_m()->set_z(z);
  w->mutable_plane()->mutable_normal()->set_z(nz);
  return w;
}

// Model time a run is expected to take, for default output intervals and the domain margin.
double ExpectedDuration(const v1::Scenario& sc, double height, double gap) {
  if (sc.has_dynamic()) return sc.dynamic().end_time_s();
  if (sc.stop().max_time_s() > 0.0) return sc.stop().max_time_s();
  const double v = sc.compaction().piston_velocity_m_s();
  double travel = height;
  if (sc.stop().max_displacement_m() > 0.0)
    travel = std::min(travel, sc.stop().max_displacement_m());
  return (gap + travel) / v;
}

}  // namespace

absl::StatusOr<RunSetup> SetUpRun(const v1::SimulationSpec& spec) {
  if (auto st = ValidateSpec(spec); !st.ok()) return st;
  const v1::Scenario& sc = spec.scenario();
  RunSetup run;
  absl::StatusOr<v1::Scene> prepared = ExpandAgglomerate(spec.scene(), &run.structure);
  if (!prepared.ok()) return prepared.status();
  run.scene = *std::move(prepared);
  v1::Scene& scene = run.scene;
  if (auto st = internal::ValidateScene(scene, sc.has_compaction()); !st.ok()) return st;
  if (scene.particles_size() == 0) {
    return absl::InvalidArgumentError("scene.particles: the prepared scene has no particles");
  }
  if (sc.has_dynamic()) {
    for (int k = 0; k < sc.dynamic().particles_size(); ++k) {
      if (sc.dynamic().particles(k) >= static_cast<std::uint32_t>(scene.particles_size())) {
        return absl::InvalidArgumentError(
            absl::StrCat("scenario.dynamic.particles[", k, "]: no such particle"));
      }
    }
  }
  const Extent ext = Measure(scene);

  // Compaction plates (scenario.proto): created unless the scene names them.
  double gap = 0.0, height = ext.top - ext.bottom;
  int piston = -1, bottom = -1;
  if (sc.has_compaction()) {
    const v1::Compaction& c = sc.compaction();
    gap = c.initial_gap_m() > 0.0 ? c.initial_gap_m() : 0.1 * ext.r_max;
    for (int w = 0; w < scene.walls_size(); ++w) {
      if (scene.walls(w).name() == "piston") piston = w;
      if (scene.walls(w).name() == "bottom") bottom = w;
    }
    if (bottom < 0) {
      AddPlane(&scene, "bottom", c.piston_material(), ext.bottom, 1.0);
      bottom = scene.walls_size() - 1;
    }
    if (piston < 0) {
      AddPlane(&scene, "piston", c.piston_material(), ext.top + gap, -1.0);
      piston = scene.walls_size() - 1;
    }
    if (!scene.walls(piston).has_plane()) {
      return absl::InvalidArgumentError(
          absl::StrCat("scene.walls[", piston, "]: the wall named piston must be a plane"));
    }
    // The piston always moves along −z at v_p (a scene velocity is overridden).
    v1::Vec3* vel = scene.mutable_walls(piston)->mutable_velocity_m_s();
    vel->set_x(0.0);
    vel->set_y(0.0);
    vel->set_z(-c.piston_velocity_m_s());
    const double bottom_z =
        scene.walls(bottom).has_plane() ? scene.walls(bottom).plane().point_m().z() : ext.bottom;
    height = c.bed_height_m() > 0.0 ? c.bed_height_m() : ext.top - bottom_z;
    run.piston_velocity_m_s = c.piston_velocity_m_s();
    run.trigger_force_n = c.trigger_force_n();
    if (c.die_diameter_m() > 0.0) {
      run.die_area_m2 = 0.25 * M_PI * c.die_diameter_m() * c.die_diameter_m();
    }
  }
  run.piston = piston;
  run.bottom = bottom;
  run.gap_m = gap;
  run.height_m = height;

  // The resolved system, and the time-step check on it (physics.md §2.3).
  absl::StatusOr<SystemSpec> system = ResolveScene(scene);
  if (!system.ok()) return system.status();
  run.system = *std::move(system);
  SystemSpec& sys = run.system;
  const double dt = sc.time_step_s();
  run.stability_limit_s = internal::StabilityLimit(sys);
  run.recommended_time_step_s = internal::kTimeStepSafety * run.stability_limit_s;
  // Normally ValidateSpec refused already (same function, bound from the spec); this catches an
  // agglomerate whose packing did not converge and bonded closer than the validator assumed.
  if (auto st = internal::CheckTimeStep(dt, run.stability_limit_s, sc.force_time_step());
      !st.ok()) {
    return st;
  }

  // Domain: the scene's box, or the particles' box grown by its size (at least 10 r_max), the
  // distance the fastest particle can travel and the free-fall drop over the expected run.
  const double duration = ExpectedDuration(sc, height, gap);
  run.duration_s = duration;
  sys.time_step_s = dt;
  sys.skin_m = (sc.verlet_skin_ratio() > 0.0 ? sc.verlet_skin_ratio() : 0.1) * ext.r_min;
  if (scene.has_domain()) {
    sys.domain_min = {scene.domain().min_m().x(), scene.domain().min_m().y(),
                      scene.domain().min_m().z()};
    sys.domain_max = {scene.domain().max_m().x(), scene.domain().max_m().y(),
                      scene.domain().max_m().z()};
  } else {
    const Vec3 size = ext.hi - ext.lo;
    const v1::Vec3& g = scene.gravity_m_s2();
    const double g_abs = std::sqrt(g.x() * g.x() + g.y() * g.y() + g.z() * g.z());
    const double margin = std::max({size.x, size.y, size.z, 10.0 * ext.r_max}) +
                          ext.v_max * duration + 0.5 * g_abs * duration * duration;
    sys.domain_min = ext.lo - Vec3{margin, margin, margin};
    sys.domain_max = ext.hi + Vec3{margin, margin, margin};
  }

  // Output schedules.
  const v1::Outputs& out = sc.outputs();
  run.histogram_edges_pa = internal::HistogramEdges(out.bond_histogram(), sys.bond_params);
  run.bond_interval_s =
      out.bond_stats_interval_s() > 0.0 ? out.bond_stats_interval_s() : duration / 200.0;
  run.progress_every_steps =
      out.progress_interval_steps() > 0 ? out.progress_interval_steps() : 10000;
  run.vtk_interval_s = out.vtk_interval_s();
  run.sample_displacement_m = 1e-6;
  if (sc.has_compaction()) {
    if (sc.compaction().sample_displacement_m() > 0.0) {
      run.sample_displacement_m = sc.compaction().sample_displacement_m();
    } else if (sc.stop().max_displacement_m() > 0.0) {
      run.sample_displacement_m = sc.stop().max_displacement_m() / 2000.0;
    }
  }
  run.max_curve_points = out.max_curve_points() > 0 ? out.max_curve_points() : 4000;
  return run;
}

absl::StatusOr<SystemSpec> BuildSystemSpec(const v1::SimulationSpec& spec) {
  absl::StatusOr<RunSetup> run = SetUpRun(spec);
  if (!run.ok()) return run.status();
  return std::move(run->system);
}

}  // namespace bpmcal
