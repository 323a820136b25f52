// Spatial (Morton, Z-order) ordering of particle centres.
//
// Why: a generated packing comes out in random order, so bond and contact lists touch
// particles all over memory, and when the CPU backend splits those lists between threads
// nearly every per-particle reduction reads loads written by the other core. Sorting the
// particles along a Z-order curve makes index ranges spatially compact: cache lines stay on
// one core, and each thread's static chunk of bonds (sorted by i) touches its own particles.
//
// Contract: returns the permutation `order` such that positions[order[0]], positions[order[1]],
// ... is in ascending Morton key of the cell (edge `cell_m` > 0, origin at the bounding box's
// minimum corner) that holds each centre; ties keep the input order (stable). Deterministic:
// integer keys only. O(N log N). Thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include "solver/model/vec3.h"

namespace bpmcal {

std::vector<std::uint32_t> MortonOrder(const std::vector<Vec3>& positions_m, double cell_m);

}  // namespace bpmcal
