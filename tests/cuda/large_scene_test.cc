// The CUDA backend's large-scene mode (one scene over the whole device, batch.h
// BatchOptions::large_scene) against the CPU backend and the batch mode. Labelled `cuda`;
// the device tests report SKIPPED without a GPU, the host-logic tests run everywhere.
//
// Expected values: the large-scene step does the CPU backend's IEEE operations in the CPU's
// order (same solver/model/ functions, -fmad=false vs -ffp-contract=off, the same neighbour
// criterion and pair numbering, fixed-order sums, integer-only reductions), so positions,
// velocities, spins, forces, bond states and stresses must be bit-identical (tolerance: zero),
// and so must the step and rebuild counts.
#include <cstring>
#include <vector>

#include "gtest/gtest.h"
#include "solver/backend/backend.h"
#include "solver/backend/cuda/batch.h"
#include "solver/backend/cuda/cuda_backend.h"
#include "solver/backend/cuda/large_plan.h"
#include "solver/backend/cuda/law_kernels.h"
#include "tests/cuda/bed_scenes.h"
#include "tests/cuda/cuda_scenes.h"

namespace bpmcal::cuda {
namespace {

using cuda_testing::CoarseBead;
using cuda_testing::MakeCompaction;
using cuda_testing::ReplicateBead;
using cuda_testing::SameBits;

// 2 × 2 × 2 coarse beads (448 particles) pressed 0.1 r into each other, between the plates,
// piston at 0.5 m/s starting 1e-12 m above the top layer.
constexpr double kR = 328e-6;
SystemSpec EightBeads() {
  auto c = MakeCompaction(CoarseBead(1), 2.0, 1e-12, 0.0);
  EXPECT_TRUE(c.ok()) << c.status();
  return ReplicateBead(c->spec, c->piston, 2, 2, 2, -0.2 * kR);
}
constexpr std::uint64_t kSteps = 8000;

struct Snapshot {
  std::uint64_t steps = 0;
  std::uint32_t rebuilds = 0;
  std::vector<Vec3> x, v, w, f;
  std::vector<std::uint8_t> state;
  std::vector<double> stress;
};

Snapshot FromReader(const SceneReader& r) {
  Snapshot s;
  s.steps = r.steps();
  s.rebuilds = r.rebuilds();
  const ParticleView p = r.Particles();
  s.x.assign(p.position, p.position + p.count);
  s.v.assign(p.velocity, p.velocity + p.count);
  s.w.assign(p.spin, p.spin + p.count);
  s.f.assign(p.force, p.force + p.count);
  std::vector<BondRecord> bonds;
  r.ReadBonds(&bonds);
  for (const BondRecord& b : bonds) {
    s.state.push_back(b.state);
    s.stress.push_back(b.normal_stress_pa);
  }
  return s;
}

Snapshot FromBatch(const CudaBatch& b) {
  Snapshot s;
  s.steps = b.state(0).steps;
  s.rebuilds = b.state(0).rebuilds;
  EXPECT_TRUE(b.ReadParticles(0, &s.x, &s.v, &s.w, &s.f).ok());
  EXPECT_TRUE(b.ReadBonds(0, &s.state, &s.stress).ok());
  return s;
}

void ExpectSameBits(const Snapshot& a, const Snapshot& b, const char* what) {
  EXPECT_EQ(a.steps, b.steps) << what;
  EXPECT_EQ(a.rebuilds, b.rebuilds) << what;
  EXPECT_TRUE(SameBits(a.x, b.x)) << what << ": positions";
  EXPECT_TRUE(SameBits(a.v, b.v)) << what << ": velocities";
  EXPECT_TRUE(SameBits(a.w, b.w)) << what << ": spins";
  EXPECT_TRUE(SameBits(a.f, b.f)) << what << ": forces";
  EXPECT_TRUE(SameBits(a.state, b.state)) << what << ": bond states";
  EXPECT_TRUE(SameBits(a.stress, b.stress)) << what << ": bond stresses";
}

Snapshot CpuRun(const SystemSpec& spec, std::uint64_t steps) {
  BackendOptions bo;
  bo.threads = 1;
  auto cpu = CreateCpuBackend(spec, bo);
  EXPECT_TRUE(cpu.ok()) << cpu.status();
  const AdvanceResult r = (*cpu)->Advance(AdvanceRequest{steps, {}});
  EXPECT_LT(r.diverged_particle, 0) << r.cause;
  return FromReader(**cpu);
}

// Runs everywhere: which mode a scene gets, and the bytes the large-scene mode adds.
TEST(LargeScenePlan, ChoosesTheModeAndCountsTheBytes) {
  constexpr std::int64_t kH100 = 232448 - 2096;  // opt-in shared memory less static use [B]
  // Particle state 120 B (5 Vec3): 1,920 particles fit 230,400 B, 1,921 do not.
  EXPECT_EQ(ChooseSceneMode(GpuMode::kAuto, 690, kH100), SceneMode::kBatch);
  EXPECT_EQ(ChooseSceneMode(GpuMode::kAuto, 1920, 1920 * 120), SceneMode::kBatch);
  EXPECT_EQ(ChooseSceneMode(GpuMode::kAuto, 1921, 1920 * 120), SceneMode::kLargeScene);
  EXPECT_EQ(ChooseSceneMode(GpuMode::kAuto, 69000, kH100), SceneMode::kLargeScene);
  EXPECT_EQ(ChooseSceneMode(GpuMode::kAuto, 1950, 0), SceneMode::kLargeScene);  // unknown: H100
  EXPECT_EQ(ChooseSceneMode(GpuMode::kAuto, 1800, 0), SceneMode::kBatch);
  EXPECT_EQ(ChooseSceneMode(GpuMode::kBatch, 69000, kH100), SceneMode::kBatch);
  EXPECT_EQ(ChooseSceneMode(GpuMode::kLargeScene, 56, kH100), SceneMode::kLargeScene);

  // 69,000 particles on 264 blocks: cell_of + cell_sorted 8 B a particle, 2 n + 64 = 138,064
  // cells (+1) × 8 B, 265 scratch entries × 4 B, TeamVars 96 B.
  EXPECT_EQ(LargeCellCap(69000), 138064u);
  EXPECT_EQ(sizeof(TeamVars), 96u);
  EXPECT_EQ(LargeSceneExtraBytes(69000, 264), 69000u * 8 + 138065u * 8 + 265u * 4 + 96);
}

TEST(LargeScenePlan, RefusesMoreThanOneSceneBeforeTouchingTheDevice) {
  SystemSpec a = EightBeads(), b = a;
  BatchOptions o;
  o.large_scene = true;
  auto batch = CudaBatch::Create({&a, &b}, o);
  ASSERT_FALSE(batch.ok());
  EXPECT_EQ(batch.status().code(), absl::StatusCode::kInvalidArgument) << batch.status();
  EXPECT_NE(batch.status().message().find("one scene"), std::string::npos) << batch.status();
}

// Runs everywhere: the eight-bead scene exercises what the bit comparison must cover — bead–bead
// contacts, plate contacts, neighbour rebuilds and bond yielding — within kSteps (else the
// device test below would be weak).
TEST(LargeScenePlan, EightBeadSceneExercisesContactsRebuildsAndYield) {
  const SystemSpec spec = EightBeads();
  ASSERT_EQ(spec.particle_count(), 8 * 56u);
  BackendOptions bo;
  bo.threads = 1;
  auto cpu = CreateCpuBackend(spec, bo);
  ASSERT_TRUE(cpu.ok()) << cpu.status();
  const AdvanceResult r = (*cpu)->Advance(AdvanceRequest{kSteps, {}});
  ASSERT_LT(r.diverged_particle, 0) << r.cause;
  std::vector<ContactRecord> contacts;
  (*cpu)->ReadContacts(&contacts);
  std::size_t between_beads = 0, with_walls = 0;
  const ParticleView p = (*cpu)->Particles();
  for (const ContactRecord& c : contacts) {
    if (c.j >= 0 && p.agglomerate[c.i] != p.agglomerate[c.j]) ++between_beads;
    if (c.wall >= 0) ++with_walls;
  }
  std::vector<BondRecord> bonds;
  (*cpu)->ReadBonds(&bonds);
  std::size_t yielded = 0;
  for (const BondRecord& b : bonds) yielded += b.state != 0;
  std::printf(
      "eight beads, %llu steps: %u rebuilds, %zu bead-bead and %zu wall contacts, %zu of %zu "
      "bonds yielded\n",
      static_cast<unsigned long long>(kSteps), (*cpu)->rebuilds(), between_beads, with_walls,
      yielded, bonds.size());
  EXPECT_GE((*cpu)->rebuilds(), 2u);
  EXPECT_GT(between_beads, 0u);
  EXPECT_GT(with_walls, 0u);
  EXPECT_GT(yielded, 0u);
}

TEST(LargeScene, EightBeadsGiveTheCpuBits) {
  if (DeviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  const SystemSpec spec = EightBeads();
  const Snapshot cpu = CpuRun(spec, kSteps);
  for (int bps : {1, 2}) {
    BatchOptions o;
    o.large_scene = true;
    o.blocks_per_sm = bps;
    auto large = CudaBatch::Create({&spec}, o);
    ASSERT_TRUE(large.ok()) << large.status();
    ASSERT_TRUE((*large)->large_scene());
    EXPECT_GT((*large)->grid_blocks(), 1);
    // Three launches of different lengths: launch boundaries change nothing.
    for (std::uint64_t k : {std::uint64_t{1000}, std::uint64_t{1}, kSteps - 1001}) {
      ASSERT_TRUE((*large)->Run({MemberRequest{k, {}}}).ok());
      ASSERT_EQ((*large)->state(0).status, kMemberRunning) << (*large)->Failure(0);
    }
    ExpectSameBits(FromBatch(**large), cpu, bps == 1 ? "large, 1 block/SM" : "large, 2 blocks/SM");
  }
  // Through the seam: CreateCudaBackend with the mode asked for.
  BackendOptions bo;
  bo.gpu_mode = GpuMode::kLargeScene;
  auto backend = CreateCudaBackend(spec, bo);
  ASSERT_TRUE(backend.ok()) << backend.status();
  const AdvanceResult r = (*backend)->Advance(AdvanceRequest{kSteps, {}});
  ASSERT_LT(r.diverged_particle, 0) << r.cause;
  ExpectSameBits(FromReader(**backend), cpu, "CreateCudaBackend large");
}

TEST(LargeScene, CoarseBeadEqualsBatchModeAndCpu) {
  if (DeviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  constexpr std::uint64_t kBeadSteps = 3000;
  auto c = MakeCompaction(CoarseBead(2), 0.2, 1e-12, 0.0);
  ASSERT_TRUE(c.ok()) << c.status();
  const Snapshot cpu = CpuRun(c->spec, kBeadSteps);
  BatchOptions o;
  auto batch = CudaBatch::Create({&c->spec}, o);
  ASSERT_TRUE(batch.ok()) << batch.status();
  ASSERT_TRUE((*batch)->Run({MemberRequest{kBeadSteps, {}}}).ok());
  o.large_scene = true;
  auto large = CudaBatch::Create({&c->spec}, o);
  ASSERT_TRUE(large.ok()) << large.status();
  ASSERT_TRUE((*large)->Run({MemberRequest{kBeadSteps, {}}}).ok());
  const Snapshot b = FromBatch(**batch), l = FromBatch(**large);
  ExpectSameBits(l, b, "large vs batch");
  ExpectSameBits(l, cpu, "large vs cpu");
}

TEST(LargeScene, StopsOnAWatchAtTheCpuStep) {
  if (DeviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  // The piston force reaches 1 mN within kSteps in the eight-bead scene (CPU, step by step).
  const SystemSpec spec = EightBeads();
  constexpr double kStop = 1e-3;
  BackendOptions bo;
  bo.threads = 1;
  auto cpu = CreateCpuBackend(spec, bo);
  ASSERT_TRUE(cpu.ok()) << cpu.status();
  constexpr std::uint32_t piston = 1;
  std::uint64_t stop_cpu = 0;
  while ((*cpu)->steps() < kSteps) {
    ASSERT_LT((*cpu)->Advance(AdvanceRequest{1, {}}).diverged_particle, 0);
    if ((*cpu)->wall_force(piston).z >= kStop) {
      stop_cpu = (*cpu)->steps();
      break;
    }
  }
  ASSERT_GT(stop_cpu, 0u) << "the piston force never reached the stop force";
  BatchOptions o;
  o.large_scene = true;
  auto large = CudaBatch::Create({&spec}, o);
  ASSERT_TRUE(large.ok()) << large.status();
  ASSERT_TRUE((*large)->Run({MemberRequest{kSteps, {{piston, 2, 1.0, kStop}}}}).ok());
  EXPECT_EQ((*large)->state(0).status, kMemberWatch);
  EXPECT_EQ((*large)->state(0).steps, stop_cpu);
  EXPECT_EQ((*large)->wall_force(0, piston).z, (*cpu)->wall_force(piston).z);
}

TEST(LargeScene, RefusesASceneThatDoesNotFitBeforeAllocating) {
  if (DeviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  const SystemSpec spec = EightBeads();
  auto before = QueryDevice(0);
  ASSERT_TRUE(before.ok()) << before.status();
  BatchOptions o;
  o.large_scene = true;
  o.pairs_per_particle = 1u << 22;  // 448 × 4.2e6 pair slots × 170 B ≈ 320 GB: beyond any card
  auto large = CudaBatch::Create({&spec}, o);
  ASSERT_FALSE(large.ok());
  EXPECT_EQ(large.status().code(), absl::StatusCode::kResourceExhausted) << large.status();
  EXPECT_NE(large.status().message().find("large scene"), std::string::npos) << large.status();
  auto after = QueryDevice(0);
  ASSERT_TRUE(after.ok()) << after.status();
  // Nothing of the scene was allocated: free memory moved by at most the module load (the
  // kernels load lazily on first use), not by the ~320 GB asked for.
  EXPECT_GE(after->free_bytes + (64ull << 20), before->free_bytes);
}

}  // namespace
}  // namespace bpmcal::cuda
