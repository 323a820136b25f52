// Plane-wall rules (physics.md §2.4, §2.5) and the large-overlap report.
//   one_sided: ξ = r − n·(x − p), force along n;
//   two_sided (MUSEN's plates): ξ = r − |n·(x − p)|, force pointing to the particle's side.
// Hertz force against the plane: F = (4/3) E* sqrt(r) ξ^1.5 (r* = r, Johnson eq. 4.23).
#include <cmath>

#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

using physics_testing::AddMaterial;
using physics_testing::AddParticle;
using physics_testing::AddPlane;
using physics_testing::FromProto;

constexpr double kR = 1e-3, kE = 1e8, kNu = 0.3, kSteelE = 210e9, kSteelNu = 0.3;

// A resting sphere whose centre sits at height h below/above the plane z = 0 (normal +z).
// Records the state at t = 0 and runs one step of 1 ns.
v1::SimulationResult RunAt(double h, v1::Compatibility compat, v1::WallContactRule rule,
                           double warning_ratio = 0.0) {
  v1::Scene scene;
  AddMaterial(&scene, "soft", kE, kNu, 1000.0);
  AddMaterial(&scene, "steel", kSteelE, kSteelNu, 7800.0);
  physics_testing::SetContactLaw(scene.mutable_wall_contact(), 0.5, 0.3, 0.0);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.3, 0.0);
  scene.set_compatibility(compat);
  scene.set_wall_contact_rule(rule);
  scene.set_overlap_warning_ratio(warning_ratio);
  AddParticle(&scene, {0, 0, h}, {}, {}, kR, 0);
  AddPlane(&scene, "plate", {0, 0, 0}, {0, 0, 1}, 1);
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(scene, 1e-9, 1e-9, {0.0}, true),
                              physics_testing::OnTestBackend());
  EXPECT_TRUE(result.ok()) << result.status();
  return result.ok() ? *std::move(result) : v1::SimulationResult{};
}

double Hertz(double xi) {
  return (4.0 / 3.0) * physics_testing::EffectiveModulus(kE, kNu, kSteelE, kSteelNu) *
         std::sqrt(kR) * std::pow(xi, 1.5);
}

double ForceZ(const v1::SimulationResult& r) {
  return r.states_size() > 0 ? FromProto(r.states(0).particles(0).force_n()).z : NAN;
}

TEST(WallRuleTest, CentrePushedThroughAPlaneOneSidedVersusTwoSided) {
  // Centre 0.9 r below the plane. one_sided: ξ = r − (−0.9 r) = 1.9 r, pushed back up (+z);
  // two_sided: ξ = r − 0.9 r = 0.1 r from the far side, pushed down (−z). 1e-12 relative.
  const double h = -0.9 * kR;
  const v1::SimulationResult one =
      RunAt(h, v1::COMPATIBILITY_UNSPECIFIED, v1::WALL_CONTACT_RULE_UNSPECIFIED);
  EXPECT_NEAR(ForceZ(one), Hertz(1.9 * kR), 1e-12 * Hertz(1.9 * kR));
  const v1::SimulationResult two =
      RunAt(h, v1::COMPATIBILITY_UNSPECIFIED, v1::WALL_CONTACT_RULE_TWO_SIDED);
  EXPECT_NEAR(ForceZ(two), -Hertz(0.1 * kR), 1e-12 * Hertz(0.1 * kR));
  // compatibility = musen implies two_sided; an explicit rule wins over it.
  EXPECT_EQ(ForceZ(RunAt(h, v1::COMPATIBILITY_MUSEN, v1::WALL_CONTACT_RULE_UNSPECIFIED)),
            ForceZ(two));
  EXPECT_EQ(ForceZ(RunAt(h, v1::COMPATIBILITY_MUSEN, v1::WALL_CONTACT_RULE_ONE_SIDED)),
            ForceZ(one));
  // On the particles' side both rules agree (centre 0.95 r above: ξ = 0.05 r, force +z).
  EXPECT_EQ(
      ForceZ(RunAt(0.95 * kR, v1::COMPATIBILITY_UNSPECIFIED, v1::WALL_CONTACT_RULE_TWO_SIDED)),
      ForceZ(RunAt(0.95 * kR, v1::COMPATIBILITY_UNSPECIFIED, v1::WALL_CONTACT_RULE_ONE_SIDED)));
}

TEST(WallRuleTest, LargeOverlapsAreCountedInTheRunFacts) {
  // The one-sided case above has ξ/r = 1.9 > 0.5 (default threshold) from t = 0: one contact,
  // largest ratio 1.9 (after one step of 1 ns the centre has moved by < 1e-9 r), first at 0.
  const v1::SimulationResult one =
      RunAt(-0.9 * kR, v1::COMPATIBILITY_UNSPECIFIED, v1::WALL_CONTACT_RULE_UNSPECIFIED);
  const v1::OverlapWarning& w = one.facts().overlaps();
  EXPECT_EQ(w.threshold_ratio(), 0.5);
  EXPECT_EQ(w.contacts(), 1u);
  EXPECT_NEAR(w.max_ratio(), 1.9, 1e-6);
  EXPECT_EQ(w.first_time_s(), 0.0);
  // Two-sided: ξ/r = 0.1, below the default threshold: nothing counted, ratio still reported.
  const v1::SimulationResult two =
      RunAt(-0.9 * kR, v1::COMPATIBILITY_UNSPECIFIED, v1::WALL_CONTACT_RULE_TWO_SIDED);
  EXPECT_EQ(two.facts().overlaps().contacts(), 0u);
  EXPECT_NEAR(two.facts().overlaps().max_ratio(), 0.1, 1e-6);
  // A lower threshold (0.05) counts it.
  const v1::SimulationResult low =
      RunAt(-0.9 * kR, v1::COMPATIBILITY_UNSPECIFIED, v1::WALL_CONTACT_RULE_TWO_SIDED, 0.05);
  EXPECT_EQ(low.facts().overlaps().threshold_ratio(), 0.05);
  EXPECT_EQ(low.facts().overlaps().contacts(), 1u);
}

}  // namespace
}  // namespace bpmcal
