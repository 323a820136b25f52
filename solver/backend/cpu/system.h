// The CPU backend: a scene's state in flat arrays, neighbour lists, and the explicit step.
//
// Layout: structure of arrays (one std::vector per quantity, Vec3 = 3 packed doubles), so a
// CUDA backend can copy each array to the device unchanged. No allocation per step: buffers
// grow only at a neighbour rebuild.
//
// Determinism: every interaction (bond, particle pair, particle–wall pair) writes its loads
// into its own slots; each particle then sums its slots in a fixed order (CSR incidence
// lists: bonds ascending, then pairs ascending (i, j), then walls ascending). No atomics, no
// thread-order-dependent sums, so any OpenMP thread count gives the same bits.
//
// The formulas are the shared solver/model/ functions (the CUDA backend compiles the same ones):
// the laws (contact.h, bond.h), pair and wall kinematics and the bonded-contact rule
// (kinematics.h), the kick–drift step with the §2.6 motion flags (integrator.h) and the Verlet
// staleness rule (neighbor_rule.h). Integration (physics.md §2.3): leapfrog in kick–drift form;
// after each drift the loads are evaluated at the new positions, so positions, forces and wall
// forces read after Step() belong to time t, velocities and spins to t − Δt/2.
//
// The scenario layer reaches it through the Backend interface (cpu_backend.cc).
//
// Thread safety: a CpuSystem is used by one thread at a time (it spawns its own OpenMP team).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "solver/backend/backend.h"
#include "solver/model/bond.h"
#include "solver/model/contact.h"
#include "solver/model/kinematics.h"
#include "solver/model/law_rules.h"
#include "solver/model/system_spec.h"
#include "solver/model/vec3.h"
#include "solver/structure/cell_grid.h"

namespace bpmcal {

using CpuWall = SpecWall;

// Instruction sets the CPU load kernels are built for (kernels.cc): the bond law and the contact
// law run on SIMD packs (simd.h) of 4 lanes (kBaseline: SSE2, kAvx2) or 8 lanes (kAvx512). Every
// lane performs the scalar law's IEEE operations, so all of them give the same bits.
enum class CpuKernelIsa : std::uint8_t { kAuto = 0, kBaseline = 1, kAvx2 = 2, kAvx512 = 3 };
// Process-wide choice for the CpuSystems created afterwards (tests and benchmarks force each
// kernel with it; kAuto, the default: the widest the CPU supports). A request the CPU cannot
// run falls back to the widest it can. Thread-safe.
void SetCpuKernelIsa(CpuKernelIsa isa);
// What a CpuSystem created now uses (kAuto and unsupported requests resolved).
CpuKernelIsa ResolvedCpuKernelIsa();
// "baseline", "avx2", "avx512", "auto".
const char* CpuKernelIsaName(CpuKernelIsa isa);

class CpuSystem {
 public:
  // Builds the state of a resolved scene (SystemSpec's invariants hold; time_step_s, skin_m > 0,
  // INVALID_ARGUMENT otherwise). threads: the OpenMP team (0 = omp_get_max_threads()).
  // Computes the loads at t = 0 without advancing any history (physics.md §2.3): after k steps
  // every tangential spring and bond shear/twist/bending history holds exactly k increments.
  static absl::StatusOr<std::unique_ptr<CpuSystem>> Create(const SystemSpec& spec, int threads);

  // Advances one time step (drift to t + Δt, then loads at the new state). Returns the index
  // of the lowest-numbered particle whose state became non-finite or whose centre left the
  // domain, or -1 when all is well. `cause` (may be null) gets a short reason.
  std::int64_t Step(std::string* cause);
  // Energies of the current state (O(particles + pairs + bonds), serial; docs/validation.md).
  SystemEnergies Energies() const;

  std::uint64_t steps() const { return steps_; }
  double time() const { return time_; }
  double time_step() const { return dt_; }
  int threads() const { return threads_; }
  CpuKernelIsa kernel_isa() const { return isa_; }
  std::uint32_t rebuilds() const { return rebuilds_; }
  std::size_t particle_count() const { return x_.size(); }
  std::size_t bond_count() const { return bond_i_.size(); }

  const std::vector<Vec3>& positions() const { return x_; }
  const std::vector<Vec3>& velocities() const { return v_; }
  const std::vector<Vec3>& spins() const { return w_; }
  const std::vector<Vec3>& forces() const { return f_; }               // at the current state [N]
  const std::vector<std::uint8_t>& motion() const { return motion_; }  // ParticleMotionFlags
  const std::vector<Vec3>& moments() const { return m_; }              // [N m]
  const std::vector<double>& radii() const { return radius_; }
  const std::vector<std::uint32_t>& agglomerates() const { return agglomerate_; }
  const std::vector<std::uint32_t>& bond_i() const { return bond_i_; }
  const std::vector<std::uint32_t>& bond_j() const { return bond_j_; }
  // State of bond b (kBondIntact ... kBondRemoved).
  std::uint8_t bond_state(std::size_t b) const { return static_cast<std::uint8_t>(bond_.state[b]); }
  const std::vector<double>& bond_stress() const { return bond_stress_; }  // σ [Pa], tension +
  // Bond counts per state and the stress histogram over `edges` (backend.h, BondStatistics).
  BondStatistics BondStats(const std::vector<double>& edges) const;
  // Per-bond and per-contact records at the current state (backend.h; records.cc).
  void ReadBonds(std::vector<BondRecord>* out) const;
  void ReadContacts(std::vector<ContactRecord>* out) const;
  Vec3 gravity() const { return gravity_; }
  const std::vector<double>& inv_masses() const { return inv_mass_; }
  const std::vector<double>& inv_inertias() const { return inv_inertia_; }

  std::size_t wall_count() const { return walls_.size(); }
  const CpuWall& wall(std::size_t w) const { return walls_[w]; }
  // Current position of a plane's reference point (moves with its velocity) [m].
  Vec3 WallPoint(std::size_t w) const {
    return WallPointAt(walls_[w].point, walls_[w].velocity, time_);
  }
  // Total force the particles exert on wall w at the current state [N].
  Vec3 wall_force(std::size_t w) const { return wall_force_[w]; }
  // Index of the wall with this name, or -1.
  int FindWall(const std::string& name) const;
  const LawRules& rules() const { return rules_; }
  // Large-overlap tally of the run so far (all contacts since t = 0, the initial state included).
  OverlapReport overlap_report() const;

 private:
  CpuSystem() = default;
  void Rebuild();  // neighbour lists, spring transfer, incidence CSR (serial)
  void BuildIncidence();
  bool NeedsRebuild(double max_disp2) const;
  void ComputeLoads();  // parallel region around LoadsInRegion, then FinishLoads
  // The load loops as orphaned worksharing loops: every thread of the enclosing parallel
  // region must call it. Fills the slots, f_ and m_ (complete at the region's end).
  void LoadsInRegion();
  void FinishLoads();  // serial: wall forces, bond-state-change flag
  // The drift and the loads of one step, as orphaned worksharing loops (like LoadsInRegion).
  // *bad: the lowest diverged particle, kNoParticle if none.
  static constexpr std::int64_t kNoParticle = INT64_MAX;
  void StepInRegion(double* max_disp2, std::int64_t* bad);
  // True if bond b currently suppresses the contact of its pair (bonded_contact mode).
  bool ContactBlocked(std::int32_t bond) const;
  // `tally` is the calling thread's large-overlap tally.
  struct alignas(64) OverlapTally {
    double max_ratio = 0.0;
    std::uint64_t contacts = 0;
  };
  double WallOverlap(std::size_t w, std::size_t i, Vec3* normal) const;

  // Particles.
  std::vector<Vec3> x_, v_, w_, f_, m_, x_build_;
  std::vector<double> radius_, mass_, inv_mass_, inv_inertia_;
  std::vector<std::uint32_t> material_, agglomerate_;
  std::vector<std::uint8_t> motion_;  // ParticleMotionFlags (physics.md §2.6)
  std::vector<Vec3> prescribed_v_, prescribed_w_, external_f_, external_m_;
  // Bonds.
  std::vector<std::uint32_t> bond_i_, bond_j_;
  // Bond constants and history in structure-of-arrays form, padded to a multiple of
  // kBondBlock with removed dummy bonds (i = j = 0) so the kernel runs on whole packs.
  struct BondArrays {
    std::vector<double> l0, inv_l0, ea, k_t, k_tw, k_be, c_n, c_t;  // BondShapeT fields
    std::vector<double> shear_x, shear_y, shear_z, twist, bend_x, bend_y, bend_z;
    std::vector<double> axis_x, axis_y, axis_z, state, plastic;  // BondHistoryT fields
    void Resize(std::size_t n);
  };
  BondArrays bond_;
  std::size_t bond_slots_ = 0;                    // padded bond count
  std::vector<std::uint32_t> bond_pi_, bond_pj_;  // padded copies of bond_i_, bond_j_
  // Half-loads of every interaction, one 64-byte row each (force, moment, two zero pads), so a
  // particle's sum adds whole rows (kernels.cc SumRange). Bond b: half b on i, bond_slots_ + b
  // on j (force −F, stored negated so that the particle sums add exactly the values they did
  // when every interaction had Vec3 slots). From contact_base_ = 2 bond_slots_ (fixed), set at
  // each build: listed pair k on its i at contact_base_ + k, on its j at contact_base_ +
  // pair_slots_ + k; wall pair k at wall_base_ + k. All three bases are multiples of 8.
  struct alignas(64) HalfRow {
    double f[3], m[3], pad[2];  // [N], [N m]; pad: always +0
  };
  std::vector<HalfRow> half_;
  std::size_t contact_base_ = 0, wall_base_ = 0;
  // Static CSR: particle -> its bond halves h, bonds ascending.
  std::vector<std::uint32_t> bond_inc_start_, bond_inc_;
  std::vector<double> bond_stress_;
  BondParams bond_params_;
  // bond_of_[bond_start_[i] ..): (partner, bond index) of particle i, partner ascending.
  std::vector<std::uint32_t> bond_start_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bond_of_;
  // Particle pairs within r_i + r_j + skin at the last build, ascending (i, j).
  struct Pair {
    std::uint32_t i, j;
    std::int32_t bond;  // bond joining them, or -1
  };
  std::vector<Pair> pairs_;
  // Per-pair arrays in pairs_' order, padded to pair_slots_ (a multiple of kPairPack) with
  // copies of the last pair's constants (the kernel masks lanes k ≥ pairs_.size()): the
  // particles, their radii, r* and m* (EffectiveRadius/Mass), the index of the pair's
  // ContactParams in pp_params_ (constants, set at each build) and the tangential spring
  // (history) [m].
  std::size_t pair_slots_ = 0;
  std::vector<std::uint32_t> pair_pi_, pair_pj_, pair_param_;
  std::vector<double> pair_ri_, pair_rj_, pair_reff_, pair_meff_;
  std::vector<double> pair_sx_, pair_sy_, pair_sz_;
  // Bit kActive: the pair touched (and wrote loads) last step; bit kOverlapCounted: this contact
  // episode was already counted in the large-overlap tally.
  static constexpr std::uint8_t kActive = 1, kOverlapCounted = 2;
  std::vector<std::uint8_t> pair_active_;
  // Particle–wall candidates, ascending (wall, i).
  struct WallPair {
    std::uint32_t wall, i;
  };
  std::vector<WallPair> wall_pairs_;
  std::vector<Vec3> wall_spring_;
  std::vector<std::uint8_t> wall_counted_;  // kOverlapCounted per wall pair
  // CSR, set at each build: particle -> its half-loads, bonds ascending, then pairs ascending,
  // then walls ascending (the fixed order of each particle's sum).
  std::vector<std::uint32_t> inc_start_, inc_;
  // Walls.
  std::vector<CpuWall> walls_;
  std::vector<Vec3> wall_point_build_, wall_force_;
  // Contact constants: particle–particle [mi * nm + mj], particle–wall [w * nm + mi].
  std::vector<ContactParams> pp_params_, pw_params_;
  std::size_t n_materials_ = 0;
  LawRules rules_;                   // resolved once in Create
  std::vector<OverlapTally> tally_;  // one per thread of the team
  double overlap_first_time_ = -1.0;
  bool bond_state_changed_ = false;  // a bond changed state: rebuild (it may unblock a pair)
  std::vector<std::uint8_t> block_changed_;  // per kBondBlock bonds: a state changed this step
  Vec3 gravity_;
  Vec3 domain_min_, domain_max_;
  // Δt used for history increments: 0 during the evaluation at t = 0 (Create), Δt after.
  double history_dt_ = 0.0;
  double dt_ = 0.0, skin_ = 0.0, time_ = 0.0, r_max_ = 0.0;
  std::uint64_t steps_ = 0;
  std::uint32_t rebuilds_ = 0;
  int threads_ = 1;
  CellGrid grid_;
  // The SIMD load kernels (kernels.cc), chosen once in Create for isa_.
  friend struct CpuKernels;
  static constexpr std::size_t kBondBlock = 8;    // bonds per bond-kernel call (8 = one D8)
  static constexpr std::size_t kPairChunk = 128;  // listed (wall) pairs per contact-kernel call
  static constexpr std::size_t kPairPack = 8;     // pair_slots_ granularity (one D8)
  static constexpr std::size_t kSumBlock = 64;    // particles per sum-kernel call (even)
  CpuKernelIsa isa_ = CpuKernelIsa::kBaseline;
  bool (*bond_kernel_)(CpuSystem&, std::size_t block) = nullptr;  // true: a state changed
  void (*pair_kernel_)(CpuSystem&, std::size_t chunk, OverlapTally*) = nullptr;
  void (*wall_kernel_)(CpuSystem&, std::size_t chunk, OverlapTally*) = nullptr;
  // Sums of particles 2 q0 .. 2 q1 − 1 (LoadsInRegion): f_ and m_.
  void (*sum_kernel_)(CpuSystem&, std::size_t q0, std::size_t q1) = nullptr;
  void SelectKernels();
};

}  // namespace bpmcal
