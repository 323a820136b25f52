// Host entry points of the batch kernel (batch_kernel.cu). Called by batch.cc only.
//
// Contract: `arrays` points at device memory laid out as batch_layout.h describes; one block
// per member. Returns cudaSuccess (0) or the CUDA error code; asynchronous on `stream`
// (a cudaStream_t, nullptr = the default stream). Not thread-safe for the same arrays.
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

}  // namespace bpmcal::cuda
