// The backend the physics suite runs on (physics_testing.h, OnTestBackend). Compiled into every
// physics test binary: as is for the CPU, with BPMCAL_PHYSICS_ON_CUDA for the cuda_physics_*
// twins, which also register an environment that skips the whole binary without a GPU (the
// reason printed), so CI, which compiles them, reports SKIPPED instead of failing.
#include "tests/physics/physics_testing.h"

#if defined(BPMCAL_PHYSICS_ON_CUDA)
#include "gtest/gtest.h"
#include "solver/backend/cuda/cuda_backend.h"
#include "solver/backend/cuda/law_kernels.h"
#endif

namespace bpmcal::physics_testing {

#if defined(BPMCAL_PHYSICS_ON_CUDA)
namespace {
class NeedsCudaDevice : public ::testing::Environment {
 public:
  void SetUp() override {
    if (cuda::DeviceCount() == 0)
      GTEST_SKIP() << "no CUDA device: the physics suite on CUDA skipped";
  }
};
// Registered before main() runs RUN_ALL_TESTS (gtest_main); this file is compiled into the
// test binary itself (not a library), so the registration is always linked.
::testing::Environment* const kNeedsCudaDevice =
    ::testing::AddGlobalTestEnvironment(new NeedsCudaDevice);
}  // namespace

RunOptions OnTestBackend(RunOptions options) {
  options.backend = [](const SystemSpec& spec, const BackendOptions& o) {
    return CreateCudaBackend(spec, o);  // device 0, the mode ChooseSceneMode picks
  };
  return options;
}
#else
RunOptions OnTestBackend(RunOptions options) { return options; }
#endif

}  // namespace bpmcal::physics_testing
