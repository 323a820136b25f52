// The seam between scenario/ (protocols, stop rules, outputs) and a backend (CPU today, CUDA
// next): scenario/ drives a Backend and never sees a backend's state or the proto.
//
// The step loop contract, designed so that a GPU backend runs many steps without a host round
// trip:
// - Advance(request) runs up to request.max_steps steps in one call. The only per-step checks
//   are the ones a device can do by itself: divergence (non-finite state, a centre outside the
//   domain) and the request's WallForceWatch conditions. It returns after the first step on
//   which either happened, or after max_steps. Everything else scenario/ needs (bond
//   statistics, snapshots, state samples, curve points with energies, time- and
//   displacement-based stop rules) is scheduled by step number, known in advance: scenario/
//   asks for exactly the steps up to the next one, so the backend is read only at those steps.
//   A GPU implementation runs the K steps as one graph or persistent kernel and copies a small
//   status (steps done, watch fired, divergence) back once per call.
// - Reads (Energies, BondStatistics, Particles, Bonds, Contacts, ...) describe the state after
//   the last completed step. They may cost a device-to-host copy; call them only at the steps
//   that need them. Views they return stay valid until the next Advance or read of the same kind.
// - Time: t = steps × Δt (no accumulated rounding).
//
// Batches: a BatchBackend holds many independent scenes (different parameters or seeds) and
// advances them together; member(k) is the SceneReader of one of them, with exactly the reads
// of a lone Backend, and each member takes its own AdvanceRequest, so each stops on its own
// rules. A member's results must not depend on the batch it runs in (the same bits as alone).
// scenario/'s run driver is resumable (solver/scenario/driver.h, observer.h), so one loop drives
// N members (RunSimulationBatch, solver/scenario/batch.h; the CPU reference batch runs its
// members one after the other).
//
// Thread safety: a Backend (or BatchBackend) is used by one thread at a time. No exception
// escapes; errors are absl::Status or the AdvanceResult.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "solver/model/system_spec.h"
#include "solver/model/vec3.h"

namespace bpmcal {

// Fires after a step where sign × wall_force(wall)[axis] >= threshold [N] (axis 0, 1, 2 = x,
// y, z; sign ±1). For a strict "> F" pass std::nextafter(F, +inf) (exactly equivalent for
// doubles).
struct WallForceWatch {
  std::uint32_t wall = 0;
  int axis = 2;
  double sign = 1.0;
  double threshold = 0.0;
};

struct AdvanceRequest {
  std::uint64_t max_steps = 0;  // 0: do nothing (a batch member that is done or waiting)
  std::vector<WallForceWatch> watches;
};

struct AdvanceResult {
  std::uint64_t steps_done = 0;  // steps completed by this call
  int fired_watch = -1;          // index into request.watches of the lowest watch that fired
  // Divergence: the lowest-numbered particle whose state became non-finite or left the domain
  // on the last step done (-1: none); `cause` says which and where. The state is then invalid.
  std::int64_t diverged_particle = -1;
  std::string cause;
};

// Large-overlap tally (physics.md §2.4): a contact episode (touch to separation) counts once
// when its overlap first exceeds threshold_ratio × r_min (r_min = min(r_i, r_j); r_i for a wall).
struct OverlapReport {
  double threshold_ratio = 0.0;  // [-]
  std::uint64_t contacts = 0;    // contact episodes that exceeded it
  double max_ratio = 0.0;        // largest ξ/r_min of any contact so far [-]
  double first_time_s = -1.0;    // model time of the first excess [s]; −1 if none
};

// Mechanical energies of the current state [J].
struct SystemEnergies {
  double kinetic = 0.0;  // Σ m v²/2 + I ω²/2 (v, ω as the integrator holds them)
  double contact = 0.0;  // Hertz normal (8/15) E* sqrt(r*) ξ^2.5 + Mindlin k_t |ξ_t|²/2
  double bond = 0.0;     // recoverable bond strain energy (normal, shear, twist, bending)
  double elastic() const { return contact + bond; }
};

// Bond counts per state and a histogram of the normal stress σ = F_nb/A of the bonds not
// removed, over bins [edges[k], edges[k+1]) (values below the first edge count in bin 0,
// above the last in the last bin).
struct BondStatistics {
  std::uint32_t count[4] = {0, 0, 0, 0};  // indexed by BondState (kBondIntact ... kBondRemoved)
  std::vector<std::uint32_t> histogram;   // edges.size() − 1 bins
};

// Host views of the particles [SI]. Vec3 is 3 packed doubles.
struct ParticleView {
  std::size_t count = 0;
  const Vec3* position = nullptr;
  const Vec3* velocity = nullptr;  // as the integrator holds it: at t − Δt/2 (kick–drift)
  const Vec3* spin = nullptr;      // at t − Δt/2
  const Vec3* force = nullptr;     // total load at t [N] (external load included)
  const Vec3* moment = nullptr;    // [N m]
  const double* radius = nullptr;
  const std::uint32_t* agglomerate = nullptr;
  const std::uint8_t* motion = nullptr;  // ParticleMotionFlags
  const double* inv_mass = nullptr;      // [1/kg]
  const double* inv_inertia = nullptr;   // [1/(kg m²)]
};

// One bond's state and loads at t. Loads on i; on j: force −force_i, moment moment_j.
struct BondRecord {
  std::uint32_t i = 0, j = 0;
  std::uint8_t state = 0;         // BondState
  Vec3 force_i;                   // [N]
  Vec3 moment_i, moment_j;        // [N m]
  double normal_strain = 0.0;     // (|x_i − x_j| − L0)/L0 [-], tension +
  double normal_stress_pa = 0.0;  // σ = F_nb/A [Pa], tension +
};

// One touching contact at t (particle–particle or particle–wall). Loads on particle i.
struct ContactRecord {
  std::uint32_t i = 0;
  std::int32_t j = -1;     // the other particle, or -1 for a wall contact
  std::int32_t wall = -1;  // the wall, or -1 for a particle pair
  Vec3 normal;             // unit normal pointing at i
  double overlap_m = 0.0;  // ξ_n [m]
  Vec3 normal_force;       // (F·n) n on i [N]
  Vec3 tangential_force;   // F − (F·n) n on i [N]
  Vec3 moment_i;           // [N m]
};

// The read side of one scene (a lone Backend, or one member of a BatchBackend).
class SceneReader {
 public:
  virtual ~SceneReader() = default;

  virtual std::uint64_t steps() const = 0;
  virtual double time() const = 0;       // steps × Δt [s]
  virtual double time_step() const = 0;  // Δt [s]
  virtual std::size_t particle_count() const = 0;
  virtual std::size_t bond_count() const = 0;
  virtual std::size_t wall_count() const = 0;
  // The wall as specified (name, kind, normal, ...), and its reference point at time() [m].
  virtual const SpecWall& wall(std::size_t w) const = 0;
  virtual Vec3 WallPoint(std::size_t w) const = 0;
  // Total force the particles exert on wall w at time() [N] (the reaction on the wall: a piston
  // pressing down on the particles reads +z).
  virtual Vec3 wall_force(std::size_t w) const = 0;
  virtual const LawRules& rules() const = 0;
  virtual Vec3 gravity() const = 0;            // [m/s²]
  virtual std::uint32_t rebuilds() const = 0;  // neighbour-list rebuilds so far
  virtual OverlapReport overlap_report() const = 0;
  // "cpu", "cuda", ...; and the device in words ("cpu x4 threads", the GPU's name).
  virtual std::string backend_name() const = 0;
  virtual std::string device() const = 0;
  virtual int threads() const = 0;  // host threads used (1 for a GPU backend)

  virtual SystemEnergies Energies() const = 0;
  virtual BondStatistics BondStats(const std::vector<double>& edges) const = 0;
  virtual ParticleView Particles() const = 0;
  // Every bond (removed ones too, with zero loads), in bond order; `out` is overwritten.
  virtual void ReadBonds(std::vector<BondRecord>* out) const = 0;
  // Every touching contact, particle pairs ascending (i, j), then wall contacts ascending
  // (wall, i); `out` is overwritten.
  virtual void ReadContacts(std::vector<ContactRecord>* out) const = 0;
};

class Backend : public SceneReader {
 public:
  virtual AdvanceResult Advance(const AdvanceRequest& request) = 0;
};

// Many independent scenes advanced together. Each member stops on its own: a request with
// max_steps = 0 leaves that member as it is.
class BatchBackend {
 public:
  virtual ~BatchBackend() = default;
  virtual std::size_t size() const = 0;
  virtual SceneReader& member(std::size_t k) = 0;
  // requests.size() == results.size() == size().
  virtual void Advance(absl::Span<const AdvanceRequest> requests,
                       absl::Span<AdvanceResult> results) = 0;
};

// GPU: how the CUDA backend lays a lone scene on the device (docs/gpu.md). kBatch: one thread
// block (the batch mode's member); kLargeScene: the whole device (one cooperatively launched
// grid); kAuto: kBatch when the scene's particle state fits one block's shared memory (about
// 1,920 particles on an H100), else kLargeScene. The bits do not depend on the mode.
enum class GpuMode { kAuto, kBatch, kLargeScene };

struct BackendOptions {
  int threads =
      0;           // CPU: OpenMP team size (0 = omp_get_max_threads()); results do not depend on it
  int device = 0;  // GPU: device ordinal
  GpuMode gpu_mode = GpuMode::kAuto;  // GPU: lone-scene layout (CreateCudaBackend)
};

// Creates the CPU backend for `spec` (which must satisfy SystemSpec's invariants and have
// time_step_s, skin_m > 0; INVALID_ARGUMENT otherwise). The loads at t = 0 are computed without
// advancing any history (physics.md §2.3). (solver/backend/cpu/cpu_backend.cc)
absl::StatusOr<std::unique_ptr<Backend>> CreateCpuBackend(const SystemSpec& spec,
                                                          const BackendOptions& options);

}  // namespace bpmcal
