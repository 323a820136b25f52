#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "common/formats/result_writers.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "solver/io/vtk_writer.h"
#include "tests/io/test_files.h"

namespace bpmcal {
namespace {

using testing_io::ParseCsv;
using testing_io::ReadAll;
using testing_io::TempDir;

// A hand-made result with awkward doubles (1/3, 1e-300, 0.1 + 0.2) that only a round-trip
// formatter writes exactly.
v1::SimulationResult SampleResult() {
  v1::SimulationResult r;
  const double t[3] = {0.0, 1.0 / 3.0, 0.1 + 0.2};
  for (int k = 0; k < 3; ++k) {
    v1::CurvePoint* p = r.add_curve();
    p->set_time_s(t[k]);
    p->set_displacement_m(1e-300 * k);
    p->set_piston_force_n(12.5 * k);
    p->set_bottom_force_n(-7.0 / 3.0 * k);
    p->set_strain(0.01 * k);
    p->set_stress_pa(1e5 * k);
  }
  for (double e : {-2e5, -1e5, 0.0, 1e5, 2e5}) r.add_histogram_edges_pa(e);  // 4 bins
  for (int k = 0; k < 2; ++k) {
    v1::BondStatsSample* s = r.add_bond_stats();
    s->set_time_s(0.5 * k);
    s->set_displacement_m(1e-4 * k);
    s->set_intact(100 - 10 * k);
    s->set_quasi_broken_compression(10 * k);
    s->set_quasi_broken_tension(k);
    s->set_removed(0);
    for (std::uint32_t c : {1u, 2u, 3u, 4u + k}) s->add_stress_histogram(c);
  }
  r.mutable_facts()->set_steps(1234);
  r.mutable_facts()->set_stop_reason(v1::STOP_REASON_FORCE);
  r.mutable_structure()->set_particles(690);
  return r;
}

TEST(WriteCurveCsv, ParsesBackToTheSameDoubles) {
  TempDir dir;
  const v1::SimulationResult r = SampleResult();
  ASSERT_TRUE(WriteCurveCsv(r, dir.File("curve.csv")).ok());
  const auto rows = ParseCsv(ReadAll(dir.File("curve.csv")));
  ASSERT_EQ(rows.size(), 4u);  // header + 3 points
  EXPECT_EQ(rows[0], (std::vector<std::string>{"time_s", "displacement_m", "piston_force_n",
                                               "bottom_force_n", "strain", "stress_pa",
                                               "die_wall_force_n"}));
  for (int k = 0; k < 3; ++k) {
    const v1::CurvePoint& p = r.curve(k);
    ASSERT_EQ(rows[k + 1].size(), 7u);
    // Exact equality: to_chars writes the shortest text that strtod maps back to the same bits.
    EXPECT_EQ(std::strtod(rows[k + 1][0].c_str(), nullptr), p.time_s());
    EXPECT_EQ(std::strtod(rows[k + 1][1].c_str(), nullptr), p.displacement_m());
    EXPECT_EQ(std::strtod(rows[k + 1][2].c_str(), nullptr), p.piston_force_n());
    EXPECT_EQ(std::strtod(rows[k + 1][3].c_str(), nullptr), p.bottom_force_n());
    EXPECT_EQ(std::strtod(rows[k + 1][4].c_str(), nullptr), p.strain());
    EXPECT_EQ(std::strtod(rows[k + 1][5].c_str(), nullptr), p.stress_pa());
  }
  EXPECT_EQ(rows[2][0], "0.3333333333333333");   // 16 digits suffice for 1/3
  EXPECT_EQ(rows[3][0], "0.30000000000000004");  // 0.1 + 0.2 needs 17
}

TEST(WriteBondStatsCsv, CountsAndHistogramColumns) {
  TempDir dir;
  const v1::SimulationResult r = SampleResult();
  ASSERT_TRUE(WriteBondStatsCsv(r, dir.File("b.csv")).ok());
  const auto rows = ParseCsv(ReadAll(dir.File("b.csv")));
  ASSERT_EQ(rows.size(), 3u);
  // 6 fixed columns + 4 bins named by their edges.
  ASSERT_EQ(rows[0].size(), 10u);
  EXPECT_EQ(rows[0][2], "intact");
  EXPECT_EQ(rows[0][6], "stress_-2.0e+05_to_-1.0e+05_pa");
  EXPECT_EQ(rows[0][9], "stress_1.0e+05_to_2.0e+05_pa");
  EXPECT_EQ(rows[2],
            (std::vector<std::string>{"0.5", "1e-04", "90", "10", "1", "0", "1", "2", "3", "5"}));
}

TEST(HistogramColumnNames, ShortUniformAndUniqueNames) {
  // The paper-style histogram: -2e5 .. 2e5 Pa in 1e4 Pa bins. Two digits suffice
  // (-1.9e+05 and -1.8e+05 differ), and every name has the same shape.
  std::vector<double> edges;
  for (int k = -20; k <= 20; ++k) edges.push_back(1e4 * k);
  const std::vector<std::string> names = HistogramColumnNames(edges);
  ASSERT_EQ(names.size(), 40u);
  EXPECT_EQ(names[0], "stress_-2.0e+05_to_-1.9e+05_pa");
  EXPECT_EQ(names[19], "stress_-1.0e+04_to_0.0e+00_pa");
  EXPECT_EQ(names[39], "stress_1.9e+05_to_2.0e+05_pa");
  // Edges 1000 and 1001 Pa apart need 4 digits to stay distinct.
  EXPECT_EQ(HistogramColumnNames({1000.0, 1001.0}),
            std::vector<std::string>{"stress_1.000e+03_to_1.001e+03_pa"});
  EXPECT_TRUE(HistogramColumnNames({5.0}).empty());
}

TEST(WriteBondStatsCsv, RefusesInconsistentHistogram) {
  TempDir dir;
  v1::SimulationResult r = SampleResult();
  r.mutable_bond_stats(1)->add_stress_histogram(9);  // 5 bins vs 4 from the edges
  const absl::Status st = WriteBondStatsCsv(r, dir.File("b.csv"));
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(st.message()), ::testing::HasSubstr("bond_stats[1] has 5"));
}

TEST(WriteSummaryJson, IsValidJsonWithTheFacts) {
  TempDir dir;
  ASSERT_TRUE(WriteSummaryJson(SampleResult(), {"in \"quoted\".json"}, dir.File("s.json")).ok());
  google::protobuf::Struct s;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(ReadAll(dir.File("s.json")), &s).ok());
  const auto& f = s.fields();
  EXPECT_EQ(f.at("stop_reason").string_value(), "STOP_REASON_FORCE");
  EXPECT_EQ(f.at("curve_points").number_value(), 3);
  EXPECT_EQ(f.at("peak_piston_force_n").number_value(), 25.0);  // 12.5 x 2
  // uint64 is written as a string by protobuf JSON.
  EXPECT_EQ(f.at("facts").struct_value().fields().at("steps").string_value(), "1234");
  EXPECT_EQ(f.at("structure").struct_value().fields().at("particles").number_value(), 690);
  EXPECT_EQ(f.at("final_bond_counts").struct_value().fields().at("intact").number_value(), 90);
  EXPECT_EQ(f.at("inputs").list_value().values(0).string_value(), "in \"quoted\".json");
}

TEST(WriteStatesCsv, OneRowPerParticleAndWall) {
  TempDir dir;
  v1::SimulationResult r;
  v1::StateSample* s = r.add_states();
  s->set_time_s(1e-4);
  v1::ParticleState* p = s->add_particles();
  p->set_index(3);
  p->mutable_velocity_m_s()->set_y(-0.5);
  p->mutable_moment_n_m()->set_z(2e-9);
  v1::WallForce* w = s->add_walls();
  w->set_name("floor");
  w->mutable_force_n()->set_z(-1.25);
  ASSERT_TRUE(WriteStatesCsv(r, dir.File("s.csv"), dir.File("w.csv")).ok());
  const auto rows = ParseCsv(ReadAll(dir.File("s.csv")));
  ASSERT_EQ(rows.size(), 2u);
  ASSERT_EQ(rows[1].size(), 17u);
  EXPECT_EQ(rows[1][0], "1e-04");  // to_chars: shortest form
  EXPECT_EQ(rows[1][1], "3");
  EXPECT_EQ(rows[1][6], "-0.5");    // vy
  EXPECT_EQ(rows[1][16], "2e-09");  // mz
  const auto walls = ParseCsv(ReadAll(dir.File("w.csv")));
  // The header states the sign convention: the force ON the wall.
  EXPECT_EQ(walls[0], (std::vector<std::string>{"time_s", "wall", "fx_on_wall_n", "fy_on_wall_n",
                                                "fz_on_wall_n"}));
  EXPECT_EQ(walls[1], (std::vector<std::string>{"1e-04", "floor", "0", "0", "-1.25"}));
  // No bond or contact records: no bonds.csv, contacts.csv.
  EXPECT_FALSE(std::filesystem::exists(dir.File("bonds.csv")));
  EXPECT_FALSE(std::filesystem::exists(dir.File("contacts.csv")));
}

TEST(WriteStatesCsv, BondAndContactRecordsGoBesideTheStates) {
  TempDir dir;
  v1::SimulationResult r;
  v1::StateSample* s = r.add_states();
  s->set_time_s(2e-4);
  v1::BondSample* b = s->add_bonds();
  b->set_index(7);
  b->set_i(1);
  b->set_j(2);
  b->set_state(v1::BOND_STATE_QUASI_BROKEN_TENSION);
  b->mutable_force_n()->set_x(0.25);
  b->mutable_moment_j_n_m()->set_z(-3e-9);
  b->set_normal_strain(0.01);
  b->set_normal_stress_pa(4e4);
  v1::ContactSample* c = s->add_contacts();
  c->set_i(4);
  c->set_j(-1);
  c->set_wall("piston");
  c->mutable_normal()->set_z(-1.0);
  c->set_overlap_m(1e-6);
  c->mutable_normal_force_n()->set_z(-0.5);
  c->mutable_tangential_force_n()->set_x(0.125);
  ASSERT_TRUE(WriteStatesCsv(r, dir.File("states.csv"), dir.File("walls.csv")).ok());
  const auto bonds = ParseCsv(ReadAll(dir.File("bonds.csv")));
  ASSERT_EQ(bonds.size(), 2u);
  ASSERT_EQ(bonds[0].size(), 16u);
  EXPECT_EQ(bonds[0][5], "fx_on_i_n");
  EXPECT_EQ(bonds[1], (std::vector<std::string>{"2e-04", "7", "1", "2", "2", "0.25", "0", "0", "0",
                                                "0", "0", "0", "0", "-3e-09", "0.01", "40000"}));
  const auto contacts = ParseCsv(ReadAll(dir.File("contacts.csv")));
  ASSERT_EQ(contacts.size(), 2u);
  ASSERT_EQ(contacts[0].size(), 14u);
  EXPECT_EQ(contacts[1], (std::vector<std::string>{"2e-04", "4", "-1", "piston", "0", "0", "-1",
                                                   "1e-06", "0", "0", "-0.5", "0.125", "0", "0"}));
}

TEST(WriteVtkSnapshot, XmlPolydataWithCountsFieldsWallsAndTime) {
  TempDir dir;
  // 3 particles, 2 bonds (0-1 intact, 1-2 quasi-broken in compression), a plate and a die.
  const double x[9] = {0, 0, 0, 1e-3, 0, 0, 2e-3, 0, 0};
  const double v[9] = {0, 0, 0, 0.5, 0, 0, 0, 0, 0};
  const double f[9] = {0, 0, -1, 0, 0, 0, 0, 0, 2};
  const double radius[3] = {5e-4, 5e-4, 4e-4};
  const std::uint32_t agg[3] = {0, 0, 7};
  const std::uint32_t ij[4] = {0, 1, 1, 2};
  const std::uint8_t state[2] = {0, 1};
  const double stress[2] = {-1.5e5, 0.0};
  Snapshot s;
  s.step = 42;
  s.time_s = 2.1e-6;
  s.particle_count = 3;
  s.position_xyz = x;
  s.velocity_xyz = v;
  s.force_xyz = f;
  s.radius = radius;
  s.agglomerate = agg;
  s.bond_count = 2;
  s.bond_ij = ij;
  s.bond_state = state;
  s.bond_normal_stress_pa = stress;
  SnapshotWall plate;  // z = -5e-4, normal +z
  plate.point_m[2] = -5e-4;
  plate.normal[2] = 1.0;
  SnapshotWall die;
  die.cylinder = true;
  die.point_m[0] = 1e-3;
  die.radius_m = 2e-3;
  s.walls = {plate, die};
  ASSERT_TRUE(WriteVtkSnapshot(s, dir.path(), 5).ok());
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"bonds_000005.vtp", "particles_000005.vtp",
                                                     "walls_000005.vtp"}));
  using ::testing::HasSubstr;
  const std::string p = ReadAll(dir.File("particles_000005.vtp"));
  EXPECT_THAT(p, ::testing::StartsWith("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\""));
  EXPECT_THAT(p, HasSubstr("Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">2.1e-06<"));
  EXPECT_THAT(p, HasSubstr("<Piece NumberOfPoints=\"3\" NumberOfVerts=\"3\" NumberOfLines=\"0\""));
  EXPECT_THAT(
      p, HasSubstr("NumberOfComponents=\"3\" format=\"ascii\">\n0 0 0\n0.001 0 0\n0.002 0 0\n"));
  EXPECT_THAT(p, HasSubstr("Name=\"radius_m\" format=\"ascii\">\n5e-04\n5e-04\n4e-04\n"));
  EXPECT_THAT(p, HasSubstr("Name=\"velocity_m_s\" NumberOfComponents=\"3\" format=\"ascii\">\n"
                           "0 0 0\n0.5 0 0\n0 0 0\n"));
  EXPECT_THAT(p, HasSubstr("Name=\"force_n\" NumberOfComponents=\"3\" format=\"ascii\">\n"
                           "0 0 -1\n0 0 0\n0 0 2\n"));
  EXPECT_THAT(p, HasSubstr("Name=\"agglomerate\" format=\"ascii\">\n0\n0\n7\n"));
  EXPECT_THAT(p, HasSubstr("<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
                           "format=\"ascii\">\n0\n1\n2\n</DataArray>\n<DataArray type=\"Int64\" "
                           "Name=\"offsets\" format=\"ascii\">\n1\n2\n3\n"));
  const std::string b = ReadAll(dir.File("bonds_000005.vtp"));
  EXPECT_THAT(b, HasSubstr("NumberOfPoints=\"3\" NumberOfVerts=\"0\" NumberOfLines=\"2\""));
  EXPECT_THAT(b, HasSubstr("<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
                           "format=\"ascii\">\n0 1\n1 2\n</DataArray>\n<DataArray type=\"Int64\" "
                           "Name=\"offsets\" format=\"ascii\">\n2\n4\n"));
  EXPECT_THAT(b, HasSubstr("Name=\"state\" format=\"ascii\">\n0\n1\n"));
  EXPECT_THAT(b, HasSubstr("Name=\"normal_stress_pa\" format=\"ascii\">\n-150000\n0\n"));
  // Walls: the plate is one square (4 points), the die 48 facets (96 points). The particles'
  // centroid is (1e-3, 0, 0) and their bounding-sphere radius 1e-3 + 5e-4 = 1.5e-3, so the
  // square's half side is 1.5 x 1.5e-3 = 2.25e-3 around (1e-3, 0, -5e-4).
  const std::string w = ReadAll(dir.File("walls_000005.vtp"));
  EXPECT_THAT(w, HasSubstr("NumberOfPoints=\"100\" NumberOfVerts=\"0\" NumberOfLines=\"0\" "
                           "NumberOfStrips=\"0\" NumberOfPolys=\"49\""));
  std::istringstream corners(w.substr(w.find("format=\"ascii\">\n", w.find("<Points>")) + 16));
  double min_x = 1, max_x = -1, min_y = 1, max_y = -1;
  for (int k = 0; k < 4; ++k) {
    double cx, cy, cz;
    corners >> cx >> cy >> cz;
    EXPECT_EQ(cz, -5e-4);
    min_x = std::min(min_x, cx), max_x = std::max(max_x, cx);
    min_y = std::min(min_y, cy), max_y = std::max(max_y, cy);
  }
  EXPECT_NEAR(min_x, 1e-3 - 2.25e-3, 1e-15);
  EXPECT_NEAR(max_x, 1e-3 + 2.25e-3, 1e-15);
  EXPECT_NEAR(min_y, -2.25e-3, 1e-15);
  EXPECT_NEAR(max_y, 2.25e-3, 1e-15);
  EXPECT_THAT(w, HasSubstr("Name=\"wall\" format=\"ascii\">\n0\n1\n1\n"));

  ASSERT_TRUE(WriteVtkCollections({0.0, 2.1e-6}, dir.path()).ok());
  const std::string pvd = ReadAll(dir.File("particles.pvd"));
  EXPECT_THAT(pvd, HasSubstr("<VTKFile type=\"Collection\""));
  EXPECT_THAT(pvd, HasSubstr("<DataSet timestep=\"0\" group=\"\" part=\"0\" "
                             "file=\"particles_000000.vtp\"/>\n<DataSet timestep=\"2.1e-06\" "
                             "group=\"\" part=\"0\" file=\"particles_000001.vtp\"/>\n"));
  EXPECT_THAT(ReadAll(dir.File("walls.pvd")), HasSubstr("file=\"walls_000001.vtp\""));
  EXPECT_THAT(ReadAll(dir.File("bonds.pvd")), HasSubstr("file=\"bonds_000001.vtp\""));
}

TEST(FormatDouble, NonFiniteAndShortest) {
  EXPECT_EQ(FormatDouble(std::nan("")), "nan");
  EXPECT_EQ(FormatDouble(-INFINITY), "-inf");
  EXPECT_EQ(FormatDouble(5e-8), "5e-08");
  EXPECT_EQ(FormatDouble(100.0), "100");
}

}  // namespace
}  // namespace bpmcal
