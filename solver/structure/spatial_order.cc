#include "solver/structure/spatial_order.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace bpmcal {
namespace {

// Spreads the low 21 bits of v so that two zero bits separate each (for 3-D interleaving).
std::uint64_t Spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

std::uint64_t CellCoord(double x, double lo, double cell) {
  const double c = std::floor((x - lo) / cell);
  return static_cast<std::uint64_t>(std::clamp(c, 0.0, 2097151.0));  // 21 bits
}

}  // namespace

std::vector<std::uint32_t> MortonOrder(const std::vector<Vec3>& positions_m, double cell_m) {
  const std::size_t n = positions_m.size();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  if (n == 0) return order;
  Vec3 lo = positions_m[0];
  for (const Vec3& p : positions_m) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
  }
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = positions_m[i];
    key[i] = Spread3(CellCoord(p.x, lo.x, cell_m)) | Spread3(CellCoord(p.y, lo.y, cell_m)) << 1 |
             Spread3(CellCoord(p.z, lo.z, cell_m)) << 2;
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  return order;
}

}  // namespace bpmcal
