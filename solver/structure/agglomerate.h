// Expansion of a scene's AgglomerateSpec into explicit particles and bonds (physics.md §1).
#pragma once

#include <cstdint>
#include <functional>

#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scene.pb.h"

namespace bpmcal {

// Returns the scene to simulate.
//
// - scene.agglomerate set: requires scene.particles and scene.bonds to be empty. Packs the
//   agglomerate (force-biased packing in a sphere, packing.h) and bonds every pair whose
//   surface gap lies in [bond_gap_min_m, bond_gap_max_m] (bonds.h). Unset/zero spec fields take
//   the defaults documented in scene.proto (D 3.28 mm, r 152.5 µm, φ 0.555 when neither
//   particle_count nor solid_fraction is set, tolerance 0.1 µm, 100000 iterations, gaps
//   [-0.1 µm, 50 µm], bond radius 122.5 µm, centre at the origin). Generated particles use
//   material 0 and agglomerate 0, zero velocity and spin; bonds get radius_m = bond radius and
//   initial_length_m = the centre distance. The returned scene has `agglomerate` cleared;
//   everything else is copied unchanged.
// - scene.agglomerate unset: returns the scene unchanged.
//
// `stats` (may be null) receives counts, mean coordination (2 bonds / particles), solid fraction
// (particle volume / envelope volume; the envelope is the agglomerate sphere, or for explicit
// particles the smallest sphere around their centroid that holds them all), the largest
// residual overlap of any particle pair, and the packing iterations / converged flag (0 / true
// for explicit particles).
//
// Errors: INVALID_ARGUMENT naming the field, e.g.
//   "scene.agglomerate.particle_radius_m: must be > 0 and < diameter_m/2".
// Deterministic: same spec (seed included) -> the same bits. Thread-safe (no shared state).
absl::StatusOr<v1::Scene> ExpandAgglomerate(const v1::Scene& scene, v1::StructureStats* stats);

// The same, stoppable and observable (both callbacks optional, called on the calling thread
// every kPackingPollSweeps packing sweeps): returns CANCELLED ("scene.agglomerate: generation
// cancelled after N sweeps") once `cancelled` returns true; `on_sweep` gets the sweeps done,
// the sweep limit and the current largest overlap [m].
struct ExpandControl {
  std::function<bool()> cancelled;
  std::function<void(std::uint32_t sweeps, std::uint32_t max_sweeps, double max_overlap_m)>
      on_sweep;
};
absl::StatusOr<v1::Scene> ExpandAgglomerate(const v1::Scene& scene, v1::StructureStats* stats,
                                            const ExpandControl& control);

}  // namespace bpmcal
