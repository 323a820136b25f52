// Oblique impacts with friction (physics.md §2.1): the Coulomb limit on the total tangential
// force at every step, and the gross-sliding closed forms of the Chung & Ooi (2011) benchmark
// (Granular Matter 13:643, Tests 4–8: oblique sphere–wall and sphere–sphere impacts, with and
// without initial spin), in the dimensionless form docs/validation.md derives:
//
//   Ψ = (tangential velocity of the contact point) / (μ_s (1 + e) v_n0),  e = v_n'/v_n0,
//   gross sliding throughout the contact:  Ψ2 = Ψ1 − (1 + m r²/I) = Ψ1 − 7/2 (solid sphere),
//   spin change  r Δω / (μ_s (1 + e) v_n0) = 5/2 (wall) and centre speed change 1,
// for a sphere on a plane and, with relative velocities, for two identical spheres.
//
// Material: E = 100 MPa, ν = 0.3, ρ = 1000 kg/m³ spheres of r = 1 mm on steel (210 GPa, 0.3);
// Δt = t_c / 200 (t_c the elastic Hertz contact time, Johnson §11.4), no gravity.
#include <algorithm>
#include <cmath>
#include <string>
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

constexpr double kE = 1e8, kNu = 0.3, kRho = 1000.0;
constexpr double kSteelE = 210e9, kSteelNu = 0.3;
constexpr double kR = 1e-3;
constexpr double kVn = 0.5;  // normal approach speed [m/s]
constexpr double kRestitution = 0.5;
constexpr double kMu = 0.3;

double ContactTimeWall() {
  return physics_testing::ElasticHertzImpact(
             physics_testing::SphereMass(kR, kRho), kR,
             physics_testing::EffectiveModulus(kE, kNu, kSteelE, kSteelNu), kVn)
      .contact_time_s;
}

// A sphere approaching the steel plane z = 0 ("floor") at v_n0 = kVn with tangential centre
// velocity vt (along x) and spin wy (about y). Records every step when `every_step`, else the
// end only. `rule` sets scene.tangential_limit.
v1::SimulationResult RunWall(double vt, double wy, bool every_step, v1::TangentialLimit rule,
                             double* dt_out, v1::ContactArm arm = v1::CONTACT_ARM_UNSPECIFIED) {
  const double dt = ContactTimeWall() / 200.0;
  *dt_out = dt;
  const double gap = 5.5 * kVn * dt;
  v1::Scene scene;
  AddMaterial(&scene, "soft", kE, kNu, kRho);
  AddMaterial(&scene, "steel", kSteelE, kSteelNu, 7800.0);
  physics_testing::SetContactLaw(scene.mutable_wall_contact(), kRestitution, kMu, 0.0);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.65, 0.3, 0.0);  // unused
  scene.set_tangential_limit(rule);
  scene.set_contact_arm(arm);
  AddParticle(&scene, {0, 0, kR + gap}, {vt, 0, -kVn}, {0, wy, 0}, kR, 0);
  AddPlane(&scene, "floor", {0, 0, 0}, {0, 0, 1}, 1);
  // 1.6 t_c covers the damped contact (1.30 t_c at C_r = 0.2, impact_test.cc).
  const double end = gap / kVn + 1.6 * ContactTimeWall();
  const auto times =
      every_step ? physics_testing::StepAlignedTimes(dt, 1, 1, end) : std::vector<double>{end};
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(scene, dt, end, times),
                              physics_testing::OnTestBackend());
  EXPECT_TRUE(result.ok()) << result.status();
  return result.ok() ? *std::move(result) : v1::SimulationResult{};
}

// Largest |F_t| / (μ_s max(F_n, 0)) over all recorded steps (0/0 counts as 0; F_t ≠ 0 with
// F_n ≤ 0 counts as infinity).
double WorstCoulombRatio(const v1::SimulationResult& r, int* contact_steps) {
  double worst = 0.0;
  *contact_steps = 0;
  for (const v1::StateSample& s : r.states()) {
    const Vec3 f = FromProto(s.particles(0).force_n());
    const double ft = std::hypot(f.x, f.y);
    if (f.z == 0.0 && ft == 0.0) continue;
    ++*contact_steps;
    const double lim = kMu * std::max(f.z, 0.0);
    worst = std::max(worst, lim > 0.0 ? ft / lim : (ft > 0.0 ? INFINITY : 0.0));
  }
  return worst;
}

TEST(CoulombLimitTest, TotalTangentialForceNeverExceedsMuTimesNormalForce) {
  // Oblique impact at 45° (v_t = v_n = 0.5 m/s), C_r = 0.5: at contact onset the tangential
  // dashpot alone is far above μ_s F_n. physics.md §2.1: |F_t| ≤ μ_s max(F_n, 0) at EVERY step,
  // onset and the attractive tail included. Tolerance: 1e-12 relative (rounding of the cap).
  double dt = 0.0;
  const v1::SimulationResult total = RunWall(kVn, 0.0, true, v1::TANGENTIAL_LIMIT_TOTAL, &dt);
  int steps = 0;
  const double worst = WorstCoulombRatio(total, &steps);
  physics_testing::ReportValue("total rule: max |F_t|/(mu F_n) over the impact", worst);
  EXPECT_GT(steps, 150);  // the contact was resolved by ~200 steps
  EXPECT_LE(worst, 1.0 + 1e-12);
  // The same impact under MUSEN's spring-only rule exceeds the limit (so this test can fail):
  // the dashpot is added uncapped while the spring sticks.
  const v1::SimulationResult musen = RunWall(kVn, 0.0, true, v1::TANGENTIAL_LIMIT_SPRING_ONLY, &dt);
  const double worst_musen = WorstCoulombRatio(musen, &steps);
  physics_testing::ReportValue("spring_only rule: max |F_t|/(mu F_n)", worst_musen);
  EXPECT_GT(worst_musen, 2.0);
}

struct Rebound {
  double e = 0.0;       // v_n' / v_n0
  double kappa = 0.0;   // J_n^+ / J_n: positive-force normal impulse over the net one
  double psi1 = 0.0;    // incident contact-point slip / S, S = μ_s J_n^+ / m*
  double psi2 = 0.0;    // rebound contact-point slip / S
  double spin = 0.0;    // r Δω_y / S (of the sphere that is measured)
  double centre = 0.0;  // −Δv_x / S
  double psi1_co = 0.0, psi2_co = 0.0;  // Chung & Ooi's form: slip / (μ_s (1 + e) v_n0)
};

// J_n^+ = Σ max(F_n, 0) Δt over the recorded steps of the measured particle (its force along
// +z is the normal force). The kernel integrates v += F/m Δt with exactly these forces, so
// Σ F Δt is the momentum change to rounding.
double PositiveNormalImpulse(const v1::SimulationResult& r, int index, double dt) {
  double j = 0.0;
  for (const v1::StateSample& s : r.states()) {
    j += std::max(FromProto(physics_testing::FindParticle(s, index)->force_n()).z, 0.0) * dt;
  }
  return j;
}

// Contact-point slip of a sphere on the floor: v_c = v_x − r ω_y (ω × (−r ẑ) = −r ω_y x̂).
Rebound MeasureWall(double vt, double wy) {
  double dt = 0.0;
  // Chung & Ooi's relations are rigid-body kinematics with the arm r: run with contact_arm =
  // radius, so the moment is r × F_t exactly (the default arm r − ξ/2 gives a spin change
  // smaller by the mean ξ/2r, ~0.3 % here; the friction law is the same).
  const v1::SimulationResult r =
      RunWall(vt, wy, true, v1::TANGENTIAL_LIMIT_TOTAL, &dt, v1::CONTACT_ARM_RADIUS);
  Rebound out;
  if (r.states_size() < 100) {
    ADD_FAILURE() << "too few states";
    return out;
  }
  const v1::ParticleState& p = r.states(r.states_size() - 1).particles(0);
  EXPECT_EQ(Norm(FromProto(p.force_n())), 0.0) << "still in contact at the end";
  const double m = physics_testing::SphereMass(kR, kRho);
  out.e = p.velocity_m_s().z() / kVn;
  const double jn = m * (1.0 + out.e) * kVn;
  const double jn_plus = PositiveNormalImpulse(r, 0, dt);
  out.kappa = jn_plus / jn;
  const double scale = kMu * jn_plus / m;
  out.psi1 = (vt - kR * wy) / scale;
  out.psi2 = (p.velocity_m_s().x() - kR * p.angular_velocity_rad_s().y()) / scale;
  out.spin = kR * (p.angular_velocity_rad_s().y() - wy) / scale;
  out.centre = (vt - p.velocity_m_s().x()) / scale;
  out.psi1_co = (vt - kR * wy) / (kMu * (1.0 + out.e) * kVn);
  out.psi2_co =
      (p.velocity_m_s().x() - kR * p.angular_velocity_rad_s().y()) / (kMu * (1.0 + out.e) * kVn);
  return out;
}

// Gross sliding at every step means F_t = −μ_s max(F_n, 0) t̂ at every step, so the relations
// hold to rounding when Ψ is scaled by the positive normal impulse: tolerance 1e-9 relative
// (to Ψ1, the spin and centre ratios) for a wall. In Chung & Ooi's scaling by (1 + e) v_n0 the drop
// is (7/2) κ, κ = J_n^+/J_n: the unclipped Tsuji normal force turns attractive just before
// separation (physics.md §2.1), where friction is zero. κ is a property of the normal law
// (1.0335 at C_r = 0.5 by our own 1-D integration at Δt = t_c/6000), asserted in [1, 1.05].
void ExpectGrossSliding(const Rebound& r, double spin, double centre, const std::string& what,
                        double tol = 1e-9) {
  physics_testing::ReportMeasure(what + " psi2", r.psi2, r.psi1 - 3.5);
  physics_testing::ReportMeasure(what + " psi2 (Chung-Ooi scaling)", r.psi2_co,
                                 r.psi1_co - 3.5 * r.kappa);
  physics_testing::ReportValue(what + " kappa = Jn+/Jn", r.kappa);
  EXPECT_NEAR(r.psi2, r.psi1 - 3.5, tol * r.psi1) << what;
  EXPECT_NEAR(r.spin, spin, tol * spin) << what;
  EXPECT_NEAR(r.centre, centre, tol * centre) << what;
  EXPECT_NEAR(r.psi2_co, r.psi1_co - 3.5 * r.kappa, tol * r.psi1_co) << what;
  EXPECT_GE(r.kappa, 1.0);
  EXPECT_LE(r.kappa, 1.05);
  EXPECT_NEAR(r.e, kRestitution, 0.005);  // restitution tests' tolerance (impact_test.cc)
}

TEST(ChungOoiGrossSlidingTest, SphereOnPlaneReboundFollowsPsi2EqualsPsi1MinusSevenHalves) {
  // Tests 4/5 of Chung & Ooi: no initial spin, incidence by tangential speed; Ψ1 ≈ 5, 8, 14
  // (in (1 + e) v_n0 units) are all in gross sliding (Ψ1 > 7/2 κ: the slip never reaches 0).
  for (double psi1 : {5.0, 8.0, 14.0}) {
    const double vt = psi1 * kMu * (1.0 + kRestitution) * kVn;
    ExpectGrossSliding(MeasureWall(vt, 0.0), 2.5, 1.0, "wall psi1=" + std::to_string(psi1));
  }
}

TEST(ChungOoiGrossSlidingTest, RotatingSphereOnPlaneFollowsTheSameRelation) {
  // Tests 6/8 of Chung & Ooi: the slip comes from an initial spin (no tangential centre
  // speed, or a speed opposing the spin). Ψ1 = (v_t − r ω_y)/(μ(1+e)v_n0) = 6 and 10.
  const double scale = kMu * (1.0 + kRestitution) * kVn;
  for (auto [vt, psi1] : {std::pair{0.0, 6.0}, std::pair{-0.2, 10.0}}) {
    const double wy = (vt - psi1 * scale) / kR;
    ExpectGrossSliding(MeasureWall(vt, wy), 2.5, 1.0, "spinning psi1=" + std::to_string(psi1));
  }
}

TEST(ChungOoiGrossSlidingTest, TwoIdenticalSpheresFollowTheRelationInRelativeVelocities) {
  // Test 7 of Chung & Ooi: two identical spheres, relative normal speed v_n0 along z, opposite
  // tangential speeds ±u/2 along x. With m* = m/2 and S = μ J_n^+/m*, the slip of the contact
  // points changes by J_t (2/m)(1 + 5/2) = (7/2) S, so Ψ2 = Ψ1 − 7/2 as for the wall; each
  // sphere's spin changes by r Δω = (5/2) J_t/m = (5/4) S and its centre speed by S/2.
  // Unlike a wall, the contact normal turns while the spheres slide past each other, by
  // u t_c / 2r in all, which tilts the normal force into x. Two measures keep that small: a
  // slow impact (v_n0 = 0.05 m/s: tilt ∝ v^(4/5)) and a start offset in x so
  // that the normal is vertical at mid-contact (the tilt's first-order effect cancels).
  // Tolerance on the ratios: θ/μ_s relative, θ the total turn of the normal measured over the
  // contact (6.7e-3 rad): the x part of the normal impulse is at most J_n^+ sin θ, i.e.
  // θ/μ_s of the friction impulse μ_s J_n^+ (the damped force is not symmetric about
  // mid-contact, so the cancellation is only partial).
  const double vn = 0.05;
  const double m = physics_testing::SphereMass(kR, kRho);
  const double tc = physics_testing::ElasticHertzImpact(
                        0.5 * m, 0.5 * kR, physics_testing::EffectiveModulus(kE, kNu, kE, kNu), vn)
                        .contact_time_s;
  const double dt = tc / 200.0, gap = 5.5 * vn * dt;
  const double u = 6.0 * kMu * (1.0 + kRestitution) * vn;
  const double x_mid = u * (gap / vn + 0.5 * tc);  // relative x travel until mid-contact
  v1::Scene scene;
  AddMaterial(&scene, "soft", kE, kNu, kRho);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), kRestitution, kMu, 0.0);
  scene.set_contact_arm(v1::CONTACT_ARM_RADIUS);  // rigid-body arm r, as for the wall cases
  // Sphere 0 below moving up and −x, sphere 1 above moving down and +x.
  AddParticle(&scene, {0, 0, 0}, {-0.5 * u, 0, 0.5 * vn}, {}, kR, 0);
  AddParticle(&scene, {-x_mid, 0, 2 * kR + gap}, {0.5 * u, 0, -0.5 * vn}, {}, kR, 0);
  const double end = gap / vn + 1.6 * tc;
  auto result = RunSimulation(physics_testing::MakeDynamicSpec(
                                  scene, dt, end, physics_testing::StepAlignedTimes(dt, 1, 1, end)),
                              physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  const v1::StateSample& last = result->states(result->states_size() - 1);
  const v1::ParticleState& p0 = *physics_testing::FindParticle(last, 0);
  const v1::ParticleState& p1 = *physics_testing::FindParticle(last, 1);
  EXPECT_EQ(Norm(FromProto(p1.force_n())), 0.0) << "still in contact";
  // Contact point of 1 is at −r ẑ from its centre: slip v_x − r ω_y; of 0 at +r ẑ: v_x + r ω_y.
  auto slip = [](const v1::ParticleState& a, const v1::ParticleState& b) {
    return (b.velocity_m_s().x() - kR * b.angular_velocity_rad_s().y()) -
           (a.velocity_m_s().x() + kR * a.angular_velocity_rad_s().y());
  };
  Rebound r;
  r.e = (p1.velocity_m_s().z() - p0.velocity_m_s().z()) / vn;
  const double jn_plus = PositiveNormalImpulse(*result, 1, dt);  // force on 1 is along +z
  r.kappa = jn_plus / (0.5 * m * (1.0 + r.e) * vn);
  const double scale = kMu * jn_plus / (0.5 * m);
  r.psi1 = u / scale;
  r.psi2 = slip(p0, p1) / scale;
  r.spin = kR * p1.angular_velocity_rad_s().y() / scale;
  r.centre = (0.5 * u - p1.velocity_m_s().x()) / scale;
  r.psi1_co = u / (kMu * (1.0 + r.e) * vn);
  r.psi2_co = slip(p0, p1) / (kMu * (1.0 + r.e) * vn);
  Vec3 n_first, n_last;
  for (const v1::StateSample& s : result->states()) {
    const auto* a = physics_testing::FindParticle(s, 0);
    const auto* b = physics_testing::FindParticle(s, 1);
    if (Norm(FromProto(b->force_n())) == 0.0) continue;
    const Vec3 d = FromProto(b->position_m()) - FromProto(a->position_m());
    if (Norm(n_first) == 0.0) n_first = d / Norm(d);
    n_last = d / Norm(d);
  }
  const double theta = std::acos(std::min(1.0, Dot(n_first, n_last)));
  physics_testing::ReportValue("sphere-sphere: turn of the normal over the contact [rad]", theta);
  ASSERT_GT(theta, 0.0);
  ASSERT_LT(theta, 1e-2);
  ExpectGrossSliding(r, 1.25, 0.5, "sphere-sphere psi1=6", theta / kMu);
}

}  // namespace
}  // namespace bpmcal
