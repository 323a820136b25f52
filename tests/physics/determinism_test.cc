// Determinism (architecture.md principle 2, run.h contract): a simulation is a pure function
// of its spec. Same spec → the same bits; 1, 2 or 4 OpenMP threads → the same bits; the same
// agglomerate seed → the same structure; another seed → another structure and curve.
// "The same bits" is checked on the deterministic protobuf serialization of the whole
// SimulationResult, after clearing only the facts that describe the run environment
// (wall time, steps/s, thread count, device string). There is no tolerance: one flipped bit
// fails.
#include <cstdint>
#include <random>
#include <string>

#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

using physics_testing::DeterministicBytes;

// A 29-particle agglomerate (D = 1.2 mm, r = 150 µm, φ = 0.45) with the Table 2 laws of
// physics.md §5 except a low yield strain, hit by a fast piston (default 0.5 m/s: not quasi-static,
// which does not matter here) from 5 µm above and pushed 60 µm (5 % of D) so that bonds
// yield, Δt = 5e-8 s: ~2,600 steps, so that even 4 threads on a loaded 2-core machine finish
// in seconds.
v1::SimulationSpec CompactionSpec(std::uint64_t seed, double piston_velocity_m_s = 0.5) {
  v1::SimulationSpec spec;
  v1::Scene* scene = spec.mutable_scene();
  physics_testing::AddMaterial(scene, "aerogel", 5e6, 0.2, 90.0);
  physics_testing::AddMaterial(scene, "steel", 210e9, 0.3, 7800.0);
  physics_testing::SetContactLaw(scene->mutable_particle_contact(), 0.5, 0.4, 0.2);
  physics_testing::SetContactLaw(scene->mutable_wall_contact(), 0.5, 0.4, 0.2);
  v1::BondLaw* bond = scene->mutable_bond_law();
  bond->set_youngs_modulus_pa(4e6);
  bond->set_poisson_ratio(0.2);
  // ε_y = 0.5 % instead of the paper's 3.52 %, so that bonds yield within this short push
  // (the state changes are the most fragile part to keep thread-independent).
  bond->set_yield_strain(0.005);
  bond->set_softening_ratio(-0.9);
  bond->set_interlocking_ratio(30);
  v1::AgglomerateSpec* agg = scene->mutable_agglomerate();
  agg->set_diameter_m(1.2e-3);
  agg->set_particle_radius_m(150e-6);
  agg->set_solid_fraction(0.45);  // converges for seeds 3–5 (0.5 does not: D/2r is only 4)
  agg->set_seed(seed);
  agg->set_bond_radius_m(120e-6);
  v1::Scenario* sc = spec.mutable_scenario();
  sc->set_name("determinism");
  sc->set_time_step_s(5e-8);  // RecommendedTimeStep of these beads: 5.28e-8 s
  sc->mutable_compaction()->set_piston_velocity_m_s(piston_velocity_m_s);
  sc->mutable_compaction()->set_piston_material(1);
  sc->mutable_compaction()->set_initial_gap_m(5e-6);
  sc->mutable_compaction()->set_sample_displacement_m(1e-6);
  sc->mutable_stop()->set_max_displacement_m(60e-6);
  sc->mutable_stop()->set_max_time_s(0.01);  // safety net; the displacement stop comes first
  return spec;
}

RunOptions WithThreads(int threads) {
  RunOptions options;
  options.threads = threads;
  options.exact_threads = true;  // the team size under test, not the size rule's choice
  return options;
}

std::string RunBytes(const v1::SimulationSpec& spec, int threads) {
  auto result = RunSimulation(spec, physics_testing::OnTestBackend(WithThreads(threads)));
  EXPECT_TRUE(result.ok()) << result.status();
  if (!result.ok()) return "";
  EXPECT_GT(result->curve_size(), 10);  // the comparison is about a real curve
  // ... and about bond state changes (some bonds are quasi-broken at the stop).
  const auto& stats = result->bond_stats();
  EXPECT_TRUE(!stats.empty() && stats[stats.size() - 1].quasi_broken_compression() > 0);
  physics_testing::ClearNondeterministicFacts(&*result);
  return DeterministicBytes(*result);
}

TEST(DeterminismTest, SameSpecTwiceGivesIdenticalBits) {
  const v1::SimulationSpec spec = CompactionSpec(3);
  const std::string a = RunBytes(spec, 0);
  const std::string b = RunBytes(spec, 0);
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "two runs of one spec differ";
}

TEST(DeterminismTest, ThreadCountDoesNotChangeCompaction) {
  // 2 m/s: ~650 steps. OpenMP barriers are slow when 4 threads share 2 busy cores (tens of
  // seconds for 2,600 steps were seen under a loaded CI), and the bits do not care.
  const v1::SimulationSpec spec = CompactionSpec(3, 2.0);
  const std::string one = RunBytes(spec, 1);
  ASSERT_FALSE(one.empty());
  EXPECT_TRUE(one == RunBytes(spec, 2)) << "1 vs 2 threads differ";
  EXPECT_TRUE(one == RunBytes(spec, 4)) << "1 vs 4 threads differ";
}

// A dynamic run whose particles all move (random velocities on a bonded agglomerate, with
// contacts between bonded neighbours allowed), recorded at several times: states must be
// bit-identical for 1, 2 and 4 threads.
TEST(DeterminismTest, ThreadCountDoesNotChangeDynamicStates) {
  const v1::SimulationSpec compaction = CompactionSpec(5);
  v1::Scene scene = compaction.scene();
  scene.set_bonded_contact(v1::BONDED_CONTACT_ALWAYS);
  auto prepared = PrepareScene(scene, nullptr);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  std::mt19937_64 gen(99);
  auto uniform = [&gen] { return static_cast<double>(gen() >> 11) * 0x1.0p-52 - 1.0; };
  for (v1::Particle& p : *prepared->mutable_particles()) {
    *p.mutable_velocity_m_s() = physics_testing::ToProto({uniform(), uniform(), uniform()});
    *p.mutable_angular_velocity_rad_s() =
        physics_testing::ToProto({1e4 * uniform(), 1e4 * uniform(), 1e4 * uniform()});
  }
  const double dt = 5e-8;
  const v1::SimulationSpec spec =
      physics_testing::MakeDynamicSpec(*prepared, dt, 600 * dt, {200 * dt, 600 * dt});
  auto one = RunSimulation(spec, physics_testing::OnTestBackend(WithThreads(1)));
  ASSERT_TRUE(one.ok()) << one.status();
  ASSERT_EQ(one->states_size(), 2);
  for (int threads : {2, 4}) {
    auto many = RunSimulation(spec, physics_testing::OnTestBackend(WithThreads(threads)));
    ASSERT_TRUE(many.ok()) << many.status();
    ASSERT_EQ(many->states_size(), 2);
    for (int k = 0; k < 2; ++k) {
      EXPECT_TRUE(DeterministicBytes(one->states(k)) == DeterministicBytes(many->states(k)))
          << "state " << k << ": 1 vs " << threads << " threads differ";
    }
  }
}

TEST(DeterminismTest, AgglomerateSeedDecidesTheStructure) {
  const v1::Scene scene3 = CompactionSpec(3).scene();
  v1::StructureStats stats;
  auto a = PrepareScene(scene3, &stats);
  auto b = PrepareScene(scene3, nullptr);
  auto c = PrepareScene(CompactionSpec(4).scene(), nullptr);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_GT(a->particles_size(), 0);
  EXPECT_TRUE(stats.packing_converged()) << stats.DebugString();
  EXPECT_TRUE(DeterministicBytes(*a) == DeterministicBytes(*b)) << "same seed, other structure";
  // Another seed: at least the particle positions must differ (a random packing).
  bool differ = a->particles_size() != c->particles_size();
  for (int i = 0; !differ && i < a->particles_size(); ++i) {
    differ = DeterministicBytes(a->particles(i).position_m()) !=
             DeterministicBytes(c->particles(i).position_m());
  }
  EXPECT_TRUE(differ) << "seeds 3 and 4 gave the same packing";
}

TEST(DeterminismTest, OtherSeedGivesOtherCurve) {
  auto a = RunSimulation(CompactionSpec(3), physics_testing::OnTestBackend(WithThreads(1)));
  auto c = RunSimulation(CompactionSpec(4), physics_testing::OnTestBackend(WithThreads(1)));
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(c.ok()) << c.status();
  bool differ = a->curve_size() != c->curve_size();
  for (int k = 0; !differ && k < a->curve_size(); ++k) {
    differ = a->curve(k).piston_force_n() != c->curve(k).piston_force_n();
  }
  EXPECT_TRUE(differ) << "seeds 3 and 4 gave the same force curve";
}

}  // namespace
}  // namespace bpmcal
