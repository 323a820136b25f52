// Bed campaigns end to end (docs/campaigns.md "Bed experiments"): real coordinator, CPU workers
// and CLI over loopback. The bed is tests/fixtures/beds/bed8.json (8 coarse beads of 14
// particles, ~0.8 s of CPU to settle) in 2 configurations (seeds 7 and 8); each trial compacts
// both beds at 50 mm/s to 8 % strain (~26,000 steps, ~0.4 s of CPU each) with one free
// parameter, the bond modulus E_b.
#include <signal.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "bpmcal/v1/campaign.pb.h"
#include "tests/integration/campaign_site.h"
#include "tests/integration/fixture.h"

namespace bpmcal::itest {
namespace {

using std::chrono::seconds;

constexpr int kConfigurations = 2;
constexpr uint32_t kTrials = 4;
const std::string kFixtures = std::string(BPMCAL_SOURCE_DIR) + "/tests/fixtures/beds/";

// Experimental stress at strains 1..7 %: a made-up stiffening curve (the test compares the
// engine's objective with one recomputed from the stored curves, not a fit's quality).
const std::vector<double> kStrain = {0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07};
const std::vector<double> kStress = {200, 600, 1300, 2300, 3600, 5200, 7100};  // Pa

v1::CampaignSpec BedCampaign() {
  v1::CampaignSpec spec;
  spec.set_name("bed8: E_b");
  v1::Parameter* p = spec.add_parameters();
  p->set_name("E_b");
  p->set_path("scene.bond_law.youngs_modulus_pa");
  p->set_lower(1e6);
  p->set_upper(1e7);
  p->set_start(4e6);
  p->set_scale(v1::PARAMETER_SCALE_LOG);
  v1::CampaignExperiment* x = spec.add_experiments();
  x->mutable_experiment()->set_id("bed8");
  x->mutable_experiment()->set_kind(v1::EXPERIMENT_KIND_BED);
  for (size_t k = 0; k < kStrain.size(); ++k) {
    x->mutable_experiment()->mutable_curve()->add_x(kStrain[k]);
    x->mutable_experiment()->mutable_curve()->add_mean(kStress[k]);
  }
  *x->mutable_beds()->mutable_spec() = ReadJson<v1::BedSpec>(kFixtures + "bed8.json");
  x->mutable_beds()->set_count(kConfigurations);  // seeds 7 and 8 (bed8.json's seed is 7)
  v1::SimulationSpec compact = ReadJson<v1::SimulationSpec>(kFixtures + "compact8.json");
  compact.mutable_scenario()->mutable_stop()->set_max_strain(0.08);
  // Below the stability limit at E_b = 1e7 Pa (compact8.json's 8e-7 s is for 4 MPa only).
  compact.mutable_scenario()->set_time_step_s(4e-7);
  compact.mutable_scenario()->mutable_outputs()->set_progress_interval_steps(1000);
  *x->mutable_scenario() = compact;
  spec.mutable_stop()->set_max_evaluations(kTrials);
  return spec;
}

// y(x) of a curve by linear interpolation, held at its ends (docs/campaigns.md "objective").
double At(const std::vector<std::pair<double, double>>& c, double x) {
  if (x <= c.front().first) return c.front().second;
  if (x >= c.back().first) return c.back().second;
  for (size_t i = 1; i < c.size(); ++i) {
    if (c[i].first > x) {
      const double t = (x - c[i - 1].first) / (c[i].first - c[i - 1].first);
      return c[i - 1].second + t * (c[i].second - c[i - 1].second);
    }
  }
  return c.back().second;
}

class BedCampaignTest : public ::testing::Test {
 protected:
  // Replicate r's (strain, stress) of trial `seq`, as stored in curve_points.
  std::vector<std::pair<double, double>> StoredCurve(Site& s, int seq, int r) {
    const std::string text = s.Text(absl::StrCat(
        "SELECT group_concat(printf('%.17g %.17g', strain, stress_pa), ' ') FROM (SELECT strain, "
        "stress_pa FROM trial_curves_view WHERE campaign_id = 'campaign-1' AND seq = ",
        seq, " AND replicate = ", r, " ORDER BY idx)"));
    std::vector<std::pair<double, double>> out;
    std::vector<std::string> v = absl::StrSplit(text, ' ', absl::SkipEmpty());
    for (size_t i = 0; i + 1 < v.size(); i += 2) {
      double a = 0, b = 0;
      EXPECT_TRUE(absl::SimpleAtod(v[i], &a) && absl::SimpleAtod(v[i + 1], &b));
      out.emplace_back(a, b);
    }
    return out;
  }
  // 1 - R² of trial `seq` from its stored replicate curves: each interpolated at the
  // experiment's strains, averaged over the configurations, R² against kStress.
  double ObjectiveByHand(Site& s, int seq) {
    std::vector<double> mean(kStrain.size(), 0.0);
    for (int r = 0; r < kConfigurations; ++r) {
      const auto c = StoredCurve(s, seq, r);
      EXPECT_GT(c.size(), 10u) << "trial " << seq << " replicate " << r;
      if (c.empty()) return std::nan("");
      for (size_t k = 0; k < kStrain.size(); ++k) mean[k] += At(c, kStrain[k]) / kConfigurations;
    }
    double ybar = 0;
    for (double y : kStress) ybar += y / kStress.size();
    double res = 0, tot = 0;
    for (size_t k = 0; k < kStrain.size(); ++k) {
      res += (kStress[k] - mean[k]) * (kStress[k] - mean[k]);
      tot += (kStress[k] - ybar) * (kStress[k] - ybar);
    }
    return res / tot;  // 1 - R²
  }
  void ExpectBedsPreparedOnceAndUsed(Site& s, int64_t trials) {
    // Exactly one prepare job per configuration, both succeeded; each bed stored and recorded.
    EXPECT_EQ(s.Count("SELECT count(*) FROM jobs WHERE name LIKE 'campaign-1/bed/%'"),
              kConfigurations);
    EXPECT_EQ(s.Count("SELECT count(*) FROM jobs WHERE name LIKE 'campaign-1/bed/%' AND state = 3"),
              kConfigurations);
    EXPECT_EQ(s.Count("SELECT count(*) FROM campaign_beds_view WHERE bed_bytes > 0"),
              kConfigurations);
    EXPECT_EQ(s.Count("SELECT count(DISTINCT bed_sha256) FROM campaign_beds"), kConfigurations);
    EXPECT_EQ(s.Count("SELECT count(*) FROM artifacts a JOIN campaign_beds b ON b.bed_sha256 = "
                      "a.sha256 WHERE a.kind = 'packed-bed'"),
              kConfigurations);
    EXPECT_EQ(s.Text("SELECT group_concat(seed, ',') FROM (SELECT seed FROM campaign_beds ORDER "
                     "BY replicate)"),
              "7,8");
    // Every compaction job of every trial names its configuration's bed (the hash is in the
    // job's spec) and no other.
    const int64_t links = s.Count("SELECT count(*) FROM trial_jobs");
    EXPECT_EQ(links, trials * kConfigurations);
    EXPECT_EQ(s.Count("SELECT count(*) FROM trial_jobs tj JOIN jobs j ON j.id = tj.job_id JOIN "
                      "campaign_beds b ON b.replicate = tj.replicate AND "
                      "instr(j.spec, CAST(b.bed_sha256 AS BLOB)) > 0"),
              links);
    EXPECT_EQ(s.Count("SELECT count(*) FROM trial_jobs tj JOIN jobs j ON j.id = tj.job_id JOIN "
                      "campaign_beds b ON b.replicate <> tj.replicate AND "
                      "instr(j.spec, CAST(b.bed_sha256 AS BLOB)) > 0"),
              0);
    EXPECT_EQ(s.Count("SELECT count(*) FROM jobs"), trials * kConfigurations + kConfigurations);
  }
};

TEST_F(BedCampaignTest, PreparesEachBedOnceAndAveragesTheReplicateCurves) {
  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  auto w1 = StartWorker(s.coordinator->address(), s.dir.path(), "w1");
  auto w2 = StartWorker(s.coordinator->address(), s.dir.path(), "w2");
  std::string out, err;
  ASSERT_EQ(s.Cli({"campaign", "submit", WriteJson(s.dir.File("c.json"), BedCampaign()), "--wait"},
                  &out, &err),
            0)
      << out << err;
  EXPECT_EQ(s.Text("SELECT status FROM campaigns"), "succeeded");
  // Nelder–Mead may stop before the budget (a step clipped at a bound repeats a point, which is
  // answered from memory); at least the start and two more points run.
  const int64_t trials = s.FinishedTrials();
  EXPECT_GE(trials, 3) << s.Text("SELECT stop_reason FROM campaigns");
  EXPECT_LE(trials, kTrials);
  ExpectBedsPreparedOnceAndUsed(s, trials);
  // The engine's objective equals 1 - R² of the configurations' mean curve recomputed here
  // from curve_points. Tolerance 1e-12 relative: the same formula summed in another order.
  for (int seq = 1; seq <= trials; ++seq) {
    double stored = 0;
    ASSERT_TRUE(absl::SimpleAtod(
        s.Text(absl::StrCat("SELECT printf('%.17g', objective) FROM trials WHERE seq = ", seq)),
        &stored));
    EXPECT_EQ(s.Text(absl::StrCat("SELECT status FROM trials WHERE seq = ", seq)), "succeeded");
    const double by_hand = ObjectiveByHand(s, seq);
    EXPECT_NEAR(stored, by_hand, 1e-12 * std::abs(by_hand)) << "trial " << seq;
  }
  // Configuration 0 has bed8.json's own seed (7): the worker's preparation gave the very bytes
  // of tests/fixtures/beds/bed8.bpmbed, which `bpmcal-sim bed prepare bed8.json` made.
  EXPECT_EQ(s.Text("SELECT hex(a.bytes) FROM artifacts a JOIN campaign_beds b ON b.bed_sha256 = "
                   "a.sha256 WHERE b.replicate = 0"),
            absl::AsciiStrToUpper(absl::BytesToHexString(ReadFile(kFixtures + "bed8.bpmbed"))));
  // The two configurations are different beds: their curves differ.
  EXPECT_NE(StoredCurve(s, 1, 0), StoredCurve(s, 1, 1));
  s.PrintLogsOnFailure();
}

// kill -9 of the coordinator while a bed is being prepared and again between trials: the
// replay re-attaches to the preparation job, never prepares a stored bed again (no third
// prepare job) and ends with the trial table of an undisturbed run, bit for bit.
TEST_F(BedCampaignTest, KillNineCoordinatorDuringPreparationAndTrialsKeepsTheSequence) {
  const v1::CampaignSpec spec = BedCampaign();
  std::string reference;
  {
    Site ref;
    ASSERT_NO_FATAL_FAILURE(ref.Start());
    auto w = StartWorker(ref.coordinator->address(), ref.dir.path(), "ref-w");
    std::string out;
    ASSERT_EQ(
        ref.Cli({"campaign", "submit", WriteJson(ref.dir.File("c.json"), spec), "--wait"}, &out), 0)
        << out;
    reference = ref.Sequence();
    ref.PrintLogsOnFailure();
  }
  ASSERT_NE(reference.find("\n3,"), std::string::npos) << reference;  // a third trial ran

  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  const int port = s.coordinator->port();
  // This worker prepares configuration 0, then holds configuration 1's preparation at its
  // first progress report until it is killed.
  auto stalling = StartWorker(s.coordinator->address(), s.dir.path(), "stall",
                              {"--fault-stall-on-job-name", "campaign-1/bed/bed8/1"});
  std::string out;
  ASSERT_EQ(s.Cli({"campaign", "submit", WriteJson(s.dir.File("c.json"), spec)}, &out), 0) << out;
  ASSERT_TRUE(Eventually(
      [&] {
        return s.Count(
                   "SELECT count(*) FROM jobs WHERE name = 'campaign-1/bed/bed8/1' AND "
                   "state = 2") == 1 &&
               s.Count(
                   "SELECT count(*) FROM jobs WHERE name = 'campaign-1/bed/bed8/0' AND "
                   "state = 3") == 1;
      },
      seconds(120)));
  ASSERT_NO_FATAL_FAILURE(s.Kill9());
  ASSERT_NO_FATAL_FAILURE(s.Start(port));
  stalling->Signal(SIGKILL);
  ASSERT_EQ(stalling->Wait(seconds(5)), 128 + SIGKILL);
  auto w = StartWorker(s.coordinator->address(), s.dir.path(), "w2");
  ASSERT_TRUE(Eventually([&] { return s.FinishedTrials() >= 2 || s.Ended(); }, seconds(120)));
  ASSERT_FALSE(s.Ended()) << "the campaign ended before the second kill";
  ASSERT_NO_FATAL_FAILURE(s.Kill9());
  ASSERT_NO_FATAL_FAILURE(s.Start(port));
  ASSERT_TRUE(Eventually([&] { return s.Ended(); }, seconds(180)));
  EXPECT_EQ(s.Sequence(), reference);
  const int64_t trials = s.FinishedTrials();
  ExpectBedsPreparedOnceAndUsed(s, trials);
  // Configuration 1's job ran twice (the killed worker's lease expired), configuration 0's once.
  EXPECT_EQ(s.Count("SELECT attempts FROM jobs WHERE name = 'campaign-1/bed/bed8/0'"), 1);
  EXPECT_EQ(s.Count("SELECT attempts FROM jobs WHERE name = 'campaign-1/bed/bed8/1'"), 2);
  EXPECT_EQ(s.Count("SELECT count(*) FROM trials"), trials);
  EXPECT_EQ(s.Count("SELECT count(*) FROM results"), trials * kConfigurations + kConfigurations);
  EXPECT_EQ(s.Text("PRAGMA integrity_check"), "ok");
  s.PrintLogsOnFailure();
}

// A preparation that fails for good fails the campaign with the configuration named; no trial
// starts. The recipe passes the coordinator's checks (the settling Δt can only be checked
// against the placed beads, bed_params.h) but its Δt of 1 ms is far above the stability limit,
// which the preparation refuses.
TEST_F(BedCampaignTest, AFailedPreparationFailsTheCampaignWithAClearMessage) {
  v1::CampaignSpec spec = BedCampaign();
  spec.set_max_attempts(1);
  spec.mutable_experiments(0)->mutable_beds()->mutable_spec()->set_time_step_s(1e-3);
  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  auto w = StartWorker(s.coordinator->address(), s.dir.path(), "w1");
  std::string out, err;
  EXPECT_EQ(
      s.Cli({"campaign", "submit", WriteJson(s.dir.File("c.json"), spec), "--wait"}, &out, &err), 4)
      << out << err;
  EXPECT_EQ(s.Text("SELECT status FROM campaigns"), "failed");
  const std::string error = s.Text("SELECT error FROM campaigns");
  EXPECT_NE(error.find("spec.experiments[0].beds: preparation of configuration 0 (seed 7) failed"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("time_step"), std::string::npos) << error;
  EXPECT_EQ(s.Count("SELECT count(*) FROM trials"), 0);
  s.PrintLogsOnFailure();
}

// Once the beds exist, the compaction of each, merged with it, is checked at the start and at
// both corners of the box: a Δt the stiffest corner cannot take fails the campaign before its
// first trial, with the field, the configuration and the corner named.
TEST_F(BedCampaignTest, ATimeStepTheUpperCornerCannotTakeFailsTheCampaignBeforeAnyTrial) {
  v1::CampaignSpec spec = BedCampaign();
  spec.mutable_parameters(0)->set_upper(2e7);
  spec.mutable_experiments(0)->mutable_scenario()->mutable_scenario()->set_time_step_s(8e-7);
  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  auto w = StartWorker(s.coordinator->address(), s.dir.path(), "w1");
  std::string out, err;
  EXPECT_EQ(
      s.Cli({"campaign", "submit", WriteJson(s.dir.File("c.json"), spec), "--wait"}, &out, &err), 4)
      << out << err;
  const std::string error = s.Text("SELECT error FROM campaigns");
  EXPECT_NE(error.find("spec.experiments[0].scenario.scenario.time_step_s: dt = 8e-07 s exceeds"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("(compacting bed configuration 0 at the upper corner"), std::string::npos)
      << error;
  EXPECT_EQ(s.Count("SELECT count(*) FROM trials"), 0);
  EXPECT_EQ(s.Count("SELECT count(*) FROM campaign_beds WHERE bed_sha256 IS NOT NULL"),
            kConfigurations);
  s.PrintLogsOnFailure();
}

// Spec errors are refused by the coordinator with the field named, and nothing is written.
TEST_F(BedCampaignTest, BadBedExperimentsAreRefusedWithTheField) {
  struct Case {
    std::function<void(v1::CampaignExperiment*)> edit;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](v1::CampaignExperiment* x) { x->mutable_beds()->set_count(0); },
       "spec.experiments[0].beds.count: at least 1 configuration"},
      {[](v1::CampaignExperiment* x) { x->mutable_beds()->set_count(1001); },
       "spec.experiments[0].beds.count: at most 1000"},
      {[](v1::CampaignExperiment* x) { x->mutable_beds()->mutable_spec()->set_bead_count(0); },
       "spec.experiments[0].beds.spec.bead_count"},
      {[](v1::CampaignExperiment* x) {
         x->mutable_beds()->mutable_spec()->set_die_diameter_m(0.002);
       },
       "spec.experiments[0].beds.spec.die_diameter_m"},
      {[](v1::CampaignExperiment* x) { x->mutable_scenario()->mutable_scene()->add_particles(); },
       "spec.experiments[0].scenario.scene: must hold only materials and laws"},
  };
  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  for (const Case& c : cases) {
    v1::CampaignSpec spec = BedCampaign();
    c.edit(spec.mutable_experiments(0));
    std::string out, err;
    EXPECT_EQ(s.Cli({"campaign", "submit", WriteJson(s.dir.File("bad.json"), spec)}, &out, &err), 3)
        << c.field;
    EXPECT_NE(err.find(c.field), std::string::npos) << err;
  }
  EXPECT_EQ(s.Count("SELECT count(*) FROM campaigns"), 0);
  EXPECT_EQ(s.Count("SELECT count(*) FROM jobs"), 0);
  s.PrintLogsOnFailure();
}

}  // namespace
}  // namespace bpmcal::itest
