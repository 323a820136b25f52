// Defaults and bounds of scene.proto's AgglomerateSpec (the paper's bead, physics.md §1),
// shared by the generator (solver/structure/agglomerate.cc) and the resource limits
// (solver/scenario/limits.cc), which must agree on how many particles a spec implies.
// Header-only, no dependencies.
#pragma once

#include <cmath>
#include <cstdint>

namespace bpmcal {

inline constexpr double kAgglomerateDefaultDiameterM = 3.28e-3;
inline constexpr double kAgglomerateDefaultParticleRadiusM = 152.5e-6;
inline constexpr double kAgglomerateDefaultSolidFraction = 0.555;
// Largest agglomerate generated: packing costs O(N) per sweep and up to max_iterations sweeps;
// 858k particles took 35 s on the dev VM, so 200k keeps one generation near 10 s. A packed
// bed of the paper is ~10^5 particles.
inline constexpr std::uint64_t kMaxAgglomerateParticles = 200'000;

// physics.md §1: N = round(phi (D_a / 2r)^3) particles for a solid fraction phi.
inline double AgglomerateCountFromFraction(double phi, double diameter_m, double radius_m) {
  return std::round(phi * std::pow(diameter_m / (2.0 * radius_m), 3));
}

}  // namespace bpmcal
