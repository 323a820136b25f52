#include "common/formats/result_writers.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/formats/text_file.h"
#include "google/protobuf/util/json_util.h"

namespace bpmcal {
namespace {

std::string Json(double v) { return std::isfinite(v) ? FormatDouble(v) : "null"; }

std::string MessageJson(const google::protobuf::Message& m) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;  // a zero count is a fact, not an omission
  options.preserve_proto_field_names = true;
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(m, &out, options);
  return out;
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

void AppendVec(std::string& row, const v1::Vec3& v) {
  absl::StrAppend(&row, ",", FormatDouble(v.x()), ",", FormatDouble(v.y()), ",",
                  FormatDouble(v.z()));
}

// "-1.0e+05" with `digits` significant digits (scientific, so that every column of a header
// has the same shape whatever the magnitude).
std::string Scientific(double v, int digits) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, v);
  return buf;
}

}  // namespace

std::vector<std::string> HistogramColumnNames(const std::vector<double>& edges_pa) {
  const int bins = std::max(0, static_cast<int>(edges_pa.size()) - 1);
  // The fewest significant digits (at least 2) at which no two edges print alike, so that
  // column names stay short and unique ("stress_-2.0e+05_to_-1.9e+05_pa").
  int digits = 2;
  for (; digits < 17; ++digits) {
    bool distinct = true;
    for (int b = 0; b < bins && distinct; ++b) {
      distinct = Scientific(edges_pa[b], digits) != Scientific(edges_pa[b + 1], digits);
    }
    if (distinct) break;
  }
  std::vector<std::string> names;
  for (int b = 0; b < bins; ++b) {
    names.push_back(absl::StrCat("stress_", Scientific(edges_pa[b], digits), "_to_",
                                 Scientific(edges_pa[b + 1], digits), "_pa"));
  }
  return names;
}

std::string FormatDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

absl::Status WriteCurveCsv(const v1::SimulationResult& result, const std::string& path) {
  std::string text =
      "time_s,displacement_m,piston_force_n,bottom_force_n,strain,stress_pa,die_wall_force_n\n";
  for (const v1::CurvePoint& p : result.curve()) {
    absl::StrAppend(&text, FormatDouble(p.time_s()), ",", FormatDouble(p.displacement_m()), ",",
                    FormatDouble(p.piston_force_n()), ",", FormatDouble(p.bottom_force_n()), ",",
                    FormatDouble(p.strain()), ",", FormatDouble(p.stress_pa()), ",",
                    FormatDouble(p.die_wall_force_n()), "\n");
  }
  return WriteTextFile(path, text);
}

absl::Status WriteBeadDeformationCsv(const v1::SimulationResult& result, const std::string& path) {
  const int beads = result.bead_initial_extent_m_size();
  std::string text =
      "time_s,displacement_m,mean_compression_m,max_compression_m,mean_strain,max_strain";
  for (int k = 0; k < beads; ++k) absl::StrAppend(&text, ",bead_", k, "_compression_m");
  text += "\n";
  for (const v1::BeadDeformationSample& b : result.beads()) {
    if (b.compression_m_size() != beads) {
      return absl::InvalidArgumentError(absl::StrCat(
          path, ": a bead sample has ", b.compression_m_size(), " beads, expected ", beads));
    }
    absl::StrAppend(&text, FormatDouble(b.time_s()), ",", FormatDouble(b.displacement_m()), ",",
                    FormatDouble(b.mean_compression_m()), ",", FormatDouble(b.max_compression_m()),
                    ",", FormatDouble(b.mean_strain()), ",", FormatDouble(b.max_strain()));
    for (double c : b.compression_m()) absl::StrAppend(&text, ",", FormatDouble(c));
    text += "\n";
  }
  return WriteTextFile(path, text);
}

absl::Status WriteBondStatsCsv(const v1::SimulationResult& result, const std::string& path) {
  const auto& edges = result.histogram_edges_pa();
  const int bins = std::max(0, edges.size() - 1);
  std::string text =
      "time_s,displacement_m,intact,quasi_broken_compression,quasi_broken_tension,removed";
  for (const std::string& name :
       HistogramColumnNames(std::vector<double>(edges.begin(), edges.end()))) {
    absl::StrAppend(&text, ",", name);
  }
  text += "\n";
  for (int k = 0; k < result.bond_stats_size(); ++k) {
    const v1::BondStatsSample& s = result.bond_stats(k);
    if (s.stress_histogram_size() != bins) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": bond_stats[", k, "] has ",
                                                     s.stress_histogram_size(),
                                                     " histogram bins, the edges give ", bins));
    }
    absl::StrAppend(&text, FormatDouble(s.time_s()), ",", FormatDouble(s.displacement_m()), ",",
                    s.intact(), ",", s.quasi_broken_compression(), ",", s.quasi_broken_tension(),
                    ",", s.removed());
    for (std::uint32_t c : s.stress_histogram()) absl::StrAppend(&text, ",", c);
    text += "\n";
  }
  return WriteTextFile(path, text);
}

absl::Status WriteStatesCsv(const v1::SimulationResult& result, const std::string& path,
                            const std::string& walls_path) {
  std::string text =
      "time_s,index,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s,"
      "fx_n,fy_n,fz_n,mx_n_m,my_n_m,mz_n_m\n";
  // The header states the sign convention: the force the particles exert on the wall.
  std::string walls = "time_s,wall,fx_on_wall_n,fy_on_wall_n,fz_on_wall_n\n";
  std::string bonds =
      "time_s,bond,i,j,state,fx_on_i_n,fy_on_i_n,fz_on_i_n,mx_on_i_n_m,my_on_i_n_m,mz_on_i_n_m,"
      "mx_on_j_n_m,my_on_j_n_m,mz_on_j_n_m,normal_strain,normal_stress_pa\n";
  std::string contacts =
      "time_s,i,j,wall,nx,ny,nz,overlap_m,fnx_on_i_n,fny_on_i_n,fnz_on_i_n,ftx_on_i_n,"
      "fty_on_i_n,ftz_on_i_n\n";
  bool any_bonds = false, any_contacts = false;
  for (const v1::StateSample& s : result.states()) {
    for (const v1::ParticleState& p : s.particles()) {
      std::string row = absl::StrCat(FormatDouble(s.time_s()), ",", p.index());
      AppendVec(row, p.position_m());
      AppendVec(row, p.velocity_m_s());
      AppendVec(row, p.angular_velocity_rad_s());
      AppendVec(row, p.force_n());
      AppendVec(row, p.moment_n_m());
      absl::StrAppend(&text, row, "\n");
    }
    for (const v1::WallForce& w : s.walls()) {
      std::string row = absl::StrCat(FormatDouble(s.time_s()), ",", w.name());
      AppendVec(row, w.force_n());
      absl::StrAppend(&walls, row, "\n");
    }
    for (const v1::BondSample& b : s.bonds()) {
      any_bonds = true;
      std::string row = absl::StrCat(FormatDouble(s.time_s()), ",", b.index(), ",", b.i(), ",",
                                     b.j(), ",", static_cast<int>(b.state()));
      AppendVec(row, b.force_n());
      AppendVec(row, b.moment_i_n_m());
      AppendVec(row, b.moment_j_n_m());
      absl::StrAppend(&row, ",", FormatDouble(b.normal_strain()), ",",
                      FormatDouble(b.normal_stress_pa()));
      absl::StrAppend(&bonds, row, "\n");
    }
    for (const v1::ContactSample& c : s.contacts()) {
      any_contacts = true;
      std::string row =
          absl::StrCat(FormatDouble(s.time_s()), ",", c.i(), ",", c.j(), ",", c.wall());
      AppendVec(row, c.normal());
      absl::StrAppend(&row, ",", FormatDouble(c.overlap_m()));
      AppendVec(row, c.normal_force_n());
      AppendVec(row, c.tangential_force_n());
      absl::StrAppend(&contacts, row, "\n");
    }
  }
  if (absl::Status st = WriteTextFile(path, text); !st.ok()) return st;
  const std::string folder = std::filesystem::path(path).parent_path().string();
  const std::string prefix = folder.empty() ? "" : folder + "/";
  if (any_bonds) {
    if (absl::Status st = WriteTextFile(prefix + "bonds.csv", bonds); !st.ok()) return st;
  }
  if (any_contacts) {
    if (absl::Status st = WriteTextFile(prefix + "contacts.csv", contacts); !st.ok()) return st;
  }
  return WriteTextFile(walls_path, walls);
}

absl::Status WriteSummaryJson(const v1::SimulationResult& result,
                              const std::vector<std::string>& inputs, const std::string& path) {
  std::string text = "{\n";
  absl::StrAppend(&text, "  \"stop_reason\": ",
                  JsonString(v1::StopReason_Name(result.facts().stop_reason())), ",\n");
  absl::StrAppend(&text, "  \"facts\": ", MessageJson(result.facts()), ",\n");
  absl::StrAppend(&text, "  \"structure\": ", MessageJson(result.structure()), ",\n");
  if (result.has_quasi_static()) {  // compaction runs (docs/validation.md)
    absl::StrAppend(&text, "  \"quasi_static\": ", MessageJson(result.quasi_static()), ",\n");
  }
  absl::StrAppend(&text, "  \"curve_points\": ", result.curve_size(), ",\n");
  double peak = 0.0;
  for (const v1::CurvePoint& p : result.curve()) peak = std::max(peak, p.piston_force_n());
  absl::StrAppend(&text, "  \"peak_piston_force_n\": ", Json(peak), ",\n");
  absl::StrAppend(&text, "  \"final\": ",
                  result.curve().empty() ? "null" : MessageJson(*result.curve().rbegin()), ",\n");
  absl::StrAppend(&text, "  \"final_bond_counts\": ",
                  result.bond_stats().empty() ? "null" : MessageJson(*result.bond_stats().rbegin()),
                  ",\n");
  std::vector<std::string> quoted;
  for (const std::string& in : inputs) quoted.push_back(JsonString(in));
  absl::StrAppend(&text, "  \"inputs\": [", absl::StrJoin(quoted, ", "), "]\n}\n");
  return WriteTextFile(path, text);
}

}  // namespace bpmcal
