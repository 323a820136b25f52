// RunSimulation: dynamic-run outputs, compaction protocol and stop rules, divergence, and
// thread-count independence, each against a value derived by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "solver/scenario/run.h"
#include "tests/scenario/scenario_testing.h"

namespace bpmcal {
namespace {

using scenario_testing::AddParticle;
using scenario_testing::BaseScene;
using scenario_testing::SetVec;

TEST(DynamicRun, FreeFallFollowsTheSymplecticEulerRecurrence) {
  // No contacts, gravity g = −9.81 z. The scheme v_{n+1} = v_n + g Δt, x_{n+1} = x_n + v_{n+1} Δt
  // gives v_n = n g Δt and z_n = z_0 + g Δt² n(n+1)/2 exactly (up to rounding, 1e-12 relative);
  // v_n is the integrator's half-step velocity v(t − Δt/2), and the state written is the one
  // synchronised with z_n: v_n + g Δt/2 = (n + 1/2) g Δt.
  // Output at t = 0.5 Δt·(2k+1)... here: t = 99.5 Δt -> recorded at the first step with
  // t >= 99.5 Δt, i.e. n = 100.
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  AddParticle(spec.mutable_scene(), 0, 0, 0, 1e-3);
  SetVec(spec.mutable_scene()->mutable_gravity_m_s2(), 0, 0, -9.81);
  const double dt = 1e-6;
  spec.mutable_scenario()->set_time_step_s(dt);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(200 * dt);
  spec.mutable_scenario()->mutable_dynamic()->add_output_times_s(0.0);
  spec.mutable_scenario()->mutable_dynamic()->add_output_times_s(99.5 * dt);
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_EQ(r->states_size(), 2);
  EXPECT_EQ(r->states(0).time_s(), 0.0);
  const v1::StateSample& s = r->states(1);
  EXPECT_NEAR(s.time_s(), 100 * dt, 1e-18);
  const double vz = 100.5 * -9.81 * dt, z = -9.81 * dt * dt * 100 * 101 / 2;
  EXPECT_NEAR(s.particles(0).velocity_m_s().z(), vz, 1e-12 * std::fabs(vz));
  EXPECT_NEAR(s.particles(0).position_m().z(), z, 1e-12 * std::fabs(z));
  EXPECT_EQ(r->facts().stop_reason(), v1::STOP_REASON_TIME);
  EXPECT_EQ(r->facts().steps(), 200u);
  EXPECT_EQ(r->facts().backend(), "cpu");
}

// A single sphere (r 1 mm, E 10 MPa, ν 0.25) between the created plates; piston at v_p.
v1::SimulationSpec SphereCompaction(double v_p, double gap) {
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  AddParticle(spec.mutable_scene(), 0, 0, 0, 1e-3);
  v1::Scenario* sc = spec.mutable_scenario();
  sc->set_time_step_s(2e-7);
  sc->mutable_compaction()->set_piston_velocity_m_s(v_p);
  sc->mutable_compaction()->set_initial_gap_m(gap);
  sc->mutable_compaction()->set_piston_material(1);
  return spec;
}

TEST(Compaction, FirstContactAndHertzForceOfTwoContactsInSeries) {
  // The piston starts 10 µm above the sphere's top and moves at 0.05 m/s: first contact at
  // t_c = gap / v_p = 2e-4 s (within 2 Δt). Quasi-static (the loading time ~1e-3 s is ≫ the
  // contact period ~1e-5 s), so both plates carry the same force with equal overlaps δ/2 (same
  // wall material) and each contact closes at v_p/2:
  //   F = (4/3) E* sqrt(r) (δ/2)^1.5 + 2 sqrt(5/6) |α| sqrt(k_n m) v_p/2,  k_n = 2 E* sqrt(r δ/2)
  // with E* = 1/((1−ν²)/E + (1−ν_s²)/E_s) = 1.06666e7 Pa, α(C_r = 0.5) = −0.215454. At the
  // displacement stop δ = 40 µm: Hertz part 0.040225 N, damping part 2.7 % of it.
  // Tolerance 0.5 % (residual oscillation of the sphere between the plates).
  v1::SimulationSpec spec = SphereCompaction(0.05, 1e-5);
  spec.mutable_scenario()->mutable_stop()->set_max_displacement_m(4e-5);
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->facts().stop_reason(), v1::STOP_REASON_DISPLACEMENT);
  EXPECT_NEAR(r->facts().first_contact_time_s(), 2e-4, 2 * 2e-7);
  const v1::CurvePoint& last = r->curve(r->curve_size() - 1);
  EXPECT_GE(last.displacement_m(), 4e-5);
  EXPECT_LT(last.displacement_m(), 4e-5 + 0.05 * 2e-7 * 1.01);  // at most one step past
  const double e_star = 1.0 / ((1 - 0.0625) / 1e7 + (1 - 0.09) / 2.1e11);
  const double f_hertz = (4.0 / 3.0) * e_star * std::sqrt(1e-3) * std::pow(2e-5, 1.5);
  EXPECT_NEAR(f_hertz, 0.040225, 0.000001);
  const double m = 1000.0 * 4.0 / 3.0 * M_PI * 1e-9;
  const double k_n = 2.0 * e_star * std::sqrt(1e-3 * 2e-5);
  const double f = f_hertz + 2.0 * std::sqrt(5.0 / 6.0) * 0.215454 * std::sqrt(k_n * m) * 0.025;
  EXPECT_NEAR(last.piston_force_n(), f, 0.005 * f);
  EXPECT_NEAR(last.bottom_force_n(), f, 0.005 * f);
  // The curve starts at first contact with displacement 0 and its force rises.
  EXPECT_EQ(r->curve(0).displacement_m(), 0.0);
  for (int k = 1; k < r->curve_size(); ++k) {
    EXPECT_GT(r->curve(k).displacement_m(), r->curve(k - 1).displacement_m());
  }
  // Default sampling: max_displacement / 2000 = 20 nm -> ~2000 points (+ first and last).
  EXPECT_NEAR(r->curve_size(), 2001, 3);
}

TEST(Compaction, StopsAtTheForceAndCapsCurvePoints) {
  // Stop force 0.01 N: the last point is the first sample with F >= 0.01 N; the step before
  // was below (the force grows by ~F' v Δt per step, ≪ 0.01 N). max_curve_points 50 thins the
  // curve to at most 50 points.
  v1::SimulationSpec spec = SphereCompaction(0.05, 1e-6);
  spec.mutable_scenario()->mutable_stop()->set_max_force_n(0.01);
  spec.mutable_scenario()->mutable_compaction()->set_sample_displacement_m(1e-8);
  spec.mutable_scenario()->mutable_outputs()->set_max_curve_points(50);
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->facts().stop_reason(), v1::STOP_REASON_FORCE);
  EXPECT_LE(r->curve_size(), 50);
  EXPECT_GE(r->curve_size(), 25);
  const v1::CurvePoint& last = r->curve(r->curve_size() - 1);
  EXPECT_GE(last.piston_force_n(), 0.01);
  EXPECT_LT(last.piston_force_n(), 0.0102);
}

TEST(Compaction, StopsAtTheModelTime) {
  // max_time_s = 1e-4 s with Δt = 2e-7 s: exactly 500 steps (t = n Δt is computed, not summed).
  v1::SimulationSpec spec = SphereCompaction(0.05, 1e-5);
  spec.mutable_scenario()->mutable_stop()->set_max_time_s(1e-4);
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->facts().stop_reason(), v1::STOP_REASON_TIME);
  EXPECT_EQ(r->facts().steps(), 500u);
  EXPECT_EQ(r->curve_size(), 0);  // the piston never touched: 1e-4 s × 0.05 m/s = 5 µm < gap
}

TEST(Compaction, StrainStopAndBedStress) {
  // H0 = particle top − bottom plate = 2 mm; stop at strain 0.02 -> displacement 40 µm.
  // With die_diameter 10 mm, stress = F / (π (0.01)²/4) = F / 7.85398e-5 m² (1e-12 relative).
  v1::SimulationSpec spec = SphereCompaction(0.05, 1e-5);
  spec.mutable_scenario()->mutable_stop()->set_max_strain(0.02);
  spec.mutable_scenario()->mutable_compaction()->set_die_diameter_m(0.01);
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->facts().stop_reason(), v1::STOP_REASON_STRAIN);
  const v1::CurvePoint& last = r->curve(r->curve_size() - 1);
  EXPECT_GE(last.strain(), 0.02);
  EXPECT_NEAR(last.strain(), last.displacement_m() / 2e-3, 1e-15);
  EXPECT_LT(last.displacement_m(), 4e-5 + 0.05 * 2e-7 * 1.01);
  EXPECT_NEAR(last.stress_pa(), last.piston_force_n() / (M_PI * 1e-4 / 4),
              1e-12 * last.stress_pa());
}

TEST(Snapshots, EveryVtkIntervalWithParticlesAndBonds) {
  // vtk_interval 10 Δt over 100 steps: snapshots at steps 0, 10, ..., 100 (11), each with the
  // 2 particles and the 1 bond of the scene and positions matching the particle layout.
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  AddParticle(spec.mutable_scene(), 0, 0, 0, 1e-3);
  AddParticle(spec.mutable_scene(), 2e-3, 0, 0, 1e-3);
  v1::Bond* b = spec.mutable_scene()->add_bonds();
  b->set_i(0);
  b->set_j(1);
  b->set_radius_m(5e-4);
  spec.mutable_scenario()->set_time_step_s(1e-7);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(100 * 1e-7);
  spec.mutable_scenario()->mutable_outputs()->set_vtk_interval_s(10 * 1e-7);
  std::vector<std::uint64_t> steps;
  RunOptions opt;
  opt.on_snapshot = [&](const Snapshot& s) {
    steps.push_back(s.step);
    EXPECT_EQ(s.particle_count, 2u);
    EXPECT_EQ(s.bond_count, 1u);
    EXPECT_EQ(s.bond_ij[0], 0u);
    EXPECT_EQ(s.bond_ij[1], 1u);
    EXPECT_EQ(s.position_xyz[3], 2e-3);  // particle 1, x (bond at rest: nothing moves)
    EXPECT_EQ(s.radius[1], 1e-3);
  };
  ASSERT_TRUE(RunSimulation(spec, opt).ok());
  ASSERT_EQ(steps.size(), 11u);
  for (std::size_t k = 0; k < steps.size(); ++k) EXPECT_EQ(steps[k], 10 * k);
}

TEST(Snapshots, TheStateAtTheStopIsTheLastSnapshot) {
  // vtk_interval 30 Δt over 100 steps: interval snapshots at steps 0, 30, 60, 90, then the
  // final one at the stop, step 100; each lists the scene's wall at its place.
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  AddParticle(spec.mutable_scene(), 0, 0, 0, 1e-3);
  v1::Wall* floor = spec.mutable_scene()->add_walls();
  floor->mutable_plane()->mutable_point_m()->set_z(-2e-3);
  floor->mutable_plane()->mutable_normal()->set_z(2.0);  // normalised by the solver
  spec.mutable_scenario()->set_time_step_s(1e-7);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(100 * 1e-7);
  spec.mutable_scenario()->mutable_outputs()->set_vtk_interval_s(30 * 1e-7);
  std::vector<std::uint64_t> steps;
  std::vector<bool> finals;
  RunOptions opt;
  opt.on_snapshot = [&](const Snapshot& s) {
    steps.push_back(s.step);
    finals.push_back(s.final);
    ASSERT_EQ(s.walls.size(), 1u);
    EXPECT_FALSE(s.walls[0].cylinder);
    EXPECT_EQ(s.walls[0].point_m[2], -2e-3);
    EXPECT_EQ(s.walls[0].normal[2], 1.0);
  };
  ASSERT_TRUE(RunSimulation(spec, opt).ok());
  EXPECT_EQ(steps, (std::vector<std::uint64_t>{0, 30, 60, 90, 100}));
  EXPECT_EQ(finals, (std::vector<bool>{false, false, false, false, true}));
}

TEST(Divergence, ParticleLeavingTheDomainAbortsNamingStepAndCause) {
  // A particle at x = 0 moving at 1 m/s in a domain reaching x = 1.0005e-3 m: after n steps
  // x = n × 1e-6 m, so the centre is first outside at step 1001 (x = 1.001e-3 m).
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  v1::Particle* p = AddParticle(spec.mutable_scene(), 0, 0, 0, 1e-4);
  SetVec(p->mutable_velocity_m_s(), 1.0, 0, 0);
  SetVec(spec.mutable_scene()->mutable_domain()->mutable_min_m(), -1e-3, -1e-3, -1e-3);
  SetVec(spec.mutable_scene()->mutable_domain()->mutable_max_m(), 1.0005e-3, 1e-3, 1e-3);
  spec.mutable_scenario()->set_time_step_s(1e-6);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(1e-2);
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec);
  ASSERT_EQ(r.status().code(), absl::StatusCode::kAborted) << r.status();
  const std::string msg(r.status().message());
  EXPECT_NE(msg.find("diverged at step 1001,"), std::string::npos) << msg;
  EXPECT_NE(msg.find("particle 0 left the domain"), std::string::npos) << msg;
}

TEST(Divergence, UnstableForcedTimeStepEndsWithAbort) {
  // A stretched elastic bond integrated at 5 × its stability limit (forced): the explicit
  // scheme amplifies the oscillation by |λ| > 1 every step, so the state blows up and the run
  // ends with ABORTED (non-finite state or leaving the derived domain), naming the step.
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  AddParticle(spec.mutable_scene(), 0, 0, 0, 1e-3);
  AddParticle(spec.mutable_scene(), 2.1e-3, 0, 0, 1e-3);
  spec.mutable_scene()->mutable_bond_law()->set_elastic_only(true);
  v1::Bond* b = spec.mutable_scene()->add_bonds();
  b->set_i(0);
  b->set_j(1);
  b->set_radius_m(5e-4);
  b->set_initial_length_m(2e-3);
  const double limit = RecommendedTimeStep(spec.scene()) / 0.1;
  spec.mutable_scenario()->set_time_step_s(5 * limit);
  spec.mutable_scenario()->set_force_time_step(true);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(1e5 * limit);
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec);
  ASSERT_EQ(r.status().code(), absl::StatusCode::kAborted) << r.status();
  EXPECT_NE(std::string(r.status().message()).find("diverged at step "), std::string::npos);
}

// Forces at t = 0 of a scene (a dynamic run recording only time 0).
v1::StateSample ForcesAtStart(const v1::Scene& scene) {
  v1::SimulationSpec spec;
  *spec.mutable_scene() = scene;
  spec.mutable_scenario()->set_time_step_s(1e-8);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(1e-8);
  spec.mutable_scenario()->mutable_dynamic()->add_output_times_s(0.0);
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec);
  EXPECT_TRUE(r.ok()) << r.status();
  return r.ok() && r->states_size() > 0 ? r->states(0) : v1::StateSample();
}

TEST(BondedContact, ModesDecideWhetherABondedOverlappingPairTouches) {
  // Two spheres r = 1 mm overlapping by ξ = 2 µm, joined by a bond whose L0 is the current
  // distance (zero bond force). Contact force = Hertz (4/3) E* sqrt(r*) ξ^1.5 with
  // E* = E/(2(1−ν²)) = 5.3333e6 Pa, r* = 0.5 mm (hand:
  // 1.3333 × 5.3333e6 × 0.022361 × 2.8284e-9 = 4.4975e-4 N). always: that force; after_yield
  // (intact bond) and never: no contact, zero force. 1e-9 relative.
  v1::Scene s = BaseScene();
  AddParticle(&s, 0, 0, 0, 1e-3);
  AddParticle(&s, 2e-3 - 2e-6, 0, 0, 1e-3);
  v1::Bond* b = s.add_bonds();
  b->set_i(0);
  b->set_j(1);
  b->set_radius_m(5e-4);
  const double f = (4.0 / 3.0) * (1e7 / (2 * (1 - 0.0625))) * std::sqrt(5e-4) * std::pow(2e-6, 1.5);
  EXPECT_NEAR(f, 4.4975e-4, 0.0001e-4);
  s.set_bonded_contact(v1::BONDED_CONTACT_ALWAYS);
  v1::StateSample st = ForcesAtStart(s);
  ASSERT_EQ(st.particles_size(), 2);
  EXPECT_NEAR(st.particles(1).force_n().x(), f, 1e-9 * f);  // pushes j (at +x) further +x
  EXPECT_NEAR(st.particles(0).force_n().x(), -f, 1e-9 * f);
  for (auto mode :
       {v1::BONDED_CONTACT_AFTER_YIELD, v1::BONDED_CONTACT_NEVER, v1::BONDED_CONTACT_UNSPECIFIED}) {
    s.set_bonded_contact(mode);
    st = ForcesAtStart(s);
    ASSERT_EQ(st.particles_size(), 2);
    EXPECT_EQ(st.particles(1).force_n().x(), 0.0) << "mode " << mode;
  }
}

TEST(Walls, CylinderInsidePushesTheParticleTowardTheAxis) {
  // Sphere r = 1 mm at x = 4.003 mm inside a cylinder of radius 5 mm (axis z through the
  // origin): overlap ξ = r + ρ − R = 3 µm. Wall contact: r* = r, E* = 1/((1−ν²)/E +
  // (1−ν_s²)/E_s) = 1.06666e7 Pa; F = (4/3) E* sqrt(r) ξ^1.5 = 0.0024 N toward the axis (−x).
  // The wall's recorded force is the opposite (+x). 1e-9 relative.
  v1::Scene s = BaseScene();
  AddParticle(&s, 4.003e-3, 0, 0, 1e-3);
  v1::Wall* w = s.add_walls();
  w->set_name("die");
  w->set_material(1);
  w->mutable_cylinder()->set_radius_m(5e-3);
  const double e_star = 1.0 / ((1 - 0.0625) / 1e7 + (1 - 0.09) / 2.1e11);
  const double f = (4.0 / 3.0) * e_star * std::sqrt(1e-3) * std::pow(3e-6, 1.5);
  const v1::StateSample st = ForcesAtStart(s);
  ASSERT_EQ(st.particles_size(), 1);
  EXPECT_NEAR(st.particles(0).force_n().x(), -f, 1e-9 * f);
  EXPECT_NEAR(st.particles(0).force_n().y(), 0.0, 1e-15);
  ASSERT_EQ(st.walls_size(), 1);
  EXPECT_EQ(st.walls(0).name(), "die");
  EXPECT_NEAR(st.walls(0).force_n().x(), f, 1e-9 * f);
}

TEST(Callbacks, ProgressIsReportedAndCancelStopsTheRun) {
  // progress every 100 steps; cancelled() answers true from the third poll on: the run ends
  // with CANCELLED at step 300 (the third poll), after exactly three progress reports.
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  AddParticle(spec.mutable_scene(), 0, 0, 0, 1e-3);
  spec.mutable_scenario()->set_time_step_s(1e-6);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(1.0);
  spec.mutable_scenario()->mutable_outputs()->set_progress_interval_steps(100);
  int reports = 0, polls = 0;
  RunOptions opt;
  opt.on_progress = [&](const RunProgress& p) {
    ++reports;
    EXPECT_EQ(p.steps, 100u * reports);
    EXPECT_NEAR(p.fraction, p.model_time_s / 1.0, 1e-12);
  };
  opt.cancelled = [&] { return ++polls >= 3; };
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec, opt);
  ASSERT_EQ(r.status().code(), absl::StatusCode::kCancelled) << r.status();
  EXPECT_NE(std::string(r.status().message()).find("step 300"), std::string::npos);
  EXPECT_EQ(reports, 3);
}

v1::SimulationSpec ClusterCompaction() {
  // A 3×3×2 block of bonded spheres (r 0.5 mm, touching), compressed until bonds yield.
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  v1::Scene* s = spec.mutable_scene();
  const double r = 5e-4;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) AddParticle(s, 2 * r * x, 2 * r * y, 2 * r * z + r, r);
  for (int i = 0; i < s->particles_size(); ++i)
    for (int j = i + 1; j < s->particles_size(); ++j) {
      const auto& a = s->particles(i).position_m();
      const auto& c = s->particles(j).position_m();
      const double d = std::hypot(a.x() - c.x(), a.y() - c.y(), a.z() - c.z());
      if (d < 2 * r * 1.01) {
        v1::Bond* b = s->add_bonds();
        b->set_i(i);
        b->set_j(j);
        b->set_radius_m(0.8 * r);
      }
    }
  v1::Scenario* sc = spec.mutable_scenario();
  sc->set_time_step_s(1e-7);
  sc->mutable_compaction()->set_piston_velocity_m_s(0.5);
  sc->mutable_compaction()->set_piston_material(1);
  sc->mutable_stop()->set_max_displacement_m(2e-4);
  return spec;
}

TEST(Threads, OneAndTwoThreadsGiveIdenticalBits) {
  // Determinism contract of run.h: the result does not depend on the thread count. Compared
  // bit for bit (curve, bond statistics).
  const v1::SimulationSpec spec = ClusterCompaction();
  RunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  two.exact_threads = true;  // this small block would get one thread from the size rule
  absl::StatusOr<v1::SimulationResult> a = RunSimulation(spec, one);
  absl::StatusOr<v1::SimulationResult> b = RunSimulation(spec, two);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(a->curve_size(), b->curve_size());
  ASSERT_GT(a->curve_size(), 100);
  for (int k = 0; k < a->curve_size(); ++k) {
    ASSERT_EQ(a->curve(k).piston_force_n(), b->curve(k).piston_force_n()) << k;
    ASSERT_EQ(a->curve(k).bottom_force_n(), b->curve(k).bottom_force_n()) << k;
  }
  ASSERT_EQ(a->bond_stats_size(), b->bond_stats_size());
  const v1::BondStatsSample& last = a->bond_stats(a->bond_stats_size() - 1);
  EXPECT_EQ(last.quasi_broken_compression(),
            b->bond_stats(b->bond_stats_size() - 1).quasi_broken_compression());
  // 20 % strain of a 2-layer block: the vertical bonds are compressed well past ε_y = 3.5 %.
  EXPECT_GT(last.quasi_broken_compression() + 0u, 0u);
  EXPECT_EQ(a->facts().threads(), 1u);
  EXPECT_EQ(b->facts().threads(), 2u);
}

TEST(Threads, ABoundAboveTheSizeRuleIsNotAnOrder) {
  // RunOptions::threads is an upper bound: this block (a few dozen particles and bonds, far
  // below 2000 interactions) runs on 1 thread even when 4 are allowed (threads.h).
  RunOptions four;
  four.threads = 4;
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(ClusterCompaction(), four);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_LT(r->structure().particles() + r->structure().bonds(), 2000u);
  EXPECT_EQ(r->facts().threads(), 1u);
}

TEST(NeighborList, RebuildFrequencyDoesNotChangeTheBits) {
  // The Verlet list only selects candidates; contact history (tangential springs) is carried
  // across rebuilds by pair. So a 2 % skin (many rebuilds) and a 50 % skin (few) must give the
  // same curve bit for bit: non-touching candidates add exact zeros, touching pairs are summed
  // in the same ascending order. A lost spring at a rebuild would change the force.
  v1::SimulationSpec thin = ClusterCompaction();
  v1::SimulationSpec thick = ClusterCompaction();
  thin.mutable_scenario()->set_verlet_skin_ratio(0.02);
  thick.mutable_scenario()->set_verlet_skin_ratio(0.5);
  RunOptions one;
  one.threads = 1;
  absl::StatusOr<v1::SimulationResult> a = RunSimulation(thin, one);
  absl::StatusOr<v1::SimulationResult> b = RunSimulation(thick, one);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_GT(a->facts().neighbor_rebuilds(), b->facts().neighbor_rebuilds() + 10);
  ASSERT_EQ(a->curve_size(), b->curve_size());
  for (int k = 0; k < a->curve_size(); ++k) {
    ASSERT_EQ(a->curve(k).piston_force_n(), b->curve(k).piston_force_n()) << k;
  }
}

}  // namespace
}  // namespace bpmcal
