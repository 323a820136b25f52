// The large-scene rebuild's cell grid (device code, included by member_step.cuh): particles
// binned into cubic cells of edge ≥ the pair cutoff 2 r_max + s by a counting sort (count,
// scan, scatter), so the candidates of particle i are the particles of its 27 surrounding cells
// and every pair within the cutoff is among them.
//
// Same lists as the batch mode's brute force and the CPU's CellGrid: the grid only proposes
// candidates; each is tested with the CPU's criterion, and a particle's row is sorted by
// partner afterwards, so neither the cell edge nor the (atomic, unordered) order inside a cell
// can change a list. The edge is the cutoff × (1 + 1e-6): two particles within the cutoff can
// then never land two cells apart through rounding of (x − lo)/edge (rounding is ~1e-16
// relative). When the bounding box holds more than cell_cap cells the edge grows by 2^(1/3)
// steps until it fits (more candidates, same lists).
#pragma once

#include <cstdint>

#include "solver/backend/cuda/batch_layout.h"
#include "solver/backend/cuda/team.cuh"
#include "solver/model/vec3.h"

namespace bpmcal::cuda {

struct CellGridView {
  Vec3 lo;  // bounding-box corner [m]
  double inv_edge = 0.0;
  std::uint32_t dim[3] = {1, 1, 1};
  std::uint32_t cells = 1;

  __device__ void CellCoords(const Vec3& x, std::uint32_t c[3]) const {
    const double r[3] = {(x.x - lo.x) * inv_edge, (x.y - lo.y) * inv_edge, (x.z - lo.z) * inv_edge};
    for (int k = 0; k < 3; ++k) {
      const double f = r[k] > 0.0 ? r[k] : 0.0;  // the box holds every particle: f ≥ 0
      const std::uint32_t i = static_cast<std::uint32_t>(f);
      c[k] = i < dim[k] ? i : dim[k] - 1;
    }
  }
  __device__ std::uint32_t CellOf(const Vec3& x) const {
    std::uint32_t c[3];
    CellCoords(x, c);
    return (c[2] * dim[1] + c[1]) * dim[0] + c[0];
  }
};

// Builds the grid of the n particles at x (every thread returns the same view). Team-wide; all
// threads must call it. Uses bv.box_*_key, a.cell_* and scratch (TeamExclusiveScan's).
template <class Team>
__device__ CellGridView BuildCells(const Team& team, const BatchArrays& a, TeamVars& bv,
                                   const Vec3* x, std::uint32_t n, double cutoff,
                                   std::uint32_t* scratch) {
  const std::uint32_t tid = team.rank(), nt = team.size();
  if (team.leader()) {
    for (int k = 0; k < 3; ++k) bv.box_lo_key[k] = bv.box_hi_key[k] = 0;
  }
  team.sync();
  // Bounding box: max of keys (the minimum as the max of complemented keys).
  unsigned long long lo_k[3] = {0, 0, 0}, hi_k[3] = {0, 0, 0};
  for (std::uint32_t i = tid; i < n; i += nt) {
    const double c[3] = {x[i].x, x[i].y, x[i].z};
    for (int k = 0; k < 3; ++k) {
      const unsigned long long key = OrderedKey(c[k]);
      lo_k[k] = max(lo_k[k], ~key);
      hi_k[k] = max(hi_k[k], key);
    }
  }
  for (int k = 0; k < 3; ++k) {
    TeamMax(team, &bv.box_lo_key[k], lo_k[k]);
    TeamMax(team, &bv.box_hi_key[k], hi_k[k]);
  }
  for (std::uint32_t c = tid; c <= a.cell_cap; c += nt) a.cell_count[c] = 0;
  team.sync();
  CellGridView g;
  const Vec3 lo{FromOrderedKey(~bv.box_lo_key[0]), FromOrderedKey(~bv.box_lo_key[1]),
                FromOrderedKey(~bv.box_lo_key[2])};
  const Vec3 hi{FromOrderedKey(bv.box_hi_key[0]), FromOrderedKey(bv.box_hi_key[1]),
                FromOrderedKey(bv.box_hi_key[2])};
  g.lo = lo;
  double edge = cutoff * (1.0 + 1e-6);
  const double ext[3] = {hi.x - lo.x, hi.y - lo.y, hi.z - lo.z};
  for (;;) {
    double dims[3], total = 1.0;
    for (int k = 0; k < 3; ++k) {
      dims[k] = floor(ext[k] / edge) + 1.0;
      total *= dims[k];
    }
    if (total <= static_cast<double>(a.cell_cap)) {
      for (int k = 0; k < 3; ++k) g.dim[k] = static_cast<std::uint32_t>(dims[k]);
      g.cells = g.dim[0] * g.dim[1] * g.dim[2];
      break;
    }
    edge *= 1.2599210498948732;  // 2^(1/3): the cell count roughly halves
  }
  g.inv_edge = 1.0 / edge;
  for (std::uint32_t i = tid; i < n; i += nt) {
    const std::uint32_t c = g.CellOf(x[i]);
    a.cell_of[i] = c;
    atomicAdd(&a.cell_count[c], 1u);
  }
  team.sync();
  const std::uint32_t total = TeamExclusiveScan(team, a.cell_count, a.cell_start, g.cells, scratch);
  // The scan has read every count (it ends with a barrier): the counts become fill cursors.
  for (std::uint32_t c = tid; c < g.cells; c += nt) a.cell_count[c] = 0;
  if (team.leader()) a.cell_start[g.cells] = total;
  team.sync();
  for (std::uint32_t i = tid; i < n; i += nt) {
    const std::uint32_t c = a.cell_of[i];
    const std::uint32_t k = atomicAdd(&a.cell_count[c], 1u);
    a.cell_sorted[a.cell_start[c] + k] = i;
  }
  team.sync();
  return g;
}

// Calls visit(q) for every particle q in the 27 cells around particle i's (q == i included;
// any order). Stops early when visit returns false.
template <class Visit>
__device__ void ForEachCellCandidate(const CellGridView& g, const BatchArrays& a, const Vec3& xi,
                                     Visit&& visit) {
  std::uint32_t c[3];
  g.CellCoords(xi, c);
  const std::uint32_t x0 = c[0] > 0 ? c[0] - 1 : 0, x1 = c[0] + 1 < g.dim[0] ? c[0] + 1 : c[0];
  for (int dz = -1; dz <= 1; ++dz) {
    const int z = static_cast<int>(c[2]) + dz;
    if (z < 0 || z >= static_cast<int>(g.dim[2])) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      const int y = static_cast<int>(c[1]) + dy;
      if (y < 0 || y >= static_cast<int>(g.dim[1])) continue;
      // Cells x0..x1 of one row are consecutive, and so are their particles.
      const std::uint32_t row = (static_cast<std::uint32_t>(z) * g.dim[1] + y) * g.dim[0];
      const std::uint32_t k1 = a.cell_start[row + x1 + 1];
      for (std::uint32_t k = a.cell_start[row + x0]; k < k1; ++k) {
        if (!visit(a.cell_sorted[k])) return;
      }
    }
  }
}

}  // namespace bpmcal::cuda
