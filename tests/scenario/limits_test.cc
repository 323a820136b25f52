// Resource limits of a spec (common/formats/limits.h, issue 7 item 2) and cancellable
// agglomerate generation through RunSimulation (item 3). Each refusal must name the field.
#include "common/formats/limits.h"

#include <string>

#include "common/formats/agglomerate_params.h"
#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/scenario/scenario_testing.h"

namespace bpmcal {
namespace {

using scenario_testing::AddParticle;
using scenario_testing::BaseScene;

v1::SimulationSpec DynamicSpec(int particles) {
  v1::SimulationSpec spec;
  *spec.mutable_scene() = BaseScene();
  for (int i = 0; i < particles; ++i) AddParticle(spec.mutable_scene(), 3e-3 * i, 0, 0, 1e-3);
  spec.mutable_scenario()->set_time_step_s(1e-7);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(1.0);
  return spec;
}

// Expects INVALID_ARGUMENT starting with "field:" and containing `detail`.
void ExpectRefused(const v1::SimulationSpec& spec, const std::string& field,
                   const std::string& detail) {
  const absl::Status st = CheckResourceLimits(spec);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << st;
  EXPECT_EQ(std::string(st.message()).rfind(field + ":", 0), 0u) << st;
  EXPECT_NE(std::string(st.message()).find(detail), std::string::npos) << st;
}

TEST(ResourceLimits, MaterialsAreBoundedForTheContactTable) {
  v1::SimulationSpec spec = DynamicSpec(1);
  while (spec.scene().materials_size() < static_cast<int>(kMaxMaterials)) {
    *spec.mutable_scene()->add_materials() = spec.scene().materials(0);
  }
  EXPECT_TRUE(CheckResourceLimits(spec).ok());  // exactly at the limit
  *spec.mutable_scene()->add_materials() = spec.scene().materials(0);
  ExpectRefused(spec, "scene.materials", "257 materials, more than the limit 256");
  // ValidateSpec (the validator every entry point uses) applies the same check.
  EXPECT_EQ(std::string(ValidateSpec(spec).message()).rfind("scene.materials: 257", 0), 0u);
}

TEST(ResourceLimits, OutputTimesAndRecordedStatesAreBounded) {
  v1::SimulationSpec spec = DynamicSpec(1);
  auto* dyn = spec.mutable_scenario()->mutable_dynamic();
  for (int k = 0; k <= static_cast<int>(kMaxOutputTimes); ++k) dyn->add_output_times_s(1e-6 * k);
  ExpectRefused(spec, "scenario.dynamic.output_times_s", "10001 output times");
  // 100 output times x 2001 recorded particles = 200100 states > 200000.
  spec = DynamicSpec(2001);
  for (int k = 0; k < 100; ++k)
    spec.mutable_scenario()->mutable_dynamic()->add_output_times_s(1e-3 * k);
  ExpectRefused(spec, "scenario.dynamic.output_times_s",
                "200100 particle states to record (output times x recorded particles)");
  // Recording 1 chosen particle instead: 100 states, accepted.
  spec.mutable_scenario()->mutable_dynamic()->add_particles(7);
  EXPECT_TRUE(CheckResourceLimits(spec).ok());
}

TEST(ResourceLimits, SamplesBinsSnapshotsAndCurvePointsAreBounded) {
  v1::SimulationSpec spec = DynamicSpec(1);
  v1::Outputs* out = spec.mutable_scenario()->mutable_outputs();
  out->mutable_bond_histogram()->set_bins(kMaxHistogramBins + 1);
  ExpectRefused(spec, "scenario.outputs.bond_histogram.bins", "10001 bins");
  out->mutable_bond_histogram()->set_bins(0);
  // A sample every 1 µs of a 1 s run: ~10^6 samples.
  out->set_bond_stats_interval_s(1e-6);
  ExpectRefused(spec, "scenario.outputs.bond_stats_interval_s",
                "bond-statistics samples, more than the limit 100000");
  // 20000 samples x 1000 bins = 2e7 histogram counts > 1e7.
  out->set_bond_stats_interval_s(1.0 / 20000);
  out->mutable_bond_histogram()->set_bins(1000);
  ExpectRefused(spec, "scenario.outputs.bond_histogram.bins", "histogram counts (samples x bins)");
  out->mutable_bond_histogram()->set_bins(0);
  out->set_bond_stats_interval_s(0.0);
  out->set_vtk_interval_s(1e-5);  // 10^5 snapshots: counted; only bpmcal-sim --vtk writes them
  EXPECT_GT(EstimateResources(spec).snapshots, kMaxSnapshots);
  EXPECT_TRUE(CheckResourceLimits(spec).ok());
  out->set_vtk_interval_s(0.0);
  out->set_max_curve_points(kMaxCurvePoints + 1);
  ExpectRefused(spec, "scenario.outputs.max_curve_points", "100001 curve points");
}

TEST(ResourceLimits, AgglomerateParticleCountIsBoundedBeforeGeneration) {
  // D 40 mm, r 152.5 µm: (40/0.305)^3 ~ 2.26e6 particle volumes fit the envelope, so 200001
  // particles are a reachable solid fraction (0.089) and only the count bound refuses them.
  v1::SimulationSpec spec = DynamicSpec(0);
  spec.mutable_scene()->mutable_agglomerate()->set_diameter_m(40e-3);
  spec.mutable_scene()->mutable_agglomerate()->set_particle_count(kMaxAgglomerateParticles + 1);
  ExpectRefused(spec, "scene.agglomerate.particle_count",
                "gives 200001 particles, more than the limit 200000");
  spec.mutable_scene()->mutable_agglomerate()->set_particle_count(kMaxAgglomerateParticles);
  EXPECT_TRUE(CheckResourceLimits(spec).ok());  // exactly at the limit
  EXPECT_EQ(EstimateResources(spec).particles, kMaxAgglomerateParticles);
  // Through the solid fraction: phi 0.5 -> round(0.5 (40/0.305)^3) ~ 1.13e6.
  spec.mutable_scene()->mutable_agglomerate()->set_solid_fraction(0.5);
  ExpectRefused(spec, "scene.agglomerate.solid_fraction", "more than the limit 200000");
}

TEST(ResourceLimits, EstimateCountsThePapersBeadAndTheStates) {
  // The default agglomerate is the paper's bead: N = round(0.555 (3.28/0.305)^3) = 690.
  v1::SimulationSpec spec = DynamicSpec(0);
  spec.mutable_scene()->mutable_agglomerate();
  ResourceEstimate e = EstimateResources(spec);
  EXPECT_EQ(e.particles, 690u);
  EXPECT_EQ(e.bonds, 6u * 690u);
  // 10 output times x 100 particles x ~155 B = 155 kB of states, plus 202 bond samples of 40
  // bins (~160 B each, ~32 kB) and small change.
  spec = DynamicSpec(100);
  for (int k = 0; k < 10; ++k)
    spec.mutable_scenario()->mutable_dynamic()->add_output_times_s(0.1 * k);
  e = EstimateResources(spec);
  EXPECT_EQ(e.recorded_states, 1000u);
  EXPECT_EQ(e.bond_stats_samples, 202u);
  EXPECT_GE(e.result_bytes, 155000u + 202u * 40u);
  EXPECT_LE(e.result_bytes, 220000u);
  // Memory: 64 MiB base + 100 x 2 KiB + 3 x the result.
  EXPECT_GE(e.memory_bytes, (64u << 20) + 100u * 2048u + 3u * e.result_bytes);
  EXPECT_LE(e.memory_bytes, (65u << 20) + 100u * 2048u + 3u * e.result_bytes);
}

TEST(ResourceLimits, NonFiniteInputsDoNotOverflowTheEstimate) {
  v1::SimulationSpec spec = DynamicSpec(1);
  spec.mutable_scenario()->mutable_dynamic()->set_end_time_s(1e300);
  spec.mutable_scenario()->mutable_outputs()->set_bond_stats_interval_s(1e-300);
  ExpectRefused(spec, "scenario.outputs.bond_stats_interval_s", "more than the limit");
}

// Item 3: RunSimulation polls options.cancelled inside the packing loop, and reports progress
// (packing sweeps) while it generates.
TEST(AgglomerateGeneration, IsCancellableAndReportsProgress) {
  v1::SimulationSpec spec = DynamicSpec(0);
  spec.mutable_scene()->mutable_agglomerate()->set_overlap_tolerance_m(1e-15);  // never converges
  RunOptions options;
  int reports = 0;
  std::uint32_t last_sweeps = 0, max_sweeps = 0;
  options.on_progress = [&](const RunProgress& p) {
    ++reports;
    last_sweeps = p.packing_sweeps;
    max_sweeps = p.packing_max_sweeps;
  };
  options.cancelled = [&] { return reports >= 3; };
  absl::StatusOr<v1::SimulationResult> r = RunSimulation(spec, options);
  ASSERT_EQ(r.status().code(), absl::StatusCode::kCancelled) << r.status();
  EXPECT_NE(std::string(r.status().message()).find("scene.agglomerate: generation cancelled"),
            std::string::npos);
  EXPECT_EQ(reports, 3);  // sweeps 0, 16, 32; the poll before sweep 48 cancels
  EXPECT_EQ(last_sweeps, 32u);
  EXPECT_EQ(max_sweeps, 100000u);  // the default max_iterations
}

}  // namespace
}  // namespace bpmcal
