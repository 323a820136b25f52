// ImportExperiment on crafted CSV files: start detection, averaging, beds, units, delimiters,
// a repetition column, refusals naming file and line, and the content hash.
#include "common/experiment/import.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace bpmcal {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Repetition A: flat 3 points, then 10 N per 0.1 mm. Window 2, rise 2: trailing means
// 0 0 0 .5 1.5 2.5 rise at rows 3 and 4, so the start is row 2 (d = 0.2 mm):
// displacement 0, .1, .2, .3 mm, force 0, 1, 2, 3 N -> F = 1e4 N/m * x.
constexpr char kRepA[] =
    "Time,Distance,Force\n0,0,0\n0.1,0.1,0\n0.2,0.2,0\n0.3,0.3,1\n0.4,0.4,2\n0.5,0.5,3\n";
// Repetition B: means 0 0 0 0 1.5 4.5 7.5 10.5 -> start row 3 (d = 0.2 mm): displacement
// 0 .. .4 mm, force 0, 3, 6, 9, 12 N -> F = 3e4 N/m * x; longer than A.
constexpr char kRepB[] =
    "Time,Distance,Force\n0,0,0\n0.1,0.05,0\n0.2,0.1,0\n0.3,0.2,0\n0.4,0.3,3\n0.5,0.4,6\n"
    "0.6,0.5,9\n0.7,0.6,12\n";

class ImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("experiment_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }
  v1::Experiment Spec(std::vector<std::string> files) {
    v1::Experiment e;
    e.set_id("bead-1");
    for (auto& f : files) e.mutable_source()->add_files(f);
    e.mutable_source()->set_start_window(2);
    e.mutable_source()->set_start_rise_points(2);
    e.mutable_source()->set_grid_points(7);
    return e;
  }
  std::string Error(const v1::Experiment& e) {
    auto r = ImportExperiment(e, dir_);
    EXPECT_FALSE(r.ok());
    EXPECT_TRUE(absl::IsInvalidArgument(r.status())) << r.status();
    return std::string(r.status().message());
  }
  std::string Path(const std::string& name) { return (dir_ / name).lexically_normal().string(); }
  fs::path dir_;
};

// Mean F = 2e4 x, sample std of {1e4 x, 3e4 x} = 2e4 x / sqrt(2), on x = 0 .. 0.3 mm (the
// shorter repetition's range) in 7 points.
void ExpectTwoRepetitionCurve(const v1::ExperimentCurve& c, double x_scale, double y_scale) {
  ASSERT_EQ(c.x_size(), 7);
  for (int k = 0; k < 7; ++k) {
    const double x = 0.5e-4 * k;  // m
    EXPECT_NEAR(c.x(k), x * x_scale, 1e-12 * x_scale) << k;
    EXPECT_NEAR(c.mean(k), 2e4 * x * y_scale, 1e-9 * y_scale) << k;
    EXPECT_NEAR(c.std(k), 2e4 * x / std::sqrt(2.0) * y_scale, 1e-9 * y_scale) << k;
  }
}

TEST_F(ImportTest, OneFilePerRepetition) {
  Write("a.csv", kRepA);
  Write("b.csv", kRepB);
  v1::Experiment spec = Spec({"a.csv", "b.csv"});
  spec.set_weight(2);
  auto e = ImportExperiment(spec, dir_);
  ASSERT_TRUE(e.ok()) << e.status();
  EXPECT_EQ(e->id(), "bead-1");
  EXPECT_EQ(e->weight(), 2);
  ASSERT_EQ(e->repetitions_size(), 2);
  const v1::Repetition& a = e->repetitions(0);
  EXPECT_EQ(a.source(), "a.csv");
  EXPECT_EQ(a.start_index(), 2u);
  EXPECT_THAT(a.force_n(), ::testing::ElementsAre(0, 1, 2, 3));
  EXPECT_THAT(a.time_s(), ::testing::ElementsAre(0.2, 0.3, 0.4, 0.5));
  ASSERT_EQ(a.displacement_m_size(), 4);
  EXPECT_EQ(a.displacement_m(0), 0.0);
  EXPECT_NEAR(a.displacement_m(3), 0.3e-3, 1e-15);
  EXPECT_EQ(e->repetitions(1).start_index(), 3u);
  EXPECT_EQ(e->repetitions(1).force_n_size(), 5);
  ExpectTwoRepetitionCurve(e->curve(), 1.0, 1.0);
  EXPECT_EQ(e->content_hash().size(), 64u);
}

TEST_F(ImportTest, OneSemicolonFileWithRepetitionColumnInGramsForceGivesTheSameCurve) {
  // The same two repetitions, force in gf (F_gf = F_N / 9.80665e-3), decimal commas.
  std::string text = "Test;Time;Distance;Force\n";
  for (auto [label, csv] : {std::pair{"1", kRepA}, std::pair{"2", kRepB}}) {
    std::string rows = std::string(csv).substr(std::string(csv).find('\n') + 1);
    std::istringstream in(rows);
    for (std::string line; std::getline(in, line);) {
      double t, d, f;
      char c;
      std::istringstream(line) >> t >> c >> d >> c >> f;
      std::ostringstream row;
      row.precision(17);
      row << label << ";" << t << ";" << d << ";" << f / 9.80665e-3 << "\n";
      std::string r = row.str();
      std::replace(r.begin(), r.end(), '.', ',');
      text += r;
    }
  }
  Write("all.csv", text);
  v1::Experiment spec = Spec({"all.csv"});
  spec.mutable_source()->set_repetition_column("test");
  spec.mutable_source()->set_force_unit(v1::FORCE_UNIT_GRAM_FORCE);
  auto e = ImportExperiment(spec, dir_);
  ASSERT_TRUE(e.ok()) << e.status();
  ASSERT_EQ(e->repetitions_size(), 2);
  EXPECT_EQ(e->repetitions(0).source(), "all.csv [Test=1]");
  EXPECT_EQ(e->repetitions(1).source(), "all.csv [Test=2]");
  ExpectTwoRepetitionCurve(e->curve(), 1.0, 1.0);
}

TEST_F(ImportTest, BedCurveIsStressOverStrain) {
  Write("a.csv", kRepA);
  Write("b.csv", kRepB);
  v1::Experiment spec = Spec({"a.csv", "b.csv"});
  spec.set_kind(v1::EXPERIMENT_KIND_BED);
  spec.set_initial_height_m(0.01);  // strain = x / 10 mm
  spec.set_die_diameter_m(0.02);    // stress = F / (pi (20 mm)^2 / 4) = F / (pi 1e-4 m^2)
  auto e = ImportExperiment(spec, dir_);
  ASSERT_TRUE(e.ok()) << e.status();
  ExpectTwoRepetitionCurve(e->curve(), 1.0 / 0.01, 1.0 / (std::numbers::pi * 1e-4));
  // The repetitions stay in displacement and force.
  EXPECT_THAT(e->repetitions(0).force_n(), ::testing::ElementsAre(0, 1, 2, 3));
}

TEST_F(ImportTest, RefusalsNameFileLineAndReason) {
  Write("nodist.csv", "Time,Force\n0,0\n");
  EXPECT_EQ(Error(Spec({"nodist.csv"})),
            Path("nodist.csv") + ":1: missing column \"Distance\" (columns: Time, Force)");
  Write("empty.csv", "Time,Distance,Force\n");
  EXPECT_EQ(Error(Spec({"empty.csv"})), Path("empty.csv") + ":2: no data rows after the header");
  Write("text.csv", "Time,Distance,Force\n0,0,0\n0.1,0.1,x\n");
  EXPECT_EQ(Error(Spec({"text.csv"})),
            Path("text.csv") + ":3: column \"Force\": not a number: \"x\"");
  Write("back.csv", "Time,Distance,Force\n0,0.3,0\n0.1,0.2,1\n");
  EXPECT_EQ(Error(Spec({"back.csv"})),
            Path("back.csv") + ":3: distance not increasing: 0.2 after 0.3 on line 2");
  EXPECT_EQ(Error(Spec({"absent.csv"})), Path("absent.csv") + ": cannot open the file");
  Write("flat.csv", "Time,Distance,Force\n0,0,1\n0.1,0.1,1\n0.2,0.2,1\n");
  EXPECT_THAT(Error(Spec({"flat.csv"})), HasSubstr(Path("flat.csv") + ":2-4: no start found"));
  // A good file before a bad one: the bad one is named.
  Write("a.csv", kRepA);
  EXPECT_THAT(Error(Spec({"a.csv", "text.csv"})), HasSubstr("text.csv:3:"));
}

TEST_F(ImportTest, RefusesBadExperimentFieldsNamingThem) {
  Write("a.csv", kRepA);
  v1::Experiment spec = Spec({"a.csv"});
  spec.set_kind(v1::EXPERIMENT_KIND_BED);
  EXPECT_THAT(Error(spec), HasSubstr("experiment.initial_height_m:"));
  spec.set_initial_height_m(0.01);
  EXPECT_THAT(Error(spec), HasSubstr("experiment.die_diameter_m:"));
  spec = Spec({"a.csv"});
  spec.set_id("bad id");
  EXPECT_THAT(Error(spec), HasSubstr("experiment.id:"));
  EXPECT_THAT(Error(Spec({})), HasSubstr("experiment.source.files:"));
  spec = Spec({"a.csv"});
  spec.set_weight(-1);
  EXPECT_THAT(Error(spec), HasSubstr("experiment.weight:"));
}

TEST_F(ImportTest, ContentHashIsStableAcrossReimportAndFollowsTheData) {
  Write("a.csv", kRepA);
  Write("b.csv", kRepB);
  auto first = ImportExperiment(Spec({"a.csv", "b.csv"}), dir_);
  auto again = ImportExperiment(Spec({"a.csv", "b.csv"}), dir_);
  ASSERT_TRUE(first.ok() && again.ok());
  EXPECT_EQ(first->content_hash(), again->content_hash());
  // The same files in another folder, and another id: the same content.
  fs::create_directories(dir_ / "copy");
  fs::copy_file(dir_ / "a.csv", dir_ / "copy" / "a.csv");
  fs::copy_file(dir_ / "b.csv", dir_ / "copy" / "b.csv");
  v1::Experiment moved = Spec({"a.csv", "b.csv"});
  moved.set_id("other");
  auto elsewhere = ImportExperiment(moved, dir_ / "copy");
  ASSERT_TRUE(elsewhere.ok());
  EXPECT_EQ(elsewhere->content_hash(), first->content_hash());
  // One force value changed by 1 mN: a different hash.
  std::string changed = kRepB;
  changed.replace(changed.find("0.5,0.4,6"), 9, "0.5,0.4,6.001");
  Write("b.csv", changed);
  auto other = ImportExperiment(Spec({"a.csv", "b.csv"}), dir_);
  ASSERT_TRUE(other.ok());
  EXPECT_NE(other->content_hash(), first->content_hash());
  // Other options over the same files (grid) change the curve and so the hash.
  v1::Experiment coarse = Spec({"a.csv", "b.csv"});
  coarse.mutable_source()->set_grid_points(3);
  EXPECT_NE(ImportExperiment(coarse, dir_)->content_hash(), other->content_hash());
}

}  // namespace
}  // namespace bpmcal
