// Per-particle flags of a SystemSpec (system_spec.h) that device code reads: plain enum,
// host/device safe.
#pragma once

#include <cstdint>

namespace bpmcal {

// Per-particle motion and load flags (physics.md §2.6), a bit set.
enum ParticleMotionFlags : std::uint8_t {
  kMotionFree = 0,
  // Held at its initial position with v = ω = 0 (a support, a clamp). Its loads are still
  // computed (a reaction force is readable) but never integrated.
  kMotionFixed = 1,
  // v held at prescribed_velocity every step; x follows it (x ← x + v Δt).
  kMotionPrescribedVelocity = 2,
  // ω held at prescribed_spin every step.
  kMotionPrescribedSpin = 4,
  // external_force / external_moment are added to the particle's loads every step (constant).
  kMotionExternalLoad = 8,
};

}  // namespace bpmcal
