// The Verlet-list staleness bound, written once for every backend (the derivation is in
// solver/backend/cpu/neighbors.cc's header comment). Host/device (BPMCAL_HD).
#pragma once

#include "solver/model/hd.h"

namespace bpmcal {

// Lists built with skin s [m] (every pair and particle–wall pair with surface gap ≤ s listed)
// stay complete while 2 δ ≤ s and δ + Δ_w ≤ s, with δ the largest particle displacement since
// the build and Δ_w the largest normal travel of a plane wall since the build [m]. True when a
// rebuild is due before the next load evaluation.
BPMCAL_HD BPMCAL_INLINE bool VerletListsStale(double max_displacement, double max_wall_travel,
                                              double skin) {
  return 2.0 * max_displacement > skin || max_displacement + max_wall_travel > skin;
}

}  // namespace bpmcal
