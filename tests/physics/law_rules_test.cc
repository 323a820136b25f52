// Resolution of the MUSEN law switches (physics.md §2.5): ResolveLawRules is the one place
// where compatibility and the explicit rules meet; each rule's effect is tested on its own in
// tests/model/contact_test.cc (Coulomb rule, contact arm), walls_test.cc (wall rule),
// oblique_impact_test.cc (Coulomb rule in impacts) and below (bonded contact).
#include <cmath>

#include "common/formats/scene_laws.h"
#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

using physics_testing::AddMaterial;
using physics_testing::AddParticle;
using physics_testing::FromProto;

TEST(LawRulesTest, DefaultsAreBpmcals) {
  const LawRules r = ResolveLawRules(v1::Scene{});
  EXPECT_EQ(r.tangential_limit, TangentialLimitRule::kTotal);
  EXPECT_EQ(r.contact_arm, ContactArmRule::kReduced);
  EXPECT_EQ(r.wall_contact, WallSideRule::kOneSided);
  EXPECT_EQ(r.bonded_contact, BondedContactRule::kAfterYield);
  EXPECT_EQ(r.overlap_warning_ratio, 0.5);
}

TEST(LawRulesTest, MusenSetsEveryRuleAndAnExplicitRuleWins) {
  v1::Scene s;
  s.set_compatibility(v1::COMPATIBILITY_MUSEN);
  LawRules r = ResolveLawRules(s);
  EXPECT_EQ(r.tangential_limit, TangentialLimitRule::kSpringOnly);
  EXPECT_EQ(r.contact_arm, ContactArmRule::kRadius);
  EXPECT_EQ(r.wall_contact, WallSideRule::kTwoSided);
  EXPECT_EQ(r.bonded_contact, BondedContactRule::kAlways);
  s.set_tangential_limit(v1::TANGENTIAL_LIMIT_TOTAL);
  s.set_contact_arm(v1::CONTACT_ARM_REDUCED);
  s.set_wall_contact_rule(v1::WALL_CONTACT_RULE_ONE_SIDED);
  s.set_bonded_contact(v1::BONDED_CONTACT_NEVER);
  s.set_overlap_warning_ratio(0.2);
  r = ResolveLawRules(s);
  EXPECT_EQ(r.tangential_limit, TangentialLimitRule::kTotal);
  EXPECT_EQ(r.contact_arm, ContactArmRule::kReduced);
  EXPECT_EQ(r.wall_contact, WallSideRule::kOneSided);
  EXPECT_EQ(r.bonded_contact, BondedContactRule::kNever);
  EXPECT_EQ(r.overlap_warning_ratio, 0.2);
  // Each MUSEN rule can also be chosen alone under bpmcal defaults.
  v1::Scene one;
  one.set_contact_arm(v1::CONTACT_ARM_RADIUS);
  r = ResolveLawRules(one);
  EXPECT_EQ(r.contact_arm, ContactArmRule::kRadius);
  EXPECT_EQ(r.tangential_limit, TangentialLimitRule::kTotal);
  EXPECT_EQ(r.wall_contact, WallSideRule::kOneSided);
}

TEST(LawRulesTest, MusenCompatibilityLetsAnIntactBondedPairTouch) {
  // Two particles (r = 1 mm, E 100 MPa, ν 0.3) overlapping by ξ = 2 µm, joined by an intact
  // bond whose L0 is their distance (no bond force at t = 0). Default (after_yield): no
  // contact, zero force. compatibility = musen (bonded_contact = always): the Hertz force
  // (4/3) E* sqrt(r*) ξ^1.5 with E* = E/(2(1 − ν²)), r* = r/2. 1e-12 relative.
  const double r = 1e-3, e = 1e8, nu = 0.3, xi = 2e-6;
  for (bool musen : {false, true}) {
    v1::Scene scene;
    AddMaterial(&scene, "soft", e, nu, 1000.0);
    physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.3, 0.0);
    physics_testing::SetTable2BondLaw(scene.mutable_bond_law());
    if (musen) scene.set_compatibility(v1::COMPATIBILITY_MUSEN);
    AddParticle(&scene, {0, 0, 0}, {}, {}, r, 0);
    AddParticle(&scene, {0, 0, 2 * r - xi}, {}, {}, r, 0);
    physics_testing::AddBond(&scene, 0, 1, 0.5 * r, 0.0);
    auto result = RunSimulation(physics_testing::MakeDynamicSpec(scene, 1e-9, 1e-9, {0.0}),
                                physics_testing::OnTestBackend());
    ASSERT_TRUE(result.ok()) << result.status();
    const double fz = FromProto(result->states(0).particles(1).force_n()).z;
    const double hertz =
        (4.0 / 3.0) * e / (2.0 * (1.0 - nu * nu)) * std::sqrt(0.5 * r) * std::pow(xi, 1.5);
    if (musen) {
      EXPECT_NEAR(fz, hertz, 1e-12 * hertz);
    } else {
      EXPECT_EQ(fz, 0.0);
    }
  }
}

}  // namespace
}  // namespace bpmcal
