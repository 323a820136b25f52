#include "solver/structure/bonds.h"

#include <algorithm>

#include "solver/structure/cell_grid.h"

namespace bpmcal {

std::vector<GeneratedBond> BondsByGap(const std::vector<Vec3>& positions_m,
                                      const std::vector<double>& radii_m, double gap_min_m,
                                      double gap_max_m) {
  std::vector<GeneratedBond> bonds;
  if (positions_m.size() < 2) return bonds;
  const double r_max = *std::max_element(radii_m.begin(), radii_m.end());
  CellGrid grid;
  grid.Build(positions_m.data(), positions_m.size(), 2.0 * r_max + gap_max_m);
  grid.ForEachPair([&](std::uint32_t i, std::uint32_t j, double d) {
    const double gap = d - radii_m[i] - radii_m[j];
    if (gap >= gap_min_m && gap <= gap_max_m) bonds.push_back({i, j, d});
  });
  return bonds;
}

double LargestOverlap(const std::vector<Vec3>& positions_m, const std::vector<double>& radii_m) {
  if (positions_m.size() < 2) return 0.0;
  const double r_max = *std::max_element(radii_m.begin(), radii_m.end());
  CellGrid grid;
  grid.Build(positions_m.data(), positions_m.size(), 2.0 * r_max);
  double largest = 0.0;
  grid.ForEachPair([&](std::uint32_t i, std::uint32_t j, double d) {
    largest = std::max(largest, radii_m[i] + radii_m[j] - d);
  });
  return largest;
}

}  // namespace bpmcal
