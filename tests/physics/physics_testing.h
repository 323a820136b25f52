// Helpers shared by the physics validation tests (tests/physics/): scene builders over the
// protobuf file format, closed-form reference values from contact mechanics, and readers
// for the states a DynamicRun returns. The tests drive the kernel only through
// solver/scenario/run.h, so everything here is independent of the kernel's internals.
//
// All quantities are SI. Nothing here is thread-safe against concurrent mutation of the
// same message; distinct messages may be built on different threads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "solver/model/vec3.h"
#include "solver/scenario/run.h"

namespace bpmcal::physics_testing {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kG = 9.81;  // m/s², the standard value physics.md uses

// ---- proto <-> Vec3 ------------------------------------------------------------------
v1::Vec3 ToProto(Vec3 v);
Vec3 FromProto(const v1::Vec3& v);

// ---- the backend under test -----------------------------------------------------------
// `options` with the backend the physics suite runs on in this binary: unchanged (the CPU
// backend) in the physics_* tests, the CUDA backend on device 0 in their cuda_physics_* twins
// (the same sources built with BPMCAL_PHYSICS_ON_CUDA; tests/physics/test_backend.cc). Every
// RunSimulation and PrepareBed of the suite passes its options through this, so one source
// checks both backends against the same theory and tolerances. Thread-safe (pure).
RunOptions OnTestBackend(RunOptions options = {});

// ---- scene builders (append to `scene`; return the new element's index) ---------------
// E in Pa, nu dimensionless, rho in kg/m³.
std::uint32_t AddMaterial(v1::Scene* scene, const std::string& name, double youngs_modulus_pa,
                          double poisson_ratio, double density_kg_m3);
std::uint32_t AddParticle(v1::Scene* scene, Vec3 position_m, Vec3 velocity_m_s,
                          Vec3 angular_velocity_rad_s, double radius_m, std::uint32_t material);
// Infinite plane through `point_m`, particles on the side `normal` points to.
std::uint32_t AddPlane(v1::Scene* scene, const std::string& name, Vec3 point_m, Vec3 normal,
                       std::uint32_t material);
// Bond between particles i and j; radius_m and initial_length_m as in scene.proto (0 = default).
std::uint32_t AddBond(v1::Scene* scene, std::uint32_t i, std::uint32_t j, double radius_m,
                      double initial_length_m);
void SetContactLaw(v1::ContactLaw* law, double restitution, double sliding_friction,
                   double rolling_friction);
// The bond law of the paper's Table 2 (physics.md §5): E_b 4 MPa, ν_b 0.2, ε_y 0.0352,
// β −0.9, α_b 30; tension side at its defaults.
void SetTable2BondLaw(v1::BondLaw* law);

// A DynamicRun spec: integrate `scene` with time step dt_s to end_time_s and record all
// particles at `output_times_s` (ascending). The step is forced through the stability check
// only if `force_time_step` is set (the tests normally stay far below the limit).
v1::SimulationSpec MakeDynamicSpec(const v1::Scene& scene, double dt_s, double end_time_s,
                                   const std::vector<double>& output_times_s,
                                   bool force_time_step = false);

// Output times that land on every `stride`-th step from step `first_step` up to t_end_s:
// t_k = (first_step + k * stride - 0.5) dt, so that "the first step with time >= t"
// (scenario.proto) is unambiguous despite rounding of k * dt.
std::vector<double> StepAlignedTimes(double dt_s, std::uint64_t first_step, std::uint64_t stride,
                                     double t_end_s);

// ---- reference values -------------------------------------------------------------------
double SphereMass(double radius_m, double density_kg_m3);  // (4/3) π r³ ρ, kg
double SphereInertia(double mass_kg, double radius_m);     // 0.4 m r², kg m²
// 1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂ (Johnson, Contact Mechanics, eq. 4.22), Pa.
double EffectiveModulus(double e1_pa, double nu1, double e2_pa, double nu2);
// Harmonic combination 1/x* = 1/a + 1/b (effective radius or mass).
double Harmonic(double a, double b);

// Elastic (undamped) Hertz impact of two bodies approaching at relative normal speed v0
// (Johnson, Contact Mechanics §11.4, eqs. 11.23–11.25):
//   δ_max = (15 m* v0² / (16 E* √r*))^(2/5),  F_max = (4/3) E* √r* δ_max^(3/2),
//   t_c = 2.868 (m*² / (r* E*² v0))^(1/5)   (= 2.94 δ_max / v0).
struct HertzImpact {
  double max_overlap_m = 0.0;
  double max_force_n = 0.0;
  double contact_time_s = 0.0;
};
HertzImpact ElasticHertzImpact(double m_eff_kg, double r_eff_m, double e_eff_pa, double v0_m_s);

// Static Hertz overlap under a normal load W: (4/3) E* √r* δ^(3/2) = W, m.
double HertzOverlap(double load_n, double e_eff_pa, double r_eff_m);

// ---- result readers ---------------------------------------------------------------------
// The recorded state of particle `index` in `sample`; nullptr when it was not recorded.
const v1::ParticleState* FindParticle(const v1::StateSample& sample, std::uint32_t index);
// The force on wall `name` in `sample`; a zero vector when the wall is absent (the caller
// checks presence with HasWall when it matters).
Vec3 WallForce(const v1::StateSample& sample, const std::string& name);
bool HasWall(const v1::StateSample& sample, const std::string& name);

// Prints "[measured] <what>: measured = …, theory = …, rel. error = …" on stdout (the numbers
// docs/validation.md quotes) and records them as gtest properties of the current test.
void ReportMeasure(const std::string& what, double measured, double theory);
// Same for a measured value without a theoretical counterpart (e.g. a drift that should be 0,
// or the displacement at first yield).
void ReportValue(const std::string& what, double measured);

// Clears the run facts that legitimately differ between otherwise identical runs (wall
// time, steps/s, thread count, device string), so that two results can be compared as bytes.
void ClearNondeterministicFacts(v1::SimulationResult* result);
// Deterministic serialization (protobuf's deterministic mode), for bit-identity checks.
std::string DeterministicBytes(const google::protobuf::Message& message);

}  // namespace bpmcal::physics_testing
