// `bpmcal experiment import` end to end: the real binary, its exit codes, the JSON it writes.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "bpmcal/v1/experiment.pb.h"
#include "common/experiment/import.h"
#include "google/protobuf/util/json_util.h"
#include "tests/testing/temp_dir.h"

namespace bpmcal {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr char kRep[] =
    "Time;Distance;Force\n0;0;0\n0,1;0,1;0\n0,2;0,2;0\n0,3;0,3;100\n0,4;0,4;200\n0,5;0,5;300\n";

struct Result {
  int code;
  std::string err;
};

class ExperimentCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // A folder of its own: tests of this fixture run in parallel (ctest -j), and so may other
    // checkouts' suites on the same machine.
    dir_ = fs::path(tmp_.path());
    ASSERT_FALSE(dir_.empty());
    fs::create_directories(dir_ / "data");
    fs::create_directories(dir_ / "exp");
    std::ofstream(dir_ / "data" / "a.csv") << kRep;
    std::ofstream(dir_ / "data" / "bad.csv") << "Time,Distance,Force\n0,0,0\n0.1,0.1,x\n";
  }
  // Runs bpmcal in dir_ with `args`; stderr captured.
  Result Run(const std::string& args) {
    const std::string err_file = (dir_ / "stderr.txt").string();
    const std::string cmd = "cd '" + dir_.string() + "' && '" BPMCAL_CLI "' " + args +
                            " >/dev/null 2>'" + err_file + "'";
    const int status = std::system(cmd.c_str());
    std::ifstream in(err_file);
    std::stringstream err;
    err << in.rdbuf();
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, err.str()};
  }
  v1::Experiment Load(const fs::path& path) {
    std::ifstream in(path);
    std::stringstream json;
    json << in.rdbuf();
    v1::Experiment e;
    EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(json.str(), &e).ok());
    return e;
  }
  test_util::TempDir tmp_{"experiment-cli"};
  fs::path dir_;
};

TEST_F(ExperimentCliTest, WritesTheExperimentWithPathsRelativeToIt) {
  Result r =
      Run("experiment import data/a.csv --id bead-a --force-unit gf --start-window 2 "
          "--grid-points 4 --weight 0.5 --out exp/bead-a.json");
  ASSERT_EQ(r.code, 0) << r.err;
  v1::Experiment e = Load(dir_ / "exp" / "bead-a.json");
  EXPECT_EQ(e.id(), "bead-a");
  EXPECT_EQ(e.weight(), 0.5);
  ASSERT_EQ(e.source().files_size(), 1);
  EXPECT_EQ(e.source().files(0), "../data/a.csv");
  ASSERT_EQ(e.repetitions_size(), 1);
  // Window 2, rise 2: means 0 0 0 50 150 250 -> start at row 2; 100 gf = 0.980665 N.
  EXPECT_EQ(e.repetitions(0).start_index(), 2u);
  EXPECT_THAT(e.repetitions(0).force_n(),
              ::testing::ElementsAre(0.0, 100 * 9.80665e-3, 200 * 9.80665e-3, 300 * 9.80665e-3));
  // The file re-imports from its own folder to the same content hash.
  auto again = ImportExperiment(e, dir_ / "exp");
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->content_hash(), e.content_hash());
}

TEST_F(ExperimentCliTest, RefusalsAndExitCodes) {
  Result bad = Run("experiment import data/bad.csv --id b --out exp/b.json");
  EXPECT_EQ(bad.code, 3);
  EXPECT_THAT(bad.err, HasSubstr("data/bad.csv:3: column \"Force\": not a number: \"x\""));
  EXPECT_FALSE(fs::exists(dir_ / "exp" / "b.json"));
  Result bed = Run("experiment import data/a.csv --id b --kind bed --out exp/b.json");
  EXPECT_EQ(bed.code, 3);
  EXPECT_THAT(bed.err, HasSubstr("experiment.initial_height_m"));
  EXPECT_EQ(Run("experiment import data/a.csv --out exp/b.json").code, 2);  // no --id
  EXPECT_EQ(Run("experiment import data/a.csv --id b --force-unit kg --out exp/b.json").code, 2);
  EXPECT_EQ(Run("experiment import data/a.csv --id b --bogus 1 --out exp/b.json").code, 2);
  EXPECT_EQ(Run("experiment import data/a.csv --id b --start-window 2 --out nowhere/b.json").code,
            9);
}

}  // namespace
}  // namespace bpmcal
