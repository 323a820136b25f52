// VTK snapshots that ParaView opens with its default readers: VTK XML PolyData (.vtp, ASCII),
// three files per snapshot, and one ParaView collection (.pvd) per series that gives each
// snapshot its model time, so ParaView's time shows seconds, not file numbers.
//
// particles_<NNNNNN>.vtp: points = centres (m), one vertex per particle; point data radius_m,
//   velocity_m_s, force_n, agglomerate. Show spheres with Glyph (Sphere, Scale Array radius_m,
//   scale factor 2 since the glyph has radius 0.5).
// bonds_<NNNNNN>.vtp: points = particle centres, one line per bond not removed; cell data
//   state (bpmcal.v1.BondState: 0 intact, 1 quasi-broken compression, 2 quasi-broken tension)
//   and normal_stress_pa (F_nb / A, tension +).
// walls_<NNNNNN>.vtp: the walls as surfaces at the snapshot's time, for display only: a plane
//   as a square centred below the particles' centroid, 3 x the radius of their bounding sphere
//   wide; a cylinder as 48 facets over that height. Cell data wall (index in the scene).
// Every .vtp carries its model time as field data TimeValue [s].
// particles.pvd, bonds.pvd, walls.pvd: <DataSet timestep="t" file="..._NNNNNN.vtp"/> per
//   snapshot; open these in ParaView.
#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "solver/scenario/run.h"

namespace bpmcal {

// One file of a series: its name in the series' folder and its whole text.
struct VtkFile {
  std::string name;  // e.g. "particles_000003.vtp", "particles.pvd"
  std::string text;
};

// The three .vtp files for `snapshot` with number `index`, in memory (for a worker that sends
// them on instead of writing them). Reads the borrowed arrays only during the call.
// Thread-safe.
std::vector<VtkFile> RenderVtkSnapshot(const Snapshot& snapshot, int index);

// particles.pvd, bonds.pvd and walls.pvd: snapshot k at model time times_s[k] [s].
std::vector<VtkFile> RenderVtkCollections(const std::vector<double>& times_s);

// Writes the three .vtp files for `snapshot` into `dir` (which must exist) with number
// `index`. Reads the borrowed arrays only during the call. Errors name the file. Thread-safe for
// different dirs/indices.
absl::Status WriteVtkSnapshot(const Snapshot& snapshot, const std::string& dir, int index);

// Writes particles.pvd, bonds.pvd and walls.pvd into `dir`: snapshot k (as numbered by
// WriteVtkSnapshot with index k) at model time times_s[k] [s]. Errors name the file.
absl::Status WriteVtkCollections(const std::vector<double>& times_s, const std::string& dir);

}  // namespace bpmcal
