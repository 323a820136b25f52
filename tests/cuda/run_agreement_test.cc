// Whole runs through the public entry point (RunSimulation) on the CPU backend and on the CUDA
// backend (RunOptions::backend = CreateCudaBackend): the coarse-bead compaction of
// tests/physics/compaction_test.cc (piston 0.1 m/s, stop at 0.3 N, bonds yield, ~60,000 steps).
// Issue 11 §3: curve R² ≥ 0.9999 and bond-state counts within 0.5 % of the bonds; the run facts
// name the backend. Labelled `cuda`; SKIPPED without a GPU.
#include <cmath>
#include <cstring>

#include "gtest/gtest.h"
#include "solver/backend/cuda/cuda_backend.h"
#include "solver/backend/cuda/law_kernels.h"
#include "solver/scenario/run.h"
#include "tests/cuda/cuda_scenes.h"

namespace bpmcal {
namespace {

TEST(CudaRun, CoarseBeadCompactionMatchesCpuThroughRunSimulation) {
  if (cuda::DeviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  const v1::Scene bead = cuda_testing::CoarseBead(1);
  auto prepared = PrepareScene(bead, nullptr);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  v1::SimulationSpec spec;
  *spec.mutable_scene() = bead;
  v1::Scenario* sc = spec.mutable_scenario();
  sc->set_time_step_s(RecommendedTimeStep(*prepared));
  sc->mutable_compaction()->set_piston_velocity_m_s(0.1);
  sc->mutable_compaction()->set_piston_material(1);
  sc->mutable_compaction()->set_sample_displacement_m(2e-6);
  sc->mutable_stop()->set_max_force_n(0.3);
  sc->mutable_stop()->set_max_displacement_m(0.8 * 3.28e-3);
  sc->mutable_stop()->set_max_time_s(0.05);
  sc->mutable_outputs()->set_bond_stats_interval_s(2e-5);

  auto cpu = RunSimulation(spec);
  ASSERT_TRUE(cpu.ok()) << cpu.status();
  RunOptions o;
  o.backend = [](const SystemSpec& s, const BackendOptions& b) { return CreateCudaBackend(s, b); };
  auto gpu = RunSimulation(spec, o);
  ASSERT_TRUE(gpu.ok()) << gpu.status();

  EXPECT_EQ(gpu->facts().backend(), "cuda");
  EXPECT_EQ(gpu->facts().stop_reason(), cpu->facts().stop_reason());
  const int n = std::min(cpu->curve_size(), gpu->curve_size());
  ASSERT_GT(n, 20);
  double mean = 0.0;
  for (int k = 0; k < n; ++k) mean += cpu->curve(k).piston_force_n();
  mean /= n;
  double ss_res = 0.0, ss_tot = 0.0;
  for (int k = 0; k < n; ++k) {
    const double fc = cpu->curve(k).piston_force_n(), fg = gpu->curve(k).piston_force_n();
    ss_res += (fg - fc) * (fg - fc);
    ss_tot += (fc - mean) * (fc - mean);
  }
  const double r2 = 1.0 - ss_res / ss_tot;
  EXPECT_GE(r2, 0.9999);
  ASSERT_GT(cpu->bond_stats_size(), 0);
  ASSERT_GT(gpu->bond_stats_size(), 0);
  const v1::BondStatsSample& bc = cpu->bond_stats(cpu->bond_stats_size() - 1);
  const v1::BondStatsSample& bg = gpu->bond_stats(gpu->bond_stats_size() - 1);
  const double bonds =
      bc.intact() + bc.quasi_broken_compression() + bc.quasi_broken_tension() + bc.removed();
  const double tol = 0.005 * bonds;
  EXPECT_LE(std::fabs(double(bg.intact()) - bc.intact()), tol);
  EXPECT_LE(std::fabs(double(bg.quasi_broken_compression()) - bc.quasi_broken_compression()), tol);
  EXPECT_LE(std::fabs(double(bg.quasi_broken_tension()) - bc.quasi_broken_tension()), tol);
  EXPECT_LE(std::fabs(double(bg.removed()) - bc.removed()), tol);
  // The same bits are expected (same operations in the same order); reported, not required.
  const bool same = cpu->SerializeAsString().size() > 0 && cpu->curve_size() == gpu->curve_size() &&
                    cpu->facts().steps() == gpu->facts().steps();
  bool bits = same;
  for (int k = 0; bits && k < n; ++k) {
    const double a = cpu->curve(k).piston_force_n(), b = gpu->curve(k).piston_force_n();
    bits = std::memcmp(&a, &b, sizeof(double)) == 0;
  }
  std::printf(
      "RunSimulation coarse bead: steps cpu %llu gpu %llu, curve points %d/%d, R2 %.12f, "
      "curve bit-identical: %s, cpu %.3f s, gpu %.3f s (%s)\n",
      static_cast<unsigned long long>(cpu->facts().steps()),
      static_cast<unsigned long long>(gpu->facts().steps()), cpu->curve_size(), gpu->curve_size(),
      r2, bits ? "yes" : "no", cpu->facts().wall_time_s(), gpu->facts().wall_time_s(),
      gpu->facts().device().c_str());
}

}  // namespace
}  // namespace bpmcal
