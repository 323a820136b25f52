// THE spec rules: whether a SimulationSpec may run, and the time-step stability limit
// (physics.md §2.3). One copy, used by bpmcal-sim, the bpmcal CLI, the coordinator and the
// worker (through RunSimulation), so they cannot disagree. Proto-only (no solver code).
#pragma once

#include "absl/status/status.h"
#include "bpmcal/v1/scenario.pb.h"

namespace bpmcal {

// Checks a spec without running it. OK or INVALID_ARGUMENT naming the field.
absl::Status ValidateSpec(const v1::SimulationSpec& spec);

// Recommended Δt in s for a prepared scene (physics.md §2.3): safety × min(Rayleigh time,
// 2 sqrt(m_min / k_max)). Also used for the stability check.
double RecommendedTimeStep(const v1::Scene& prepared_scene);

}  // namespace bpmcal

namespace bpmcal::internal {

// Safety factor of RecommendedTimeStep: Δt_rec = kTimeStepSafety × Δt_limit. 0.1 leaves room
// for the coordination of a packing (a particle with z bonds has its highest mode at up to
// sqrt(2z) times the single-spring frequency, ~4 for z ≈ 8) and gives the paper's 5e-8 s for
// the paper's agglomerate (Δt_limit ≈ 5.4e-7 s, set by the interlocking stiffness α_b k_nb).
inline constexpr double kTimeStepSafety = 0.1;
// RunSimulation refuses Δt > kRefuseFactor × Δt_limit unless scenario.force_time_step: above the
// single-spring limit 2 sqrt(m/k) the explicit scheme is unstable for sure.
inline constexpr double kRefuseFactor = 1.0;
// Reference overlap of the Hertz stiffness in the time-step estimate, as a fraction of r*.
inline constexpr double kReferenceOverlap = 0.05;

// Stability limit Δt_limit [s] of a prepared scene: min(Rayleigh time, 2 sqrt(m/k) over bonds
// (k_nb, α_b k_nb, α_bt k_nb, k_tb; bending, twisting and the shear-arm coupling against the
// particle inertia) and contacts (Hertz k_n, k_t at ξ = kReferenceOverlap r*)).
double StabilityLimit(const v1::Scene& prepared_scene);

// Validates a scene; `expanded` = true checks it as prepared (explicit particles only).
absl::Status ValidateScene(const v1::Scene& scene, bool needs_walls_law);

}  // namespace bpmcal::internal
