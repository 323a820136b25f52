// Device-side layout of a CUDA batch: many independent scenes ("members"), one thread block
// each (batch_kernel.cu), or one large scene run by the whole grid (large-scene mode). Plain
// structs shared by the host code (batch.cc) and the kernel; no CUDA headers, so the host side
// compiles with the C++ compiler.
//
// Every array of every member is concatenated into one device allocation per quantity; a
// member's MemberDesc holds its offsets. A block touches only its own member's ranges, and no
// computation reads an offset, so a member's bits do not depend on the batch it runs in.
//
// Per-member layout mirrors the CPU backend (backend/cpu/system.h): structure of arrays, one
// slot per interaction half, particles gather their slots in the CPU's fixed order (bonds by
// bond index, then pairs ascending (i, j), then walls ascending). Pairs' loads are kept per
// side (f_i, f_j, m_i, m_j) so a separated pair adds +0 on both sides exactly as the CPU's
// zeroed slots do.
#pragma once

#include <cstdint>

#include "solver/model/bond.h"
#include "solver/model/contact.h"
#include "solver/model/law_rules.h"
#include "solver/model/vec3.h"

namespace bpmcal::cuda {

inline constexpr int kMaxWalls = 8;        // walls per member (a compaction has 2)
inline constexpr int kBlockThreads = 256;  // threads per member (one block)

struct DevWall {
  std::uint32_t kind = 0;  // SpecWall::Kind: 0 plane, 1 vertical cylinder
  std::uint32_t material = 0;
  Vec3 point;     // plane: point at t = 0; cylinder: a point on the axis [m]
  Vec3 normal;    // plane: unit normal towards the particles
  Vec3 velocity;  // plane: translation velocity [m/s]
  double radius = 0.0;
};

inline constexpr int kMaxWatches = 4;  // wall-force watches per member

// Fires after a step where sign × wall_force[wall][axis] >= threshold [N] (the Backend seam's
// WallForceWatch, same expression): the device-side stop conditions, checked every step, so a
// member stops on the very step the CPU would.
struct DevWatch {
  std::uint32_t wall = 0;
  std::int32_t axis = 2;  // 0, 1, 2 = x, y, z
  double sign = 1.0;
  double threshold = 0.0;
};

// Immutable description of one member (read once per launch into shared memory).
struct MemberDesc {
  std::uint32_t n = 0, nb = 0, nw = 0, nm = 0;  // particles, bonds, walls, materials
  std::uint32_t pair_cap = 0;                   // capacity of each pair buffer
  std::uint32_t nbr_cap = 0;                    // neighbour entries per particle
  std::uint32_t n_watches = 0;
  BondedContactRule bonded_contact = BondedContactRule::kAfterYield;
  WallSideRule wall_side = WallSideRule::kOneSided;
  std::uint32_t use_shared = 0;  // particle state held in shared memory
  // Offsets into the concatenated arrays.
  std::uint64_t po = 0;    // particles: x, v, w, f, m, x_build, radius, ... (n each)
  std::uint64_t bo = 0;    // bonds (nb each); bond_of / bond incidence: 2 bo (2 nb each)
  std::uint64_t po1 = 0;   // CSR starts (n + 1 each): po + member index
  std::uint64_t pco = 0;   // pairs (pair_cap each, two buffers: 2 pco)
  std::uint64_t nbro = 0;  // neighbour entries (n nbr_cap each)
  std::uint64_t wpo = 0;   // wall pairs (nw n each, index w n + i)
  std::uint64_t ppo = 0;   // particle–particle params (nm nm each)
  std::uint64_t pwo = 0;   // particle–wall params (nw nm each, index w nm + material)
  double dt = 0.0, skin = 0.0, cutoff = 0.0;  // Δt [s], skin [m], 2 r_max + skin [m]
  double overlap_warning_ratio = 0.5;
  Vec3 gravity, domain_min, domain_max;
  BondParams bond;
  DevWall walls[kMaxWalls];
};

// Member status codes (MemberState::status).
enum : std::int32_t {
  kMemberRunning = 0,
  kMemberWatch = 1,     // a watch fired on the last step (fired_watch)
  kMemberDiverged = 2,  // bad_particle holds the particle, bad_cause 1 non-finite, 2 domain
  kMemberOverflow = 3,  // a neighbour list ran out of room (overflow_what)
};

// Mutable per-member state, in global memory, read back every launch.
struct MemberState {
  std::uint64_t steps = 0;
  std::uint32_t rebuilds = 0;
  std::uint32_t cur = 0;     // which pair buffer is live
  std::uint32_t npairs = 0;  // pairs in the live buffer
  std::int32_t status = kMemberRunning;
  std::int32_t fired_watch = -1;
  std::int32_t bad_cause = 0;
  std::int64_t bad_particle = -1;
  std::uint32_t overflow_what = 0;  // 1 neighbours per particle, 2 pairs
  std::uint32_t bond_state_changed = 0;
  double overlap_max_ratio = 0.0;
  std::uint64_t overlap_contacts = 0;
  double overlap_first_time = -1.0;
  Vec3 wall_force[kMaxWalls];
  Vec3 wall_point_build[kMaxWalls];
  std::uint32_t wall_list_count[kMaxWalls];
};

// A team's shared scalars (batch mode: one per block in shared memory; large-scene mode: one in
// global memory for the whole grid). Maxima of non-negative doubles are kept as their bit
// patterns (ordered as integers); the bounding-box keys are order-preserving encodings of
// signed doubles (min kept as the max of the complemented key), so every reduction is an
// integer max, min, or, or add: order-free, no float atomics. max_disp2_bits and bad are kept
// per step parity: the next step's kick–drift writes one slot while the last reads finish.
struct TeamVars {
  unsigned long long max_disp2_bits[2];
  unsigned long long overlap_max_bits;
  unsigned long long overlap_new;
  unsigned long long box_lo_key[3], box_hi_key[3];  // rebuild's bounding box (large scene)
  int bad[2];                                       // lowest bad particle, INT_MAX if none
  unsigned int changed;
  unsigned int overflow;
};

// Device pointers of the concatenated arrays (one set per batch).
struct BatchArrays {
  const MemberDesc* desc = nullptr;
  MemberState* state = nullptr;
  const std::uint64_t* target_step = nullptr;  // per member: run until steps == target
  const DevWatch* watches = nullptr;           // kMaxWatches per member
  // Particles.
  Vec3 *x = nullptr, *v = nullptr, *w = nullptr, *f = nullptr, *m = nullptr, *x_build = nullptr;
  const double *radius = nullptr, *mass = nullptr, *inv_mass = nullptr, *inv_inertia = nullptr;
  const std::uint32_t* material = nullptr;
  const std::uint8_t* motion = nullptr;  // ParticleMotionFlags (physics.md §2.6)
  const Vec3 *prescribed_v = nullptr, *prescribed_w = nullptr;
  const Vec3 *external_f = nullptr, *external_m = nullptr;
  // Bonds.
  const std::uint32_t *bond_i = nullptr, *bond_j = nullptr;
  const BondShape* bond_shape = nullptr;
  BondHistory* bond_history = nullptr;
  double* bond_stress = nullptr;
  Vec3 *bond_f = nullptr, *bond_mi = nullptr, *bond_mj = nullptr;  // loads on i; on j: −f, mj
  // bond_of CSR (partner ascending): entries bof_partner/bof_bond[2 bo + e],
  // e in [bof_start[po1 + i], bof_start[po1 + i + 1]). Bond incidence (bond index ascending):
  // binc[2 bo + e] = 2 b (i side) or 2 b + 1 (j side), same starts binc_start.
  const std::uint32_t *bof_start = nullptr, *bof_partner = nullptr, *bof_bond = nullptr;
  const std::uint32_t *binc_start = nullptr, *binc = nullptr;
  // Pairs, two buffers (cur, 1 − cur) at 2 pco + buffer pair_cap.
  std::uint32_t *pair_i = nullptr, *pair_j = nullptr;
  std::int32_t* pair_bond = nullptr;
  Vec3* pair_spring = nullptr;
  std::uint8_t* pair_flags = nullptr;
  Vec3 *pair_fi = nullptr, *pair_fj = nullptr, *pair_mi = nullptr, *pair_mj = nullptr;  // pco
  // Neighbours per particle (rebuild scratch + gather list): nbr_count[po + i], entries at
  // nbro + i nbr_cap: partner, then (after the build) the pair slot 2 k or 2 k + 1.
  std::uint32_t *nbr_count = nullptr, *nbr_own = nullptr, *nbr_base = nullptr;
  std::uint32_t *nbr_partner = nullptr, *nbr_slot = nullptr;
  std::int32_t* nbr_bond = nullptr;
  // Wall pairs (index wpo + w n + i).
  std::uint8_t *wall_listed = nullptr, *wall_counted = nullptr;
  std::uint32_t* wall_list = nullptr;  // listed particles of wall w, ascending, at wpo + w n
  Vec3 *wall_spring = nullptr, *wall_f = nullptr, *wall_m = nullptr;
  // Parameter tables.
  const ContactParams *pp = nullptr, *pw = nullptr;
  // Large-scene mode only (null in batch mode): the rebuild's cell grid (particle i's cell,
  // particles per cell, cell starts (cell_cap + 1), particles sorted by cell), the grid team's
  // scalars and its scan scratch (one entry per grid block + 1).
  std::uint32_t *cell_of = nullptr, *cell_count = nullptr, *cell_start = nullptr;
  std::uint32_t* cell_sorted = nullptr;
  std::uint32_t cell_cap = 0;
  TeamVars* grid_vars = nullptr;
  std::uint32_t* grid_scratch = nullptr;
};

// Shared memory a particle's state (x, v, ω, F, M) takes when a member holds it there [B].
inline constexpr std::uint64_t kSharedBytesPerParticle = 5 * sizeof(Vec3);

// Device bytes per particle, bond, pair slot and wall pair (batch.cc's accounting; the kernel's
// arrays above, counted once). nbr_cap neighbour entries per particle are extra.
inline constexpr std::uint64_t kBytesPerParticle =
    6 * 24 + 4 * 8 + 4 + 1 + 4 * 24 + 4 * 4 + 2 * 4 + 2 * 4;
inline constexpr std::uint64_t kBytesPerNeighbor = 4 + 4 + 4;
inline constexpr std::uint64_t kBytesPerBond =
    2 * 4 + sizeof(BondShape) + sizeof(BondHistory) + 8 + 3 * 24 + 2 * (4 + 4 + 4);
inline constexpr std::uint64_t kBytesPerPair = 2 * (4 + 4 + 4 + 24 + 1) + 4 * 24;
inline constexpr std::uint64_t kBytesPerWallPair = 2 + 4 + 3 * 24;
// Large-scene mode, extra: per particle (cell_of, cell_sorted), per cell (count, start) and per
// grid block (scan scratch).
inline constexpr std::uint64_t kLargeBytesPerParticle = 4 + 4;
inline constexpr std::uint64_t kLargeBytesPerCell = 4 + 4;
inline constexpr std::uint64_t kLargeBytesPerBlock = 4;

}  // namespace bpmcal::cuda
