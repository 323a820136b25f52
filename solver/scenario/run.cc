// RunSimulation: prepares the scene, sets up the protocol (compaction or dynamic run), drives
// the CPU backend and records the outputs of physics.md §3.
#include "solver/scenario/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/base/version.h"
#include "common/formats/validate.h"
#include "solver/backend/cpu/system.h"
#include "solver/scenario/bed_outputs.h"
#include "solver/scenario/outputs.h"
#include "solver/scenario/quasistatic.h"
#include "solver/scenario/threads.h"
#include "solver/structure/agglomerate.h"

namespace bpmcal {
namespace {

using internal::CurveRecorder;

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
    const v1::Vec3& v = p.velocity_m_s();
    e.v_max = std::max(e.v_max, std::sqrt(v.x() * v.x() + v.y() * v.y() + v.z() * v.z()));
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

absl::StatusOr<v1::Scene> PrepareScene(const v1::Scene& scene, v1::StructureStats* stats) {
  return ExpandAgglomerate(scene, stats);
}

absl::StatusOr<v1::SimulationResult> RunSimulation(const v1::SimulationSpec& spec,
                                                   const RunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  if (auto st = ValidateSpec(spec); !st.ok()) return st;
  const v1::Scenario& sc = spec.scenario();
  if (sc.has_speed_up()) return internal::RunWithSpeedUp(spec, options);  // quasistatic.cc
  v1::SimulationResult result;
  absl::StatusOr<v1::Scene> prepared = PrepareScene(spec.scene(), result.mutable_structure());
  if (!prepared.ok()) return prepared.status();
  v1::Scene scene = *std::move(prepared);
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
  int piston = -1, bottom = -1;
  double gap = 0.0, height = ext.top - ext.bottom;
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
  }

  // Time step check (physics.md §2.3).
  const double dt = sc.time_step_s();
  const double limit = internal::StabilityLimit(scene);
  const double recommended = internal::kTimeStepSafety * limit;
  // Normally ValidateSpec refused already (same function, bound from the spec); this catches an
  // agglomerate whose packing did not converge and bonded closer than the validator assumed.
  if (auto st = internal::CheckTimeStep(dt, limit, sc.force_time_step()); !st.ok()) return st;

  // Domain: the scene's box, or the particles' box grown by its size (at least 10 r_max), the
  // distance the fastest particle can travel and the free-fall drop over the expected run.
  const double duration = ExpectedDuration(sc, height, gap);
  CpuSystemOptions opt;
  opt.time_step_s = dt;
  opt.skin_m = (sc.verlet_skin_ratio() > 0.0 ? sc.verlet_skin_ratio() : 0.1) * ext.r_min;
  // threads.h: the one rule (size, usable cores, the caller's bound); results never depend on it.
  opt.threads = options.exact_threads && options.threads > 0
                    ? options.threads
                    : ThreadsForRun(options.threads, scene.particles_size() + scene.bonds_size());
  if (scene.has_domain()) {
    opt.domain_min = {scene.domain().min_m().x(), scene.domain().min_m().y(),
                      scene.domain().min_m().z()};
    opt.domain_max = {scene.domain().max_m().x(), scene.domain().max_m().y(),
                      scene.domain().max_m().z()};
  } else {
    const Vec3 size = ext.hi - ext.lo;
    const v1::Vec3& g = scene.gravity_m_s2();
    const double g_abs = std::sqrt(g.x() * g.x() + g.y() * g.y() + g.z() * g.z());
    const double margin = std::max({size.x, size.y, size.z, 10.0 * ext.r_max}) +
                          ext.v_max * duration + 0.5 * g_abs * duration * duration;
    opt.domain_min = ext.lo - Vec3{margin, margin, margin};
    opt.domain_max = ext.hi + Vec3{margin, margin, margin};
  }
  absl::StatusOr<std::unique_ptr<CpuSystem>> created = CpuSystem::Create(scene, opt);
  if (!created.ok()) return created.status();
  CpuSystem& sys = **created;

  // Output schedules.
  const v1::Outputs& out = sc.outputs();
  const std::vector<double> edges =
      internal::HistogramEdges(out.bond_histogram(), scene.bond_law());
  for (double e : edges) result.add_histogram_edges_pa(e);
  const double bond_interval =
      out.bond_stats_interval_s() > 0.0 ? out.bond_stats_interval_s() : duration / 200.0;
  const std::uint64_t progress_every =
      out.progress_interval_steps() > 0 ? out.progress_interval_steps() : 10000;
  const double vtk_interval = out.vtk_interval_s();
  const v1::StopRules& stop = sc.stop();
  double sample_disp = 1e-6;
  if (sc.has_compaction()) {
    if (sc.compaction().sample_displacement_m() > 0.0) {
      sample_disp = sc.compaction().sample_displacement_m();
    } else if (stop.max_displacement_m() > 0.0) {
      sample_disp = stop.max_displacement_m() / 2000.0;
    }
  }
  CurveRecorder curve(sample_disp, out.max_curve_points() > 0 ? out.max_curve_points() : 4000);

  const double die_area =
      sc.has_compaction() && sc.compaction().die_diameter_m() > 0.0
          ? 0.25 * M_PI * sc.compaction().die_diameter_m() * sc.compaction().die_diameter_m()
          : 0.0;
  const double trigger = sc.has_compaction() ? sc.compaction().trigger_force_n() : 0.0;
  const double v_p = sc.has_compaction() ? sc.compaction().piston_velocity_m_s() : 0.0;
  const double end_time = sc.has_dynamic() ? sc.dynamic().end_time_s() : 0.0;
  double first_contact = -1.0;
  double next_bond = 0.0, next_vtk = 0.0;
  int next_state = 0;
  v1::StopReason reason = v1::STOP_REASON_UNSPECIFIED;

  auto piston_force = [&] { return piston >= 0 ? sys.wall_force(piston).z : 0.0; };
  auto displacement = [&] {
    return first_contact >= 0.0 ? std::max(0.0, v_p * (sys.time() - first_contact)) : 0.0;
  };
  auto curve_point = [&] {
    v1::CurvePoint p;
    p.set_time_s(sys.time());
    p.set_displacement_m(displacement());
    p.set_piston_force_n(piston_force());
    p.set_bottom_force_n(bottom >= 0 ? -sys.wall_force(bottom).z : 0.0);
    if (height > 0.0) p.set_strain(p.displacement_m() / height);
    if (die_area > 0.0) p.set_stress_pa(p.piston_force_n() / die_area);
    p.set_die_wall_force_n(internal::DieWallForce(sys));
    return p;
  };
  std::optional<internal::QuasiStaticMonitor> quasi;
  if (sc.has_compaction() && height > 0.0)
    quasi.emplace(scene, sc.compaction(), height, sc.speed_up());
  internal::BeadTracker beads(sys, &result);  // beds: per-bead compression (bed_outputs.h)
  const v1::Settle settle = sc.has_dynamic() ? sc.dynamic().settle() : v1::Settle();
  const std::uint64_t settle_every =
      settle.check_interval_s() > 0.0
          ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(settle.check_interval_s() / dt))
          : 100;
  int quasi_seen = 0;  // curve points already sampled by `quasi`
  auto offer = [&](bool force) {
    curve.Offer(curve_point(), force, &result);
    if (quasi && result.curve_size() > 0 && (result.curve_size() != quasi_seen || force)) {
      quasi->Sample(sys, result.curve(result.curve_size() - 1),
                    sys.WallPoint(piston).z - sys.WallPoint(bottom).z);
    }
    quasi_seen = result.curve_size();
  };
  std::uint64_t last_snapshot_step = ~std::uint64_t{0};
  std::vector<std::uint32_t> snap_ij;
  std::vector<std::uint8_t> snap_state;
  std::vector<double> snap_stress;
  auto snapshot = [&](bool final) {
    snap_ij.clear();
    snap_state.clear();
    snap_stress.clear();
    for (std::size_t b = 0; b < sys.bond_count(); ++b) {
      const std::uint8_t st = sys.bond_state(b);
      if (st == kBondRemoved) continue;
      snap_ij.push_back(sys.bond_i()[b]);
      snap_ij.push_back(sys.bond_j()[b]);
      snap_state.push_back(st);
      snap_stress.push_back(sys.bond_stress()[b]);
    }
    Snapshot s;
    s.step = sys.steps();
    s.time_s = sys.time();
    s.particle_count = sys.particle_count();
    s.position_xyz = &sys.positions()[0].x;  // Vec3 is 3 packed doubles
    s.velocity_xyz = &sys.velocities()[0].x;
    s.force_xyz = &sys.forces()[0].x;
    s.radius = sys.radii().data();
    s.agglomerate = sys.agglomerates().data();
    s.bond_count = snap_state.size();
    s.bond_ij = snap_ij.data();
    s.bond_state = snap_state.data();
    s.bond_normal_stress_pa = snap_stress.data();
    for (std::size_t w = 0; w < sys.wall_count(); ++w) {
      const CpuWall& cw = sys.wall(w);
      const Vec3 at = sys.WallPoint(w);
      SnapshotWall sw;
      sw.cylinder = cw.kind == CpuWall::kCylinder;
      sw.point_m[0] = at.x, sw.point_m[1] = at.y, sw.point_m[2] = at.z;
      sw.normal[0] = cw.normal.x, sw.normal[1] = cw.normal.y, sw.normal[2] = cw.normal.z;
      sw.radius_m = cw.radius;
      s.walls.push_back(sw);
    }
    s.final = final;
    last_snapshot_step = sys.steps();
    options.on_snapshot(s);
  };
  // Records what is due at the current state; returns the stop reason reached, if any.
  // Model-time rules compare with a slack of 1e-6 Δt: t = n Δt is rounded, and "the first step
  // with t >= T" must not slip by one step because n Δt came out 1 ulp below T.
  const double t_slack = 1e-6 * dt;
  auto observe = [&]() -> v1::StopReason {
    const double t = sys.time() + t_slack;
    if (sc.has_compaction()) {
      if (first_contact < 0.0 && piston_force() > trigger) first_contact = sys.time();
      if (first_contact >= 0.0) offer(false);
    }
    if (t >= next_bond) {
      internal::AddBondSample(sys, edges, displacement(), &result);
      beads.Sample(sys, displacement(), &result);
      next_bond = sys.time() + bond_interval;
    }
    if (options.on_snapshot && vtk_interval > 0.0 && t >= next_vtk) {
      snapshot(false);
      next_vtk = sys.time() + vtk_interval;
    }
    if (sc.has_dynamic()) {
      const auto& times = sc.dynamic().output_times_s();
      while (next_state < times.size() && t >= times[next_state]) {
        internal::AddStateSample(sys, sc.dynamic(), &result);
        ++next_state;
      }
      if (t >= end_time) return v1::STOP_REASON_TIME;
      if (settle.kinetic_energy_per_particle_j() > 0.0 && t >= settle.min_time_s() &&
          sys.steps() % settle_every == 0 &&
          internal::KineticEnergyPerParticle(sys) < settle.kinetic_energy_per_particle_j()) {
        return v1::STOP_REASON_SETTLED;
      }
    }
    if (sc.has_compaction()) {
      if (stop.max_force_n() > 0.0 && piston_force() >= stop.max_force_n()) {
        return v1::STOP_REASON_FORCE;
      }
      const double disp = displacement();
      if (stop.max_displacement_m() > 0.0 && disp >= stop.max_displacement_m()) {
        return v1::STOP_REASON_DISPLACEMENT;
      }
      if (stop.max_strain() > 0.0 && height > 0.0 && disp / height >= stop.max_strain()) {
        return v1::STOP_REASON_STRAIN;
      }
    }
    if (stop.max_time_s() > 0.0 && t >= stop.max_time_s()) return v1::STOP_REASON_TIME;
    return v1::STOP_REASON_UNSPECIFIED;
  };

  // Progress fraction: the largest fraction of any set stop rule.
  auto fraction = [&] {
    double f = 0.0;
    if (end_time > 0.0) f = std::max(f, sys.time() / end_time);
    if (stop.max_time_s() > 0.0) f = std::max(f, sys.time() / stop.max_time_s());
    if (stop.max_force_n() > 0.0) f = std::max(f, piston_force() / stop.max_force_n());
    if (stop.max_displacement_m() > 0.0)
      f = std::max(f, displacement() / stop.max_displacement_m());
    if (stop.max_strain() > 0.0 && height > 0.0) {
      f = std::max(f, displacement() / height / stop.max_strain());
    }
    return std::clamp(f, 0.0, 1.0);
  };

  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  const auto loop_start = std::chrono::steady_clock::now();
  reason = observe();
  std::string cause;
  while (reason == v1::STOP_REASON_UNSPECIFIED) {
    const std::int64_t bad = sys.Step(&cause);
    if (bad >= 0) {
      return absl::AbortedError(
          absl::StrFormat("diverged at step %d, t = %.9g s: %s", sys.steps(), sys.time(), cause));
    }
    reason = observe();
    if (sys.steps() % progress_every == 0) {
      if (options.on_progress) {
        RunProgress p;
        p.steps = sys.steps();
        p.model_time_s = sys.time();
        p.fraction = fraction();
        const double secs =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
        p.steps_per_s = secs > 0.0 ? sys.steps() / secs : 0.0;
        p.piston_force_n = piston_force();
        p.displacement_m = displacement();
        options.on_progress(p);
      }
      if (options.cancelled && options.cancelled()) {
        return absl::CancelledError(
            absl::StrFormat("cancelled at step %d, t = %.9g s", sys.steps(), sys.time()));
      }
    }
  }
  // Final samples at the stop.
  if (sc.has_compaction() && first_contact >= 0.0) {
    const auto& c = result.curve();
    if (c.empty() || c[c.size() - 1].time_s() != sys.time()) offer(true);
  }
  if (options.on_snapshot && vtk_interval > 0.0 && last_snapshot_step != sys.steps()) {
    snapshot(true);
  }
  const auto& bs = result.bond_stats();
  if (bs.empty() || bs[bs.size() - 1].time_s() != sys.time()) {
    internal::AddBondSample(sys, edges, displacement(), &result);
    beads.Sample(sys, displacement(), &result);
  }
  if (sc.has_dynamic() && sc.dynamic().record_final_state()) {
    const auto& st = result.states();
    if (st.empty() || st[st.size() - 1].time_s() != sys.time())
      internal::AddStateSample(sys, sc.dynamic(), &result);
  }

  const double loop_secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
  v1::RunFacts* f = result.mutable_facts();
  if (sc.has_compaction()) {
    f->mutable_speed_up()->set_factor(1.0);  // RunWithSpeedUp overwrites this
    f->mutable_speed_up()->set_experimental_velocity_m_s(v_p);
    f->mutable_speed_up()->set_piston_velocity_m_s(v_p);
    if (quasi) *result.mutable_quasi_static() = quasi->Report();
  }
  f->set_steps(sys.steps());
  f->set_time_step_s(dt);
  f->set_model_time_s(sys.time());
  f->set_wall_time_s(elapsed());
  f->set_steps_per_s(loop_secs > 0.0 ? sys.steps() / loop_secs : 0.0);
  f->set_backend("cpu");
  f->set_device(absl::StrCat("cpu x", sys.threads(), " threads"));
  f->set_seed(spec.scene().has_agglomerate() ? spec.scene().agglomerate().seed() : 0);
  f->set_code_version(CodeVersion());
  f->set_stop_reason(reason);
  f->set_first_contact_time_s(first_contact >= 0.0 ? first_contact : 0.0);
  f->set_recommended_time_step_s(recommended);
  f->set_neighbor_rebuilds(sys.rebuilds());
  f->set_threads(sys.threads());
  const OverlapReport ov = sys.overlap_report();
  v1::OverlapWarning* w = f->mutable_overlaps();
  w->set_threshold_ratio(ov.threshold_ratio);
  w->set_contacts(ov.contacts);
  w->set_max_ratio(ov.max_ratio);
  if (ov.contacts > 0) w->set_first_time_s(ov.first_time_s);
  return result;
}

}  // namespace bpmcal
