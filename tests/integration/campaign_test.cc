// Calibration campaigns end to end: real coordinator, workers and CLI over loopback. The scene
// is one sphere (r = 1 mm) squeezed between two steel plates for 50 µm (about 1,000 steps of
// 1 µs), so a trial takes milliseconds of solver time. Target curves are made by the solver
// itself at a known modulus, so the objective's minimum (R² = 1) sits exactly there.
#include <signal.h>

#include <fstream>
#include <thread>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "bpmcal/v1/campaign.pb.h"
#include "google/protobuf/util/json_util.h"
#include "tests/integration/campaign_site.h"
#include "tests/integration/fixture.h"

namespace bpmcal::itest {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr double kTrueModulus = 1.0e7;  // Pa, the sphere's E used to make the target

v1::SimulationSpec SqueezeSpec(double modulus) {
  v1::SimulationSpec spec;
  v1::Scene* scene = spec.mutable_scene();
  v1::Material* gel = scene->add_materials();
  gel->set_name("gel");
  gel->set_youngs_modulus_pa(modulus);
  gel->set_poisson_ratio(0.2);
  gel->set_density_kg_m3(1000);
  v1::Material* steel = scene->add_materials();
  steel->set_name("steel");
  steel->set_youngs_modulus_pa(2.1e11);
  steel->set_poisson_ratio(0.3);
  steel->set_density_kg_m3(7850);
  for (v1::ContactLaw* c : {scene->mutable_particle_contact(), scene->mutable_wall_contact()}) {
    c->set_restitution(0.5);
    c->set_sliding_friction(0.4);
  }
  v1::Particle* p = scene->add_particles();
  p->set_radius_m(1e-3);
  v1::Scenario* sc = spec.mutable_scenario();
  sc->set_name("squeeze");
  sc->set_time_step_s(1e-6);
  sc->mutable_compaction()->set_piston_velocity_m_s(0.05);
  sc->mutable_compaction()->set_initial_gap_m(1e-6);
  sc->mutable_compaction()->set_piston_material(1);
  sc->mutable_stop()->set_max_displacement_m(5e-5);
  // A progress report early in the run: the stall fault of the worker test waits for one.
  sc->mutable_outputs()->set_progress_interval_steps(100);
  return spec;
}

// The solver's curve at `modulus` (one job), every 5th point with strictly increasing x.
v1::ExperimentCurve TargetCurve(v1::CalibrationService::Stub& stub) {
  v1::ExperimentCurve curve;
  const std::string id = Submit(stub, SqueezeSpec(kTrueModulus), "target");
  auto jobs = WaitTerminal(stub, {id}, seconds(60));
  EXPECT_EQ(jobs[0].state(), v1::JOB_STATE_SUCCEEDED) << jobs[0].error();
  v1::GetJobResultRequest req;
  req.set_id(id);
  v1::GetJobResultResponse resp;
  grpc::ClientContext ctx;
  Authorize(&ctx, "");
  EXPECT_TRUE(stub.GetJobResult(&ctx, req, &resp).ok());
  double last = 0;
  for (int i = 0; i < resp.result().curve_size(); i += 5) {
    const v1::CurvePoint& p = resp.result().curve(i);
    if (p.displacement_m() <= last) continue;
    last = p.displacement_m();
    curve.add_x(p.displacement_m());
    curve.add_mean(p.piston_force_n());
    curve.add_std(0);
  }
  EXPECT_GE(curve.x_size(), 10);
  return curve;
}

v1::CampaignSpec Campaign(const v1::ExperimentCurve& curve, uint32_t max_evaluations) {
  v1::CampaignSpec spec;
  spec.set_name("recover E");
  v1::Parameter* e = spec.add_parameters();
  e->set_name("E_p");
  e->set_path("scene.materials[0].youngs_modulus_pa");
  e->set_lower(1e6);
  e->set_upper(5e7);
  e->set_start(4e6);
  e->set_scale(v1::PARAMETER_SCALE_LOG);
  v1::CampaignExperiment* x = spec.add_experiments();
  x->mutable_experiment()->set_id("target");
  x->mutable_experiment()->set_kind(v1::EXPERIMENT_KIND_SINGLE_BEAD);
  *x->mutable_experiment()->mutable_curve() = curve;
  *x->mutable_scenario() = SqueezeSpec(4e6);
  spec.mutable_optimizer()->set_tol_x(1e-6);
  spec.mutable_optimizer()->set_tol_fun(1e-9);
  spec.mutable_stop()->set_max_evaluations(max_evaluations);
  return spec;
}

class CampaignTest : public ::testing::Test {
 protected:
  // An undisturbed run of the campaign: the reference sequence.
  std::string ReferenceRun(const v1::CampaignSpec& spec) {
    Site ref;
    ref.Start();
    auto w = StartWorker(ref.coordinator->address(), ref.dir.path(), "ref-w");
    std::string out;
    EXPECT_EQ(
        ref.Cli({"campaign", "submit", WriteJson(ref.dir.File("c.json"), spec), "--wait"}, &out), 0)
        << out;
    EXPECT_TRUE(ref.Ended());
    const std::string seq = ref.Sequence();
    ref.PrintLogsOnFailure();
    return seq;
  }
  v1::ExperimentCurve Target() {
    Site s;
    s.Start();
    auto w = StartWorker(s.coordinator->address(), s.dir.path(), "target-w");
    v1::ExperimentCurve c = TargetCurve(*s.clients->calibration);
    s.PrintLogsOnFailure();
    return c;
  }
};

TEST_F(CampaignTest, NelderMeadRecoversTheModulusAndExports) {
  const v1::ExperimentCurve curve = Target();
  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  auto w = StartWorker(s.coordinator->address(), s.dir.path(), "w1");
  std::string out, err;
  ASSERT_EQ(
      s.Cli({"campaign", "submit", WriteJson(s.dir.File("c.json"), Campaign(curve, 40)), "--wait"},
            &out, &err),
      0)
      << out << err;
  EXPECT_NE(out.find("campaign campaign-1 SUCCEEDED"), std::string::npos) << out;
  ASSERT_EQ(s.Cli({"campaign", "best", "campaign-1"}, &out), 0);
  // "E_p = <value>": the recovered modulus within 1 % of the true one (the objective is 0 at
  // the true value; the tolerances stop Nelder–Mead well inside 1 %).
  const size_t at = out.find("E_p = ");
  ASSERT_NE(at, std::string::npos) << out;
  double e = 0;
  ASSERT_TRUE(absl::SimpleAtod(absl::StripAsciiWhitespace(out.substr(at + 6)), &e)) << out;
  EXPECT_NEAR(e, kTrueModulus, 0.01 * kTrueModulus);

  // One job per trial, one result per job, every trial finished and linked; the views answer.
  const int64_t trials = s.FinishedTrials();
  EXPECT_GT(trials, 3);
  EXPECT_EQ(s.Count("SELECT count(*) FROM trials"), trials);
  EXPECT_EQ(s.Count("SELECT count(*) FROM jobs WHERE campaign_id = 'campaign-1'"), trials);
  EXPECT_EQ(s.Count("SELECT count(*) FROM trial_jobs"), trials);
  EXPECT_EQ(s.Count("SELECT count(*) FROM results r JOIN trial_jobs t ON t.job_id = r.job_id"),
            trials);
  EXPECT_EQ(s.Count("SELECT count(*) FROM trials_campaign_1"), trials);
  EXPECT_EQ(s.Count("SELECT count(*) FROM experiment_points_view"), curve.x_size());
  EXPECT_EQ(s.Text("SELECT trial_id FROM best_trials_view"),
            s.Text("SELECT best_trial_id FROM campaigns"));
  EXPECT_GT(s.Count("SELECT count(*) FROM trial_curves_view"), 0);

  // export: trials.csv header, experiment and best curves with one line per point (+ header).
  ASSERT_EQ(s.Cli({"campaign", "export", "campaign-1", "--out", s.dir.File("export")}, &out), 0);
  const std::string trials_csv = ReadFile(s.dir.File("export/trials.csv"));
  EXPECT_EQ(trials_csv.substr(0, trials_csv.find('\n')), "seq,state,objective,E_p,r2_target");
  const auto lines = [](const std::string& t) { return std::count(t.begin(), t.end(), '\n'); };
  EXPECT_EQ(lines(trials_csv), trials + 1);
  EXPECT_EQ(lines(ReadFile(s.dir.File("export/experiment_target.csv"))), curve.x_size() + 1);
  EXPECT_EQ(lines(ReadFile(s.dir.File("export/best_target.csv"))), curve.x_size() + 1);
  s.PrintLogsOnFailure();
}

TEST_F(CampaignTest, KillNineCoordinatorRepeatedlyKeepsTheTrialSequence) {
  const v1::CampaignSpec spec = Campaign(Target(), 14);
  const std::string reference = ReferenceRun(spec);
  ASSERT_NE(reference.find("\n14,"), std::string::npos) << reference;  // all 14 trials ran

  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  const int port = s.coordinator->port();
  auto w = StartWorker(s.coordinator->address(), s.dir.path(), "w1");
  std::string out;
  ASSERT_EQ(s.Cli({"campaign", "submit", WriteJson(s.dir.File("c.json"), spec)}, &out), 0) << out;
  for (int64_t kill_at : {3, 7, 11}) {
    ASSERT_TRUE(
        Eventually([&] { return s.FinishedTrials() >= kill_at || s.Ended(); }, seconds(90)));
    ASSERT_FALSE(s.Ended()) << "the campaign ended before kill " << kill_at;
    ASSERT_NO_FATAL_FAILURE(s.Kill9());
    ASSERT_NO_FATAL_FAILURE(s.Start(port));
  }
  ASSERT_TRUE(Eventually([&] { return s.Ended(); }, seconds(120)));
  EXPECT_EQ(s.Sequence(), reference);
  // No trial or job row twice: one row per distinct point, one job per trial, one result each.
  EXPECT_EQ(s.Count("SELECT count(*) FROM trials"), 14);
  EXPECT_EQ(s.Count("SELECT count(DISTINCT params_hash) FROM trials"), 14);
  EXPECT_EQ(s.Count("SELECT count(*) FROM jobs"), 14);
  EXPECT_EQ(s.Count("SELECT count(DISTINCT job_id) FROM results"), 14);
  EXPECT_EQ(s.Count("SELECT count(*) FROM results"), 14);
  EXPECT_EQ(s.Text("SELECT stop_reason FROM campaigns"), "max_evaluations");
  EXPECT_EQ(s.Text("PRAGMA integrity_check"), "ok");
  s.PrintLogsOnFailure();
}

// Multi-start: three Nelder–Mead runs at once, so a round holds three trials whose jobs run
// together on two workers; a kill -9 may land while several trials of a round run. The replay
// must re-attach all of them and keep the ordering rule (docs/campaigns.md "Parallel trials").
TEST_F(CampaignTest, KillNineCoordinatorDuringMultiStartKeepsTheTrialSequence) {
  v1::CampaignSpec spec = Campaign(Target(), 15);
  spec.mutable_optimizer()->set_algorithm(v1::ALGORITHM_MULTI_START);
  spec.mutable_optimizer()->set_samples(3);
  spec.mutable_optimizer()->set_seed(5);
  const std::string reference = ReferenceRun(spec);
  ASSERT_NE(reference.find("\n15,"), std::string::npos) << reference;  // all 15 trials ran

  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  const int port = s.coordinator->port();
  auto w1 = StartWorker(s.coordinator->address(), s.dir.path(), "w1");
  auto w2 = StartWorker(s.coordinator->address(), s.dir.path(), "w2");
  std::string out;
  ASSERT_EQ(s.Cli({"campaign", "submit", WriteJson(s.dir.File("c.json"), spec)}, &out), 0) << out;
  // The first round's three trials were all created before any was recorded: they ran at once.
  ASSERT_TRUE(Eventually([&] { return s.FinishedTrials() >= 1 || s.Ended(); }, seconds(90)));
  EXPECT_LE(s.Count("SELECT created_ms FROM trials WHERE seq = 3"),
            s.Count("SELECT updated_ms FROM trials WHERE seq = 1"));
  EXPECT_EQ(s.Count("SELECT count(*) FROM trials WHERE seq <= 3"), 3);
  for (int64_t kill_at : {2, 7, 11}) {
    ASSERT_TRUE(
        Eventually([&] { return s.FinishedTrials() >= kill_at || s.Ended(); }, seconds(90)));
    ASSERT_FALSE(s.Ended()) << "the campaign ended before kill " << kill_at;
    ASSERT_NO_FATAL_FAILURE(s.Kill9());
    ASSERT_NO_FATAL_FAILURE(s.Start(port));
  }
  ASSERT_TRUE(Eventually([&] { return s.Ended(); }, seconds(120)));
  EXPECT_EQ(s.Sequence(), reference);
  EXPECT_EQ(s.Count("SELECT count(*) FROM trials"), 15);
  EXPECT_EQ(s.Count("SELECT count(DISTINCT params_hash) FROM trials"), 15);
  EXPECT_EQ(s.Count("SELECT count(*) FROM jobs"), 15);
  EXPECT_EQ(s.Count("SELECT count(*) FROM results"), 15);
  EXPECT_EQ(s.Text("SELECT stop_reason FROM campaigns"), "max_evaluations");
  EXPECT_EQ(s.Text("PRAGMA integrity_check"), "ok");
  s.PrintLogsOnFailure();
}

TEST_F(CampaignTest, KillNineWorkerMidTrialKeepsTheTrialSequence) {
  const v1::CampaignSpec spec = Campaign(Target(), 8);
  const std::string reference = ReferenceRun(spec);

  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  // This worker holds trial 4's job at its first progress report, until it is killed.
  auto stalling = StartWorker(s.coordinator->address(), s.dir.path(), "stall",
                              {"--fault-stall-on-job-name", "campaign-1/t4/target/0"});
  std::string out;
  ASSERT_EQ(s.Cli({"campaign", "submit", WriteJson(s.dir.File("c.json"), spec)}, &out), 0) << out;
  ASSERT_TRUE(Eventually(
      [&] {
        return s.Count(
                   "SELECT count(*) FROM jobs WHERE name = 'campaign-1/t4/target/0' AND "
                   "state = 2") == 1;
      },
      seconds(90)));
  stalling->Signal(SIGKILL);
  ASSERT_EQ(stalling->Wait(seconds(5)), 128 + SIGKILL);
  auto w = StartWorker(s.coordinator->address(), s.dir.path(), "w2");
  ASSERT_TRUE(Eventually([&] { return s.Ended(); }, seconds(120)));
  EXPECT_EQ(s.Sequence(), reference);
  EXPECT_EQ(s.Count("SELECT count(*) FROM jobs"), 8);
  EXPECT_EQ(s.Count("SELECT attempts FROM jobs WHERE name = 'campaign-1/t4/target/0'"), 2);
  EXPECT_EQ(s.Count("SELECT count(*) FROM results"), 8);
  s.PrintLogsOnFailure();
}

TEST_F(CampaignTest, PauseResumeAndCancel) {
  v1::ExperimentCurve curve;
  for (int k = 1; k <= 10; ++k) {
    curve.add_x(k * 5e-6);
    curve.add_mean(k * k * 0.01);
  }
  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  std::string out;
  // No worker yet: the first trial waits in the queue, so pause lands before trial 2.
  ASSERT_EQ(
      s.Cli({"campaign", "submit", WriteJson(s.dir.File("c.json"), Campaign(curve, 50))}, &out), 0);
  ASSERT_EQ(s.Cli({"campaign", "pause", "campaign-1"}, &out), 0);
  EXPECT_EQ(out, "campaign-1 PAUSED\n");
  // The worker holds trial 3's job (at its first progress report) until it is cancelled.
  auto w = StartWorker(s.coordinator->address(), s.dir.path(), "w1",
                       {"--fault-stall-on-job-name", "campaign-1/t3/target/0"});
  // The running trial finishes; no second one starts while paused (checked after a restart,
  // which must keep the pause too).
  ASSERT_TRUE(Eventually([&] { return s.FinishedTrials() == 1; }, seconds(60)));
  const int port = s.coordinator->port();
  ASSERT_NO_FATAL_FAILURE(s.Kill9());
  ASSERT_NO_FATAL_FAILURE(s.Start(port));
  ASSERT_EQ(s.Cli({"campaign", "show", "campaign-1"}, &out), 0);
  EXPECT_NE(out.find("state: PAUSED"), std::string::npos) << out;
  EXPECT_EQ(s.Count("SELECT count(*) FROM trials"), 1);
  ASSERT_EQ(s.Cli({"campaign", "resume", "campaign-1"}, &out), 0);
  EXPECT_EQ(out, "campaign-1 RUNNING\n");
  const std::string t3 =
      "SELECT coalesce(max(state), 0) FROM jobs WHERE name = 'campaign-1/t3/target/0'";
  ASSERT_TRUE(Eventually([&] { return s.Count(t3) == 2; }, seconds(60)));  // LEASED
  std::string err;
  ASSERT_EQ(s.Cli({"campaign", "cancel", "campaign-1"}, &out, &err), 0) << err;
  EXPECT_EQ(out, "campaign-1 CANCELLED\n");
  // The running trial's job is cancelled too (the worker sees it at its next heartbeat).
  EXPECT_TRUE(Eventually([&] { return s.Count(t3) == 5; }, seconds(60)));
  EXPECT_EQ(s.Count("SELECT count(*) FROM trials"), 3);
  // watch on a cancelled campaign prints the end and exits 5.
  EXPECT_EQ(s.Cli({"campaign", "watch", "campaign-1"}, &out), 5);
  EXPECT_NE(out.find("CANCELLED"), std::string::npos);
  EXPECT_EQ(s.Cli({"campaign", "pause", "campaign-1"}, &out), 3);  // FAILED_PRECONDITION
  s.PrintLogsOnFailure();
}

TEST_F(CampaignTest, BadCampaignFilesAreRefusedWithTheFieldAndNothingIsWritten) {
  v1::ExperimentCurve curve;
  for (int k = 1; k <= 5; ++k) {
    curve.add_x(k * 1e-5);
    curve.add_mean(k * 0.1);
  }
  const v1::CampaignSpec good = Campaign(curve, 5);
  struct Case {
    std::string name;
    std::function<void(v1::CampaignSpec*)> edit;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"unknown-path",
       [](auto* s) { s->mutable_parameters(0)->set_path("scene.materials[0].stiffness"); },
       "spec.parameters[0].path: "},
      {"inverted-bounds", [](auto* s) { s->mutable_parameters(0)->set_upper(1e5); },
       "spec.parameters[0].upper: "},
      {"nan-start", [](auto* s) { s->mutable_parameters(0)->set_start(std::nan("")); },
       "spec.parameters[0].start: "},
      {"start-outside", [](auto* s) { s->mutable_parameters(0)->set_start(9e7); },
       "spec.parameters[0].start: "},
      {"empty-curve",
       [](auto* s) { s->mutable_experiments(0)->mutable_experiment()->clear_curve(); },
       "spec.experiments[0].experiment"},
      {"bad-physics-at-a-bound",
       [](auto* s) {
         v1::Parameter* nu = s->add_parameters();
         nu->set_name("nu");
         nu->set_path("scene.materials[0].poisson_ratio");
         nu->set_lower(0.1);
         nu->set_upper(0.6);  // nu >= 0.5 is not a material
         nu->set_start(0.2);
       },
       "spec.experiments[0].scenario.scene.materials[0].poisson_ratio"},
  };
  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  for (const Case& c : cases) {
    v1::CampaignSpec spec = good;
    c.edit(&spec);
    std::string out, err;
    EXPECT_EQ(
        s.Cli({"campaign", "submit", WriteJson(s.dir.File(c.name + ".json"), spec)}, &out, &err), 3)
        << c.name << ": " << err;
    EXPECT_NE(err.find(c.expect), std::string::npos) << c.name << ": " << err;
  }
  std::string out, err;
  std::ofstream(s.dir.File("broken.json")) << "{\"parameters\": [";
  EXPECT_EQ(s.Cli({"campaign", "submit", s.dir.File("broken.json")}, &out, &err), 3) << err;
  EXPECT_EQ(s.Cli({"campaign", "submit", s.dir.File("missing.json")}, &out, &err), 3) << err;
  EXPECT_EQ(s.Count("SELECT count(*) FROM campaigns"), 0);
  EXPECT_EQ(s.Count("SELECT count(*) FROM experiments"), 0);
  EXPECT_EQ(s.Count("SELECT count(*) FROM trials"), 0);
  EXPECT_EQ(s.Count("SELECT count(*) FROM jobs"), 0);
  EXPECT_EQ(s.Cli({"campaign", "show", "campaign-1"}, &out, &err), 8);  // not found
  s.PrintLogsOnFailure();
}

// The shipped campaign files are accepted as they are (their CSV sources imported by the CLI,
// every scenario checked at the start and at the corners of the box): submitted to a
// coordinator without workers, each one's first trial is the start point with one queued job
// per experiment and replicate; a bed campaign (examples/bed-100) instead queues one bed
// preparation per configuration and no trial yet. Then cancelled; nothing runs.
TEST_F(CampaignTest, ShippedExampleCampaignsAreAccepted) {
  struct Example {
    std::string dir;
    int jobs;  // experiments x replicates; for bed experiments the preparations come first
    std::string start_param;
    double start;
    int trials = 1;  // 0: a bed campaign waits for its beds before its first trial
  };
  const std::vector<Example> examples = {{"examples/demo", 2, "E_b", 2e6},
                                         {"examples/paper-single-bead", 6, "E_b", 1e5},
                                         {"examples/bed-100", 10, "", 0, 0}};
  Site s;
  ASSERT_NO_FATAL_FAILURE(s.Start());
  int number = 0;
  for (const Example& x : examples) {
    const std::string id = "campaign-" + std::to_string(++number);
    std::string out, err;
    ASSERT_EQ(s.Cli({"campaign", "submit",
                     std::string(BPMCAL_SOURCE_DIR) + "/" + x.dir + "/campaign.json"},
                    &out, &err),
              0)
        << x.dir << ": " << err;
    EXPECT_EQ(out, id + "\n") << x.dir;
    ASSERT_TRUE(Eventually(
        [&] {
          return s.Count("SELECT count(*) FROM jobs WHERE campaign_id = '" + id + "'") == x.jobs;
        },
        seconds(60)))
        << x.dir;
    EXPECT_EQ(s.Count("SELECT count(*) FROM trials WHERE campaign_id = '" + id + "'"), x.trials);
    if (x.trials == 0) {  // the 10 bed preparations, one per configuration (seeds 1..10)
      // The configurations' rows are written beside their jobs, not with them: wait for all.
      ASSERT_TRUE(Eventually(
          [&] {
            return s.Count("SELECT count(*) FROM campaign_beds WHERE campaign_id = '" + id + "'") ==
                   x.jobs;
          },
          seconds(60)))
          << x.dir;
      EXPECT_EQ(s.Count("SELECT count(*) FROM jobs WHERE campaign_id = '" + id +
                        "' AND name LIKE '" + id + "/bed/%'"),
                x.jobs);
      EXPECT_EQ(s.Count("SELECT sum(seed) FROM campaign_beds WHERE campaign_id = '" + id + "'"),
                55);
    } else {
      double v = 0;
      EXPECT_TRUE(absl::SimpleAtod(s.Text("SELECT json_extract(params, '$." + x.start_param +
                                          "') FROM trials WHERE campaign_id = '" + id + "'"),
                                   &v));
      EXPECT_DOUBLE_EQ(v, x.start) << x.dir;
    }
    ASSERT_EQ(s.Cli({"campaign", "cancel", id}, &out), 0);
  }
  s.PrintLogsOnFailure();
}

}  // namespace
}  // namespace bpmcal::itest
