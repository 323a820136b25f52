#include "solver/scenario/bed.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/formats/bed_params.h"
#include "common/formats/validate.h"
#include "solver/structure/bed_placement.h"

namespace bpmcal {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

BedHeights MeasureBedHeights(const v1::Scene& scene) {
  std::vector<double> tops;
  tops.reserve(scene.particles_size());
  for (const v1::Particle& p : scene.particles()) tops.push_back(p.position_m().z() + p.radius_m());
  BedHeights h;
  if (tops.empty()) return h;
  std::sort(tops.begin(), tops.end());
  h.max_m = tops.back();
  // Nearest rank: the smallest top with at least 95 % of the tops at or below it.
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * tops.size()));
  h.p95_m = tops[std::max<std::size_t>(rank, 1) - 1];
  return h;
}

absl::StatusOr<PreparedBed> PrepareBed(const v1::BedSpec& spec, const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (auto st = ValidateBedSpec(spec); !st.ok()) return st;
  absl::StatusOr<BedParams> params = ResolveBed(spec);
  if (!params.ok()) return params.status();
  BedParams& p = *params;
  absl::StatusOr<v1::Scene> placed = PlaceBed(spec, p, nullptr);
  // An automatic generation height that random sequential addition cannot fill (narrow dies:
  // the wall excludes much of the volume) grows by 25 % until it can (bed_params.h).
  for (int grow = 0; spec.generation_height_m() == 0.0 && !placed.ok() &&
                     placed.status().code() == absl::StatusCode::kFailedPrecondition && grow < 20;
       ++grow) {
    p.generation_height_m *= 1.25;
    if (spec.settling().min_time_s() == 0.0)
      p.min_time_s = std::sqrt(2.0 * p.generation_height_m / p.gravity_m_s2);
    placed = PlaceBed(spec, p, nullptr);
  }
  if (!placed.ok()) return placed.status();
  if (!(p.min_time_s < p.max_time_s)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "bed.settling.max_time_s: must exceed min_time_s (", p.min_time_s, " s as resolved)"));
  }
  PreparedBed out;
  out.placement_wall_time_s = Seconds(start);

  v1::SimulationSpec settle;
  v1::Scene* scene = settle.mutable_scene();
  *scene = *placed;
  scene->mutable_bond_law()->set_elastic_only(true);
  scene->mutable_bond_law()->set_viscous_ratio(p.bond_viscous_ratio);
  const double d_a = p.bead.diameter_m, reach = p.die_radius_m + d_a;
  v1::Box* box = scene->mutable_domain();
  box->mutable_min_m()->set_x(-reach);
  box->mutable_min_m()->set_y(-reach);
  box->mutable_min_m()->set_z(-d_a);
  box->mutable_max_m()->set_x(reach);
  box->mutable_max_m()->set_y(reach);
  box->mutable_max_m()->set_z(p.generation_height_m + d_a);
  v1::Scenario* sc = settle.mutable_scenario();
  sc->set_name("bed settling");
  const double dt = spec.time_step_s() > 0.0 ? spec.time_step_s() : RecommendedTimeStep(*scene);
  sc->set_time_step_s(dt);
  v1::DynamicRun* dyn = sc->mutable_dynamic();
  dyn->set_end_time_s(p.max_time_s);
  dyn->set_record_final_state(true);
  dyn->mutable_settle()->set_kinetic_energy_per_particle_j(p.threshold_j);
  dyn->mutable_settle()->set_min_time_s(p.min_time_s);
  dyn->mutable_settle()->set_check_interval_s(p.check_interval_s);
  sc->mutable_outputs()->set_bond_stats_interval_s(p.max_time_s);  // none needed in between

  absl::StatusOr<v1::SimulationResult> run = RunSimulation(settle, options);
  if (!run.ok()) {
    return absl::Status(run.status().code(),
                        absl::StrCat("bed settling: ", run.status().message()));
  }
  const v1::StateSample& final = run->states(run->states_size() - 1);

  v1::Bed& bed = out.bed;
  *bed.mutable_spec() = spec;
  v1::Scene* s = bed.mutable_scene();
  *s = *placed;  // base's laws (not the settling law), walls, bonds, bead ids
  s->clear_domain();
  for (int i = 0; i < s->particles_size(); ++i) {
    v1::Particle* q = s->mutable_particles(i);
    *q->mutable_position_m() = final.particles(i).position_m();
    q->clear_velocity_m_s();
    q->clear_angular_velocity_rad_s();
  }
  const BedHeights h = MeasureBedHeights(*s);
  v1::BedFacts* f = bed.mutable_facts();
  f->set_particles(s->particles_size());
  f->set_bonds(s->bonds_size());
  f->set_beads(p.beads);
  f->set_height_max_m(h.max_m);
  f->set_height_p95_m(h.p95_m);
  f->set_settled(run->facts().stop_reason() == v1::STOP_REASON_SETTLED);
  f->set_settling_time_s(run->facts().model_time_s());
  f->set_settling_steps(run->facts().steps());
  double ke = 0.0;  // from the recorded final state, as the stop rule measured it
  {
    const double m = p.particle_mass_kg, r = p.bead.particle_radius_m;
    const double inertia = 0.4 * m * r * r;  // physics.md §1: I = 0.4 m r^2
    for (const v1::ParticleState& ps : final.particles()) {
      const v1::Vec3& v = ps.velocity_m_s();
      const v1::Vec3& w = ps.angular_velocity_rad_s();
      ke += 0.5 * m * (v.x() * v.x() + v.y() * v.y() + v.z() * v.z()) +
            0.5 * inertia * (w.x() * w.x() + w.y() * w.y() + w.z() * w.z());
    }
    ke /= std::max(1, final.particles_size());
  }
  f->set_kinetic_energy_per_particle_j(ke);
  f->set_threshold_j(p.threshold_j);
  f->set_time_step_s(dt);
  f->set_generation_height_m(p.generation_height_m);
  f->set_die_diameter_m(2.0 * p.die_radius_m);
  const double area = M_PI * p.die_radius_m * p.die_radius_m;
  f->set_bead_solid_fraction(
      h.max_m > 0.0 ? p.beads * M_PI / 6.0 * d_a * d_a * d_a / (area * h.max_m) : 0.0);
  out.settling = run->facts();
  out.wall_time_s = Seconds(start);
  return out;
}

}  // namespace bpmcal
