// The CPU backend behind the Backend interface (backend.h): CpuSystem is the engine; this file
// adds the K-step Advance with its per-step watches and the host views.
#include <memory>

#include "solver/backend/backend.h"
#include "solver/backend/cpu/system.h"

namespace bpmcal {
namespace {

class CpuBackend final : public Backend {
 public:
  explicit CpuBackend(std::unique_ptr<CpuSystem> sys) : sys_(std::move(sys)) {}

  AdvanceResult Advance(const AdvanceRequest& request) override {
    AdvanceResult r;
    while (r.steps_done < request.max_steps) {
      const std::int64_t bad = sys_->Step(&r.cause);
      ++r.steps_done;
      if (bad >= 0) {
        r.diverged_particle = bad;
        return r;
      }
      for (std::size_t k = 0; k < request.watches.size(); ++k) {
        const WallForceWatch& w = request.watches[k];
        const Vec3 f = sys_->wall_force(w.wall);
        const double c = w.axis == 0 ? f.x : w.axis == 1 ? f.y : f.z;
        if (w.sign * c >= w.threshold) {
          r.fired_watch = static_cast<int>(k);
          return r;
        }
      }
    }
    return r;
  }

  std::uint64_t steps() const override { return sys_->steps(); }
  double time() const override { return sys_->time(); }
  double time_step() const override { return sys_->time_step(); }
  std::size_t particle_count() const override { return sys_->particle_count(); }
  std::size_t bond_count() const override { return sys_->bond_count(); }
  std::size_t wall_count() const override { return sys_->wall_count(); }
  const SpecWall& wall(std::size_t w) const override { return sys_->wall(w); }
  Vec3 WallPoint(std::size_t w) const override { return sys_->WallPoint(w); }
  Vec3 wall_force(std::size_t w) const override { return sys_->wall_force(w); }
  const LawRules& rules() const override { return sys_->rules(); }
  std::uint32_t rebuilds() const override { return sys_->rebuilds(); }
  OverlapReport overlap_report() const override { return sys_->overlap_report(); }
  std::string backend_name() const override { return "cpu"; }
  std::string device() const override {
    return "cpu x" + std::to_string(sys_->threads()) + " threads, " +
           CpuKernelIsaName(sys_->kernel_isa()) + " kernels";
  }
  int threads() const override { return sys_->threads(); }
  SystemEnergies Energies() const override { return sys_->Energies(); }
  BondStatistics BondStats(const std::vector<double>& edges) const override {
    return sys_->BondStats(edges);
  }
  ParticleView Particles() const override {
    ParticleView v;
    v.count = sys_->particle_count();
    v.position = sys_->positions().data();
    v.velocity = sys_->velocities().data();
    v.spin = sys_->spins().data();
    v.force = sys_->forces().data();
    v.moment = sys_->moments().data();
    v.radius = sys_->radii().data();
    v.agglomerate = sys_->agglomerates().data();
    v.motion = sys_->motion().data();
    v.inv_mass = sys_->inv_masses().data();
    v.inv_inertia = sys_->inv_inertias().data();
    return v;
  }
  void ReadBonds(std::vector<BondRecord>* out) const override { sys_->ReadBonds(out); }
  void ReadContacts(std::vector<ContactRecord>* out) const override { sys_->ReadContacts(out); }
  Vec3 gravity() const override { return sys_->gravity(); }

 private:
  std::unique_ptr<CpuSystem> sys_;
};

}  // namespace

absl::StatusOr<std::unique_ptr<Backend>> CreateCpuBackend(const SystemSpec& spec,
                                                          const BackendOptions& options) {
  absl::StatusOr<std::unique_ptr<CpuSystem>> sys = CpuSystem::Create(spec, options.threads);
  if (!sys.ok()) return sys.status();
  return std::unique_ptr<Backend>(new CpuBackend(*std::move(sys)));
}

}  // namespace bpmcal
