// Host entry points of the batch and large-scene kernels (batch_kernel.cu). Called by batch.cc
// only.
//
// Contract: `arrays` points at device memory laid out as batch_layout.h describes; batch mode:
// one block per member; large-scene mode: member 0 only, by a cooperatively launched grid, with
// the large-scene arrays (cell grid, grid_vars, grid_scratch for grid_blocks + 1 entries) set.
// Returns cudaSuccess (0) or the CUDA error code; asynchronous on `stream` (a cudaStream_t, nullptr
// = the default stream). Not thread-safe for the same arrays.
#pragma once

#include <cstdint>

#include "solver/backend/cuda/batch_layout.h"

namespace bpmcal::cuda {

// Dynamic shared memory a member of `particles` particles needs to hold its state there [B].
int SharedBytesFor(std::uint32_t particles);
// Dynamic shared memory one block can get on `device` beside the kernel's static use [B]
// (0 on error).
int MaxSharedBytes(int device);
// init: the first build and the loads at t = 0 (no step). Otherwise every running member
// steps until it reaches its target step, a watch fires, it diverges or a list overflows.
// blocks_per_sm 1 or 2: the kernel variant's register budget (same bits either way).
int LaunchBatch(const BatchArrays& arrays, std::uint32_t members, int shared_bytes, bool init,
                int blocks_per_sm, void* stream);

// Blocks of the large-scene kernel variant `blocks_per_sm` (1 or 2, as LaunchBatch) that can be
// resident on `device` at once (SMs × occupancy): the grid a cooperative launch may have.
// 0 when the device cannot launch cooperatively or on error.
int LargeGridBlocks(int device, int blocks_per_sm);
// One large-scene launch of member 0 with `grid_blocks` ≤ LargeGridBlocks blocks; init as
// LaunchBatch.
int LaunchLarge(const BatchArrays& arrays, int grid_blocks, bool init, int blocks_per_sm,
                void* stream);

}  // namespace bpmcal::cuda
