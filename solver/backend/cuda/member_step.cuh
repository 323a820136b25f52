// The step of one member, written once over a thread team (team.cuh): run by one thread block
// per member in batch mode and by the whole grid in large-scene mode (batch_kernel.cu).
//
// Each step is the CPU backend's step (backend/cpu/system.cc) operation for operation:
// kick–drift, the rebuild test, the (rare) neighbour rebuild, bond/pair/wall loads into their
// own slots, the fixed-order gather per particle, wall forces summed in ascending pair order.
// The laws are the solver/model/ functions; with -fmad=false and IEEE division and sqrt on
// both sides a member follows the CPU's bits (tests/cuda/ check the agreement).
//
// Determinism: no float atomics. Team-wide reductions are integer max (of non-negative doubles'
// bit patterns), min and or, and integer counts; every float sum is a fixed serial loop. The
// neighbour candidates come from a brute-force scan (batch mode) or a cell grid (large scene,
// cell_grid.cuh); both give the same sorted lists.
//
// Barriers per step: three (after the kick–drift, after the loads, after the gather); every
// thread takes the rebuild and stop decisions itself from the same team-visible values, and the
// leader alone writes the member state. Device code only; included by batch_kernel.cu.
#pragma once

#include <cstdint>

#include "solver/backend/cuda/batch_layout.h"
#include "solver/backend/cuda/cell_grid.cuh"
#include "solver/backend/cuda/team.cuh"
#include "solver/model/integrator.h"
#include "solver/model/kinematics.h"
#include "solver/model/neighbor_rule.h"

namespace bpmcal::cuda {

constexpr std::uint8_t kActive = 1, kOverlapCounted = 2;  // CpuSystem's pair flags
constexpr int kNoBad = 0x7fffffff;

// Wall w's reference point at model time t (cylinders do not move: velocity 0).
__device__ __forceinline__ Vec3 WallPointOf(const DevWall& wall, double t) {
  return WallPointAt(wall.point, wall.velocity, t);
}

// Particle views: shared memory when the member fits (batch mode), else its global arrays.
struct Particles {
  Vec3 *x, *v, *w, *f, *m;
};

template <class Team>
struct Member {
  Team team;
  const MemberDesc& d;
  MemberState& st;
  const BatchArrays& a;
  Particles p;
  TeamVars& bv;
  std::uint32_t* scratch;

  __device__ std::uint64_t PairOff(std::uint32_t buffer) const {
    return 2 * d.pco + static_cast<std::uint64_t>(buffer) * d.pair_cap;
  }

  // CpuSystem::ContactBlocked with the bond's current state.
  __device__ bool Blocked(std::int32_t bond) const {
    if (bond < 0) return false;
    return BondBlocksContact(d.bonded_contact, static_cast<int>(a.bond_history[d.bo + bond].state));
  }

  __device__ std::int32_t FindBond(std::uint32_t i, std::uint32_t j) const {
    const std::uint32_t lo = a.bof_start[d.po1 + i], hi = a.bof_start[d.po1 + i + 1];
    for (std::uint32_t e = lo; e < hi; ++e) {
      const std::uint32_t partner = a.bof_partner[2 * d.bo + e];
      if (partner == j) return static_cast<std::int32_t>(a.bof_bond[2 * d.bo + e]);
      if (partner > j) break;
    }
    return -1;
  }

  __device__ double WallOverlapOf(std::uint32_t w, std::uint32_t i, double t, Vec3* normal) const {
    const DevWall& wall = d.walls[w];
    if (wall.kind == 0) {
      return PlaneOverlap(d.wall_side, WallPointOf(wall, t), wall.normal, p.x[i],
                          a.radius[d.po + i], normal);
    }
    return CylinderOverlap(wall.point, wall.radius, p.x[i], a.radius[d.po + i], normal);
  }

  // The rebuild test after the kick–drift (CpuSystem::NeedsRebuild and the bond-state rule),
  // from team-visible values: every thread gets the same answer.
  __device__ bool RebuildDue(double max_disp2, double t) const {
    if (st.bond_state_changed) return true;
    const double delta = sqrt(max_disp2);
    if (VerletListsStale(delta, 0.0, d.skin)) return true;  // without walls first, as the CPU
    double wall_move = 0.0;
    for (std::uint32_t w = 0; w < d.nw; ++w) {
      if (d.walls[w].kind != 0) continue;
      wall_move =
          fmax(wall_move,
               fabs(Dot(WallPointOf(d.walls[w], t) - st.wall_point_build[w], d.walls[w].normal)));
    }
    return VerletListsStale(delta, wall_move, d.skin);
  }

  // Neighbour lists, spring transfer and gather lists (CpuSystem::Rebuild); team-wide.
  __device__ void Rebuild(double t) {
    const std::uint32_t n = d.n, tid = team.rank(), nt = team.size();
    const std::uint32_t old_buf = st.cur, new_buf = 1 - st.cur;
    const std::uint64_t oo = PairOff(old_buf), no = PairOff(new_buf);
    const std::uint32_t old_np = st.npairs;
    const double cut2 = d.cutoff * d.cutoff;
    CellGridView grid;
    if constexpr (Team::kGrid) grid = BuildCells(team, a, bv, p.x, n, d.cutoff, scratch);
    // 1. Each particle lists its partners in ascending order (both sides of every pair), the
    //    CPU's criterion: |x_j − x_i|² ≤ cutoff² (the cell grid) and |x_j − x_i| ≤ r_i + r_j + s,
    //    computed as x_hi − x_lo like the grid; pairs whose bond blocks contact are left out.
    for (std::uint32_t i = tid; i < n; i += nt) {
      const Vec3 xi = p.x[i];
      const double ri = a.radius[d.po + i];
      std::uint32_t count = 0, own = 0;
      const std::uint64_t row = d.nbro + static_cast<std::uint64_t>(i) * d.nbr_cap;
      auto consider = [&](std::uint32_t q) -> bool {
        if (q == i) return true;
        const Vec3 diff = q > i ? p.x[q] - xi : xi - p.x[q];
        if (!(Norm2(diff) <= cut2)) return true;
        const double rq = a.radius[d.po + q];
        const double lim = q > i ? ri + rq + d.skin : rq + ri + d.skin;
        if (Norm(diff) > lim) return true;
        const std::int32_t bond = q > i ? FindBond(i, q) : FindBond(q, i);
        if (Blocked(bond)) return true;
        if (count == d.nbr_cap) {
          atomicOr(&bv.overflow, 1u);
          return false;
        }
        a.nbr_partner[row + count] = q;
        a.nbr_bond[row + count] = bond;
        ++count;
        if (q > i) ++own;
        return true;
      };
      if constexpr (Team::kGrid) {
        ForEachCellCandidate(grid, a, xi, consider);
        // Cells give the partners in no particular order: insertion sort (rows are short).
        for (std::uint32_t e = 1; e < count; ++e) {
          const std::uint32_t q = a.nbr_partner[row + e];
          const std::int32_t b = a.nbr_bond[row + e];
          std::uint32_t k = e;
          for (; k > 0 && a.nbr_partner[row + k - 1] > q; --k) {
            a.nbr_partner[row + k] = a.nbr_partner[row + k - 1];
            a.nbr_bond[row + k] = a.nbr_bond[row + k - 1];
          }
          a.nbr_partner[row + k] = q;
          a.nbr_bond[row + k] = b;
        }
      } else {
        for (std::uint32_t q = 0; q < n; ++q) {
          if (!consider(q)) break;
        }
      }
      a.nbr_count[d.po + i] = count;
      a.nbr_own[d.po + i] = own;
    }
    team.sync();
    if (bv.overflow) return;
    const std::uint32_t np =
        TeamExclusiveScan(team, a.nbr_own + d.po, a.nbr_base + d.po, n, scratch);
    if (np > d.pair_cap) {
      if (team.leader()) bv.overflow = 2;
      team.sync();
      return;
    }
    // 2. Owned pairs (i, q > i) at base(i) + rank; springs and the large-overlap flag carried
    //    from the old list (sorted by (i, j): binary search), as the CPU's merge does.
    for (std::uint32_t i = tid; i < n; i += nt) {
      const std::uint64_t row = d.nbro + static_cast<std::uint64_t>(i) * d.nbr_cap;
      const std::uint32_t count = a.nbr_count[d.po + i];
      std::uint32_t k = a.nbr_base[d.po + i];
      for (std::uint32_t e = 0; e < count; ++e) {
        const std::uint32_t q = a.nbr_partner[row + e];
        if (q < i) continue;
        a.pair_i[no + k] = i;
        a.pair_j[no + k] = q;
        a.pair_bond[no + k] = a.nbr_bond[row + e];
        Vec3 spring{};
        std::uint8_t flags = kActive;
        std::uint32_t lo = 0, hi = old_np;
        while (lo < hi) {
          const std::uint32_t mid = (lo + hi) / 2;
          const std::uint32_t mi = a.pair_i[oo + mid], mj = a.pair_j[oo + mid];
          if (mi < i || (mi == i && mj < q)) {
            lo = mid + 1;
          } else {
            hi = mid;
          }
        }
        if (lo < old_np && a.pair_i[oo + lo] == i && a.pair_j[oo + lo] == q) {
          spring = a.pair_spring[oo + lo];
          flags = kActive | (a.pair_flags[oo + lo] & kOverlapCounted);
        }
        a.pair_spring[no + k] = spring;
        a.pair_flags[no + k] = flags;
        const std::uint64_t s = d.pco + k;
        a.pair_fi[s] = a.pair_fj[s] = a.pair_mi[s] = a.pair_mj[s] = Vec3{};
        a.nbr_slot[row + e] = 2 * k;
        ++k;
      }
    }
    // Wall pairs: listed when the gap is ≤ s; a kept pair keeps its spring and flag.
    for (std::uint32_t e = tid; e < d.nw * n; e += nt) {
      const std::uint32_t w = e / n, i = e % n;
      Vec3 nrm;
      const bool listed = WallOverlapOf(w, i, t, &nrm) >= -d.skin;
      const std::uint64_t s = d.wpo + e;
      if (!(listed && a.wall_listed[s])) {
        a.wall_spring[s] = Vec3{};
        a.wall_counted[s] = 0;
      }
      a.wall_listed[s] = listed ? 1 : 0;
      a.wall_f[s] = a.wall_m[s] = Vec3{};
    }
    team.sync();
    // 3. The j side of each pair: find (q, i) among q's owned pairs (sorted by j).
    for (std::uint32_t i = tid; i < n; i += nt) {
      const std::uint64_t row = d.nbro + static_cast<std::uint64_t>(i) * d.nbr_cap;
      const std::uint32_t count = a.nbr_count[d.po + i];
      for (std::uint32_t e = 0; e < count; ++e) {
        const std::uint32_t q = a.nbr_partner[row + e];
        if (q > i) break;  // partners ascending: the rest are owned
        std::uint32_t lo = a.nbr_base[d.po + q], hi = lo + a.nbr_own[d.po + q];
        while (lo < hi) {
          const std::uint32_t mid = (lo + hi) / 2;
          if (a.pair_j[no + mid] < i) {
            lo = mid + 1;
          } else {
            hi = mid;
          }
        }
        a.nbr_slot[row + e] = 2 * lo + 1;
      }
      a.x_build[d.po + i] = p.x[i];
    }
    if (tid < d.nw) st.wall_point_build[tid] = WallPointOf(d.walls[tid], t);
    team.sync();
    // 4. The listed particles of each wall in ascending order, for the serial wall-force sum:
    //    positions by a scan of the listed flags into nbr_own (no longer needed: the gather
    //    reads nbr_count and nbr_slot only).
    std::uint32_t* pos = a.nbr_own + d.po;
    for (std::uint32_t w = 0; w < d.nw; ++w) {
      const std::uint64_t base = d.wpo + static_cast<std::uint64_t>(w) * n;
      const std::uint32_t count = TeamExclusiveScan(team, a.wall_listed + base, pos, n, scratch);
      for (std::uint32_t i = tid; i < n; i += nt) {
        if (a.wall_listed[base + i]) a.wall_list[base + pos[i]] = i;
      }
      if (team.leader()) st.wall_list_count[w] = count;
      team.sync();
    }
    if (team.leader()) {
      st.cur = new_buf;
      st.npairs = np;
    }
    team.sync();
  }

  // Loads at the current state with history increment hdt (CpuSystem::LoadsInRegion and the
  // wall sums of FinishLoads); team-wide, ends with a barrier. The leader then calls Finish.
  __device__ void Loads(double hdt, double t) {
    const std::uint32_t n = d.n, tid = team.rank(), nt = team.size();
    // Bonds.
    for (std::uint32_t b = tid; b < d.nb; b += nt) {
      const std::uint64_t gb = d.bo + b;
      const std::uint32_t i = a.bond_i[gb], j = a.bond_j[gb];
      BondHistory h = a.bond_history[gb];
      const double before = h.state;
      const BondLoads l = BeamBond(d.bond, a.bond_shape[gb], p.x[i], p.x[j], p.v[i], p.v[j], p.w[i],
                                   p.w[j], hdt, &h);
      a.bond_history[gb] = h;
      a.bond_stress[gb] = l.normal_stress;
      a.bond_f[gb] = l.force_i;
      a.bond_mi[gb] = l.moment_i;
      a.bond_mj[gb] = l.moment_j;
      if (h.state != before) bv.changed = 1;
    }
    // Largest overlap ratio of this thread's contacts (non-negative: ordered as integers).
    unsigned long long ratio_bits = 0;
    auto tally = [&](double ratio) {
      if (ratio > 0.0) {
        const unsigned long long r = static_cast<unsigned long long>(__double_as_longlong(ratio));
        ratio_bits = r > ratio_bits ? r : ratio_bits;
      }
    };
    // Particle pairs (CpuSystem::ComputePair).
    const std::uint64_t po = PairOff(st.cur);
    const std::uint32_t np = st.npairs;
    for (std::uint32_t k = tid; k < np; k += nt) {
      const std::uint32_t i = a.pair_i[po + k], j = a.pair_j[po + k];
      const std::uint64_t s = d.pco + k;
      const double ri = a.radius[d.po + i], rj = a.radius[d.po + j];
      std::uint8_t flags = a.pair_flags[po + k];
      Vec3 nrm;
      double overlap = 0.0;
      if (!SpherePairOverlap(p.x[i], p.x[j], ri, rj, &nrm, &overlap)) {
        if (flags) {  // separated: history dropped, slots zero (written once)
          a.pair_flags[po + k] = 0;
          a.pair_spring[po + k] = Vec3{};
          a.pair_fi[s] = a.pair_fj[s] = a.pair_mi[s] = a.pair_mj[s] = Vec3{};
        }
        continue;
      }
      const double ratio = overlap / fmin(ri, rj);
      tally(ratio);
      flags |= kActive;
      if (ratio > d.overlap_warning_ratio && !(flags & kOverlapCounted)) {
        flags |= kOverlapCounted;
        atomicAdd(&bv.overlap_new, 1ull);
      }
      a.pair_flags[po + k] = flags;
      const ContactKinematics c = PairKinematics(nrm, overlap, ri, rj, a.mass[d.po + i],
                                                 a.mass[d.po + j], p.v[i], p.w[i], p.v[j], p.w[j]);
      Vec3 spring = a.pair_spring[po + k];
      const ContactParams& cp = a.pp[d.ppo + a.material[d.po + i] * d.nm + a.material[d.po + j]];
      const ContactLoads l = HertzMindlinContact(cp, c, hdt, &spring);
      a.pair_spring[po + k] = spring;
      a.pair_fi[s] = l.force_i;
      a.pair_mi[s] = l.moment_i;
      a.pair_fj[s] = -l.force_i;
      a.pair_mj[s] = l.moment_j;
    }
    // Wall pairs (CpuSystem::ComputeWallPair), listed entries only.
    for (std::uint32_t e = tid; e < d.nw * n; e += nt) {
      const std::uint64_t s = d.wpo + e;
      if (!a.wall_listed[s]) continue;
      const std::uint32_t w = e / n, i = e % n;
      Vec3 normal;
      const double overlap = WallOverlapOf(w, i, t, &normal);
      if (!(overlap > 0.0)) {
        a.wall_spring[s] = Vec3{};
        a.wall_counted[s] = 0;
        a.wall_f[s] = a.wall_m[s] = Vec3{};
        continue;
      }
      const double ri = a.radius[d.po + i];
      const double ratio = overlap / ri;
      tally(ratio);
      if (ratio > d.overlap_warning_ratio && !a.wall_counted[s]) {
        a.wall_counted[s] = kOverlapCounted;
        atomicAdd(&bv.overlap_new, 1ull);
      }
      const DevWall& wall = d.walls[w];
      const ContactKinematics c = WallKinematics(normal, overlap, ri, a.mass[d.po + i], p.v[i],
                                                 p.w[i], wall.kind == 0 ? wall.velocity : Vec3{});
      Vec3 spring = a.wall_spring[s];
      const ContactLoads l =
          HertzMindlinContact(a.pw[d.pwo + w * d.nm + a.material[d.po + i]], c, hdt, &spring);
      a.wall_spring[s] = spring;
      a.wall_f[s] = l.force_i;
      a.wall_m[s] = l.moment_i;
    }
    TeamMax(team, &bv.overlap_max_bits, ratio_bits);
    team.sync();
    // Fixed-order gather: bonds (bond index ascending), pairs ascending, walls ascending.
    for (std::uint32_t i = tid; i < n; i += nt) {
      Vec3 f{}, m{};
      const std::uint32_t b0 = a.binc_start[d.po1 + i], b1 = a.binc_start[d.po1 + i + 1];
      for (std::uint32_t e = b0; e < b1; ++e) {
        const std::uint32_t slot = a.binc[2 * d.bo + e];
        const std::uint64_t gb = d.bo + (slot >> 1);
        if (slot & 1) {
          f += -a.bond_f[gb];
          m += a.bond_mj[gb];
        } else {
          f += a.bond_f[gb];
          m += a.bond_mi[gb];
        }
      }
      const std::uint64_t row = d.nbro + static_cast<std::uint64_t>(i) * d.nbr_cap;
      const std::uint32_t count = a.nbr_count[d.po + i];
      for (std::uint32_t e = 0; e < count; ++e) {
        const std::uint32_t slot = a.nbr_slot[row + e];
        const std::uint64_t s = d.pco + (slot >> 1);
        if (slot & 1) {
          f += a.pair_fj[s];
          m += a.pair_mj[s];
        } else {
          f += a.pair_fi[s];
          m += a.pair_mi[s];
        }
      }
      for (std::uint32_t w = 0; w < d.nw; ++w) {
        const std::uint64_t s = d.wpo + static_cast<std::uint64_t>(w) * n + i;
        if (!a.wall_listed[s]) continue;
        f += a.wall_f[s];
        m += a.wall_m[s];
      }
      const std::uint64_t gi = d.po + i;
      const std::uint8_t motion = a.motion[gi];
      if (motion & kMotionExternalLoad) {  // read only where used (same bits)
        AddExternalLoad(motion, a.external_f[gi], a.external_m[gi], &f, &m);
      }
      p.f[i] = f;
      p.m[i] = m;
    }
    // Wall forces: ascending particle order, one thread per wall (CpuSystem::FinishLoads).
    if (tid < d.nw) {
      Vec3 wf{};
      const std::uint64_t base = d.wpo + static_cast<std::uint64_t>(tid) * n;
      const std::uint32_t count = st.wall_list_count[tid];
      for (std::uint32_t k = 0; k < count; ++k) wf -= a.wall_f[base + a.wall_list[base + k]];
      st.wall_force[tid] = wf;
    }
    team.sync();
  }

  // Leader only, after Loads: the step's bond-state and overlap bookkeeping (FinishLoads).
  __device__ void Finish(double t) const {
    // Only a state change can unblock a pair; with "always" no pair is ever blocked.
    st.bond_state_changed = bv.changed && d.bonded_contact != BondedContactRule::kAlways ? 1 : 0;
    bv.changed = 0;
    st.overlap_contacts += bv.overlap_new;
    bv.overlap_new = 0;
    const double r = __longlong_as_double(static_cast<long long>(bv.overlap_max_bits));
    if (r > st.overlap_max_ratio) st.overlap_max_ratio = r;
    if (st.overlap_first_time < 0.0 && st.overlap_contacts > 0) st.overlap_first_time = t;
  }

  // The lowest watch that fires at the current wall forces, or -1.
  __device__ int FiredWatch(const DevWatch* watches) const {
    for (std::uint32_t k = 0; k < d.n_watches; ++k) {
      const DevWatch& wt = watches[k];
      const Vec3 f = st.wall_force[wt.wall];
      const double c = wt.axis == 0 ? f.x : wt.axis == 1 ? f.y : f.z;
      if (wt.sign * c >= wt.threshold) return static_cast<int>(k);
    }
    return -1;
  }
};

// One launch of one member by `team`: init = the first build and the loads at t = 0 (no step);
// otherwise steps until the target step, a watch, a divergence or a full list. d: the member's
// descriptor, already in the caller's shared memory; smem: dynamic shared memory for the
// particle state (batch mode, d.use_shared), else unused.
template <class Team>
__device__ void RunMember(const Team& team, const BatchArrays& a, std::uint32_t member, bool init,
                          TeamVars& bv, std::uint32_t* scratch, const MemberDesc& d, double* smem) {
  MemberState& st = a.state[member];
  if (team.leader() && st.status == kMemberWatch) {  // a watch ends one launch, not the member
    st.status = kMemberRunning;
    st.fired_watch = -1;
  }
  team.sync();
  if (st.status != kMemberRunning) return;
  const std::uint64_t target = a.target_step[member];
  if (!init && st.steps >= target) return;
  std::uint64_t steps = st.steps;  // every thread's copy; the leader writes st.steps
  const std::uint32_t n = d.n, tid = team.rank(), nt = team.size();
  Particles p{a.x + d.po, a.v + d.po, a.w + d.po, a.f + d.po, a.m + d.po};
  bool shared = false;
  if constexpr (!Team::kGrid) shared = d.use_shared != 0;
  if (shared) {
    Vec3* s = reinterpret_cast<Vec3*>(smem);
    Particles sp{s, s + n, s + 2 * n, s + 3 * n, s + 4 * n};
    for (std::uint32_t i = tid; i < n; i += nt) {
      sp.x[i] = p.x[i];
      sp.v[i] = p.v[i];
      sp.w[i] = p.w[i];
      sp.f[i] = p.f[i];
      sp.m[i] = p.m[i];
    }
    p = sp;
  }
  if (team.leader()) {
    bv.changed = 0;
    bv.overflow = 0;
    bv.overlap_new = 0;
    bv.overlap_max_bits =
        static_cast<unsigned long long>(__double_as_longlong(st.overlap_max_ratio));
    for (int k = 0; k < 2; ++k) {
      bv.max_disp2_bits[k] = 0;
      bv.bad[k] = kNoBad;
    }
  }
  team.sync();
  Member<Team> mb{team, d, st, a, p, bv, scratch};
  if (init) {
    // Create: the first build and the loads at t = 0 without history increment; the springs
    // are then emptied (CpuSystem::Create, physics.md §2.3).
    mb.Rebuild(0.0);
    if (bv.overflow) {
      if (team.leader()) {
        st.status = kMemberOverflow;
        st.overflow_what = bv.overflow;
      }
    } else {
      if (team.leader()) st.rebuilds = 0;
      mb.Loads(0.0, 0.0);
      if (team.leader()) mb.Finish(0.0);
      const std::uint64_t po = mb.PairOff(st.cur);
      for (std::uint32_t k = tid; k < st.npairs; k += nt) a.pair_spring[po + k] = Vec3{};
      for (std::uint32_t e = tid; e < d.nw * n; e += nt) a.wall_spring[d.wpo + e] = Vec3{};
    }
  } else {
    const double dt = d.dt;
    const DevWatch* watches = a.watches + static_cast<std::uint64_t>(member) * kMaxWatches;
    while (true) {
      const int slot = static_cast<int>(steps & 1);
      // Kick–drift and the divergence test (CpuSystem::Step).
      unsigned long long disp_bits = 0;
      for (std::uint32_t i = tid; i < n; i += nt) {
        const std::uint64_t gi = d.po + i;
        Vec3 v = p.v[i], w = p.w[i], x = p.x[i];
        // The prescribed values are read only where KickDrift uses them (same bits, 48 B less a
        // free particle).
        const std::uint8_t motion = a.motion[gi];
        const Vec3 pv = motion & kMotionPrescribedVelocity ? a.prescribed_v[gi] : Vec3{};
        const Vec3 pw = motion & kMotionPrescribedSpin ? a.prescribed_w[gi] : Vec3{};
        KickDrift(motion, p.f[i], p.m[i], a.inv_mass[gi], a.inv_inertia[gi], d.gravity, dt, pv, pw,
                  &x, &v, &w);
        p.v[i] = v;
        p.w[i] = w;
        p.x[i] = x;
        if (Diverged(x, v, w, d.domain_min, d.domain_max)) {
          atomicMin(&bv.bad[slot], static_cast<int>(i));
        }
        const double disp2 = Norm2(x - a.x_build[gi]);
        const unsigned long long b = static_cast<unsigned long long>(__double_as_longlong(disp2));
        if (disp2 > 0.0 && b > disp_bits) disp_bits = b;
      }
      TeamMax(team, &bv.max_disp2_bits[slot], disp_bits);
      team.sync();
      steps += 1;
      const double t = static_cast<double>(steps) * dt;  // no accumulated rounding in t
      const int bad = bv.bad[slot];
      if (team.leader()) {
        st.steps = steps;
        // The other parity's slots were last read before the previous step's loads barrier
        // and are next written after this step's last barrier: reset them for the next step.
        bv.max_disp2_bits[1 - slot] = 0;
        bv.bad[1 - slot] = kNoBad;
      }
      if (bad != kNoBad) {
        if (team.leader()) {
          const std::uint32_t i = static_cast<std::uint32_t>(bad);
          const Vec3 x = p.x[i], v = p.v[i], w = p.w[i];
          const double sum = x.x + x.y + x.z + v.x + v.y + v.z + w.x + w.y + w.z;
          st.status = kMemberDiverged;
          st.bad_particle = i;
          st.bad_cause = sum - sum == 0.0 ? 2 : 1;  // finite: it left the domain
        }
        break;
      }
      const double max_disp2 =
          __longlong_as_double(static_cast<long long>(bv.max_disp2_bits[slot]));
      if (mb.RebuildDue(max_disp2, t)) {
        if (team.leader()) st.rebuilds += 1;
        mb.Rebuild(t);
        if (bv.overflow) {
          if (team.leader()) {
            st.status = kMemberOverflow;
            st.overflow_what = bv.overflow;
          }
          break;
        }
      }
      mb.Loads(dt, t);
      const int fired = mb.FiredWatch(watches);
      if (team.leader()) {
        mb.Finish(t);
        if (fired >= 0) {
          st.status = kMemberWatch;
          st.fired_watch = fired;
        }
      }
      if (fired >= 0 || steps >= target) break;
    }
  }
  team.sync();
  if (shared) {
    Particles g{a.x + d.po, a.v + d.po, a.w + d.po, a.f + d.po, a.m + d.po};
    for (std::uint32_t i = tid; i < n; i += nt) {
      g.x[i] = p.x[i];
      g.v[i] = p.v[i];
      g.w[i] = p.w[i];
      g.f[i] = p.f[i];
      g.m[i] = p.m[i];
    }
  }
}

}  // namespace bpmcal::cuda
