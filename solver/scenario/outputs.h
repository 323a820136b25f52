// Output recorders of one run (physics.md §3): the compaction curve with a capped number of
// points, bond statistics with a fixed-bin stress histogram, dynamic-run state samples.
#pragma once

#include <cstdint>
#include <vector>

#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"
#include "solver/backend/backend.h"

namespace bpmcal::internal {

// Histogram edges [Pa]: `bins` (default 40) equal bins on [min_pa, max_pa]; when both are 0 the
// range is [−2 E_b ε_y, +2 E_b ε_y] (twice the compressive yield stress each way; with
// ε_y = 0 it is ±E_b × 0.1).
std::vector<double> HistogramEdges(const v1::BondHistogram& h, const BondParams& law);

// Appends one bond-statistics sample of the system's current state.
void AddBondSample(const SceneReader& sys, const std::vector<double>& edges, double displacement_m,
                   v1::SimulationResult* result);

// Appends one state sample (chosen particles, empty = all; every wall's force; every bond and
// touching contact when dyn asks for them). Velocities and spins are synchronised with the
// positions (SynchronizedVelocity, solver/model/integrator.h).
void AddStateSample(const SceneReader& sys, const v1::DynamicRun& dyn,
                    v1::SimulationResult* result);

// Compaction curve sampled every `increment` of displacement, thinned to at most `max_points`:
// when full, every other point is dropped and the increment doubles (deterministic).
class CurveRecorder {
 public:
  CurveRecorder(double increment, std::uint32_t max_points)
      : increment_(increment), max_points_(max_points < 2 ? 2 : max_points) {}
  // Records `p` if its displacement reached the next sample (or `force` is true).
  void Offer(const v1::CurvePoint& p, bool force, v1::SimulationResult* result);
  // True when Offer(p with this displacement, force = false) would record a point: what the run
  // driver uses to find the step of the next point in advance.
  bool Due(double displacement_m) const { return !(displacement_m < next_ - 1e-6 * increment_); }
  double next_displacement() const { return next_; }  // [m]

 private:
  double increment_;
  std::uint32_t max_points_;
  double next_ = 0.0;
};

}  // namespace bpmcal::internal
