// Conservation of linear and angular momentum by a free, spinning, vibrating agglomerate
// (no walls, no gravity), through PrepareScene + RunSimulation.
//
// Theory. Every interaction of physics.md §2 applies equal and opposite forces to its pair,
// and moments that balance the couple of those forces: for a contact the arms satisfy
// a_i − a_j = −(r_i + r_j − ξ_n) n = −d, so d × F + (a_i − a_j) × F_t = 0; for a bond the
// shear couple (−d/2) × F_t − (d/2) × F_t = −d × F_t cancels d × F_t and M_tw + M_be cancel
// pairwise. Hence Σ F = 0 and Σ (x × F + M) = 0 at every step. For the explicit update
// v' = v + F Δt / m, x' = x + v' Δt, ω' = ω + M Δt / I this gives exactly (in exact arithmetic)
//   P = Σ m v  and  L = Σ (m x × v + I ω)  (with x × v' = x' × v')
// constant from the initial state on; the same holds for velocity Verlet. What remains is
// round-off, ~1e-16 per operation, growing like √steps: ~1e-14 of the reference scale after
// 2000 steps. Tolerance: 1e-11 of Σ m|v| (resp. Σ (m |x||v| + I|ω|)).
//
// Rolling resistance is off (μ_r = 0): its torques τ_i, τ_j come from each particle's own spin
// and do not cancel, so that law does not conserve L (by design of the model, as in MUSEN).
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

using physics_testing::FromProto;

constexpr double kRho = 90.0;  // Table 2 / physics.md default particle density, kg/m³

// Uniform in [−1, 1) from 53 random bits: portable (std::uniform_real_distribution is not
// specified bit-for-bit across standard libraries).
double Uniform(std::mt19937_64& gen) { return static_cast<double>(gen() >> 11) * 0x1.0p-52 - 1.0; }

struct Totals {
  Vec3 p;            // Σ m v, kg m/s
  Vec3 l;            // Σ (m x × v + I ω), kg m²/s
  double p_ref = 0;  // Σ m |v|
  double l_ref = 0;  // Σ (m |x| |v| + I |ω|)
};

Totals Accumulate(const std::vector<Vec3>& x, const std::vector<Vec3>& v,
                  const std::vector<Vec3>& w, const std::vector<double>& r) {
  Totals t;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double m = physics_testing::SphereMass(r[i], kRho);
    const double inertia = physics_testing::SphereInertia(m, r[i]);
    t.p += m * v[i];
    t.l += m * Cross(x[i], v[i]) + inertia * w[i];
    t.p_ref += m * Norm(v[i]);
    t.l_ref += m * Norm(x[i]) * Norm(v[i]) + inertia * Norm(w[i]);
  }
  return t;
}

TEST(MomentumTest, FreeSpinningAgglomerateConservesMomentumAndAngularMomentum) {
  // A small agglomerate (D = 1.5 mm, r = 150 µm, φ = 0.5 → 63 particles) with the Table 2
  // laws, except μ_r = 0 (see above) and bonded_contact = always, so that contacts act
  // between bonded neighbours as soon as they overlap (they do: bonds exist down to a gap
  // of −0.1 µm, and the random velocities close gaps of a few µm).
  v1::Scene scene;
  physics_testing::AddMaterial(&scene, "aerogel", 5e6, 0.2, kRho);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.4, 0.0);
  physics_testing::SetContactLaw(scene.mutable_wall_contact(), 0.5, 0.4, 0.0);
  scene.set_bonded_contact(v1::BONDED_CONTACT_ALWAYS);
  physics_testing::SetTable2BondLaw(scene.mutable_bond_law());
  v1::AgglomerateSpec* agg = scene.mutable_agglomerate();
  agg->set_diameter_m(1.5e-3);
  agg->set_particle_radius_m(150e-6);
  agg->set_solid_fraction(0.5);
  agg->set_seed(7);
  agg->set_bond_radius_m(120e-6);
  *scene.mutable_domain()->mutable_min_m() = physics_testing::ToProto({-5e-3, -5e-3, -5e-3});
  *scene.mutable_domain()->mutable_max_m() = physics_testing::ToProto({5e-3, 5e-3, 5e-3});

  v1::StructureStats stats;
  auto prepared = PrepareScene(scene, &stats);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  v1::Scene s = *std::move(prepared);
  ASSERT_TRUE(stats.packing_converged()) << stats.DebugString();
  ASSERT_GT(s.particles_size(), 30);
  ASSERT_GT(s.bonds_size(), s.particles_size());  // coordination > 2

  // Rigid-body motion (translation V, spin Ω about the origin, the agglomerate's centre) plus
  // a random perturbation of every velocity (±2 m/s) and spin (±2e4 rad/s) that makes bonds
  // vibrate (axial period ~6.5 µs, amplitude ~2 µm) and neighbours touch.
  const Vec3 V{0.1, -0.05, 0.02}, W{300.0, -500.0, 800.0};
  std::mt19937_64 gen(12345);
  std::vector<Vec3> x0, v0, w0;
  std::vector<double> radius;
  for (v1::Particle& p : *s.mutable_particles()) {
    const Vec3 x = FromProto(p.position_m());
    const Vec3 v = V + Cross(W, x) + 2.0 * Vec3{Uniform(gen), Uniform(gen), Uniform(gen)};
    const Vec3 w = W + 2e4 * Vec3{Uniform(gen), Uniform(gen), Uniform(gen)};
    *p.mutable_velocity_m_s() = physics_testing::ToProto(v);
    *p.mutable_angular_velocity_rad_s() = physics_testing::ToProto(w);
    x0.push_back(x);
    v0.push_back(v);
    w0.push_back(w);
    radius.push_back(p.radius_m());
  }
  const Totals initial = Accumulate(x0, v0, w0, radius);

  // Δt = 5e-8 s (the paper's), ~130 steps per bond period; 2000 steps.
  const double dt = 5e-8, end = 2000 * dt;
  const std::vector<double> times = {500 * dt, 1000 * dt, end};
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(s, dt, end, times),
                              physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->states_size(), 3);

  for (const v1::StateSample& sample : result->states()) {
    ASSERT_EQ(sample.particles_size(), s.particles_size());
    std::vector<Vec3> x(x0.size()), v(x0.size()), w(x0.size());
    double change = 0.0;  // Σ m |v − v0|: proof that the internal forces did work
    bool any_force = false;
    for (const v1::ParticleState& p : sample.particles()) {
      ASSERT_LT(p.index(), x.size());
      x[p.index()] = FromProto(p.position_m());
      v[p.index()] = FromProto(p.velocity_m_s());
      w[p.index()] = FromProto(p.angular_velocity_rad_s());
      change +=
          physics_testing::SphereMass(radius[p.index()], kRho) * Norm(v[p.index()] - v0[p.index()]);
      any_force = any_force || Norm(FromProto(p.force_n())) > 0.0;
    }
    const Totals now = Accumulate(x, v, w, radius);
    physics_testing::ReportValue("|dP| / sum m|v| at t = " + std::to_string(sample.time_s()),
                                 Norm(now.p - initial.p) / initial.p_ref);
    physics_testing::ReportValue("|dL| / L_ref at t = " + std::to_string(sample.time_s()),
                                 Norm(now.l - initial.l) / initial.l_ref);
    physics_testing::ReportValue("sum m|v - v0| / sum m|v0|", change / initial.p_ref);
    EXPECT_LE(Norm(now.p - initial.p), 1e-11 * initial.p_ref) << "t = " << sample.time_s();
    EXPECT_LE(Norm(now.l - initial.l), 1e-11 * initial.l_ref) << "t = " << sample.time_s();
    // Not a trivial pass: the bonds changed the velocities by a sizeable fraction.
    EXPECT_TRUE(any_force);
    EXPECT_GT(change, 0.05 * initial.p_ref) << "t = " << sample.time_s();
  }

  // ... and contacts took part: the same run without contacts between bonded pairs
  // (bonded_contact = never) ends in a different state.
  v1::Scene no_contacts = s;
  no_contacts.set_bonded_contact(v1::BONDED_CONTACT_NEVER);
  auto other = RunSimulation(physics_testing::MakeDynamicSpec(no_contacts, dt, end, {end}),
                             physics_testing::OnTestBackend());
  ASSERT_TRUE(other.ok()) << other.status();
  ASSERT_EQ(other->states_size(), 1);
  EXPECT_NE(physics_testing::DeterministicBytes(other->states(0)),
            physics_testing::DeterministicBytes(result->states(2)))
      << "no contact acted between bonded neighbours";
}

}  // namespace
}  // namespace bpmcal
