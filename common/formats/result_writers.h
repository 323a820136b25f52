// Writers for one simulation's outputs (physics.md §3): curve CSV, bond-statistics CSV,
// particle-state CSV (dynamic runs) and the summary JSON.
//
// Common contract: numbers are written in the shortest form that reads back to the same
// double (std::to_chars), so a CSV parsed back equals the result bit for bit; non-finite
// values are written as "nan"/"inf" in CSV and null in JSON. Each function writes one file,
// replacing it; errors are INTERNAL/PERMISSION_DENIED naming the path. Thread-safe for
// different paths.
#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "bpmcal/v1/result.pb.h"

namespace bpmcal {

// Columns: time_s,displacement_m,piston_force_n,bottom_force_n,strain,stress_pa,
// die_wall_force_n (one row per CurvePoint).
absl::Status WriteCurveCsv(const v1::SimulationResult& result, const std::string& path);

// Beds: columns time_s,displacement_m,mean_compression_m,max_compression_m,mean_strain,
// max_strain, then bead_<k>_compression_m per bead (initial - current extent along z, m), one
// row per BeadDeformationSample. INVALID_ARGUMENT for a sample with another bead count.
absl::Status WriteBeadDeformationCsv(const v1::SimulationResult& result, const std::string& path);

// Columns: time_s,displacement_m,intact,quasi_broken_compression,quasi_broken_tension,removed,
// then one column per stress-histogram bin named by HistogramColumnNames (counts of bonds whose
// normal stress F_nb / A, tension +, is in [lo, hi) Pa; outside values go to the first / last
// bin). Rows whose histogram length differs from the edges' bins are refused.
absl::Status WriteBondStatsCsv(const v1::SimulationResult& result, const std::string& path);

// Column names of the histogram bins between consecutive `edges_pa` (Pa):
// "stress_<lo>_to_<hi>_pa" with both edges in scientific notation at the fewest significant
// digits (at least 2) that keep every pair of consecutive edges distinct, e.g.
// "stress_-2.0e+05_to_-1.9e+05_pa". Empty for fewer than 2 edges. Pure.
std::vector<std::string> HistogramColumnNames(const std::vector<double>& edges_pa);

// Dynamic runs. Columns: time_s,index,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,
// wz_rad_s,fx_n,fy_n,fz_n,mx_n_m,my_n_m,mz_n_m (one row per particle per StateSample; v and ω
// synchronised with x), and a second file `walls_path`:
// time_s,wall,fx_on_wall_n,fy_on_wall_n,fz_on_wall_n (the force the particles exert ON the wall).
// When the samples hold them (scenario.dynamic.record_bonds / record_contacts), also, in the
// folder of `path`: bonds.csv, time_s,bond,i,j,state,fx_on_i_n,fy_on_i_n,fz_on_i_n,
// mx_on_i_n_m,my_on_i_n_m,mz_on_i_n_m,mx_on_j_n_m,my_on_j_n_m,mz_on_j_n_m,normal_strain,
// normal_stress_pa (force on j = −force on i; state as BondState's number); and contacts.csv,
// time_s,i,j,wall,nx,ny,nz,overlap_m,fnx_on_i_n,fny_on_i_n,fnz_on_i_n,ftx_on_i_n,fty_on_i_n,
// ftz_on_i_n (j = −1 and the wall's name for a wall contact; n points at i).
absl::Status WriteStatesCsv(const v1::SimulationResult& result, const std::string& path,
                            const std::string& walls_path);

// Summary JSON: {"stop_reason", "facts" (RunFacts), "structure" (StructureStats), "curve_points",
// "peak_piston_force_n", "final" (last curve point), "final_bond_counts", "inputs" (the given
// file names)}. Protobuf JSON with proto field names for the messages.
absl::Status WriteSummaryJson(const v1::SimulationResult& result,
                              const std::vector<std::string>& inputs, const std::string& path);

// Shortest round-trip decimal form of v ("nan", "inf", "-inf" when not finite).
std::string FormatDouble(double v);

}  // namespace bpmcal
