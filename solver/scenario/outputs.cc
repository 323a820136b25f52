#include "solver/scenario/outputs.h"

#include <algorithm>
#include <cmath>

#include "solver/model/integrator.h"

namespace bpmcal::internal {

std::vector<double> HistogramEdges(const v1::BondHistogram& h, const BondParams& law) {
  const std::uint32_t bins = h.bins() > 0 ? h.bins() : 40;
  double lo = h.min_pa(), hi = h.max_pa();
  if (lo == 0.0 && hi == 0.0) {
    const double eps = law.law.yield_strain > 0.0 ? law.law.yield_strain : 0.1;
    hi = 2.0 * law.youngs_modulus * eps;
    lo = -hi;
    if (!(hi > lo)) hi = 1.0, lo = -1.0;
  }
  std::vector<double> edges(bins + 1);
  for (std::uint32_t k = 0; k <= bins; ++k) edges[k] = lo + (hi - lo) * k / bins;
  return edges;
}

void AddBondSample(const SceneReader& sys, const std::vector<double>& edges, double displacement_m,
                   v1::SimulationResult* result) {
  v1::BondStatsSample* s = result->add_bond_stats();
  s->set_time_s(sys.time());
  s->set_displacement_m(displacement_m);
  const BondStatistics st = sys.BondStats(edges);
  s->set_intact(st.count[kBondIntact]);
  s->set_quasi_broken_compression(st.count[kBondQuasiBrokenCompression]);
  s->set_quasi_broken_tension(st.count[kBondQuasiBrokenTension]);
  s->set_removed(st.count[kBondRemoved]);
  for (std::uint32_t v : st.histogram) s->add_stress_histogram(v);
}

namespace {
void SetVec(const Vec3& a, v1::Vec3* out) {
  out->set_x(a.x);
  out->set_y(a.y);
  out->set_z(a.z);
}
}  // namespace

void AddStateSample(const SceneReader& sys, const v1::DynamicRun& dyn,
                    v1::SimulationResult* result) {
  v1::StateSample* s = result->add_states();
  s->set_time_s(sys.time());
  const ParticleView pv = sys.Particles();
  const Vec3 g = sys.gravity();
  const double dt = sys.time_step();
  auto add = [&](std::uint32_t i) {
    v1::ParticleState* p = s->add_particles();
    p->set_index(i);
    SetVec(pv.position[i], p->mutable_position_m());
    // Synchronised with the positions (the integrator holds v, ω at t − Δt/2).
    SetVec(SynchronizedVelocity(pv.motion[i], pv.velocity[i], pv.force[i], pv.inv_mass[i], g, dt),
           p->mutable_velocity_m_s());
    SetVec(SynchronizedSpin(pv.motion[i], pv.spin[i], pv.moment[i], pv.inv_inertia[i], dt),
           p->mutable_angular_velocity_rad_s());
    SetVec(pv.force[i], p->mutable_force_n());
    SetVec(pv.moment[i], p->mutable_moment_n_m());
  };
  if (dyn.particles_size() == 0) {
    for (std::uint32_t i = 0; i < sys.particle_count(); ++i) add(i);
  } else {
    for (std::uint32_t i : dyn.particles()) add(i);
  }
  for (std::size_t w = 0; w < sys.wall_count(); ++w) {
    v1::WallForce* wf = s->add_walls();
    wf->set_name(sys.wall(w).name);
    SetVec(sys.wall_force(w), wf->mutable_force_n());
  }
  if (dyn.record_bonds()) {
    std::vector<BondRecord> bonds;
    sys.ReadBonds(&bonds);
    for (std::size_t b = 0; b < bonds.size(); ++b) {
      const BondRecord& r = bonds[b];
      v1::BondSample* o = s->add_bonds();
      o->set_index(static_cast<std::uint32_t>(b));
      o->set_i(r.i);
      o->set_j(r.j);
      o->set_state(static_cast<v1::BondState>(r.state));
      SetVec(r.force_i, o->mutable_force_n());
      SetVec(r.moment_i, o->mutable_moment_i_n_m());
      SetVec(r.moment_j, o->mutable_moment_j_n_m());
      o->set_normal_strain(r.normal_strain);
      o->set_normal_stress_pa(r.normal_stress_pa);
    }
  }
  if (dyn.record_contacts()) {
    std::vector<ContactRecord> contacts;
    sys.ReadContacts(&contacts);
    for (const ContactRecord& r : contacts) {
      v1::ContactSample* o = s->add_contacts();
      o->set_i(r.i);
      o->set_j(r.j);
      if (r.wall >= 0) o->set_wall(sys.wall(r.wall).name);
      SetVec(r.normal, o->mutable_normal());
      o->set_overlap_m(r.overlap_m);
      SetVec(r.normal_force, o->mutable_normal_force_n());
      SetVec(r.tangential_force, o->mutable_tangential_force_n());
    }
  }
}

void CurveRecorder::Offer(const v1::CurvePoint& p, bool force, v1::SimulationResult* result) {
  // Samples sit on the grid k × increment; the relative slack 1e-6 absorbs the rounding of
  // v_p (t − t_c), so a point due exactly on a grid line is not pushed to the next step.
  if (!force && p.displacement_m() < next_ - 1e-6 * increment_) return;
  if (static_cast<std::uint32_t>(result->curve_size()) >= max_points_) {
    // Thin: keep points 0, 2, 4, ... and double the increment.
    auto* curve = result->mutable_curve();
    int w = 0;
    for (int r = 0; r < curve->size(); r += 2) curve->SwapElements(w++, r);
    while (curve->size() > w) curve->RemoveLast();
    increment_ *= 2.0;
  }
  *result->add_curve() = p;
  next_ = (std::floor(p.displacement_m() / increment_ + 1e-6) + 1.0) * increment_;
}

}  // namespace bpmcal::internal
