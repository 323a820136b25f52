#include "solver/io/vtk_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "absl/strings/str_cat.h"
#include "common/formats/result_writers.h"
#include "common/formats/text_file.h"

namespace bpmcal {
namespace {

constexpr int kCylinderFacets = 48;

std::string Number(int index) {
  char number[16];
  std::snprintf(number, sizeof number, "%06d", index);
  return number;
}

// One ASCII DataArray; `values` already space-separated.
std::string Array(const char* type, const char* name, int components, const std::string& values) {
  std::string out = absl::StrCat("<DataArray type=\"", type, "\"");
  if (name[0] != '\0') absl::StrAppend(&out, " Name=\"", name, "\"");
  if (components > 1) absl::StrAppend(&out, " NumberOfComponents=\"", components, "\"");
  absl::StrAppend(&out, " format=\"ascii\">\n", values, "</DataArray>\n");
  return out;
}

std::string Doubles(const double* v, std::size_t n) {
  std::string out;
  for (std::size_t k = 0; k < n; ++k)
    absl::StrAppend(&out, FormatDouble(v[k]), k % 3 == 2 ? "\n" : " ");
  if (n % 3 != 0) out += "\n";
  return out;
}

// Connectivity and offsets of cells of `size` points each, numbered 0, 1, 2, ... in order.
std::string Cells(const std::string& connectivity, std::size_t cells, int size) {
  std::string offsets;
  for (std::size_t k = 1; k <= cells; ++k) absl::StrAppend(&offsets, k * size, "\n");
  return Array("Int64", "connectivity", 1, connectivity) + Array("Int64", "offsets", 1, offsets);
}

struct Piece {
  std::size_t points = 0, verts = 0, lines = 0, polys = 0;
  std::string point_data, cell_data, point_xyz, verts_xml, lines_xml, polys_xml;
};

std::string File(const Snapshot& s, const Piece& p) {
  std::string out = absl::StrCat(
      "<?xml version=\"1.0\"?>\n",
      "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n<PolyData>\n<FieldData>\n",
      "<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">",
      FormatDouble(s.time_s), "</DataArray>\n",
      "<DataArray type=\"UInt64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">", s.step,
      "</DataArray>\n</FieldData>\n");
  absl::StrAppend(&out, "<Piece NumberOfPoints=\"", p.points, "\" NumberOfVerts=\"", p.verts,
                  "\" NumberOfLines=\"", p.lines, "\" NumberOfStrips=\"0\" NumberOfPolys=\"",
                  p.polys, "\">\n");
  absl::StrAppend(&out, "<PointData>\n", p.point_data, "</PointData>\n<CellData>\n", p.cell_data,
                  "</CellData>\n<Points>\n", Array("Float64", "", 3, p.point_xyz), "</Points>\n");
  absl::StrAppend(&out, "<Verts>\n", p.verts_xml, "</Verts>\n<Lines>\n", p.lines_xml,
                  "</Lines>\n<Polys>\n", p.polys_xml, "</Polys>\n");
  return out + "</Piece>\n</PolyData>\n</VTKFile>\n";
}

struct V3 {
  double x, y, z;
};
V3 Add(V3 a, V3 b, double f) { return {a.x + f * b.x, a.y + f * b.y, a.z + f * b.z}; }
double Dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 Cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
V3 Unit(V3 a) {
  const double n = std::sqrt(Dot(a, a));
  return n > 0 ? V3{a.x / n, a.y / n, a.z / n} : V3{0, 0, 1};
}

std::string Walls(const Snapshot& s) {
  // Display size from the particles' bounding sphere (centroid c, radius R).
  V3 c{0, 0, 0};
  for (std::size_t k = 0; k < s.particle_count; ++k) {
    c = Add(c, {s.position_xyz[3 * k], s.position_xyz[3 * k + 1], s.position_xyz[3 * k + 2]},
            1.0 / s.particle_count);
  }
  double r = 0.0;
  for (std::size_t k = 0; k < s.particle_count; ++k) {
    const V3 d =
        Add({s.position_xyz[3 * k], s.position_xyz[3 * k + 1], s.position_xyz[3 * k + 2]}, c, -1.0);
    r = std::max(r, std::sqrt(Dot(d, d)) + s.radius[k]);
  }
  if (r <= 0.0) r = 1e-3;
  const double half = 1.5 * r;
  Piece p;
  std::string conn, wall_ids;
  auto point = [&p](V3 v) {
    absl::StrAppend(&p.point_xyz, FormatDouble(v.x), " ", FormatDouble(v.y), " ", FormatDouble(v.z),
                    "\n");
    return p.points++;
  };
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    const SnapshotWall& wall = s.walls[w];
    const V3 at{wall.point_m[0], wall.point_m[1], wall.point_m[2]};
    if (!wall.cylinder) {
      const V3 n = Unit({wall.normal[0], wall.normal[1], wall.normal[2]});
      const V3 o = Add(c, n, -Dot(Add(c, at, -1.0), n));  // centroid projected on the plane
      const V3 t1 = Unit(std::abs(n.z) < 0.9 ? Cross(n, {0, 0, 1}) : Cross(n, {1, 0, 0}));
      const V3 t2 = Cross(n, t1);
      for (const auto& [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        absl::StrAppend(&conn, point(Add(Add(o, t1, a * half), t2, b * half)), " ");
      }
      conn += "\n";
      absl::StrAppend(&wall_ids, w, "\n");
      ++p.polys;
      continue;
    }
    const std::size_t first = p.points;
    for (int k = 0; k < kCylinderFacets; ++k) {
      const double phi = 2.0 * M_PI * k / kCylinderFacets;
      const V3 rim{at.x + wall.radius_m * std::cos(phi), at.y + wall.radius_m * std::sin(phi), 0};
      point({rim.x, rim.y, c.z - half});
      point({rim.x, rim.y, c.z + half});
    }
    for (int k = 0; k < kCylinderFacets; ++k) {
      const std::size_t a = first + 2 * k, b = first + 2 * ((k + 1) % kCylinderFacets);
      absl::StrAppend(&conn, a, " ", b, " ", b + 1, " ", a + 1, "\n");
      absl::StrAppend(&wall_ids, w, "\n");
      ++p.polys;
    }
  }
  p.polys_xml = Cells(conn, p.polys, 4);
  p.verts_xml = Cells("", 0, 1);
  p.lines_xml = Cells("", 0, 2);
  p.cell_data = Array("Int32", "wall", 1, wall_ids);
  return File(s, p);
}

}  // namespace

std::vector<VtkFile> RenderVtkSnapshot(const Snapshot& s, int index) {
  const std::size_t n = s.particle_count, m = s.bond_count;
  const std::string points = Doubles(s.position_xyz, 3 * n);
  Piece p;
  p.points = p.verts = n;
  p.point_xyz = points;
  std::string conn, agg;
  for (std::size_t k = 0; k < n; ++k) absl::StrAppend(&conn, k, "\n");
  for (std::size_t k = 0; k < n; ++k) absl::StrAppend(&agg, s.agglomerate[k], "\n");
  std::string radius;
  for (std::size_t k = 0; k < n; ++k) absl::StrAppend(&radius, FormatDouble(s.radius[k]), "\n");
  p.point_data = Array("Float64", "radius_m", 1, radius) +
                 Array("Float64", "velocity_m_s", 3, Doubles(s.velocity_xyz, 3 * n)) +
                 Array("Float64", "force_n", 3, Doubles(s.force_xyz, 3 * n)) +
                 Array("UInt32", "agglomerate", 1, agg);
  p.verts_xml = Cells(conn, n, 1);
  p.lines_xml = Cells("", 0, 2);
  p.polys_xml = Cells("", 0, 4);
  const std::string number = Number(index);
  std::vector<VtkFile> out;
  out.push_back({absl::StrCat("particles_", number, ".vtp"), File(s, p)});

  Piece b;
  b.points = n;
  b.lines = m;
  b.point_xyz = points;
  std::string ij, state, stress;
  for (std::size_t k = 0; k < m; ++k) {
    absl::StrAppend(&ij, s.bond_ij[2 * k], " ", s.bond_ij[2 * k + 1], "\n");
    absl::StrAppend(&state, static_cast<int>(s.bond_state[k]), "\n");
    absl::StrAppend(&stress, FormatDouble(s.bond_normal_stress_pa[k]), "\n");
  }
  b.cell_data = Array("Int32", "state", 1, state) + Array("Float64", "normal_stress_pa", 1, stress);
  b.verts_xml = Cells("", 0, 1);
  b.lines_xml = Cells(ij, m, 2);
  b.polys_xml = Cells("", 0, 4);
  out.push_back({absl::StrCat("bonds_", number, ".vtp"), File(s, b)});
  out.push_back({absl::StrCat("walls_", number, ".vtp"), Walls(s)});
  return out;
}

std::vector<VtkFile> RenderVtkCollections(const std::vector<double>& times_s) {
  std::vector<VtkFile> out;
  for (const char* series : {"particles", "bonds", "walls"}) {
    std::string text =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" "
        "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<Collection>\n";
    for (std::size_t k = 0; k < times_s.size(); ++k) {
      absl::StrAppend(&text, "<DataSet timestep=\"", FormatDouble(times_s[k]),
                      "\" group=\"\" part=\"0\" file=\"", series, "_", Number(static_cast<int>(k)),
                      ".vtp\"/>\n");
    }
    text += "</Collection>\n</VTKFile>\n";
    out.push_back({absl::StrCat(series, ".pvd"), std::move(text)});
  }
  return out;
}

namespace {

absl::Status WriteAll(const std::vector<VtkFile>& files, const std::string& dir) {
  for (const VtkFile& f : files) {
    if (absl::Status st = WriteTextFile(absl::StrCat(dir, "/", f.name), f.text); !st.ok())
      return st;
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status WriteVtkSnapshot(const Snapshot& s, const std::string& dir, int index) {
  return WriteAll(RenderVtkSnapshot(s, index), dir);
}

absl::Status WriteVtkCollections(const std::vector<double>& times_s, const std::string& dir) {
  return WriteAll(RenderVtkCollections(times_s), dir);
}

}  // namespace bpmcal
