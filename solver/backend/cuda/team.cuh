// Thread teams of the CUDA step (member_step.cuh): the step's phases are written once over a
// "team" and run either by one thread block (batch mode: one member per block) or by the whole
// grid of a cooperatively launched persistent kernel (large-scene mode: one scene, every block
// co-resident). A team gives a rank, a size, a leader and a barrier; reductions are integer
// only (max, add), so their result never depends on the order threads arrive in.
//
// Barrier semantics: BlockTeam::sync is __syncthreads(); GridTeam::sync is cooperative groups'
// grid.sync(), which orders every global-memory access before it with every access after it,
// grid-wide (CUDA Programming Guide, "Grid Synchronization"). The step code relies on nothing
// more than that, so a phase structure that is race-free for a block is race-free for the grid.
//
// Device code only; included by batch_kernel.cu.
#pragma once

#include <cooperative_groups.h>
#include <cuda_runtime.h>

#include <cstdint>

namespace bpmcal::cuda {

struct BlockTeam {
  static constexpr bool kGrid = false;
  __device__ std::uint32_t rank() const { return threadIdx.x; }
  __device__ std::uint32_t size() const { return blockDim.x; }
  __device__ bool leader() const { return threadIdx.x == 0; }
  __device__ void sync() const { __syncthreads(); }
};

struct GridTeam {
  static constexpr bool kGrid = true;
  __device__ std::uint32_t rank() const { return blockIdx.x * blockDim.x + threadIdx.x; }
  __device__ std::uint32_t size() const { return gridDim.x * blockDim.x; }
  __device__ bool leader() const { return blockIdx.x == 0 && threadIdx.x == 0; }
  __device__ void sync() const { cooperative_groups::this_grid().sync(); }
};

__device__ __forceinline__ unsigned long long WarpMax(unsigned long long v) {
  for (int o = 16; o > 0; o >>= 1) {
    const unsigned long long u = __shfl_xor_sync(0xffffffffu, v, o);
    v = u > v ? u : v;
  }
  return v;
}

// *target = max(*target, v over the team). Every thread of the team must call it (convergent:
// warp shuffles and, for the grid, block barriers). One atomic per warp into a block's shared
// target; for the grid, one per warp into a block slot and one per block into global memory,
// so a step's reduction costs ~2 blocks' barriers, not one atomic per thread on one address.
template <class Team>
__device__ __forceinline__ void TeamMax(const Team&, unsigned long long* target,
                                        unsigned long long v) {
  v = WarpMax(v);
  const bool lane0 = (threadIdx.x & 31u) == 0;
  if constexpr (Team::kGrid) {
    __shared__ unsigned long long block_max;
    if (threadIdx.x == 0) block_max = 0;
    __syncthreads();
    if (lane0 && v != 0) atomicMax(&block_max, v);
    __syncthreads();
    if (threadIdx.x == 0 && block_max != 0) atomicMax(target, block_max);
  } else {
    if (lane0 && v != 0) atomicMax(target, v);
  }
}

// Exclusive scan of one value a thread over its block (every thread of the block calls it):
// returns the sum of the values of the lower threads and sets *block_total. Warp shuffles,
// then one pass over the block's warps; ends with a block barrier.
__device__ __forceinline__ std::uint32_t BlockExclusiveScan(std::uint32_t v,
                                                            std::uint32_t* block_total) {
  __shared__ std::uint32_t warp_sums[32];
  const std::uint32_t lane = threadIdx.x & 31u, warp = threadIdx.x >> 5, warps = blockDim.x >> 5;
  std::uint32_t x = v;  // inclusive within the warp
  for (std::uint32_t o = 1; o < 32; o <<= 1) {
    const std::uint32_t y = __shfl_up_sync(0xffffffffu, x, o);
    if (lane >= o) x += y;
  }
  if (lane == 31) warp_sums[warp] = x;
  __syncthreads();
  if (warp == 0) {
    std::uint32_t s = lane < warps ? warp_sums[lane] : 0;
    for (std::uint32_t o = 1; o < 32; o <<= 1) {
      const std::uint32_t y = __shfl_up_sync(0xffffffffu, s, o);
      if (lane >= o) s += y;
    }
    if (lane < warps) warp_sums[lane] = s;  // inclusive over the warps
  }
  __syncthreads();
  const std::uint32_t result = (warp == 0 ? 0 : warp_sums[warp - 1]) + x - v;
  *block_total = warp_sums[warps - 1];
  __syncthreads();  // warp_sums free for the next call
  return result;
}

// Exclusive prefix sum of in[0..n) into out[0..n) over the team; returns the total (to every
// thread). Each thread sums a fixed chunk, the chunk sums are scanned within each block (warp
// shuffles) and, for the grid, the block totals by the leader (one entry per block, in
// scratch: gridDim.x + 1 entries; unused by a block team). Integer sums: any order gives the
// same result. Every thread of the team must call it; ends with a team barrier.
template <class Team, class T>
__device__ std::uint32_t TeamExclusiveScan(const Team& team, const T* in, std::uint32_t* out,
                                           std::uint32_t n, std::uint32_t* scratch) {
  const std::uint32_t t = team.rank(), nt = team.size();
  const std::uint32_t chunk = (n + nt - 1) / nt;
  const std::uint32_t lo = min(n, t * chunk), hi = min(n, lo + chunk);
  std::uint32_t sum = 0;
  for (std::uint32_t i = lo; i < hi; ++i) sum += in[i];
  std::uint32_t block_total = 0;
  std::uint32_t run = BlockExclusiveScan(sum, &block_total);
  std::uint32_t total = block_total;
  if constexpr (Team::kGrid) {
    if (threadIdx.x == 0) scratch[blockIdx.x] = block_total;
    team.sync();
    if (team.leader()) {
      std::uint32_t acc = 0;
      for (std::uint32_t k = 0; k < gridDim.x; ++k) {
        const std::uint32_t s = scratch[k];
        scratch[k] = acc;
        acc += s;
      }
      scratch[gridDim.x] = acc;
    }
    team.sync();
    run += scratch[blockIdx.x];
    total = scratch[gridDim.x];
  } else {
    (void)scratch;
  }
  for (std::uint32_t i = lo; i < hi; ++i) {
    const std::uint32_t s = in[i];
    out[i] = run;
    run += s;
  }
  team.sync();
  return total;
}

// Order-preserving integer key of a double (a < b ⇔ key(a) < key(b) for non-NaN values).
__device__ __forceinline__ unsigned long long OrderedKey(double x) {
  const unsigned long long u = static_cast<unsigned long long>(__double_as_longlong(x));
  return (u >> 63) ? ~u : (u | (1ull << 63));
}
__device__ __forceinline__ double FromOrderedKey(unsigned long long k) {
  const unsigned long long u = (k >> 63) ? (k & ~(1ull << 63)) : ~k;
  return __longlong_as_double(static_cast<long long>(u));
}

}  // namespace bpmcal::cuda
