#include "solver/structure/packing.h"

#include <cmath>
#include <cstring>
#include <vector>

#include "gtest/gtest.h"

namespace bpmcal {
namespace {

// The paper's bead (physics.md §1): D_a 3.28 mm, r 152.5 µm, N = round(0.555 (1640/152.5)^3)
// = round(690.3) = 690.
PackingParams PaperBead(std::uint64_t seed) {
  PackingParams p;
  p.center_m = {1e-3, -2e-3, 5e-4};  // off-origin, to test that the centre is honoured
  p.envelope_radius_m = 1.64e-3;
  p.particle_radius_m = 152.5e-6;
  p.count = 690;
  p.seed = seed;
  p.overlap_tolerance_m = 1e-7;
  p.max_iterations = 100000;
  return p;
}

TEST(PackSpheresInSphere, PaperBeadConvergesWithoutOverlapInsideTheSphere) {
  const PackingParams params = PaperBead(1);
  const PackingResult res = PackSpheresInSphere(params);
  ASSERT_EQ(res.positions_m.size(), 690u);
  EXPECT_TRUE(res.converged);
  EXPECT_GT(res.iterations, 0u);  // random centres always overlap at phi 0.555
  EXPECT_LT(res.max_overlap_m, 1e-7);
  // Independent O(N^2) check of the overlap the packer reports: every pair's overlap
  // 2r - d < tolerance, and the largest one equals max_overlap_m (same formula, same bits).
  double largest = 0.0;
  for (std::size_t i = 0; i < res.positions_m.size(); ++i)
    for (std::size_t j = i + 1; j < res.positions_m.size(); ++j)
      largest = std::max(largest, 2 * 152.5e-6 - Norm(res.positions_m[i] - res.positions_m[j]));
  EXPECT_LT(largest, 1e-7);
  EXPECT_NEAR(largest, res.max_overlap_m, 1e-18);
  // All spheres inside the envelope: |x - c| + r <= R, up to rounding of the projection
  // (a few ulps of 1.6e-3 m; 1e-15 m allows ~5000 ulps).
  for (const Vec3& x : res.positions_m)
    EXPECT_LE(Norm(x - params.center_m) + 152.5e-6, 1.64e-3 + 1e-15);
}

TEST(PackSpheresInSphere, SameSeedSameBitsDifferentSeedDifferentPacking) {
  const PackingResult a = PackSpheresInSphere(PaperBead(7));
  const PackingResult b = PackSpheresInSphere(PaperBead(7));
  const PackingResult c = PackSpheresInSphere(PaperBead(8));
  ASSERT_EQ(a.positions_m.size(), b.positions_m.size());
  EXPECT_EQ(0, std::memcmp(a.positions_m.data(), b.positions_m.data(),
                           a.positions_m.size() * sizeof(Vec3)));
  EXPECT_EQ(a.iterations, b.iterations);
  // A different seed moves every particle (a coincidence has probability ~0).
  int same = 0;
  for (std::size_t k = 0; k < a.positions_m.size(); ++k)
    same += Norm(a.positions_m[k] - c.positions_m[k]) == 0.0;
  EXPECT_EQ(same, 0);
}

TEST(PackSpheresInSphere, ImpossibleDensityStopsAtTheIterationLimit) {
  // 30 spheres of r = 0.3 in R = 1 would have solid fraction 30 * 0.3^3 = 0.81, above the
  // densest packing of equal spheres (pi / sqrt(18) = 0.7405): they cannot be separated, so the
  // packer must report converged = false after exactly max_iterations sweeps, overlap > tolerance.
  PackingParams p;
  p.envelope_radius_m = 1.0;
  p.particle_radius_m = 0.3;
  p.count = 30;
  p.seed = 3;
  p.overlap_tolerance_m = 1e-9;
  p.max_iterations = 500;
  const PackingResult res = PackSpheresInSphere(p);
  EXPECT_FALSE(res.converged);
  EXPECT_EQ(res.iterations, 500u);
  EXPECT_GT(res.max_overlap_m, 1e-9);
}

// Issue 7 item 3: generation is cancellable and reports progress. cancelled and on_sweep are
// polled before sweeps 0, 16, 32, ...: a cancel answered true on the third poll stops the
// packing at exactly 2 x kPackingPollSweeps sweeps, and on_sweep saw sweeps 0 and 16 before.
TEST(PackSpheresInSphere, CancelStopsThePackingAtTheNextPoll) {
  PackingParams p;
  p.envelope_radius_m = 1.0;
  p.particle_radius_m = 0.3;
  p.count = 30;  // too dense to converge (see above), so only the cancel can stop it early
  p.seed = 3;
  p.overlap_tolerance_m = 1e-9;
  p.max_iterations = 100000;
  int polls = 0;
  std::vector<std::uint32_t> seen;
  p.cancelled = [&] { return ++polls == 3; };
  p.on_sweep = [&](std::uint32_t sweeps, double) { seen.push_back(sweeps); };
  const PackingResult res = PackSpheresInSphere(p);
  EXPECT_TRUE(res.cancelled);
  EXPECT_FALSE(res.converged);
  EXPECT_EQ(res.iterations, 2 * kPackingPollSweeps);
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{0, kPackingPollSweeps}));
}

TEST(PackSpheresInSphere, SingleSphereNeedsNoSweep) {
  PackingParams p;
  p.envelope_radius_m = 1.0;
  p.particle_radius_m = 0.5;
  p.count = 1;
  const PackingResult res = PackSpheresInSphere(p);
  ASSERT_EQ(res.positions_m.size(), 1u);
  EXPECT_TRUE(res.converged);
  EXPECT_EQ(res.iterations, 0u);
  EXPECT_LE(Norm(res.positions_m[0]), 0.5);  // inside R - r = 0.5
}

}  // namespace
}  // namespace bpmcal
