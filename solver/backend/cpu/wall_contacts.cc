// CpuSystem::WallContacts: the per-contact wall loads, read from the load slots the last load
// evaluation wrote (system.h: wall pairs own slots 2 (bonds + pairs + k)). Kept out of system.cc:
// nothing on the step path.
#include "solver/backend/cpu/system.h"

namespace bpmcal {

std::vector<WallContactLoad> CpuSystem::WallContacts(std::size_t w) const {
  std::vector<WallContactLoad> out;
  const std::size_t base = 2 * (bond_slots_ + pairs_.size());
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
    if (wall_pairs_[k].wall != w) continue;
    WallContactLoad c;
    if (!(WallOverlap(w, wall_pairs_[k].i, &c.normal) > 0.0)) continue;
    c.particle = wall_pairs_[k].i;
    c.force = slot_f_[base + 2 * k];
    out.push_back(c);
  }
  return out;
}

}  // namespace bpmcal
