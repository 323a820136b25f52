// The explicit time step of a particle, written once for both backends (physics.md §2.3, §2.6).
// Host/device (BPMCAL_HD), no allocation, no std::.
//
// Symplectic (semi-implicit) Euler, i.e. leapfrog in kick–drift form with velocities at half
// steps: v ← v + (F/m + g) Δt, ω ← ω + (M/I) Δt, x ← x + v Δt, where F, M were evaluated at the
// current x (with the half-step v and ω). Spheres: I = (2/5) m r² is isotropic and no orientation
// is needed. After a step, x is at t while v and ω are at t − Δt/2 (SynchronizedVelocity gives
// v at t). The motion flags of physics.md §2.6 (ParticleMotionFlags, system_spec.h) act here.
#pragma once

#include <cstdint>

#include "solver/model/hd.h"
#include "solver/model/system_spec_flags.h"
#include "solver/model/vec3.h"

namespace bpmcal {

// Adds a constant external load to the particle's summed interaction loads when its flags
// carry kMotionExternalLoad (only then, so a free particle's sum keeps its bits).
BPMCAL_HD BPMCAL_INLINE void AddExternalLoad(std::uint8_t motion, Vec3 f_ext, Vec3 m_ext, Vec3* f,
                                             Vec3* m) {
  if (motion & kMotionExternalLoad) {
    *f += f_ext;
    *m += m_ext;
  }
}

// One kick–drift step of one particle with loads f [N], m [N m] (external load included),
// gravity g [m/s²], Δt [s]. Fixed: x, v, ω unchanged (v = ω = 0 from the start). Prescribed
// velocity / spin: v (ω) set to the prescribed value, x follows v.
BPMCAL_HD BPMCAL_INLINE void KickDrift(std::uint8_t motion, Vec3 f, Vec3 m, double inv_mass,
                                       double inv_inertia, Vec3 g, double dt, Vec3 v_prescribed,
                                       Vec3 w_prescribed, Vec3* x, Vec3* v, Vec3* w) {
  if (motion & kMotionFixed) return;
  if (motion & kMotionPrescribedVelocity) {
    *v = v_prescribed;
  } else {
    *v += dt * (inv_mass * f + g);
  }
  if (motion & kMotionPrescribedSpin) {
    *w = w_prescribed;
  } else {
    *w += (dt * inv_inertia) * m;
  }
  *x += dt * *v;
}

// Velocity at the instant of the positions (t) from the half-step velocity v(t − Δt/2) held by
// the integrator and the loads at t: v(t) = v(t − Δt/2) + (F/m + g) Δt/2 (the kick split in
// two halves, exact for the leapfrog). Fixed or prescribed particles: v itself.
BPMCAL_HD BPMCAL_INLINE Vec3 SynchronizedVelocity(std::uint8_t motion, Vec3 v_half, Vec3 f,
                                                  double inv_mass, Vec3 g, double dt) {
  if (motion & (kMotionFixed | kMotionPrescribedVelocity)) return v_half;
  return v_half + (0.5 * dt) * (inv_mass * f + g);
}

// Same for the spin: ω(t) = ω(t − Δt/2) + (M/I) Δt/2.
BPMCAL_HD BPMCAL_INLINE Vec3 SynchronizedSpin(std::uint8_t motion, Vec3 w_half, Vec3 m,
                                              double inv_inertia, double dt) {
  if (motion & (kMotionFixed | kMotionPrescribedSpin)) return w_half;
  return w_half + (0.5 * dt * inv_inertia) * m;
}

// True when the state is not finite or the centre x lies outside [lo, hi] (a divergence).
BPMCAL_HD BPMCAL_INLINE bool Diverged(Vec3 x, Vec3 v, Vec3 w, Vec3 lo, Vec3 hi) {
  const double sum = x.x + x.y + x.z + v.x + v.y + v.z + w.x + w.y + w.z;
  // sum − sum is NaN for an infinite or NaN sum (no isfinite: the same test on host and device).
  return !(sum - sum == 0.0) || x.x < lo.x || x.y < lo.y || x.z < lo.z || x.x > hi.x ||
         x.y > hi.y || x.z > hi.z;
}

}  // namespace bpmcal
