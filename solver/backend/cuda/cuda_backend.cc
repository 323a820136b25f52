#include "solver/backend/cuda/cuda_backend.h"

#include <string>
#include <utility>

#include "solver/backend/bond_stats.h"
#include "solver/backend/cuda/batch_kernel.h"
#include "solver/backend/cuda/large_plan.h"
#include "solver/model/energy.h"
#include "solver/model/kinematics.h"

namespace bpmcal {
namespace {

using cuda::CudaBatch;

// Large-scene kernel variant: 128 registers a thread, two blocks (16 warps) per SM, to hide
// more of the memory latency a bed's step is bound by (docs/gpu.md; the bits do not depend on
// it).
constexpr int kLargeSceneBlocksPerSm = 2;

// Host copies of what a member's reads need besides the device state (from its SystemSpec).
struct MemberStatic {
  std::vector<SpecWall> walls;
  LawRules rules;
  Vec3 gravity;
  double dt = 0.0;
  ParticleArrays particles;
  std::vector<std::uint32_t> bond_i, bond_j;
  std::vector<BondShape> shapes;
  BondParams bond_params;
  std::vector<ContactParams> pp, pw;
  std::size_t nm = 0;
};

class CudaMember final : public SceneReader {
 public:
  CudaMember(CudaBatch* batch, std::size_t m, MemberStatic s, std::string device)
      : batch_(batch), m_(m), s_(std::move(s)), device_(std::move(device)) {}

  void Invalidate() { cached_ = false; }

  std::uint64_t steps() const override { return batch_->state(m_).steps; }
  double time() const override { return static_cast<double>(steps()) * s_.dt; }
  double time_step() const override { return s_.dt; }
  std::size_t particle_count() const override { return s_.particles.size(); }
  std::size_t bond_count() const override { return s_.bond_i.size(); }
  std::size_t wall_count() const override { return s_.walls.size(); }
  const SpecWall& wall(std::size_t w) const override { return s_.walls[w]; }
  Vec3 WallPoint(std::size_t w) const override {
    return WallPointAt(s_.walls[w].point, s_.walls[w].velocity, time());
  }
  Vec3 wall_force(std::size_t w) const override { return batch_->wall_force(m_, w); }
  const LawRules& rules() const override { return s_.rules; }
  Vec3 gravity() const override { return s_.gravity; }
  std::uint32_t rebuilds() const override { return batch_->state(m_).rebuilds; }
  OverlapReport overlap_report() const override {
    const cuda::MemberState& st = batch_->state(m_);
    OverlapReport r;
    r.threshold_ratio = s_.rules.overlap_warning_ratio;
    r.contacts = st.overlap_contacts;
    r.max_ratio = st.overlap_max_ratio;
    r.first_time_s = st.overlap_first_time;
    return r;
  }
  std::string backend_name() const override { return "cuda"; }
  std::string device() const override { return device_; }
  int threads() const override { return 1; }

  SystemEnergies Energies() const override {
    const CudaBatch::HostState& h = Host();
    const ParticleArrays& p = s_.particles;
    SystemEnergies e;
    // Same terms in the same order as CpuSystem::Energies (energy.cc).
    for (std::size_t i = 0; i < p.size(); ++i) {
      e.kinetic += 0.5 * p.mass[i] * Norm2(h.v[i]);
      if (p.inv_inertia[i] > 0.0) e.kinetic += 0.5 * Norm2(h.w[i]) / p.inv_inertia[i];
    }
    for (std::size_t k = 0; k < h.pair_i.size(); ++k) {
      if ((h.pair_flags[k] & 1) == 0) continue;
      const std::uint32_t i = h.pair_i[k], j = h.pair_j[k];
      const double rs = p.radius[i] + p.radius[j];
      const double xi = rs - Norm(h.x[i] - h.x[j]);
      if (!(xi > 0.0)) continue;
      e.contact += ContactElasticEnergy(s_.pp[p.material[i] * s_.nm + p.material[j]],
                                        p.radius[i] * p.radius[j] / rs, xi, h.pair_spring[k]);
    }
    const std::size_t n = p.size();
    for (std::size_t w = 0; w < s_.walls.size(); ++w) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!h.wall_listed[w * n + i]) continue;
        Vec3 normal;
        const double xi = WallOverlapAt(w, i, h, &normal);
        if (!(xi > 0.0)) continue;
        e.contact += ContactElasticEnergy(s_.pw[w * s_.nm + p.material[i]], p.radius[i], xi,
                                          h.wall_spring[w * n + i]);
      }
    }
    for (std::size_t b = 0; b < s_.bond_i.size(); ++b) {
      AddBondElasticEnergy(s_.bond_params, s_.shapes[b], h.bond_history[b], h.bond_stress[b],
                           &e.bond);
    }
    return e;
  }

  BondStatistics BondStats(const std::vector<double>& edges) const override {
    const CudaBatch::HostState& h = Host();
    return BinBondStats(
        bond_count(),
        [&](std::size_t b) { return static_cast<std::uint8_t>(h.bond_history[b].state); },
        [&](std::size_t b) { return h.bond_stress[b]; }, edges);
  }

  ParticleView Particles() const override {
    const CudaBatch::HostState& h = Host();
    const ParticleArrays& p = s_.particles;
    ParticleView v;
    v.count = p.size();
    v.position = h.x.data();
    v.velocity = h.v.data();
    v.spin = h.w.data();
    v.force = h.f.data();
    v.moment = h.m.data();
    v.radius = p.radius.data();
    v.agglomerate = p.agglomerate.data();
    v.motion = p.motion.data();
    v.inv_mass = p.inv_mass.data();
    v.inv_inertia = p.inv_inertia.data();
    return v;
  }

  void ReadBonds(std::vector<BondRecord>* out) const override {
    const CudaBatch::HostState& h = Host();
    out->resize(bond_count());
    for (std::size_t b = 0; b < bond_count(); ++b) {
      BondRecord& r = (*out)[b];
      r.i = s_.bond_i[b];
      r.j = s_.bond_j[b];
      r.state = static_cast<std::uint8_t>(h.bond_history[b].state);
      r.force_i = h.bond_f[b];
      r.moment_i = h.bond_mi[b];
      r.moment_j = h.bond_mj[b];
      r.normal_strain = (Norm(h.x[r.i] - h.x[r.j]) - s_.shapes[b].l0) * s_.shapes[b].inv_l0;
      r.normal_stress_pa = h.bond_stress[b];
    }
  }

  void ReadContacts(std::vector<ContactRecord>* out) const override {
    const CudaBatch::HostState& h = Host();
    const ParticleArrays& p = s_.particles;
    out->clear();
    auto add = [&](std::uint32_t i, std::int32_t j, std::int32_t wall, Vec3 n, double overlap,
                   Vec3 f, Vec3 m) {
      ContactRecord r;
      r.i = i;
      r.j = j;
      r.wall = wall;
      r.normal = n;
      r.overlap_m = overlap;
      r.normal_force = Dot(f, n) * n;
      r.tangential_force = f - r.normal_force;
      r.moment_i = m;
      out->push_back(r);
    };
    for (std::size_t k = 0; k < h.pair_i.size(); ++k) {
      if (!(h.pair_flags[k] & 1)) continue;
      const std::uint32_t i = h.pair_i[k], j = h.pair_j[k];
      Vec3 n;
      double overlap = 0.0;
      if (!SpherePairOverlap(h.x[i], h.x[j], p.radius[i], p.radius[j], &n, &overlap)) continue;
      add(i, static_cast<std::int32_t>(j), -1, n, overlap, h.pair_fi[k], h.pair_mi[k]);
    }
    const std::size_t np = p.size();
    for (std::size_t w = 0; w < s_.walls.size(); ++w) {
      for (std::size_t i = 0; i < np; ++i) {
        if (!h.wall_listed[w * np + i]) continue;
        Vec3 n;
        const double overlap = WallOverlapAt(w, i, h, &n);
        if (!(overlap > 0.0)) continue;
        add(static_cast<std::uint32_t>(i), -1, static_cast<std::int32_t>(w), n, overlap,
            h.wall_f[w * np + i], h.wall_m[w * np + i]);
      }
    }
  }

 private:
  const CudaBatch::HostState& Host() const {
    if (!cached_) {
      // A failed copy leaves the previous values; the next Advance reports the CUDA error.
      (void)batch_->ReadMember(m_, &host_);
      cached_ = true;
    }
    return host_;
  }
  double WallOverlapAt(std::size_t w, std::size_t i, const CudaBatch::HostState& h,
                       Vec3* normal) const {
    const SpecWall& wall = s_.walls[w];
    if (wall.kind == SpecWall::kPlane) {
      return PlaneOverlap(s_.rules.wall_contact, WallPoint(w), wall.normal, h.x[i],
                          s_.particles.radius[i], normal);
    }
    return CylinderOverlap(wall.point, wall.radius, h.x[i], s_.particles.radius[i], normal);
  }

  CudaBatch* batch_;
  std::size_t m_;
  MemberStatic s_;
  std::string device_;
  mutable bool cached_ = false;
  mutable CudaBatch::HostState host_;
};

cuda::MemberRequest ToMember(const AdvanceRequest& r) {
  cuda::MemberRequest m;
  m.max_steps = r.max_steps;
  for (const WallForceWatch& w : r.watches) {
    m.watches.push_back({w.wall, static_cast<std::int32_t>(w.axis), w.sign, w.threshold});
  }
  return m;
}

class CudaBatchBackend final : public BatchBackend {
 public:
  CudaBatchBackend(std::unique_ptr<CudaBatch> batch, std::vector<MemberStatic> statics,
                   const std::string& device)
      : batch_(std::move(batch)) {
    for (std::size_t m = 0; m < statics.size(); ++m) {
      members_.push_back(
          std::make_unique<CudaMember>(batch_.get(), m, std::move(statics[m]), device));
    }
  }
  std::size_t size() const override { return members_.size(); }
  SceneReader& member(std::size_t k) override { return *members_[k]; }

  void Advance(absl::Span<const AdvanceRequest> requests,
               absl::Span<AdvanceResult> results) override {
    std::vector<cuda::MemberRequest> reqs;
    std::vector<std::uint64_t> before(size());
    for (std::size_t m = 0; m < size(); ++m) {
      reqs.push_back(ToMember(requests[m]));
      before[m] = batch_->state(m).steps;
      members_[m]->Invalidate();
    }
    const absl::Status st = batch_->Run(reqs);
    for (std::size_t m = 0; m < size(); ++m) {
      AdvanceResult& r = results[m];
      r = AdvanceResult{};
      const cuda::MemberState& s = batch_->state(m);
      r.steps_done = s.steps - before[m];
      if (!st.ok()) {
        if (requests[m].max_steps > 0) {
          r.diverged_particle = 0;
          r.cause = std::string(st.message());
        }
      } else if (s.status == cuda::kMemberWatch) {
        r.fired_watch = s.fired_watch;
      } else if (s.status == cuda::kMemberDiverged) {
        r.diverged_particle = s.bad_particle;
        r.cause = batch_->Failure(m);
      } else if (s.status == cuda::kMemberOverflow) {
        r.diverged_particle = 0;
        r.cause = "neighbour list full: " + batch_->Failure(m);
      }
    }
  }

 private:
  std::unique_ptr<CudaBatch> batch_;
  std::vector<std::unique_ptr<CudaMember>> members_;
};

// A lone scene: a batch of one.
class CudaBackend final : public Backend {
 public:
  explicit CudaBackend(std::unique_ptr<BatchBackend> batch)
      : batch_(std::move(batch)), m_(batch_->member(0)) {}
  AdvanceResult Advance(const AdvanceRequest& request) override {
    AdvanceResult r;
    batch_->Advance(absl::MakeConstSpan(&request, 1), absl::MakeSpan(&r, 1));
    return r;
  }
  std::uint64_t steps() const override { return m_.steps(); }
  double time() const override { return m_.time(); }
  double time_step() const override { return m_.time_step(); }
  std::size_t particle_count() const override { return m_.particle_count(); }
  std::size_t bond_count() const override { return m_.bond_count(); }
  std::size_t wall_count() const override { return m_.wall_count(); }
  const SpecWall& wall(std::size_t w) const override { return m_.wall(w); }
  Vec3 WallPoint(std::size_t w) const override { return m_.WallPoint(w); }
  Vec3 wall_force(std::size_t w) const override { return m_.wall_force(w); }
  const LawRules& rules() const override { return m_.rules(); }
  Vec3 gravity() const override { return m_.gravity(); }
  std::uint32_t rebuilds() const override { return m_.rebuilds(); }
  OverlapReport overlap_report() const override { return m_.overlap_report(); }
  std::string backend_name() const override { return m_.backend_name(); }
  std::string device() const override { return m_.device(); }
  int threads() const override { return 1; }
  SystemEnergies Energies() const override { return m_.Energies(); }
  BondStatistics BondStats(const std::vector<double>& edges) const override {
    return m_.BondStats(edges);
  }
  ParticleView Particles() const override { return m_.Particles(); }
  void ReadBonds(std::vector<BondRecord>* out) const override { m_.ReadBonds(out); }
  void ReadContacts(std::vector<ContactRecord>* out) const override { m_.ReadContacts(out); }

 private:
  std::unique_ptr<BatchBackend> batch_;
  SceneReader& m_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<BatchBackend>> CreateCudaBatchBackend(
    const std::vector<const SystemSpec*>& specs, const BackendOptions& options,
    const cuda::BatchOptions& batch_options) {
  cuda::BatchOptions bo = batch_options;
  bo.device = options.device;
  absl::StatusOr<std::unique_ptr<CudaBatch>> batch = CudaBatch::Create(specs, bo);
  if (!batch.ok()) return batch.status();
  absl::StatusOr<cuda::DeviceInfo> info = cuda::QueryDevice(options.device);
  if (!info.ok()) return info.status();
  std::vector<MemberStatic> statics;
  for (const SystemSpec* spec : specs) {
    MemberStatic s;
    s.walls = spec->walls;
    s.rules = spec->rules;
    s.gravity = spec->gravity;
    s.dt = spec->time_step_s;
    s.particles = spec->particles;
    s.bond_i = spec->bonds.i;
    s.bond_j = spec->bonds.j;
    s.shapes = spec->bonds.shape;
    s.bond_params = spec->bond_params;
    s.pp = spec->pp_params;
    s.pw = spec->pw_params;
    s.nm = spec->material_count();
    statics.push_back(std::move(s));
  }
  return std::unique_ptr<BatchBackend>(
      new CudaBatchBackend(*std::move(batch), std::move(statics), info->name));
}

absl::StatusOr<std::unique_ptr<Backend>> CreateCudaBackend(const SystemSpec& spec,
                                                           const BackendOptions& options) {
  cuda::BatchOptions bo;
  if (options.gpu_mode != GpuMode::kBatch) {
    // kAuto needs the device's shared memory per block; without a device Create reports it.
    const int max_shared = cuda::MaxSharedBytes(options.device);
    if (cuda::ChooseSceneMode(options.gpu_mode, spec.particle_count(), max_shared) ==
        cuda::SceneMode::kLargeScene) {
      bo.large_scene = true;
      bo.blocks_per_sm = kLargeSceneBlocksPerSm;
    }
  }
  absl::StatusOr<std::unique_ptr<BatchBackend>> batch =
      CreateCudaBatchBackend({&spec}, options, bo);
  if (!batch.ok()) return batch.status();
  return std::unique_ptr<Backend>(new CudaBackend(*std::move(batch)));
}

}  // namespace bpmcal
