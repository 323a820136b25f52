// The README's demo end to end on a reduced budget: examples/demo/run.sh (real coordinator, two
// workers and the CLI over loopback) runs the parameter-recovery campaign with 24 trials
// instead of the file's 80. The experiment was made by the solver at E_b = 4 MPa and
// E_p = 5 MPa (examples/demo/truth.json) plus 1 % noise, so the best trial must land near
// them: the issue asks for 5 %. The undisturbed demo is within 1.3 % by trial 23 (measured,
// docs/performance.md), so 24 trials leave margin without depending on the machine's speed:
// the trial sequence is deterministic, only its duration is not.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>
#include <string>

#include "absl/strings/numbers.h"
#include "tests/integration/harness.h"

namespace bpmcal::itest {
namespace {

using std::chrono::seconds;

double TruthValue(const std::string& truth_json, const std::string& name) {
  std::smatch m;
  const std::regex re("\"" + name + "\":\\s*([-+0-9.eE]+)");
  double v = NAN;
  if (std::regex_search(truth_json, m, re)) (void)absl::SimpleAtod(m[1].str(), &v);
  return v;
}

TEST(DemoTest, RecoversBothModuliWithinFivePercentOnAReducedBudget) {
  TempDir dir;
  const std::string out = dir.File("demo");
  const std::string root = BPMCAL_SOURCE_DIR;
  Process demo("/bin/bash", {root + "/examples/demo/run.sh", out}, dir.File("demo.log"),
               {std::string("BPMCAL_BUILD_DIR=") + BPMCAL_BUILD_DIR,
                "BPMCAL_DEMO_MAX_EVALUATIONS=24", "BPMCAL_DEMO_WORKERS=2"});
  // Generous: 24 trials of two ~1.5 s jobs take about a minute on an idle 2-core machine.
  const int rc = demo.Wait(seconds(1500));
  const std::string log = ReadFile(demo.log_path());
  ASSERT_EQ(rc, 0) << log;

  const std::string db = out + "/bpmcal.db";
  const std::string truth = ReadFile(root + "/examples/demo/truth.json");
  for (const std::string name : {"E_b", "E_p"}) {
    const double expected = TruthValue(truth, name);
    ASSERT_TRUE(std::isfinite(expected)) << truth;
    auto text =
        QueryText(db, "SELECT " + name + " FROM trials_campaign_1 ORDER BY objective LIMIT 1");
    ASSERT_TRUE(text.ok()) << text.status();
    double got = 0;
    ASSERT_TRUE(absl::SimpleAtod(*text, &got)) << *text;
    EXPECT_NEAR(got, expected, 0.05 * expected) << name << "\n" << log;
  }
  // The budget was the one asked for, every trial ran its two replicate jobs, and both
  // workers took part (the replicates of a trial run in parallel).
  auto count = [&](const std::string& sql) {
    auto n = QueryInt(db, sql);
    EXPECT_TRUE(n.ok()) << n.status() << " " << sql;
    return n.ok() ? *n : -1;
  };
  EXPECT_EQ(count("SELECT count(*) FROM trials WHERE status = 'succeeded'"), 24);
  EXPECT_EQ(count("SELECT count(*) FROM jobs WHERE state = 3"), 48);  // JOB_STATE_SUCCEEDED
  EXPECT_EQ(count("SELECT count(DISTINCT lease_owner) FROM jobs"), 2);
  auto stop = QueryText(db, "SELECT stop_reason FROM campaigns WHERE id = 'campaign-1'");
  ASSERT_TRUE(stop.ok());
  EXPECT_EQ(*stop, "max_evaluations");
  // The plots `bpmcal campaign plot` draws.
  for (const char* f :
       {"fit_coarse_bead.png", "fit_coarse_bead.svg", "objective.png", "parameters.png"}) {
    const std::filesystem::path p = out + "/export/plots/" + f;
    EXPECT_TRUE(std::filesystem::exists(p) && std::filesystem::file_size(p) > 1000) << p;
  }
  EXPECT_NE(log.find("recovered within 5 %"), std::string::npos) << log;
}

}  // namespace
}  // namespace bpmcal::itest
