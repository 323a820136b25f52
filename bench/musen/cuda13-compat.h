// Force-included into every MUSEN translation unit by musen-overrides.cmake (ours, not MUSEN's).
// CUDA 13 removed cudaDeviceProp::singleToDoublePrecisionPerfRatio, which MUSEN 1.74.2 reads once
// (CCUDADefines::GetSettings(int _iDevice) in Modules/GeneralSources/BasicGPUFunctions.cuh) to
// choose 256 or 512 threads per block. The same number is still the device attribute
// cudaDevAttrSingleToDoublePrecisionPerfRatio, so the member name becomes an expression that
// reads it: `prop.major * 0 + BpmcalMusenSingleToDoubleRatio(_iDevice)`. MUSEN then picks what it
// picks under CUDA 12 (an H100 reports 2 -> 512 threads per block). No other token of that name
// exists in CUDA 13's headers (the attribute's enumerator is a different identifier).
#pragma once
#include <cuda_runtime_api.h>

// Returns the device's FP32:FP64 throughput ratio, 0 if the query fails (no device: MUSEN's
// CPU path never calls this).
inline int BpmcalMusenSingleToDoubleRatio(int device) {
  int ratio = 0;
  if (cudaDeviceGetAttribute(&ratio, cudaDevAttrSingleToDoublePrecisionPerfRatio, device) !=
      cudaSuccess) {
    return 0;
  }
  return ratio;
}
#define singleToDoublePrecisionPerfRatio major * 0 + BpmcalMusenSingleToDoubleRatio(_iDevice)
