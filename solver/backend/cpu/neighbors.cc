// Neighbour lists of the CPU backend: Verlet pair list, particle–wall candidates, the
// per-particle incidence CSR, and the rebuild rule.
//
// STALENESS BOUND (the one place it is written down). Let s be the skin, δ_i = |x_i − x_i^build|
// the displacement of particle i since the last build, δ = max_i δ_i, and Δ_w the distance a
// plane wall has moved along its normal since the last build (cylinders are fixed: Δ_w = 0).
// At a build, every particle pair with surface gap ≤ s and every particle–wall pair with gap ≤ s
// is listed. Since then, a pair's gap has shrunk by at most δ_i + δ_j ≤ 2δ and a particle–wall
// gap by at most δ + Δ_w. So no unlisted pair can touch while 2δ ≤ s and δ + max_w Δ_w ≤ s.
// The lists are rebuilt, before the loads are evaluated, on the first step where either bound
// is exceeded; hence every contact is always seen. (Rebuilds are rare: the piston at 3 mm/s and
// Δt = 5e-8 s moves 0.15 nm per step, i.e. one rebuild per ~1e5 steps for a 15 µm skin.)
// Pairs whose bond blocks contact (bonded_contact: intact bonds for after_yield, any bond for
// never) are left out of the list; a step in which any bond changes state triggers a rebuild
// before the next load evaluation, so an unblocked pair interacts from the step after its bond
// yielded (a lag of one Δt; bond states only ever move intact -> quasi-broken -> removed).
#include <algorithm>
#include <cmath>

#include "solver/backend/cpu/system.h"
#include "solver/model/kinematics.h"
#include "solver/model/neighbor_rule.h"

namespace bpmcal {

double CpuSystem::WallOverlap(std::size_t w, std::size_t i, Vec3* normal) const {
  // solver/model/kinematics.h: the plane moves with p(t) = p0 + v t.
  const CpuWall& wall = walls_[w];
  if (wall.kind == CpuWall::kPlane) {
    return PlaneOverlap(rules_.wall_contact, WallPoint(w), wall.normal, x_[i], radius_[i], normal);
  }
  return CylinderOverlap(wall.point, wall.radius, x_[i], radius_[i], normal);
}

bool CpuSystem::NeedsRebuild(double max_disp2) const {
  const double delta = std::sqrt(max_disp2);
  if (VerletListsStale(delta, 0.0, skin_)) return true;  // without walls first: cheap
  double wall_move = 0.0;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    if (walls_[w].kind != CpuWall::kPlane) continue;
    wall_move =
        std::max(wall_move, std::fabs(Dot(WallPoint(w) - wall_point_build_[w], walls_[w].normal)));
  }
  return VerletListsStale(delta, wall_move, skin_);
}

void CpuSystem::Rebuild() {
  ++rebuilds_;
  const std::size_t n = x_.size();
  // Particle pairs within r_i + r_j + s, ascending (i, j) (CellGrid's order). Springs of pairs
  // that persist are carried over by a merge of the two sorted lists.
  std::vector<Pair> fresh;
  fresh.reserve(pairs_.size() + 16);
  if (n > 1) {
    grid_.Build(x_.data(), n, 2.0 * r_max_ + skin_);
    grid_.ForEachPair([&](std::uint32_t i, std::uint32_t j, double dist) {
      if (dist > radius_[i] + radius_[j] + skin_) return;
      std::int32_t bond = -1;
      for (std::uint32_t e = bond_start_[i]; e < bond_start_[i + 1]; ++e) {
        if (bond_of_[e].first == j) {
          bond = static_cast<std::int32_t>(bond_of_[e].second);
          break;
        }
      }
      if (ContactBlocked(bond)) return;  // listed again at the rebuild after its bond yields
      fresh.push_back({i, j, bond});
    });
  }
  // Springs of persisting pairs, fresh order; the large-overlap flag of a persisting contact is
  // carried over with its spring. Slots are zeroed below, so every pair starts "active" (its
  // first use writes them).
  const std::size_t np = fresh.size();
  const std::size_t slots = (np + kPairPack - 1) / kPairPack * kPairPack;
  std::vector<double> sx(slots, 0.0), sy(slots, 0.0), sz(slots, 0.0);
  std::vector<std::uint8_t> active(slots, 0);
  std::fill(active.begin(), active.begin() + np, kActive);
  for (std::size_t a = 0, b = 0; a < np && b < pairs_.size();) {
    const auto ka = std::make_pair(fresh[a].i, fresh[a].j);
    const auto kb = std::make_pair(pairs_[b].i, pairs_[b].j);
    if (ka == kb) {
      active[a] = kActive | (pair_active_[b] & kOverlapCounted);
      sx[a] = pair_sx_[b];
      sy[a] = pair_sy_[b];
      sz[a++] = pair_sz_[b++];
    } else if (ka < kb) {
      ++a;
    } else {
      ++b;
    }
  }
  pairs_ = std::move(fresh);
  pair_slots_ = slots;
  pair_sx_ = std::move(sx);
  pair_sy_ = std::move(sy);
  pair_sz_ = std::move(sz);
  pair_active_ = std::move(active);
  for (std::vector<std::uint32_t>* v : {&pair_pi_, &pair_pj_, &pair_param_}) v->resize(slots);
  for (std::vector<double>* v : {&pair_ri_, &pair_rj_, &pair_reff_, &pair_meff_}) {
    v->resize(slots);
  }
  for (std::size_t k = 0; k < slots; ++k) {
    // Padding lanes repeat the last pair (any real pair keeps their arithmetic finite).
    const Pair& pr = pairs_[std::min(k, np - 1)];
    const std::uint32_t i = pr.i, j = pr.j;
    pair_pi_[k] = i;
    pair_pj_[k] = j;
    pair_ri_[k] = radius_[i];
    pair_rj_[k] = radius_[j];
    pair_reff_[k] = EffectiveRadius(radius_[i], radius_[j]);
    pair_meff_[k] = EffectiveMass(mass_[i], mass_[j]);
    pair_param_[k] = static_cast<std::uint32_t>(material_[i] * n_materials_ + material_[j]);
  }

  std::vector<WallPair> fresh_w;
  for (std::uint32_t w = 0; w < walls_.size(); ++w) {
    for (std::uint32_t i = 0; i < n; ++i) {
      Vec3 nrm;
      if (WallOverlap(w, i, &nrm) >= -skin_) fresh_w.push_back({w, i});
    }
  }
  std::vector<Vec3> springs_w(fresh_w.size());
  std::vector<std::uint8_t> counted_w(fresh_w.size(), 0);
  for (std::size_t a = 0, b = 0; a < fresh_w.size() && b < wall_pairs_.size();) {
    const auto ka = std::make_pair(fresh_w[a].wall, fresh_w[a].i);
    const auto kb = std::make_pair(wall_pairs_[b].wall, wall_pairs_[b].i);
    if (ka == kb) {
      counted_w[a] = wall_counted_[b];
      springs_w[a++] = wall_spring_[b++];
    } else if (ka < kb) {
      ++a;
    } else {
      ++b;
    }
  }
  wall_pairs_ = std::move(fresh_w);
  wall_spring_ = std::move(springs_w);
  wall_counted_ = std::move(counted_w);

  x_build_ = x_;
  wall_point_build_.resize(walls_.size());
  for (std::size_t w = 0; w < walls_.size(); ++w) wall_point_build_[w] = WallPoint(w);
  // Contact half-loads start at zero (the bond halves before contact_base_ are kept).
  wall_base_ = contact_base_ + 2 * pair_slots_;
  const std::size_t halves = wall_base_ + wall_pairs_.size() + kPairPack;
  half_.resize(halves);
  std::fill(half_.begin() + contact_base_, half_.end(), HalfRow{});
  BuildIncidence();
}

void CpuSystem::BuildIncidence() {
  // Each particle's bond halves (the static bond_inc_ lists), then its pairs ascending, then its
  // walls ascending.
  const std::size_t n = x_.size();
  const std::size_t np = pairs_.size();
  std::vector<std::uint32_t> count(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) count[i + 1] = bond_inc_start_[i + 1] - bond_inc_start_[i];
  for (const Pair& p : pairs_) {
    ++count[p.i + 1];
    ++count[p.j + 1];
  }
  for (const WallPair& p : wall_pairs_) ++count[p.i + 1];
  inc_start_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) inc_start_[i + 1] = inc_start_[i] + count[i + 1];
  inc_.resize(inc_start_[n]);
  std::vector<std::uint32_t> fill(inc_start_.begin(), inc_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t e = bond_inc_start_[i]; e < bond_inc_start_[i + 1]; ++e) {
      inc_[fill[i]++] = bond_inc_[e];
    }
  }
  for (std::size_t k = 0; k < np; ++k) {
    inc_[fill[pairs_[k].i]++] = static_cast<std::uint32_t>(contact_base_ + k);
    inc_[fill[pairs_[k].j]++] = static_cast<std::uint32_t>(contact_base_ + pair_slots_ + k);
  }
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
    inc_[fill[wall_pairs_[k].i]++] = static_cast<std::uint32_t>(wall_base_ + k);
  }
}

}  // namespace bpmcal
