// The CPU backend's load kernels exist for three instruction sets (SSE2 and AVX2 with 4-wide
// packs, AVX-512 with 8-wide packs; solver/backend/cpu/kernels.cc). Each lane performs the
// scalar law's IEEE operations, so every kernel must give the same bits (determinism:
// same inputs -> same bits whatever CPU the run lands on). Each test forces every kernel the
// CPU supports (SetCpuKernelIsa) on the same scene and compares the whole results byte for
// byte, no tolerance. The scene is chosen to reach every branch of the laws: two particle
// materials (the lanes of a pack then hold different contact constants), sticking and sliding
// contacts, rolling resistance, bonds that yield, a plane wall, both tangential-limit and both
// contact-arm rules (bpmcal's defaults and compatibility = musen).
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "solver/backend/cpu/system.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

using physics_testing::AddBond;
using physics_testing::AddMaterial;
using physics_testing::AddParticle;
using physics_testing::AddPlane;
using physics_testing::DeterministicBytes;
using physics_testing::SetContactLaw;

constexpr double kR = 100e-6;  // nominal radius [m]

// 4 x 4 x 4 spheres of two materials on a lattice of spacing 2.1 r, radii within ±1 %, all
// moving towards the centre (1 m/s at the corners, plus 0.02 m/s at random) with random spins
// (2000 rad/s), so that they collide and pile up; bonds along x that yield at 0.2 % strain;
// gravity and a floor plane under the lowest layer.
v1::SimulationSpec Scene(bool musen) {
  v1::Scene scene;
  AddMaterial(&scene, "soft", 5e6, 0.2, 90.0);
  AddMaterial(&scene, "stiff", 2e7, 0.3, 500.0);
  AddMaterial(&scene, "steel", 210e9, 0.3, 7800.0);
  SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.4, 0.2);
  SetContactLaw(scene.mutable_wall_contact(), 0.5, 0.3, 0.1);
  physics_testing::SetTable2BondLaw(scene.mutable_bond_law());
  scene.mutable_bond_law()->set_yield_strain(0.002);
  scene.mutable_gravity_m_s2()->set_z(-9.81);
  if (musen) scene.set_compatibility(v1::COMPATIBILITY_MUSEN);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double a = 2.1 * kR;
  const Vec3 centre{1.5 * a, 1.5 * a, 1.5 * a + 1.2 * kR};
  for (int z = 0; z < 4; ++z) {
    for (int y = 0; y < 4; ++y) {
      for (int x = 0; x < 4; ++x) {
        const Vec3 p{a * x, a * y, a * z + 1.2 * kR};
        const Vec3 v = -1.0 * (1.0 / Norm(centre - Vec3{0.0, 0.0, 1.2 * kR})) * (p - centre) +
                       Vec3{0.02 * u(rng), 0.02 * u(rng), 0.02 * u(rng)};
        const Vec3 w{2000.0 * u(rng), 2000.0 * u(rng), 2000.0 * u(rng)};
        AddParticle(&scene, p, v, w, kR * (1.0 + 0.01 * u(rng)), (x + y + z) % 2);
      }
    }
  }
  for (std::uint32_t i = 0; i < 64; ++i) {
    if (i % 4 != 3) AddBond(&scene, i, i + 1, 0.5 * kR, 0.0);
  }
  AddPlane(&scene, "floor", {0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 2);
  const double dt = 5e-8, end = 6e-4;
  v1::SimulationSpec spec = physics_testing::MakeDynamicSpec(
      scene, dt, end, physics_testing::StepAlignedTimes(dt, 400, 400, end));
  spec.mutable_scenario()->mutable_dynamic()->set_record_contacts(true);
  spec.mutable_scenario()->mutable_dynamic()->set_record_bonds(true);
  return spec;
}

struct Outcome {
  std::string bytes, device;
  int contacts = 0, sliding = 0, yielded = 0;
};

Outcome Run(const v1::SimulationSpec& spec, CpuKernelIsa isa) {
  SetCpuKernelIsa(isa);
  RunOptions opt;
  opt.threads = 1;
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec, opt);
  SetCpuKernelIsa(CpuKernelIsa::kAuto);
  Outcome o;
  EXPECT_TRUE(r.ok()) << r.status();
  if (!r.ok()) return o;
  o.device = r->facts().device();
  for (const v1::StateSample& s : r->states()) {
    for (const v1::ContactSample& c : s.contacts()) {
      ++o.contacts;
      const Vec3 fn = physics_testing::FromProto(c.normal_force_n());
      const Vec3 ft = physics_testing::FromProto(c.tangential_force_n());
      // At the Coulomb limit μ_s |F_n| (μ_s 0.4 between particles, 0.3 at the wall).
      if (Norm(ft) > 0.299 * Norm(fn) && Norm(fn) > 0.0) ++o.sliding;
    }
    for (const v1::BondSample& b : s.bonds()) o.yielded += b.state() != v1::BOND_STATE_INTACT;
  }
  physics_testing::ClearNondeterministicFacts(&*r);
  o.bytes = DeterministicBytes(*r);
  return o;
}

void ExpectAllKernelsAgree(bool musen) {
  const v1::SimulationSpec spec = Scene(musen);
  const Outcome ref = Run(spec, CpuKernelIsa::kBaseline);
  ASSERT_FALSE(ref.bytes.empty());
  EXPECT_NE(ref.device.find("baseline kernels"), std::string::npos) << ref.device;
  // The scene does reach the branches it is meant to.
  EXPECT_GT(ref.contacts, 100);
  EXPECT_GT(ref.sliding, 0);
  EXPECT_GT(ref.yielded, 0);
  std::printf("contacts sampled %d, at the Coulomb limit %d, yielded bond samples %d\n",
              ref.contacts, ref.sliding, ref.yielded);
  for (CpuKernelIsa isa : {CpuKernelIsa::kAvx2, CpuKernelIsa::kAvx512}) {
    SetCpuKernelIsa(isa);
    const bool supported = ResolvedCpuKernelIsa() == isa;
    SetCpuKernelIsa(CpuKernelIsa::kAuto);
    if (!supported) {
      std::printf("%s: not supported by this CPU, skipped\n", CpuKernelIsaName(isa));
      continue;
    }
    const Outcome o = Run(spec, isa);
    EXPECT_NE(o.device.find(std::string(CpuKernelIsaName(isa)) + " kernels"), std::string::npos)
        << o.device;
    EXPECT_TRUE(o.bytes == ref.bytes) << CpuKernelIsaName(isa) << " differs from baseline";
  }
}

TEST(KernelIsa, EveryKernelGivesTheSameBitsWithDefaultRules) { ExpectAllKernelsAgree(false); }

TEST(KernelIsa, EveryKernelGivesTheSameBitsWithMusenRules) { ExpectAllKernelsAgree(true); }

TEST(KernelIsa, UnsupportedRequestFallsBackAndAutoIsTheWidest) {
  SetCpuKernelIsa(CpuKernelIsa::kAuto);
  const CpuKernelIsa best = ResolvedCpuKernelIsa();
  EXPECT_NE(best, CpuKernelIsa::kAuto);
  SetCpuKernelIsa(CpuKernelIsa::kAvx512);
  const CpuKernelIsa got = ResolvedCpuKernelIsa();
  SetCpuKernelIsa(CpuKernelIsa::kAuto);
  EXPECT_EQ(got, best);  // the widest is AVX-512 where supported, else what the CPU has
  SetCpuKernelIsa(CpuKernelIsa::kBaseline);
  EXPECT_EQ(ResolvedCpuKernelIsa(), CpuKernelIsa::kBaseline);
  SetCpuKernelIsa(CpuKernelIsa::kAuto);
}

}  // namespace
}  // namespace bpmcal
