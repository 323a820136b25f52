// CpuSystem's reads for outputs (backend.h): bond statistics, per-bond and per-contact records.
// Off the step path; O(bonds + pairs + wall pairs), serial.
#include <algorithm>
#include <cmath>

#include "solver/backend/bond_stats.h"
#include "solver/backend/cpu/system.h"

namespace bpmcal {

BondStatistics CpuSystem::BondStats(const std::vector<double>& edges) const {
  return BinBondStats(
      bond_count(), [&](std::size_t b) { return bond_state(b); },
      [&](std::size_t b) { return bond_stress_[b]; }, edges);
}

void CpuSystem::ReadBonds(std::vector<BondRecord>* out) const {
  out->resize(bond_count());
  for (std::size_t b = 0; b < bond_count(); ++b) {
    BondRecord& r = (*out)[b];
    r.i = bond_i_[b];
    r.j = bond_j_[b];
    r.state = bond_state(b);
    const std::size_t j = bond_slots_ + b;  // the half on j
    r.force_i = {half_[b].f[0], half_[b].f[1], half_[b].f[2]};
    r.moment_i = {half_[b].m[0], half_[b].m[1], half_[b].m[2]};
    r.moment_j = {half_[j].m[0], half_[j].m[1], half_[j].m[2]};
    r.normal_strain = (Norm(x_[r.i] - x_[r.j]) - bond_.l0[b]) * bond_.inv_l0[b];
    r.normal_stress_pa = bond_stress_[b];
  }
}

void CpuSystem::ReadContacts(std::vector<ContactRecord>* out) const {
  out->clear();
  auto add = [&](std::uint32_t i, std::int32_t j, std::int32_t wall, Vec3 n, double overlap,
                 std::size_t slot) {
    ContactRecord r;
    r.i = i;
    r.j = j;
    r.wall = wall;
    r.normal = n;
    r.overlap_m = overlap;
    const Vec3 f{half_[slot].f[0], half_[slot].f[1], half_[slot].f[2]};
    r.normal_force = Dot(f, n) * n;
    r.tangential_force = f - r.normal_force;
    r.moment_i = {half_[slot].m[0], half_[slot].m[1], half_[slot].m[2]};
    out->push_back(r);
  };
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if (!(pair_active_[k] & kActive)) continue;
    const Pair& p = pairs_[k];
    Vec3 n;
    double overlap = 0.0;
    if (!SpherePairOverlap(x_[p.i], x_[p.j], radius_[p.i], radius_[p.j], &n, &overlap)) continue;
    add(p.i, static_cast<std::int32_t>(p.j), -1, n, overlap, contact_base_ + k);
  }
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
    const WallPair& wp = wall_pairs_[k];
    Vec3 n;
    const double overlap = WallOverlap(wp.wall, wp.i, &n);
    if (!(overlap > 0.0)) continue;
    add(wp.i, -1, static_cast<std::int32_t>(wp.wall), n, overlap, wall_base_ + k);
  }
}

}  // namespace bpmcal
