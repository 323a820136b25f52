// bpmcal-sim end to end: exit codes, output files and their consistency, nothing left behind.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "absl/strings/str_cat.h"
#include "common/formats/spec_file.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "tests/io/test_files.h"

extern char** environ;

namespace bpmcal {
namespace {

using ::testing::HasSubstr;
using testing_io::ParseCsv;
using testing_io::ReadAll;
using testing_io::TempDir;

const std::string kRoot = BPMCAL_SOURCE_DIR;

struct Outcome {
  int code = -1;
  std::string out, err;
};

// Starts bpmcal-sim with `args`, stdout/stderr to files in `dir`; returns its pid.
pid_t Start(const TempDir& dir, const std::vector<std::string>& args) {
  std::vector<std::string> all = {BPMCAL_SIM};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, dir.File("stdout.txt").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, dir.File("stderr.txt").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

Outcome Wait(const TempDir& dir, pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  Outcome o;
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  o.out = ReadAll(dir.File("stdout.txt"));
  o.err = ReadAll(dir.File("stderr.txt"));
  std::filesystem::remove(dir.File("stdout.txt"));
  std::filesystem::remove(dir.File("stderr.txt"));
  return o;
}

Outcome Sim(const TempDir& dir, const std::vector<std::string>& args) {
  return Wait(dir, Start(dir, args));
}

TEST(BpmcalSim, HelpAndUsageErrors) {
  TempDir dir;
  Outcome help = Sim(dir, {"--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_THAT(help.out, HasSubstr("exit codes:"));
  EXPECT_EQ(Sim(dir, {}).code, 2);
  EXPECT_EQ(Sim(dir, {"frobnicate"}).code, 2);
  Outcome bad_option = Sim(dir, {"run", "x.json", "--out", dir.File("o"), "--bogus"});
  EXPECT_EQ(bad_option.code, 2);
  EXPECT_THAT(bad_option.err, HasSubstr("unknown option --bogus"));
  EXPECT_EQ(Sim(dir, {"run", "x.json"}).code, 2);  // no --out
  EXPECT_TRUE(dir.Entries().empty());
}

TEST(BpmcalSim, BadInputExitsThreeNamingFileAndFieldAndLeavesNothing) {
  TempDir dir;
  std::string text = ReadAll(kRoot + "/examples/bonded-pair/spec.json");
  text.replace(text.find("\"radius_m\": 1.525e-4"), 20, "\"radius_m\": -1.525e-4");
  const std::string spec = dir.Write("bad.json", text);
  Outcome o = Sim(dir, {"run", spec, "--out", dir.File("out")});
  EXPECT_EQ(o.code, 3);
  EXPECT_THAT(o.err, HasSubstr(spec + ": scene.particles[0].radius_m: must be > 0"));
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"bad.json"});  // no out, no temporary

  Outcome missing = Sim(dir, {"run", dir.File("none.json"), "--out", dir.File("out")});
  EXPECT_EQ(missing.code, 3);
  EXPECT_THAT(missing.err, HasSubstr(dir.File("none.json") + ": cannot read"));
}

TEST(BpmcalSim, GenerateWritesTheExpandedScene) {
  TempDir dir;
  // N = round(0.5 (1.64 mm / 0.3 mm)^3) = round(81.7) = 82 (physics.md §1).
  const std::string in = dir.Write(
      "a.json",
      R"({"agglomerate": {"particle_radius_m": 3e-4, "solid_fraction": 0.5, "seed": 1}})");
  Outcome o = Sim(dir, {"generate", in, "--out", dir.File("scene.json")});
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("particles 82 "));
  absl::StatusOr<v1::Scene> scene = LoadSceneFile(dir.File("scene.json"));
  ASSERT_TRUE(scene.ok()) << scene.status();
  EXPECT_EQ(scene->particles_size(), 82);
  EXPECT_FALSE(scene->has_agglomerate());
  EXPECT_GT(scene->bonds_size(), 82);  // coordination > 2 in a packing at phi 0.5
  EXPECT_THAT(o.out, HasSubstr(absl::StrCat("bonds ", scene->bonds_size(), " ")));

  // r = 2 mm > D/2 = 1.64 mm: refused with the field named, no output file.
  const std::string bad = dir.Write("bad.json", R"({"agglomerate": {"particle_radius_m": 2e-3}})");
  o = Sim(dir, {"generate", bad, "--out", dir.File("bad_scene.json")});
  EXPECT_EQ(o.code, 3);
  EXPECT_THAT(o.err, HasSubstr(bad + ": scene.agglomerate.particle_radius_m: must be > 0 and < "
                                     "diameter_m/2"));
  EXPECT_FALSE(std::filesystem::exists(dir.File("bad_scene.json")));
}

TEST(BpmcalSim, RunWritesConsistentOutputs) {
  TempDir dir;
  const std::string out = dir.File("pair");
  Outcome o =
      Sim(dir, {"run", kRoot + "/examples/bonded-pair/spec.json", "--out", out, "--threads", "1"});
  ASSERT_EQ(o.code, 0) << o.err;
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(out))
    files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"bond_stats.csv", "curve.csv", "spec.json",
                                             "states.csv", "summary.json", "walls.csv"}));
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"pair"});  // no temporary left

  // 3 output times x 2 particles.
  const auto rows = ParseCsv(ReadAll(out + "/states.csv"));
  ASSERT_EQ(rows.size(), 7u);
  // Momentum conservation (no wall contact: the floor is 1 mm below): the centre of mass moves
  // at v0/2 = 5 mm/s from 152.5 um, so at the last output time t, x_cm = 152.5e-6 + 5e-3 t.
  // Tolerance 1e-12 m (rounding of ~4000 position updates of ~1e-10 m each).
  const double t = std::strtod(rows[5][0].c_str(), nullptr);
  EXPECT_NEAR(t, 2e-4, 5e-8);  // first step >= 2e-4 s
  const double x0 = std::strtod(rows[5][2].c_str(), nullptr);
  const double x1 = std::strtod(rows[6][2].c_str(), nullptr);
  EXPECT_NEAR(0.5 * (x0 + x1), 152.5e-6 + 5e-3 * t, 1e-12);
  // The bond oscillates elastically: |x1 - x0 - L0| <= v0 / omega = 10.4 nm
  // (docs/scene-format.md's hand calculation), +2 % for the time discretisation.
  EXPECT_LE(std::fabs(x1 - x0 - 305e-6), 10.4e-9 * 1.02);

  // summary.json: valid JSON, steps = end time / dt = 2e-4 / 5e-8 = 4000 (+1 for rounding).
  google::protobuf::Struct summary;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(ReadAll(out + "/summary.json"), &summary).ok());
  const auto& facts = summary.fields().at("facts").struct_value().fields();
  const double steps = std::strtod(facts.at("steps").string_value().c_str(), nullptr);
  EXPECT_GE(steps, 4000);
  EXPECT_LE(steps, 4001);
  EXPECT_EQ(summary.fields().at("structure").struct_value().fields().at("bonds").number_value(), 1);
  // spec.json is the input and loads again.
  EXPECT_TRUE(LoadSpecFile(out + "/spec.json").ok());

  // Same folder again: refused (6) and the old output kept; --overwrite replaces it.
  Outcome again = Sim(dir, {"run", kRoot + "/examples/bonded-pair/spec.json", "--out", out});
  EXPECT_EQ(again.code, 6);
  EXPECT_THAT(again.err, HasSubstr("--overwrite"));
  EXPECT_TRUE(std::filesystem::exists(out + "/curve.csv"));
  EXPECT_EQ(Sim(dir, {"run", kRoot + "/examples/bonded-pair/spec.json", "--out", out, "--overwrite",
                      "--quiet"})
                .code,
            0);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"pair"});
}

TEST(BpmcalSim, UnstableTimeStepExitsThreeAndDivergenceExitsFour) {
  TempDir dir;
  absl::StatusOr<v1::SimulationSpec> spec = LoadSpecFile(kRoot + "/examples/bonded-pair/spec.json");
  ASSERT_TRUE(spec.ok()) << spec.status();
  // 2e-5 s is ~37x the pair's stability limit 2 sqrt(m/k) = 5.4e-7 s (RecommendedTimeStep's
  // limit for this scene): refused up front as a bad input file.
  spec->mutable_scenario()->set_time_step_s(2e-5);
  const std::string refused = dir.Write("refused.json", ToJson(*spec));
  Outcome o = Sim(dir, {"run", refused, "--out", dir.File("out")});
  EXPECT_EQ(o.code, 3);
  EXPECT_THAT(o.err, HasSubstr(refused + ": scenario.time_step_s: "));
  // Forced, the explicit scheme blows up (amplification > 1 for dt > 2/omega): exit 4.
  spec->mutable_scenario()->set_force_time_step(true);
  spec->mutable_scenario()->mutable_dynamic()->set_end_time_s(0.1);
  const std::string forced = dir.Write("forced.json", ToJson(*spec));
  o = Sim(dir, {"run", forced, "--out", dir.File("out")});
  EXPECT_EQ(o.code, 4);
  EXPECT_THAT(o.err, HasSubstr("diverged"));
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"forced.json", "refused.json"}));
}

TEST(BpmcalSim, SceneAndScenarioFiles) {
  TempDir dir;
  absl::StatusOr<v1::SimulationSpec> spec = LoadSpecFile(kRoot + "/examples/bonded-pair/spec.json");
  ASSERT_TRUE(spec.ok()) << spec.status();
  const std::string scene = dir.Write("scene.json", ToJson(spec->scene()));
  const std::string scenario = dir.Write("scenario.json", ToJson(spec->scenario()));
  Outcome o = Sim(dir, {"run", scene, "--scenario", scenario, "--out", dir.File("out"), "-q"});
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/states.csv")));
  // A bad scenario field is reported against the scenario file.
  spec->mutable_scenario()->mutable_dynamic()->set_end_time_s(-1.0);
  const std::string bad = dir.Write("bad.json", ToJson(spec->scenario()));
  o = Sim(dir, {"run", scene, "--scenario", bad, "--out", dir.File("out2")});
  EXPECT_EQ(o.code, 3);
  EXPECT_THAT(o.err, HasSubstr(bad + ": scenario.dynamic.end_time_s: "));
  EXPECT_FALSE(std::filesystem::exists(dir.File("out2")));
}

TEST(BpmcalSim, InterruptExitsFiveAndLeavesNothing) {
  TempDir dir;
  // The coarse bead compacted for a long model time, with frequent cancellation polls.
  absl::StatusOr<v1::SimulationSpec> spec =
      LoadSpecFile(kRoot + "/examples/coarse-aerogel/spec.json");
  ASSERT_TRUE(spec.ok()) << spec.status();
  v1::Scenario* sc = spec->mutable_scenario();
  sc->mutable_stop()->Clear();
  sc->mutable_stop()->set_max_time_s(100.0);
  sc->mutable_outputs()->set_progress_interval_steps(50);
  const std::string path = dir.Write("long.json", ToJson(*spec));
  const pid_t pid = Start(dir, {"run", path, "--out", dir.File("out"), "--threads", "1"});
  // Interrupt once the run reports progress (the first report always prints), so the signal
  // hits a running simulation even on a loaded machine; give up after 60 s.
  for (int k = 0; k < 600 && ReadAll(dir.File("stderr.txt")).find("progress") == std::string::npos;
       ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  Outcome o = Wait(dir, pid);
  EXPECT_EQ(o.code, 5) << o.err;
  EXPECT_THAT(o.err, HasSubstr("interrupted"));
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"long.json"});
}

}  // namespace
}  // namespace bpmcal
