// Force-biased packing of monodisperse spheres inside a spherical envelope (physics.md §1).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "solver/model/vec3.h"

namespace bpmcal {

struct PackingParams {
  Vec3 center_m{};                 // envelope centre
  double envelope_radius_m = 0.0;  // R = D_a / 2, > particle_radius_m
  double particle_radius_m = 0.0;  // r > 0
  std::uint32_t count = 0;         // N >= 1
  std::uint64_t seed = 0;
  double overlap_tolerance_m = 1e-7;  // converged when every pair overlaps less than this
  std::uint32_t max_iterations = 100000;
  // Optional, called on the calling thread every kPackingPollSweeps sweeps (and before the
  // first): `cancelled` returning true stops the packing (PackingResult::cancelled);
  // `on_sweep` gets the sweeps done so far and the current largest overlap [m].
  std::function<bool()> cancelled;
  std::function<void(std::uint32_t sweeps, double max_overlap_m)> on_sweep;
};

// How often PackSpheresInSphere polls cancelled / reports on_sweep: one sweep is O(N), so a
// cancel waits for at most 16 sweeps of the largest allowed packing, not for all of them.
inline constexpr std::uint32_t kPackingPollSweeps = 16;

struct PackingResult {
  std::vector<Vec3> positions_m;  // N centres, all within R - r of the centre (up to rounding)
  double max_overlap_m = 0.0;     // largest r_i + r_j - |x_i - x_j| over all pairs (>= 0)
  std::uint32_t iterations = 0;   // relaxation sweeps done
  bool converged = false;         // false: stopped by max_iterations (or cancelled)
  bool cancelled = false;         // params.cancelled() returned true; positions are partial
};

// Algorithm: N centres uniformly at random in the ball of radius R - r (rejection sampling from
// the cube, Xoshiro256 seeded with `seed`); then sweeps until the largest overlap is below the
// tolerance or max_iterations sweeps are done. One sweep finds the overlapping pairs with a
// CellGrid, moves both spheres of each pair apart along their centre line by half the overlap
// times an over-relaxation factor (2, see packing.cc) — displacements of one sweep are summed and
// applied together, so the result does not depend on the visiting order — then projects every
// centre that left the ball back onto its surface.
//
// Contract: the caller validates params (r > 0, R > r, N >= 1, tolerance > 0); on a spec that is
// too dense to pack the routine still returns after max_iterations with converged = false.
// Cost: O(N) per sweep. Deterministic: same params -> same bits. Thread-safe.
PackingResult PackSpheresInSphere(const PackingParams& params);

}  // namespace bpmcal
