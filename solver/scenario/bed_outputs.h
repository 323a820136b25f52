// Bed outputs of one run (physics.md §3, beds): each bead's compression along z over time (the
// paper's Fig. 7), the vertical force on the die wall, and the settling check of a dynamic run.
#pragma once

#include <cstdint>
#include <vector>

#include "bpmcal/v1/result.pb.h"
#include "solver/backend/backend.h"

namespace bpmcal::internal {

// Per-bead extent along z: extent_k = max(z_i + r_i) - min(z_i - r_i) over the particles i with
// agglomerate id k. Enabled only for scenes with more than one agglomerate id (beds).
class BeadTracker {
 public:
  // Measures the initial extents (stored in result->bead_initial_extent_m). Ids are the
  // particles' agglomerate values; beads = max id + 1 (an id with no particle has extent 0 and
  // is left out of the mean and max). Does nothing for a single agglomerate.
  BeadTracker(const SceneReader& sys, v1::SimulationResult* result);
  bool enabled() const { return beads_ > 1; }
  // Appends one BeadDeformationSample of the current state: per-bead compression
  // (initial - current extent) [m], their mean and max, and mean and max of compression /
  // initial extent. O(particles). No-op when not enabled.
  void Sample(const SceneReader& sys, double displacement_m, v1::SimulationResult* result);

 private:
  void Extents(const SceneReader& sys, std::vector<double>* out) const;
  std::uint32_t beads_ = 0;
  std::vector<double> initial_;
  std::vector<std::uint8_t> present_;
};

// Vertical force the particles exert on the scene's cylinder walls [N], + = downwards (the
// sign of CurvePoint.bottom_force_n), so that piston + weight = bottom + die wall at rest.
double DieWallForce(const SceneReader& sys);

// Kinetic energy per particle [J] (translation + rotation, SceneReader::Energies().kinetic / N).
double KineticEnergyPerParticle(const SceneReader& sys);

}  // namespace bpmcal::internal
