// The CUDA backend behind JobRunner: RunSimulation on one GPU (RunOptions::backend =
// CreateCudaBackend), one job at a time. Built only with the CUDA backend (BPMCAL_WITH_CUDA).
// Acquiring several jobs and running them as one batch (CreateCudaBatchBackend) is not wired
// into the worker loop yet (docs/gpu.md).
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "common/base/version.h"
#include "solver/backend/cuda/cuda_backend.h"
#include "solver/scenario/run.h"
#include "worker/job_runner.h"
#include "worker/solver_job.h"

namespace bpmcal::worker {
namespace {

class CudaJobRunner final : public JobRunner {
 public:
  CudaJobRunner(int device, cuda::DeviceInfo info) : device_(device), info_(std::move(info)) {}

  v1::Capabilities Capabilities() const override {
    v1::Capabilities caps;
    caps.set_backend(v1::BACKEND_CUDA);
    caps.set_device_name(absl::StrCat(info_.name, " (device ", device_, ")"));
    caps.set_device_memory_bytes(info_.total_bytes);
    caps.set_threads(1);
    caps.set_version(CodeVersion());
    return caps;
  }

  absl::StatusOr<v1::SimulationResult> Run(const v1::SimulationSpec& spec,
                                           const RunControl& control) override {
    RunOptions options;
    options.threads = 1;
    const int device = device_;
    options.backend = [device](const SystemSpec& s, const BackendOptions& b) {
      BackendOptions o = b;
      o.device = device;
      return CreateCudaBackend(s, o);
    };
    return RunSolverJob(spec, control, std::move(options));
  }

 private:
  const int device_;
  const cuda::DeviceInfo info_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<JobRunner>> MakeCudaJobRunner(int device) {
  absl::StatusOr<cuda::DeviceInfo> info = cuda::QueryDevice(device);
  if (!info.ok()) return info.status();
  return std::unique_ptr<JobRunner>(new CudaJobRunner(device, *std::move(info)));
}

}  // namespace bpmcal::worker
