// The CUDA backend compiles the same model functions as the CPU backend (architecture.md §1).
// With FMA contraction off on both sides (-ffp-contract=off, -fmad=false) and IEEE sqrt and
// division on both, every law must give the same bits on the GPU as on the CPU.
#include <cstring>
#include <random>
#include <vector>

#include "gtest/gtest.h"
#include "solver/backend/cuda/law_kernels.h"

namespace bpmcal {
namespace {

bool SameBits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

Vec3 RandomVec(std::mt19937_64& rng, double scale) {
  // Only the bit patterns matter here, not the distribution's portability.
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

TEST(CudaLawAgreement, ContactLawSameBitsAsCpu) {
  if (cuda::DeviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  const ContactParams params = MakeContactParams(5e6, 0.2, 210e9, 0.3, 0.5, 0.4, 0.2);
  std::mt19937_64 rng(7);
  const std::size_t n = 4096;
  std::vector<ContactKinematics> kin(n);
  std::vector<Vec3> springs_cpu(n), springs_gpu(n);
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 n_dir = RandomVec(rng, 1.0);
    kin[k].n = n_dir / Norm(n_dir);
    kin[k].overlap = 1e-6 * (1.0 + (k % 7));
    kin[k].r_i = kin[k].r_j = 152.5e-6;
    kin[k].r_eff = 0.5 * kin[k].r_i;
    kin[k].m_eff = 6.7e-10;
    kin[k].v_i = RandomVec(rng, 1e-2);
    kin[k].v_j = RandomVec(rng, 1e-2);
    kin[k].w_i = RandomVec(rng, 10.0);
    kin[k].w_j = RandomVec(rng, 10.0);
    springs_cpu[k] = springs_gpu[k] = RandomVec(rng, 1e-7);
  }
  std::vector<ContactLoads> loads_gpu(n);
  ASSERT_EQ(
      cuda::EvaluateContacts(params, kin.data(), springs_gpu.data(), loads_gpu.data(), n, 5e-8), 0);
  for (std::size_t k = 0; k < n; ++k) {
    const ContactLoads cpu = HertzMindlinContact(params, kin[k], 5e-8, &springs_cpu[k]);
    ASSERT_TRUE(SameBits(cpu.force_i, loads_gpu[k].force_i)) << "contact " << k;
    ASSERT_TRUE(SameBits(cpu.moment_i, loads_gpu[k].moment_i)) << "contact " << k;
    ASSERT_TRUE(SameBits(cpu.moment_j, loads_gpu[k].moment_j)) << "contact " << k;
    ASSERT_TRUE(SameBits(springs_cpu[k], springs_gpu[k])) << "contact " << k;
  }
}

TEST(CudaLawAgreement, BondLawSameBitsAsCpu) {
  if (cuda::DeviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  BondParams params;
  params.youngs_modulus = 4e6;
  params.shear_modulus = 4e6 / 2.4;
  std::mt19937_64 rng(11);
  const std::size_t n = 4096;
  std::vector<cuda::BondInput> in(n);
  std::vector<BondHistory> hist_cpu(n), hist_gpu(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double rb = 122.5e-6;
    in[k].shape = MakeBondShape(params, rb, 305e-6, 6.7e-10);
    const Vec3 dir = RandomVec(rng, 1.0);
    // Strains from -10 % to +6 % so that every branch of the normal law is visited.
    const double strain = -0.10 + 0.16 * static_cast<double>(k) / n;
    in[k].x_j = RandomVec(rng, 1e-3);
    in[k].x_i = in[k].x_j + (305e-6 * (1.0 + strain) / Norm(dir)) * dir;
    in[k].v_i = RandomVec(rng, 1e-2);
    in[k].v_j = RandomVec(rng, 1e-2);
    in[k].w_i = RandomVec(rng, 10.0);
    in[k].w_j = RandomVec(rng, 10.0);
    hist_cpu[k].axis = (in[k].x_i - in[k].x_j) / Norm(in[k].x_i - in[k].x_j);
    hist_gpu[k] = hist_cpu[k];
  }
  std::vector<BondLoads> loads_gpu(n);
  ASSERT_EQ(cuda::EvaluateBonds(params, in.data(), hist_gpu.data(), loads_gpu.data(), n, 5e-8), 0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& b = in[k];
    const BondLoads cpu =
        BeamBond(params, b.shape, b.x_i, b.x_j, b.v_i, b.v_j, b.w_i, b.w_j, 5e-8, &hist_cpu[k]);
    ASSERT_TRUE(SameBits(cpu.force_i, loads_gpu[k].force_i)) << "bond " << k;
    ASSERT_TRUE(SameBits(cpu.moment_i, loads_gpu[k].moment_i)) << "bond " << k;
    ASSERT_TRUE(SameBits(cpu.moment_j, loads_gpu[k].moment_j)) << "bond " << k;
    ASSERT_TRUE(SameBits(hist_cpu[k].shear, hist_gpu[k].shear)) << "bond " << k;
    ASSERT_EQ(hist_cpu[k].state, hist_gpu[k].state) << "bond " << k;
    ASSERT_EQ(std::memcmp(&cpu.normal_stress, &loads_gpu[k].normal_stress, sizeof(double)), 0);
  }
}

}  // namespace
}  // namespace bpmcal
