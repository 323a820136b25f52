#include "solver/backend/cuda/law_kernels.h"

#include <cuda_runtime.h>

namespace bpmcal::cuda {
namespace {

__global__ void ContactKernel(ContactParams params, const ContactKinematics* kin, Vec3* springs,
                              ContactLoads* loads, std::size_t n, double dt) {
  const std::size_t k = blockIdx.x * static_cast<std::size_t>(blockDim.x) + threadIdx.x;
  if (k < n) loads[k] = HertzMindlinContact(params, kin[k], dt, &springs[k]);
}

__global__ void BondKernel(BondParams params, const BondInput* in, BondHistory* history,
                           BondLoads* loads, std::size_t n, double dt) {
  const std::size_t k = blockIdx.x * static_cast<std::size_t>(blockDim.x) + threadIdx.x;
  if (k < n) {
    const BondInput& b = in[k];
    loads[k] = BeamBond(params, b.shape, b.x_i, b.x_j, b.v_i, b.v_j, b.w_i, b.w_j, dt, &history[k]);
  }
}

// RAII device buffer; frees on scope exit so no error path leaks.
template <class T>
class DeviceArray {
 public:
  explicit DeviceArray(std::size_t n) : n_(n) {
    status_ = cudaMalloc(&ptr_, sizeof(T) * (n ? n : 1));
  }
  ~DeviceArray() {
    if (ptr_) cudaFree(ptr_);
  }
  DeviceArray(const DeviceArray&) = delete;
  DeviceArray& operator=(const DeviceArray&) = delete;
  cudaError_t status() const { return status_; }
  T* get() { return ptr_; }
  cudaError_t Upload(const T* host) {
    return cudaMemcpy(ptr_, host, sizeof(T) * n_, cudaMemcpyHostToDevice);
  }
  cudaError_t Download(T* host) const {
    return cudaMemcpy(host, ptr_, sizeof(T) * n_, cudaMemcpyDeviceToHost);
  }

 private:
  T* ptr_ = nullptr;
  std::size_t n_;
  cudaError_t status_;
};

#define BPMCAL_CUDA_TRY(expr)         \
  do {                                \
    const cudaError_t e_ = (expr);    \
    if (e_ != cudaSuccess) return e_; \
  } while (0)

constexpr int kBlock = 128;
unsigned Blocks(std::size_t n) { return static_cast<unsigned>((n + kBlock - 1) / kBlock); }

}  // namespace

int DeviceCount() {
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess) return 0;
  return count;
}

int EvaluateContacts(const ContactParams& params, const ContactKinematics* kin, Vec3* springs,
                     ContactLoads* loads, std::size_t n, double dt) {
  if (n == 0) return cudaSuccess;
  DeviceArray<ContactKinematics> d_kin(n);
  DeviceArray<Vec3> d_springs(n);
  DeviceArray<ContactLoads> d_loads(n);
  BPMCAL_CUDA_TRY(d_kin.status());
  BPMCAL_CUDA_TRY(d_springs.status());
  BPMCAL_CUDA_TRY(d_loads.status());
  BPMCAL_CUDA_TRY(d_kin.Upload(kin));
  BPMCAL_CUDA_TRY(d_springs.Upload(springs));
  ContactKernel<<<Blocks(n), kBlock>>>(params, d_kin.get(), d_springs.get(), d_loads.get(), n, dt);
  BPMCAL_CUDA_TRY(cudaGetLastError());
  BPMCAL_CUDA_TRY(d_springs.Download(springs));
  BPMCAL_CUDA_TRY(d_loads.Download(loads));
  return cudaSuccess;
}

int EvaluateBonds(const BondParams& params, const BondInput* in, BondHistory* history,
                  BondLoads* loads, std::size_t n, double dt) {
  if (n == 0) return cudaSuccess;
  DeviceArray<BondInput> d_in(n);
  DeviceArray<BondHistory> d_history(n);
  DeviceArray<BondLoads> d_loads(n);
  BPMCAL_CUDA_TRY(d_in.status());
  BPMCAL_CUDA_TRY(d_history.status());
  BPMCAL_CUDA_TRY(d_loads.status());
  BPMCAL_CUDA_TRY(d_in.Upload(in));
  BPMCAL_CUDA_TRY(d_history.Upload(history));
  BondKernel<<<Blocks(n), kBlock>>>(params, d_in.get(), d_history.get(), d_loads.get(), n, dt);
  BPMCAL_CUDA_TRY(cudaGetLastError());
  BPMCAL_CUDA_TRY(d_history.Download(history));
  BPMCAL_CUDA_TRY(d_loads.Download(loads));
  return cudaSuccess;
}

}  // namespace bpmcal::cuda
