#include "solver/backend/cpu/system.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "solver/backend/cpu/simd.h"
#include "solver/model/integrator.h"
#include "solver/model/kinematics.h"

namespace bpmcal {

absl::StatusOr<std::unique_ptr<CpuSystem>> CpuSystem::Create(const SystemSpec& spec, int threads) {
  std::unique_ptr<CpuSystem> s(new CpuSystem());
  if (!(spec.time_step_s > 0.0)) return absl::InvalidArgumentError("time step must be > 0");
  if (!(spec.skin_m > 0.0)) return absl::InvalidArgumentError("Verlet skin must be > 0");
  s->dt_ = spec.time_step_s;
  s->skin_ = spec.skin_m;
  s->threads_ = threads > 0 ? threads : omp_get_max_threads();
  s->domain_min_ = spec.domain_min;
  s->domain_max_ = spec.domain_max;
  s->gravity_ = spec.gravity;
  s->rules_ = spec.rules;
  s->tally_.assign(s->threads_, OverlapTally{});
  s->SelectKernels();

  // Particles: the resolved arrays as they are (SystemSpec holds the invariants).
  const ParticleArrays& pa = spec.particles;
  const std::size_t n = pa.size();
  s->n_materials_ = spec.material_count();
  s->x_ = pa.position;
  s->v_ = pa.velocity;
  s->w_ = pa.spin;
  s->f_.assign(n, Vec3{});
  s->m_.assign(n, Vec3{});
  s->radius_ = pa.radius;
  s->mass_ = pa.mass;
  s->inv_mass_ = pa.inv_mass;
  s->inv_inertia_ = pa.inv_inertia;
  s->material_ = pa.material;
  s->agglomerate_ = pa.agglomerate;
  s->motion_ = pa.motion;
  s->prescribed_v_ = pa.prescribed_velocity;
  s->prescribed_w_ = pa.prescribed_spin;
  s->external_f_ = pa.external_force;
  s->external_m_ = pa.external_moment;
  for (std::size_t i = 0; i < n; ++i) {
    if (pa.material[i] >= s->n_materials_) {
      return absl::InvalidArgumentError(
          absl::StrCat("scene.particles[", i, "].material: no such material"));
    }
    s->r_max_ = std::max(s->r_max_, pa.radius[i]);
  }
  s->pp_params_ = spec.pp_params;
  s->walls_ = spec.walls;
  s->pw_params_ = spec.pw_params;
  s->wall_force_.assign(s->walls_.size(), Vec3{});

  // Bonds.
  s->bond_params_ = spec.bond_params;
  const std::size_t nb = spec.bond_count();
  s->bond_i_ = spec.bonds.i;
  s->bond_j_ = spec.bonds.j;
  s->bond_slots_ = (nb + kBondBlock - 1) / kBondBlock * kBondBlock;
  s->bond_.Resize(s->bond_slots_);
  s->bond_pi_.assign(s->bond_slots_, 0);
  s->bond_pj_.assign(s->bond_slots_, 0);
  s->bond_stress_.assign(s->bond_slots_, 0.0);
  s->contact_base_ = 2 * s->bond_slots_;
  s->half_.assign(s->contact_base_, HalfRow{});
  s->block_changed_.assign(s->bond_slots_ / kBondBlock, 0);
  for (std::size_t b = nb; b < s->bond_slots_; ++b) {  // padding: removed, never referenced
    s->bond_.state[b] = kBondRemoved;
    s->bond_.l0[b] = s->bond_.inv_l0[b] = 1.0;
    s->bond_.axis_z[b] = 1.0;
  }
  std::vector<std::uint32_t> degree(n + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    const std::uint32_t i = spec.bonds.i[b], j = spec.bonds.j[b];
    if (i >= n || j >= n || i == j) {
      return absl::InvalidArgumentError(absl::StrCat("scene.bonds[", b, "]: bad particle index"));
    }
    const BondShape& sh = spec.bonds.shape[b];
    BondArrays& a = s->bond_;
    a.l0[b] = sh.l0;
    a.inv_l0[b] = sh.inv_l0;
    a.ea[b] = sh.ea;
    a.k_t[b] = sh.k_t;
    a.k_tw[b] = sh.k_tw;
    a.k_be[b] = sh.k_be;
    a.c_n[b] = sh.c_n;
    a.c_t[b] = sh.c_t;
    a.axis_x[b] = spec.bonds.axis0[b].x;
    a.axis_y[b] = spec.bonds.axis0[b].y;
    a.axis_z[b] = spec.bonds.axis0[b].z;
    s->bond_pi_[b] = i;
    s->bond_pj_[b] = j;
    ++degree[i + 1];
    ++degree[j + 1];
  }
  // Bond incidence: particle -> its halves, bonds ascending (fixed for the run).
  s->bond_inc_start_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    s->bond_inc_start_[i + 1] = s->bond_inc_start_[i] + degree[i + 1];
  }
  s->bond_inc_.resize(s->bond_inc_start_[n]);
  {
    std::vector<std::uint32_t> at(s->bond_inc_start_.begin(), s->bond_inc_start_.end() - 1);
    for (std::size_t b = 0; b < nb; ++b) {
      s->bond_inc_[at[spec.bonds.i[b]]++] = static_cast<std::uint32_t>(b);
      s->bond_inc_[at[spec.bonds.j[b]]++] = static_cast<std::uint32_t>(s->bond_slots_ + b);
    }
  }
  s->bond_start_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) s->bond_start_[i + 1] = s->bond_start_[i] + degree[i + 1];
  s->bond_of_.resize(s->bond_start_[n]);
  std::vector<std::uint32_t> fill(s->bond_start_.begin(), s->bond_start_.end() - 1);
  for (std::size_t b = 0; b < nb; ++b) {
    const std::uint32_t i = s->bond_i_[b], j = s->bond_j_[b];
    s->bond_of_[fill[i]++] = {j, static_cast<std::uint32_t>(b)};
    s->bond_of_[fill[j]++] = {i, static_cast<std::uint32_t>(b)};
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::sort(s->bond_of_.begin() + s->bond_start_[i], s->bond_of_.begin() + s->bond_start_[i + 1]);
  }

  s->Rebuild();
  s->rebuilds_ = 0;  // the initial build is not a rebuild
  // Loads at t = 0 with no history increment (physics.md §2.3). A sliding contact would still
  // reset its spring to −(F_t − F_d)/k_t here; the springs start at zero, so they are set back
  // to zero: histories change only inside a step.
  s->history_dt_ = 0.0;
  s->ComputeLoads();
  s->history_dt_ = s->dt_;
  for (std::vector<double>* v : {&s->pair_sx_, &s->pair_sy_, &s->pair_sz_}) {
    std::fill(v->begin(), v->end(), 0.0);
  }
  std::fill(s->wall_spring_.begin(), s->wall_spring_.end(), Vec3{});
  return s;
}

int CpuSystem::FindWall(const std::string& name) const {
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    if (walls_[w].name == name) return static_cast<int>(w);
  }
  return -1;
}

void CpuSystem::StepInRegion(double* max_disp2_out, std::int64_t* bad_out) {
  const std::int64_t n = static_cast<std::int64_t>(x_.size());
  const double dt = dt_;
  const Vec3 g = gravity_;
  double& max_disp2 = *max_disp2_out;
  std::int64_t& bad = *bad_out;
  // Drift: deterministic per particle; max and min reductions are order-independent.
#pragma omp for schedule(static) reduction(max : max_disp2) reduction(min : bad)
  for (std::int64_t i = 0; i < n; ++i) {
    // On copies: the checks then read registers, not the stores just made (the compiler cannot
    // tell x_, v_ and w_ apart), so consecutive particles' checks overlap.
    Vec3 x = x_[i], v = v_[i], w = w_[i];
    KickDrift(motion_[i], f_[i], m_[i], inv_mass_[i], inv_inertia_[i], g, dt, prescribed_v_[i],
              prescribed_w_[i], &x, &v, &w);
    x_[i] = x;
    v_[i] = v;
    w_[i] = w;
    if (Diverged(x, v, w, domain_min_, domain_max_)) bad = std::min(bad, i);
    max_disp2 = std::max(max_disp2, Norm2(x - x_build_[i]));
  }
#pragma omp single
  {
    ++steps_;
    time_ = static_cast<double>(steps_) * dt_;  // no accumulated rounding in t
    if (bad == kNoParticle && (bond_state_changed_ || NeedsRebuild(max_disp2))) Rebuild();
  }
  if (bad == kNoParticle) LoadsInRegion();
}

std::int64_t CpuSystem::Step(std::string* cause) {
  constexpr std::int64_t kNone = kNoParticle;
  double max_disp2 = 0.0;
  std::int64_t bad = kNone;
  // One parallel region per step: drift, (serial) rebuild check, loads. Every thread sees the
  // same `bad` after the single's barrier, so all or none enter the load loops. With one
  // thread there is no region at all (the orphaned loops then run serially).
  if (threads_ == 1) {
    StepInRegion(&max_disp2, &bad);
  } else {
#pragma omp parallel num_threads(threads_)
    StepInRegion(&max_disp2, &bad);
  }
  if (bad != kNone) {
    if (cause != nullptr) {
      const Vec3 p = x_[bad];
      const double sum =
          p.x + p.y + p.z + v_[bad].x + v_[bad].y + v_[bad].z + w_[bad].x + w_[bad].y + w_[bad].z;
      *cause = std::isfinite(sum) ? absl::StrCat("particle ", bad, " left the domain at (", p.x,
                                                 ", ", p.y, ", ", p.z, ") m")
                                  : absl::StrCat("particle ", bad, " has a non-finite state");
    }
    return bad;
  }
  FinishLoads();
  return -1;
}

void CpuSystem::BondArrays::Resize(std::size_t n) {
  for (std::vector<double>* v : {&l0,     &inv_l0,  &ea,      &k_t,     &k_tw,  &k_be,   &c_n,
                                 &c_t,    &shear_x, &shear_y, &shear_z, &twist, &bend_x, &bend_y,
                                 &bend_z, &axis_x,  &axis_y,  &axis_z,  &state, &plastic}) {
    v->assign(n, 0.0);
  }
}

bool CpuSystem::ContactBlocked(std::int32_t bond) const {
  return bond >= 0 && BondBlocksContact(rules_.bonded_contact, static_cast<int>(bond_.state[bond]));
}

void CpuSystem::LoadsInRegion() {
  const std::int64_t nblocks = static_cast<std::int64_t>(bond_slots_ / kBondBlock);
  const std::int64_t nchunks =
      static_cast<std::int64_t>((pairs_.size() + kPairChunk - 1) / kPairChunk);
  const std::int64_t nwchunks =
      static_cast<std::int64_t>((wall_pairs_.size() + kPairChunk - 1) / kPairChunk);
  const std::size_t n = x_.size();
  // Each thread tallies into its own (cache-line aligned) slot; max and sum are
  // order-independent, so the report does not depend on the thread count.
  OverlapTally* tally = &tally_[omp_get_thread_num()];
#pragma omp for schedule(static) nowait
  for (std::int64_t blk = 0; blk < nblocks; ++blk) block_changed_[blk] = bond_kernel_(*this, blk);
#pragma omp for schedule(static) nowait
  for (std::int64_t c = 0; c < nchunks; ++c) pair_kernel_(*this, c, tally);
#pragma omp for schedule(static)
  for (std::int64_t c = 0; c < nwchunks; ++c) wall_kernel_(*this, c, tally);
  // Fixed-order reduction per particle (see the header's determinism note), in blocks of
  // kSumBlock particles; the enclosing region's closing barrier ends it.
  const std::int64_t nsum = static_cast<std::int64_t>((n + kSumBlock - 1) / kSumBlock);
#pragma omp for schedule(static) nowait
  for (std::int64_t c = 0; c < nsum; ++c) {
    const std::size_t q0 = c * (kSumBlock / 2);
    sum_kernel_(*this, q0, std::min(q0 + kSumBlock / 2, (n + 1) / 2));
  }
}

void CpuSystem::FinishLoads() {
  bool changed = false;
  for (std::uint8_t c : block_changed_) changed = changed || c != 0;
  // Only a state change can unblock a pair; with "always" no pair is ever blocked.
  bond_state_changed_ = changed && rules_.bonded_contact != BondedContactRule::kAlways;
  if (overlap_first_time_ < 0.0) {
    for (const OverlapTally& t : tally_) {
      if (t.contacts > 0) overlap_first_time_ = time_;
    }
  }
  for (Vec3& wf : wall_force_) wf = Vec3{};
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
    const std::size_t h = wall_base_ + k;
    wall_force_[wall_pairs_[k].wall] -= Vec3{half_[h].f[0], half_[h].f[1], half_[h].f[2]};
  }
}

OverlapReport CpuSystem::overlap_report() const {
  OverlapReport r;
  r.threshold_ratio = rules_.overlap_warning_ratio;
  for (const OverlapTally& t : tally_) {
    r.contacts += t.contacts;
    r.max_ratio = std::max(r.max_ratio, t.max_ratio);
  }
  r.first_time_s = overlap_first_time_;
  return r;
}

void CpuSystem::ComputeLoads() {
  if (threads_ == 1) {
    LoadsInRegion();
  } else {
#pragma omp parallel num_threads(threads_)
    LoadsInRegion();
  }
  FinishLoads();
}

}  // namespace bpmcal
