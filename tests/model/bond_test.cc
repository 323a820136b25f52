// Beam bond (physics.md §2.2): stiffnesses vs the beam formulas, objectivity under rigid
// rotation, Newton's third law and angular-momentum balance.
#include "solver/model/bond.h"

#include <gtest/gtest.h>

#include <cmath>

namespace bpmcal {
namespace {

// Table 2 bond: E_b 4 MPa, ν 0.2, r_b 122.5 µm between two r = 152.5 µm particles at contact.
constexpr double kE = 4e6, kNu = 0.2, kRb = 122.5e-6, kL0 = 305e-6, kDt = 5e-8;

BondParams Params() {
  BondParams p;
  p.youngs_modulus = kE;
  p.shear_modulus = kE / (2.0 * (1.0 + kNu));
  return p;  // Table 2 law defaults (ε_y 0.0352, β −0.9, α_b 30)
}

BondShape Shape() { return MakeBondShape(Params(), kRb, kL0, 1e-9); }

// A = π r_b², I_b = π r_b⁴/4 (physics.md §1).
const double kArea = M_PI * kRb * kRb;

BondHistory Fresh(Vec3 n) {
  BondHistory h;
  h.axis = n;
  return h;
}

const Vec3 kN = Vec3{2.0, 3.0, 6.0} / 7.0;                // unit axis of the test bond
const Vec3 kE1 = Vec3{3.0, -2.0, 0.0} / std::sqrt(13.0);  // unit, ⊥ kN

TEST(BeamBond, AxialStiffnessIsEbAOverL0) {
  // Stretch by δ = 1e-3 L0 (ε = 1e-3, elastic): F_i = −(E_b A/L0) δ n. 1e-12 relative.
  const BondParams p = Params();
  const BondShape s = Shape();
  BondHistory h = Fresh(kN);
  const double delta = 1e-3 * kL0;
  const Vec3 x_j{0.0, 0.0, 0.0}, x_i = (kL0 + delta) * kN;
  const BondLoads l = BeamBond(p, s, x_i, x_j, {}, {}, {}, {}, kDt, &h);
  const double k = kE * kArea / kL0;
  EXPECT_NEAR(Dot(l.force_i, kN), -k * delta, 1e-12 * k * delta);
  EXPECT_NEAR(Norm(l.force_i - Dot(l.force_i, kN) * kN), 0.0, 1e-12 * k * delta);
  EXPECT_NEAR(l.normal_stress, kE * 1e-3, 1e-9);  // σ = E_b ε, tension +
}

TEST(BeamBond, ShearStiffnessIsGbAOverL0) {
  // i moves at u ⊥ n for one step: ξ_b = u Δt, F_t = −(G_b A/L0) u Δt. Positions unchanged
  // (the increment comes from the velocity), so n does not turn. 1e-12 relative.
  const BondParams p = Params();
  const BondShape s = Shape();
  BondHistory h = Fresh(kN);
  const double u = 0.01;
  const BondLoads l = BeamBond(p, s, kL0 * kN, {}, u * kE1, {}, {}, {}, kDt, &h);
  const double k_t = p.shear_modulus * kArea / kL0;
  const double expected = -k_t * u * kDt;
  EXPECT_NEAR(Dot(l.force_i, kE1), expected, 1e-12 * std::fabs(expected));
  // The shear force acts at the bond centre: M_i = (−d/2) × F_t = M_j.
  const Vec3 arm = Cross(-0.5 * kL0 * kN, l.force_i);
  EXPECT_NEAR(Norm(l.moment_i - arm), 0.0, 1e-12 * Norm(arm));
  EXPECT_NEAR(Norm(l.moment_j - arm), 0.0, 1e-12 * Norm(arm));
}

TEST(BeamBond, TwistingStiffnessIsGbJOverL0) {
  // ω_i = +w n, ω_j = −w n: Δω = 2w n, mean spin 0 (no history rotation, v_b = 0).
  // M_tw on i = −(G_b J_b/L0) 2w Δt n with J_b = π r_b⁴/2. 1e-12 relative.
  const BondParams p = Params();
  const BondShape s = Shape();
  BondHistory h = Fresh(kN);
  const double w = 40.0;
  const BondLoads l = BeamBond(p, s, kL0 * kN, {}, {}, {}, w * kN, -w * kN, kDt, &h);
  const double k_tw = p.shear_modulus * (M_PI * std::pow(kRb, 4) / 2.0) / kL0;
  const double expected = -k_tw * 2.0 * w * kDt;
  EXPECT_NEAR(Dot(l.moment_i, kN), expected, 1e-12 * std::fabs(expected));
  EXPECT_NEAR(Dot(l.moment_j, kN), -expected, 1e-12 * std::fabs(expected));
  EXPECT_NEAR(Norm(l.force_i), 0.0, 1e-30);
}

TEST(BeamBond, BendingStiffnessIsEbIOverL0) {
  // ω_i = +w e1, ω_j = −w e1 (e1 ⊥ n): M_be on i = −(E_b I_b/L0) 2w Δt e1, I_b = π r_b⁴/4.
  const BondParams p = Params();
  const BondShape s = Shape();
  BondHistory h = Fresh(kN);
  const double w = 40.0;
  const BondLoads l = BeamBond(p, s, kL0 * kN, {}, {}, {}, w * kE1, -w * kE1, kDt, &h);
  const double k_be = kE * (M_PI * std::pow(kRb, 4) / 4.0) / kL0;
  const double expected = -k_be * 2.0 * w * kDt;
  EXPECT_NEAR(Dot(l.moment_i, kE1), expected, 1e-12 * std::fabs(expected));
  EXPECT_NEAR(Dot(l.moment_j, kE1), -expected, 1e-12 * std::fabs(expected));
}

// Rodrigues rotation of v about unit axis a by angle t (reference, uses trigonometry).
Vec3 Rotate(Vec3 a, double t, Vec3 v) {
  return std::cos(t) * v + std::sin(t) * Cross(a, v) + ((1.0 - std::cos(t)) * Dot(a, v)) * a;
}

TEST(BeamBond, RigidRotationKeepsLoadMagnitudesOver100Turns) {
  // A loaded bond (stretched 0.5 %, with shear, twist and bending history) rotates rigidly
  // about an arbitrary axis through its centre: x(t) = R(ωt) x(0), v = ω × x, spins ω.
  // Then v_b = 0 and Δω = 0, so an objective update changes no magnitude: |F|, |M_i|, |M_j|
  // must stay at their values after the first step. 100 turns, 400 steps per turn (40,000
  // steps, 0.9° per step). Tolerance 1e-9 relative: the rotations are orthogonal up to
  // rounding (~1e-16 per step; a random walk over 4e4 steps gives ~1e-14); a non-objective
  // update (e.g. MUSEN's unnormalised cross product) drifts by percents.
  const BondParams p = Params();
  const BondShape s = Shape();
  const Vec3 axis = Vec3{1.0, -4.0, 8.0} / 9.0;
  const double omega = 2.0 * M_PI * 1000.0;  // rad/s
  const int steps_per_turn = 400;
  const double dt = 2.0 * M_PI / omega / steps_per_turn;
  const Vec3 d0 = (kL0 * 1.005) * kN;
  BondHistory h = Fresh(kN);
  h.shear = 2e-7 * kE1;
  h.twist = 3e-9;
  h.bend = 1e-9 * Cross(kN, kE1);
  double f0 = 0.0, mi0 = 0.0, mj0 = 0.0;
  double worst = 0.0;
  for (int k = 0; k <= 100 * steps_per_turn; ++k) {
    const double t = k * dt;
    const Vec3 x_i = Rotate(axis, omega * t, 0.5 * d0);
    const Vec3 x_j = -x_i;
    const Vec3 w = omega * axis;
    const BondLoads l = BeamBond(p, s, x_i, x_j, Cross(w, x_i), Cross(w, x_j), w, w, dt, &h);
    if (k == 0) {
      f0 = Norm(l.force_i), mi0 = Norm(l.moment_i), mj0 = Norm(l.moment_j);
      ASSERT_GT(f0, 0.0);
      ASSERT_GT(mi0, 0.0);
      continue;
    }
    worst = std::max({worst, std::fabs(Norm(l.force_i) - f0) / f0,
                      std::fabs(Norm(l.moment_i) - mi0) / mi0,
                      std::fabs(Norm(l.moment_j) - mj0) / mj0});
  }
  EXPECT_LT(worst, 1e-9);
  // The history also turned with the bond: ξ_b and M_be stay ⊥ n (to rounding).
  const Vec3 n_end = h.axis;
  EXPECT_NEAR(Dot(h.shear, n_end), 0.0, 1e-12 * Norm(h.shear));
  EXPECT_NEAR(Norm(h.shear), 2e-7, 1e-9 * 2e-7);
}

TEST(BeamBond, NewtonThirdLawAndAngularMomentumBalance) {
  // General motion: random-ish positions, velocities and spins over several steps, so all
  // history terms are non-zero. Σ F = F_i + (−F_i) = 0 by the contract; the angular momentum
  // balance x_i × F_i + x_j × (−F_i) + M_i + M_j = d × F_nb = 0 (F_nb ∥ d) must hold to
  // rounding: tolerance 1e-12 × |d| |F|.
  const BondParams p = Params();
  const BondShape s = Shape();
  const Vec3 c{1e-3, -2e-3, 5e-4};
  BondHistory h = Fresh(kN);
  for (int k = 0; k < 20; ++k) {
    const double t = k * 1e-4;
    const Vec3 d = Rotate(Vec3{0.0, 0.6, 0.8}, 0.3 * k, (kL0 * (1.0 - 0.002 * k)) * kN);
    const Vec3 x_i = c + 0.5 * d, x_j = c - 0.5 * d;
    const Vec3 v_i{0.01 * std::sin(t), 0.02, -0.01}, v_j{-0.005, 0.01 * k, 0.003};
    const Vec3 w_i{30.0, -10.0 * k, 5.0}, w_j{-3.0, 7.0, 20.0};
    const BondLoads l = BeamBond(p, s, x_i, x_j, v_i, v_j, w_i, w_j, 1e-6, &h);
    const Vec3 total = Cross(x_i, l.force_i) + Cross(x_j, -l.force_i) + l.moment_i + l.moment_j;
    const double scale = Norm(d) * Norm(l.force_i) + Norm(l.moment_i);
    EXPECT_LT(Norm(total), 1e-12 * scale) << "step " << k;
  }
  EXPECT_GT(Norm(h.shear), 0.0);
  EXPECT_GT(Norm(h.bend), 0.0);
  EXPECT_NE(h.twist, 0.0);
}

TEST(BeamBond, ExactSwingRotationPreservesLength) {
  // RotateOnto maps a onto b exactly and preserves lengths (Rodrigues without trigonometry).
  const Vec3 a = kN, b = Vec3{-6.0, 2.0, 3.0} / 7.0;
  EXPECT_NEAR(Norm(RotateOnto(a, b, a) - b), 0.0, 1e-15);
  const Vec3 v{0.3, -0.7, 1.1};
  EXPECT_NEAR(Norm(RotateOnto(a, b, v)), Norm(v), 1e-15);
  // Rotating about n by φ: angle 2 atan(φ/2); for φ = 0.2 that is 0.19933730 rad.
  const Vec3 r = RotateAbout(kN, 0.2, kE1);
  EXPECT_NEAR(std::acos(Dot(r, kE1)), 2.0 * std::atan(0.1), 1e-12);
}

}  // namespace
}  // namespace bpmcal
