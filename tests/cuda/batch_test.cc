// The CUDA batch backend (solver/backend/cuda/batch.h) against the CPU backend and against
// itself. Labelled `cuda`; without a GPU every test but the first reports SKIPPED.
//
// 1. A bad member is refused before any device is touched (runs everywhere, CI included).
// 2. A whole coarse-bead compaction (piston at 0.1 m/s until 0.3 N, ~60,000 steps, bonds
//    yielding, neighbour rebuilds) on the GPU agrees with the CPU backend: piston-force curve
//    R² ≥ 0.9999 and every bond-state count within 0.5 % of the bonds (issue 11 §3). Expected
//    tighter still: both backends do the same IEEE operations in the same order (-fmad=false,
//    -ffp-contract=off, same neighbour rule and summation order), so the test also reports
//    whether the stop step and the final positions are bit-identical.
// 3. Batch members give the same bits as the same scenes run alone (and alone with the particle
//    state in global instead of shared memory); a diverging member fails alone.
// 4. A batch that cannot fit the device is refused with RESOURCE_EXHAUSTED.
#include <cstring>
#include <vector>

#include "gtest/gtest.h"
#include "solver/backend/backend.h"
#include "solver/backend/cuda/batch.h"
#include "solver/backend/cuda/law_kernels.h"
#include "tests/cuda/cuda_scenes.h"

namespace bpmcal::cuda {
namespace {

using cuda_testing::CoarseBead;
using cuda_testing::MakeCompaction;
using cuda_testing::PaperBead;
using cuda_testing::SameBits;

TEST(CudaBatch, RefusesBadMemberBeforeTouchingTheDevice) {
  SystemSpec empty;
  auto batch = CudaBatch::Create({&empty});
  ASSERT_FALSE(batch.ok());
  EXPECT_EQ(batch.status().code(), absl::StatusCode::kInvalidArgument) << batch.status();
  EXPECT_NE(batch.status().message().find("member 0"), std::string::npos) << batch.status();

  // A valid member beside one with more walls than a member may have: the second is named.
  auto c = MakeCompaction(CoarseBead(1), 0.1, 1e-12, 0.0);
  ASSERT_TRUE(c.ok()) << c.status();
  SystemSpec walls = c->spec;
  while (walls.walls.size() <= static_cast<std::size_t>(kMaxWalls)) {
    walls.walls.push_back(walls.walls[0]);
    walls.pw_params.insert(walls.pw_params.end(), c->spec.pw_params.begin(),
                           c->spec.pw_params.begin() + walls.material_count());
  }
  batch = CudaBatch::Create({&c->spec, &walls});
  ASSERT_FALSE(batch.ok());
  EXPECT_EQ(batch.status().code(), absl::StatusCode::kInvalidArgument) << batch.status();
  EXPECT_NE(batch.status().message().find("member 1"), std::string::npos) << batch.status();
  EXPECT_NE(batch.status().message().find("walls"), std::string::npos) << batch.status();
}

TEST(CudaBatch, CoarseBeadCompactionAgreesWithCpu) {
  if (DeviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  constexpr double kVp = 0.1, kStopForce = 0.3;
  constexpr std::uint64_t kChunk = 100, kMaxSteps = 400000;
  auto c = MakeCompaction(CoarseBead(1), kVp, 0.1 * 328e-6, 0.0);
  ASSERT_TRUE(c.ok()) << c.status();

  // CPU: the force every kChunk steps, and the stop at the first step with F ≥ F_stop.
  BackendOptions bo;
  bo.threads = 1;
  auto cpu = CreateCpuBackend(c->spec, bo);
  ASSERT_TRUE(cpu.ok()) << cpu.status();
  std::vector<double> f_cpu;
  std::uint64_t stop_cpu = 0;
  while ((*cpu)->steps() < kMaxSteps) {
    const AdvanceResult adv = (*cpu)->Advance(AdvanceRequest{1, {}});
    ASSERT_LT(adv.diverged_particle, 0) << adv.cause;
    const double f = (*cpu)->wall_force(c->piston).z;
    if ((*cpu)->steps() % kChunk == 0) f_cpu.push_back(f);
    if (f >= kStopForce) {
      stop_cpu = (*cpu)->steps();
      break;
    }
  }
  ASSERT_GT(stop_cpu, 0u) << "the CPU run never reached the stop force";

  // GPU: chunks of kChunk steps with the stop force as a device watch.
  auto gpu = CudaBatch::Create({&c->spec});
  ASSERT_TRUE(gpu.ok()) << gpu.status();
  CudaBatch& g = **gpu;
  std::vector<double> f_gpu;
  MemberRequest req;
  req.max_steps = kChunk;
  req.watches.push_back({static_cast<std::uint32_t>(c->piston), 2, 1.0, kStopForce});
  while (g.state(0).steps < kMaxSteps) {
    ASSERT_TRUE(g.Run({req}).ok());
    ASSERT_NE(g.state(0).status, kMemberDiverged) << g.Failure(0);
    ASSERT_NE(g.state(0).status, kMemberOverflow) << g.Failure(0);
    if (g.state(0).steps % kChunk == 0) f_gpu.push_back(g.wall_force(0, c->piston).z);
    if (g.state(0).status == kMemberWatch) break;
  }
  const std::uint64_t stop_gpu = g.state(0).steps;
  ASSERT_EQ(g.state(0).status, kMemberWatch) << "the GPU run never reached the stop force";

  // Piston-force curves on the common sample steps: R² of the GPU curve against the CPU's.
  const std::size_t n = std::min(f_cpu.size(), f_gpu.size());
  ASSERT_GT(n, 100u);
  double mean = 0.0;
  for (std::size_t k = 0; k < n; ++k) mean += f_cpu[k];
  mean /= n;
  double ss_res = 0.0, ss_tot = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    ss_res += (f_gpu[k] - f_cpu[k]) * (f_gpu[k] - f_cpu[k]);
    ss_tot += (f_cpu[k] - mean) * (f_cpu[k] - mean);
  }
  const double r2 = 1.0 - ss_res / ss_tot;
  EXPECT_GE(r2, 0.9999);

  // Bond states at the stop.
  std::vector<std::uint8_t> st_gpu;
  ASSERT_TRUE(g.ReadBonds(0, &st_gpu, nullptr).ok());
  std::uint32_t count_cpu[4] = {0, 0, 0, 0}, count_gpu[4] = {0, 0, 0, 0};
  std::vector<BondRecord> bonds_cpu;
  (*cpu)->ReadBonds(&bonds_cpu);
  for (const BondRecord& b : bonds_cpu) ++count_cpu[b.state];
  for (std::uint8_t s : st_gpu) ++count_gpu[s];
  const double tol = 0.005 * static_cast<double>(st_gpu.size());
  for (int s = 0; s < 4; ++s) {
    EXPECT_LE(std::abs(static_cast<double>(count_gpu[s]) - count_cpu[s]), tol) << "state " << s;
  }
  EXPECT_GT(count_cpu[1] + count_cpu[2] + count_cpu[3], 0u) << "no bond yielded: a weak test";

  // Bits (reported, and expected: the same operations in the same order).
  std::vector<Vec3> x_gpu;
  ASSERT_TRUE(g.ReadParticles(0, &x_gpu, nullptr, nullptr, nullptr).ok());
  const ParticleView pv = (*cpu)->Particles();
  const std::vector<Vec3> x_cpu(pv.position, pv.position + pv.count);
  const bool bits = stop_gpu == stop_cpu && SameBits(x_gpu, x_cpu);
  ::testing::Test::RecordProperty("r2", std::to_string(r2));
  ::testing::Test::RecordProperty("stop_step_cpu", std::to_string(stop_cpu));
  ::testing::Test::RecordProperty("stop_step_gpu", std::to_string(stop_gpu));
  ::testing::Test::RecordProperty("bit_identical", bits ? "yes" : "no");
  std::printf(
      "coarse bead: stop step cpu %llu gpu %llu, R2 %.12f, rebuilds cpu %u gpu %u, "
      "bonds intact/qbc/qbt/removed cpu %u/%u/%u/%u gpu %u/%u/%u/%u, bit-identical: %s\n",
      static_cast<unsigned long long>(stop_cpu), static_cast<unsigned long long>(stop_gpu), r2,
      (*cpu)->rebuilds(), g.state(0).rebuilds, count_cpu[0], count_cpu[1], count_cpu[2],
      count_cpu[3], count_gpu[0], count_gpu[1], count_gpu[2], count_gpu[3], bits ? "yes" : "no");
  EXPECT_EQ(g.state(0).rebuilds, (*cpu)->rebuilds());
}

struct MemberOutput {
  std::uint64_t steps = 0;
  std::uint32_t rebuilds = 0;
  std::vector<Vec3> x, v, w, f;
  std::vector<std::uint8_t> state;
  std::vector<double> stress;
};

MemberOutput Read(const CudaBatch& b, std::size_t m) {
  MemberOutput o;
  o.steps = b.state(m).steps;
  o.rebuilds = b.state(m).rebuilds;
  EXPECT_TRUE(b.ReadParticles(m, &o.x, &o.v, &o.w, &o.f).ok());
  EXPECT_TRUE(b.ReadBonds(m, &o.state, &o.stress).ok());
  return o;
}

TEST(CudaBatch, MembersGiveTheSameBitsAsAloneAndFailAlone) {
  if (DeviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  constexpr std::uint64_t kSteps = 3000;
  std::vector<SystemSpec> specs;
  for (std::uint64_t seed : {1, 2, 3}) {
    auto c = MakeCompaction(CoarseBead(seed), seed == 2 ? 0.2 : 0.1, 1e-12, 0.0);
    ASSERT_TRUE(c.ok()) << c.status();
    specs.push_back(c->spec);
  }
  auto paper = MakeCompaction(PaperBead(1), 3e-3, 1e-12, 5e-8);
  ASSERT_TRUE(paper.ok()) << paper.status();
  specs.push_back(paper->spec);
  // A member whose domain ends below its first particle: it diverges on its first step.
  SystemSpec bad = specs[0];
  bad.domain_max.z = bad.particles.position[0].z - 1e-6;
  specs.insert(specs.begin() + 2, bad);
  const std::size_t kBad = 2;
  std::vector<const SystemSpec*> members;
  for (const SystemSpec& s : specs) members.push_back(&s);

  auto batch = CudaBatch::Create(members);
  ASSERT_TRUE(batch.ok()) << batch.status();
  EXPECT_TRUE((*batch)->uses_shared_memory(members.size() - 1)) << "paper bead not in shared";
  std::vector<MemberRequest> reqs(members.size());
  for (auto& r : reqs) r.max_steps = kSteps;
  ASSERT_TRUE((*batch)->Run(reqs).ok());
  EXPECT_EQ((*batch)->state(kBad).status, kMemberDiverged);
  EXPECT_NE((*batch)->Failure(kBad).find("left the domain"), std::string::npos)
      << (*batch)->Failure(kBad);

  for (std::size_t m = 0; m < members.size(); ++m) {
    if (m == kBad) continue;
    EXPECT_EQ((*batch)->state(m).status, kMemberRunning) << "member " << m;
    const MemberOutput in_batch = Read(**batch, m);
    EXPECT_EQ(in_batch.steps, kSteps);
    for (bool shared : {true, false}) {
      BatchOptions o;
      o.shared_memory = shared;
      auto alone = CudaBatch::Create({members[m]}, o);
      ASSERT_TRUE(alone.ok()) << alone.status();
      // Alone, in three launches of different lengths: launch boundaries change nothing.
      for (std::uint64_t k : {std::uint64_t{1000}, std::uint64_t{1}, kSteps - 1001}) {
        ASSERT_TRUE((*alone)->Run({MemberRequest{k, {}}}).ok());
      }
      const MemberOutput solo = Read(**alone, 0);
      EXPECT_EQ(solo.steps, in_batch.steps) << "member " << m;
      EXPECT_EQ(solo.rebuilds, in_batch.rebuilds) << "member " << m;
      EXPECT_TRUE(SameBits(solo.x, in_batch.x)) << "member " << m << " shared " << shared;
      EXPECT_TRUE(SameBits(solo.v, in_batch.v)) << "member " << m << " shared " << shared;
      EXPECT_TRUE(SameBits(solo.w, in_batch.w)) << "member " << m << " shared " << shared;
      EXPECT_TRUE(SameBits(solo.f, in_batch.f)) << "member " << m << " shared " << shared;
      EXPECT_TRUE(SameBits(solo.state, in_batch.state)) << "member " << m;
      EXPECT_TRUE(SameBits(solo.stress, in_batch.stress)) << "member " << m;
    }
  }
}

TEST(CudaBatch, RefusesABatchThatDoesNotFit) {
  if (DeviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  auto c = MakeCompaction(CoarseBead(1), 0.1, 1e-12, 0.0);
  ASSERT_TRUE(c.ok()) << c.status();
  BatchOptions o;
  o.pairs_per_particle = 1u << 24;  // ~9e8 pair slots x ~230 B: far beyond any card
  auto batch = CudaBatch::Create({&c->spec}, o);
  ASSERT_FALSE(batch.ok());
  EXPECT_EQ(batch.status().code(), absl::StatusCode::kResourceExhausted) << batch.status();
  EXPECT_NE(batch.status().message().find("device memory"), std::string::npos) << batch.status();
}

}  // namespace
}  // namespace bpmcal::cuda
