// THE spec rules: whether a SimulationSpec may run, and the time-step stability limit
// (physics.md §2.3). One copy, used by bpmcal-sim, the bpmcal CLI, the coordinator and the
// worker (through RunSimulation), so they cannot disagree. Proto-only (no solver code).
#pragma once

#include "absl/status/status.h"
#include "bpmcal/v1/bed.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "google/protobuf/message.h"

namespace bpmcal {

// THE decision whether `spec` may run. Checks, in this order: every enum field holds a value
// the schema defines; the resource limits (limits.h: counts, output sizes, the result's
// estimated size); the scene (materials, laws, particles, bonds, walls, domain); an
// agglomerate by its parameters and the particle count they imply (agglomerate_params.h; it is
// never generated here); the scenario; and Δt against the stability limit of the scene as
// RunSimulation will prepare it (agglomerate from its parameters, compaction plates included).
// Returns OK; INVALID_ARGUMENT "<field path>: <reason>", e.g.
// "scene.particles[3].radius_m: must be > 0"; or FAILED_PRECONDITION
// "scenario.time_step_s: dt = ... exceeds the stability limit ..." unless
// scenario.force_time_step. Cost O(particles + bonds + walls), no allocation beyond a copy of a
// particle-free scene. Thread-safe (no shared state).
absl::Status ValidateSpec(const v1::SimulationSpec& spec);

// THE decision whether a bed recipe (bed.proto) may be prepared: its numbers (ResolveBed,
// bed_params.h) and its base scene's materials and laws as ValidateScene checks them. OK or
// INVALID_ARGUMENT "bed.<field path>: <reason>", e.g. "bed.base.bond_law.youngs_modulus_pa:
// must be > 0". The settling time step is checked by the preparation (it needs the packed
// bead). Cost O(1). Thread-safe.
absl::Status ValidateBedSpec(const v1::BedSpec& spec);

// A bed preparation job (spec.bed_prepare set) is decided by ValidateSpec too: its scene,
// scenario and bed_sha256 must be unset and the recipe passes ValidateBedSpec, whose messages
// then start with "bed_prepare." instead of "bed.".

// The rules a compaction of a prepared bed can be held to before the bed exists (a campaign's
// bed experiment, docs/campaigns.md "Bed experiments"): the scene holds only materials and laws
// (no particles, bonds, walls, agglomerate), which pass ValidateScene; the scenario is a
// compaction whose settings pass the scenario checks. Δt against the stability limit needs the
// bed's particles: ValidateSpec checks it on the merged spec when the job runs. OK or
// INVALID_ARGUMENT "<field path>: <reason>". O(materials). Thread-safe.
absl::Status ValidateBedCompactionTemplate(const v1::SimulationSpec& spec);

// INVALID_ARGUMENT naming the first enum field of `message` (recursively, in field-number
// order, path relative to `message`) whose value the schema does not define: proto3 enums are
// open, so JSON with a number and the wire accept any value. Thread-safe.
absl::Status CheckKnownEnums(const google::protobuf::Message& message);

// Recommended Δt in s for a prepared scene (physics.md §2.3): safety × min(Rayleigh time,
// 2 sqrt(m_min / k_max)). Also used for the stability check.
double RecommendedTimeStep(const v1::Scene& prepared_scene);

}  // namespace bpmcal

namespace bpmcal {
struct SystemSpec;  // solver/model/system_spec.h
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
// Computed on the resolved scene (ResolveScene, common/formats/system_resolve.h); a scene that
// does not resolve gives 0 (refuses every Δt: callers validate first).
double StabilityLimit(const v1::Scene& prepared_scene);
// The same limit of an already resolved scene (what RunSimulation checks before it creates the
// backend). Only the scene part of `spec` is read.
double StabilityLimit(const SystemSpec& spec);

// Validates a scene; `expanded` = true checks it as prepared (explicit particles only).
absl::Status ValidateScene(const v1::Scene& scene, bool needs_walls_law);

// Stability limit [s] of the scene RunSimulation will prepare from a validated `spec`, without
// preparing it: an explicit scene as is; an agglomerate as two of its particles joined by its
// bond at both ends of the lengths a converged packing can bond, 2r + max(bond_gap_min_m,
// −overlap_tolerance_m) and 2r + bond_gap_max_m (the bond modes are not monotone in L0, so
// these two bound every bond: the limit is never above the prepared scene's); plus, for a
// compaction, a plate of piston_material when the scene does not name both plates. A packing
// that did not converge may bond closer; RunSimulation checks the prepared scene again.
// Thread-safe.
double SpecStabilityLimit(const v1::SimulationSpec& spec);

// OK when dt <= kRefuseFactor × limit or `force`; else FAILED_PRECONDITION
// "scenario.time_step_s: dt = <dt> s exceeds the stability limit <limit> s (...); recommended
// dt = <kTimeStepSafety × limit> s; set scenario.force_time_step to run anyway".
absl::Status CheckTimeStep(double dt, double limit, bool force);

}  // namespace bpmcal::internal
