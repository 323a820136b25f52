// MUSEN import against the fixture written by MUSEN 1.74.2 itself (tests/fixtures/musen/, whose
// README states the expected values quoted here), plus malformed inputs and the CLI.
#include "solver/io/musen_import.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "common/formats/spec_file.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/io/test_files.h"

namespace bpmcal {
namespace {

using ::testing::AllOf;
using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;
using testing_io::ReadAll;
using testing_io::TempDir;

const std::string kDir = std::string(BPMCAL_SOURCE_DIR) + "/tests/fixtures/musen/";
const std::string kScene = kDir + "musen-small-scene.txt";
const std::string kScript = kDir + "musen-small-piston-script.txt";

std::string Joined(const std::vector<std::string>& v) { return absl::StrJoin(v, "\n"); }

const v1::Wall* FindWall(const v1::Scene& s, const std::string& name) {
  for (const v1::Wall& w : s.walls())
    if (w.name() == name) return &w;
  return nullptr;
}

TEST(MusenImport, FixtureParticlesAsTheReadmeStates) {
  absl::StatusOr<MusenImport> r = ImportMusenFiles(kScene, kScript);
  ASSERT_TRUE(r.ok()) << r.status();
  const v1::Scene& s = r->spec.scene();
  ASSERT_EQ(s.particles_size(), 52);
  std::map<std::string, int> per_material;
  double mass = 0.0;
  for (const v1::Particle& p : s.particles()) {
    const v1::Material& m = s.materials(p.material());
    ++per_material[m.name()];
    EXPECT_EQ(p.radius_m(), m.name() == "PART_A" ? 0.00015 : 0.00012);
    mass += m.density_kg_m3() * 4.0 / 3.0 * M_PI * std::pow(p.radius_m(), 3);
  }
  EXPECT_EQ(per_material["PART_A"], 26);
  EXPECT_EQ(per_material["PART_B"], 26);
  EXPECT_NEAR(mass, 5.566e-8, 0.001e-8);  // README: 5.566e-8 kg (4 digits)
  // IDs 0-51 are the particles, in order, so index = MUSEN ID. Exact doubles from the README.
  const v1::Particle& p0 = s.particles(0);
  EXPECT_EQ(s.materials(p0.material()).name(), "PART_A");
  EXPECT_EQ(p0.position_m().x(), -2.2491971170043326e-05);
  EXPECT_EQ(p0.position_m().y(), 0.00046352465660752875);
  EXPECT_EQ(p0.position_m().z(), 0.00078818049072773306);
  EXPECT_EQ(p0.velocity_m_s().x(), 0.0);
  EXPECT_EQ(p0.angular_velocity_rad_s().z(), 0.0);
  EXPECT_EQ(s.particles(28).radius_m(), 0.00012);
  EXPECT_EQ(s.particles(28).position_m().z(), 0.0011271286923822195);
  EXPECT_EQ(s.materials(s.particles(28).material()).name(), "PART_B");
  EXPECT_EQ(s.particles(49).position_m().z(), 0.00015000000000000001);
}

TEST(MusenImport, FixtureBondsAsTheReadmeStates) {
  absl::StatusOr<MusenImport> r = ImportMusenFiles(kScene, kScript);
  ASSERT_TRUE(r.ok()) << r.status();
  const v1::Scene& s = r->spec.scene();
  ASSERT_EQ(s.bonds_size(), 123);
  const v1::Bond& first = s.bonds(0);  // MUSEN bond 52
  EXPECT_EQ(first.i(), 10u);
  EXPECT_EQ(first.j(), 29u);
  EXPECT_EQ(2.0 * first.radius_m(), 0.0001600000000000000130884886);
  EXPECT_EQ(first.initial_length_m(), 0.0002699652446757772462741787);
  const v1::Vec3& a = s.particles(10).position_m();
  const v1::Vec3& b = s.particles(29).position_m();
  const double dist = std::sqrt(std::pow(a.x() - b.x(), 2) + std::pow(a.y() - b.y(), 2) +
                                std::pow(a.z() - b.z(), 2));
  EXPECT_NEAR(first.initial_length_m(), dist, 1e-15 * dist);  // README: L0 = |x10 - x29|
  const v1::Bond& last = s.bonds(122);                        // MUSEN bond 174
  EXPECT_EQ(last.i(), 32u);
  EXPECT_EQ(last.j(), 26u);
  EXPECT_EQ(last.initial_length_m(), 0.0002999298616288026972723224);
  int aa = 0, ab = 0, bb = 0, particle0 = 0;
  for (const v1::Bond& bond : s.bonds()) {
    EXPECT_EQ(bond.radius_m(), 0.5 * 1.6e-4);
    const bool ai = s.particles(bond.i()).radius_m() == 0.00015;
    const bool aj = s.particles(bond.j()).radius_m() == 0.00015;
    (ai && aj ? aa : ai || aj ? ab : bb)++;
    if (bond.i() == 0 || bond.j() == 0) ++particle0;
    EXPECT_GE(bond.initial_length_m(), 239.9e-6 - 0.05e-6);
    EXPECT_LE(bond.initial_length_m(), 336.5e-6 + 0.05e-6);
  }
  EXPECT_EQ(aa, 39);
  EXPECT_EQ(ab, 62);
  EXPECT_EQ(bb, 22);
  EXPECT_EQ(particle0, 4);  // README: particle 0 has 4 bonds
}

TEST(MusenImport, FixtureMaterialsLawsAndScript) {
  absl::StatusOr<MusenImport> r = ImportMusenFiles(kScene, kScript);
  ASSERT_TRUE(r.ok()) << r.status();
  const v1::Scene& s = r->spec.scene();
  std::map<std::string, const v1::Material*> m;
  for (const v1::Material& mat : s.materials()) m[mat.name()] = &mat;
  ASSERT_EQ(m.size(), 3u);  // the bond compound becomes the bond law, not a material
  EXPECT_EQ(m["PART_A"]->density_kg_m3(), 90);
  EXPECT_EQ(m["PART_A"]->youngs_modulus_pa(), 5e6);
  EXPECT_EQ(m["PART_A"]->poisson_ratio(), 0.2);
  EXPECT_EQ(m["PART_B"]->density_kg_m3(), 120);
  EXPECT_EQ(m["PART_B"]->youngs_modulus_pa(), 6e6);
  EXPECT_EQ(m["PART_B"]->poisson_ratio(), 0.25);
  EXPECT_EQ(m["STEEL"]->youngs_modulus_pa(), 2.1e11);
  EXPECT_EQ(m["STEEL"]->poisson_ratio(), 0.3);
  const v1::BondLaw& bl = s.bond_law();
  EXPECT_EQ(bl.youngs_modulus_pa(), 4e6);
  EXPECT_EQ(bl.poisson_ratio(), 0.2);
  // MODEL_SB_PARAMS PLASTIC_STRAIN_COMPR 0.0352 SOFTNESS_RATIO_COMPR -0.9 HARDNESS_RATIO_COMPR 30;
  // the other keys at ModelSBAerogel's defaults.
  EXPECT_EQ(bl.yield_strain(), 0.0352);
  EXPECT_EQ(bl.softening_ratio(), -0.9);
  EXPECT_EQ(bl.interlocking_ratio(), 30);
  EXPECT_EQ(bl.tension_yield_strain(), 0.05);
  EXPECT_EQ(bl.tension_softening_ratio(), 0.0);
  EXPECT_EQ(bl.tension_interlocking_ratio(), 0.1);
  EXPECT_EQ(bl.break_strain(), 0.5);
  EXPECT_FALSE(bl.elastic_only());
  // The most numerous compound's pairs (a tie: PART_A, the first record) stand for all.
  EXPECT_EQ(s.particle_contact().restitution(), 0.5);
  EXPECT_EQ(s.particle_contact().sliding_friction(), 0.4);
  EXPECT_EQ(s.particle_contact().rolling_friction(), 0.2);
  EXPECT_EQ(s.wall_contact().restitution(), 0.6);
  EXPECT_EQ(s.wall_contact().sliding_friction(), 0.25);
  EXPECT_EQ(s.wall_contact().rolling_friction(), 0.05);
  EXPECT_EQ(s.compatibility(), v1::COMPATIBILITY_MUSEN);
  EXPECT_EQ(s.bonded_contact(), v1::BONDED_CONTACT_ALWAYS);  // CONNECTED_PP_CONTACT YES
  EXPECT_EQ(s.gravity_m_s2().z(), -9.81);
  EXPECT_EQ(s.domain().min_m().x(), -0.002);
  EXPECT_EQ(s.domain().max_m().z(), 0.00174713);
  const v1::Scenario& sc = r->spec.scenario();
  EXPECT_EQ(sc.time_step_s(), 5e-8);
  EXPECT_EQ(sc.stop().max_time_s(), 5e-3);
  ASSERT_TRUE(sc.has_compaction());
  EXPECT_EQ(sc.compaction().piston_velocity_m_s(), 0.1);
  EXPECT_DOUBLE_EQ(sc.compaction().sample_displacement_m(), 0.1 * 5e-5);  // v_p SAVING_STEP
  EXPECT_TRUE(ValidateSpec(r->spec).ok()) << ValidateSpec(r->spec);
}

TEST(MusenImport, FixturePlatesBecomePlanesAndTheBladeIsListed) {
  absl::StatusOr<MusenImport> r = ImportMusenFiles(kScene, kScript);
  ASSERT_TRUE(r.ok()) << r.status();
  const v1::Scene& s = r->spec.scene();
  ASSERT_EQ(s.walls_size(), 2);
  const v1::Wall* bottom = FindWall(s, "bottom");
  const v1::Wall* piston = FindWall(s, "piston");
  ASSERT_NE(bottom, nullptr);
  ASSERT_NE(piston, nullptr);
  EXPECT_EQ(bottom->plane().point_m().z(), 0.0);
  EXPECT_EQ(bottom->plane().normal().z(), 1.0);  // (p2-p1)x(p3-p1) of wall 175 is +z
  EXPECT_EQ(bottom->velocity_m_s().z(), 0.0);
  EXPECT_EQ(piston->plane().point_m().z(), 0.0012471286923822196);
  EXPECT_EQ(piston->plane().normal().z(), -1.0);
  EXPECT_EQ(piston->velocity_m_s().z(), -0.1);
  EXPECT_EQ(s.materials(piston->material()).name(), "STEEL");
  // Particle 28 touches the piston: z + r = piston z (README).
  EXPECT_EQ(s.particles(28).position_m().z() + s.particles(28).radius_m(),
            piston->plane().point_m().z());
  const std::string u = Joined(r->unmapped);
  EXPECT_THAT(u, HasSubstr("geometry Blade: rotation (omega 0 0 10 rad/s)"));
  EXPECT_THAT(u, HasSubstr("particle-particle interactions differ"));
  EXPECT_THAT(u, HasSubstr("PART_B-PART_B (e 0.4, mu_s 0.3, mu_r 0.1)"));
  EXPECT_THAT(u, HasSubstr("particle-wall interactions differ"));
  EXPECT_THAT(Joined(r->notes), HasSubstr("orientations (key 31) dropped"));
}

TEST(MusenImport, WithoutScriptUsesMusenDefaultsAndSaysSo) {
  absl::StatusOr<MusenImport> r = ImportMusenFiles(kScene, "");
  ASSERT_TRUE(r.ok()) << r.status();
  const v1::Scene& s = r->spec.scene();
  EXPECT_EQ(s.gravity_m_s2().z(), -9.81);  // MUSEN's EXT_ACCEL default
  EXPECT_EQ(s.bonded_contact(), v1::BONDED_CONTACT_ALWAYS);
  EXPECT_EQ(s.bond_law().yield_strain(), 0.1);  // ModelSBAerogel defaults
  EXPECT_EQ(s.bond_law().softening_ratio(), -2.0);
  EXPECT_EQ(r->spec.scenario().time_step_s(), RecommendedTimeStep(s));
  // The stored motion of 26 (piston v = -0.1 on [0, 1000] s) still makes a compaction.
  EXPECT_EQ(r->spec.scenario().compaction().piston_velocity_m_s(), 0.1);
  const std::string n = Joined(r->notes);
  EXPECT_THAT(n, HasSubstr("EXT_ACCEL not given"));
  EXPECT_THAT(n, HasSubstr("END_TIME not given"));
  EXPECT_THAT(n, HasSubstr("SIMULATION_STEP not given"));
}

std::string Fixture() { return ReadAll(kScene); }

TEST(MusenImport, TruncatedLineIsRefusedWithFileAndLine) {
  std::string text = Fixture();
  // Cut the file inside the object line of particle 3 (line 4): its TD groups stop short.
  const std::size_t line4 = text.find("\n0 3 ");
  ASSERT_NE(line4, std::string::npos);
  text = text.substr(0, text.find(" 12 ", line4) + 10);
  absl::StatusOr<MusenImport> r = ImportMusen(text, "cut.txt", "", "");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), AllOf(HasSubstr("cut.txt:4:"), HasSubstr("truncated")));
}

TEST(MusenImport, MalformedRecordsAreRefusedWithFileAndLine) {
  const std::string text = Fixture();
  struct Case {
    std::string from, to, expect;
  } cases[] = {
      {"\n22 -0.002", "\n99 -0.002", "unknown record key 99"},
      {"0 0 1 1 5 0.00015", "0 0 1 1 5 abc", "is not a finite number"},
      {"0 52 1 9 5 10 29", "0 52 1 9 5 10 999", "bond 52: end 999 is not a particle"},
      {"0 0 1 1 5", "0 0 5 1 1", "expected key 1 (type)"},
      {"27 2 175 176", "27 2 175 52", "object 52 is not a triangular wall"},
      {"\n28 0 0 0 0 0 0 0 0 0 0", "\n28 0 0 0", "truncated: record 28 needs 10 values"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    const std::string bad = absl::StrReplaceAll(text, {{c.from, c.to}});
    ASSERT_NE(bad, text);
    absl::StatusOr<MusenImport> r = ImportMusen(bad, "bad.txt", "", "");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(r.status().message(), AllOf(HasSubstr("bad.txt:"), HasSubstr(c.expect)));
  }
  absl::StatusOr<MusenImport> none = ImportMusen("22 0 0 0 1 1 1\n", "empty.txt", "", "");
  ASSERT_FALSE(none.ok());
  EXPECT_THAT(none.status().message(), HasSubstr("no particle"));
}

TEST(MusenImport, ScriptKeysMapOrAreListed) {
  const std::string text = Fixture();
  const std::string script =
      "JOB\nCOMPONENT IMPORT_FROM_TEXT\nJOB\nmodel_pp ModelPPHertzMindlin\n"
      "MODEL_PW ModelPWHertzMindlin\nMODEL_SB ModelSBElastic\nCONNECTED_PP_CONTACT NO\n"
      "SIMULATION_STEP 1e-8\nEND_TIME 2e-3\nEXT_ACCEL 0 0 0\n"
      "GEOMETRY_MOTION_TIME 1 0 1000 0 0 -0.2 0 0 0 0 0 0\n"
      "GEOMETRY_MOTION_TIME Blade 0 1000 0 0 0 0 0 0 0 0 0\n"
      "INTERACTION_PROPERTY SLIDING_FRICTION PART_A PART_B 0.4\n"
      "INTERACTION_PROPERTY RESTITUTION_COEFFICIENT PART_A PART_B 0.5\n"
      "INTERACTION_PROPERTY ROLLING_FRICTION PART_A PART_B 0.2\n"
      "STOP_CRITERION BROKEN_BONDS 10\nFANCY_KEY 1\n";
  absl::StatusOr<MusenImport> r = ImportMusen(text, "s.txt", script, "run.txt");
  ASSERT_TRUE(r.ok()) << r.status();
  const v1::Scene& s = r->spec.scene();
  EXPECT_EQ(s.bonded_contact(), v1::BONDED_CONTACT_NEVER);
  EXPECT_TRUE(s.bond_law().elastic_only());
  EXPECT_EQ(s.gravity_m_s2().z(), 0.0);
  EXPECT_EQ(r->spec.scenario().time_step_s(), 1e-8);
  // Geometry index 1 (0-based) is the Piston; the script's motion replaces the stored one.
  EXPECT_EQ(r->spec.scenario().compaction().piston_velocity_m_s(), 0.2);
  EXPECT_EQ(r->spec.scenario().stop().max_time_s(), 2e-3);
  const std::string u = Joined(r->unmapped);
  EXPECT_THAT(u, HasSubstr("run.txt:16: STOP_CRITERION BROKEN_BONDS 10"));
  EXPECT_THAT(u, HasSubstr("run.txt:17: FANCY_KEY 1"));
  // A-B now equals A-A: only B-B differs among particle pairs.
  EXPECT_THAT(u, Not(HasSubstr("PART_A-PART_B (")));
  EXPECT_THAT(u, HasSubstr("PART_B-PART_B ("));
  // The Blade no longer rotates but still does not cover the particles.
  EXPECT_THAT(u, Not(HasSubstr("rotation")));
  EXPECT_THAT(u, HasSubstr("geometry Blade: finite plate"));

  absl::StatusOr<MusenImport> bad = ImportMusen(text, "s.txt", "SIMULATION_STEP\n", "run.txt");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), AllOf(HasSubstr("run.txt:1:"), HasSubstr("truncated")));
  absl::StatusOr<MusenImport> neg = ImportMusen(text, "s.txt", "END_TIME -1\n", "run.txt");
  ASSERT_FALSE(neg.ok());
  EXPECT_THAT(neg.status().message(), HasSubstr("run.txt:1: END_TIME: must be > 0"));
}

TEST(MusenImport, BentPlateIsNotAPlane) {
  // Lift one vertex of the bottom plate's second triangle by 1 um: 1e-6 m / 4.24e-3 m (the
  // plate's diagonal) = 2.4e-4, above the relative tolerance kMusenFlatTolerance = 1e-6.
  const std::string text = Fixture();
  const std::string from = "-0.0015 -0.0015 0 0.0015 0.0015 0 -0.0015 0.0015 0 ";
  ASSERT_NE(text.find(from), std::string::npos);
  const std::string bent =
      absl::StrReplaceAll(text, {{from, "-0.0015 -0.0015 0 0.0015 0.0015 0 -0.0015 0.0015 1e-6 "}});
  absl::StatusOr<MusenImport> r = ImportMusen(bent, "bent.txt", "", "");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_THAT(Joined(r->unmapped), HasSubstr("geometry BottomPlate: not flat"));
  EXPECT_EQ(FindWall(r->spec.scene(), "bottom"), nullptr);
  // 1e-12 m (2.4e-10 of the diagonal) is within the tolerance: still a plane.
  const std::string flat = absl::StrReplaceAll(
      text, {{from, "-0.0015 -0.0015 0 0.0015 0.0015 0 -0.0015 0.0015 1e-12 "}});
  absl::StatusOr<MusenImport> f = ImportMusen(flat, "flat.txt", "", "");
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_THAT(Joined(f->unmapped), Not(HasSubstr("not flat")));
  EXPECT_NE(FindWall(f->spec.scene(), "bottom"), nullptr);
}

int RunSim(const std::string& args, const TempDir& dir) {
  const std::string cmd = absl::StrCat(BPMCAL_SIM, " ", args, " > ", dir.File("out.txt"), " 2>&1");
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(MusenImportCli, RefusesUnmappedUnlessAllowed) {
  TempDir dir;
  const std::string spec = dir.File("spec.json");
  EXPECT_EQ(
      RunSim(absl::StrCat("import musen ", kScene, " --script ", kScript, " --out ", spec), dir),
      3);
  const std::string out = ReadAll(dir.File("out.txt"));
  EXPECT_THAT(out, HasSubstr("UNMAPPED: "));
  EXPECT_THAT(out, HasSubstr("5 MUSEN setting(s) without an equivalent"));
  EXPECT_FALSE(std::filesystem::exists(spec));
  EXPECT_EQ(RunSim(absl::StrCat("import musen ", kScene, " --script ", kScript, " --out ", spec,
                                " --allow-unmapped"),
                   dir),
            0);
  absl::StatusOr<v1::SimulationSpec> loaded = LoadSpecFile(spec);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->scene().particles_size(), 52);
  EXPECT_EQ(loaded->scene().bonds_size(), 123);
  TempDir other;
  other.Write("cut.txt", "0 0 1 1 5 0.00015\n");
  EXPECT_EQ(RunSim(absl::StrCat("import musen ", other.File("cut.txt"), " --out ", spec), dir), 3);
  EXPECT_THAT(ReadAll(dir.File("out.txt")), HasSubstr("cut.txt:1: truncated"));
}

}  // namespace
}  // namespace bpmcal
