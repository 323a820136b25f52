#include "solver/scenario/bed_outputs.h"

#include <algorithm>
#include <limits>

namespace bpmcal::internal {

BeadTracker::BeadTracker(const SceneReader& sys, v1::SimulationResult* result) {
  const ParticleView pv = sys.Particles();
  std::uint32_t max_id = 0;
  for (std::size_t i = 0; i < pv.count; ++i) max_id = std::max(max_id, pv.agglomerate[i]);
  beads_ = pv.count > 0 ? max_id + 1 : 0;
  if (!enabled()) return;
  present_.assign(beads_, 0);
  for (std::size_t i = 0; i < pv.count; ++i) present_[pv.agglomerate[i]] = 1;
  Extents(sys, &initial_);
  for (double e : initial_) result->add_bead_initial_extent_m(e);
}

void BeadTracker::Extents(const SceneReader& sys, std::vector<double>* out) const {
  std::vector<double> lo(beads_, std::numeric_limits<double>::infinity());
  std::vector<double> hi(beads_, -std::numeric_limits<double>::infinity());
  const ParticleView pv = sys.Particles();
  const Vec3* x = pv.position;
  const double* r = pv.radius;
  const std::uint32_t* id = pv.agglomerate;
  for (std::size_t i = 0; i < pv.count; ++i) {
    lo[id[i]] = std::min(lo[id[i]], x[i].z - r[i]);
    hi[id[i]] = std::max(hi[id[i]], x[i].z + r[i]);
  }
  out->assign(beads_, 0.0);
  for (std::uint32_t k = 0; k < beads_; ++k) {
    if (present_[k]) (*out)[k] = hi[k] - lo[k];
  }
}

void BeadTracker::Sample(const SceneReader& sys, double displacement_m,
                         v1::SimulationResult* result) {
  if (!enabled()) return;
  std::vector<double> now;
  Extents(sys, &now);
  v1::BeadDeformationSample* s = result->add_beads();
  s->set_time_s(sys.time());
  s->set_displacement_m(displacement_m);
  double sum = 0.0, sum_strain = 0.0;
  double max = -std::numeric_limits<double>::infinity(), max_strain = max;
  std::uint32_t n = 0;
  for (std::uint32_t k = 0; k < beads_; ++k) {
    const double c = initial_[k] - now[k];
    s->add_compression_m(c);
    if (!present_[k]) continue;
    ++n;
    sum += c;
    max = std::max(max, c);
    const double strain = c / initial_[k];
    sum_strain += strain;
    max_strain = std::max(max_strain, strain);
  }
  s->set_mean_compression_m(sum / n);
  s->set_max_compression_m(max);
  s->set_mean_strain(sum_strain / n);
  s->set_max_strain(max_strain);
}

double DieWallForce(const SceneReader& sys) {
  double f = 0.0;
  for (std::size_t w = 0; w < sys.wall_count(); ++w) {
    if (sys.wall(w).kind == SpecWall::kCylinder) f -= sys.wall_force(w).z;
  }
  return f;
}

double KineticEnergyPerParticle(const SceneReader& sys) {
  const std::size_t n = sys.particle_count();
  return n > 0 ? sys.Energies().kinetic / static_cast<double>(n) : 0.0;
}

}  // namespace bpmcal::internal
