// INTERIM (until the shared solver/model/ functions of the backend seam land): the CPU
// backend's kick–drift, wall overlap and bonded-contact rule, as device functions with the
// same operations in the same order (backend/cpu/system.cc Step, neighbors.cc WallOverlap,
// system.cc ContactBlocked). To be replaced by the solver/model/ functions, not kept.
#pragma once

#include <cmath>

#include "solver/model/aerogel_law.h"
#include "solver/model/hd.h"
#include "solver/model/vec3.h"

namespace bpmcal::cuda {

// Symplectic Euler in kick–drift form (physics.md §2.3): v += (F/m + g) Δt, ω += (M/I) Δt,
// x += v Δt.
BPMCAL_HD BPMCAL_INLINE void KickDrift(double dt, double inv_mass, double inv_inertia, Vec3 g,
                                       Vec3 f, Vec3 m, Vec3* x, Vec3* v, Vec3* w) {
  *v += dt * (inv_mass * f + g);
  *w += (dt * inv_inertia) * m;
  *x += dt * *v;
}

// Overlap [m] of a particle (centre x, radius r) with a plane (kind 0: point p, unit normal n;
// two-sided: either face) or the inside of a vertical cylinder (kind 1: axis through p,
// radius R); *normal gets the contact normal towards the particle.
BPMCAL_HD BPMCAL_INLINE double WallOverlap(unsigned kind, Vec3 p, Vec3 n, double radius,
                                           bool two_sided, Vec3 x, double r, Vec3* normal) {
  if (kind == 0) {
    const double h = Dot(x - p, n);
    if (two_sided && h < 0.0) {
      *normal = -n;
      return r + h;
    }
    *normal = n;
    return r - h;
  }
  const double dx = x.x - p.x, dy = x.y - p.y;
  const double rho = sqrt(dx * dx + dy * dy);
  *normal = rho > 0.0 ? Vec3{-dx / rho, -dy / rho, 0.0} : Vec3{1.0, 0.0, 0.0};
  return r + rho - radius;
}

// True if a bond in `state` suppresses the contact of its pair under rule (BondedContactRule:
// 0 after_yield, 1 never, 2 always).
BPMCAL_HD BPMCAL_INLINE bool BondedContactBlocks(unsigned rule, double state) {
  if (rule == 0) return state == static_cast<double>(kBondIntact);
  if (rule == 1) return state != static_cast<double>(kBondRemoved);
  return false;
}

}  // namespace bpmcal::cuda
