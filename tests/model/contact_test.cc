// Hertz–Mindlin contact law (physics.md §2.1) against closed-form values.
#include "solver/model/contact.h"

#include <gtest/gtest.h>

#include <cmath>

namespace bpmcal {
namespace {

constexpr double kDt = 1e-7;

// E* for two spheres of one material: 1/E* = 2(1 − ν²)/E (Johnson eq. 4.22).
double EStarSame(double e, double nu) { return e / (2.0 * (1.0 - nu * nu)); }

ContactKinematics Pair(double r_i, double r_j, double overlap, Vec3 n, double m) {
  ContactKinematics c;
  c.n = n;
  c.overlap = overlap;
  c.r_i = r_i;
  c.r_j = r_j;
  c.r_eff = r_i * r_j / (r_i + r_j);
  c.m_eff = 0.5 * m;
  return c;
}

TEST(HertzMindlin, SphereSphereElasticForceMatchesHertz) {
  // Hertz: F = (4/3) E* sqrt(r*) ξ^1.5 (Johnson eq. 4.23), with E* = E/(2(1−ν²)), r* = r/2.
  // No velocities, so the force is purely elastic. Tolerance 1e-12 relative (rounding only).
  const double e = 5e6, nu = 0.2, r = 152.5e-6;
  const ContactParams p = MakeContactParams(e, nu, e, nu, 0.5, 0.4, 0.0);
  const Vec3 n = Vec3{1.0, 2.0, -2.0} / 3.0;  // unit
  for (double overlap : {1e-9, 1e-7, 3e-6, 2e-5}) {
    Vec3 spring;
    const ContactLoads l = HertzMindlinContact(p, Pair(r, r, overlap, n, 1e-9), kDt, &spring);
    const double expected =
        (4.0 / 3.0) * EStarSame(e, nu) * std::sqrt(0.5 * r) * std::pow(overlap, 1.5);
    EXPECT_NEAR(Dot(l.force_i, n), expected, 1e-12 * expected) << "overlap " << overlap;
    EXPECT_NEAR(Norm(l.force_i - Dot(l.force_i, n) * n), 0.0, 1e-12 * expected);
    EXPECT_NEAR(l.normal_elastic, expected, 1e-12 * expected);
    EXPECT_EQ(Norm(l.moment_i), 0.0);
  }
}

TEST(HertzMindlin, SphereWallElasticForceMatchesHertz) {
  // Sphere (E 5 MPa, ν 0.2, r 1 mm) on a steel wall (210 GPa, 0.3): wall = j with r_j = 0,
  // r* = r_i. E* = 1/((1−0.04)/5e6 + (1−0.09)/2.1e11) = 5.208216e6 Pa (hand: 1/(1.92e-7 +
  // 4.3333e-12)). F = (4/3) E* sqrt(r) ξ^1.5. Tolerance 1e-12 relative.
  const double e = 5e6, nu = 0.2, r = 1e-3, ew = 2.1e11, nuw = 0.3;
  const ContactParams p = MakeContactParams(e, nu, ew, nuw, 0.5, 0.4, 0.0);
  const double e_star = 1.0 / ((1.0 - nu * nu) / e + (1.0 - nuw * nuw) / ew);
  EXPECT_NEAR(e_star, 5.208216e6, 1e2);
  ContactKinematics c;
  c.n = {0.0, 0.0, 1.0};
  c.r_i = r;
  c.r_j = 0.0;
  c.r_eff = r;
  c.m_eff = 1e-6;
  for (double overlap : {1e-8, 1e-6, 5e-5}) {
    c.overlap = overlap;
    Vec3 spring;
    const ContactLoads l = HertzMindlinContact(p, c, kDt, &spring);
    const double expected = (4.0 / 3.0) * e_star * std::sqrt(r) * std::pow(overlap, 1.5);
    EXPECT_NEAR(l.force_i.z, expected, 1e-12 * expected);
    EXPECT_EQ(l.force_i.x, 0.0);
    EXPECT_EQ(l.force_i.y, 0.0);
  }
}

TEST(HertzMindlin, TsujiNormalDamping) {
  // Approach at v_n = −0.1 m/s: F_n = (2/3) k_n ξ + 2 sqrt(5/6) α sqrt(k_n m*) v_n with
  // k_n = 2 E* sqrt(ξ r*) and α = ln 0.5 / sqrt(π² + ln² 0.5) = −0.215454 (hand: −0.693147 /
  // 3.217151). The damping term is positive (repulsive) while approaching. 1e-12 relative.
  const double e = 1e7, nu = 0.25, r = 1e-3, overlap = 1e-6, m = 4e-6;
  const ContactParams p = MakeContactParams(e, nu, e, nu, 0.5, 0.0, 0.0);
  EXPECT_NEAR(p.alpha, -0.693147180559945 / 3.2171505, 1e-7);
  ContactKinematics c = Pair(r, r, overlap, {0.0, 0.0, 1.0}, m);
  c.v_i = {0.0, 0.0, -0.05};
  c.v_j = {0.0, 0.0, 0.05};  // v_n = −0.1
  Vec3 spring;
  const ContactLoads l = HertzMindlinContact(p, c, kDt, &spring);
  const double k_n = 2.0 * EStarSame(e, nu) * std::sqrt(overlap * 0.5 * r);
  const double expected = (2.0 / 3.0) * k_n * overlap +
                          2.0 * std::sqrt(5.0 / 6.0) * p.alpha * std::sqrt(k_n * 0.5 * m) * (-0.1);
  EXPECT_GT(expected, (2.0 / 3.0) * k_n * overlap);
  EXPECT_NEAR(l.force_i.z, expected, 1e-12 * expected);
}

TEST(HertzMindlin, StickThenSlideWithCoulombLimit) {
  // Tangential speed u along x for one step: stick gives F_t = −k_t u Δt + c_t u with
  // k_t = 8 G* sqrt(ξ r*), G* = G/(2(2−ν)) for equal materials. Restitution 1 -> c_t = 0.
  const double e = 1e7, nu = 0.25, r = 1e-3, overlap = 1e-6, mu = 0.3;
  const ContactParams p = MakeContactParams(e, nu, e, nu, 1.0, mu, 0.0);
  const double g = e / (2.0 * (1.0 + nu));
  const double k_t = 8.0 * g / (2.0 * (2.0 - nu)) * std::sqrt(overlap * 0.5 * r);
  const double f_n = (4.0 / 3.0) * EStarSame(e, nu) * std::sqrt(0.5 * r) * std::pow(overlap, 1.5);
  ContactKinematics c = Pair(r, r, overlap, {0.0, 0.0, 1.0}, 1e-6);
  c.v_i = {1e-3, 0.0, 0.0};
  Vec3 spring;
  ContactLoads l = HertzMindlinContact(p, c, kDt, &spring);
  EXPECT_NEAR(l.force_i.x, -k_t * 1e-3 * kDt, 1e-12 * k_t * 1e-3 * kDt);
  EXPECT_NEAR(spring.x, 1e-3 * kDt, 1e-24);
  // Moment on i: a_i × F_t with a_i = −(r − ξ/2) ẑ: (−a ẑ) × (F x̂) = −a F ŷ.
  EXPECT_NEAR(l.moment_i.y, -(r - 0.5 * overlap) * l.force_i.x, 1e-12 * std::fabs(l.moment_i.y));
  // Keep sliding until the spring exceeds μ F_n / k_t: then |F_t| = μ |F_n| exactly, opposing
  // the motion, and the spring is reset to −F_t/k_t.
  c.v_i = {10.0, 0.0, 0.0};
  for (int k = 0; k < 100; ++k) l = HertzMindlinContact(p, c, kDt, &spring);
  EXPECT_NEAR(l.force_i.x, -mu * f_n, 1e-12 * mu * f_n);
  EXPECT_NEAR(spring.x, mu * f_n / k_t, 1e-12 * mu * f_n / k_t);
}

TEST(HertzMindlin, SpringRotatedIntoTangentPlaneKeepsLength) {
  // A stored spring with a normal component (the normal has turned) is projected onto the
  // plane ⊥ n and rescaled to its old length before use: |ξ_t| = |(3, 0, 4)| = 5 µm stays 5 µm,
  // now along x. Zero velocities, no sliding (μ large). 1e-15 relative.
  const double e = 1e7, nu = 0.25, r = 1e-3;
  const ContactParams p = MakeContactParams(e, nu, e, nu, 1.0, 1e6, 0.0);
  ContactKinematics c = Pair(r, r, 1e-6, {0.0, 0.0, 1.0}, 1e-6);
  Vec3 spring{3e-6, 0.0, 4e-6};
  HertzMindlinContact(p, c, kDt, &spring);
  EXPECT_NEAR(spring.x, 5e-6, 5e-21);
  EXPECT_EQ(spring.z, 0.0);
}

TEST(HertzMindlin, RollingResistanceTorque) {
  // τ_i = −μ_r r_i |F_n,el| ω_i/|ω_i|; ω_i = (0, 3, 4) rad/s (|ω| = 5), at rest otherwise so
  // the tangential force is zero except for the contact-point velocity ω × a, which we cancel
  // by choosing μ_s = 0 (F_t = 0 when sliding with zero limit). 1e-12 relative.
  const double e = 1e7, nu = 0.25, r = 1e-3, overlap = 1e-6, mu_r = 0.2;
  const ContactParams p = MakeContactParams(e, nu, e, nu, 1.0, 0.0, mu_r);
  ContactKinematics c = Pair(r, r, overlap, {0.0, 0.0, 1.0}, 1e-6);
  c.w_i = {0.0, 3.0, 4.0};
  Vec3 spring;
  const ContactLoads l = HertzMindlinContact(p, c, kDt, &spring);
  const double f_el = (4.0 / 3.0) * EStarSame(e, nu) * std::sqrt(0.5 * r) * std::pow(overlap, 1.5);
  EXPECT_NEAR(l.moment_i.y, -mu_r * r * f_el * 0.6, 1e-12 * mu_r * r * f_el);
  EXPECT_NEAR(l.moment_i.z, -mu_r * r * f_el * 0.8, 1e-12 * mu_r * r * f_el);
  EXPECT_EQ(Norm(l.moment_j), 0.0);  // j does not spin: no rolling torque on j
}

TEST(HertzMindlin, AngularMomentumBalanceWithoutRolling) {
  // Both tangential moments are arms to the same contact point c = x_i + a_i = x_j + a_j, so
  // Σ (x × F) + M_i + M_j = 0 about any point when μ_r = 0. Relative to |x||F| ~ 1e-3 N m.
  const double e = 1e7, nu = 0.25, r_i = 1e-3, r_j = 0.7e-3, overlap = 2e-6;
  const ContactParams p = MakeContactParams(e, nu, e, nu, 0.3, 0.5, 0.0);
  const Vec3 n = Vec3{2.0, -1.0, 2.0} / 3.0;
  ContactKinematics c = Pair(r_i, r_j, overlap, n, 1e-6);
  const Vec3 x_j{0.1, 0.2, -0.3};
  const Vec3 x_i = x_j + (r_i + r_j - overlap) * n;
  c.v_i = {0.01, -0.02, 0.005};
  c.w_i = {10.0, 3.0, -7.0};
  c.v_j = {-0.003, 0.004, 0.001};
  c.w_j = {-2.0, 5.0, 1.0};
  Vec3 spring{1e-7, 2e-7, 0.0};
  for (int k = 0; k < 3; ++k) {
    const ContactLoads l = HertzMindlinContact(p, c, kDt, &spring);
    const Vec3 total = Cross(x_i, l.force_i) + Cross(x_j, -l.force_i) + l.moment_i + l.moment_j;
    EXPECT_LT(Norm(total), 1e-13 * Norm(l.force_i) * Norm(x_i));
    EXPECT_GT(Norm(l.force_i - Dot(l.force_i, n) * n), 0.0);  // there is a tangential force
  }
}

// ---- Coulomb limit rules (physics.md §2.1) -------------------------------------------------
// A contact at onset: one step of tangential sliding u = 1 m/s at tiny overlap, C_r = 0.5, so
// the dashpot alone far exceeds μ_s F_n. Reference values are computed here from the formulas
// of physics.md §2.1 (k_t = 8 G* sqrt(ξ r*), c_t = 2 sqrt(5/6) α sqrt(k_t m*)).
struct Onset {
  double e = 1e7, nu = 0.25, r = 1e-3, overlap = 1e-9, mu = 0.3, m = 4e-6, u = 1.0;
  double g_star() const { return e / (2.0 * (1.0 + nu)) / (2.0 * (2.0 - nu)); }
  double k_t() const { return 8.0 * g_star() * std::sqrt(overlap * 0.5 * r); }
  double f_n() const {
    return (4.0 / 3.0) * EStarSame(e, nu) * std::sqrt(0.5 * r) * std::pow(overlap, 1.5);
  }
  double c_t() const {
    const double ln = std::log(0.5);
    const double alpha = ln / std::sqrt(M_PI * M_PI + ln * ln);
    return 1.8257418583505538 * alpha * std::sqrt(k_t() * 0.5 * m);
  }
  ContactKinematics Kin() const {
    ContactKinematics c = Pair(r, r, overlap, {0.0, 0.0, 1.0}, m);
    c.v_i = {u, 0.0, 0.0};
    return c;
  }
};

TEST(HertzMindlinCoulomb, TotalRuleCapsSpringPlusDashpotAtOnset) {
  // |F_t| = μ_s F_n exactly (the dashpot −c_t u alone is ~1e3 times larger here), opposing
  // the slip; the spring is reset to carry F_t − F_d: ξ = −(F_t − F_d)/k_t. 1e-12 relative.
  const Onset o;
  ASSERT_GT(std::fabs(o.c_t()) * o.u, 100.0 * o.mu * o.f_n());  // the case the rule is for
  const ContactParams p = MakeContactParams(o.e, o.nu, o.e, o.nu, 0.5, o.mu, 0.0);
  Vec3 spring;
  const ContactLoads l = HertzMindlinContact(p, o.Kin(), kDt, &spring);
  const double cap = o.mu * o.f_n();
  EXPECT_NEAR(l.force_i.x, -cap, 1e-12 * cap);
  EXPECT_EQ(l.force_i.y, 0.0);
  EXPECT_NEAR(l.force_i.z, o.f_n(), 1e-12 * o.f_n());  // v_n = 0: no normal damping
  // The dashpot alone is over the cap, so F_t − F_d points against F_t: the spring is
  // emptied (a spring opposing the friction would turn it along the slip as k_t grows).
  EXPECT_EQ(Norm(spring), 0.0);
}

TEST(HertzMindlinCoulomb, TotalRuleResetsTheSpringToCarryWhatTheDashpotDoesNot) {
  // Later in a slide: a stored spring of 10 µm along −x (pushing i along −x, against the slip
  // u = 1 mm/s along +x) at ξ_n = 1 µm, C_r = 0.5. Trial F_s + F_d exceeds μ F_n; both parts
  // oppose the slip, so F_t = −μ F_n x̂ and ξ = −(F_t − F_d)/k_t. 1e-12 relative.
  Onset o;
  o.overlap = 1e-6;
  o.u = 1e-3;
  const ContactParams p = MakeContactParams(o.e, o.nu, o.e, o.nu, 0.5, o.mu, 0.0);
  Vec3 spring{10e-6, 0.0, 0.0};
  const ContactLoads l = HertzMindlinContact(p, o.Kin(), kDt, &spring);
  const double cap = o.mu * o.f_n();
  ASSERT_GT(o.k_t() * 10e-6, cap);           // sliding
  ASSERT_LT(std::fabs(o.c_t() * o.u), cap);  // the dashpot alone is below the cap
  EXPECT_NEAR(l.force_i.x, -cap, 1e-12 * cap);
  const double xi = -(-cap - o.c_t() * o.u) / o.k_t();
  EXPECT_NEAR(spring.x, xi, 1e-12 * std::fabs(xi));
}

TEST(HertzMindlinCoulomb, FrictionNeverPushesAlongTheSlipWhileTheOverlapGrows) {
  // Contact onset with the overlap growing from 1 nm to 1 µm over 2000 steps at a constant
  // slip u = 1 m/s, C_r = 0.5 (the dashpot dominates at first). At every step the friction
  // force must oppose the slip and equal μ_s F_n (gross sliding). 1e-12 relative.
  Onset o;
  const ContactParams p = MakeContactParams(o.e, o.nu, o.e, o.nu, 0.5, o.mu, 0.0);
  Vec3 spring;
  for (int k = 0; k < 2000; ++k) {
    ContactKinematics c = o.Kin();
    c.overlap = 1e-9 + k * 0.5e-9;
    const ContactLoads l = HertzMindlinContact(p, c, kDt, &spring);
    const double cap = o.mu * l.force_i.z;
    ASSERT_LT(l.force_i.x, 0.0) << "step " << k;
    ASSERT_NEAR(l.force_i.x, -cap, 1e-12 * cap) << "step " << k;
  }
}

TEST(HertzMindlinCoulomb, SpringOnlyRuleAddsTheDashpotUncapped) {
  // MUSEN 1.74 (tangential_limit = spring_only): at u = 1 mm/s the spring −k_t u Δt is below
  // μ F_n, so F_t = −k_t u Δt + c_t u, uncapped: |F_t| exceeds μ F_n (the defect of issue 8).
  Onset o;
  o.u = 1e-3;
  const ContactParams p =
      MakeContactParams(o.e, o.nu, o.e, o.nu, 0.5, o.mu, 0.0, TangentialLimitRule::kSpringOnly);
  ASSERT_LT(o.k_t() * o.u * kDt, o.mu * o.f_n());
  Vec3 spring;
  const ContactLoads l = HertzMindlinContact(p, o.Kin(), kDt, &spring);
  const double expected = -o.k_t() * o.u * kDt + o.c_t() * o.u;
  EXPECT_NEAR(l.force_i.x, expected, 1e-12 * std::fabs(expected));
  EXPECT_GT(std::fabs(l.force_i.x), 10.0 * o.mu * o.f_n());
  EXPECT_NEAR(spring.x, o.u * kDt, 1e-12 * o.u * kDt);
}

TEST(HertzMindlinCoulomb, NoFrictionInTheAttractiveTail) {
  // Separating fast (v_n = +2 m/s) at small overlap: F_n·n = f_el + c_n v_n < 0 (the unclipped
  // tail). Total rule: f_lim = μ_s max(F_n·n, 0) = 0, so F_t = 0, and the spring is emptied
  // (F_t − F_d = −F_d has no component along F_t = 0).
  const Onset o;
  const ContactParams p = MakeContactParams(o.e, o.nu, o.e, o.nu, 0.5, o.mu, 0.0);
  ContactKinematics c = o.Kin();
  c.v_i.z = 2.0;
  Vec3 spring;
  const ContactLoads l = HertzMindlinContact(p, c, kDt, &spring);
  ASSERT_LT(l.force_i.z, 0.0);
  EXPECT_EQ(l.force_i.x, 0.0);
  EXPECT_EQ(l.force_i.y, 0.0);
  EXPECT_EQ(Norm(spring), 0.0);
}

TEST(HertzMindlinCoulomb, TotalRuleSticksBelowTheLimit) {
  // Slow slip (u = 1e-7 m/s), no damping (C_r = 1): F_t = −k_t u Δt, far below μ F_n at
  // ξ = 1 µm; the total rule must not touch it. 1e-12 relative.
  Onset o;
  o.overlap = 1e-6;
  o.u = 1e-7;
  const ContactParams p = MakeContactParams(o.e, o.nu, o.e, o.nu, 1.0, o.mu, 0.0);
  Vec3 spring;
  const ContactLoads l = HertzMindlinContact(p, o.Kin(), kDt, &spring);
  const double expected = -o.k_t() * o.u * kDt;
  EXPECT_NEAR(l.force_i.x, expected, 1e-12 * std::fabs(expected));
  EXPECT_NEAR(spring.x, o.u * kDt, 1e-12 * o.u * kDt);
}

// ---- contact arm rules (physics.md §2.1, §2.5) ---------------------------------------------
TEST(HertzMindlinArm, ReducedAndRadiusArmsGiveHandComputedMoments) {
  // Unequal spheres r_i = 1 mm, r_j = 0.6 mm, ξ = 20 µm, n = ẑ, a tangential force along x
  // (one stick step of u = 1e-3 m/s, C_r = 1, so F_t = −k_t u Δt exactly). Moments:
  //   reduced: M_i = (−(r_i − ξ/2) ẑ) × F x̂ = −(r_i − ξ/2) F ŷ, M_j = −(r_j − ξ/2) F ŷ
  //   radius:  M_i = −r_i F ŷ,  M_j = −r_j F ŷ      (b_j × (−F x̂) = r_j ẑ × (−F x̂))
  // The force itself does not depend on the arm rule. 1e-12 relative.
  const double e = 1e7, nu = 0.25, r_i = 1e-3, r_j = 0.6e-3, xi = 20e-6, u = 1e-3;
  ContactKinematics c = Pair(r_i, r_j, xi, {0.0, 0.0, 1.0}, 1e-6);
  c.v_i = {u, 0.0, 0.0};
  for (ContactArmRule arm : {ContactArmRule::kReduced, ContactArmRule::kRadius}) {
    const ContactParams p =
        MakeContactParams(e, nu, e, nu, 1.0, 1e3, 0.0, TangentialLimitRule::kTotal, arm);
    Vec3 spring;
    const ContactLoads l = HertzMindlinContact(p, c, kDt, &spring);
    const double f = l.force_i.x;
    const double k_t = 8.0 * p.g_star * std::sqrt(xi * c.r_eff);
    ASSERT_NEAR(f, -k_t * u * kDt, 1e-12 * k_t * u * kDt);
    const bool radius = arm == ContactArmRule::kRadius;
    const double arm_i = radius ? r_i : r_i - 0.5 * xi;
    const double arm_j = radius ? r_j : r_j - 0.5 * xi;
    EXPECT_NEAR(l.moment_i.y, -arm_i * f, 1e-12 * std::fabs(arm_i * f)) << radius;
    EXPECT_NEAR(l.moment_j.y, -arm_j * f, 1e-12 * std::fabs(arm_j * f)) << radius;
    EXPECT_EQ(l.moment_i.x, 0.0);
    EXPECT_EQ(l.moment_i.z, 0.0);
  }
}

TEST(HertzMindlin, ZeroTimeStepAddsNoSpringIncrement) {
  // dt = 0 (the evaluation at t = 0, physics.md §2.3): the spring stays zero and, without
  // damping, there is no tangential force at all.
  const double e = 1e7, nu = 0.25, r = 1e-3;
  const ContactParams p = MakeContactParams(e, nu, e, nu, 1.0, 0.3, 0.0);
  ContactKinematics c = Pair(r, r, 1e-6, {0.0, 0.0, 1.0}, 1e-6);
  c.v_i = {0.1, 0.0, 0.0};
  Vec3 spring;
  const ContactLoads l = HertzMindlinContact(p, c, 0.0, &spring);
  EXPECT_EQ(Norm(spring), 0.0);
  EXPECT_EQ(l.force_i.x, 0.0);
}

}  // namespace
}  // namespace bpmcal
