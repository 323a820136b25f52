#include "solver/structure/bonds.h"

#include <cmath>

#include "gtest/gtest.h"

namespace bpmcal {
namespace {

// A 3 x 3 x 3 simple cubic lattice of spheres r = 1 m with spacing a = 2.05 m.
// Hand count: nearest neighbours (gap 0.05) 3 axes x 9 rows x 2 = 54 pairs; face diagonals
// (distance a sqrt 2, gap 0.8991) 9 planes x 8 = 72 pairs; body diagonals (a sqrt 3, gap
// 1.5507) 4 per unit cube x 8 unit cubes = 32; the next shell (2a along an axis) has gap 2.1.
struct Lattice {
  std::vector<Vec3> x;
  std::vector<double> r;
};

Lattice CubicLattice(double a) {
  Lattice l;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        l.x.push_back({a * i, a * j, a * k});
        l.r.push_back(1.0);
      }
  return l;
}

TEST(BondsByGap, CubicLatticeNearestNeighboursOnly) {
  const Lattice l = CubicLattice(2.05);
  const auto bonds = BondsByGap(l.x, l.r, 0.0, 0.1);  // only gap 0.05 qualifies
  ASSERT_EQ(bonds.size(), 54u);
  for (const auto& b : bonds) {
    EXPECT_LT(b.i, b.j);
    EXPECT_DOUBLE_EQ(b.length_m, 2.05);  // L0 = centre distance = a (sum of exact multiples)
  }
  // Ascending (i, j) order: the first bonds are those of particle 0: +x (1), +y (3), +z (9).
  EXPECT_EQ(bonds[0].i, 0u);
  EXPECT_EQ(bonds[0].j, 1u);
  EXPECT_EQ(bonds[1].j, 3u);
  EXPECT_EQ(bonds[2].j, 9u);
}

TEST(BondsByGap, CubicLatticeWithFaceDiagonals) {
  const Lattice l = CubicLattice(2.05);
  // [0, 0.9] includes gaps 0.05 and 0.8991 but not 1.5507: 54 + 72 = 126 pairs.
  EXPECT_EQ(BondsByGap(l.x, l.r, 0.0, 0.9).size(), 126u);
  // [0.06, 0.9]: the face diagonals only.
  EXPECT_EQ(BondsByGap(l.x, l.r, 0.06, 0.9).size(), 72u);
  // [0, 1.6]: + the 32 body diagonals = 158 (second axis neighbours have gap 2.1, excluded).
  EXPECT_EQ(BondsByGap(l.x, l.r, 0.0, 1.6).size(), 158u);
}

TEST(BondsByGap, RangeEndsAreInclusiveAndSharp) {
  // Pairs (r = 1e-4 m) with gaps placed 1 nm inside and outside [g_min, g_max] = [-1e-7, 5e-5].
  // Pair 0-1: gap 5e-5 - 1e-9 (in); 2-3: 5e-5 + 1e-9 (out); 4-5: -1e-7 + 1e-9 (in);
  // 6-7: -1e-7 - 1e-9 (out). Pairs are 1 m apart from each other.
  const double r = 1e-4;
  const double gaps[4] = {5e-5 - 1e-9, 5e-5 + 1e-9, -1e-7 + 1e-9, -1e-7 - 1e-9};
  std::vector<Vec3> x;
  std::vector<double> radii;
  for (int p = 0; p < 4; ++p) {
    x.push_back({1.0 * p, 0.0, 0.0});
    x.push_back({1.0 * p, 2 * r + gaps[p], 0.0});
    radii.insert(radii.end(), {r, r});
  }
  const auto bonds = BondsByGap(x, radii, -1e-7, 5e-5);
  ASSERT_EQ(bonds.size(), 2u);
  EXPECT_EQ(bonds[0].i, 0u);
  EXPECT_EQ(bonds[0].j, 1u);
  EXPECT_EQ(bonds[1].i, 4u);
  EXPECT_EQ(bonds[1].j, 5u);
}

TEST(BondsByGap, PolydisperseGapUsesBothRadii) {
  // r 1 and 3 at distance 4.5: gap 0.5. Bonded for g_max 0.5, not for 0.49.
  const std::vector<Vec3> x = {{0, 0, 0}, {4.5, 0, 0}};
  const std::vector<double> r = {1.0, 3.0};
  EXPECT_EQ(BondsByGap(x, r, 0.0, 0.5).size(), 1u);
  EXPECT_EQ(BondsByGap(x, r, 0.0, 0.49).size(), 0u);
}

TEST(LargestOverlap, HandBuiltPairs) {
  // Overlaps: 0-1 0.1 (distance 1.9 for r 1 + 1), 2-3 0.3 (distance 1.7); 0.3 is the largest.
  const std::vector<Vec3> x = {{0, 0, 0}, {1.9, 0, 0}, {10, 0, 0}, {11.7, 0, 0}};
  const std::vector<double> r(4, 1.0);
  EXPECT_NEAR(LargestOverlap(x, r), 0.3, 1e-12);
  EXPECT_EQ(LargestOverlap({{0, 0, 0}, {5, 0, 0}}, {1.0, 1.0}), 0.0);  // separated: 0
}

}  // namespace
}  // namespace bpmcal
