// VTK snapshots that ParaView opens: legacy ASCII polydata (.vtk), one file for particles and
// one for bonds per snapshot, numbered so ParaView groups each series into a time series.
//
// particles_<NNNNNN>.vtk: POINTS = centres (m), one vertex per particle; point data radius_m,
//   velocity_m_s, force_n, agglomerate. Show spheres with Glyph (Sphere, Scale Array
//   radius_m, scale factor 2 since the glyph has radius 0.5).
// bonds_<NNNNNN>.vtk: POINTS = particle centres, one line per bond not removed; cell data
//   state (bpmcal.v1.BondState: 0 intact, 1 quasi-broken compression, 2 quasi-broken tension)
//   and normal_stress_pa (F_nb / A, tension +).
#pragma once

#include <string>

#include "absl/status/status.h"
#include "solver/scenario/run.h"

namespace bpmcal {

// Writes the two files for `snapshot` into `dir` (which must exist) with number `index`.
// Reads the borrowed arrays only during the call. Errors name the file. Thread-safe for
// different dirs/indices.
absl::Status WriteVtkSnapshot(const Snapshot& snapshot, const std::string& dir, int index);

}  // namespace bpmcal
