#include "solver/scenario/observer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/model/integrator.h"

namespace bpmcal::internal {
namespace {

// The first step n in (s, limit] at which the monotone predicate pred(n) holds, `limit` when it
// holds nowhere before; `estimate` is a guess within a few steps (a closed form of the same
// inequality), so both loops run a few times only.
template <class Pred>
std::uint64_t FirstStep(std::uint64_t s, std::uint64_t limit, double estimate, Pred pred) {
  std::uint64_t n = limit;
  if (estimate < static_cast<double>(limit)) {
    n = estimate > static_cast<double>(s + 1) ? static_cast<std::uint64_t>(estimate) : s + 1;
  }
  while (n > s + 1 && pred(n - 1)) --n;
  while (n < limit && !pred(n)) ++n;
  return n;
}

}  // namespace

RunObserver::RunObserver(const v1::SimulationSpec& spec, const RunSetup& run,
                         const RunOptions& options, v1::SimulationResult* result)
    : sc_(spec.scenario()),
      run_(run),
      options_(options),
      result_(result),
      curve_(run.sample_displacement_m, run.max_curve_points) {
  for (double e : run.histogram_edges_pa) result_->add_histogram_edges_pa(e);
  if (sc_.has_compaction() && run.height_m > 0.0) {
    quasi_.emplace(run.scene, sc_.compaction(), run.height_m, sc_.speed_up());
  }
  end_time_ = sc_.has_dynamic() ? sc_.dynamic().end_time_s() : 0.0;
  // Model-time rules compare with a slack of 1e-6 Δt: t = n Δt is rounded, and "the first step
  // with t >= T" must not slip by one step because n Δt came out 1 ulp below T.
  t_slack_ = 1e-6 * run.system.time_step_s;
  if (sc_.has_dynamic()) {
    const double every_s = sc_.dynamic().settle().check_interval_s();
    settle_every_ = every_s > 0.0
                        ? std::max<std::uint64_t>(
                              1, static_cast<std::uint64_t>(every_s / run.system.time_step_s))
                        : 100;
  }
}

double RunObserver::PistonForce(const SceneReader& sys) const {
  return run_.piston >= 0 ? sys.wall_force(run_.piston).z : 0.0;
}

double RunObserver::DisplacementAt(double t) const {
  return first_contact_ >= 0.0 ? std::max(0.0, run_.piston_velocity_m_s * (t - first_contact_))
                               : 0.0;
}

double RunObserver::displacement(const SceneReader& sys) const {
  return DisplacementAt(sys.time());
}

void RunObserver::Offer(const SceneReader& sys, bool force) {
  v1::CurvePoint p;
  p.set_time_s(sys.time());
  p.set_displacement_m(displacement(sys));
  p.set_piston_force_n(PistonForce(sys));
  p.set_bottom_force_n(run_.bottom >= 0 ? -sys.wall_force(run_.bottom).z : 0.0);
  if (run_.height_m > 0.0) p.set_strain(p.displacement_m() / run_.height_m);
  if (run_.die_area_m2 > 0.0) p.set_stress_pa(p.piston_force_n() / run_.die_area_m2);
  p.set_die_wall_force_n(DieWallForce(sys));
  curve_.Offer(p, force, result_);
  if (quasi_ && result_->curve_size() > 0 && (result_->curve_size() != quasi_seen_ || force)) {
    quasi_->Sample(sys, result_->curve(result_->curve_size() - 1),
                   sys.WallPoint(run_.piston).z - sys.WallPoint(run_.bottom).z);
  }
  quasi_seen_ = result_->curve_size();
}

void RunObserver::TakeSnapshot(const SceneReader& sys, bool final) {
  snap_ij_.clear();
  snap_state_.clear();
  snap_stress_.clear();
  sys.ReadBonds(&bonds_);
  for (const BondRecord& b : bonds_) {
    if (b.state == kBondRemoved) continue;
    snap_ij_.push_back(b.i);
    snap_ij_.push_back(b.j);
    snap_state_.push_back(b.state);
    snap_stress_.push_back(b.normal_stress_pa);
  }
  const ParticleView pv = sys.Particles();
  Snapshot s;
  s.step = sys.steps();
  s.time_s = sys.time();
  s.particle_count = pv.count;
  s.position_xyz = &pv.position[0].x;  // Vec3 is 3 packed doubles
  // Velocities synchronised with the positions, like the state samples (outputs.h).
  snap_v_.resize(pv.count);
  const Vec3 g = sys.gravity();
  for (std::size_t i = 0; i < pv.count; ++i) {
    snap_v_[i] = SynchronizedVelocity(pv.motion[i], pv.velocity[i], pv.force[i], pv.inv_mass[i], g,
                                      sys.time_step());
  }
  s.velocity_xyz = &snap_v_[0].x;
  s.force_xyz = &pv.force[0].x;
  s.radius = pv.radius;
  s.agglomerate = pv.agglomerate;
  s.bond_count = snap_state_.size();
  s.bond_ij = snap_ij_.data();
  s.bond_state = snap_state_.data();
  s.bond_normal_stress_pa = snap_stress_.data();
  for (std::size_t w = 0; w < sys.wall_count(); ++w) {
    const SpecWall& cw = sys.wall(w);
    const Vec3 at = sys.WallPoint(w);
    SnapshotWall sw;
    sw.cylinder = cw.kind == SpecWall::kCylinder;
    sw.point_m[0] = at.x, sw.point_m[1] = at.y, sw.point_m[2] = at.z;
    sw.normal[0] = cw.normal.x, sw.normal[1] = cw.normal.y, sw.normal[2] = cw.normal.z;
    sw.radius_m = cw.radius;
    s.walls.push_back(sw);
  }
  s.final = final;
  last_snapshot_step_ = sys.steps();
  options_.on_snapshot(s);
}

v1::StopReason RunObserver::Observe(const SceneReader& sys) {
  const double t = sys.time() + t_slack_;
  const v1::StopRules& stop = sc_.stop();
  if (!beads_) beads_.emplace(sys, result_);  // beds: per-bead compression (bed_outputs.h)
  if (sc_.has_compaction()) {
    if (first_contact_ < 0.0 && PistonForce(sys) > run_.trigger_force_n) {
      first_contact_ = sys.time();
    }
    if (first_contact_ >= 0.0) Offer(sys, false);
  }
  if (t >= next_bond_) {
    AddBondSample(sys, run_.histogram_edges_pa, displacement(sys), result_);
    beads_->Sample(sys, displacement(sys), result_);
    next_bond_ = sys.time() + run_.bond_interval_s;
  }
  if (options_.on_snapshot && run_.vtk_interval_s > 0.0 && t >= next_vtk_) {
    TakeSnapshot(sys, false);
    next_vtk_ = sys.time() + run_.vtk_interval_s;
  }
  if (sc_.has_dynamic()) {
    const auto& times = sc_.dynamic().output_times_s();
    while (next_state_ < times.size() && t >= times[next_state_]) {
      AddStateSample(sys, sc_.dynamic(), result_);
      ++next_state_;
    }
    if (t >= end_time_) return v1::STOP_REASON_TIME;
    const v1::Settle& settle = sc_.dynamic().settle();
    if (settle.kinetic_energy_per_particle_j() > 0.0 && t >= settle.min_time_s() &&
        sys.steps() % settle_every_ == 0 &&
        KineticEnergyPerParticle(sys) < settle.kinetic_energy_per_particle_j()) {
      return v1::STOP_REASON_SETTLED;
    }
  }
  if (sc_.has_compaction()) {
    if (stop.max_force_n() > 0.0 && PistonForce(sys) >= stop.max_force_n()) {
      return v1::STOP_REASON_FORCE;
    }
    const double disp = displacement(sys);
    if (stop.max_displacement_m() > 0.0 && disp >= stop.max_displacement_m()) {
      return v1::STOP_REASON_DISPLACEMENT;
    }
    if (stop.max_strain() > 0.0 && run_.height_m > 0.0 &&
        disp / run_.height_m >= stop.max_strain()) {
      return v1::STOP_REASON_STRAIN;
    }
  }
  if (stop.max_time_s() > 0.0 && t >= stop.max_time_s()) return v1::STOP_REASON_TIME;
  return v1::STOP_REASON_UNSPECIFIED;
}

AdvanceRequest RunObserver::Next(const SceneReader& sys) const {
  const std::uint64_t s = sys.steps();
  const double dt = sys.time_step();
  const std::uint64_t every = run_.progress_every_steps;
  std::uint64_t next = (s / every + 1) * every;  // the progress step bounds every request
  // t(n) = n Δt exactly as the backends compute it (backend.h).
  auto time_of = [dt](std::uint64_t n) { return static_cast<double>(n) * dt; };
  auto at_time = [&](double target) {  // first n with t(n) + slack >= target
    next =
        std::min(next, FirstStep(s, next, std::ceil((target - t_slack_) / dt),
                                 [&](std::uint64_t n) { return time_of(n) + t_slack_ >= target; }));
  };
  const v1::StopRules& stop = sc_.stop();
  at_time(next_bond_);
  if (options_.on_snapshot && run_.vtk_interval_s > 0.0) at_time(next_vtk_);
  if (sc_.has_dynamic()) {
    const auto& times = sc_.dynamic().output_times_s();
    if (next_state_ < times.size()) at_time(times[next_state_]);
    at_time(end_time_);
    // Settling is checked at multiples of settle_every_ only (as the step loop always did).
    if (sc_.dynamic().settle().kinetic_energy_per_particle_j() > 0.0) {
      next = std::min(next, (s / settle_every_ + 1) * settle_every_);
    }
  }
  if (stop.max_time_s() > 0.0) at_time(stop.max_time_s());
  if (sc_.has_compaction() && first_contact_ >= 0.0) {
    const double v = run_.piston_velocity_m_s;
    // First n whose displacement satisfies `reached` (monotone: v_p > 0), estimated at d_target.
    auto at_disp = [&](double d_target, auto reached) {
      const double estimate = std::ceil((first_contact_ + d_target / v) / dt);
      next = std::min(next, FirstStep(s, next, estimate, [&](std::uint64_t n) {
                        return reached(DisplacementAt(time_of(n)));
                      }));
    };
    at_disp(curve_.next_displacement(), [&](double d) { return curve_.Due(d); });
    if (stop.max_displacement_m() > 0.0) {
      at_disp(stop.max_displacement_m(), [&](double d) { return d >= stop.max_displacement_m(); });
    }
    if (stop.max_strain() > 0.0 && run_.height_m > 0.0) {
      at_disp(stop.max_strain() * run_.height_m,
              [&](double d) { return d / run_.height_m >= stop.max_strain(); });
    }
  }
  AdvanceRequest req;
  req.max_steps = next - s;
  if (sc_.has_compaction()) {
    // Strict "> trigger" as ">= the next double above it".
    if (first_contact_ < 0.0) {
      req.watches.push_back(
          {static_cast<std::uint32_t>(run_.piston), 2, 1.0,
           std::nextafter(run_.trigger_force_n, std::numeric_limits<double>::infinity())});
    }
    if (stop.max_force_n() > 0.0) {
      req.watches.push_back({static_cast<std::uint32_t>(run_.piston), 2, 1.0, stop.max_force_n()});
    }
  }
  return req;
}

void RunObserver::Finish(const SceneReader& sys) {
  if (sc_.has_compaction() && first_contact_ >= 0.0) {
    const auto& c = result_->curve();
    if (c.empty() || c[c.size() - 1].time_s() != sys.time()) Offer(sys, true);
  }
  if (options_.on_snapshot && run_.vtk_interval_s > 0.0 && last_snapshot_step_ != sys.steps()) {
    TakeSnapshot(sys, true);
  }
  const auto& bs = result_->bond_stats();
  if (bs.empty() || bs[bs.size() - 1].time_s() != sys.time()) {
    AddBondSample(sys, run_.histogram_edges_pa, displacement(sys), result_);
    if (beads_) beads_->Sample(sys, displacement(sys), result_);
  }
  if (sc_.has_dynamic() && sc_.dynamic().record_final_state()) {
    const auto& st = result_->states();
    if (st.empty() || st[st.size() - 1].time_s() != sys.time())
      AddStateSample(sys, sc_.dynamic(), result_);
  }
  if (quasi_) *result_->mutable_quasi_static() = quasi_->Report();
}

RunProgress RunObserver::Progress(const SceneReader& sys) const {
  const v1::StopRules& stop = sc_.stop();
  const double disp = displacement(sys);
  double f = 0.0;
  if (end_time_ > 0.0) f = std::max(f, sys.time() / end_time_);
  if (stop.max_time_s() > 0.0) f = std::max(f, sys.time() / stop.max_time_s());
  if (stop.max_force_n() > 0.0) f = std::max(f, PistonForce(sys) / stop.max_force_n());
  if (stop.max_displacement_m() > 0.0) f = std::max(f, disp / stop.max_displacement_m());
  if (stop.max_strain() > 0.0 && run_.height_m > 0.0) {
    f = std::max(f, disp / run_.height_m / stop.max_strain());
  }
  RunProgress p;
  p.steps = sys.steps();
  p.model_time_s = sys.time();
  p.fraction = std::clamp(f, 0.0, 1.0);
  p.piston_force_n = PistonForce(sys);
  p.displacement_m = disp;
  return p;
}

}  // namespace bpmcal::internal
