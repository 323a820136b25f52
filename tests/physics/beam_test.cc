// A bonded cantilever chain against beam theory (physics.md §2.2, §2.6): N + 1 particles in a
// straight line along x, N bonds of length L, particle 0 fixed (a clamp: no translation, no
// rotation), a constant transverse force P along −z on the tip particle N.
//
// Closed form of the chain (derived for this test from the bond law of solver/model/bond.h,
// small deflections). In the (x, z) plane a bond from node k to k + 1 carries the shear spring
// ξ = u_{k+1} − u_k + (L/2)(θ_k + θ_{k+1}) with force k_t ξ, k_t = G_b A/L, the bending moment
// k_be (θ_{k+1} − θ_k), k_be = E_b I/L, and the arm moment (L/2) k_t ξ on each end. Force
// balance node by node from the tip gives ξ = P/k_t in every bond; moment balance gives
// k_be Δθ_e = P L (N − e − ½) (the beam's moment at the bond's midpoint), so θ_e = (P L/k_be)
// (e N − e²/2), exactly the Euler–Bernoulli slope at the nodes. Summing the ξ relation:
//   δ_chain = N P/k_t + P L² (4N³ − N)/(12 k_be)
//           = P ℓ/(G_b A) + P ℓ³/(3 E_b I) − P ℓ L²/(12 E_b I),   ℓ = N L.
// That is Timoshenko's tip deflection with shear coefficient κ = 1 (the bond's shear stiffness
// G_b A/L has no κ) minus a discretisation term, 1/(4N²) of the bending part.
//
// Tolerances. The run starts at rest with the load applied at once, so the chain oscillates
// about its static shape. Bond damping (viscous_ratio 1) damps what strains the shear springs,
// but the bending modes barely do, so the tip deflection is averaged over a window of W = 400
// periods of the lowest mode (20 samples per period). For u(t) = u_s + Σ a_k cos(ω_k t + φ_k)
// the window mean differs from u_s by at most Σ 2|a_k|/(ω_k W) ≤ s/(ω₁ W), s the spread
// (max − min) in the window; ω₁ is taken as half the Euler–Bernoulli estimate below (lumped
// masses lower it). The mean must match δ_chain within 1e-3 δ plus that bound, and the bound
// itself must stay below 1e-3 δ (small-deflection theory: δ/ℓ ≈ 1e-4, geometric terms
// ~(δ/ℓ)² ≈ 1e-8). Without its shear term the chain's value would be off by 60 %,
// 12 % and 3 % for N = 1, 2, 4 (shear/bending = 1.8/(4N² − 1) here), so the shear term is
// checked; Timoshenko (κ = 1) is met within its discretisation term.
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
using physics_testing::FindParticle;
using physics_testing::kPi;

constexpr double kR = 1e-3, kRb = 1e-3, kL = 2e-3;  // touching spheres, bond radius = r
constexpr double kEb = 1e7, kNub = 0.2, kRho = 1000.0;

struct Measured {
  double mean = 0.0, spread = 0.0;
  double averaging_bound = 0.0;  // s/(ω₁ W) [m]
};

Measured TipDeflection(int n, double p) {
  v1::Scene scene;
  AddMaterial(&scene, "m", 1e7, 0.2, kRho);
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.3, 0.0);
  v1::BondLaw* law = scene.mutable_bond_law();
  law->set_youngs_modulus_pa(kEb);
  law->set_poisson_ratio(kNub);
  law->set_elastic_only(true);
  law->set_viscous_ratio(1.0);
  for (int k = 0; k <= n; ++k) AddParticle(&scene, {k * kL, 0, 0}, {}, {}, kR, 0);
  for (int k = 0; k < n; ++k) physics_testing::AddBond(&scene, k + 1, k, kRb, kL);
  scene.mutable_particles(0)->set_fixed(true);
  scene.mutable_particles(n)->mutable_external_force_n()->set_z(-p);
  // Lowest bending frequency, Euler–Bernoulli cantilever with the chain's mass per length
  // μ = m/L: ω₁ ≈ 1.875² sqrt(E I/(μ ℓ⁴)); 200 periods to settle, then the 400-period window.
  const double m = physics_testing::SphereMass(kR, kRho);
  const double ei = kEb * 0.25 * kPi * std::pow(kRb, 4);
  const double ell = n * kL;
  const double omega1 = 1.875 * 1.875 * std::sqrt(ei / (m / kL * std::pow(ell, 4)));
  const double period = 2.0 * kPi / omega1, window = 400.0 * period;
  const double end = 200.0 * period + window;
  v1::Scene probe = scene;
  const double dt = RecommendedTimeStep(probe);
  std::vector<double> times;
  for (int k = 0; k < 8000; ++k) times.push_back(end - window + k * window / 8000.0);
  v1::SimulationSpec spec = physics_testing::MakeDynamicSpec(scene, dt, end, times);
  spec.mutable_scenario()->mutable_dynamic()->add_particles(n);  // the tip only
  auto result = RunSimulation(spec, physics_testing::OnTestBackend());
  EXPECT_TRUE(result.ok()) << result.status();
  if (!result.ok()) return {};
  Measured out;
  double lo = 1e300, hi = -1e300;
  for (const v1::StateSample& s : result->states()) {
    const double u = -FindParticle(s, n)->position_m().z();
    out.mean += u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  out.mean /= result->states_size();
  out.spread = hi - lo;
  out.averaging_bound = out.spread / (0.5 * omega1 * window);
  return out;
}

TEST(BeamTest, CantileverChainTipComplianceIncludesShear) {
  const double area = kPi * kRb * kRb, inertia = 0.25 * kPi * std::pow(kRb, 4);
  const double g = kEb / (2.0 * (1.0 + kNub));
  const double k_t = g * area / kL, k_be = kEb * inertia / kL;
  for (int n : {1, 2, 4}) {
    const double ell = n * kL;
    // P for δ/ℓ ≈ 1e-4 (small deflections).
    const double bending = std::pow(ell, 3) / (3.0 * kEb * inertia);
    const double p = 1e-4 * ell / bending;
    const double chain = n * p / k_t + p * kL * kL * (4.0 * n * n * n - n) / (12.0 * k_be);
    const double timoshenko = p * ell / (g * area) + p * bending;
    const double euler_bernoulli = p * bending;
    const Measured tip = TipDeflection(n, p);
    const std::string tag = "cantilever N=" + std::to_string(n);
    physics_testing::ReportMeasure(tag + ": tip deflection vs chain closed form [m]", tip.mean,
                                   chain);
    physics_testing::ReportMeasure(tag + ": tip deflection vs Timoshenko (kappa 1) [m]", tip.mean,
                                   timoshenko);
    physics_testing::ReportValue(tag + ": spread in the averaging window / delta",
                                 tip.spread / chain);
    physics_testing::ReportValue(tag + ": averaging bound / delta", tip.averaging_bound / chain);
    const double tol = 1e-3 * chain + tip.averaging_bound;
    EXPECT_LT(tip.averaging_bound, 1e-3 * chain) << tag;
    EXPECT_NEAR(tip.mean, chain, tol) << tag;
    // Timoshenko within the discretisation term P ℓ L²/(12 E I) (plus the tolerance).
    EXPECT_NEAR(tip.mean, timoshenko, p * ell * kL * kL / (12.0 * kEb * inertia) + tol) << tag;
    // The shear term is resolved: the chain's bending part alone is off by more than 5× the
    // tolerance, and so is Euler–Bernoulli.
    EXPECT_GT(std::fabs(tip.mean - (chain - n * p / k_t)), 5.0 * tol) << tag;
    EXPECT_GT(std::fabs(tip.mean - euler_bernoulli), tol) << tag;
  }
}

}  // namespace
}  // namespace bpmcal
