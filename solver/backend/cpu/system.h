// The CPU backend: a scene's state in flat arrays, neighbour lists, and the explicit step.
//
// Layout: structure of arrays (one std::vector per quantity, Vec3 = 3 packed doubles), so a
// CUDA backend can copy each array to the device unchanged. No allocation per step: buffers
// grow only at a neighbour rebuild.
//
// Determinism: every interaction (bond, particle pair, particle–wall pair) writes its loads
// into its own slots; each particle then sums its slots in a fixed order (a CSR incidence
// list: bonds ascending, then pairs ascending (i, j), then walls ascending). No atomics, no
// thread-order-dependent sums, so any OpenMP thread count gives the same bits.
//
// Integration (physics.md §2.3): symplectic (semi-implicit) Euler, i.e. leapfrog in kick-drift
// form with velocities at half steps: v ← v + (F/m + g) Δt, x ← x + v Δt, ω ← ω + (M/I) Δt,
// where F, M were evaluated at the current x with the current (half-step) v and ω. Spheres, so
// I is isotropic (I = 0.4 m r²) and no orientation is needed. After each drift the loads are
// evaluated at the new positions, so positions, velocities, forces and wall forces read after
// Step() belong to the same instant.
//
// Thread safety: a CpuSystem is used by one thread at a time (it spawns its own OpenMP team).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/scene.pb.h"
#include "common/formats/scene_laws.h"
#include "solver/model/bond.h"
#include "solver/model/contact.h"
#include "solver/model/vec3.h"
#include "solver/structure/cell_grid.h"

namespace bpmcal {

struct CpuWall {
  enum Kind : std::uint8_t { kPlane = 0, kCylinder = 1 };
  Kind kind = kPlane;
  std::string name;
  Vec3 point;           // plane: a point at t = 0 [m]; cylinder: a point on the axis (x, y used)
  Vec3 normal;          // plane: unit normal towards the particles
  Vec3 velocity;        // plane: translation velocity [m/s]
  double radius = 0.0;  // cylinder radius [m]
  std::uint32_t material = 0;
};

// Contacts outside Hertz's small-strain regime (physics.md §2.4): a contact "episode" (from
// touch to separation) counts once when its overlap first exceeds ratio × r_min
// (r_min = min(r_i, r_j); r_i for a wall).
struct OverlapReport {
  double threshold_ratio = 0.0;  // the ratio counted above [-]
  std::uint64_t contacts = 0;    // contact episodes that exceeded it
  double max_ratio = 0.0;        // largest ξ/r_min of any contact so far [-]
  double first_time_s = -1.0;    // model time of the first excess [s]; −1 if none
};

struct CpuSystemOptions {
  double time_step_s = 0.0;     // Δt > 0
  double skin_m = 0.0;          // Verlet skin s > 0 [m]
  int threads = 0;              // 0 = omp_get_max_threads()
  Vec3 domain_min, domain_max;  // a particle centre outside this box is a divergence
};

// Mechanical energies of the current state [J] (CpuSystem::Energies, backend/cpu/energy.cc).
struct SystemEnergies {
  double kinetic = 0.0;  // sum of m v^2 / 2 + I w^2 / 2 (v, w as the integrator holds them)
  double contact = 0.0;  // Hertz normal (8/15) E* sqrt(r*) xi^2.5 + Mindlin k_t |xi_t|^2 / 2
  double bond = 0.0;     // recoverable bond strain energy (normal, shear, twist, bending)
  double elastic() const { return contact + bond; }
};

// One particle-wall contact at the current state (CpuSystem::WallContacts).
struct WallContactLoad {
  std::uint32_t particle = 0;
  Vec3 normal;  // unit, from the wall towards the particle
  Vec3 force;   // total contact force on the particle [N] (normal + tangential)
};

class CpuSystem {
 public:
  // Builds the state of a prepared scene (explicit particles and bonds; bond radius and L0
  // already resolved or resolved here from the scene defaults). The scene must have passed
  // ValidateSpec; INVALID_ARGUMENT otherwise where detected. Computes the loads at t = 0
  // without advancing any history (physics.md §2.3): after k steps every tangential spring and
  // bond shear/twist/bending history holds exactly k increments. The law switches are resolved
  // from the scene by ResolveLawRules.
  static absl::StatusOr<std::unique_ptr<CpuSystem>> Create(const v1::Scene& scene,
                                                           const CpuSystemOptions& options);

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
  std::uint32_t rebuilds() const { return rebuilds_; }
  std::size_t particle_count() const { return x_.size(); }
  std::size_t bond_count() const { return bond_i_.size(); }

  const std::vector<Vec3>& positions() const { return x_; }
  const std::vector<Vec3>& velocities() const { return v_; }
  const std::vector<Vec3>& spins() const { return w_; }
  const std::vector<Vec3>& forces() const { return f_; }   // at the current state [N]
  const std::vector<Vec3>& moments() const { return m_; }  // [N m]
  const std::vector<double>& radii() const { return radius_; }
  const std::vector<std::uint32_t>& agglomerates() const { return agglomerate_; }
  const std::vector<std::uint32_t>& bond_i() const { return bond_i_; }
  const std::vector<std::uint32_t>& bond_j() const { return bond_j_; }
  // State of bond b (kBondIntact ... kBondRemoved).
  std::uint8_t bond_state(std::size_t b) const { return static_cast<std::uint8_t>(bond_.state[b]); }
  const std::vector<double>& bond_stress() const { return bond_stress_; }  // σ [Pa], tension +

  std::size_t wall_count() const { return walls_.size(); }
  const CpuWall& wall(std::size_t w) const { return walls_[w]; }
  // Current position of a plane's reference point (moves with its velocity) [m].
  Vec3 WallPoint(std::size_t w) const { return walls_[w].point + time_ * walls_[w].velocity; }
  // Total force the particles exert on wall w at the current state [N].
  Vec3 wall_force(std::size_t w) const { return wall_force_[w]; }
  // The touching contacts of wall w as evaluated at the current state, ascending particle
  // (backend/cpu/wall_contacts.cc; O(wall candidates), serial; for tests and diagnostics).
  std::vector<WallContactLoad> WallContacts(std::size_t w) const;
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
  // Bonds 4 block .. 4 block + 3 (SIMD). Returns true if a bond's state changed.
  bool ComputeBondBlock(std::size_t block);
  // True if bond b currently suppresses the contact of its pair (bonded_contact mode).
  bool ContactBlocked(std::int32_t bond) const;
  // `tally` is the calling thread's large-overlap tally.
  struct alignas(64) OverlapTally {
    double max_ratio = 0.0;
    std::uint64_t contacts = 0;
  };
  void ComputePair(std::size_t k, OverlapTally* tally);
  void ComputeWallPair(std::size_t k, OverlapTally* tally);
  double WallOverlap(std::size_t w, std::size_t i, Vec3* normal) const;

  // Particles.
  std::vector<Vec3> x_, v_, w_, f_, m_, x_build_;
  std::vector<double> radius_, mass_, inv_mass_, inv_inertia_;
  std::vector<std::uint32_t> material_, agglomerate_;
  // Bonds.
  std::vector<std::uint32_t> bond_i_, bond_j_;
  // Bond constants and history in structure-of-arrays form, padded to a multiple of 4 with
  // removed dummy bonds (i = j = 0) so the kernel runs on whole 4-wide packs.
  struct BondArrays {
    std::vector<double> l0, inv_l0, ea, k_t, k_tw, k_be, c_n, c_t;  // BondShapeT fields
    std::vector<double> shear_x, shear_y, shear_z, twist, bend_x, bend_y, bend_z;
    std::vector<double> axis_x, axis_y, axis_z, state, plastic;  // BondHistoryT fields
    void Resize(std::size_t n);
  };
  BondArrays bond_;
  std::size_t bond_slots_ = 0;  // padded bond count: pair slots start at 2 bond_slots_
  std::vector<std::uint32_t> bond_pi_, bond_pj_;  // padded copies of bond_i_, bond_j_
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
  std::vector<Vec3> pair_spring_;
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
  // Load slots: interaction k owns half-loads 2k (on its i) and 2k + 1 (on its j); bonds
  // first, then pairs, then wall pairs (whose j half is unused).
  std::vector<Vec3> slot_f_, slot_m_;
  std::vector<std::uint32_t> inc_start_, inc_;  // CSR: particle -> its half-load slots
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
  std::vector<std::uint8_t> block_changed_;  // per 4-bond block: a state changed this step
  Vec3 gravity_;
  Vec3 domain_min_, domain_max_;
  // Δt used for history increments: 0 during the evaluation at t = 0 (Create), Δt after.
  double history_dt_ = 0.0;
  double dt_ = 0.0, skin_ = 0.0, time_ = 0.0, r_max_ = 0.0;
  std::uint64_t steps_ = 0;
  std::uint32_t rebuilds_ = 0;
  int threads_ = 1;
  CellGrid grid_;
};

}  // namespace bpmcal
