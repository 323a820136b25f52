// Force-included into every MUSEN translation unit by musen-overrides.cmake (ours, not MUSEN's).
// CUDA 13 removed two cudaDeviceProp members that MUSEN 1.74.2 reads:
//   singleToDoublePrecisionPerfRatio  CCUDADefines::GetSettings (BasicGPUFunctions.cuh): 256 or
//                                     512 threads per block for every MUSEN kernel;
//   memoryClockRate                   CConsoleSimulator::PrintGPUInfo: printed only.
// Both values are still device attributes. MUSEN's `cudaDeviceProp` becomes a struct derived
// from CUDA's with these two members, and cudaGetDeviceProperties on it also fills them from
// the attributes, so MUSEN sees what CUDA 12 reported (an H100: ratio 2 -> 512 threads/block).
#pragma once
#include <cuda_runtime.h>

#ifdef __cplusplus
struct BpmcalMusenDeviceProp : ::cudaDeviceProp {
  int singleToDoublePrecisionPerfRatio = 0;  // FP32:FP64 throughput; 0 if the query failed
  int memoryClockRate = 0;                   // kHz; 0 if the query failed
};

// Same contract as CUDA's: fills *prop for `device`, returns CUDA's error (the two extra
// members stay 0 where their attribute query fails, e.g. without a device).
inline cudaError_t cudaGetDeviceProperties(BpmcalMusenDeviceProp* prop, int device) {
  const cudaError_t err = ::cudaGetDeviceProperties(static_cast<::cudaDeviceProp*>(prop), device);
  if (cudaDeviceGetAttribute(&prop->singleToDoublePrecisionPerfRatio,
                             cudaDevAttrSingleToDoublePrecisionPerfRatio, device) != cudaSuccess) {
    prop->singleToDoublePrecisionPerfRatio = 0;
  }
  if (cudaDeviceGetAttribute(&prop->memoryClockRate, cudaDevAttrMemoryClockRate, device) !=
      cudaSuccess) {
    prop->memoryClockRate = 0;
  }
  return err;
}
#define cudaDeviceProp BpmcalMusenDeviceProp
#endif
