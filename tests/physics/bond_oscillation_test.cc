// A bonded pair through RunSimulation: free axial and torsional oscillations of two equal
// spheres joined by one bond, against the harmonic oscillator (physics.md §2.2 stiffnesses).
// The spec is written as a scene file would be (protobuf JSON, parsed by protobuf itself),
// so this also checks that the documented file format reaches the kernel unchanged.
//
// Pair: r = 0.5 mm, ρ = 1000 kg/m³ → m = 5.236e-7 kg, I = 0.4 m r² = 5.236e-14 kg m².
// Bond: r_b = 0.25 mm, A = π r_b² = 1.9635e-7 m², J_b = π r_b⁴ / 2 = 6.136e-15 m⁴,
// L0 = 1 mm (the spheres touch), E_b = 10 MPa, ν_b = 0.25 → G_b = 4 MPa.
//  axial:   k_nb = E_b A / L0 = 1963.5 N/m, m* = m/2, ω_a = √(k_nb/m*), T_a = 72.6 µs
//  torsion: k_tw = G_b J_b / L0 = 2.454e-5 N m; with M = ∓k_tw (φ_i − φ_j) on i and j,
//           the relative twist obeys θ'' = −(2 k_tw / I) θ, so T_tw = 2π √(I / (2 k_tw))
//           = 205 µs.
// Δt = 0.2 µs: 363 and 1026 steps per period. The semi-implicit Euler frequency error,
// (ω Δt)² / 24, is 1.3e-5 (axial) and 1.6e-6 (torsion); zero crossings are interpolated
// linearly between steps (error ~1e-6 of the period). Tolerances below are 0.2 %.
#include <cmath>
#include <string>
#include <vector>

#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

using physics_testing::kPi;

// Velocities ±0.4330 m/s (relative 0.866 m/s) give an axial amplitude
// v_rel / ω_a = 1.0e-5 m: a strain of 1 %, inside the elastic range −ε_y = −3.52 % ..
// ε_yt = 5 %. The spheres overlap by up to 10 µm in compression; with bonded_contact
// after_yield (the default) an intact bond suppresses that contact, so the compression half
// period must equal the tension one.
constexpr char kAxialPair[] = R"json({
  "scene": {
    "materials": [{"name": "soft", "youngs_modulus_pa": 1e7, "poisson_ratio": 0.3,
                   "density_kg_m3": 1000}],
    "particle_contact": {"restitution": 0.5, "sliding_friction": 0.3},
    "bond_law": {"youngs_modulus_pa": 1e7, "poisson_ratio": 0.25, "yield_strain": 0.0352,
                 "softening_ratio": -0.9, "interlocking_ratio": 30},
    "particles": [
      {"position_m": {"x": 0, "y": 0, "z": 0}, "velocity_m_s": {"x": -0.4330127},
       "radius_m": 5e-4, "material": 0},
      {"position_m": {"x": 1e-3, "y": 0, "z": 0}, "velocity_m_s": {"x": 0.4330127},
       "radius_m": 5e-4, "material": 0}],
    "bonds": [{"i": 0, "j": 1, "radius_m": 2.5e-4}]
  },
  "scenario": {"name": "axial-pair", "time_step_s": 2e-7,
               "dynamic": {"end_time_s": 2.2e-4}}
})json";

// Same pair at rest, spinning in opposite senses about the bond axis at ±Ω; the relative
// spin 2Ω = 0.01 ω_tw makes a twist amplitude of 0.01 rad.
constexpr char kTwistPair[] = R"json({
  "scene": {
    "materials": [{"name": "soft", "youngs_modulus_pa": 1e7, "poisson_ratio": 0.3,
                   "density_kg_m3": 1000}],
    "particle_contact": {"restitution": 0.5, "sliding_friction": 0.3},
    "bond_law": {"youngs_modulus_pa": 1e7, "poisson_ratio": 0.25, "yield_strain": 0.0352,
                 "softening_ratio": -0.9, "interlocking_ratio": 30},
    "particles": [
      {"position_m": {"x": 0, "y": 0, "z": 0}, "angular_velocity_rad_s": {"x": 153.09},
       "radius_m": 5e-4, "material": 0},
      {"position_m": {"x": 1e-3, "y": 0, "z": 0}, "angular_velocity_rad_s": {"x": -153.09},
       "radius_m": 5e-4, "material": 0}],
    "bonds": [{"i": 0, "j": 1, "radius_m": 2.5e-4}]
  },
  "scenario": {"name": "twist-pair", "time_step_s": 2e-7,
               "dynamic": {"end_time_s": 4.2e-4}}
})json";

v1::SimulationSpec ParseSpec(const char* json) {
  v1::SimulationSpec spec;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &spec);
  EXPECT_TRUE(status.ok()) << status.ToString();
  return spec;
}

// Times at which the samples y(t_k) change sign, by linear interpolation.
std::vector<double> ZeroCrossings(const std::vector<double>& t, const std::vector<double>& y) {
  std::vector<double> out;
  for (std::size_t k = 1; k < y.size(); ++k) {
    if ((y[k - 1] < 0.0) != (y[k] < 0.0)) {
      out.push_back(t[k - 1] + (t[k] - t[k - 1]) * y[k - 1] / (y[k - 1] - y[k]));
    }
  }
  return out;
}

struct Series {
  std::vector<double> t, stretch, spin0;  // s, m (L − L0), rad/s (ω_x of particle 0)
};

Series RunAndRecord(v1::SimulationSpec spec) {
  const double dt = spec.scenario().time_step_s();
  for (double t :
       physics_testing::StepAlignedTimes(dt, 1, 1, spec.scenario().dynamic().end_time_s())) {
    spec.mutable_scenario()->mutable_dynamic()->add_output_times_s(t);
  }
  Series s;
  auto result = RunSimulation(spec, physics_testing::OnTestBackend());
  EXPECT_TRUE(result.ok()) << result.status();
  if (!result.ok()) return s;
  for (const v1::StateSample& sample : result->states()) {
    const auto* a = physics_testing::FindParticle(sample, 0);
    const auto* b = physics_testing::FindParticle(sample, 1);
    if (a == nullptr || b == nullptr) continue;
    s.t.push_back(sample.time_s());
    s.stretch.push_back(Norm(physics_testing::FromProto(b->position_m()) -
                             physics_testing::FromProto(a->position_m())) -
                        1e-3);
    s.spin0.push_back(a->angular_velocity_rad_s().x());
  }
  return s;
}

constexpr double kMass = 4.0 / 3.0 * kPi * 1.25e-10 * 1000.0;  // (4/3) π r³ ρ, r = 0.5 mm
constexpr double kArea = kPi * 2.5e-4 * 2.5e-4;
constexpr double kJ = kPi * 2.5e-4 * 2.5e-4 * 2.5e-4 * 2.5e-4 / 2.0;

TEST(BondOscillationTest, AxialPeriodAndAmplitudeMatchBondStiffness) {
  const Series s = RunAndRecord(ParseSpec(kAxialPair));
  ASSERT_GT(s.t.size(), 1000u);
  const double k_nb = 1e7 * kArea / 1e-3;
  const double omega = std::sqrt(k_nb / (kMass / 2.0));
  const double period = 2.0 * kPi / omega;
  const std::vector<double> zc = ZeroCrossings(s.t, s.stretch);
  // Starts at L = L0 moving apart: crossings at T/2, T, 3T/2, ... (about 5 in 3 periods;
  // the one at t = 0 is not sampled).
  ASSERT_GE(zc.size(), 4u);
  const double measured = 2.0 * (zc.back() - zc.front()) / static_cast<double>(zc.size() - 1);
  physics_testing::ReportMeasure("axial period [s]", measured, period);
  EXPECT_NEAR(measured, period, 0.002 * period);
  // Tension half (first lobe, 0..T/2) and compression half (T/2..T) last equally long:
  // the intact bond is linear on both sides and suppresses the contact. Tolerance 0.2 % of T.
  EXPECT_NEAR(zc[0], 0.5 * period, 0.002 * period);
  EXPECT_NEAR(zc[1] - zc[0], 0.5 * period, 0.002 * period);
  // Amplitude v_rel / ω on both sides; the peak is sampled within π/363 of its phase, an
  // error of 4e-5. Tolerance 0.5 %.
  const double amplitude = 2.0 * 0.4330127 / omega;
  double max_stretch = 0.0, max_squeeze = 0.0;
  for (double x : s.stretch) {
    max_stretch = std::max(max_stretch, x);
    max_squeeze = std::max(max_squeeze, -x);
  }
  physics_testing::ReportMeasure("axial first half period [s]", zc[0], 0.5 * period);
  physics_testing::ReportMeasure("axial compression half period [s]", zc[1] - zc[0], 0.5 * period);
  physics_testing::ReportMeasure("axial tension amplitude [m]", max_stretch, amplitude);
  physics_testing::ReportMeasure("axial compression amplitude [m]", max_squeeze, amplitude);
  EXPECT_NEAR(max_stretch, amplitude, 0.005 * amplitude);
  EXPECT_NEAR(max_squeeze, amplitude, 0.005 * amplitude);
}

// bonded_contact = always (MUSEN's default): in the compression half the Hertz contact of the
// touching spheres (L0 = r_i + r_j, so overlap ξ = −(L − L0)) acts together with the bond:
//   m* x'' = −k_nb x + (4/3) E* √r* (−x)^(3/2)  for x = L − L0 < 0,   m* x'' = −k_nb x  for x > 0,
// with E* = E/(2(1 − ν²)) = 5.49 MPa, r* = r/2, C_r = 1 (no damping). The tension half is
// π/ω_a as before; the compression half has no closed form, so the reference is our own RK4
// integration of that equation at 1e5 steps (halving the step changes it by 2e-12). With ξ_max ≈ 10
// µm the contact stiffens the pair noticeably: the compression half is ~7 % shorter than π/ω_a.
// Tolerance 0.2 % of the half period, as for the other periods. never/after_yield would give
// π/ω_a, which this test rejects.
double CompressionHalfPeriodWithContact(double k_nb, double m_eff, double hertz, double v_rel) {
  // State (x, u = x'), from x = 0 moving into compression at −v_rel, until x returns to 0.
  auto accel = [&](double x) {
    return (-k_nb * x + (x < 0.0 ? hertz * std::pow(-x, 1.5) : 0.0)) / m_eff;
  };
  const double guess = kPi * std::sqrt(m_eff / k_nb);
  const int n = 100000;
  const double h = 1.5 * guess / n;
  double x = 0.0, u = -v_rel, t = 0.0;
  for (int k = 0; k < n; ++k) {
    const double k1x = u, k1u = accel(x);
    const double k2x = u + 0.5 * h * k1u, k2u = accel(x + 0.5 * h * k1x);
    const double k3x = u + 0.5 * h * k2u, k3u = accel(x + 0.5 * h * k2x);
    const double k4x = u + h * k3u, k4u = accel(x + h * k3x);
    const double x_new = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double u_new = u + h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u);
    if (k > 0 && x_new >= 0.0) return t + h * (-x) / (x_new - x);  // linear crossing
    x = x_new;
    u = u_new;
    t += h;
  }
  return 0.0;  // did not return within 1.5 π/ω_a: the caller's expectation fails
}

TEST(BondOscillationTest, AlwaysModeAddsHertzContactInCompression) {
  v1::SimulationSpec spec = ParseSpec(kAxialPair);
  spec.mutable_scene()->set_bonded_contact(v1::BONDED_CONTACT_ALWAYS);
  spec.mutable_scene()->mutable_particle_contact()->set_restitution(1.0);
  const Series s = RunAndRecord(spec);
  ASSERT_GT(s.t.size(), 1000u);
  const double k_nb = 1e7 * kArea / 1e-3, m_eff = kMass / 2.0;
  const double e_eff = 1e7 / (2.0 * (1.0 - 0.3 * 0.3));
  const double hertz = 4.0 / 3.0 * e_eff * std::sqrt(2.5e-4);
  const double tension_half = kPi * std::sqrt(m_eff / k_nb);
  const double compression_half =
      CompressionHalfPeriodWithContact(k_nb, m_eff, hertz, 2.0 * 0.4330127);
  const std::vector<double> zc = ZeroCrossings(s.t, s.stretch);
  ASSERT_GE(zc.size(), 3u);
  physics_testing::ReportMeasure("always: tension half period [s]", zc[0], tension_half);
  physics_testing::ReportMeasure("always: compression half period [s]", zc[1] - zc[0],
                                 compression_half);
  EXPECT_NEAR(zc[0], tension_half, 0.002 * tension_half);
  EXPECT_NEAR(zc[1] - zc[0], compression_half, 0.002 * compression_half);
  EXPECT_NEAR(zc[2] - zc[1], tension_half, 0.002 * tension_half);
  EXPECT_LT(compression_half, 0.98 * tension_half);  // the reference really differs
}

// bonded_contact = never (MUSEN CONNECTED_PP_CONTACT NO): while the bond exists there is no
// contact, so the compression half equals the tension half, π/ω_a (tolerance 0.2 %).
TEST(BondOscillationTest, NeverModeSuppressesContactOfBondedPair) {
  v1::SimulationSpec spec = ParseSpec(kAxialPair);
  spec.mutable_scene()->set_bonded_contact(v1::BONDED_CONTACT_NEVER);
  const Series s = RunAndRecord(spec);
  const double half = kPi * std::sqrt((kMass / 2.0) / (1e7 * kArea / 1e-3));
  const std::vector<double> zc = ZeroCrossings(s.t, s.stretch);
  ASSERT_GE(zc.size(), 2u);
  physics_testing::ReportMeasure("never: compression half period [s]", zc[1] - zc[0], half);
  EXPECT_NEAR(zc[0], half, 0.002 * half);
  EXPECT_NEAR(zc[1] - zc[0], half, 0.002 * half);
}

TEST(BondOscillationTest, TorsionPeriodMatchesTwistStiffness) {
  const Series s = RunAndRecord(ParseSpec(kTwistPair));
  ASSERT_GT(s.t.size(), 2000u);
  const double k_tw = (1e7 / (2.0 * 1.25)) * kJ / 1e-3;
  const double inertia = 0.4 * kMass * 2.5e-7;
  const double period = 2.0 * kPi * std::sqrt(inertia / (2.0 * k_tw));
  // ω_x of particle 0 = Ω cos(2π t / T): zero crossings at T/4, 3T/4, 5T/4, 7T/4.
  const std::vector<double> zc = ZeroCrossings(s.t, s.spin0);
  ASSERT_GE(zc.size(), 3u);
  const double measured = 2.0 * (zc.back() - zc.front()) / static_cast<double>(zc.size() - 1);
  physics_testing::ReportMeasure("torsion period [s]", measured, period);
  EXPECT_NEAR(measured, period, 0.002 * period);
  EXPECT_NEAR(zc[0], 0.25 * period, 0.002 * period);
  // Energy of the undamped oscillation returns: |ω| comes back to Ω after each half period
  // (at t = T/2 it is −Ω). Tolerance 0.5 % (sampled peak, as above).
  double min_spin = 0.0;
  for (double w : s.spin0) min_spin = std::min(min_spin, w);
  physics_testing::ReportMeasure("torsion spin after T/2 [rad/s]", min_spin, -153.09);
  EXPECT_NEAR(min_spin, -153.09, 0.005 * 153.09);
  // Twisting loads no axial force: the length stays L0 (physically exactly; 1 nm allows
  // round-off and the µ-strain a kernel might get from spin-induced centripetal terms).
  for (double x : s.stretch) ASSERT_LE(std::abs(x), 1e-9);
}

}  // namespace
}  // namespace bpmcal
