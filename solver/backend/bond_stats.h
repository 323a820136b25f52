// Bond statistics from per-bond states and normal stresses, shared by every backend's
// SceneReader::BondStats (backend.h states the binning). Host-only.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "solver/backend/backend.h"
#include "solver/model/aerogel_law.h"

namespace bpmcal {

// state(b) -> BondState value, stress(b) -> σ [Pa], for b < n; edges ascending, >= 2 values.
template <class State, class Stress>
BondStatistics BinBondStats(std::size_t n, State state, Stress stress,
                            const std::vector<double>& edges) {
  BondStatistics s;
  const std::size_t bins = edges.size() - 1;
  s.histogram.assign(bins, 0);
  const double lo = edges.front(), width = (edges.back() - edges.front()) / bins;
  for (std::size_t b = 0; b < n; ++b) {
    const std::uint8_t st = state(b);
    ++s.count[st < 4 ? st : 3];
    if (st == kBondRemoved) continue;
    const double x = (stress(b) - lo) / width;
    const long k = x < 0.0 ? 0 : std::min(static_cast<long>(x), static_cast<long>(bins) - 1);
    ++s.histogram[k];
  }
  return s;
}

}  // namespace bpmcal
