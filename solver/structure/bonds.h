// Bond generation by surface-gap range (physics.md §1).
#pragma once

#include <cstdint>
#include <vector>

#include "solver/model/vec3.h"

namespace bpmcal {

struct GeneratedBond {
  std::uint32_t i = 0;  // i < j, particle indices
  std::uint32_t j = 0;
  double length_m = 0.0;  // centre distance |x_i - x_j| = the bond's L0
};

// Every unordered pair whose surface gap g = |x_i - x_j| - r_i - r_j lies in [gap_min_m,
// gap_max_m] (both inclusive), ascending (i, j). positions and radii have n entries (m); radii
// > 0; gap_min_m <= gap_max_m; 2 max(r) + gap_max_m > 0. Uses a CellGrid with cutoff
// 2 max(r) + gap_max_m, so the cost is O(n) for bounded density. Deterministic; thread-safe.
std::vector<GeneratedBond> BondsByGap(const std::vector<Vec3>& positions_m,
                                      const std::vector<double>& radii_m, double gap_min_m,
                                      double gap_max_m);

// Largest pair overlap max(0, r_i + r_j - |x_i - x_j|) in m over all pairs (0 for n < 2).
double LargestOverlap(const std::vector<Vec3>& positions_m, const std::vector<double>& radii_m);

}  // namespace bpmcal
