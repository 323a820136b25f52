// ValidateSpec and the stability check: bad input is rejected with the field path named.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "common/formats/validate.h"
#include "google/protobuf/util/json_util.h"
#include "solver/scenario/run.h"
#include "tests/scenario/scenario_testing.h"

namespace bpmcal {
namespace {

using scenario_testing::AddParticle;
using scenario_testing::BaseScene;

v1::SimulationSpec DynamicSpec() {
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  AddParticle(spec.mutable_scene(), 0, 0, 0, 1e-3);
  AddParticle(spec.mutable_scene(), 3e-3, 0, 0, 1e-3);
  spec.mutable_scenario()->set_time_step_s(1e-7);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(1e-5);
  return spec;
}

void ExpectInvalid(const v1::SimulationSpec& spec, const std::string& message) {
  const absl::Status st = ValidateSpec(spec);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << st;
  EXPECT_EQ(st.message(), message);
  // RunSimulation validates first and returns the same error.
  EXPECT_EQ(RunSimulation(spec).status().message(), message);
}

TEST(ValidateSpec, AcceptsAGoodSpec) { EXPECT_TRUE(ValidateSpec(DynamicSpec()).ok()); }

TEST(ValidateSpec, NamesTheFieldOfABadParticle) {
  v1::SimulationSpec spec = DynamicSpec();
  spec.mutable_scene()->mutable_particles(1)->set_radius_m(-1.0);
  ExpectInvalid(spec, "scene.particles[1].radius_m: must be > 0");
  spec = DynamicSpec();
  spec.mutable_scene()->mutable_particles(0)->set_material(7);
  ExpectInvalid(spec, "scene.particles[0].material: no such material (2 defined)");
  spec = DynamicSpec();
  spec.mutable_scene()->mutable_particles(1)->mutable_velocity_m_s()->set_y(NAN);
  ExpectInvalid(spec, "scene.particles[1].velocity_m_s: must be finite");
}

TEST(ValidateSpec, RefusesContradictoryBuildingBlocks) {
  // physics.md §2.6: one rule per motion; finite loads.
  v1::SimulationSpec spec = DynamicSpec();
  v1::Particle* p = spec.mutable_scene()->mutable_particles(0);
  p->set_fixed(true);
  p->mutable_prescribed_velocity_m_s()->set_x(1.0);
  ExpectInvalid(spec,
                "scene.particles[0].fixed: a fixed particle cannot have a prescribed velocity or "
                "spin");
  spec = DynamicSpec();
  p = spec.mutable_scene()->mutable_particles(0);
  p->set_fixed(true);
  p->mutable_angular_velocity_rad_s()->set_z(3.0);
  ExpectInvalid(spec, "scene.particles[0].angular_velocity_rad_s: must be 0 when fixed");
  spec = DynamicSpec();
  p = spec.mutable_scene()->mutable_particles(1);
  p->mutable_prescribed_velocity_m_s()->set_x(1.0);
  p->mutable_velocity_m_s()->set_x(2.0);
  ExpectInvalid(spec,
                "scene.particles[1].velocity_m_s: must be unset or equal to "
                "prescribed_velocity_m_s");
  spec = DynamicSpec();
  spec.mutable_scene()->mutable_particles(1)->mutable_external_force_n()->set_z(INFINITY);
  ExpectInvalid(spec, "scene.particles[1].external_force_n: must be finite");
  // Consistent settings pass: a fixed particle and a driven one with a constant load.
  spec = DynamicSpec();
  spec.mutable_scene()->mutable_particles(0)->set_fixed(true);
  p = spec.mutable_scene()->mutable_particles(1);
  p->mutable_prescribed_velocity_m_s()->set_x(1.0);
  p->mutable_velocity_m_s()->set_x(1.0);
  p->mutable_external_moment_n_m()->set_z(1e-9);
  EXPECT_TRUE(ValidateSpec(spec).ok()) << ValidateSpec(spec);
}

TEST(ValidateSpec, NamesTheFieldOfBadLawsAndBonds) {
  v1::SimulationSpec spec = DynamicSpec();
  spec.mutable_scene()->mutable_particle_contact()->set_restitution(0.0);
  ExpectInvalid(spec, "scene.particle_contact.restitution: must be in (0, 1]");
  spec = DynamicSpec();
  spec.mutable_scene()->mutable_materials(0)->set_poisson_ratio(0.5);
  ExpectInvalid(spec, "scene.materials[0].poisson_ratio: must be in [0, 0.5)");
  spec = DynamicSpec();
  v1::Bond* b = spec.mutable_scene()->add_bonds();
  b->set_i(0);
  b->set_j(5);
  b->set_radius_m(5e-4);
  ExpectInvalid(spec, "scene.bonds[0].j: no such particle (2 defined)");
  b->set_j(1);
  b->set_radius_m(0.0);
  ExpectInvalid(spec, "scene.bonds[0].radius_m: must be > 0 (or set scene.default_bond_radius_m)");
  b->set_radius_m(2e-3);
  ExpectInvalid(spec, "scene.bonds[0].radius_m: must be <= the smaller particle radius");
  b->set_radius_m(5e-4);
  spec.mutable_scene()->mutable_bond_law()->set_softening_ratio(0.5);
  ExpectInvalid(spec, "scene.bond_law.softening_ratio: must be <= 0");
}

TEST(ValidateSpec, NamesTheFieldOfABadScenario) {
  v1::SimulationSpec spec = DynamicSpec();
  spec.mutable_scenario()->set_time_step_s(0.0);
  ExpectInvalid(spec, "scenario.time_step_s: must be > 0");
  spec = DynamicSpec();
  spec.mutable_scenario()->clear_dynamic();
  ExpectInvalid(spec, "scenario: set compaction or dynamic");
  spec = DynamicSpec();
  spec.mutable_scenario()->mutable_dynamic()->add_output_times_s(2e-6);
  spec.mutable_scenario()->mutable_dynamic()->add_output_times_s(1e-6);
  ExpectInvalid(spec, "scenario.dynamic.output_times_s[1]: must be ascending");
  spec = DynamicSpec();
  spec.mutable_scenario()->mutable_dynamic()->add_particles(2);
  ExpectInvalid(spec, "scenario.dynamic.particles[0]: no such particle (the scene has 2)");
  spec = DynamicSpec();
  spec.mutable_scenario()->mutable_compaction()->set_piston_velocity_m_s(1e-3);
  ExpectInvalid(spec, "scenario.stop: a compaction needs at least one stop rule");
  spec.mutable_scenario()->mutable_stop()->set_max_force_n(1.0);
  spec.mutable_scenario()->mutable_compaction()->set_piston_velocity_m_s(-1.0);
  ExpectInvalid(spec, "scenario.compaction.piston_velocity_m_s: must be > 0");
}

TEST(RecommendedTimeStep, SingleParticleIsRayleighOrHertzByHand) {
  // One sphere, no bonds or walls: Δt_limit = min(T_R, 2 sqrt(m*/k)) with
  //   T_R = π r sqrt(ρ/G)/(0.1631 ν + 0.8766), G = E/(2(1+ν))
  //   k_n = 2 E* sqrt(ξ r*), ξ = 0.05 r*, r* = r/2, E* = E/(2(1−ν²)), m* = m/2
  //   k_t = 8 G* sqrt(ξ r*), G* = G/(2(2−ν))
  // and RecommendedTimeStep = 0.1 Δt_limit. For E 10 MPa, ν 0.25, ρ 1000, r 1 mm:
  // T_R = π 1e-3 sqrt(1000/4e6)/0.91738 = 5.415e-5 s; k_n = 2 × 5.333e6 × 0.2236 × 5e-4 = 1192.6
  // N/m, m* = 2.094e-6 kg
  // -> 2 sqrt(m*/k_n) = 8.38e-5 s; k_t = k_n × 4G*/E* = 1192.6 × 0.857 = 1022 N/m -> 9.05e-5 s.
  // So T_R wins: recommended = 5.415e-6 s. Tolerance 1e-12 relative (same formula).
  v1::Scene s = BaseScene();
  AddParticle(&s, 0, 0, 0, 1e-3);
  const double e = 1e7, nu = 0.25, rho = 1000.0, r = 1e-3;
  const double g = e / (2.0 * (1.0 + nu));
  const double t_r = M_PI * r * std::sqrt(rho / g) / (0.1631 * nu + 0.8766);
  EXPECT_NEAR(t_r, 5.415e-5, 0.001e-5);
  EXPECT_NEAR(RecommendedTimeStep(s), 0.1 * t_r, 1e-12 * t_r);
}

TEST(RecommendedTimeStep, StiffBondSetsTheLimitAndUnstableDtIsRefused) {
  // Two spheres (r 1 mm, ρ 1000 -> m = 4.18879e-6 kg) with an elastic-only bond of E_b 1 GPa,
  // r_b 1 mm, L0 2 mm: k_nb = E_b π r_b²/L0 = 1.5708e6 N/m; the bond modes give
  // 2 sqrt(m/k_nb) = 3.2660e-6 s; the shear-arm coupling k_tb (L0/2)²/(0.4 m r²) =
  // (k_nb/2.4)(2.5/m) = 1.0417 k_nb/m is stiffer: 2 sqrt(m/(1.0417 k_nb)) = 3.2000e-6 s.
  // Bending E I/L0 over 0.4 m r²: (r_b²/4)/(0.4 r²) = 0.625 k_nb/m, softer. So the limit is
  // 3.2000e-6 s (0.1 % tolerance for the rounded hand value).
  v1::SimulationSpec spec = DynamicSpec();
  spec.mutable_scene()->mutable_particles(1)->mutable_position_m()->set_x(2e-3);
  v1::BondLaw* law = spec.mutable_scene()->mutable_bond_law();
  law->set_youngs_modulus_pa(1e9);
  law->set_elastic_only(true);
  v1::Bond* b = spec.mutable_scene()->add_bonds();
  b->set_i(0);
  b->set_j(1);
  b->set_radius_m(1e-3);
  const double limit = RecommendedTimeStep(spec.scene()) / 0.1;
  EXPECT_NEAR(limit, 3.2000e-6, 0.001 * 3.2e-6);
  // dt = 1.5 × limit: refused with the numbers and the way out.
  spec.mutable_scenario()->set_time_step_s(1.5 * limit);
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec);
  ASSERT_EQ(r.status().code(), absl::StatusCode::kFailedPrecondition) << r.status();
  const std::string msg(r.status().message());
  EXPECT_NE(msg.find("dt = 4.8e-06 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stability limit 3.2e-06 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("recommended dt = 3.2e-07 s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("set scenario.force_time_step to run anyway"), std::string::npos) << msg;
  // Just below the limit it runs.
  spec.mutable_scenario()->set_time_step_s(0.5 * limit);
  EXPECT_TRUE(RunSimulation(spec).ok());
}

// A bed preparation job's spec (scenario.proto bed_prepare): the recipe alone, checked as
// ValidateBedSpec checks it with the field path under "bed_prepare."; RunSimulation refuses it
// (PrepareBed runs it).
TEST(ValidateSpec, ABedPreparationIsTheRecipeAlone) {
  std::ifstream in(std::string(BPMCAL_SOURCE_DIR) + "/tests/fixtures/beds/bed8.json");
  std::stringstream text;
  text << in.rdbuf();
  v1::SimulationSpec spec;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(text.str(), spec.mutable_bed_prepare()).ok());
  EXPECT_TRUE(ValidateSpec(spec).ok()) << ValidateSpec(spec);
  EXPECT_EQ(RunSimulation(spec).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(RunSimulation(spec).status().message().find("bed_prepare: "), std::string::npos);
  v1::SimulationSpec bad = spec;
  bad.mutable_bed_prepare()->set_bead_count(0);
  EXPECT_EQ(ValidateSpec(bad).message().substr(0, 24), "bed_prepare.bead_count: ");
  bad = spec;
  bad.mutable_scenario()->set_time_step_s(1e-6);
  EXPECT_EQ(ValidateSpec(bad).message(),
            "bed_prepare: a bed preparation has no scene, scenario or bed_sha256");
}

// The compaction template of a bed experiment: materials and laws only, a compaction scenario.
TEST(ValidateBedCompactionTemplate, MaterialsAndLawsAndACompaction) {
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  spec.mutable_scenario()->set_time_step_s(1e-7);
  spec.mutable_scenario()->mutable_compaction()->set_piston_velocity_m_s(0.05);
  spec.mutable_scenario()->mutable_stop()->set_max_strain(0.5);
  EXPECT_TRUE(ValidateBedCompactionTemplate(spec).ok()) << ValidateBedCompactionTemplate(spec);
  v1::SimulationSpec bad = spec;
  AddParticle(bad.mutable_scene(), 0, 0, 0, 1e-3);
  EXPECT_EQ(ValidateBedCompactionTemplate(bad).message().substr(0, 7), "scene: ");
  bad = spec;
  bad.mutable_scenario()->mutable_dynamic()->set_end_time_s(1);
  EXPECT_EQ(ValidateBedCompactionTemplate(bad).message().substr(0, 21), "scenario.compaction: ");
  bad = spec;
  bad.mutable_scenario()->mutable_compaction()->set_piston_material(9);
  EXPECT_EQ(ValidateBedCompactionTemplate(bad).message(),
            "scenario.compaction.piston_material: no such material");
  bad = spec;
  bad.mutable_scenario()->set_time_step_s(0);
  EXPECT_EQ(ValidateBedCompactionTemplate(bad).message(), "scenario.time_step_s: must be > 0");
}

}  // namespace
}  // namespace bpmcal
