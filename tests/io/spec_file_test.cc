#include "common/formats/spec_file.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/io/test_files.h"

namespace bpmcal {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing_io::TempDir;

// A valid two-particle spec; tests break one thing at a time by text substitution.
constexpr char kGoodSpec[] = R"({
  "scene": {
    "materials": [{"name": "a", "youngs_modulus_pa": 5e6, "poisson_ratio": 0.2,
                   "density_kg_m3": 90}],
    "particle_contact": {"restitution": 0.5},
    "bond_law": {"youngs_modulus_pa": 4e6, "poisson_ratio": 0.2, "yield_strain": 0.0352,
                 "softening_ratio": -0.9, "interlocking_ratio": 30},
    "particles": [
      {"position_m": {"x": 0}, "radius_m": 1e-4},
      {"position_m": {"x": 2e-4}, "radius_m": 1e-4}
    ],
    "bonds": [{"i": 0, "j": 1, "radius_m": 8e-5}]
  },
  "scenario": {"time_step_s": 1e-8, "dynamic": {"end_time_s": 1e-6}}
})";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Loads `text` as a spec file and returns the error message ("" if it loaded).
std::string LoadError(const TempDir& dir, const std::string& text) {
  const std::string path = dir.Write("spec.json", text);
  absl::StatusOr<v1::SimulationSpec> spec = LoadSpecFile(path);
  if (spec.ok()) return "";
  EXPECT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument) << spec.status();
  return std::string(spec.status().message());
}

TEST(LoadSpecFile, GoodSpecLoadsWithItsValues) {
  TempDir dir;
  absl::StatusOr<v1::SimulationSpec> spec = LoadSpecFile(dir.Write("spec.json", kGoodSpec));
  ASSERT_TRUE(spec.ok()) << spec.status();
  ASSERT_EQ(spec->scene().particles_size(), 2);
  EXPECT_EQ(spec->scene().particles(1).position_m().x(), 2e-4);
  EXPECT_EQ(spec->scene().bonds(0).radius_m(), 8e-5);
  EXPECT_EQ(spec->scenario().time_step_s(), 1e-8);
}

TEST(LoadSpecFile, WrongTypeNamesFileAndField) {
  TempDir dir;
  const std::string msg =
      LoadError(dir, Replace(kGoodSpec, R"("radius_m": 1e-4},)", R"("radius_m": "big"},)"));
  EXPECT_THAT(msg, StartsWith(dir.File("spec.json") + ": scene.particles[0].radius_m: "));
  EXPECT_THAT(msg, HasSubstr("invalid value"));
}

TEST(LoadSpecFile, UnknownFieldNamesFileAndField) {
  TempDir dir;
  const std::string msg =
      LoadError(dir, Replace(kGoodSpec, R"("radius_m": 8e-5)", R"("radius_m": 8e-5, "radiuz": 1)"));
  EXPECT_EQ(msg, dir.File("spec.json") +
                     ": scene.bonds[0].radiuz: unknown field (see docs/scene-format.md)");
}

TEST(LoadSpecFile, NegativeRadiusRejectedByValidation) {
  TempDir dir;
  const std::string msg = LoadError(dir, Replace(kGoodSpec, R"({"x": 2e-4}, "radius_m": 1e-4})",
                                                 R"({"x": 2e-4}, "radius_m": -1e-4})"));
  EXPECT_EQ(msg, dir.File("spec.json") + ": scene.particles[1].radius_m: must be > 0");
}

TEST(LoadSpecFile, BondIndexOutOfRange) {
  TempDir dir;
  const std::string msg = LoadError(dir, Replace(kGoodSpec, R"("j": 1)", R"("j": 7)"));
  EXPECT_THAT(msg, StartsWith(dir.File("spec.json") + ": scene.bonds[0].j: "));
  EXPECT_THAT(msg, HasSubstr("no such particle"));
}

TEST(LoadSpecFile, NegativeUnsignedIndexIsAWrongType) {
  TempDir dir;
  const std::string msg = LoadError(dir, Replace(kGoodSpec, R"("i": 0)", R"("i": -1)"));
  EXPECT_THAT(msg, StartsWith(dir.File("spec.json") + ": scene.bonds[0].i: invalid value -1"));
}

TEST(LoadSpecFile, SyntaxErrorNamesFile) {
  TempDir dir;
  const std::string msg = LoadError(dir, Replace(kGoodSpec, R"("bonds": [)", R"("bonds": [,)"));
  // Line 12 of kGoodSpec is `    "bonds": [`: 4 spaces + 10 characters, so the ',' is column 15.
  EXPECT_EQ(msg, dir.File("spec.json") +
                     ": invalid JSON at line 12, column 15: expected a value, found ','");
}

TEST(LoadSpecFile, TrailingCommaIsRefusedWithItsPosition) {
  // Protobuf's own JSON parser would accept this; other JSON tools do not (json_syntax.h).
  TempDir dir;
  const std::string msg =
      LoadError(dir, Replace(kGoodSpec, R"("radius_m": 8e-5}])", R"("radius_m": 8e-5},])"));
  // `    "bonds": [{"i": 0, "j": 1, "radius_m": 8e-5},]`: the ']' after the comma is column 50.
  EXPECT_EQ(msg, dir.File("spec.json") +
                     ": invalid JSON at line 12, column 50: trailing comma before ']'");
}

TEST(LoadSpecFile, MissingFileIsNotFound) {
  absl::StatusOr<v1::SimulationSpec> spec = LoadSpecFile("/nonexistent/bpmcal/spec.json");
  ASSERT_FALSE(spec.ok());
  EXPECT_EQ(spec.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(spec.status().message()),
              StartsWith("/nonexistent/bpmcal/spec.json: cannot read: "));
}

TEST(LoadSceneAndScenario, ErrorNamesTheFileHoldingTheField) {
  TempDir dir;
  const std::string scene = dir.Write("scene.json", R"({
    "materials": [{"youngs_modulus_pa": 5e6, "poisson_ratio": 0.2, "density_kg_m3": 90}],
    "particle_contact": {"restitution": 0.5},
    "particles": [{"radius_m": 1e-4}]})");
  const std::string good = dir.Write("good.json", R"({"time_step_s": 1e-8,
    "dynamic": {"end_time_s": 1e-6}})");
  const std::string bad = dir.Write("bad.json", R"({"time_step_s": -1e-8,
    "dynamic": {"end_time_s": 1e-6}})");
  absl::StatusOr<v1::SimulationSpec> ok = LoadSceneAndScenario(scene, good);
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->scene().particles(0).radius_m(), 1e-4);
  absl::StatusOr<v1::SimulationSpec> st = LoadSceneAndScenario(scene, bad);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.status().message(), bad + ": scenario.time_step_s: must be > 0");
  // A parse error in the scene file gets the "scene." prefix and the scene file's name.
  const std::string typo = dir.Write("typo.json", R"({"particlez": []})");
  st = LoadSceneAndScenario(typo, good);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.status().message(),
            typo + ": scene.particlez: unknown field (see docs/scene-format.md)");
}

TEST(LoadSceneFile, AcceptsSceneOrBareAgglomerate) {
  TempDir dir;
  absl::StatusOr<v1::Scene> bare =
      LoadSceneFile(dir.Write("a.json", R"({"diameter_m": 2e-3, "seed": 5})"));
  ASSERT_TRUE(bare.ok()) << bare.status();
  EXPECT_EQ(bare->agglomerate().diameter_m(), 2e-3);
  EXPECT_EQ(bare->agglomerate().seed(), 5u);
  absl::StatusOr<v1::Scene> scene =
      LoadSceneFile(dir.Write("s.json", R"({"agglomerate": {"particle_count": 12}})"));
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_EQ(scene->agglomerate().particle_count(), 12u);
  // Neither: the Scene error is reported.
  absl::StatusOr<v1::Scene> bad = LoadSceneFile(dir.Write("b.json", R"({"diameter": 1})"));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(),
            dir.File("b.json") + ": scene.diameter: unknown field (see docs/scene-format.md)");
}

TEST(ToJson, RoundTripsThroughParseJson) {
  v1::SimulationSpec spec;
  ASSERT_TRUE(ParseJson(kGoodSpec, "", &spec).ok());
  v1::SimulationSpec again;
  ASSERT_TRUE(ParseJson(ToJson(spec), "", &again).ok());
  EXPECT_EQ(spec.SerializeAsString(), again.SerializeAsString());
}

TEST(WriteFileAtomically, WritesWholeFileAndLeavesNoTemporary) {
  TempDir dir;
  ASSERT_TRUE(WriteFileAtomically(dir.File("x.txt"), "hello\n").ok());
  EXPECT_EQ(testing_io::ReadAll(dir.File("x.txt")), "hello\n");
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"x.txt"});
  EXPECT_FALSE(WriteFileAtomically("/nonexistent/bpmcal/x.txt", "x").ok());
}

}  // namespace
}  // namespace bpmcal
