// Placement of a packed bed's beads in its die (physics.md §1 "Packed beds"): the beads are made
// from BedSpec.bead, rotated at random and placed at random without overlap; the result is the
// bed before settling.
#pragma once

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/bed.pb.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scene.pb.h"
#include "common/formats/bed_params.h"
#include "solver/model/vec3.h"

namespace bpmcal {

// Random streams of a bed, all from BedSpec.seed through SplitMix64 (random.h): output 0 seeds
// the placement generator, output 1 the rotation generator, output 2 + k the packing of bead k
// (BEAD_COPIES_INDEPENDENT). Pure.
std::uint64_t BedStreamSeed(std::uint64_t seed, std::uint64_t stream);

// Centres of `params.beads` envelopes of diameter D_a by random sequential addition in the
// centres' cylinder (axis z through the origin, radius R_die - D_a/2, z in
// [D_a/2, generation_height - D_a/2]): each bead draws uniform candidates (radius by the square
// root of a uniform, so uniform in area) until one is at least D_a from every earlier centre.
// No envelope overlaps another, the die wall or the floor (z = 0), and as every particle lies in
// its envelope, no particle does. FAILED_PRECONDITION "bed: could not place bead k of N ..." after
// 20000 rejected candidates for one bead (the generation height is too low). O(N^2).
// Deterministic by the seed. Thread-safe.
absl::StatusOr<std::vector<Vec3>> PlaceBeadCentres(const BedParams& params);

// A uniformly distributed random rotation (Shoemake's unit quaternion from three uniforms),
// applied to `v`. `u` are three numbers in [0, 1). Pure.
Vec3 RotateUniform(const double u[3], Vec3 v);

// The bed before settling: base's materials and laws, particles of bead k (agglomerate = k)
// contiguous and in bead order, bonds with radius and rest length, gravity (0, 0, -g), walls
// "die" (cylinder through the origin, radius D_die/2, die_material) and "bottom" (plane z = 0,
// normal +z, floor_material). Beads: INDEPENDENT packs bead k with BedStreamSeed(seed, 2 + k);
// ROTATED_TEMPLATE packs bead.seed once; either way each copy is turned by RotateUniform with
// the rotation stream and moved to its centre. `spec` must have passed ValidateBedSpec.
// `bead_stats` (may be null) gets the first bead's structure statistics. Errors: as
// PlaceBeadCentres, the packing's INVALID_ARGUMENT, or FAILED_PRECONDITION "bed.bead: the packing
// of seed S did not converge ..." (its overlaps would explode in the simulation). Deterministic.
// Thread-safe.
absl::StatusOr<v1::Scene> PlaceBed(const v1::BedSpec& spec, const BedParams& params,
                                   v1::StructureStats* bead_stats);

}  // namespace bpmcal
