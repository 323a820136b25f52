#include "solver/structure/stats.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "solver/structure/bonds.h"

namespace bpmcal {
namespace {

v1::StructureStats Stats(const v1::Scene& scene, double envelope_radius_m) {
  v1::StructureStats stats;
  const int n = scene.particles_size();
  stats.set_particles(n);
  stats.set_bonds(scene.bonds_size());
  stats.set_packing_converged(true);
  if (n == 0) return stats;
  std::vector<Vec3> x(n);
  std::vector<double> r(n);
  double volume = 0.0;
  for (int k = 0; k < n; ++k) {
    const auto& p = scene.particles(k);
    x[k] = {p.position_m().x(), p.position_m().y(), p.position_m().z()};
    r[k] = p.radius_m();
    volume += 4.0 / 3.0 * std::numbers::pi * r[k] * r[k] * r[k];
  }
  if (envelope_radius_m > 0.0) {  // a generated agglomerate's envelope sphere
    stats.set_solid_fraction(volume /
                             (4.0 / 3.0 * std::numbers::pi * std::pow(envelope_radius_m, 3)));
  }
  stats.set_mean_coordination(2.0 * scene.bonds_size() / n);
  stats.set_max_overlap_m(std::max(0.0, LargestOverlap(x, r)));
  return stats;
}

}  // namespace

v1::StructureStats StatsOfParticles(const v1::Scene& scene) { return Stats(scene, 0.0); }

v1::StructureStats StatsOfParticles(const v1::Scene& scene, double envelope_radius_m) {
  return Stats(scene, envelope_radius_m);
}

}  // namespace bpmcal
