// Scene building blocks of physics.md §2.6 through RunSimulation: fixed particles, prescribed
// velocity and spin, constant external force and moment, initial spin, and the outputs that
// come with them (synchronised velocities, per-bond and per-contact records).
//
// Reference values are the leapfrog's exact solutions, derived here. The kernel's initial
// velocity is v(−Δt/2) (kick–drift: the first kick takes it to v(+Δt/2)). A free particle from
// rest under a constant force F (no gravity, a = F/m) then has v(n−½) = n a Δt, so
// x_n = a Δt² n (n + 1)/2 and the synchronised velocity written at t = n Δt is
// v_n = v(n−½) + a Δt/2 = a (t + Δt/2): both exact up to rounding (tolerance 1e-12 relative).
// The same holds for the spin under a constant moment M: ω_n = (M/I) (t + Δt/2).
#include <cmath>

#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

using physics_testing::AddMaterial;
using physics_testing::AddParticle;
using physics_testing::FindParticle;
using physics_testing::FromProto;
using physics_testing::ToProto;

constexpr double kR = 1e-3, kRho = 1000.0, kDt = 1e-7;

v1::Scene Base() {
  v1::Scene scene;
  AddMaterial(&scene, "m", 1e8, 0.3, kRho);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.3, 0.0);
  physics_testing::SetContactLaw(scene.mutable_wall_contact(), 0.5, 0.3, 0.0);
  physics_testing::SetTable2BondLaw(scene.mutable_bond_law());
  return scene;
}

TEST(BuildingBlocksTest, ConstantExternalForceAndMomentFollowTheLeapfrogSolution) {
  v1::Scene scene = Base();
  AddParticle(&scene, {0, 0, 0}, {}, {}, kR, 0);
  const Vec3 force{1e-3, -2e-3, 0.5e-3};
  const Vec3 moment{0, 0, 1e-7};
  *scene.mutable_particles(0)->mutable_external_force_n() = ToProto(force);
  *scene.mutable_particles(0)->mutable_external_moment_n_m() = ToProto(moment);
  const std::uint64_t n = 1000;
  const double end = (n - 0.5) * kDt;
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(scene, kDt, end, {end}),
                              physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->states_size(), 1);
  const v1::ParticleState* p = FindParticle(result->states(0), 0);
  const double t = result->states(0).time_s();
  ASSERT_NEAR(t, n * kDt, 1e-9 * kDt);
  const double m = physics_testing::SphereMass(kR, kRho);
  const double inertia = physics_testing::SphereInertia(m, kR);
  const Vec3 a = force / m;
  const Vec3 x = FromProto(p->position_m()), v = FromProto(p->velocity_m_s());
  const double steps2 = 0.5 * kDt * kDt * n * (n + 1);
  EXPECT_NEAR(x.x, a.x * steps2, 1e-12 * std::fabs(a.x * steps2));
  EXPECT_NEAR(x.y, a.y * steps2, 1e-12 * std::fabs(a.y * steps2));
  EXPECT_NEAR(v.z, a.z * (t + 0.5 * kDt), 1e-12 * std::fabs(a.z * t));
  EXPECT_NEAR(v.x, a.x * (t + 0.5 * kDt), 1e-12 * std::fabs(a.x * t));
  const double alpha = moment.z / inertia;
  EXPECT_NEAR(p->angular_velocity_rad_s().z(), alpha * (t + 0.5 * kDt), 1e-12 * alpha * t);
  // The reported load is the total load, external part included.
  EXPECT_EQ(FromProto(p->force_n()).x, force.x);
  EXPECT_EQ(p->moment_n_m().z(), moment.z);
}

TEST(BuildingBlocksTest, FixedParticleHoldsAgainstLoadsAndReportsTheReaction) {
  // A particle resting on a fixed one under gravity along −z and an external push: the fixed
  // one never moves; the free one settles and presses on it. Equilibrium: the contact force on
  // the fixed particle equals the free particle's weight (tolerance 1 %, damped settling).
  v1::Scene scene = Base();
  const double g = 9.81;
  scene.mutable_gravity_m_s2()->set_z(-g);
  AddParticle(&scene, {0, 0, 0}, {}, {}, kR, 0);
  scene.mutable_particles(0)->set_fixed(true);
  AddParticle(&scene, {0, 0, 2 * kR}, {}, {}, kR, 0);
  const double end = 0.02;
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(scene, 2e-7, end, {0.5 * end, end}),
                              physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  const v1::ParticleState* fixed = FindParticle(result->states(1), 0);
  EXPECT_EQ(FromProto(fixed->position_m()).z, 0.0);
  EXPECT_EQ(FromProto(fixed->velocity_m_s()).z, 0.0);
  EXPECT_EQ(FromProto(fixed->angular_velocity_rad_s()).x, 0.0);
  const double weight = physics_testing::SphereMass(kR, kRho) * g;
  // Its load is the interactions' only (gravity acts in the integrator, never on a fixed
  // particle): the free one's weight pressing down.
  EXPECT_NEAR(fixed->force_n().z(), -weight, 0.01 * weight);
}

TEST(BuildingBlocksTest, PrescribedVelocityAndSpinAreHeldAgainstContact) {
  // A particle driven at constant velocity into a resting one, with a prescribed spin: its
  // position is x0 + v t and its spin stays exactly the prescribed one although the contact
  // pushes back and its friction torques it.
  v1::Scene scene = Base();
  AddParticle(&scene, {0, 0, 0}, {}, {}, kR, 0);
  const Vec3 v{0.2, 0, 0}, w{0, 0, 50};
  *scene.mutable_particles(0)->mutable_prescribed_velocity_m_s() = ToProto(v);
  *scene.mutable_particles(0)->mutable_prescribed_angular_velocity_rad_s() = ToProto(w);
  AddParticle(&scene, {2.0 * kR + 1e-5, 0, 0}, {}, {}, kR, 0);
  // Gap 10 µm closes after 500 steps; 500 steps later the Hertz impact (~1e-4 s) still loads.
  const std::uint64_t n = 1000;
  const double end = (n - 0.5) * kDt;
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(scene, kDt, end, {end}),
                              physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  const v1::ParticleState* p = FindParticle(result->states(0), 0);
  const v1::ParticleState* q = FindParticle(result->states(0), 1);
  EXPECT_NEAR(p->position_m().x(), v.x * n * kDt, 1e-12 * v.x * n * kDt);
  EXPECT_EQ(p->velocity_m_s().x(), v.x);
  EXPECT_EQ(p->angular_velocity_rad_s().z(), w.z);
  // They touched: the struck particle moved and the driver felt the push back (−x).
  EXPECT_GT(q->position_m().x(), 2.0 * kR + 1e-5);
  EXPECT_LT(p->force_n().x(), 0.0);
}

TEST(BuildingBlocksTest, InitialSpinOfAFreeParticleIsKept) {
  v1::Scene scene = Base();
  AddParticle(&scene, {0, 0, 0}, {}, {3, -4, 12}, kR, 0);
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(scene, kDt, 1e-4, {1e-4}),
                              physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  const v1::ParticleState* p = FindParticle(result->states(0), 0);
  EXPECT_EQ(p->angular_velocity_rad_s().x(), 3.0);
  EXPECT_EQ(p->angular_velocity_rad_s().y(), -4.0);
  EXPECT_EQ(p->angular_velocity_rad_s().z(), 12.0);
}

TEST(BuildingBlocksTest, BondAndContactRecordsMatchTheParticleLoads) {
  // Three particles: 0–1 bonded and stretched 1 %, 1 and 2 overlapping by 1 µm (no bond).
  // At t = 0 the recorded bond force on 0 is the particle's whole load, E_b A ε along −x
  // (tension pulls 0 toward 1); the contact 1–2 pushes 1 along −x with the Hertz force.
  v1::Scene scene = Base();
  const double l0 = 2.2 * kR, rb = 0.5 * kR;
  AddParticle(&scene, {-1.01 * l0, 0, 0}, {}, {}, kR, 0);
  AddParticle(&scene, {0, 0, 0}, {}, {}, kR, 0);
  AddParticle(&scene, {2 * kR - 1e-6, 0, 0}, {}, {}, kR, 0);
  physics_testing::AddBond(&scene, 1, 0, rb, l0);
  v1::SimulationSpec spec = physics_testing::MakeDynamicSpec(scene, 1e-8, 1e-7, {0.0});
  spec.mutable_scenario()->mutable_dynamic()->set_record_bonds(true);
  spec.mutable_scenario()->mutable_dynamic()->set_record_contacts(true);
  auto result = RunSimulation(spec, physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  const v1::StateSample& s = result->states(0);
  ASSERT_EQ(s.bonds_size(), 1);
  const v1::BondSample& b = s.bonds(0);
  EXPECT_EQ(b.i(), 1u);
  EXPECT_EQ(b.j(), 0u);
  EXPECT_EQ(b.state(), v1::BOND_STATE_INTACT);
  EXPECT_NEAR(b.normal_strain(), 0.01, 1e-12);
  const double ea = 4e6 * physics_testing::kPi * rb * rb;      // Table 2: E_b = 4 MPa
  EXPECT_NEAR(b.force_n().x(), -ea * 0.01, 1e-9 * ea * 0.01);  // on i = 1: pulled toward 0
  EXPECT_NEAR(FindParticle(s, 0)->force_n().x(), ea * 0.01, 1e-9 * ea * 0.01);
  EXPECT_NEAR(b.normal_stress_pa(), 4e6 * 0.01, 1e-6);
  ASSERT_EQ(s.contacts_size(), 1);
  const v1::ContactSample& c = s.contacts(0);
  EXPECT_EQ(c.i(), 1u);
  EXPECT_EQ(c.j(), 2);
  EXPECT_NEAR(c.overlap_m(), 1e-6, 1e-15);
  // Hertz: F = (4/3) E* sqrt(r*) ξ^1.5, 1/E* = 2 (1 − ν²)/E, r* = r/2; on 1 along −x (n = −x).
  const double e_star = 1e8 / (2.0 * (1.0 - 0.09));
  const double f = 4.0 / 3.0 * e_star * std::sqrt(0.5 * kR) * std::pow(1e-6, 1.5);
  EXPECT_NEAR(c.normal_force_n().x(), -f, 1e-9 * f);
  EXPECT_NEAR(c.normal().x(), -1.0, 1e-12);
  EXPECT_EQ(c.tangential_force_n().y(), 0.0);
}

}  // namespace
}  // namespace bpmcal
