// The CUDA backend behind JobRunner: the jobs of one acquire as one CreateCudaBatchBackend on
// one GPU (one launch per block for every member, docs/gpu.md "Batch mode"); the specs that do
// not batch (RunsInBatch: speed-up probes, beds) run alone on CreateCudaBackend. Built only
// with the CUDA backend (BPMCAL_WITH_CUDA).
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/base/version.h"
#include "solver/backend/cuda/cuda_backend.h"
#include "solver/scenario/batch.h"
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
    // One member per multiprocessor fills the device in one wave (one persistent thread block
    // per member, BatchOptions::blocks_per_sm = 1); docs/gpu.md "Worker batches".
    caps.set_max_batch(static_cast<uint32_t>(std::max(info_.multiprocessors, 1)));
    caps.set_version(CodeVersion());
    return caps;
  }

  using JobRunner::RunBatch;
  void RunBatch(const std::vector<v1::SimulationSpec>& specs,
                const std::vector<RunControl>& controls,
                const MemberOutcomeSink& on_outcome) override {
    RunOptions options;
    options.threads = 1;
    const int device = device_;
    options.backend = [device](const SystemSpec& s, const BackendOptions& b) {
      BackendOptions o = b;
      o.device = device;
      return CreateCudaBackend(s, o);
    };
    const BatchFactory batch = [device](const std::vector<const SystemSpec*>& members) {
      BackendOptions o;
      o.threads = 1;
      o.device = device;
      return CreateCudaBatchBackend(members, o);
    };
    RunSolverJobs(specs, controls, options, batch, on_outcome);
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
