// A short end-to-end compaction of a coarse agglomerate through RunSimulation (issue 2):
// the force rises monotonically at first, bonds yield, the run stops at the stop force.
//
// Structure: the paper's bead envelope (D = 3.28 mm) packed with coarse particles
// (r = 328 µm, 2.15× the paper's 152.5 µm; φ = 0.45 → N = 56), bond radius
// r_b = 0.803 r (the paper's 122.5/152.5), bond gaps up to 107.5 µm, Table 2 laws (physics.md §5),
// C_r = 0.5. Loading: piston at 0.1 m/s (the paper: 3 mm/s). Quasi-static all the same: the
// agglomerate's lowest elastic period is ~2π√(M/k) with M ≈ 1e-6 kg and k ≳ 100 N/m, i.e.
// ≲ 0.6 ms, while the run lasts ~7 ms; and v_p is < 1e-3 of the bond's wave speed
// √(E_b/ρ) ≈ 200 m/s. Hence the force balance checked below.
#include <algorithm>
#include <cmath>
#include <string>

#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

using physics_testing::kPi;

constexpr double kPistonVelocity = 0.1;  // m/s
// Stop force. A bond yields in compression at E_b A ε_y = 4 MPa × π (263 µm)² × 0.0352
// = 0.031 N; with a few load chains between the plates the first yields are expected near
// 0.1 N. 0.3 N lies well past that (bonds yield and the load keeps rising on the new
// contacts) and is reached at ~20 % strain, in ~60,000 steps (~2 s on one core).
constexpr double kStopForce = 0.3;

v1::Scene CoarseBead() {
  v1::Scene scene;
  physics_testing::AddMaterial(&scene, "aerogel", 5e6, 0.2, 90.0);    // E_p, ν, ρ_p
  physics_testing::AddMaterial(&scene, "steel", 210e9, 0.3, 7800.0);  // plates
  physics_testing::SetContactLaw(scene.mutable_particle_contact(), 0.5, 0.4, 0.2);
  physics_testing::SetContactLaw(scene.mutable_wall_contact(), 0.5, 0.4, 0.2);
  physics_testing::SetTable2BondLaw(scene.mutable_bond_law());
  v1::AgglomerateSpec* agg = scene.mutable_agglomerate();
  agg->set_diameter_m(3.28e-3);
  agg->set_particle_radius_m(328e-6);
  // φ = 0.45, not the paper's 0.555: with only D/(2r) = 5 particle diameters across, the
  // container walls keep a random packing looser (the packer does not converge at 0.555 here:
  // 100,000 iterations, 105 µm residual overlap), while 0.45 converges in ~40 iterations.
  agg->set_solid_fraction(0.45);
  agg->set_seed(1);
  agg->set_bond_radius_m(0.803 * 328e-6);
  // The paper's bond gap range [−0.1 µm, 50 µm] scaled with the particle size (×2.15), so that
  // the coarse bead keeps a comparable coordination (paper: 2 × 2656 / 690 = 7.7).
  agg->set_bond_gap_max_m(50e-6 * 328.0 / 152.5);
  return scene;
}

TEST(CompactionTest, CoarseBeadLoadsYieldsAndStopsAtForce) {
  const v1::Scene bead = CoarseBead();
  v1::StructureStats stats;
  auto prepared = PrepareScene(bead, &stats);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  ASSERT_TRUE(stats.packing_converged()) << stats.DebugString();
  ASSERT_GT(prepared->bonds_size(), 2 * prepared->particles_size());  // coordination > 4

  v1::SimulationSpec spec;
  *spec.mutable_scene() = bead;
  v1::Scenario* sc = spec.mutable_scenario();
  sc->set_name("coarse-bead");
  const double dt = RecommendedTimeStep(*prepared);
  ASSERT_GT(dt, 0.0);
  sc->set_time_step_s(dt);
  sc->mutable_compaction()->set_piston_velocity_m_s(kPistonVelocity);
  sc->mutable_compaction()->set_piston_material(1);
  sc->mutable_compaction()->set_sample_displacement_m(2e-6);
  sc->mutable_stop()->set_max_force_n(kStopForce);
  // Safety nets that must not be reached first: 80 % of D and 50 ms of model time.
  sc->mutable_stop()->set_max_displacement_m(0.8 * 3.28e-3);
  sc->mutable_stop()->set_max_time_s(0.05);
  // Bond statistics every 20 µs of model time (2 µm of piston travel), to locate the first yield.
  sc->mutable_outputs()->set_bond_stats_interval_s(2e-5);

  auto result = RunSimulation(spec, physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  const v1::RunFacts& facts = result->facts();
  ASSERT_GT(result->curve_size(), 20);

  // 1. It stopped at the stop force, and the last curve point is that stop: F ≥ F_stop.
  EXPECT_EQ(facts.stop_reason(), v1::STOP_REASON_FORCE);
  const v1::CurvePoint& last = result->curve(result->curve_size() - 1);
  EXPECT_GE(last.piston_force_n(), kStopForce);

  // 2. Kinematics: displacement counts from first contact at the piston speed,
  //    d = v_p (t − t_fc), to within one step of travel either side (v_p Δt) plus round-off.
  for (const v1::CurvePoint& p : result->curve()) {
    EXPECT_NEAR(p.displacement_m(), kPistonVelocity * (p.time_s() - facts.first_contact_time_s()),
                2.0 * kPistonVelocity * dt + 1e-12)
        << "t = " << p.time_s();
  }

  // 3. Force rises monotonically at first: up to the first quasi-broken bond (first bond-stats
  //    sample with one) the structure is elastic bonds plus Hertz contacts with the plates,
  //    both stiffening, so F(d) must not decrease. Allowance: 2 % of the largest force in that
  //    range, for the rattle of a discrete packing under a moving plate and for bonds that
  //    already soften (physics.md §2.2: a bond past −ε_y stays INTACT on the softening line
  //    until f reaches 0 at ε = −ε_y (1 − 1/β) = −7.4 %, so the first softening is not
  //    observable in the outputs and may come a little earlier than the first quasi-broken).
  double d_yield = last.displacement_m();
  for (const v1::BondStatsSample& b : result->bond_stats()) {
    if (b.quasi_broken_compression() + b.quasi_broken_tension() + b.removed() > 0) {
      d_yield = b.displacement_m();
      break;
    }
  }
  double f_max_elastic = 0.0;
  int elastic_points = 0;
  for (const v1::CurvePoint& p : result->curve()) {
    if (p.displacement_m() > d_yield) break;
    f_max_elastic = std::max(f_max_elastic, p.piston_force_n());
    ++elastic_points;
  }
  physics_testing::ReportValue("displacement at first quasi-broken bond [m]", d_yield);
  physics_testing::ReportValue("force at first quasi-broken bond [N]", f_max_elastic);
  EXPECT_GE(elastic_points, 5) << "the first yield came too early to see the elastic rise";
  double running_max = 0.0, largest_drop = 0.0;
  for (int k = 0; k < elastic_points; ++k) {
    const double f = result->curve(k).piston_force_n();
    EXPECT_GE(f, running_max - 0.02 * f_max_elastic) << "d = " << result->curve(k).displacement_m();
    running_max = std::max(running_max, f);
    largest_drop = std::max(largest_drop, running_max - f);
  }
  physics_testing::ReportValue("largest pre-yield force drop / pre-yield peak",
                               f_max_elastic > 0.0 ? largest_drop / f_max_elastic : 0.0);
  EXPECT_GT(f_max_elastic, 0.0);

  // 4. Bonds yielded: quasi-broken bonds at the end; the states always add up to the total.
  ASSERT_GT(result->bond_stats_size(), 2);
  const v1::BondStatsSample& end_stats = result->bond_stats(result->bond_stats_size() - 1);
  physics_testing::ReportValue("quasi-broken (compression) bonds at stop",
                               end_stats.quasi_broken_compression());
  physics_testing::ReportMeasure("final piston force [N]", last.piston_force_n(), kStopForce);
  physics_testing::ReportValue("final displacement [m]", last.displacement_m());
  EXPECT_GT(end_stats.quasi_broken_compression(), 0u);
  for (const v1::BondStatsSample& b : result->bond_stats()) {
    EXPECT_EQ(b.intact() + b.quasi_broken_compression() + b.quasi_broken_tension() + b.removed(),
              static_cast<std::uint32_t>(prepared->bonds_size()));
    // The histogram counts every bond that is not removed, once.
    std::uint64_t in_bins = 0;
    for (std::uint32_t c : b.stress_histogram()) in_bins += c;
    EXPECT_EQ(in_bins, b.intact() + b.quasi_broken_compression() + b.quasi_broken_tension());
  }
  EXPECT_EQ(result->histogram_edges_pa_size(), end_stats.stress_histogram_size() + 1);

  // 5. Quasi-static force balance: over the last 20 % of the curve, the mean bottom-plate force
  //    equals the mean piston force (the bead's inertia, M a, is negligible, see the header).
  //    Tolerance 5 % for the dynamics of yielding bonds (local, fast releases of load).
  const int from = result->curve_size() * 4 / 5;
  double piston = 0.0, bottom = 0.0;
  for (int k = from; k < result->curve_size(); ++k) {
    piston += result->curve(k).piston_force_n();
    bottom += result->curve(k).bottom_force_n();
  }
  physics_testing::ReportMeasure("mean bottom force / mean piston force, last 20 %",
                                 bottom / piston, 1.0);
  EXPECT_NEAR(bottom, piston, 0.05 * piston);
}

// Compaction protocol against Hertz: one sphere (r = 1 mm, E = 100 MPa, ν = 0.3, no bonds,
// no gravity) squeezed between the bottom plate and the piston (both steel, created by the
// scenario), piston at 1 mm/s from 1 µm above. Quasi-statically the sphere sits midway, each
// contact carries the same overlap δ = d/2 (d = piston travel since first contact) and the
// same force (Johnson, Contact Mechanics §4.2):
//   F(d) = (4/3) E* √r (d/2)^(3/2) + 2√(5/6) |α| √(k_n m) (v_p/2),  k_n = 2 E* √(r d/2),
// the second term being the Tsuji damping at the overlap rate v_p/2 (0.07 % of F here).
// Inertia: the sphere's contact oscillation (period ~0.1 ms) is excited by v_p/2 = 0.5 mm/s
// and damped by C_r = 0.3 within a few periods; its force amplitude ~ m (v_p/2) ω ≈ 1e-4 N
// is < 0.1 % of F beyond d = 5 µm. Tolerance 0.5 % of F.
TEST(CompactionTest, SingleSphereBetweenPlatesFollowsHertz) {
  const double r = 1e-3, e = 1e8, nu = 0.3, rho = 1000.0, v_p = 1e-3, cr = 0.3;
  v1::SimulationSpec spec;
  v1::Scene* scene = spec.mutable_scene();
  physics_testing::AddMaterial(scene, "soft", e, nu, rho);
  physics_testing::AddMaterial(scene, "steel", 210e9, 0.3, 7800.0);
  physics_testing::SetContactLaw(scene->mutable_particle_contact(), cr, 0.3, 0.0);
  physics_testing::SetContactLaw(scene->mutable_wall_contact(), cr, 0.3, 0.0);
  physics_testing::AddParticle(scene, {0, 0, 0}, {}, {}, r, 0);
  v1::Scenario* sc = spec.mutable_scenario();
  sc->set_name("hertz-sphere");
  sc->set_time_step_s(1e-6);  // Rayleigh time 17 µs; contact period ~0.1 ms
  sc->mutable_compaction()->set_piston_velocity_m_s(v_p);
  sc->mutable_compaction()->set_piston_material(1);
  sc->mutable_compaction()->set_initial_gap_m(1e-6);
  sc->mutable_compaction()->set_sample_displacement_m(1e-7);
  sc->mutable_stop()->set_max_displacement_m(20e-6);
  auto result = RunSimulation(spec, physics_testing::OnTestBackend());
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->facts().stop_reason(), v1::STOP_REASON_DISPLACEMENT);
  // First contact when the piston has closed the 1 µm gap: t = gap / v_p = 1 ms, to one step.
  EXPECT_NEAR(result->facts().first_contact_time_s(), 1e-6 / v_p, 1.5e-6);
  ASSERT_GT(result->curve_size(), 150);

  const double e_eff = physics_testing::EffectiveModulus(e, nu, 210e9, 0.3);
  const double m = physics_testing::SphereMass(r, rho);
  const double alpha = std::log(cr) / std::sqrt(kPi * kPi + std::log(cr) * std::log(cr));
  auto hertz = [&](double d) {
    const double delta = 0.5 * d;
    const double k_n = 2.0 * e_eff * std::sqrt(r * delta);
    return 4.0 / 3.0 * e_eff * std::sqrt(r) * std::pow(delta, 1.5) +
           1.8257418583505538 * std::abs(alpha) * std::sqrt(k_n * m) * 0.5 * v_p;
  };
  for (double target : {5e-6, 10e-6, 15e-6, 20e-6}) {
    // The curve point nearest to the target displacement (points every 0.1 µm).
    const v1::CurvePoint* best = nullptr;
    for (const v1::CurvePoint& p : result->curve()) {
      if (best == nullptr ||
          std::abs(p.displacement_m() - target) < std::abs(best->displacement_m() - target)) {
        best = &p;
      }
    }
    ASSERT_NE(best, nullptr);
    ASSERT_NEAR(best->displacement_m(), target, 1e-7);
    const double expected = hertz(best->displacement_m());
    physics_testing::ReportMeasure("Hertz plates: piston force at d = " + std::to_string(target),
                                   best->piston_force_n(), expected);
    EXPECT_NEAR(best->piston_force_n(), expected, 0.005 * expected) << "d = " << target;
    EXPECT_NEAR(best->bottom_force_n(), expected, 0.005 * expected) << "d = " << target;
  }
}

}  // namespace
}  // namespace bpmcal
