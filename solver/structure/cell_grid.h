// Uniform cell grid for finding all sphere pairs closer than a cutoff. Shared by the
// structure generators (packing, bond generation) and the CPU neighbour search.
//
// Contract: positions in m; `cutoff` in m is the largest centre distance of interest
// (callers add radii and skin themselves). ForEachPair visits every unordered pair (i, j),
// i < j, whose centre distance is <= cutoff exactly once, in a deterministic order that
// depends only on the input (ascending i, then ascending j). Not thread-safe to Build while
// another thread reads; const methods may run concurrently.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "solver/model/vec3.h"

namespace bpmcal {

class CellGrid {
 public:
  // Bins `n` positions. cutoff > 0. Cells are cubes of edge >= cutoff; the grid covers the
  // bounding box of the positions. Huge boxes are handled by capping cells per axis.
  void Build(const Vec3* positions, std::size_t n, double cutoff) {
    positions_ = positions;
    n_ = n;
    cutoff_ = cutoff;
    if (n == 0) return;
    lo_ = hi_ = positions[0];
    for (std::size_t i = 1; i < n; ++i) {
      lo_ = {std::min(lo_.x, positions[i].x), std::min(lo_.y, positions[i].y),
             std::min(lo_.z, positions[i].z)};
      hi_ = {std::max(hi_.x, positions[i].x), std::max(hi_.y, positions[i].y),
             std::max(hi_.z, positions[i].z)};
    }
    const double edge_min = cutoff;
    auto cells_along = [&](double extent) {
      const double c = std::floor(extent / edge_min);
      return static_cast<int>(std::clamp(c, 1.0, 256.0));
    };
    dims_[0] = cells_along(hi_.x - lo_.x);
    dims_[1] = cells_along(hi_.y - lo_.y);
    dims_[2] = cells_along(hi_.z - lo_.z);
    edge_[0] = std::max((hi_.x - lo_.x) / dims_[0], edge_min);
    edge_[1] = std::max((hi_.y - lo_.y) / dims_[1], edge_min);
    edge_[2] = std::max((hi_.z - lo_.z) / dims_[2], edge_min);
    const std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
    // Counting sort of particles by cell: cell_start_[c] .. cell_start_[c+1] in sorted_.
    cell_of_.resize(n);
    cell_start_.assign(cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      cell_of_[i] = CellIndex(positions[i]);
      ++cell_start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
    sorted_.resize(n);
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      sorted_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }

  // Calls f(j, distance) for every j > i with |x_i - x_j| <= cutoff, in ascending j.
  template <class F>
  void ForEachNeighborAbove(std::size_t i, F&& f, std::vector<std::uint32_t>& scratch) const {
    scratch.clear();
    const Vec3 p = positions_[i];
    int c[3];
    CellCoords(p, c);
    for (int dz = -1; dz <= 1; ++dz) {
      const int z = c[2] + dz;
      if (z < 0 || z >= dims_[2]) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int y = c[1] + dy;
        if (y < 0 || y >= dims_[1]) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = c[0] + dx;
          if (x < 0 || x >= dims_[0]) continue;
          const std::size_t cell = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
          for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
            const std::uint32_t j = sorted_[k];
            if (j <= i) continue;
            if (Norm2(positions_[j] - p) <= cutoff_ * cutoff_) scratch.push_back(j);
          }
        }
      }
    }
    std::sort(scratch.begin(), scratch.end());
    for (std::uint32_t j : scratch) f(j, Norm(positions_[j] - p));
  }

  // Calls f(i, j, distance) for every pair i < j within the cutoff, ascending (i, j).
  template <class F>
  void ForEachPair(F&& f) const {
    std::vector<std::uint32_t> scratch;
    for (std::size_t i = 0; i < n_; ++i)
      ForEachNeighborAbove(
          i, [&](std::uint32_t j, double d) { f(static_cast<std::uint32_t>(i), j, d); }, scratch);
  }

  std::size_t size() const { return n_; }

 private:
  void CellCoords(Vec3 p, int c[3]) const {
    const double rel[3] = {p.x - lo_.x, p.y - lo_.y, p.z - lo_.z};
    for (int a = 0; a < 3; ++a) {
      int v = static_cast<int>(std::floor(rel[a] / edge_[a]));
      c[a] = std::clamp(v, 0, dims_[a] - 1);
    }
  }
  std::uint32_t CellIndex(Vec3 p) const {
    int c[3];
    CellCoords(p, c);
    return static_cast<std::uint32_t>(
        (static_cast<std::size_t>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0]);
  }

  const Vec3* positions_ = nullptr;
  std::size_t n_ = 0;
  double cutoff_ = 0.0;
  Vec3 lo_{}, hi_{};
  int dims_[3] = {1, 1, 1};
  double edge_[3] = {1, 1, 1};
  std::vector<std::uint32_t> cell_of_, cell_start_, sorted_;
};

}  // namespace bpmcal
