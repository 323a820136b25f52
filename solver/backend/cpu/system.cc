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
  s->bond_slots_ = (nb + 3) / 4 * 4;
  s->bond_.Resize(s->bond_slots_);
  s->bond_pi_.assign(s->bond_slots_, 0);
  s->bond_pj_.assign(s->bond_slots_, 0);
  s->bond_stress_.assign(s->bond_slots_, 0.0);
  s->block_changed_.assign(s->bond_slots_ / 4, 0);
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
  std::fill(s->pair_spring_.begin(), s->pair_spring_.end(), Vec3{});
  std::fill(s->wall_spring_.begin(), s->wall_spring_.end(), Vec3{});
  return s;
}

int CpuSystem::FindWall(const std::string& name) const {
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    if (walls_[w].name == name) return static_cast<int>(w);
  }
  return -1;
}

std::int64_t CpuSystem::Step(std::string* cause) {
  const std::int64_t n = static_cast<std::int64_t>(x_.size());
  const double dt = dt_;
  const Vec3 g = gravity_;
  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  double max_disp2 = 0.0;
  std::int64_t bad = kNone;
  // One parallel region per step: drift, (serial) rebuild check, loads. Every thread sees the
  // same `bad` after the single's barrier, so all or none enter the load loops.
#pragma omp parallel num_threads(threads_)
  {
    // Drift: deterministic per particle; max and min reductions are order-independent.
#pragma omp for schedule(static) reduction(max : max_disp2) reduction(min : bad)
    for (std::int64_t i = 0; i < n; ++i) {
      KickDrift(motion_[i], f_[i], m_[i], inv_mass_[i], inv_inertia_[i], g, dt, prescribed_v_[i],
                prescribed_w_[i], &x_[i], &v_[i], &w_[i]);
      if (Diverged(x_[i], v_[i], w_[i], domain_min_, domain_max_)) bad = std::min(bad, i);
      max_disp2 = std::max(max_disp2, Norm2(x_[i] - x_build_[i]));
    }
#pragma omp single
    {
      ++steps_;
      time_ = static_cast<double>(steps_) * dt_;  // no accumulated rounding in t
      if (bad == kNone && (bond_state_changed_ || NeedsRebuild(max_disp2))) Rebuild();
    }
    if (bad == kNone) LoadsInRegion();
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

// flatten: the law is inlined whole (so the packs stay in registers); target_clones: an AVX2
// build of this function is picked at load time where the CPU has it (identical results: the
// same IEEE operations lane by lane, no FMA), the baseline x86-64 build elsewhere.
__attribute__((flatten, target_clones("avx2", "default"))) bool CpuSystem::ComputeBondBlock(
    std::size_t block) {
  const std::size_t b0 = 4 * block;
  const std::uint32_t* pi = &bond_pi_[b0];
  const std::uint32_t* pj = &bond_pj_[b0];
  auto gather = [&](const std::vector<Vec3>& a, const std::uint32_t* idx) {
    V3Generic<D4> r;
    for (int l = 0; l < 4; ++l) {
      const Vec3& p = a[idx[l]];
      r.x.v[l] = p.x;
      r.y.v[l] = p.y;
      r.z.v[l] = p.z;
    }
    return r;
  };
  BondArrays& a = bond_;
  auto load3 = [&](const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& z) {
    return V3Generic<D4>{D4::Load(&x[b0]), D4::Load(&y[b0]), D4::Load(&z[b0])};
  };
  BondShapeT<D4> sh;
  sh.l0 = D4::Load(&a.l0[b0]);
  sh.inv_l0 = D4::Load(&a.inv_l0[b0]);
  sh.ea = D4::Load(&a.ea[b0]);
  sh.k_t = D4::Load(&a.k_t[b0]);
  sh.k_tw = D4::Load(&a.k_tw[b0]);
  sh.k_be = D4::Load(&a.k_be[b0]);
  sh.c_n = D4::Load(&a.c_n[b0]);
  sh.c_t = D4::Load(&a.c_t[b0]);
  BondHistoryT<D4> h;
  h.shear = load3(a.shear_x, a.shear_y, a.shear_z);
  h.twist = D4::Load(&a.twist[b0]);
  h.bend = load3(a.bend_x, a.bend_y, a.bend_z);
  h.axis = load3(a.axis_x, a.axis_y, a.axis_z);
  const D4 state_before = D4::Load(&a.state[b0]);
  h.state = state_before;
  h.plastic = D4::Load(&a.plastic[b0]);
  const BondLoadsT<D4> l =
      BeamBondT<D4>(bond_params_, sh, gather(x_, pi), gather(x_, pj), gather(v_, pi),
                    gather(v_, pj), gather(w_, pi), gather(w_, pj), history_dt_, &h);
  h.shear.x.Store(&a.shear_x[b0]);
  h.shear.y.Store(&a.shear_y[b0]);
  h.shear.z.Store(&a.shear_z[b0]);
  h.twist.Store(&a.twist[b0]);
  h.bend.x.Store(&a.bend_x[b0]);
  h.bend.y.Store(&a.bend_y[b0]);
  h.bend.z.Store(&a.bend_z[b0]);
  h.axis.x.Store(&a.axis_x[b0]);
  h.axis.y.Store(&a.axis_y[b0]);
  h.axis.z.Store(&a.axis_z[b0]);
  h.state.Store(&a.state[b0]);
  h.plastic.Store(&a.plastic[b0]);
  l.normal_stress.Store(&bond_stress_[b0]);
  for (int lane = 0; lane < 4; ++lane) {
    const std::size_t s = 2 * (b0 + lane);
    const Vec3 f{l.force_i.x.v[lane], l.force_i.y.v[lane], l.force_i.z.v[lane]};
    slot_f_[s] = f;
    slot_f_[s + 1] = -f;
    slot_m_[s] = {l.moment_i.x.v[lane], l.moment_i.y.v[lane], l.moment_i.z.v[lane]};
    slot_m_[s + 1] = {l.moment_j.x.v[lane], l.moment_j.y.v[lane], l.moment_j.z.v[lane]};
  }
  const M4 changed = Not(h.state == state_before);
  return (changed.v[0] | changed.v[1] | changed.v[2] | changed.v[3]) != 0;
}

bool CpuSystem::ContactBlocked(std::int32_t bond) const {
  return bond >= 0 && BondBlocksContact(rules_.bonded_contact, static_cast<int>(bond_.state[bond]));
}

__attribute__((flatten)) void CpuSystem::ComputePair(std::size_t k, OverlapTally* tally) {
  const Pair& pr = pairs_[k];
  const std::size_t s = 2 * (bond_slots_ + k);
  // Pairs whose bond blocks contact are not in the list (Rebuild), and bond states only move
  // towards less blocking, so a listed pair never needs its bond's state here (which lets the
  // pair loop run concurrently with the bond loop).
  const std::uint32_t i = pr.i, j = pr.j;
  ContactKinematics c;
  if (!SpherePairOverlap(x_[i], x_[j], radius_[i], radius_[j], &c.n, &c.overlap)) {
    // Separated: history dropped, slots zero. A pair that was already
    // inactive has zero slots and spring, so nothing is written (saves stores in the hot loop).
    if (pair_active_[k]) {
      pair_active_[k] = 0;
      pair_spring_[k] = Vec3{};
      slot_f_[s] = slot_m_[s] = slot_f_[s + 1] = slot_m_[s + 1] = Vec3{};
    }
    return;
  }
  const double ratio = c.overlap / std::min(radius_[i], radius_[j]);
  tally->max_ratio = std::max(tally->max_ratio, ratio);
  std::uint8_t flags = pair_active_[k] | kActive;
  if (ratio > rules_.overlap_warning_ratio && !(flags & kOverlapCounted)) {
    flags |= kOverlapCounted;
    ++tally->contacts;
  }
  pair_active_[k] = flags;
  c = PairKinematics(c.n, c.overlap, radius_[i], radius_[j], mass_[i], mass_[j], v_[i], w_[i],
                     v_[j], w_[j]);
  const ContactLoads l = HertzMindlinContact(pp_params_[material_[i] * n_materials_ + material_[j]],
                                             c, history_dt_, &pair_spring_[k]);
  slot_f_[s] = l.force_i;
  slot_m_[s] = l.moment_i;
  slot_f_[s + 1] = -l.force_i;
  slot_m_[s + 1] = l.moment_j;
}

__attribute__((flatten)) void CpuSystem::ComputeWallPair(std::size_t k, OverlapTally* tally) {
  const WallPair& wp = wall_pairs_[k];
  const std::size_t s = 2 * (bond_slots_ + pairs_.size() + k);
  Vec3 normal;
  const double overlap = WallOverlap(wp.wall, wp.i, &normal);
  if (!(overlap > 0.0)) {
    wall_spring_[k] = Vec3{};
    wall_counted_[k] = 0;
    slot_f_[s] = slot_m_[s] = Vec3{};
    return;
  }
  const std::uint32_t i = wp.i;
  const double ratio = overlap / radius_[i];
  tally->max_ratio = std::max(tally->max_ratio, ratio);
  if (ratio > rules_.overlap_warning_ratio && !wall_counted_[k]) {
    wall_counted_[k] = kOverlapCounted;
    ++tally->contacts;
  }
  const CpuWall& wall = walls_[wp.wall];
  const ContactKinematics c = WallKinematics(normal, overlap, radius_[i], mass_[i], v_[i], w_[i],
                                             wall.kind == CpuWall::kPlane ? wall.velocity : Vec3{});
  const ContactLoads l = HertzMindlinContact(pw_params_[wp.wall * n_materials_ + material_[i]], c,
                                             history_dt_, &wall_spring_[k]);
  slot_f_[s] = l.force_i;
  slot_m_[s] = l.moment_i;
}

void CpuSystem::LoadsInRegion() {
  const std::int64_t nblocks = static_cast<std::int64_t>(bond_slots_ / 4);
  const std::int64_t np = static_cast<std::int64_t>(pairs_.size());
  const std::int64_t nw = static_cast<std::int64_t>(wall_pairs_.size());
  const std::int64_t n = static_cast<std::int64_t>(x_.size());
  // Each thread tallies into its own (cache-line aligned) slot; max and sum are
  // order-independent, so the report does not depend on the thread count.
  OverlapTally* tally = &tally_[omp_get_thread_num()];
#pragma omp for schedule(static) nowait
  for (std::int64_t blk = 0; blk < nblocks; ++blk) block_changed_[blk] = ComputeBondBlock(blk);
#pragma omp for schedule(static) nowait
  for (std::int64_t k = 0; k < np; ++k) ComputePair(k, tally);
#pragma omp for schedule(static)
  for (std::int64_t k = 0; k < nw; ++k) ComputeWallPair(k, tally);
    // Fixed-order reduction per particle (see the header's determinism note); the enclosing
    // region's closing barrier ends it.
#pragma omp for schedule(static) nowait
  for (std::int64_t i = 0; i < n; ++i) {
    Vec3 f, m;
    for (std::uint32_t e = inc_start_[i]; e < inc_start_[i + 1]; ++e) {
      f += slot_f_[inc_[e]];
      m += slot_m_[inc_[e]];
    }
    AddExternalLoad(motion_[i], external_f_[i], external_m_[i], &f, &m);
    f_[i] = f;
    m_[i] = m;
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
  const std::size_t base = 2 * (bond_slots_ + pairs_.size());
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
    wall_force_[wall_pairs_[k].wall] -= slot_f_[base + 2 * k];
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
#pragma omp parallel num_threads(threads_)
  LoadsInRegion();
  FinishLoads();
}

}  // namespace bpmcal
