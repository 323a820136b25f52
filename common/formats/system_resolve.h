// The one place a scene's protobuf becomes the backend-neutral SystemSpec
// (solver/model/system_spec.h): every default applied once (law switches, tension-side bond
// defaults, bond radius and initial length, contact constants per material pair), SI units,
// flat arrays. Proto-only (no solver code), so the validator's stability limit and every
// backend read the same resolved values.
#pragma once

#include "absl/status/statusor.h"
#include "bpmcal/v1/scene.pb.h"
#include "solver/model/system_spec.h"

namespace bpmcal {

// The scene part of a SystemSpec from a prepared scene (explicit particles and bonds; an
// agglomerate must have been expanded: its `agglomerate` field is ignored here). Leaves the run
// part (time_step_s, skin_m, domain) zero for the caller (BuildSystemSpec) to set.
// Per particle: m = ρ (4/3) π r³, I = (2/5) m r², the §2.6 motion flags and loads; per bond:
// r_b = radius_m or scene.default_bond_radius_m when 0, L0 = initial_length_m or the centre
// distance at t = 0 when 0, shape = MakeBondShape(..., m_i m_j/(m_i + m_j)), axis0 the unit
// vector from j to i; planes get a unit normal.
// Errors (INVALID_ARGUMENT, field path first): a material index out of range
// ("scene.particles[3].material: no such material", same for walls), a bond with a bad particle
// index or i = j, a zero plane normal. Everything else is ValidateSpec's job: the scene should
// have passed it. Cost O(particles + bonds + walls × materials + materials²). Thread-safe.
absl::StatusOr<SystemSpec> ResolveScene(const v1::Scene& prepared_scene);

}  // namespace bpmcal
