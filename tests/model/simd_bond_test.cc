// The CPU backend runs the bond law on 4-wide packs (solver/backend/cpu/simd.h). Each lane
// must give exactly the bits of the scalar law (same IEEE operations, no FMA): compared
// bit for bit over a sequence of steps that crosses yield, softening and interlocking.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "solver/backend/cpu/simd.h"
#include "solver/model/bond.h"

namespace bpmcal {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(SimdBond, LanesMatchTheScalarLawBitForBit) {
  BondParams p;
  p.youngs_modulus = 4e6;
  p.shear_modulus = 4e6 / 2.4;
  const double r_b = 122.5e-6, l0 = 305e-6;
  const BondShape s = MakeBondShape(p, r_b, l0, 1e-9);
  BondShapeT<D4> s4;
  s4.l0 = s.l0, s4.inv_l0 = s.inv_l0, s4.ea = s.ea, s4.k_t = s.k_t;
  s4.k_tw = s.k_tw, s4.k_be = s.k_be, s4.c_n = s.c_n, s4.c_t = s.c_t;
  BondHistory h[4];
  BondHistoryT<D4> h4;
  h4.axis = {D4(1.0), D4(0.0), D4(0.0)};
  for (auto& hi : h) hi.axis = {1.0, 0.0, 0.0};
  // Lane l compresses at its own rate, so lanes pass through intact, softening and
  // quasi-broken states (final ε: 0, −0.03, −0.06, −0.09 for lanes 0..3).
  for (int step = 0; step < 200; ++step) {
    V3Generic<D4> xi, vi, wi, xj, vj, wj;
    BondLoads ref[4];
    for (int l = 0; l < 4; ++l) {
      const double eps = -0.00015 * l * step;
      const double ang = 1e-3 * step * (l + 1);
      const Vec3 x{l0 * (1 + eps) * std::cos(ang), l0 * (1 + eps) * std::sin(ang), 1e-6 * l};
      const Vec3 v{-0.01 * l, 0.02, 0.003 * step}, w{10.0 * l, -5.0, 2.0 + l};
      ref[l] = BeamBond(p, s, x, {}, v, {}, w, {1.0, 2.0, 3.0}, 1e-7, &h[l]);
      xi.x.v[l] = x.x, xi.y.v[l] = x.y, xi.z.v[l] = x.z;
      vi.x.v[l] = v.x, vi.y.v[l] = v.y, vi.z.v[l] = v.z;
      wi.x.v[l] = w.x, wi.y.v[l] = w.y, wi.z.v[l] = w.z;
      xj.x.v[l] = xj.y.v[l] = xj.z.v[l] = 0.0;
      vj.x.v[l] = vj.y.v[l] = vj.z.v[l] = 0.0;
      wj.x.v[l] = 1.0, wj.y.v[l] = 2.0, wj.z.v[l] = 3.0;
    }
    const BondLoadsT<D4> l4 = BeamBondT<D4>(p, s4, xi, xj, vi, vj, wi, wj, 1e-7, &h4);
    for (int l = 0; l < 4; ++l) {
      ASSERT_TRUE(SameBits(h4.shear.x.v[l], h[l].shear.x)) << "step " << step << " lane " << l;
      ASSERT_TRUE(SameBits(h4.bend.y.v[l], h[l].bend.y)) << "step " << step << " lane " << l;
      ASSERT_TRUE(SameBits(h4.twist.v[l], h[l].twist)) << "step " << step << " lane " << l;
      ASSERT_TRUE(SameBits(h4.plastic.v[l], h[l].plastic)) << "step " << step << " lane " << l;
      ASSERT_EQ(h4.state.v[l], h[l].state) << "step " << step << " lane " << l;
      ASSERT_TRUE(SameBits(l4.force_i.x.v[l], ref[l].force_i.x)) << "step " << step;
      ASSERT_TRUE(SameBits(l4.moment_i.z.v[l], ref[l].moment_i.z)) << "step " << step;
      ASSERT_TRUE(SameBits(l4.moment_j.y.v[l], ref[l].moment_j.y)) << "step " << step;
    }
  }
  // The paths did end elastic (lane 0), softening (lane 2) and quasi-broken (lane 3: −0.09 <
  // −0.0743, where the softening line reaches zero force).
  EXPECT_EQ(h[3].state, static_cast<double>(kBondQuasiBrokenCompression));
  EXPECT_EQ(h[0].state, static_cast<double>(kBondIntact));
  EXPECT_EQ(h[2].state, static_cast<double>(kBondIntact));
  EXPECT_LT(h[2].plastic, 0.0);
}

}  // namespace
}  // namespace bpmcal
