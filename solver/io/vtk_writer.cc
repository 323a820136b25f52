#include "solver/io/vtk_writer.h"

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "common/formats/result_writers.h"
#include "common/formats/text_file.h"

namespace bpmcal {
namespace {

std::string Header(const char* what, const Snapshot& s) {
  // Line 2 of a legacy VTK file is a free title (<= 256 chars).
  return absl::StrCat("# vtk DataFile Version 3.0\nbpmcal ", what, " step ", s.step, " time_s ",
                      FormatDouble(s.time_s), "\nASCII\nDATASET POLYDATA\n");
}

void AppendPoints(std::string& text, const Snapshot& s) {
  absl::StrAppend(&text, "POINTS ", s.particle_count, " double\n");
  for (std::size_t k = 0; k < s.particle_count; ++k)
    absl::StrAppend(&text, FormatDouble(s.position_xyz[3 * k]), " ",
                    FormatDouble(s.position_xyz[3 * k + 1]), " ",
                    FormatDouble(s.position_xyz[3 * k + 2]), "\n");
}

void AppendVectors(std::string& text, const char* name, const double* xyz, std::size_t n) {
  absl::StrAppend(&text, "VECTORS ", name, " double\n");
  for (std::size_t k = 0; k < n; ++k)
    absl::StrAppend(&text, FormatDouble(xyz[3 * k]), " ", FormatDouble(xyz[3 * k + 1]), " ",
                    FormatDouble(xyz[3 * k + 2]), "\n");
}

}  // namespace

absl::Status WriteVtkSnapshot(const Snapshot& s, const std::string& dir, int index) {
  const std::size_t n = s.particle_count;
  std::string p = Header("particles", s);
  AppendPoints(p, s);
  absl::StrAppend(&p, "VERTICES ", n, " ", 2 * n, "\n");
  for (std::size_t k = 0; k < n; ++k) absl::StrAppend(&p, "1 ", k, "\n");
  absl::StrAppend(&p, "POINT_DATA ", n, "\nSCALARS radius_m double 1\nLOOKUP_TABLE default\n");
  for (std::size_t k = 0; k < n; ++k) absl::StrAppend(&p, FormatDouble(s.radius[k]), "\n");
  AppendVectors(p, "velocity_m_s", s.velocity_xyz, n);
  AppendVectors(p, "force_n", s.force_xyz, n);
  absl::StrAppend(&p, "SCALARS agglomerate unsigned_int 1\nLOOKUP_TABLE default\n");
  for (std::size_t k = 0; k < n; ++k) absl::StrAppend(&p, s.agglomerate[k], "\n");
  char number[16];
  std::snprintf(number, sizeof number, "%06d", index);
  if (absl::Status st = WriteTextFile(absl::StrCat(dir, "/particles_", number, ".vtk"), p);
      !st.ok())
    return st;

  const std::size_t m = s.bond_count;
  std::string b = Header("bonds", s);
  AppendPoints(b, s);
  absl::StrAppend(&b, "LINES ", m, " ", 3 * m, "\n");
  for (std::size_t k = 0; k < m; ++k)
    absl::StrAppend(&b, "2 ", s.bond_ij[2 * k], " ", s.bond_ij[2 * k + 1], "\n");
  absl::StrAppend(&b, "CELL_DATA ", m, "\nSCALARS state int 1\nLOOKUP_TABLE default\n");
  for (std::size_t k = 0; k < m; ++k) absl::StrAppend(&b, static_cast<int>(s.bond_state[k]), "\n");
  absl::StrAppend(&b, "SCALARS normal_stress_pa double 1\nLOOKUP_TABLE default\n");
  for (std::size_t k = 0; k < m; ++k)
    absl::StrAppend(&b, FormatDouble(s.bond_normal_stress_pa[k]), "\n");
  return WriteTextFile(absl::StrCat(dir, "/bonds_", number, ".vtk"), b);
}

}  // namespace bpmcal
