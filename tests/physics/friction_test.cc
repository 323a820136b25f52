// Sliding and rolling friction of the Hertz–Mindlin contact (physics.md §2.1) through
// RunSimulation, against rigid-body mechanics of a sphere on a plane under gravity.
//
// Set-up shared by all cases: a sphere of radius r = 1 mm (E = 10 MPa, ν = 0.3,
// ρ = 1000 kg/m³) on a steel plane z = 0, gravity g = 9.81 m/s². The sphere starts at the
// static Hertz overlap δ_eq under its weight, so the normal force starts at m g with no
// bounce (δ_eq ≈ 0.2 µm, δ_eq/r ≈ 2e-4: lever arms r − δ differ from r by that much, which
// sets the floor of the tolerances). Δt = 2 µs resolves the normal contact oscillation
// (period 2π√(m/k_n) ≈ 0.73 ms, ~365 steps) and the tangential one (similar).
#include <cmath>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

using physics_testing::FromProto;
using physics_testing::kG;

constexpr double kR = 1e-3, kE = 1e7, kNu = 0.3, kRho = 1000.0;
constexpr double kDt = 2e-6;

struct Plane {
  v1::Scene scene;
  double mass = 0.0;
  double e_eff = 0.0;
};

// Scene with the material, the steel floor and gravity g (a vector, m/s²); no particles.
Plane MakeFloor(Vec3 gravity, double mu_s, double mu_r, double restitution) {
  Plane p;
  physics_testing::AddMaterial(&p.scene, "soft", kE, kNu, kRho);
  physics_testing::AddMaterial(&p.scene, "steel", 210e9, 0.3, 7800.0);
  physics_testing::AddPlane(&p.scene, "floor", {0, 0, 0}, {0, 0, 1}, 1);
  physics_testing::SetContactLaw(p.scene.mutable_wall_contact(), restitution, mu_s, mu_r);
  physics_testing::SetContactLaw(p.scene.mutable_particle_contact(), restitution, mu_s, mu_r);
  *p.scene.mutable_gravity_m_s2() = physics_testing::ToProto(gravity);
  p.mass = physics_testing::SphereMass(kR, kRho);
  p.e_eff = physics_testing::EffectiveModulus(kE, kNu, 210e9, 0.3);
  return p;
}

v1::SimulationResult RunScene(const v1::Scene& scene, const std::vector<double>& times) {
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(scene, kDt, times.back(), times),
                              physics_testing::OnTestBackend());
  EXPECT_TRUE(result.ok()) << result.status();
  return result.ok() ? *std::move(result) : v1::SimulationResult();
}

// Sliding to rolling. Launched at v0 along x with no spin and μ_r = 0, the sphere slides:
// friction −μ_s m g decelerates it (v = v0 − μ_s g t) and its torque r μ_s m g spins it up
// (ω_y = 2.5 μ_s g t / r), until the contact point stops slipping, v = r ω_y, at
// t* = 2 v0 / (7 μ_s g), where v = (5/7) v0; it then rolls at constant speed (angular
// momentum about the contact point, m v r + I ω, is conserved). Standard rigid-body result
// (e.g. Goldstein, or any mechanics text on billiard balls).
TEST(SlidingFrictionTest, SlidingSphereStartsRollingAtFiveSevenths) {
  const double mu = 0.3, v0 = 0.05;
  Plane p = MakeFloor({0, 0, -kG}, mu, 0.0, 0.5);
  const double delta = physics_testing::HertzOverlap(p.mass * kG, p.e_eff, kR);
  physics_testing::AddParticle(&p.scene, {0, 0, kR - delta}, {v0, 0, 0}, {}, kR, 0);
  const double t_star = 2.0 * v0 / (7.0 * mu * kG);  // 4.85 ms
  const std::vector<double> fractions = {0.25, 0.5, 0.9, 1.1, 1.5, 2.0};
  std::vector<double> times;
  for (double f : fractions) times.push_back(f * t_star);
  const v1::SimulationResult result = RunScene(p.scene, times);
  ASSERT_EQ(result.states_size(), static_cast<int>(times.size()));

  for (int k = 0; k < result.states_size(); ++k) {
    const auto& s = result.states(k);
    const auto* st = physics_testing::FindParticle(s, 0);
    ASSERT_NE(st, nullptr);
    const double t = s.time_s();
    const double v = st->velocity_m_s().x();
    const double w = st->angular_velocity_rad_s().y();
    // Tolerance 0.5 % of v0 for speeds (v0/r for spins): the recorded time is within one
    // step (Δt μ_s g = 6e-6 m/s = 0.01 % of v0), δ/r ≈ 2e-4, and the initial build-up of the
    // tangential spring (ξ = μ_s m g / k_t ≈ 50 nm, i.e. ~1 µs) is negligible.
    const std::string at = " at t/t* = " + std::to_string(fractions[k]);
    if (fractions[k] < 1.0) {
      physics_testing::ReportMeasure("sliding v [m/s]" + at, v, v0 - mu * kG * t);
      physics_testing::ReportMeasure("sliding omega_y [rad/s]" + at, w, 2.5 * mu * kG * t / kR);
      EXPECT_NEAR(v, v0 - mu * kG * t, 0.005 * v0) << "sliding, t = " << t;
      EXPECT_NEAR(w, 2.5 * mu * kG * t / kR, 0.005 * v0 / kR) << "sliding, t = " << t;
      // Still slipping: slip speed v − rω = v0 (1 − t/t*) is ≥ 0.1 v0 at t = 0.9 t*.
      EXPECT_GT(v - kR * w, 0.05 * v0) << "t = " << t;
    } else {
      physics_testing::ReportMeasure("rolling v [m/s]" + at, v, 5.0 / 7.0 * v0);
      EXPECT_NEAR(v, 5.0 / 7.0 * v0, 0.005 * v0) << "rolling, t = " << t;
      EXPECT_NEAR(kR * w, v, 0.005 * v0) << "rolling without slip, t = " << t;
    }
    // No lateral motion; no spin about x or z (exactly zero in theory).
    EXPECT_LE(std::abs(st->velocity_m_s().y()), 1e-9 * v0);
    // The sphere stays on the floor: its height stays within 10 δ_eq of r − δ_eq.
    EXPECT_NEAR(st->position_m().z(), kR - delta, 10 * delta);
  }
}

// Onset of sliding. A rigid dimer (two 1 mm spheres joined by an elastic bond, axis along x)
// lies on the floor; gravity is tilted by θ in the x–z plane, i.e. the floor is an incline.
// A dimer along the slope cannot roll (that would lift one sphere), so Coulomb's law for the
// body decides: it sticks when tan θ ≤ μ_s, and slides with a = g (sin θ − μ_s cos θ) when
// tan θ > μ_s (total friction μ_s Σ N, Σ N = 2 m g cos θ, whatever the split of N between the
// spheres). Both spheres keep their contact in both cases (front-sphere N given per case).
//
// Centre-of-mass position and speed along the slope (x) at the requested times.
struct DimerSample {
  double x = 0.0;
  double v = 0.0;
};

std::vector<DimerSample> RunDimerOnIncline(double tan_theta, double mu,
                                           const std::vector<double>& times) {
  const double theta = std::atan(tan_theta);
  Plane p = MakeFloor({kG * std::sin(theta), 0, -kG * std::cos(theta)}, mu, 0.0, 0.5);
  v1::BondLaw* bond = p.scene.mutable_bond_law();
  bond->set_youngs_modulus_pa(1e7);  // k_nb = E_b A / L0 ≈ 3.9 kN/m: stiff, still resolved
  bond->set_poisson_ratio(0.25);
  bond->set_yield_strain(0.0352);
  bond->set_softening_ratio(-0.9);
  bond->set_interlocking_ratio(30);
  bond->set_elastic_only(true);  // the dimer must stay rigid
  const double delta = physics_testing::HertzOverlap(p.mass * kG * std::cos(theta), p.e_eff, kR);
  const double z = kR - delta;
  const auto a = physics_testing::AddParticle(&p.scene, {0, 0, z}, {}, {}, kR, 0);
  const auto b = physics_testing::AddParticle(&p.scene, {2 * kR, 0, z}, {}, {}, kR, 0);
  physics_testing::AddBond(&p.scene, a, b, 0.5 * kR, 0.0);
  const v1::SimulationResult result = RunScene(p.scene, times);
  std::vector<DimerSample> out;
  for (const v1::StateSample& s : result.states()) {
    const auto* pa = physics_testing::FindParticle(s, a);
    const auto* pb = physics_testing::FindParticle(s, b);
    if (pa == nullptr || pb == nullptr) continue;
    out.push_back({0.5 * (pa->position_m().x() + pb->position_m().x()),
                   0.5 * (pa->velocity_m_s().x() + pb->velocity_m_s().x())});
  }
  return out;
}

constexpr double kDimerX0 = kR;  // centre of mass at t = 0

TEST(SlidingFrictionTest, DimerSticksBelowCoulombLimit) {
  // tan θ = 0.75 μ_s = 0.3: sticks. Front sphere N = m g (cos θ − sin θ) = 0.67 m g > 0.
  // Expected displacement: only the elastic tangential spring, ξ = m g sin θ / k_t ≈ 50 nm
  // (k_t = 8 G* √(r δ) ≈ 255 N/m), plus bond strain of the same order. Tolerance 1 µm, 1/14
  // of the 14 µm the dimer would slide in 10 ms at a mere 0.1 g sin θ.
  const double mu = 0.4, duration = 0.01;
  const std::vector<DimerSample> run = RunDimerOnIncline(0.75 * mu, mu, {duration});
  ASSERT_EQ(run.size(), 1u);
  physics_testing::ReportValue("stuck dimer displacement [m]", run[0].x - kDimerX0);
  physics_testing::ReportValue("stuck dimer speed [m/s]", run[0].v);
  EXPECT_LE(std::abs(run[0].x - kDimerX0), 1e-6);
  // Residual speed: the initial tangential oscillation (amplitude ~ g sin θ / ω_t ≈ 4e-4 m/s,
  // ω_t = √(k_t/m) ≈ 7800 rad/s) decays with the Tsuji damping (C_r = 0.5, ζ ≈ 0.2) over ~14
  // periods to < 1e-8 m/s. Tolerance 1e-4 m/s, far below the 2.8 mm/s that sliding at
  // a = 0.1 g sin θ would give.
  EXPECT_LE(std::abs(run[0].v), 1e-4);
}

TEST(SlidingFrictionTest, DimerSlidesAboveCoulombLimitAtCoulombRate) {
  // tan θ = 1.5 μ_s = 0.6: slides with a = g (sin θ − μ_s cos θ) = 1.682 m/s². While sliding
  // the moment of friction about the centre of mass is balanced by N_back − N_front =
  // 2 μ_s m g cos θ, so N_front = (1 − μ_s) m g cos θ > 0: both spheres stay on the floor.
  const double mu = 0.4, tan_theta = 1.5 * mu;
  const double theta = std::atan(tan_theta);
  const double a = kG * (std::sin(theta) - mu * std::cos(theta));
  // Before sliding starts, the tangential springs load over ξ = μ_s N / k_t ≈ 55 nm while the
  // dimer accelerates at up to g sin θ: a start-up transient that leaves a velocity offset of
  // order g sin θ / ω_t ≈ 6e-4 m/s (ω_t = √(k_t/m) ≈ 7800 rad/s), a few % of the speed at
  // 10 ms. So the rate is measured between t1 = 2 ms and t2 = 10 ms, long after the start:
  // Δv = a (t2 − t1), Δx = v(t1) (t2 − t1) + a (t2 − t1)² / 2. Tolerance 1 %: the damped
  // normal oscillation that redistributes N between the spheres modulates μ_s Σ N about its
  // mean, and one step of timing (Δt / 8 ms = 2.5e-4).
  const double t1 = 0.002, t2 = 0.01, span = t2 - t1;
  const std::vector<DimerSample> run = RunDimerOnIncline(tan_theta, mu, {t1, t2});
  ASSERT_EQ(run.size(), 2u);
  const double dv = run[1].v - run[0].v, dx = run[1].x - run[0].x;
  physics_testing::ReportMeasure("sliding dimer acceleration [m/s^2]", dv / span, a);
  physics_testing::ReportMeasure("sliding dimer travel t1..t2 [m]", dx,
                                 run[0].v * span + 0.5 * a * span * span);
  physics_testing::ReportValue("sliding dimer start-up speed offset [m/s]", run[0].v - a * t1);
  EXPECT_NEAR(dv / span, a, 0.01 * a);
  EXPECT_NEAR(dx, run[0].v * span + 0.5 * a * span * span, 0.01 * 0.5 * a * span * span);
  // Sliding indeed: the dimer moved by far more than the ~55 nm of spring travel.
  EXPECT_GT(dx, 1e-5);
}

// Rolling resistance, spin about the vertical. The contact point lies on the spin axis, so
// it does not slip and only the rolling-resistance torque τ = −μ_r r |F_n,el| ω/|ω| acts
// (physics.md §2.1), with |F_n,el| = m g at rest: dω/dt = −μ_r r m g / (0.4 m r²)
// = −2.5 μ_r g / r, a linear decay to a stop at T = ω0 r / (2.5 μ_r g).
TEST(RollingResistanceTest, VerticalSpinDeceleratesLinearlyAndStops) {
  const double mu_r = 0.05, w0 = 20.0;
  Plane p = MakeFloor({0, 0, -kG}, 0.5, mu_r, 0.5);
  const double delta = physics_testing::HertzOverlap(p.mass * kG, p.e_eff, kR);
  physics_testing::AddParticle(&p.scene, {0, 0, kR - delta}, {}, {0, 0, w0}, kR, 0);
  const double decel = 2.5 * mu_r * kG / kR;  // 1226 rad/s²
  const double t_stop = w0 / decel;           // 16.3 ms
  const std::vector<double> times = {0.25 * t_stop, 0.5 * t_stop, 0.75 * t_stop, 1.2 * t_stop,
                                     1.5 * t_stop};
  const v1::SimulationResult result = RunScene(p.scene, times);
  ASSERT_EQ(result.states_size(), static_cast<int>(times.size()));
  for (int k = 0; k < 3; ++k) {
    const auto& s = result.states(k);
    const auto* st = physics_testing::FindParticle(s, 0);
    ASSERT_NE(st, nullptr);
    // Tolerance 0.5 % of ω0: one step of timing is decel Δt = 0.0025 rad/s (0.01 %); the
    // normal force equals m g to the accuracy of the static overlap (exact up to round-off).
    physics_testing::ReportMeasure(
        "spin omega_z [rad/s] at t/T = " + std::to_string(0.25 * (k + 1)),
        st->angular_velocity_rad_s().z(), w0 - decel * s.time_s());
    EXPECT_NEAR(st->angular_velocity_rad_s().z(), w0 - decel * s.time_s(), 0.005 * w0)
        << "t = " << s.time_s();
    // No slip at the contact point, so no translation.
    EXPECT_LE(std::hypot(st->velocity_m_s().x(), st->velocity_m_s().y()), 1e-9);
  }
  // Stopped: an explicit scheme may chatter about ω = 0 by at most one step of torque,
  // decel Δt = 2.5e-3 rad/s; tolerance 2 decel Δt (0.025 % of ω0).
  for (int k = 3; k < 5; ++k) {
    const auto* st = physics_testing::FindParticle(result.states(k), 0);
    ASSERT_NE(st, nullptr);
    physics_testing::ReportValue("stopped spin |omega| [rad/s]",
                                 Norm(FromProto(st->angular_velocity_rad_s())));
    EXPECT_LE(Norm(FromProto(st->angular_velocity_rad_s())), 2 * decel * kDt)
        << "t = " << result.states(k).time_s();
  }
}

// Rolling resistance, rolling sphere. A sphere rolling without slip at v0 (ω_y = v0/r) is
// braked by τ = −μ_r r m g: with the friction force f at the contact, m dv/dt = −f and
// I dω/dt = f r − μ_r r m g; rolling (v = r ω) gives dv/dt = −μ_r g / (1 + I/(m r²))
// = −(5/7) μ_r g.
TEST(RollingResistanceTest, RollingSphereDeceleratesAtFiveSeventhsMuRG) {
  const double mu_r = 0.05, v0 = 0.05;
  Plane p = MakeFloor({0, 0, -kG}, 0.5, mu_r, 0.5);
  const double delta = physics_testing::HertzOverlap(p.mass * kG, p.e_eff, kR);
  // Rolling without slip means v0 = ω (r − O(δ)); using ω = v0/r errs by δ/r = 2e-4, far
  // inside the tolerance.
  physics_testing::AddParticle(&p.scene, {0, 0, kR - delta}, {v0, 0, 0}, {0, v0 / kR, 0}, kR, 0);
  const double decel = 5.0 / 7.0 * mu_r * kG;  // 0.350 m/s²
  const double t_stop = v0 / decel;            // 0.143 s
  const std::vector<double> times = {0.02, 0.05};
  const v1::SimulationResult result = RunScene(p.scene, times);
  ASSERT_EQ(result.states_size(), 2);
  for (const auto& s : result.states()) {
    const auto* st = physics_testing::FindParticle(s, 0);
    ASSERT_NE(st, nullptr);
    // Tolerance 1 % of v0: δ/r = 2e-4, the tangential spring's stick oscillation at start
    // (it carries the small friction force 2/7 μ_r m g), one step of timing.
    physics_testing::ReportMeasure(
        "rolling-resistance v [m/s] at t = " + std::to_string(s.time_s()), st->velocity_m_s().x(),
        v0 - decel * s.time_s());
    EXPECT_NEAR(st->velocity_m_s().x(), v0 - decel * s.time_s(), 0.01 * v0)
        << "t = " << s.time_s() << " (stop at " << t_stop << " s)";
    EXPECT_NEAR(kR * st->angular_velocity_rad_s().y(), st->velocity_m_s().x(), 0.01 * v0);
  }
}

}  // namespace
}  // namespace bpmcal
