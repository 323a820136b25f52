// A clean start (physics.md §2.3): the force evaluation at t = 0 adds no history increment, so
// after k steps a bond's twist and a contact's tangential spring hold exactly k increments.
// (Before issue 8 the evaluation at creation advanced them once: M_tw = −k_tw ω Δt at t = 0
// and −k_tw (k+1) ω Δt after k steps.)
#include <cmath>
#include <vector>

#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

using physics_testing::AddMaterial;
using physics_testing::AddParticle;
using physics_testing::FromProto;

TEST(HistoryStartTest, BondTwistAfterKStepsIsMinusKtwTimesKOmegaDt) {
  // Two touching particles (r = 152.5 µm, ρ 90 kg/m³) bonded along x (r_b = 122.5 µm,
  // L0 = 2r, Table 2 bond law), particle 0 spinning at ω = 100 rad/s about the bond axis.
  // Twist stiffness k_tw = G_b J_b / L0 with G_b = E_b/(2(1+ν_b)), J_b = π r_b⁴/2
  // (physics.md §2.2). Expected moment on particle 0 after k steps: M_x = −k_tw k ω Δt, and
  // exactly 0 at t = 0.
  // Tolerance: the spin itself changes under the twist moment; after k steps
  // |Δω/ω| ≤ k² k_tw Δt²/I (I = 0.4 m r²), asserted below to be < 1e-5 for k ≤ 5, so 1e-5
  // relative bounds the difference from k ω Δt increments.
  const double r = 152.5e-6, rb = 122.5e-6, rho = 90.0, omega = 100.0, dt = 1e-9;
  v1::Scene scene;
  AddMaterial(&scene, "aerogel", 5e6, 0.2, rho);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.4, 0.0);
  physics_testing::SetTable2BondLaw(scene.mutable_bond_law());
  AddParticle(&scene, {0, 0, 0}, {}, {omega, 0, 0}, r, 0);
  AddParticle(&scene, {2 * r, 0, 0}, {}, {}, r, 0);
  physics_testing::AddBond(&scene, 0, 1, rb, 0.0);
  const int k_max = 5;
  std::vector<double> times{0.0};
  for (double t : physics_testing::StepAlignedTimes(dt, 1, 1, (k_max + 0.25) * dt))
    times.push_back(t);
  auto result =
      RunSimulation(physics_testing::MakeDynamicSpec(scene, dt, (k_max + 0.25) * dt, times),
                    physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->states_size(), k_max + 1);

  const double g_b = 4e6 / (2.0 * 1.2);
  const double k_tw = g_b * 0.5 * physics_testing::kPi * std::pow(rb, 4) / (2 * r);
  const double m = physics_testing::SphereMass(r, rho);
  const double inertia = physics_testing::SphereInertia(m, r);
  const double spin_bound = k_max * k_max * k_tw * dt * dt / inertia;
  ASSERT_LT(spin_bound, 1e-5);

  const v1::StateSample& s0 = result->states(0);
  EXPECT_EQ(s0.time_s(), 0.0);
  EXPECT_EQ(FromProto(physics_testing::FindParticle(s0, 0)->moment_n_m()).x, 0.0);
  for (int k = 1; k <= k_max; ++k) {
    const v1::StateSample& s = result->states(k);
    ASSERT_NEAR(s.time_s(), k * dt, 1e-6 * dt);
    const double expected = -k_tw * k * omega * dt;
    const double m0 = FromProto(physics_testing::FindParticle(s, 0)->moment_n_m()).x;
    const double m1 = FromProto(physics_testing::FindParticle(s, 1)->moment_n_m()).x;
    if (k == 1) physics_testing::ReportMeasure("twist after 1 step [N m]", m0, expected);
    EXPECT_NEAR(m0, expected, 1e-5 * std::fabs(expected)) << "k = " << k;
    EXPECT_NEAR(m1, -expected, 1e-5 * std::fabs(expected)) << "k = " << k;
  }
}

TEST(HistoryStartTest, ContactSpringStartsEmptyAndHoldsOneIncrementAfterOneStep) {
  // Two spheres (r = 1 mm, E 100 MPa, ν 0.3) overlapping by 1 µm at t = 0, sliding past each
  // other at u = 1 mm/s along x, no damping (C_r = 1), μ_s = 0.5 (they stick). At t = 0 there
  // is no tangential force (the spring is empty: 0 increments); after one step the spring
  // holds u Δt, so F_x on sphere 0 = −k_t u Δt with k_t = 8 G* sqrt(ξ r*) at the overlap of
  // that step (from the recorded positions). The first step's kick leaves v_x and ω unchanged
  // (no tangential force at t = 0), so the slip is exactly u. Tolerance 1e-6 relative: the
  // contact point velocity also carries the tiny normal approach, and k_t is taken at the
  // overlap of the recorded positions (known to ~1e-16 m of 1e-6 m).
  const double r = 1e-3, e = 1e8, nu = 0.3, u = 1e-3, xi0 = 1e-6, dt = 1e-8;
  v1::Scene scene;
  AddMaterial(&scene, "soft", e, nu, 1000.0);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 1.0, 0.5, 0.0);
  AddParticle(&scene, {0, 0, 0}, {-0.5 * u, 0, 0}, {}, r, 0);
  AddParticle(&scene, {0, 0, 2 * r - xi0}, {0.5 * u, 0, 0}, {}, r, 0);
  auto result =
      RunSimulation(physics_testing::MakeDynamicSpec(scene, dt, 1.25 * dt, {0.0, 0.5 * dt}),
                    physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->states_size(), 2);
  EXPECT_EQ(FromProto(physics_testing::FindParticle(result->states(0), 0)->force_n()).x, 0.0);
  const auto* a = physics_testing::FindParticle(result->states(1), 0);
  const auto* b = physics_testing::FindParticle(result->states(1), 1);
  const double dist = Norm(FromProto(b->position_m()) - FromProto(a->position_m()));
  const double g = e / (2.0 * (1.0 + nu));
  const double g_star = g / (2.0 * (2.0 - nu));
  const double k_t = 8.0 * g_star * std::sqrt((2 * r - dist) * 0.5 * r);
  // Sphere 0 moves −x relative to 1: its slip is −u, so the spring force on it is +k_t u Δt,
  // tangential to the current normal n (which has tilted by u Δt / 2r: the normal force then
  // has an x part of its own, removed here).
  const Vec3 n = (FromProto(a->position_m()) - FromProto(b->position_m())) / dist;
  const Vec3 f = FromProto(a->force_n());
  const Vec3 f_t = f - Dot(f, n) * n;
  const double expected = k_t * u * dt;
  physics_testing::ReportMeasure("contact spring force after 1 step [N]", f_t.x, expected);
  EXPECT_NEAR(f_t.x, expected, 1e-6 * expected);
}

}  // namespace
}  // namespace bpmcal
