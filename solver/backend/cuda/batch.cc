#include "solver/backend/cuda/batch.h"

#include <cuda_runtime.h>

#include <algorithm>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "solver/backend/cuda/batch_kernel.h"
#include "solver/backend/cuda/large_plan.h"

namespace bpmcal::cuda {
namespace {

absl::Status CudaError(cudaError_t e, const char* what) {
  return absl::InternalError(absl::StrCat("CUDA ", what, ": ", cudaGetErrorString(e)));
}

#define BPMCAL_CUDA_RETURN(expr, what)                 \
  do {                                                 \
    const cudaError_t e_ = (expr);                     \
    if (e_ != cudaSuccess) return CudaError(e_, what); \
  } while (0)

std::uint32_t PairCap(const SystemSpec& m, const BatchOptions& o) {
  return std::max<std::uint32_t>(
      64, o.pairs_per_particle * static_cast<std::uint32_t>(m.particle_count()));
}

// SystemSpec's invariants are ResolveScene's job; this checks what the device code indexes with.
absl::Status CheckMember(std::size_t k, const SystemSpec& m) {
  const std::size_t n = m.particle_count(), nb = m.bond_count(), nw = m.walls.size();
  const std::size_t nm = m.material_count();
  auto bad = [&](const std::string& what) {
    return absl::InvalidArgumentError(absl::StrCat("batch member ", k, ": ", what));
  };
  const ParticleArrays& p = m.particles;
  if (n == 0) return bad("no particles");
  if (n > (1u << 30)) return bad("too many particles for one block");
  for (std::size_t len :
       {p.velocity.size(), p.spin.size(), p.radius.size(), p.mass.size(), p.inv_mass.size(),
        p.inv_inertia.size(), p.material.size(), p.motion.size(), p.prescribed_velocity.size(),
        p.prescribed_spin.size(), p.external_force.size(), p.external_moment.size()}) {
    if (len != n) return bad("particle arrays of different lengths");
  }
  if (m.bonds.j.size() != nb || m.bonds.shape.size() != nb || m.bonds.axis0.size() != nb) {
    return bad("bond arrays of different lengths");
  }
  if (nw > static_cast<std::size_t>(kMaxWalls)) {
    return bad(absl::StrCat(nw, " walls, at most ", kMaxWalls));
  }
  if (nm == 0 || m.pp_params.size() != nm * nm || m.pw_params.size() != nw * nm) {
    return bad("contact parameter tables do not match the materials and walls");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (p.material[i] >= nm) return bad(absl::StrCat("particle ", i, ": no such material"));
  }
  for (std::size_t b = 0; b < nb; ++b) {
    if (m.bonds.i[b] >= n || m.bonds.j[b] >= n || m.bonds.i[b] == m.bonds.j[b]) {
      return bad(absl::StrCat("bond ", b, ": bad particle index"));
    }
  }
  if (!(m.time_step_s > 0.0) || !(m.skin_m > 0.0)) return bad("time step and skin must be > 0");
  return absl::OkStatus();
}

}  // namespace

// Device arrays of a batch, freed together.
struct CudaBatch::Buffers {
  std::vector<void*> owned;
  BatchArrays a;
  MemberDesc* desc = nullptr;
  MemberState* state = nullptr;
  std::uint64_t* target = nullptr;
  DevWatch* watches = nullptr;
  cudaStream_t stream = nullptr;
  ~Buffers() {
    for (void* p : owned) cudaFree(p);
    if (stream) cudaStreamDestroy(stream);
  }
  template <class T>
  absl::Status Alloc(T** out, std::uint64_t count) {
    void* p = nullptr;
    const cudaError_t e = cudaMalloc(&p, sizeof(T) * std::max<std::uint64_t>(count, 1));
    if (e != cudaSuccess) return CudaError(e, "cudaMalloc");
    owned.push_back(p);
    *out = static_cast<T*>(p);
    return cudaMemset(p, 0, sizeof(T) * std::max<std::uint64_t>(count, 1)) == cudaSuccess
               ? absl::OkStatus()
               : absl::InternalError("CUDA cudaMemset failed");
  }
  template <class T>
  absl::Status Upload(T** out, const std::vector<T>& host) {
    if (auto st = Alloc(out, host.size()); !st.ok()) return st;
    if (host.empty()) return absl::OkStatus();
    BPMCAL_CUDA_RETURN(
        cudaMemcpy(*out, host.data(), sizeof(T) * host.size(), cudaMemcpyHostToDevice), "upload");
    return absl::OkStatus();
  }
};

absl::StatusOr<DeviceInfo> QueryDevice(int device) {
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess || count == 0) {
    return absl::UnavailableError("no CUDA device (no driver or no GPU)");
  }
  if (device < 0 || device >= count) {
    return absl::InvalidArgumentError(
        absl::StrCat("CUDA device ", device, " does not exist (", count, " present)"));
  }
  cudaDeviceProp prop{};
  BPMCAL_CUDA_RETURN(cudaGetDeviceProperties(&prop, device), "cudaGetDeviceProperties");
  BPMCAL_CUDA_RETURN(cudaSetDevice(device), "cudaSetDevice");
  std::size_t free_b = 0, total_b = 0;
  BPMCAL_CUDA_RETURN(cudaMemGetInfo(&free_b, &total_b), "cudaMemGetInfo");
  DeviceInfo info;
  info.name = prop.name;
  info.total_bytes = total_b;
  info.free_bytes = free_b;
  info.multiprocessors = prop.multiProcessorCount;
  return info;
}

std::uint64_t MemberDeviceBytes(const SystemSpec& m, const BatchOptions& o) {
  const std::uint64_t n = m.particle_count(), nb = m.bond_count(), nw = m.walls.size();
  const std::uint64_t nm = m.material_count();
  return n * (kBytesPerParticle + o.neighbors_per_particle * kBytesPerNeighbor) + 8 +
         nb * kBytesPerBond + PairCap(m, o) * kBytesPerPair + nw * n * kBytesPerWallPair +
         (nm * nm + nw * nm) * sizeof(ContactParams) + kMaxWatches * sizeof(DevWatch) +
         sizeof(MemberDesc) + sizeof(MemberState) + 8;
}

CudaBatch::~CudaBatch() {
  if (pinned_states_) cudaFreeHost(pinned_states_);
}

absl::StatusOr<std::unique_ptr<CudaBatch>> CudaBatch::Create(
    const std::vector<const SystemSpec*>& members, const BatchOptions& options) {
  if (members.empty()) return absl::InvalidArgumentError("empty batch");
  if (options.neighbors_per_particle == 0 || options.pairs_per_particle == 0) {
    return absl::InvalidArgumentError("neighbour and pair capacities must be > 0");
  }
  for (std::size_t k = 0; k < members.size(); ++k) {
    if (members[k] == nullptr) return absl::InvalidArgumentError("batch member is null");
    if (auto st = CheckMember(k, *members[k]); !st.ok()) return st;
  }
  if (options.large_scene && members.size() != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("large-scene mode runs one scene, not ", members.size()));
  }
  absl::StatusOr<DeviceInfo> info = QueryDevice(options.device);
  if (!info.ok()) return info.status();
  int grid_blocks = 0;
  if (options.large_scene) {
    grid_blocks = LargeGridBlocks(options.device, options.blocks_per_sm);
    if (grid_blocks <= 0) {
      return absl::UnavailableError(absl::StrCat(
          info->name, " cannot run the large-scene kernel (no cooperative launch support)"));
    }
  }

  // Memory accounting before any allocation: refuse what does not fit (5 % headroom).
  std::uint64_t bytes = 0, largest = 0;
  for (const SystemSpec* m : members) {
    std::uint64_t b = MemberDeviceBytes(*m, options);
    if (options.large_scene) b += LargeSceneExtraBytes(m->particle_count(), grid_blocks);
    bytes += b;
    largest = std::max(largest, b);
  }
  const std::uint64_t usable = info->free_bytes / 100 * 95;
  if (bytes > usable) {
    if (options.large_scene) {
      return absl::ResourceExhaustedError(absl::StrFormat(
          "large scene of %d particles, %d bonds needs %d bytes of device memory, %s has %d "
          "free (%d usable)",
          members[0]->particle_count(), members[0]->bond_count(), bytes, info->name,
          info->free_bytes, usable));
    }
    return absl::ResourceExhaustedError(absl::StrFormat(
        "batch of %d members needs %d bytes of device memory, %s has %d free (%d usable); the "
        "largest member takes %d bytes, so at most ~%d such members fit",
        members.size(), bytes, info->name, info->free_bytes, usable, largest,
        largest > 0 ? usable / largest : 0));
  }

  std::unique_ptr<CudaBatch> batch(new CudaBatch());
  batch->bytes_ = bytes;
  batch->buf_ = std::make_unique<Buffers>();
  Buffers& B = *batch->buf_;
  BPMCAL_CUDA_RETURN(cudaStreamCreateWithFlags(&B.stream, cudaStreamNonBlocking), "stream");
  const int max_shared = MaxSharedBytes(options.device);

  // Offsets and concatenated host arrays.
  std::vector<MemberDesc>& descs = batch->members_;
  descs.resize(members.size());
  ParticleArrays P;  // the members' particle arrays concatenated
  std::vector<std::uint32_t> bond_i, bond_j, bof_start, bof_partner, bof_bond, binc_start, binc;
  std::vector<BondShape> shapes;
  std::vector<BondHistory> history;
  std::vector<ContactParams> pp, pw;
  std::uint64_t po = 0, bo = 0, po1 = 0, pco = 0, nbro = 0, wpo = 0;
  int shared_bytes = 0;
  auto append = [](auto& to, const auto& from) { to.insert(to.end(), from.begin(), from.end()); };
  for (std::size_t k = 0; k < members.size(); ++k) {
    const SystemSpec& in = *members[k];
    MemberDesc& d = descs[k];
    const std::uint32_t n = static_cast<std::uint32_t>(in.particle_count());
    const std::uint32_t nb = static_cast<std::uint32_t>(in.bond_count());
    d.n = n;
    d.nb = nb;
    d.nw = static_cast<std::uint32_t>(in.walls.size());
    d.nm = static_cast<std::uint32_t>(in.material_count());
    d.pair_cap = PairCap(in, options);
    d.nbr_cap = options.neighbors_per_particle;
    d.bonded_contact = in.rules.bonded_contact;
    d.wall_side = in.rules.wall_contact;
    d.use_shared =
        !options.large_scene && options.shared_memory && SharedBytesFor(n) <= max_shared ? 1 : 0;
    if (d.use_shared) shared_bytes = std::max(shared_bytes, SharedBytesFor(n));
    d.po = po;
    d.bo = bo;
    d.po1 = po1;
    d.pco = pco;
    d.nbro = nbro;
    d.wpo = wpo;
    d.ppo = pp.size();
    d.pwo = pw.size();
    d.dt = in.time_step_s;
    d.skin = in.skin_m;
    double r_max = 0.0;
    for (double r : in.particles.radius) r_max = std::max(r_max, r);
    d.cutoff = 2.0 * r_max + in.skin_m;  // CpuSystem::Rebuild's cell-grid cutoff
    d.overlap_warning_ratio = in.rules.overlap_warning_ratio;
    d.gravity = in.gravity;
    d.domain_min = in.domain_min;
    d.domain_max = in.domain_max;
    d.bond = in.bond_params;
    for (std::size_t ww = 0; ww < in.walls.size(); ++ww) {
      const SpecWall& sw = in.walls[ww];
      DevWall& dw = d.walls[ww];
      dw.kind = sw.kind;
      dw.material = sw.material;
      dw.point = sw.point;
      dw.normal = sw.normal;
      dw.velocity = sw.kind == SpecWall::kPlane ? sw.velocity : Vec3{};
      dw.radius = sw.radius;
    }

    const ParticleArrays& ip = in.particles;
    append(P.position, ip.position);
    append(P.velocity, ip.velocity);
    append(P.spin, ip.spin);
    append(P.radius, ip.radius);
    append(P.mass, ip.mass);
    append(P.inv_mass, ip.inv_mass);
    append(P.inv_inertia, ip.inv_inertia);
    append(P.material, ip.material);
    append(P.motion, ip.motion);
    append(P.prescribed_velocity, ip.prescribed_velocity);
    append(P.prescribed_spin, ip.prescribed_spin);
    append(P.external_force, ip.external_force);
    append(P.external_moment, ip.external_moment);
    // Bonds, the bond_of CSR (partner ascending) and the incidence list (bond ascending), as
    // CpuSystem::Create and BuildIncidence order them.
    std::vector<std::uint32_t> degree(n + 1, 0);
    for (std::uint32_t b = 0; b < nb; ++b) {
      const std::uint32_t i = in.bonds.i[b], j = in.bonds.j[b];
      bond_i.push_back(i);
      bond_j.push_back(j);
      shapes.push_back(in.bonds.shape[b]);
      BondHistory h{};
      h.axis = in.bonds.axis0[b];
      history.push_back(h);
      ++degree[i + 1];
      ++degree[j + 1];
    }
    std::vector<std::uint32_t> start(n + 1, 0);
    for (std::uint32_t i = 0; i < n; ++i) start[i + 1] = start[i] + degree[i + 1];
    std::vector<std::pair<std::uint32_t, std::uint32_t>> of(2 * nb);
    std::vector<std::uint32_t> inc(2 * nb);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1), fill2 = fill;
    for (std::uint32_t b = 0; b < nb; ++b) {
      const std::uint32_t i = in.bonds.i[b], j = in.bonds.j[b];
      of[fill[i]++] = {j, b};
      of[fill[j]++] = {i, b};
      inc[fill2[i]++] = 2 * b;
      inc[fill2[j]++] = 2 * b + 1;
    }
    for (std::uint32_t i = 0; i < n; ++i) {
      std::sort(of.begin() + start[i], of.begin() + start[i + 1]);
    }
    append(bof_start, start);
    append(binc_start, start);
    for (const auto& e : of) {
      bof_partner.push_back(e.first);
      bof_bond.push_back(e.second);
    }
    append(binc, inc);
    append(pp, in.pp_params);
    append(pw, in.pw_params);

    po += n;
    bo += nb;
    po1 += n + 1;
    pco += d.pair_cap;
    nbro += static_cast<std::uint64_t>(n) * d.nbr_cap;
    wpo += static_cast<std::uint64_t>(d.nw) * n;
  }
  batch->shared_bytes_ = shared_bytes;
  batch->blocks_per_sm_ = options.blocks_per_sm;

  BatchArrays& a = B.a;
  auto up = [&](auto** out, const auto& host) { return B.Upload(out, host); };
  absl::Status st;
  Vec3 *dx = nullptr, *dv = nullptr, *dw = nullptr;
  double *drad = nullptr, *dmass = nullptr, *dinvm = nullptr, *dinvi = nullptr;
  std::uint32_t *dmat = nullptr, *dbi = nullptr, *dbj = nullptr, *dbs = nullptr, *dbp = nullptr,
                *dbb = nullptr, *dis = nullptr, *di = nullptr;
  BondShape* dshape = nullptr;
  BondHistory* dhist = nullptr;
  ContactParams *dpp = nullptr, *dpw = nullptr;
  std::uint8_t* dmotion = nullptr;
  Vec3 *dpv = nullptr, *dpw_ = nullptr, *dfe = nullptr, *dme = nullptr;
  for (absl::Status s : {up(&dx, P.position),
                         up(&dv, P.velocity),
                         up(&dw, P.spin),
                         up(&dmotion, P.motion),
                         up(&dpv, P.prescribed_velocity),
                         up(&dpw_, P.prescribed_spin),
                         up(&dfe, P.external_force),
                         up(&dme, P.external_moment),
                         B.Alloc(&a.f, po),
                         B.Alloc(&a.m, po),
                         B.Alloc(&a.x_build, po),
                         up(&drad, P.radius),
                         up(&dmass, P.mass),
                         up(&dinvm, P.inv_mass),
                         up(&dinvi, P.inv_inertia),
                         up(&dmat, P.material),
                         up(&dbi, bond_i),
                         up(&dbj, bond_j),
                         up(&dshape, shapes),
                         up(&dhist, history),
                         B.Alloc(&a.bond_stress, bo),
                         B.Alloc(&a.bond_f, bo),
                         B.Alloc(&a.bond_mi, bo),
                         B.Alloc(&a.bond_mj, bo),
                         up(&dbs, bof_start),
                         up(&dbp, bof_partner),
                         up(&dbb, bof_bond),
                         up(&dis, binc_start),
                         up(&di, binc),
                         B.Alloc(&a.pair_i, 2 * pco),
                         B.Alloc(&a.pair_j, 2 * pco),
                         B.Alloc(&a.pair_bond, 2 * pco),
                         B.Alloc(&a.pair_spring, 2 * pco),
                         B.Alloc(&a.pair_flags, 2 * pco),
                         B.Alloc(&a.pair_fi, pco),
                         B.Alloc(&a.pair_fj, pco),
                         B.Alloc(&a.pair_mi, pco),
                         B.Alloc(&a.pair_mj, pco),
                         B.Alloc(&a.nbr_count, po),
                         B.Alloc(&a.nbr_own, po),
                         B.Alloc(&a.nbr_base, po),
                         B.Alloc(&a.nbr_partner, nbro),
                         B.Alloc(&a.nbr_slot, nbro),
                         B.Alloc(&a.nbr_bond, nbro),
                         B.Alloc(&a.wall_listed, wpo),
                         B.Alloc(&a.wall_counted, wpo),
                         B.Alloc(&a.wall_list, wpo),
                         B.Alloc(&a.wall_spring, wpo),
                         B.Alloc(&a.wall_f, wpo),
                         B.Alloc(&a.wall_m, wpo),
                         up(&dpp, pp),
                         up(&dpw, pw),
                         B.Alloc(&B.watches, kMaxWatches * descs.size()),
                         up(&B.desc, descs),
                         B.Alloc(&B.state, descs.size()),
                         B.Alloc(&B.target, descs.size())}) {
    if (!s.ok() && st.ok()) st = s;
  }
  if (!st.ok()) return st;
  a.x = dx, a.v = dv, a.w = dw;
  a.radius = drad, a.mass = dmass, a.inv_mass = dinvm, a.inv_inertia = dinvi, a.material = dmat;
  a.motion = dmotion, a.prescribed_v = dpv, a.prescribed_w = dpw_, a.external_f = dfe;
  a.external_m = dme;
  a.bond_i = dbi, a.bond_j = dbj, a.bond_shape = dshape, a.bond_history = dhist;
  a.bof_start = dbs, a.bof_partner = dbp, a.bof_bond = dbb, a.binc_start = dis, a.binc = di;
  a.pp = dpp, a.pw = dpw;
  a.desc = B.desc;
  a.state = B.state;
  a.target_step = B.target;
  a.watches = B.watches;
  if (options.large_scene) {
    a.cell_cap = LargeCellCap(po);
    for (absl::Status s :
         {B.Alloc(&a.cell_of, po), B.Alloc(&a.cell_sorted, po),
          B.Alloc(&a.cell_count, std::uint64_t{a.cell_cap} + 1),
          B.Alloc(&a.cell_start, std::uint64_t{a.cell_cap} + 1), B.Alloc(&a.grid_vars, 1),
          B.Alloc(&a.grid_scratch, std::uint64_t(grid_blocks) + 1)}) {
      if (!s.ok()) return s;
    }
    batch->grid_blocks_ = grid_blocks;
  }
  // Member states start as MemberState{} (first contact −1 etc.), not as zero bytes.
  batch->states_.assign(descs.size(), MemberState{});
  BPMCAL_CUDA_RETURN(cudaMemcpy(B.state, batch->states_.data(), sizeof(MemberState) * descs.size(),
                                cudaMemcpyHostToDevice),
                     "upload");
  BPMCAL_CUDA_RETURN(cudaMallocHost(&batch->pinned_states_, sizeof(MemberState) * descs.size()),
                     "cudaMallocHost");

  BPMCAL_CUDA_RETURN(static_cast<cudaError_t>(batch->Launch(true)), "initial loads");
  BPMCAL_CUDA_RETURN(cudaStreamSynchronize(B.stream), "initial loads");
  BPMCAL_CUDA_RETURN(cudaMemcpy(batch->states_.data(), B.state, sizeof(MemberState) * descs.size(),
                                cudaMemcpyDeviceToHost),
                     "read states");
  return batch;
}

absl::Status CudaBatch::Run(const std::vector<MemberRequest>& requests) {
  if (requests.size() != members_.size()) {
    return absl::InvalidArgumentError("Run: one request per member");
  }
  Buffers& B = *buf_;
  std::vector<std::uint64_t> target(size());
  std::vector<DevWatch> watches(kMaxWatches * size());
  for (std::size_t m = 0; m < size(); ++m) {
    const MemberRequest& r = requests[m];
    if (r.watches.size() > static_cast<std::size_t>(kMaxWatches)) {
      return absl::InvalidArgumentError(absl::StrCat("Run: member ", m, " has ", r.watches.size(),
                                                     " watches, at most ", kMaxWatches));
    }
    for (std::size_t k = 0; k < r.watches.size(); ++k) {
      if (r.watches[k].wall >= members_[m].nw) {
        return absl::InvalidArgumentError(absl::StrCat("Run: member ", m, ": no such wall"));
      }
      watches[kMaxWatches * m + k] = r.watches[k];
    }
    target[m] = states_[m].steps + r.max_steps;
    if (members_[m].n_watches != r.watches.size()) {
      members_[m].n_watches = static_cast<std::uint32_t>(r.watches.size());
      BPMCAL_CUDA_RETURN(cudaMemcpyAsync(&B.desc[m].n_watches, &members_[m].n_watches,
                                         sizeof(std::uint32_t), cudaMemcpyHostToDevice, B.stream),
                         "upload watches");
    }
  }
  BPMCAL_CUDA_RETURN(cudaMemcpyAsync(B.target, target.data(), sizeof(std::uint64_t) * size(),
                                     cudaMemcpyHostToDevice, B.stream),
                     "upload targets");
  BPMCAL_CUDA_RETURN(cudaMemcpyAsync(B.watches, watches.data(), sizeof(DevWatch) * watches.size(),
                                     cudaMemcpyHostToDevice, B.stream),
                     "upload watches");
  BPMCAL_CUDA_RETURN(static_cast<cudaError_t>(Launch(false)), "batch launch");
  BPMCAL_CUDA_RETURN(cudaMemcpyAsync(pinned_states_, B.state, sizeof(MemberState) * size(),
                                     cudaMemcpyDeviceToHost, B.stream),
                     "read states");
  BPMCAL_CUDA_RETURN(cudaStreamSynchronize(B.stream), "batch run");
  std::memcpy(states_.data(), pinned_states_, sizeof(MemberState) * size());
  return absl::OkStatus();
}

int CudaBatch::Launch(bool init) {
  Buffers& B = *buf_;
  if (grid_blocks_ > 0) return LaunchLarge(B.a, grid_blocks_, init, blocks_per_sm_, B.stream);
  return LaunchBatch(B.a, static_cast<std::uint32_t>(size()), shared_bytes_, init, blocks_per_sm_,
                     B.stream);
}

std::string CudaBatch::Failure(std::size_t m) const {
  const MemberState& s = states_[m];
  switch (s.status) {
    case kMemberDiverged:
      return absl::StrFormat("diverged at step %d, t = %.9g s: particle %d %s", s.steps, time(m),
                             s.bad_particle,
                             s.bad_cause == 1 ? "has a non-finite state" : "left the domain");
    case kMemberOverflow:
      return s.overflow_what == 1
                 ? absl::StrFormat(
                       "a particle has more than %d neighbours within the skin (raise "
                       "BatchOptions::neighbors_per_particle)",
                       members_[m].nbr_cap)
                 : absl::StrFormat(
                       "more than %d pairs within the skin (raise "
                       "BatchOptions::pairs_per_particle)",
                       members_[m].pair_cap);
    default:
      return "";
  }
}

absl::Status CudaBatch::ReadParticles(std::size_t m, std::vector<Vec3>* x, std::vector<Vec3>* v,
                                      std::vector<Vec3>* w, std::vector<Vec3>* f) const {
  const MemberDesc& d = members_[m];
  for (auto [host, dev] : {std::pair{x, buf_->a.x}, std::pair{v, buf_->a.v},
                           std::pair{w, buf_->a.w}, std::pair{f, buf_->a.f}}) {
    if (host == nullptr) continue;
    host->resize(d.n);
    BPMCAL_CUDA_RETURN(
        cudaMemcpy(host->data(), dev + d.po, sizeof(Vec3) * d.n, cudaMemcpyDeviceToHost),
        "read particles");
  }
  return absl::OkStatus();
}

absl::Status CudaBatch::ReadBonds(std::size_t m, std::vector<std::uint8_t>* state,
                                  std::vector<double>* stress) const {
  const MemberDesc& d = members_[m];
  std::vector<BondHistory> h(d.nb);
  if (d.nb > 0) {
    BPMCAL_CUDA_RETURN(cudaMemcpy(h.data(), buf_->a.bond_history + d.bo, sizeof(BondHistory) * d.nb,
                                  cudaMemcpyDeviceToHost),
                       "read bonds");
  }
  if (state != nullptr) {
    state->resize(d.nb);
    for (std::uint32_t b = 0; b < d.nb; ++b) (*state)[b] = static_cast<std::uint8_t>(h[b].state);
  }
  if (stress != nullptr) {
    stress->resize(d.nb);
    if (d.nb > 0) {
      BPMCAL_CUDA_RETURN(cudaMemcpy(stress->data(), buf_->a.bond_stress + d.bo,
                                    sizeof(double) * d.nb, cudaMemcpyDeviceToHost),
                         "read bonds");
    }
  }
  return absl::OkStatus();
}

namespace {

template <class T>
absl::Status Download(std::vector<T>* out, const T* dev, std::uint64_t offset, std::uint64_t n) {
  out->resize(n);
  if (n == 0) return absl::OkStatus();
  BPMCAL_CUDA_RETURN(cudaMemcpy(out->data(), dev + offset, sizeof(T) * n, cudaMemcpyDeviceToHost),
                     "read member");
  return absl::OkStatus();
}

}  // namespace

absl::Status CudaBatch::ReadMember(std::size_t m, HostState* o) const {
  const MemberDesc& d = members_[m];
  const BatchArrays& a = buf_->a;
  const std::uint64_t live = 2 * d.pco + static_cast<std::uint64_t>(states_[m].cur) * d.pair_cap;
  const std::uint64_t np = states_[m].npairs, nwp = static_cast<std::uint64_t>(d.nw) * d.n;
  for (absl::Status s :
       {Download(&o->x, a.x, d.po, d.n),
        Download(&o->v, a.v, d.po, d.n),
        Download(&o->w, a.w, d.po, d.n),
        Download(&o->f, a.f, d.po, d.n),
        Download(&o->m, a.m, d.po, d.n),
        Download(&o->bond_history, static_cast<const BondHistory*>(a.bond_history), d.bo, d.nb),
        Download(&o->bond_stress, static_cast<const double*>(a.bond_stress), d.bo, d.nb),
        Download(&o->bond_f, static_cast<const Vec3*>(a.bond_f), d.bo, d.nb),
        Download(&o->bond_mi, static_cast<const Vec3*>(a.bond_mi), d.bo, d.nb),
        Download(&o->bond_mj, static_cast<const Vec3*>(a.bond_mj), d.bo, d.nb),
        Download(&o->pair_i, static_cast<const std::uint32_t*>(a.pair_i), live, np),
        Download(&o->pair_j, static_cast<const std::uint32_t*>(a.pair_j), live, np),
        Download(&o->pair_flags, static_cast<const std::uint8_t*>(a.pair_flags), live, np),
        Download(&o->pair_spring, static_cast<const Vec3*>(a.pair_spring), live, np),
        Download(&o->pair_fi, static_cast<const Vec3*>(a.pair_fi), d.pco, np),
        Download(&o->pair_mi, static_cast<const Vec3*>(a.pair_mi), d.pco, np),
        Download(&o->wall_listed, static_cast<const std::uint8_t*>(a.wall_listed), d.wpo, nwp),
        Download(&o->wall_spring, static_cast<const Vec3*>(a.wall_spring), d.wpo, nwp),
        Download(&o->wall_f, static_cast<const Vec3*>(a.wall_f), d.wpo, nwp),
        Download(&o->wall_m, static_cast<const Vec3*>(a.wall_m), d.wpo, nwp)}) {
    if (!s.ok()) return s;
  }
  return absl::OkStatus();
}

}  // namespace bpmcal::cuda
