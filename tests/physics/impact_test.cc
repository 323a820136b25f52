// Normal impacts through RunSimulation (DynamicRun), checked against Hertz theory and the
// Tsuji-damped restitution of physics.md §2.1.
//
// Reference values (Johnson, "Contact Mechanics" (1985) §11.4, eqs. 11.23–11.25):
//   δ_max = (15 m* v0² / (16 E* √r*))^(2/5),  F_max = (4/3) E* √r* δ_max^(3/2),
//   t_c   = 2.868 (m*² / (r* E*² v0))^(1/5),   rebound speed = v0 (elastic).
// The constant 2.868 is the rounded exact 2.9432 δ_max/v0 form; it is accurate to 1e-4.
//
// Restitution: with F_n = (2/3) k_n ξ + 2√(5/6) α √(k_n m*) v_n, k_n = 2E*√(r*ξ) and
// α = ln C_r / √(π² + ln² C_r), the damping coefficient scales as ξ^(1/4) (Tsuji et al.,
// Powder Technol. 71 (1992) 239), so the equation of motion made dimensionless with δ_max and
// t_c contains no speed: e does not depend on v0. Because the force is not clipped at zero
// (it turns attractive just before separation), e equals C_r (Antypov & Elliott, EPL 94
// (2011) 50004). We checked that claim independently by integrating the 1-D equation with
// RK4 at 2e5 steps per contact: e − C_r < 3e-8 for C_r = 0.2, 0.5, 0.8 and v0 = 0.01, 1.
//
// Time resolution: Δt = t_c / 200. A semi-implicit Euler integration of the same 1-D
// equation at that resolution gives |e − C_r| ≤ 1.3e-3 (worst: C_r = 0.2, depends on the
// phase of the first contact step), F_max within 1e-5 and rebound within 1e-5 (elastic).
// Tolerances below are a few times those discretisation errors; each is stated where used.
#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

using physics_testing::AddMaterial;
using physics_testing::AddParticle;
using physics_testing::AddPlane;
using physics_testing::FromProto;

// A soft solid so that a contact spans many steps of a short run: E = 100 MPa, ν = 0.3,
// ρ = 1000 kg/m³. The wall is steel (physics.md default: 210 GPa, ν = 0.3).
constexpr double kE = 1e8, kNu = 0.3, kRho = 1000.0;
constexpr double kSteelE = 210e9, kSteelNu = 0.3;
constexpr int kStepsPerContact = 200;

physics_testing::HertzImpact SphereSphereTheory(double r1, double r2, double v0) {
  return physics_testing::ElasticHertzImpact(
      physics_testing::Harmonic(physics_testing::SphereMass(r1, kRho),
                                physics_testing::SphereMass(r2, kRho)),
      physics_testing::Harmonic(r1, r2), physics_testing::EffectiveModulus(kE, kNu, kE, kNu), v0);
}

// Wall: r* = r, m* = m (physics.md §2.1), E* combines the sphere and the wall material.
physics_testing::HertzImpact SphereWallTheory(double r, double v0) {
  return physics_testing::ElasticHertzImpact(
      physics_testing::SphereMass(r, kRho), r,
      physics_testing::EffectiveModulus(kE, kNu, kSteelE, kSteelNu), v0);
}

struct ImpactRun {
  double dt = 0.0;
  double v0 = 0.0;  // relative normal approach speed, m/s
  physics_testing::HertzImpact theory;
  v1::SimulationResult result;
};

// Two spheres on the x axis (radius r1 at the left moving +x, r2 at the right moving −x) in
// their centre-of-mass frame, approaching at relative speed v0, first contact after ~5 steps.
// Records every step when `every_step`, else only the last step.
// dt_s = 0 chooses Δt = t_c(v0) / 200.
ImpactRun RunSphereSphere(double r1, double r2, double v0, double restitution, bool every_step,
                          double dt_s = 0.0) {
  ImpactRun run;
  run.v0 = v0;
  const double m1 = physics_testing::SphereMass(r1, kRho);
  const double m2 = physics_testing::SphereMass(r2, kRho);
  run.theory = SphereSphereTheory(r1, r2, v0);
  run.dt = dt_s > 0.0 ? dt_s : run.theory.contact_time_s / kStepsPerContact;
  const double gap = 5.5 * v0 * run.dt;
  v1::Scene scene;
  AddMaterial(&scene, "soft", kE, kNu, kRho);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), restitution, 0.3, 0.0);
  const double u1 = v0 * m2 / (m1 + m2), u2 = v0 * m1 / (m1 + m2);
  AddParticle(&scene, {0, 0, 0}, {u1, 0, 0}, {}, r1, 0);
  AddParticle(&scene, {r1 + r2 + gap, 0, 0}, {-u2, 0, 0}, {}, r2, 0);
  // 1.6 t_c covers the damped contact (1.30 t_c at C_r = 0.2 by our RK4 integration).
  const double end = gap / v0 + 1.6 * run.theory.contact_time_s;
  const auto times =
      every_step ? physics_testing::StepAlignedTimes(run.dt, 1, 1, end) : std::vector<double>{end};
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(scene, run.dt, end, times),
                              physics_testing::OnTestBackend());
  EXPECT_TRUE(result.ok()) << result.status();
  if (result.ok()) run.result = *std::move(result);
  return run;
}

// A sphere of radius r falling at v0 onto a steel plane z = 0 named "floor" (no gravity).
ImpactRun RunSphereWall(double r, double v0, double restitution, bool every_step,
                        double dt_s = 0.0) {
  ImpactRun run;
  run.v0 = v0;
  run.theory = SphereWallTheory(r, v0);
  run.dt = dt_s > 0.0 ? dt_s : run.theory.contact_time_s / kStepsPerContact;
  const double gap = 5.5 * v0 * run.dt;
  v1::Scene scene;
  AddMaterial(&scene, "soft", kE, kNu, kRho);
  AddMaterial(&scene, "steel", kSteelE, kSteelNu, 7800.0);
  physics_testing::SetContactLaw(scene.mutable_wall_contact(), restitution, 0.3, 0.0);
  // Unused (one particle), but a scene must always carry a valid particle law. Deliberately
  // different from every tested C_r, so that a kernel applying it to walls fails.
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.65, 0.3, 0.0);
  AddParticle(&scene, {0, 0, r + gap}, {0, 0, -v0}, {}, r, 0);
  AddPlane(&scene, "floor", {0, 0, 0}, {0, 0, 1}, 1);
  const double end = gap / v0 + 1.6 * run.theory.contact_time_s;
  const auto times =
      every_step ? physics_testing::StepAlignedTimes(run.dt, 1, 1, end) : std::vector<double>{end};
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(scene, run.dt, end, times),
                              physics_testing::OnTestBackend());
  EXPECT_TRUE(result.ok()) << result.status();
  if (result.ok()) run.result = *std::move(result);
  return run;
}

// A sphere of radius r at the axis of a vertical steel cylinder wall (inside, radius
// kCylinderRadius) moving at v0 along +x into the wall (no gravity). physics.md §2.1 treats a
// wall contact with r* = r_i (the wall's curvature is ignored), so the theory is that of the
// plane. Exact Hertz for the concave cylinder (curvature −1/R across the axis only) would give
// an elliptical contact with the equivalent radius √(r · r/(1 − r/R)) ≈ 1.12 r for R = 5 r,
// hence a t_c 2.2 % shorter (t_c ∝ r*^(−1/5)), far outside the 0.2 % tolerance: the test pins
// the documented convention.
constexpr double kCylinderRadius = 5e-3;

ImpactRun RunSphereCylinder(double r, double v0) {
  ImpactRun run;
  run.v0 = v0;
  run.theory = SphereWallTheory(r, v0);
  run.dt = run.theory.contact_time_s / kStepsPerContact;
  const double gap = 5.5 * v0 * run.dt;
  v1::Scene scene;
  AddMaterial(&scene, "soft", kE, kNu, kRho);
  AddMaterial(&scene, "steel", kSteelE, kSteelNu, 7800.0);
  physics_testing::SetContactLaw(scene.mutable_wall_contact(), 1.0, 0.3, 0.0);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.65, 0.3, 0.0);  // unused
  AddParticle(&scene, {kCylinderRadius - r - gap, 0, 0}, {v0, 0, 0}, {}, r, 0);
  v1::Wall* die = scene.add_walls();
  die->set_name("die");
  die->set_material(1);
  die->mutable_cylinder()->set_radius_m(kCylinderRadius);
  const double end = gap / v0 + 1.6 * run.theory.contact_time_s;
  auto result =
      RunSimulation(physics_testing::MakeDynamicSpec(
                        scene, run.dt, end, physics_testing::StepAlignedTimes(run.dt, 1, 1, end)),
                    physics_testing::OnTestBackend());
  EXPECT_TRUE(result.ok()) << result.status();
  if (result.ok()) run.result = *std::move(result);
  return run;
}

// Contact duration from the samples (one per step) whose force on particle 0 is non-zero:
// (number of such steps) × Δt. Also checks that they are one contiguous run.
double MeasuredContactTime(const ImpactRun& run) {
  int first = -1, last = -1, count = 0;
  const auto& states = run.result.states();
  for (int k = 0; k < states.size(); ++k) {
    const auto* p = physics_testing::FindParticle(states[k], 0);
    if (p == nullptr) continue;
    if (Norm(FromProto(p->force_n())) > 0.0) {
      if (first < 0) first = k;
      last = k;
      ++count;
    }
  }
  EXPECT_GT(count, 0) << "no contact force was ever recorded";
  EXPECT_EQ(count, last - first + 1) << "contact force vanished during the contact";
  return count * run.dt;
}

// Contact duration from the overlap ξ(t) = r_0 + r_1 − |x_1 − x_0| (sphere–sphere) or
// r − z (sphere–wall z = 0), sampled every step: the times where ξ changes sign, found by
// linear interpolation between steps (ξ is linear in t there, at slope ±v0, so the
// interpolation error is ~(Δt/t_c)² of t_c, i.e. ~1e-5).
double OverlapContactTime(const ImpactRun& run, bool wall, double r0, double r1) {
  std::vector<double> t, xi;
  for (const auto& s : run.result.states()) {
    const auto* a = physics_testing::FindParticle(s, 0);
    if (a == nullptr) continue;
    const Vec3 xa = FromProto(a->position_m());
    double overlap = 0.0;
    if (wall) {
      overlap = r0 - xa.z;
    } else {
      const auto* b = physics_testing::FindParticle(s, 1);
      if (b == nullptr) continue;
      overlap = r0 + r1 - Norm(FromProto(b->position_m()) - xa);
    }
    t.push_back(s.time_s());
    xi.push_back(overlap);
  }
  std::vector<double> crossings;
  for (std::size_t k = 1; k < xi.size(); ++k) {
    if ((xi[k - 1] > 0.0) != (xi[k] > 0.0)) {
      crossings.push_back(t[k - 1] + (t[k] - t[k - 1]) * xi[k - 1] / (xi[k - 1] - xi[k]));
    }
  }
  EXPECT_EQ(crossings.size(), 2u) << "expected one contact: overlap starts and ends once";
  return crossings.size() == 2 ? crossings[1] - crossings[0] : 0.0;
}

double PeakForce(const ImpactRun& run, std::uint32_t index) {
  double peak = 0.0;
  for (const auto& s : run.result.states()) {
    const auto* p = physics_testing::FindParticle(s, index);
    if (p != nullptr) peak = std::max(peak, Norm(FromProto(p->force_n())));
  }
  return peak;
}

TEST(ElasticImpactTest, SphereSphereMatchesHertz) {
  // Unequal spheres (1 mm and 1.5 mm) so that r* and m* are really harmonic means.
  const double r1 = 1e-3, r2 = 1.5e-3, v0 = 0.5;
  const ImpactRun run = RunSphereSphere(r1, r2, v0, /*restitution=*/1.0, /*every_step=*/true);
  ASSERT_GT(run.result.states_size(), 200);

  // Steps with a non-zero force: resolves t_c to ±1 step (0.5 %) at each end. Tolerance 1.5 %.
  EXPECT_NEAR(MeasuredContactTime(run), run.theory.contact_time_s,
              0.015 * run.theory.contact_time_s);
  // Interpolated overlap zero crossings: the 2.868 constant is accurate to 1e-4, the
  // semi-implicit integration to ~1e-5 at 200 steps per contact. Tolerance 0.2 %.
  const double t_c = OverlapContactTime(run, /*wall=*/false, r1, r2);
  physics_testing::ReportMeasure("sphere-sphere contact time [s]", t_c, run.theory.contact_time_s);
  EXPECT_NEAR(t_c, run.theory.contact_time_s, 0.002 * run.theory.contact_time_s);
  // Peak force: sampled every step, the peak is missed by at most (πΔt/t_c)²/2 ≈ 1e-4;
  // the integration error is ~1e-5. Tolerance 0.5 %.
  physics_testing::ReportMeasure("sphere-sphere peak force [N]", PeakForce(run, 0),
                                 run.theory.max_force_n);
  EXPECT_NEAR(PeakForce(run, 0), run.theory.max_force_n, 0.005 * run.theory.max_force_n);

  // Newton's third law at every step, to round-off (1e-12 of the peak force).
  for (const auto& s : run.result.states()) {
    const Vec3 f0 = FromProto(physics_testing::FindParticle(s, 0)->force_n());
    const Vec3 f1 = FromProto(physics_testing::FindParticle(s, 1)->force_n());
    ASSERT_LE(Norm(f0 + f1), 1e-12 * run.theory.max_force_n) << "t = " << s.time_s();
  }

  // Rebound: the relative speed after separation equals v0 (C_r = 1); the semi-implicit
  // integration conserves it to ~1e-5 at this resolution. Tolerance 1e-3 relative.
  const auto& last = run.result.states(run.result.states_size() - 1);
  const Vec3 u1 = FromProto(physics_testing::FindParticle(last, 0)->velocity_m_s());
  const Vec3 u2 = FromProto(physics_testing::FindParticle(last, 1)->velocity_m_s());
  physics_testing::ReportMeasure("sphere-sphere rebound speed [m/s]", u2.x - u1.x, v0);
  EXPECT_NEAR(u2.x - u1.x, v0, 1e-3 * v0);
  // A central impact creates no transverse motion and no spin (exactly zero in theory;
  // round-off only).
  EXPECT_LE(std::abs(u1.y) + std::abs(u1.z), 1e-12 * v0);
  EXPECT_LE(Norm(FromProto(physics_testing::FindParticle(last, 0)->angular_velocity_rad_s())),
            1e-9 * v0 / r1);
  // Momentum (zero in the centre-of-mass frame) stays zero to round-off.
  const double m1 = physics_testing::SphereMass(r1, kRho);
  const double m2 = physics_testing::SphereMass(r2, kRho);
  EXPECT_LE(std::abs(m1 * u1.x + m2 * u2.x), 1e-12 * m1 * v0);
}

TEST(ElasticImpactTest, SphereWallMatchesHertz) {
  const double r = 1e-3, v0 = 0.5;
  const ImpactRun run = RunSphereWall(r, v0, /*restitution=*/1.0, /*every_step=*/true);
  ASSERT_GT(run.result.states_size(), 200);
  // Tolerances as in SphereSphereMatchesHertz, for the same reasons.
  EXPECT_NEAR(MeasuredContactTime(run), run.theory.contact_time_s,
              0.015 * run.theory.contact_time_s);
  const double t_c = OverlapContactTime(run, /*wall=*/true, r, 0.0);
  physics_testing::ReportMeasure("sphere-wall contact time [s]", t_c, run.theory.contact_time_s);
  EXPECT_NEAR(t_c, run.theory.contact_time_s, 0.002 * run.theory.contact_time_s);
  physics_testing::ReportMeasure("sphere-wall peak force [N]", PeakForce(run, 0),
                                 run.theory.max_force_n);
  EXPECT_NEAR(PeakForce(run, 0), run.theory.max_force_n, 0.005 * run.theory.max_force_n);

  // The force the particle exerts on the floor is the reaction of the contact force on the
  // particle (pointing down, −z), at every step, to round-off.
  double peak_wall = 0.0;
  for (const auto& s : run.result.states()) {
    ASSERT_TRUE(physics_testing::HasWall(s, "floor"));
    const Vec3 fw = physics_testing::WallForce(s, "floor");
    const Vec3 fp = FromProto(physics_testing::FindParticle(s, 0)->force_n());
    ASSERT_LE(Norm(fw + fp), 1e-12 * run.theory.max_force_n) << "t = " << s.time_s();
    peak_wall = std::max(peak_wall, -fw.z);
  }
  EXPECT_NEAR(peak_wall, run.theory.max_force_n, 0.005 * run.theory.max_force_n);

  const auto& last = run.result.states(run.result.states_size() - 1);
  const Vec3 u = FromProto(physics_testing::FindParticle(last, 0)->velocity_m_s());
  physics_testing::ReportMeasure("sphere-wall peak wall force [N]", peak_wall,
                                 run.theory.max_force_n);
  physics_testing::ReportMeasure("sphere-wall rebound speed [m/s]", u.z, v0);
  EXPECT_NEAR(u.z, v0, 1e-3 * v0);  // rebound = v0, tolerance as above
  EXPECT_LE(std::abs(u.x) + std::abs(u.y), 1e-12 * v0);
}

TEST(ElasticImpactTest, SphereCylinderWallMatchesPlaneHertz) {
  const double r = 1e-3, v0 = 0.5;
  const ImpactRun run = RunSphereCylinder(r, v0);
  ASSERT_GT(run.result.states_size(), 200);
  // Overlap with the inside of the cylinder: ξ = |x| + r − R (axis at the origin).
  std::vector<double> t, xi;
  for (const auto& s : run.result.states()) {
    const auto* p = physics_testing::FindParticle(s, 0);
    ASSERT_NE(p, nullptr);
    t.push_back(s.time_s());
    xi.push_back(std::hypot(p->position_m().x(), p->position_m().y()) + r - kCylinderRadius);
  }
  std::vector<double> crossings;
  for (std::size_t k = 1; k < xi.size(); ++k) {
    if ((xi[k - 1] > 0.0) != (xi[k] > 0.0)) {
      crossings.push_back(t[k - 1] + (t[k] - t[k - 1]) * xi[k - 1] / (xi[k - 1] - xi[k]));
    }
  }
  ASSERT_EQ(crossings.size(), 2u);
  // Tolerances as for the plane (0.2 % on t_c, 0.5 % on F_max, 1e-3 on the rebound).
  const double t_c = crossings[1] - crossings[0];
  physics_testing::ReportMeasure("sphere-cylinder contact time [s]", t_c,
                                 run.theory.contact_time_s);
  EXPECT_NEAR(t_c, run.theory.contact_time_s, 0.002 * run.theory.contact_time_s);
  physics_testing::ReportMeasure("sphere-cylinder peak force [N]", PeakForce(run, 0),
                                 run.theory.max_force_n);
  EXPECT_NEAR(PeakForce(run, 0), run.theory.max_force_n, 0.005 * run.theory.max_force_n);
  double peak_wall = 0.0;
  for (const auto& s : run.result.states()) {
    peak_wall = std::max(peak_wall, physics_testing::WallForce(s, "die").x);
  }
  EXPECT_NEAR(peak_wall, run.theory.max_force_n, 0.005 * run.theory.max_force_n);
  const auto& last = run.result.states(run.result.states_size() - 1);
  const Vec3 u = FromProto(physics_testing::FindParticle(last, 0)->velocity_m_s());
  physics_testing::ReportMeasure("sphere-cylinder rebound speed [m/s]", -u.x, v0);
  EXPECT_NEAR(-u.x, v0, 1e-3 * v0);
}

// Oblique impact in gross sliding (Maw, Barber & Fawcett, Wear 38 (1976) 101; the sliding
// regime of the oblique-impact benchmark of Chung & Ooi, Granular Matter 13 (2011) 643).
// A sphere hits the steel plane with normal speed v_n and tangential speed v_t0 so large
// that the contact point slips throughout.
// Then the friction force is μ_s |F_n| at every instant, so the tangential impulse is μ_s
// times the normal one, J_n = m (1 + e) v_n = 2 m v_n (C_r = 1: no damping and no attractive
// tail, which would add to ∫|F_n| but not to ∫F_n):
//   Δv_t = −2 μ_s v_n,  Δω = r J_t / I = 5 μ_s v_n / r,  v_n' = v_n.
// Gross sliding holds if the slip speed never reaches zero: v_t0 > Δv_t + r Δω = 7 μ_s v_n
// (here 1 m/s > 0.35 m/s). Tolerances: Δv_t 0.5 % (discretisation, as for the impulse);
// Δω 1 %, because the lever arm is r − ξ_n/2, up to 0.5 % shorter than r at ξ_max ≈ 10 µm.
TEST(ObliqueImpactTest, GrossSlidingTangentialImpulseIsMuTimesNormalImpulse) {
  const double r = 1e-3, vn = 0.5, vt0 = 1.0, mu = 0.1;
  const physics_testing::HertzImpact theory = SphereWallTheory(r, vn);
  const double dt = theory.contact_time_s / kStepsPerContact;
  const double gap = 5.5 * vn * dt;
  v1::Scene scene;
  AddMaterial(&scene, "soft", kE, kNu, kRho);
  AddMaterial(&scene, "steel", kSteelE, kSteelNu, 7800.0);
  physics_testing::SetContactLaw(scene.mutable_wall_contact(), 1.0, mu, 0.0);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.65, 0.3, 0.0);  // unused
  AddParticle(&scene, {0, 0, r + gap}, {vt0, 0, -vn}, {}, r, 0);
  AddPlane(&scene, "floor", {0, 0, 0}, {0, 0, 1}, 1);
  const double end = gap / vn + 1.5 * theory.contact_time_s;
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(scene, dt, end, {end}),
                              physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->states_size(), 1);
  const auto* p = physics_testing::FindParticle(result->states(0), 0);
  ASSERT_NE(p, nullptr);
  ASSERT_EQ(Norm(FromProto(p->force_n())), 0.0) << "still in contact at the end";
  const double dvt = vt0 - p->velocity_m_s().x();
  const double dw = p->angular_velocity_rad_s().y();
  physics_testing::ReportMeasure("oblique: tangential speed loss [m/s]", dvt, 2 * mu * vn);
  physics_testing::ReportMeasure("oblique: spin gained [rad/s]", dw, 5 * mu * vn / r);
  physics_testing::ReportMeasure("oblique: normal rebound [m/s]", p->velocity_m_s().z(), vn);
  EXPECT_NEAR(dvt, 2 * mu * vn, 0.005 * 2 * mu * vn);
  EXPECT_NEAR(dw, 5 * mu * vn / r, 0.01 * 5 * mu * vn / r);
  EXPECT_NEAR(p->velocity_m_s().z(), vn, 1e-3 * vn);
  EXPECT_GT(p->velocity_m_s().x() - r * dw, 0.0);  // still slipping at separation
}

// ---- restitution ------------------------------------------------------------------------
class RestitutionTest : public ::testing::TestWithParam<std::tuple<double, double>> {};

// Achieved e for a sphere–sphere (equal 1 mm spheres) and a sphere–wall impact equals C_r,
// independent of speed. One Δt for all speeds, t_c(1 m/s) / 200, so the slower impacts are
// resolved by up to 500 steps (t_c ∝ v0^(−1/5)) and the discrete runs are not mere rescaled
// copies of each other. Tolerance: |e − C_r| ≤ 0.005, about 4× the worst discretisation
// error of a semi-implicit Euler integration at 200 steps per contact (1.3e-3, C_r = 0.2).
// Our own integration of the clipped variant (F_n ≥ 0) gives e = 0.325, 0.550, 0.808 for
// C_r = 0.2, 0.5, 0.8, so a kernel that clipped would fail; one with a speed-independent
// damping coefficient would fail on the speed range.
TEST_P(RestitutionTest, AchievedRestitutionEqualsInput) {
  const auto [restitution, v0] = GetParam();
  {
    const double dt = SphereSphereTheory(1e-3, 1e-3, 1.0).contact_time_s / kStepsPerContact;
    const ImpactRun run = RunSphereSphere(1e-3, 1e-3, v0, restitution, /*every_step=*/false, dt);
    ASSERT_EQ(run.result.states_size(), 1);
    const auto& s = run.result.states(0);
    const auto* p0 = physics_testing::FindParticle(s, 0);
    const auto* p1 = physics_testing::FindParticle(s, 1);
    ASSERT_NE(p0, nullptr);
    ASSERT_NE(p1, nullptr);
    // The spheres must have separated by the end of the run (no force left).
    EXPECT_EQ(Norm(FromProto(p0->force_n())), 0.0);
    const double e = (p1->velocity_m_s().x() - p0->velocity_m_s().x()) / v0;
    physics_testing::ReportMeasure(
        "e sphere-sphere C_r=" + std::to_string(restitution) + " v0=" + std::to_string(v0), e,
        restitution);
    EXPECT_NEAR(e, restitution, 0.005) << "sphere-sphere, v0 = " << v0;
  }
  {
    const double dt = SphereWallTheory(1e-3, 1.0).contact_time_s / kStepsPerContact;
    const ImpactRun run = RunSphereWall(1e-3, v0, restitution, /*every_step=*/false, dt);
    ASSERT_EQ(run.result.states_size(), 1);
    const auto* p = physics_testing::FindParticle(run.result.states(0), 0);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(Norm(FromProto(p->force_n())), 0.0);
    const double e = p->velocity_m_s().z() / v0;
    physics_testing::ReportMeasure(
        "e sphere-wall C_r=" + std::to_string(restitution) + " v0=" + std::to_string(v0), e,
        restitution);
    EXPECT_NEAR(e, restitution, 0.005) << "sphere-wall, v0 = " << v0;
  }
}

INSTANTIATE_TEST_SUITE_P(CrTimesSpeed, RestitutionTest,
                         ::testing::Combine(::testing::Values(0.2, 0.5, 0.8),
                                            ::testing::Values(0.01, 0.1, 1.0)));

}  // namespace
}  // namespace bpmcal
