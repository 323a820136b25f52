// Resource limits and the memory estimate of a spec (limits.h).
//
// Per-item costs (bytes). Serialized sizes follow the protobuf wire format: a double field is
// 9 B, a Vec3 ~29 B, so a ParticleState (index + 5 Vec3) is ~155 B and a CurvePoint ~56 B; a
// packed uint32 histogram count is 1-5 B (3 B taken). Resident sizes were taken from the
// CpuSystem's arrays (system.h): per particle ~40 doubles of state, ~10 neighbour pairs with a
// spring, a 1-byte flag and two 48-B load slots each, plus two protobuf copies of the particle
// (the spec and the prepared scene, ~200 B each): ~2 KB. Per bond: 20 doubles of constants
// and history, two load slots, two incidence entries and two protobuf copies: ~400 B. A result
// is held as protobuf objects (~2x its wire size), then serialized once for upload: 3x.
#include "common/formats/limits.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "common/formats/agglomerate_params.h"

namespace bpmcal {
namespace {

constexpr std::uint64_t kHuge = std::numeric_limits<std::uint64_t>::max() / 2;
constexpr std::uint64_t kStateBytes = 155;
constexpr std::uint64_t kWallForceBytes = 45;
constexpr std::uint64_t kCurvePointBytes = 56;
constexpr std::uint64_t kBondSampleBytes = 40;
constexpr std::uint64_t kHistogramCountBytes = 3;
constexpr std::uint64_t kParticleResidentBytes = 2048;
constexpr std::uint64_t kBondResidentBytes = 400;
constexpr std::uint64_t kContactParamsBytes = 48;  // sizeof(ContactParams)
constexpr std::uint64_t kResultResidentFactor = 3;
constexpr std::uint64_t kBaseBytes = 64ull << 20;  // code, OpenMP stacks, gRPC buffers
// Bonds per generated particle: a packing at phi ~0.55 has a mean coordination of ~6 within
// the default gap range, i.e. ~3 bonds per particle; twice that is taken as the bound.
constexpr std::uint64_t kBondsPerGeneratedParticle = 6;

// Non-negative finite doubles to a count; anything else is "huge" (the validator reports the
// field as out of range elsewhere, the limit check only needs to not overflow).
std::uint64_t ToCount(double x) {
  if (!(x >= 0.0)) return 0;
  if (!(x < 1e18)) return kHuge;
  return static_cast<std::uint64_t>(std::ceil(x));
}

std::uint64_t Mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > kHuge / a) return kHuge;
  return a * b;
}

std::uint64_t Add(std::uint64_t a, std::uint64_t b) { return std::min(kHuge, a + b); }

// Bed height and largest particle radius [m] of the scene as RunSimulation will prepare it:
// the explicit particles' extent in z, or the agglomerate's diameter and particle radius.
struct Stack {
  double height_m = 0.0;
  double r_max_m = 0.0;
};

Stack StackOf(const v1::Scene& s) {
  if (s.has_agglomerate()) {
    const v1::AgglomerateSpec& a = s.agglomerate();
    return {
        a.diameter_m() == 0.0 ? kDefaultAgglomerateDiameterM : a.diameter_m(),
        a.particle_radius_m() == 0.0 ? kDefaultAgglomerateParticleRadiusM : a.particle_radius_m()};
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, r_max = 0.0;
  for (const v1::Particle& p : s.particles()) {
    lo = std::min(lo, p.position_m().z() - p.radius_m());
    hi = std::max(hi, p.position_m().z() + p.radius_m());
    r_max = std::max(r_max, p.radius_m());
  }
  return {hi > lo ? hi - lo : 0.0, r_max};
}

// ExpectedRunDuration with the bed height and initial gap RunSimulation derives (run.cc).
double ExpectedDuration(const v1::SimulationSpec& spec) {
  const v1::Scenario& sc = spec.scenario();
  const Stack stack = StackOf(spec.scene());
  double height = stack.height_m, gap = 0.0;
  if (sc.has_compaction()) {
    const v1::Compaction& c = sc.compaction();
    if (c.bed_height_m() > 0.0) height = c.bed_height_m();
    gap = c.initial_gap_m() > 0.0 ? c.initial_gap_m() : 0.1 * stack.r_max_m;
  }
  return ExpectedRunDuration(sc, height, gap);
}

absl::Status TooMany(const std::string& field, std::uint64_t n, const char* what,
                     std::uint64_t limit) {
  return absl::InvalidArgumentError(
      absl::StrCat(field, ": ", n, " ", what, ", more than the limit ", limit));
}

}  // namespace

double ExpectedRunDuration(const v1::Scenario& sc, double bed_height_m, double initial_gap_m) {
  if (sc.has_dynamic()) return sc.dynamic().end_time_s();
  if (sc.stop().max_time_s() > 0.0) return sc.stop().max_time_s();
  if (!sc.has_compaction()) return 0.0;
  const double v = sc.compaction().piston_velocity_m_s();
  double travel = bed_height_m;
  if (sc.stop().max_displacement_m() > 0.0)
    travel = std::min(travel, sc.stop().max_displacement_m());
  return v > 0.0 ? (initial_gap_m + travel) / v : 0.0;
}

ResourceEstimate EstimateResources(const v1::SimulationSpec& spec) {
  const v1::Scene& scene = spec.scene();
  const v1::Scenario& sc = spec.scenario();
  const v1::Outputs& out = sc.outputs();
  ResourceEstimate e;
  if (scene.has_agglomerate()) {
    e.particles = ToCount(ImpliedAgglomerateCount(scene.agglomerate()));
    e.bonds = Mul(e.particles, kBondsPerGeneratedParticle);
  } else {
    e.particles = scene.particles_size();
    e.bonds = scene.bonds_size();
  }
  const double duration = ExpectedDuration(spec);
  // run.cc: a bond sample every interval (default duration / 200), plus the first and last.
  e.bond_stats_samples = out.bond_stats_interval_s() > 0.0
                             ? Add(ToCount(duration / out.bond_stats_interval_s()), 2)
                             : 202;
  if (out.vtk_interval_s() > 0.0) e.snapshots = Add(ToCount(duration / out.vtk_interval_s()), 1);
  if (sc.has_compaction())
    e.curve_points = out.max_curve_points() > 0 ? out.max_curve_points() : 4000;
  std::uint64_t walls = scene.walls_size() + (sc.has_compaction() ? 2 : 0);
  if (sc.has_dynamic()) {
    const std::uint64_t per_time =
        sc.dynamic().particles_size() > 0 ? sc.dynamic().particles_size() : e.particles;
    e.recorded_states = Mul(sc.dynamic().output_times_s_size(), per_time);
  }
  const std::uint64_t bins = out.bond_histogram().bins() > 0 ? out.bond_histogram().bins() : 40;
  std::uint64_t bytes = Mul(e.curve_points, kCurvePointBytes);
  bytes =
      Add(bytes, Mul(e.bond_stats_samples, Add(kBondSampleBytes, Mul(bins, kHistogramCountBytes))));
  bytes = Add(bytes, Mul(e.recorded_states, kStateBytes));
  if (sc.has_dynamic()) {
    bytes = Add(bytes, Mul(sc.dynamic().output_times_s_size(), Mul(walls, kWallForceBytes)));
  }
  bytes = Add(bytes, Mul(bins + 1, 9) + 1024);  // edges, structure, facts
  e.result_bytes = bytes;
  const std::uint64_t nm = scene.materials_size();
  e.process_bytes = kBaseBytes;
  std::uint64_t mem = kBaseBytes;
  mem = Add(mem, Mul(e.particles, kParticleResidentBytes));
  mem = Add(mem, Mul(e.bonds, kBondResidentBytes));
  mem = Add(mem, Mul(Mul(nm, nm + walls), kContactParamsBytes));
  mem = Add(mem, Mul(e.result_bytes, kResultResidentFactor));
  e.memory_bytes = mem;
  return e;
}

absl::Status CheckResourceLimits(const v1::SimulationSpec& spec) {
  const v1::Scene& scene = spec.scene();
  const v1::Scenario& sc = spec.scenario();
  const v1::Outputs& out = sc.outputs();
  if (static_cast<std::uint64_t>(scene.materials_size()) > kMaxMaterials) {
    return TooMany("scene.materials", scene.materials_size(), "materials", kMaxMaterials);
  }
  if (static_cast<std::uint64_t>(scene.walls_size()) > kMaxWalls) {
    return TooMany("scene.walls", scene.walls_size(), "walls", kMaxWalls);
  }
  if (static_cast<std::uint64_t>(scene.particles_size()) > kMaxParticles) {
    return TooMany("scene.particles", scene.particles_size(), "particles", kMaxParticles);
  }
  if (static_cast<std::uint64_t>(scene.bonds_size()) > kMaxBonds) {
    return TooMany("scene.bonds", scene.bonds_size(), "bonds", kMaxBonds);
  }
  const ResourceEstimate e = EstimateResources(spec);
  if (scene.has_agglomerate()) {  // its parameters and implied count: one rule, one place
    if (absl::Status st = ResolveAgglomerate(scene.agglomerate()).status(); !st.ok()) return st;
  }
  if (sc.has_dynamic()) {
    const v1::DynamicRun& d = sc.dynamic();
    if (static_cast<std::uint64_t>(d.output_times_s_size()) > kMaxOutputTimes) {
      return TooMany("scenario.dynamic.output_times_s", d.output_times_s_size(), "output times",
                     kMaxOutputTimes);
    }
    if (static_cast<std::uint64_t>(d.particles_size()) > kMaxParticles) {
      return TooMany("scenario.dynamic.particles", d.particles_size(), "particles", kMaxParticles);
    }
    if (e.recorded_states > kMaxRecordedStates) {
      return TooMany("scenario.dynamic.output_times_s", e.recorded_states,
                     "particle states to record (output times x recorded particles)",
                     kMaxRecordedStates);
    }
  }
  if (out.bond_histogram().bins() > kMaxHistogramBins) {
    return TooMany("scenario.outputs.bond_histogram.bins", out.bond_histogram().bins(), "bins",
                   kMaxHistogramBins);
  }
  if (e.bond_stats_samples > kMaxBondStatsSamples) {
    return TooMany("scenario.outputs.bond_stats_interval_s", e.bond_stats_samples,
                   "bond-statistics samples", kMaxBondStatsSamples);
  }
  const std::uint64_t bins = out.bond_histogram().bins() > 0 ? out.bond_histogram().bins() : 40;
  if (Mul(e.bond_stats_samples, bins) > kMaxHistogramCounts) {
    return TooMany("scenario.outputs.bond_histogram.bins", Mul(e.bond_stats_samples, bins),
                   "histogram counts (samples x bins)", kMaxHistogramCounts);
  }
  if (out.max_curve_points() > kMaxCurvePoints) {
    return TooMany("scenario.outputs.max_curve_points", out.max_curve_points(), "curve points",
                   kMaxCurvePoints);
  }
  if (e.result_bytes > kMaxResultBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("scenario.outputs: the result would be ~", e.result_bytes >> 20,
                     " MiB, more than the limit ", kMaxResultBytes >> 20,
                     " MiB (fewer output times, recorded particles or samples)"));
  }
  return absl::OkStatus();
}

}  // namespace bpmcal
