// The parameters of a scene's AgglomerateSpec resolved to numbers: scene.proto's defaults
// applied once, every bound checked, and the particle count the spec implies (physics.md §1:
// N = round(φ (D_a / 2r)³)). Shared by the validator (which must stay cheap: it never packs)
// and by solver/structure/agglomerate.cc (which packs with exactly these numbers).
#pragma once

#include <cstdint>

#include "absl/status/statusor.h"
#include "bpmcal/v1/scene.pb.h"

namespace bpmcal {

// Defaults of scene.proto's AgglomerateSpec comments (the paper's bead, physics.md §1).
inline constexpr double kDefaultAgglomerateDiameterM = 3.28e-3;
inline constexpr double kDefaultAgglomerateParticleRadiusM = 152.5e-6;
inline constexpr double kDefaultAgglomerateSolidFraction = 0.555;
inline constexpr double kDefaultAgglomerateToleranceM = 1e-7;
inline constexpr std::uint32_t kDefaultAgglomerateMaxIterations = 100000;
inline constexpr double kDefaultBondGapMinM = -1e-7;
inline constexpr double kDefaultBondGapMaxM = 5e-5;
inline constexpr double kDefaultAgglomerateBondRadiusM = 122.5e-6;
// Densest packing of equal spheres (Kepler, FCC): π / sqrt(18). A random packing stays well
// below (random close packing ~0.64, less in a small container), so requests at or above this
// can never converge and are refused up front.
inline constexpr double kMaxSolidFraction = 0.7405;
// Largest agglomerate generated. Packing costs O(N) per sweep and up to max_iterations sweeps;
// 858k particles took 35 s on the dev VM (issue 7), so 200k keeps one generation near 10 s. A
// packed bed of the paper is ~10^5 particles. The resource limits (limits.h) use the same bound.
inline constexpr std::uint32_t kMaxAgglomerateParticles = 200'000;

struct AgglomerateParams {
  double diameter_m = 0.0;         // D_a, m
  double particle_radius_m = 0.0;  // r, m
  std::uint32_t count = 0;         // N particles
  std::uint64_t seed = 0;
  double overlap_tolerance_m = 0.0;  // packing stops when the largest overlap is below, m
  std::uint32_t max_iterations = 0;
  double gap_min_m = 0.0;  // pairs whose surface gap is in [gap_min_m, gap_max_m] are bonded, m
  double gap_max_m = 0.0;
  double bond_radius_m = 0.0;  // r_b, m
  double center_m[3] = {0.0, 0.0, 0.0};
};

// The particle count `spec` implies, defaults applied: particle_count, or round(φ (D_a / 2r)³)
// (physics.md §1) for a solid fraction φ (set, or the default). No bound is checked: a NaN, a
// negative or a huge value is returned as computed (0 when diameter or radius is not > 0), so
// callers that only estimate (limits.h) can compare it with their limits. Pure; O(1).
double ImpliedAgglomerateCount(const v1::AgglomerateSpec& spec);

// Resolves `spec` (0 / unset fields take the defaults above). INVALID_ARGUMENT naming the field,
// e.g. "scene.agglomerate.particle_radius_m: must be > 0 and < diameter_m/2", for a bad value
// or a particle count outside [1, kMaxAgglomerateParticles]. Cost O(1); thread-safe.
absl::StatusOr<AgglomerateParams> ResolveAgglomerate(const v1::AgglomerateSpec& spec);

}  // namespace bpmcal
