// Structure statistics of explicit particles and bonds (physics.md §1: report particle count,
// bond count, mean coordination, solid fraction and largest residual overlap).
#pragma once

#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scene.pb.h"

namespace bpmcal {

// Fills particles, bonds, mean_coordination (2 bonds / particles; 0 without particles) and
// max_overlap_m (largest r_i + r_j - |x_i - x_j| over all pairs, >= 0). solid_fraction stays
// unset: an explicit scene (a pair, a chain, a bed) has no envelope to refer it to.
// Leaves packing_iterations / packing_converged as 0 / true. O(n) with a CellGrid. Thread-safe.
v1::StructureStats StatsOfParticles(const v1::Scene& scene);

// Same, plus solid_fraction = sum of particle volumes / volume of the envelope sphere of radius
// envelope_radius_m > 0 (a generated agglomerate's D_a / 2).
v1::StructureStats StatsOfParticles(const v1::Scene& scene, double envelope_radius_m);

}  // namespace bpmcal
