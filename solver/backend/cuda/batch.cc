#include "solver/backend/cuda/batch.h"

#include <cuda_runtime.h>

#include <algorithm>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "solver/backend/cuda/batch_kernel.h"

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

std::uint32_t PairCap(const BatchMemberInput& m, const BatchOptions& o) {
  return std::max<std::uint32_t>(64, o.pairs_per_particle * static_cast<std::uint32_t>(m.x.size()));
}

absl::Status CheckMember(std::size_t k, const BatchMemberInput& m) {
  const std::size_t n = m.x.size(), nb = m.bond_i.size(), nw = m.walls.size();
  const std::size_t nm = m.n_materials;
  auto bad = [&](const std::string& what) {
    return absl::InvalidArgumentError(absl::StrCat("batch member ", k, ": ", what));
  };
  if (n == 0) return bad("no particles");
  if (m.v.size() != n || m.w.size() != n || m.radius.size() != n || m.mass.size() != n ||
      m.material.size() != n) {
    return bad("particle arrays of different lengths");
  }
  if (m.bond_j.size() != nb || m.bond_shape.size() != nb) return bad("bond arrays differ");
  if (nw > static_cast<std::size_t>(kMaxWalls)) {
    return bad(absl::StrCat(nw, " walls, at most ", kMaxWalls));
  }
  if (nm == 0 || m.pp.size() != nm * nm || m.pw.size() != nw * nm) {
    return bad("contact parameter tables do not match the materials and walls");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (m.material[i] >= nm) return bad(absl::StrCat("particle ", i, ": no such material"));
    if (!(m.radius[i] > 0.0) || !(m.mass[i] > 0.0)) {
      return bad(absl::StrCat("particle ", i, ": radius and mass must be > 0"));
    }
  }
  for (std::size_t b = 0; b < nb; ++b) {
    if (m.bond_i[b] >= n || m.bond_j[b] >= n || m.bond_i[b] == m.bond_j[b]) {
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

std::uint64_t MemberDeviceBytes(const BatchMemberInput& m, const BatchOptions& o) {
  const std::uint64_t n = m.x.size(), nb = m.bond_i.size(), nw = m.walls.size();
  const std::uint64_t nm = m.n_materials;
  return n * (kBytesPerParticle + o.neighbors_per_particle * kBytesPerNeighbor) + 8 +
         nb * kBytesPerBond + PairCap(m, o) * kBytesPerPair + nw * n * kBytesPerWallPair +
         (nm * nm + nw * nm) * sizeof(ContactParams) + kMaxWatches * sizeof(DevWatch) +
         sizeof(MemberDesc) + sizeof(MemberState) + 8;
}

CudaBatch::~CudaBatch() {
  if (pinned_states_) cudaFreeHost(pinned_states_);
}

absl::StatusOr<std::unique_ptr<CudaBatch>> CudaBatch::Create(
    const std::vector<BatchMemberInput>& members, const BatchOptions& options) {
  if (members.empty()) return absl::InvalidArgumentError("empty batch");
  if (options.neighbors_per_particle == 0 || options.pairs_per_particle == 0) {
    return absl::InvalidArgumentError("neighbour and pair capacities must be > 0");
  }
  for (std::size_t k = 0; k < members.size(); ++k) {
    if (auto st = CheckMember(k, members[k]); !st.ok()) return st;
  }
  absl::StatusOr<DeviceInfo> info = QueryDevice(options.device);
  if (!info.ok()) return info.status();

  // Memory accounting before any allocation: refuse what does not fit (5 % headroom).
  std::uint64_t bytes = 0, largest = 0;
  for (const BatchMemberInput& m : members) {
    const std::uint64_t b = MemberDeviceBytes(m, options);
    bytes += b;
    largest = std::max(largest, b);
  }
  const std::uint64_t usable = info->free_bytes / 100 * 95;
  if (bytes > usable) {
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
  std::vector<Vec3> x, v, w;
  std::vector<double> radius, mass, inv_mass, inv_inertia;
  std::vector<std::uint32_t> material, bond_i, bond_j, bof_start, bof_partner, bof_bond, binc_start,
      binc;
  std::vector<BondShape> shapes;
  std::vector<BondHistory> history;
  std::vector<ContactParams> pp, pw;
  std::uint64_t po = 0, bo = 0, po1 = 0, pco = 0, nbro = 0, wpo = 0;
  int shared_bytes = 0;
  for (std::size_t k = 0; k < members.size(); ++k) {
    const BatchMemberInput& in = members[k];
    MemberDesc& d = descs[k];
    const std::uint32_t n = static_cast<std::uint32_t>(in.x.size());
    const std::uint32_t nb = static_cast<std::uint32_t>(in.bond_i.size());
    d.n = n;
    d.nb = nb;
    d.nw = static_cast<std::uint32_t>(in.walls.size());
    d.nm = in.n_materials;
    d.pair_cap = PairCap(in, options);
    d.nbr_cap = options.neighbors_per_particle;
    d.bonded_contact = static_cast<std::uint32_t>(in.rules.bonded_contact);
    d.two_sided_walls = in.rules.wall_contact == WallSideRule::kTwoSided ? 1 : 0;
    d.use_shared = options.shared_memory && SharedBytesFor(n) <= max_shared ? 1 : 0;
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
    for (double r : in.radius) r_max = std::max(r_max, r);
    d.cutoff = 2.0 * r_max + in.skin_m;  // CpuSystem::Rebuild's cell-grid cutoff
    d.overlap_warning_ratio = in.rules.overlap_warning_ratio;
    d.gravity = in.gravity;
    d.domain_min = in.domain_min;
    d.domain_max = in.domain_max;
    d.bond = in.bond_params;
    for (std::size_t ww = 0; ww < in.walls.size(); ++ww) d.walls[ww] = in.walls[ww];

    // Particles (CpuSystem::Create's derived quantities).
    x.insert(x.end(), in.x.begin(), in.x.end());
    v.insert(v.end(), in.v.begin(), in.v.end());
    w.insert(w.end(), in.w.begin(), in.w.end());
    radius.insert(radius.end(), in.radius.begin(), in.radius.end());
    mass.insert(mass.end(), in.mass.begin(), in.mass.end());
    material.insert(material.end(), in.material.begin(), in.material.end());
    for (std::uint32_t i = 0; i < n; ++i) {
      const double ms = in.mass[i], r = in.radius[i];
      inv_mass.push_back(1.0 / ms);
      inv_inertia.push_back(1.0 / (0.4 * ms * r * r));  // solid sphere: I = (2/5) m r²
    }
    // Bonds, the bond_of CSR (partner ascending) and the incidence list (bond ascending).
    std::vector<std::uint32_t> degree(n + 1, 0);
    for (std::uint32_t b = 0; b < nb; ++b) {
      const std::uint32_t i = in.bond_i[b], j = in.bond_j[b];
      bond_i.push_back(i);
      bond_j.push_back(j);
      shapes.push_back(in.bond_shape[b]);
      BondHistory h{};
      const Vec3 dd = in.x[i] - in.x[j];
      const double dist = Norm(dd);
      h.axis = {dd.x / dist, dd.y / dist, dd.z / dist};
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
      const std::uint32_t i = in.bond_i[b], j = in.bond_j[b];
      of[fill[i]++] = {j, b};
      of[fill[j]++] = {i, b};
      inc[fill2[i]++] = 2 * b;
      inc[fill2[j]++] = 2 * b + 1;
    }
    for (std::uint32_t i = 0; i < n; ++i)
      std::sort(of.begin() + start[i], of.begin() + start[i + 1]);
    bof_start.insert(bof_start.end(), start.begin(), start.end());
    binc_start.insert(binc_start.end(), start.begin(), start.end());
    for (const auto& e : of) {
      bof_partner.push_back(e.first);
      bof_bond.push_back(e.second);
    }
    binc.insert(binc.end(), inc.begin(), inc.end());
    pp.insert(pp.end(), in.pp.begin(), in.pp.end());
    pw.insert(pw.end(), in.pw.begin(), in.pw.end());

    po += n;
    bo += nb;
    po1 += n + 1;
    pco += d.pair_cap;
    nbro += static_cast<std::uint64_t>(n) * d.nbr_cap;
    wpo += static_cast<std::uint64_t>(d.nw) * n;
  }
  batch->shared_bytes_ = shared_bytes;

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
  for (absl::Status s : {up(&dx, x),
                         up(&dv, v),
                         up(&dw, w),
                         B.Alloc(&a.f, po),
                         B.Alloc(&a.m, po),
                         B.Alloc(&a.x_build, po),
                         up(&drad, radius),
                         up(&dmass, mass),
                         up(&dinvm, inv_mass),
                         up(&dinvi, inv_inertia),
                         up(&dmat, material),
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
  a.bond_i = dbi, a.bond_j = dbj, a.bond_shape = dshape, a.bond_history = dhist;
  a.bof_start = dbs, a.bof_partner = dbp, a.bof_bond = dbb, a.binc_start = dis, a.binc = di;
  a.pp = dpp, a.pw = dpw;
  a.desc = B.desc;
  a.state = B.state;
  a.target_step = B.target;
  a.watches = B.watches;
  // Member states start as MemberState{} (first contact −1 etc.), not as zero bytes.
  batch->states_.assign(descs.size(), MemberState{});
  BPMCAL_CUDA_RETURN(cudaMemcpy(B.state, batch->states_.data(), sizeof(MemberState) * descs.size(),
                                cudaMemcpyHostToDevice),
                     "upload");
  BPMCAL_CUDA_RETURN(cudaMallocHost(&batch->pinned_states_, sizeof(MemberState) * descs.size()),
                     "cudaMallocHost");

  BPMCAL_CUDA_RETURN(
      static_cast<cudaError_t>(
          LaunchBatch(a, static_cast<std::uint32_t>(descs.size()), shared_bytes, true, B.stream)),
      "initial loads");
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
  BPMCAL_CUDA_RETURN(static_cast<cudaError_t>(LaunchBatch(B.a, static_cast<std::uint32_t>(size()),
                                                          shared_bytes_, false, B.stream)),
                     "batch launch");
  BPMCAL_CUDA_RETURN(cudaMemcpyAsync(pinned_states_, B.state, sizeof(MemberState) * size(),
                                     cudaMemcpyDeviceToHost, B.stream),
                     "read states");
  BPMCAL_CUDA_RETURN(cudaStreamSynchronize(B.stream), "batch run");
  std::memcpy(states_.data(), pinned_states_, sizeof(MemberState) * size());
  return absl::OkStatus();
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

}  // namespace bpmcal::cuda
