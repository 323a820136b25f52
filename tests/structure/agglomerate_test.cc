#include "solver/structure/agglomerate.h"

#include <cmath>
#include <numbers>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace bpmcal {
namespace {

using ::testing::HasSubstr;

v1::Scene PaperBeadScene(std::uint64_t seed) {
  v1::Scene scene;
  scene.add_materials()->set_name("aerogel");
  scene.mutable_agglomerate()->set_seed(seed);  // everything else: scene.proto defaults
  return scene;
}

TEST(ExpandAgglomerate, PaperBeadWithDefaults) {
  v1::StructureStats stats;
  absl::StatusOr<v1::Scene> out = ExpandAgglomerate(PaperBeadScene(1), &stats);
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_FALSE(out->has_agglomerate());
  EXPECT_EQ(out->materials_size(), 1);  // the rest of the scene is kept
  // N = round(0.555 (1.64 mm / 152.5 um)^3) = round(690.3) = 690 (physics.md §1).
  ASSERT_EQ(out->particles_size(), 690);
  EXPECT_EQ(stats.particles(), 690u);
  // Solid fraction = 690 (r / R)^3 = 690 (152.5 / 1640)^3 = 0.554788 (exact up to rounding).
  EXPECT_NEAR(stats.solid_fraction(), 690 * std::pow(152.5 / 1640.0, 3), 1e-12);
  EXPECT_TRUE(stats.packing_converged());
  EXPECT_LT(stats.max_overlap_m(), 1e-7);
  // Paper: 2656 bonds. Seeds 1..10 of this packer give 2624..2698 (mean 2662): accept +-5 %
  // of the paper's count, which the seed-to-seed spread (+-1.5 %) stays well inside.
  EXPECT_NEAR(static_cast<double>(out->bonds_size()), 2656.0, 0.05 * 2656);
  EXPECT_EQ(stats.bonds(), static_cast<unsigned>(out->bonds_size()));
  EXPECT_DOUBLE_EQ(stats.mean_coordination(), 2.0 * out->bonds_size() / 690.0);
  for (const v1::Particle& p : out->particles()) {
    EXPECT_EQ(p.radius_m(), 152.5e-6);
    EXPECT_EQ(p.material(), 0u);
    EXPECT_EQ(p.agglomerate(), 0u);
  }
  // Every bond: default radius 122.5 um, L0 = current centre distance, gap in [-0.1, 50] um.
  for (const v1::Bond& b : out->bonds()) {
    ASSERT_LT(b.i(), b.j());
    ASSERT_LT(b.j(), 690u);
    EXPECT_EQ(b.radius_m(), 122.5e-6);
    const auto& xi = out->particles(b.i()).position_m();
    const auto& xj = out->particles(b.j()).position_m();
    const double d = std::hypot(xi.x() - xj.x(), xi.y() - xj.y(), xi.z() - xj.z());
    EXPECT_NEAR(b.initial_length_m(), d, 1e-18);
    EXPECT_GE(d - 305e-6, -1e-7 - 1e-15);
    EXPECT_LE(d - 305e-6, 5e-5 + 1e-15);
  }
}

TEST(ExpandAgglomerate, SameSeedSameSceneDifferentSeedDifferentScene) {
  absl::StatusOr<v1::Scene> a = ExpandAgglomerate(PaperBeadScene(11), nullptr);
  absl::StatusOr<v1::Scene> b = ExpandAgglomerate(PaperBeadScene(11), nullptr);
  absl::StatusOr<v1::Scene> c = ExpandAgglomerate(PaperBeadScene(12), nullptr);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  // Serialized bytes compare every double bit for bit.
  EXPECT_EQ(a->SerializeAsString(), b->SerializeAsString());
  EXPECT_NE(a->SerializeAsString(), c->SerializeAsString());
}

TEST(ExpandAgglomerate, ParticleCountAndCentreAndGapOptions) {
  v1::Scene scene;
  auto* spec = scene.mutable_agglomerate();
  spec->set_diameter_m(2e-3);
  spec->set_particle_radius_m(2e-4);
  spec->set_particle_count(50);  // phi = 50 (0.2/1)^3 = 0.4
  spec->mutable_center_m()->set_z(0.01);
  spec->set_bond_gap_min_m(0.0);
  spec->set_bond_gap_max_m(0.0);  // only exact contacts: none in a random packing
  spec->set_bond_radius_m(1e-4);
  v1::StructureStats stats;
  absl::StatusOr<v1::Scene> out = ExpandAgglomerate(scene, &stats);
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->particles_size(), 50);
  EXPECT_NEAR(stats.solid_fraction(), 0.4, 1e-12);
  for (const v1::Particle& p : out->particles()) {
    const auto& x = p.position_m();
    EXPECT_LE(std::hypot(x.x(), x.y(), x.z() - 0.01) + 2e-4, 1e-3 + 1e-15);
  }
  // Bonds of gap exactly 0 would need a pair pushed to exact contact: measure zero.
  EXPECT_LE(out->bonds_size(), 2);
}

TEST(ExpandAgglomerate, UnsetAgglomerateReturnsSceneAndItsStats) {
  // Two spheres r = 1 mm touching (distance 2 mm) plus one at distance 1.9 mm from the second
  // (overlap 0.1 mm); one bond.
  v1::Scene scene;
  for (double x : {0.0, 2e-3, 3.9e-3}) {
    auto* p = scene.add_particles();
    p->mutable_position_m()->set_x(x);
    p->set_radius_m(1e-3);
  }
  auto* b = scene.add_bonds();
  b->set_i(0);
  b->set_j(1);
  v1::StructureStats stats;
  absl::StatusOr<v1::Scene> out = ExpandAgglomerate(scene, &stats);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->SerializeAsString(), scene.SerializeAsString());
  EXPECT_EQ(stats.particles(), 3u);
  EXPECT_EQ(stats.bonds(), 1u);
  EXPECT_NEAR(stats.mean_coordination(), 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(stats.max_overlap_m(), 1e-4, 1e-15);
  // An explicit scene has no envelope: no solid fraction (physics.md §3, issue 8).
  EXPECT_FALSE(stats.has_solid_fraction());
  EXPECT_TRUE(stats.packing_converged());
}

struct BadCase {
  const char* what;
  void (*edit)(v1::Scene&);
  const char* expected;
};

TEST(ExpandAgglomerate, BadSpecsNameTheField) {
  const BadCase cases[] = {
      {"negative radius", [](v1::Scene& s) { s.mutable_agglomerate()->set_particle_radius_m(-1); },
       "scene.agglomerate.particle_radius_m: must be > 0 and < diameter_m/2"},
      {"radius too large",
       [](v1::Scene& s) { s.mutable_agglomerate()->set_particle_radius_m(1.64e-3); },
       "scene.agglomerate.particle_radius_m: must be > 0 and < diameter_m/2"},
      {"negative diameter", [](v1::Scene& s) { s.mutable_agglomerate()->set_diameter_m(-3e-3); },
       "scene.agglomerate.diameter_m: must be > 0"},
      {"phi too high", [](v1::Scene& s) { s.mutable_agglomerate()->set_solid_fraction(0.8); },
       "scene.agglomerate.solid_fraction: must be > 0"},
      {"zero count", [](v1::Scene& s) { s.mutable_agglomerate()->set_particle_count(0); },
       "scene.agglomerate.particle_count: must be >= 1"},
      {"overfull count", [](v1::Scene& s) { s.mutable_agglomerate()->set_particle_count(1000); },
       "scene.agglomerate.particle_count: 1000 spheres give a solid fraction"},
      {"gap order",
       [](v1::Scene& s) {
         s.mutable_agglomerate()->set_bond_gap_min_m(1e-5);
         s.mutable_agglomerate()->set_bond_gap_max_m(0.0);
       },
       "scene.agglomerate.bond_gap_max_m: must be finite and >= bond_gap_min_m"},
      {"bond radius", [](v1::Scene& s) { s.mutable_agglomerate()->set_bond_radius_m(2e-4); },
       "scene.agglomerate.bond_radius_m: must be > 0 and <= particle_radius_m"},
      {"tolerance", [](v1::Scene& s) { s.mutable_agglomerate()->set_overlap_tolerance_m(-1); },
       "scene.agglomerate.overlap_tolerance_m: must be > 0"},
      {"with particles", [](v1::Scene& s) { s.add_particles()->set_radius_m(1e-4); },
       "scene.agglomerate: allowed only when scene.particles is empty"},
  };
  for (const BadCase& c : cases) {
    v1::Scene scene = PaperBeadScene(1);
    c.edit(scene);
    absl::StatusOr<v1::Scene> out = ExpandAgglomerate(scene, nullptr);
    ASSERT_FALSE(out.ok()) << c.what;
    EXPECT_EQ(out.status().code(), absl::StatusCode::kInvalidArgument) << c.what;
    EXPECT_THAT(std::string(out.status().message()), HasSubstr(c.expected)) << c.what;
  }
}

}  // namespace
}  // namespace bpmcal
