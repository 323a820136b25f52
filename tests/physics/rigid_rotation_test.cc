// Objectivity of the bond (physics.md §2.2): a pre-loaded bonded pair in free rigid rotation
// keeps its bond force and moment over many turns.
//
// Known bound (solver/model/bond.h). The shear increment mixes the chord of a step,
// (v_i − v_j) Δt, tangential part |d| sin φ for a rotation by φ = Ω Δt per step, with the
// arc ω̄ × d Δt = |d| φ, so in rigid rotation ξ_b gains e = |d| (φ − sin φ) ≈ |d| φ³/6 per step.
// That acts as a constant tangential velocity mismatch δv = e/Δt between the bond and the
// particles' spins; the shear spring k_tb then drives the shear–spin mode (both spins turned
// by the arm L/2: ω_s² = k_tb (L/2)² · 2/I) and the particles' spins settle δω = δv/L faster.
// A spring driven by a velocity step δv stretches at most δv/ω_s, so
//   |F_t| ≤ k_tb δv / ω_s,   |M| ≤ (L/2) |F_t|   (bending: the two spins stay equal).
// The test asserts twice that bound (the mode estimate ignores the translational coupling).
#include <algorithm>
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

TEST(RigidRotationTest, PreloadedBondedPairKeepsItsLoadsOverTenTurns) {
  // Table 2 bond (E_b 4 MPa, ν_b 0.2, r_b 122.5 µm) between particles of r = 152.5 µm,
  // ρ = 90 kg/m³ at L = 2r, stretched 1 % (L0 = L/1.01) so that the bond tension
  // F0 = E_b A (L − L0)/L0 is the centripetal force m Ω² L/2 of a rotation about z:
  // Ω = sqrt(2 F0/(m L)) ≈ 9.6e4 rad/s, φ = Ω Δt = 1e-3 rad per step, 10 turns = 62,832 steps.
  const double r = 152.5e-6, rb = 122.5e-6, rho = 90.0, eb = 4e6, nu_b = 0.2;
  const double l = 2.0 * r, l0 = l / 1.01;
  const double area = physics_testing::kPi * rb * rb;
  const double f0 = eb * area * (l - l0) / l0;
  const double m = physics_testing::SphereMass(r, rho);
  const double omega = std::sqrt(2.0 * f0 / (m * l));
  const double phi = 1e-3, dt = phi / omega;
  const double turns = 10.0, end = turns * 2.0 * physics_testing::kPi / omega;
  v1::Scene scene;
  AddMaterial(&scene, "aerogel", 5e6, 0.2, rho);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.4, 0.0);
  physics_testing::SetTable2BondLaw(scene.mutable_bond_law());
  // Leapfrog start: the kernel's velocities are half-step values (the first kick takes
  // v(−Δt/2) to v(+Δt/2)), so the initial velocity is the rigid one at t = −Δt/2, i.e. turned
  // by −φ/2. With v(0) instead the orbit starts with a radial velocity error Ω (L/2) φ/2 and
  // breathes (0.5 % of F0 here), which changes the orbital rate against the particles' spins
  // and loads the shear spring by physics, not by an objectivity error.
  const double c = std::cos(0.5 * phi), sn = std::sin(0.5 * phi), v = 0.5 * omega * l;
  AddParticle(&scene, {0.5 * l, 0, 0}, {v * sn, v * c, 0}, {0, 0, omega}, r, 0);
  AddParticle(&scene, {-0.5 * l, 0, 0}, {-v * sn, -v * c, 0}, {0, 0, omega}, r, 0);
  physics_testing::AddBond(&scene, 0, 1, rb, l0);
  auto result =
      RunSimulation(physics_testing::MakeDynamicSpec(
                        scene, dt, end, physics_testing::StepAlignedTimes(dt, 100, 100, end)),
                    physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_GT(result->states_size(), 600);

  const double k_t = eb / (2.0 * (1.0 + nu_b)) * area / l0;
  const double inertia = physics_testing::SphereInertia(m, r);
  const double dv = l * (phi - std::sin(phi)) / dt;
  const double omega_s = std::sqrt(k_t * 0.25 * l * l * 2.0 / inertia);
  const double ft_bound = k_t * dv / omega_s;
  double ft_max = 0.0, m_max = 0.0, fn_dev = 0.0, angle = 0.0;
  double ft_early = 0.0, ft_late = 0.0;  // max |F_t| over turns 1–2 and over turns 9–10
  const double turn = 2.0 * physics_testing::kPi / omega;
  for (const v1::StateSample& s : result->states()) {
    const auto* a = physics_testing::FindParticle(s, 0);
    const auto* b = physics_testing::FindParticle(s, 1);
    const Vec3 d = FromProto(a->position_m()) - FromProto(b->position_m());
    const Vec3 n = d / Norm(d);
    const Vec3 f = FromProto(a->force_n());
    const double ft = Norm(f - Dot(f, n) * n);
    ft_max = std::max(ft_max, ft);
    if (s.time_s() < 2.0 * turn) ft_early = std::max(ft_early, ft);
    if (s.time_s() > 8.0 * turn) ft_late = std::max(ft_late, ft);
    // Pulled toward the partner: F·n = −F0 (bond tension), up to the orbit's breathing.
    fn_dev = std::max(fn_dev, std::fabs(-Dot(f, n) - f0) / f0);
    m_max = std::max(m_max, Norm(FromProto(a->moment_n_m())));
    angle = std::atan2(n.y, n.x);
  }
  physics_testing::ReportValue("rigid rotation: max |F_t| [N]", ft_max);
  physics_testing::ReportValue("rigid rotation: bound k_t dv/omega_s [N]", ft_bound);
  physics_testing::ReportValue("rigid rotation: max |M| [N m]", m_max);
  physics_testing::ReportValue("rigid rotation: max | |F_n| - F0 | / F0", fn_dev);
  physics_testing::ReportValue("rigid rotation: max |F_t| turns 1-2 [N]", ft_early);
  physics_testing::ReportValue("rigid rotation: max |F_t| turns 9-10 [N]", ft_late);
  // The pair really turned (10 turns end where they started, ±the phase error of leapfrog).
  EXPECT_LT(std::fabs(angle), 0.05);
  EXPECT_LE(ft_max, 2.0 * ft_bound);
  EXPECT_LE(m_max, 2.0 * 0.5 * l * ft_bound);
  // No secular growth: an error that accumulated over turns would grow ~5× from turns 1–2 to
  // turns 9–10; allow 10 %.
  EXPECT_LE(ft_late, 1.1 * ft_early);
  // Normal force: with the half-step start the orbit breathes by O(φ²) (measured 4e-7 of F0);
  // tolerance 1e-5 of F0 (a start from v(0) gives 5e-3, see above).
  EXPECT_LE(fn_dev, 1e-5);
}

// A pre-loaded bonded chain (physics.md §2.6): five particles on a line through the rotation
// axis, x_k = k L (k = −2 … 2), four bonds, in free rigid rotation about z. Each bond's
// pre-tension is the centripetal force of the particles outside it: T_out = m Ω² 2L for the
// two outer bonds, T_in = m Ω² (L + 2L) = 1.5 T_out for the inner ones; L0 = L/(1 + T/(E_b A))
// sets it. Then the rigid rotation is an exact solution and every bond load stays constant.
// Read through the per-bond records (scenario.dynamic.record_bonds). Tolerances: the normal
// force as the pair's (1e-5 of T, the orbit's O(φ²) breathing with the half-step start); the
// shear force stays bounded by the pair's per-step mismatch estimate (header) with the
// chain's lowest shear–spin mode, taken as 4× the pair's bound; no secular growth (10 %).
TEST(RigidRotationTest, PreloadedBondedChainKeepsEveryBondLoad) {
  const double r = 152.5e-6, rb = 122.5e-6, rho = 90.0, eb = 4e6, nu_b = 0.2;
  const double l = 2.0 * r;
  const double area = physics_testing::kPi * rb * rb;
  const double m = physics_testing::SphereMass(r, rho);
  const double t_out = 0.01 * eb * area;  // 1 % strain in the outer bonds
  const double omega = std::sqrt(t_out / (m * 2.0 * l));
  const double t_in = 1.5 * t_out;
  const double phi = 1e-3, dt = phi / omega;
  const double turns = 5.0, end = turns * 2.0 * physics_testing::kPi / omega;
  v1::Scene scene;
  AddMaterial(&scene, "aerogel", 5e6, 0.2, rho);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.4, 0.0);
  physics_testing::SetTable2BondLaw(scene.mutable_bond_law());
  // Half-step start as for the pair: velocities of the rigid motion at t = −Δt/2.
  const double c = std::cos(0.5 * phi), sn = std::sin(0.5 * phi);
  for (int k = -2; k <= 2; ++k) {
    const double x = k * l;
    AddParticle(&scene, {x, 0, 0}, {omega * x * sn, omega * x * c, 0}, {0, 0, omega}, r, 0);
  }
  std::vector<double> tension;
  for (int b = 0; b < 4; ++b) {
    const double t = (b == 0 || b == 3) ? t_out : t_in;
    physics_testing::AddBond(&scene, b + 1, b, rb, l / (1.0 + t / (eb * area)));
    tension.push_back(t);
  }
  v1::SimulationSpec spec = physics_testing::MakeDynamicSpec(
      scene, dt, end, physics_testing::StepAlignedTimes(dt, 100, 100, end));
  spec.mutable_scenario()->mutable_dynamic()->set_record_bonds(true);
  auto result = RunSimulation(spec, physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_GT(result->states_size(), 300);

  const double k_t = eb / (2.0 * (1.0 + nu_b)) * area * 1.01 / l;
  const double inertia = physics_testing::SphereInertia(m, r);
  const double dv = l * (phi - std::sin(phi)) / dt;
  const double omega_s = std::sqrt(k_t * 0.25 * l * l * 2.0 / inertia);
  const double ft_bound = 4.0 * k_t * dv / omega_s;
  const double turn = 2.0 * physics_testing::kPi / omega;
  double fn_dev = 0.0, ft_max = 0.0, ft_early = 0.0, ft_late = 0.0, angle = 0.0;
  for (const v1::StateSample& s : result->states()) {
    ASSERT_EQ(s.bonds_size(), 4);
    for (const v1::BondSample& b : s.bonds()) {
      const Vec3 d = FromProto(physics_testing::FindParticle(s, b.i())->position_m()) -
                     FromProto(physics_testing::FindParticle(s, b.j())->position_m());
      const Vec3 n = d / Norm(d);
      const Vec3 f = FromProto(b.force_n());
      const double t = tension[b.index()];
      fn_dev = std::max(fn_dev, std::fabs(-Dot(f, n) - t) / t);
      const double ft = Norm(f - Dot(f, n) * n);
      ft_max = std::max(ft_max, ft);
      if (s.time_s() < turn) ft_early = std::max(ft_early, ft);
      if (s.time_s() > (turns - 1.0) * turn) ft_late = std::max(ft_late, ft);
      if (b.index() == 3) angle = std::atan2(n.y, n.x);
    }
  }
  physics_testing::ReportValue("rigid chain: max | |F_n| - T | / T", fn_dev);
  physics_testing::ReportValue("rigid chain: max |F_t| [N]", ft_max);
  physics_testing::ReportValue("rigid chain: bound [N]", ft_bound);
  physics_testing::ReportValue("rigid chain: max |F_t| turn 1 [N]", ft_early);
  physics_testing::ReportValue("rigid chain: max |F_t| last turn [N]", ft_late);
  EXPECT_LT(std::fabs(angle), 0.05);  // five turns end where they started
  EXPECT_LE(fn_dev, 1e-5);
  EXPECT_LE(ft_max, ft_bound);
  EXPECT_LE(ft_late, 1.1 * ft_early);
}

}  // namespace
}  // namespace bpmcal
