// Multi-bead scenes for the CUDA large-scene tests and benchmark: copies of one prepared bead
// (cuda_scenes.h's Compaction) on an nx × ny × nz grid between the compaction's two plates —
// the stand-in for a packed bed that issue 11 allows ("100 copies of the bead in a box").
// Header-only so that bench/cuda can use it too.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "solver/model/system_spec.h"
#include "tests/cuda/cuda_scenes.h"

namespace bpmcal::cuda_testing {

// Copy k = (iz ny + iy) nx + ix of `bead` is shifted by (ix, iy, iz) × (extent + gap) per axis,
// its particles and bonds appended in copy order (agglomerate id k); gap < 0 presses
// neighbouring copies into each other by |gap|. The bottom plate stays, the piston (wall
// `piston`, moving as in `bead`) keeps its gap above the top layer; the domain grows with the
// grid. `bead` is a Compaction's spec (run part set).
inline SystemSpec ReplicateBead(const SystemSpec& bead, int piston, int nx, int ny, int nz,
                                double gap) {
  const ParticleArrays& p = bead.particles;
  const std::size_t n = p.size(), nb = bead.bond_count();
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x = p.position[i];
    const double r = p.radius[i];
    lo = {std::min(lo.x, x.x - r), std::min(lo.y, x.y - r), std::min(lo.z, x.z - r)};
    hi = {std::max(hi.x, x.x + r), std::max(hi.y, x.y + r), std::max(hi.z, x.z + r)};
  }
  const Vec3 pitch = hi - lo + Vec3{gap, gap, gap};
  SystemSpec out = bead;
  out.particles.Resize(0);
  out.bonds = {};
  ParticleArrays& q = out.particles;
  for (int iz = 0; iz < nz; ++iz) {
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        const std::uint32_t k = static_cast<std::uint32_t>((iz * ny + iy) * nx + ix);
        const Vec3 shift{ix * pitch.x, iy * pitch.y, iz * pitch.z};
        const std::uint32_t base = static_cast<std::uint32_t>(q.size());
        for (std::size_t i = 0; i < n; ++i) {
          q.position.push_back(p.position[i] + shift);
          q.velocity.push_back(p.velocity[i]);
          q.spin.push_back(p.spin[i]);
          q.radius.push_back(p.radius[i]);
          q.mass.push_back(p.mass[i]);
          q.inv_mass.push_back(p.inv_mass[i]);
          q.inv_inertia.push_back(p.inv_inertia[i]);
          q.material.push_back(p.material[i]);
          q.agglomerate.push_back(k);
          q.motion.push_back(p.motion[i]);
          q.prescribed_velocity.push_back(p.prescribed_velocity[i]);
          q.prescribed_spin.push_back(p.prescribed_spin[i]);
          q.external_force.push_back(p.external_force[i]);
          q.external_moment.push_back(p.external_moment[i]);
        }
        for (std::size_t b = 0; b < nb; ++b) {
          out.bonds.i.push_back(base + bead.bonds.i[b]);
          out.bonds.j.push_back(base + bead.bonds.j[b]);
          out.bonds.shape.push_back(bead.bonds.shape[b]);
          out.bonds.axis0.push_back(bead.bonds.axis0[b]);
        }
      }
    }
  }
  const Vec3 grow{(nx - 1) * pitch.x, (ny - 1) * pitch.y, (nz - 1) * pitch.z};
  out.walls[piston].point.z += grow.z;
  out.domain_max = out.domain_max + grow;
  return out;
}

}  // namespace bpmcal::cuda_testing
