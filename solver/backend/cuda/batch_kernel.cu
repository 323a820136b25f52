// The CUDA kernels: the batch kernel (one persistent thread block per member scene, looping over
// steps with __syncthreads() between phases) and the large-scene kernel (one scene, the whole
// grid, cooperatively launched so that every block is resident, grid.sync() between phases).
// Both run the same step (member_step.cuh) over their team (team.cuh); neither returns to the
// host until the member reaches its target step, a wall-force watch, a divergence or a full
// neighbour list.
//
// Determinism: no float atomics (member_step.cuh); a member follows the CPU backend's bits in
// either mode.
#include <cuda_runtime.h>

#include <cstdint>

#include "solver/backend/cuda/batch_kernel.h"
#include "solver/backend/cuda/batch_layout.h"
#include "solver/backend/cuda/member_step.cuh"

namespace bpmcal::cuda {
namespace {

// kMinBlocks: blocks per SM the register allocation must allow (1: up to 255 registers per
// thread, no spills; 2: 128 registers, some spills, twice the resident blocks).
template <int kMinBlocks>
__global__ void __launch_bounds__(kBlockThreads, kMinBlocks) BatchKernel(BatchArrays a, int init) {
  extern __shared__ double smem_raw[];
  __shared__ TeamVars bv;
  __shared__ MemberDesc d;
  if (threadIdx.x == 0) d = a.desc[blockIdx.x];
  __syncthreads();
  RunMember(BlockTeam{}, a, blockIdx.x, init != 0, bv, nullptr, d, smem_raw);
}

// Member 0 by the whole grid; every block keeps its own copy of the descriptor.
template <int kMinBlocks>
__global__ void __launch_bounds__(kBlockThreads, kMinBlocks) LargeKernel(BatchArrays a, int init) {
  __shared__ MemberDesc d;
  if (threadIdx.x == 0) d = a.desc[0];
  __syncthreads();
  RunMember(GridTeam{}, a, 0, init != 0, *a.grid_vars, a.grid_scratch, d, nullptr);
}

using KernelFn = void (*)(BatchArrays, int);

KernelFn LargeKernelFor(int blocks_per_sm) {
  return blocks_per_sm >= 2 ? LargeKernel<2> : LargeKernel<1>;
}

}  // namespace

int SharedBytesFor(std::uint32_t particles) {
  return static_cast<int>(kSharedBytesPerParticle * particles);
}

int MaxSharedBytes(int device) {
  int optin = 0;
  if (cudaDeviceGetAttribute(&optin, cudaDevAttrMaxSharedMemoryPerBlockOptin, device) !=
      cudaSuccess) {
    return 0;
  }
  // The kernel's static shared memory (MemberDesc, scratch, scalars) comes off the top.
  cudaFuncAttributes attr{};
  if (cudaFuncGetAttributes(&attr, BatchKernel<1>) != cudaSuccess) return 0;
  return optin - static_cast<int>(attr.sharedSizeBytes);
}

int LaunchBatch(const BatchArrays& arrays, std::uint32_t members, int shared_bytes, bool init,
                int blocks_per_sm, void* stream) {
  if (members == 0) return cudaSuccess;
  void (*kernel)(BatchArrays, int) = BatchKernel<1>;
  if (blocks_per_sm >= 2) kernel = BatchKernel<2>;
  cudaError_t e = cudaFuncSetAttribute(reinterpret_cast<const void*>(kernel),
                                       cudaFuncAttributeMaxDynamicSharedMemorySize, shared_bytes);
  if (e != cudaSuccess) return e;
  kernel<<<members, kBlockThreads, shared_bytes, static_cast<cudaStream_t>(stream)>>>(arrays,
                                                                                      init ? 1 : 0);
  return cudaGetLastError();
}

int LargeGridBlocks(int device, int blocks_per_sm) {
  int coop = 0, sms = 0;
  if (cudaDeviceGetAttribute(&coop, cudaDevAttrCooperativeLaunch, device) != cudaSuccess ||
      coop == 0) {
    return 0;
  }
  if (cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device) != cudaSuccess) {
    return 0;
  }
  int per_sm = 0;
  if (cudaOccupancyMaxActiveBlocksPerMultiprocessor(
          &per_sm, reinterpret_cast<const void*>(LargeKernelFor(blocks_per_sm)), kBlockThreads,
          0) != cudaSuccess) {
    return 0;
  }
  return per_sm * sms;
}

int LaunchLarge(const BatchArrays& arrays, int grid_blocks, bool init, int blocks_per_sm,
                void* stream) {
  BatchArrays a = arrays;
  int init_flag = init ? 1 : 0;
  void* args[] = {&a, &init_flag};
  const cudaError_t e = cudaLaunchCooperativeKernel(
      reinterpret_cast<const void*>(LargeKernelFor(blocks_per_sm)), dim3(grid_blocks),
      dim3(kBlockThreads), args, 0, static_cast<cudaStream_t>(stream));
  if (e != cudaSuccess) return e;
  return cudaGetLastError();
}

}  // namespace bpmcal::cuda
