// The worker's CUDA runner (worker/cuda_job_runner.cc) running the jobs of one acquire as one
// CUDA batch: each member's result is the same bits as the same job run alone on the same GPU
// (issue 11 §3), each reports its own progress, and cancelling one member stops only it.
// Without a GPU: SKIPPED with the reason.
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "tests/cuda/cuda_scenes.h"
#include "tests/physics/physics_testing.h"
#include "worker/job_runner.h"

namespace bpmcal::worker {
namespace {

// The coarse bead of the CUDA tests (cuda_scenes.h, 56 particles), seed `seed`, compacted at
// 0.1 m/s to a piston force of 0.5 N (short), as examples/coarse-aerogel does to 20 N.
v1::SimulationSpec CoarseBead(std::uint64_t seed) {
  v1::SimulationSpec spec;
  *spec.mutable_scene() = cuda_testing::CoarseBead(seed);
  v1::Scenario* sc = spec.mutable_scenario();
  sc->set_name("coarse bead");
  sc->set_time_step_s(2e-7);
  sc->mutable_compaction()->set_piston_velocity_m_s(0.1);
  sc->mutable_compaction()->set_piston_material(1);
  sc->mutable_stop()->set_max_force_n(0.5);
  sc->mutable_stop()->set_max_displacement_m(3e-3);
  sc->mutable_outputs()->set_progress_interval_steps(2000);
  return spec;
}

// Deterministic bytes of a result without the machine facts (physics_testing.h).
std::string Bytes(v1::SimulationResult r) {
  physics_testing::ClearNondeterministicFacts(&r);
  return physics_testing::DeterministicBytes(r);
}

TEST(CudaWorkerBatchTest, MembersEqualLoneJobsAndCancelStopsOnlyItsMember) {
  absl::StatusOr<std::unique_ptr<JobRunner>> runner = MakeCudaJobRunner(0);
  if (!runner.ok()) GTEST_SKIP() << "no CUDA device: " << runner.status();
  EXPECT_EQ((*runner)->Capabilities().backend(), v1::BACKEND_CUDA);
  EXPECT_GE((*runner)->Capabilities().max_batch(), 1u);  // the SM count
  std::vector<v1::SimulationSpec> specs;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) specs.push_back(CoarseBead(seed));
  int progress[4] = {0, 0, 0, 0};
  std::vector<RunControl> controls(4);
  for (int k = 0; k < 4; ++k) {
    controls[k].on_progress = [&progress, k](const v1::JobProgress&) { ++progress[k]; };
  }
  const std::vector<absl::StatusOr<v1::SimulationResult>> batch =
      (*runner)->RunBatch(specs, controls);
  ASSERT_EQ(batch.size(), 4u);
  std::vector<std::string> bytes;
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(batch[k].ok()) << k << ": " << batch[k].status();
    EXPECT_EQ(batch[k]->facts().backend(), "cuda") << k;
    EXPECT_EQ(batch[k]->facts().stop_reason(), v1::STOP_REASON_FORCE) << k;
    EXPECT_GT(progress[k], 0) << k;
    const std::vector<absl::StatusOr<v1::SimulationResult>> alone =
        (*runner)->RunBatch({specs[k]}, {RunControl{}});
    ASSERT_EQ(alone.size(), 1u);
    ASSERT_TRUE(alone[0].ok()) << alone[0].status();
    bytes.push_back(Bytes(*batch[k]));
    EXPECT_EQ(bytes.back(), Bytes(*alone[0])) << "member " << k;
  }
  EXPECT_NE(bytes[0], bytes[1]);  // different seeds: the comparison is not vacuous

  // Member 2 cancelled at its first poll; the others keep their bits.
  std::vector<RunControl> cancel(4);
  cancel[2].cancelled = [] { return true; };
  const std::vector<absl::StatusOr<v1::SimulationResult>> again =
      (*runner)->RunBatch(specs, cancel);
  ASSERT_EQ(again.size(), 4u);
  EXPECT_EQ(again[2].status().code(), absl::StatusCode::kCancelled) << again[2].status();
  for (int k : {0, 1, 3}) {
    ASSERT_TRUE(again[k].ok()) << k << ": " << again[k].status();
    EXPECT_EQ(Bytes(*again[k]), bytes[k]) << "member " << k;
  }
}

}  // namespace
}  // namespace bpmcal::worker
