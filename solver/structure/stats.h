// Structure statistics of explicit particles and bonds (physics.md §1: report particle count,
// bond count, mean coordination, solid fraction and largest residual overlap).
#pragma once

#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scene.pb.h"

namespace bpmcal {

// Fills particles, bonds, mean_coordination (2 bonds / particles; 0 without particles),
// max_overlap_m (largest r_i + r_j - |x_i - x_j| over all pairs, >= 0) and solid_fraction
// (sum of particle volumes / envelope volume, where the envelope is the smallest sphere
// centred on the particles' centroid that contains every particle; 0 without particles).
// Leaves packing_iterations / packing_converged as 0 / true. O(n) with a CellGrid. Thread-safe.
v1::StructureStats StatsOfParticles(const v1::Scene& scene);

// Same, but the solid fraction uses the given envelope sphere radius in m (an agglomerate's
// D_a / 2) instead of the centroid sphere.
v1::StructureStats StatsOfParticles(const v1::Scene& scene, double envelope_radius_m);

}  // namespace bpmcal
