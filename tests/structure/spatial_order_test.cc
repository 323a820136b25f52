// MortonOrder: Z-order of cell coordinates, x in the lowest interleaved bit, then y, then z.
#include "solver/structure/spatial_order.h"

#include <cstdio>
#include <vector>

#include "gtest/gtest.h"
#include "solver/structure/agglomerate.h"

namespace bpmcal {
namespace {

// The 8 corners of a unit cube (cells of edge 1) have Morton keys x + 2y + 4z, so the order
// is fixed by hand: key 0 = (0,0,0), 1 = (1,0,0), 2 = (0,1,0), 3 = (1,1,0), 4 = (0,0,1), ...
TEST(MortonOrder, CubeCornersInZOrder) {
  // Input index -> corner (x, y, z); keys: 7, 0, 5, 2, 4, 1, 6, 3.
  const std::vector<Vec3> p = {{1, 1, 1}, {0, 0, 0}, {1, 0, 1}, {0, 1, 0},
                               {0, 0, 1}, {1, 0, 0}, {0, 1, 1}, {1, 1, 0}};
  const std::vector<std::uint32_t> expected = {1, 5, 3, 7, 4, 2, 6, 0};
  EXPECT_EQ(MortonOrder(p, 1.0), expected);
}

// Interleaving beyond one bit: cell (2, 0, 0) has key 8 (bit 3), above (1, 1, 1) with key 7.
TEST(MortonOrder, HigherBitsInterleave) {
  const std::vector<Vec3> p = {{2.5, 0.5, 0.5}, {1.5, 1.5, 1.5}, {0.5, 0.5, 0.5}};
  const std::vector<std::uint32_t> expected = {2, 1, 0};
  EXPECT_EQ(MortonOrder(p, 1.0), expected);
}

// Centres in one cell keep their input order (stable sort), so the result is deterministic.
TEST(MortonOrder, TiesKeepInputOrder) {
  const std::vector<Vec3> p = {{0.1, 0.1, 0.1}, {0.9, 0.2, 0.3}, {0.5, 0.5, 0.5}};
  const std::vector<std::uint32_t> expected = {0, 1, 2};
  EXPECT_EQ(MortonOrder(p, 1.0), expected);
}

// A generated agglomerate is stored in Z-order: consecutive particles are near each other.
// For a random order the mean distance between consecutive centres is ~ the mean distance
// between two random points of the ball, 36/35 R ≈ 1.03 R (R = 1.64 mm); in Z-order with cells
// of one diameter it must be far below that: we require < 0.5 R (measured 0.28 R for seed 3).
TEST(MortonOrder, AgglomerateIsStoredInZOrder) {
  v1::Scene scene;
  scene.add_materials()->set_youngs_modulus_pa(5e6);
  v1::AgglomerateSpec* a = scene.mutable_agglomerate();
  a->set_diameter_m(3.28e-3);
  a->set_particle_radius_m(152.5e-6);
  a->set_solid_fraction(0.555);
  a->set_seed(3);
  absl::StatusOr<v1::Scene> out = ExpandAgglomerate(scene, nullptr);
  ASSERT_TRUE(out.ok()) << out.status();
  double sum = 0.0;
  for (int k = 1; k < out->particles_size(); ++k) {
    const auto& p = out->particles(k - 1).position_m();
    const auto& q = out->particles(k).position_m();
    sum += Norm(Vec3{p.x() - q.x(), p.y() - q.y(), p.z() - q.z()});
  }
  const double mean = sum / (out->particles_size() - 1);
  EXPECT_LT(mean, 0.5 * 1.64e-3) << "mean consecutive distance " << mean;
  std::printf("[measured] mean consecutive distance %.3g R\n", mean / 1.64e-3);
}

}  // namespace
}  // namespace bpmcal
