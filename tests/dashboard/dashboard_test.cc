// The dashboard's JSON endpoints, event streams, actions and access rules over real HTTP
// (cpp-httplib's client) against an in-process coordinator and a fake worker (fake_pool.h).
// Expected numbers are derived by hand from the fake worker's law F = E x:
//   experiment y_k = 2e6 x_k, x_k = k 1e-5 m (k = 1..4) -> y = 20, 40, 60, 80 N, ȳ = 50,
//   Σ(y - ȳ)² = 2000 N². A trial at E has s_k = E x_k, Σ(y - s)² = (2e6 - E)² Σx² with
//   Σx² = 30e-10 m², so E = 1e6 or 3e6: 3000 N², R² = 1 - 3000/2000 = -0.5, 1 - R² = 1.5;
//   E = 2e6: R² = 1, objective 0. The grid visits 1e6, 2e6, 3e6 in that order.
#include <httplib.h>

#include <chrono>
#include <string>

#include "absl/strings/match.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "server/flags.h"
#include "server/http/assets.h"
#include "server/http/campaign_json.h"
#include "server/http/event_stream.h"
#include "server/http/json_writer.h"
#include "tests/dashboard/fake_pool.h"

namespace bpmcal::dashboard_test {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;
using std::chrono::milliseconds;

// Objectives and R² of the three trials are sums of a few products of exact decimal inputs:
// allow a few ulps of 1.5.
constexpr double kTol = 1e-9;

server::http::HttpTokens Tokens() { return {kClientToken, kViewToken, kWorkerToken}; }

struct Reply {
  int status = 0;
  std::string body;
  httplib::Headers headers;
};

Reply Call(int port, const std::string& method, const std::string& path, const std::string& token,
           httplib::Headers extra = {}) {
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(30, 0);
  if (!token.empty()) extra.emplace("Authorization", "Bearer " + token);
  httplib::Result r = method == "POST" ? cli.Post(path.c_str(), extra, "", "application/json")
                                       : cli.Get(path.c_str(), extra);
  if (!r) return {};
  return {r->status, r->body, r->headers};
}

Struct Parse(const std::string& json) {
  Struct s;
  auto st = google::protobuf::util::JsonStringToMessage(json, &s);
  EXPECT_TRUE(st.ok()) << st << "\n" << json;
  return s;
}

const Value& At(const Struct& s, const std::string& key) {
  static const Value kNull;
  auto it = s.fields().find(key);
  EXPECT_NE(it, s.fields().end()) << "missing key " << key;
  return it == s.fields().end() ? kNull : it->second;
}

// Waits (on states, with a generous deadline) until the campaign has ended.
std::string RunGridCampaign(FakePool& pool) {
  auto id = pool.engine().Create(GridSpec(), {});
  EXPECT_TRUE(id.ok()) << id.status();
  uint64_t seen = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    auto c = pool.engine().Get(*id, false);
    if (c.ok() && c->state() == v1::CAMPAIGN_STATE_SUCCEEDED) break;
    seen = pool.engine().WaitChange(*id, seen, milliseconds(1000));
  }
  return *id;
}

TEST(JsonWriter, EscapesStringsAndWritesNonFiniteAsNull) {
  server::http::JsonWriter w;
  w.BeginObject();
  w.Field("s", "a\"b\\c\nd\x01");
  w.FieldNumber("third", 1.0 / 3.0);
  w.FieldNumber("nan", std::nan(""));
  w.FieldNumber("inf", HUGE_VAL);
  w.Key("list");
  w.BeginArray();
  w.Int(-3);
  w.Bool(true);
  w.Null();
  w.EndArray();
  w.EndObject();
  EXPECT_EQ(w.str(),
            "{\"s\":\"a\\\"b\\\\c\\nd\\u0001\",\"third\":0.33333333333333331,\"nan\":null,"
            "\"inf\":null,\"list\":[-3,true,null]}");
  // 17 significant digits read back bit-identical.
  const Struct s = Parse(w.str());
  EXPECT_EQ(At(s, "third").number_value(), 1.0 / 3.0);
  EXPECT_EQ(At(s, "s").string_value(), "a\"b\\c\nd\x01");
}

TEST(EventStream, SendsNewJsonOnceThenCommentsAndErrorsAsFailureEvents) {
  std::string last;
  server::http::StreamEvent e{"{\"a\":1}", false};
  EXPECT_EQ(server::http::EventChunk(e, &last), "data: {\"a\":1}\n\n");
  EXPECT_EQ(server::http::EventChunk(e, &last), ": unchanged\n\n");
  e.json = "{\"a\":2}";
  EXPECT_EQ(server::http::EventChunk(e, &last), "data: {\"a\":2}\n\n");
  EXPECT_EQ(server::http::EventChunk(absl::NotFoundError("job 'x' \"gone\""), &last),
            "event: failure\ndata: \"job 'x' \\\"gone\\\"\"\n\n");
  EXPECT_EQ(last, "{\"a\":2}");  // an error does not count as sent JSON
}

TEST(CampaignJson, EtaIsTrialsLeftTimesRoundsTimesJobWallTimeAndPlannedTrials) {
  v1::Campaign c;
  c.set_state(v1::CAMPAIGN_STATE_RUNNING);
  c.set_max_trials(10);
  c.set_trials(4);
  c.set_mean_job_wall_s(2.0);
  // 6 trials left; 3 jobs per trial on 2 workers = 2 rounds of 2 s -> 24 s.
  EXPECT_DOUBLE_EQ(server::http::EtaSeconds(c, 10, 3, 2), 24.0);
  // 3 workers run a trial's 3 jobs at once: 6 x 1 x 2 s.
  EXPECT_DOUBLE_EQ(server::http::EtaSeconds(c, 10, 3, 3), 12.0);
  // A design of 5 points with 4 done: 1 x 2 x 2 s.
  EXPECT_DOUBLE_EQ(server::http::EtaSeconds(c, 5, 3, 2), 4.0);
  EXPECT_LT(server::http::EtaSeconds(c, 10, 3, 0), 0);  // no worker: unknown
  c.set_state(v1::CAMPAIGN_STATE_PAUSED);
  EXPECT_LT(server::http::EtaSeconds(c, 10, 3, 2), 0);
  v1::CampaignSpec spec = GridSpec();
  spec.mutable_experiments(0)->mutable_replicates()->set_seed_path("scene.agglomerate.seed");
  spec.mutable_experiments(0)->mutable_replicates()->add_seeds(1);
  spec.mutable_experiments(0)->mutable_replicates()->add_seeds(2);
  *spec.add_experiments() = GridSpec().experiments(0);
  EXPECT_EQ(server::http::JobsPerTrial(spec), 3);  // 2 replicates + 1
  // A bed experiment: one job per bed configuration.
  spec.mutable_experiments(1)->mutable_beds()->set_count(4);
  EXPECT_EQ(server::http::JobsPerTrial(spec), 6);  // 2 replicates + 4 configurations
  // Planned: grid of 3 points on one free parameter; two free at 3 points = 9, capped by 5.
  EXPECT_EQ(server::http::PlannedTrials(GridSpec(), 200), 3u);
  v1::CampaignSpec two = GridSpec();
  *two.add_parameters() = two.parameters(0);
  two.mutable_parameters(1)->set_name("F");
  EXPECT_EQ(server::http::PlannedTrials(two, 200), 9u);
  EXPECT_EQ(server::http::PlannedTrials(two, 5), 5u);
  two.mutable_parameters(1)->set_fixed(true);
  EXPECT_EQ(server::http::PlannedTrials(two, 200), 3u);
  two.mutable_optimizer()->set_algorithm(v1::ALGORITHM_NELDER_MEAD);
  EXPECT_EQ(server::http::PlannedTrials(two, 200), 200u);
}

TEST(DashboardApi, CampaignsListShowsStateProgressAndBest) {
  FakePool pool(Tokens());
  const std::string id = RunGridCampaign(pool);
  const Reply r = Call(pool.http_port(), "GET", "/api/campaigns", kViewToken);
  ASSERT_EQ(r.status, 200) << r.body;
  const Struct s = Parse(r.body);
  ASSERT_EQ(At(s, "campaigns").list_value().values_size(), 1);
  const Struct& c = At(s, "campaigns").list_value().values(0).struct_value();
  EXPECT_EQ(At(c, "id").string_value(), id);
  EXPECT_EQ(At(c, "state").string_value(), "succeeded");
  EXPECT_EQ(At(c, "trials").number_value(), 3);
  EXPECT_EQ(At(c, "max_trials").number_value(), 200);    // 200 x 1 free parameter (the budget)
  EXPECT_EQ(At(c, "planned_trials").number_value(), 3);  // the grid
  EXPECT_EQ(At(c, "progress").number_value(), 1.0);
  EXPECT_NEAR(At(c, "best_objective").number_value(), 0.0, kTol);
  EXPECT_EQ(At(c, "best_trial_id").string_value(), id + "/t2");
  EXPECT_EQ(At(At(c, "best").struct_value(), "E").number_value(), 2e6);
  EXPECT_EQ(At(c, "stop_reason").string_value(), "design_done");
  EXPECT_EQ(At(c, "mean_job_wall_s").number_value(), kJobWallS);
  EXPECT_EQ(At(c, "eta_s").kind_case(), Value::kNullValue);  // finished: no ETA
}

TEST(DashboardApi, CampaignDetailHasTrialsBestSoFarBandAndBestCurve) {
  FakePool pool(Tokens());
  const std::string id = RunGridCampaign(pool);
  const Reply r = Call(pool.http_port(), "GET", "/api/campaigns/" + id, kViewToken);
  ASSERT_EQ(r.status, 200) << r.body;
  const Struct s = Parse(r.body);
  const auto& trials = At(s, "trials").list_value();
  ASSERT_EQ(trials.values_size(), 3);
  const double e[] = {1e6, 2e6, 3e6}, obj[] = {1.5, 0, 1.5}, best[] = {1.5, 0, 0},
               r2[] = {-0.5, 1, -0.5};
  for (int i = 0; i < 3; ++i) {
    const Struct& t = trials.values(i).struct_value();
    SCOPED_TRACE(i);
    EXPECT_EQ(At(t, "seq").number_value(), i + 1);
    EXPECT_EQ(At(t, "state").string_value(), "succeeded");
    EXPECT_EQ(At(At(t, "params").struct_value(), "E").number_value(), e[i]);
    EXPECT_NEAR(At(t, "objective").number_value(), obj[i], kTol);
    EXPECT_NEAR(At(t, "best_so_far").number_value(), best[i], kTol);
    EXPECT_NEAR(At(At(t, "r2").struct_value(), "bead").number_value(), r2[i], kTol);
    EXPECT_EQ(At(t, "job_ids").list_value().values_size(), 1);
  }
  const Struct& c = At(s, "campaign").struct_value();
  const Struct& p = At(c, "parameters").list_value().values(0).struct_value();
  EXPECT_EQ(At(p, "name").string_value(), "E");
  EXPECT_EQ(At(p, "scale").string_value(), "linear");
  const Struct& x = At(c, "experiments").list_value().values(0).struct_value();
  EXPECT_EQ(At(x, "kind").string_value(), "single_bead");
  ASSERT_EQ(At(x, "mean").list_value().values_size(), 4);
  EXPECT_DOUBLE_EQ(At(x, "mean").list_value().values(3).number_value(), 80.0);
  EXPECT_EQ(At(x, "std").list_value().values(0).number_value(), 1.0);
  // The best trial's curve on the experiment's grid: F = 2e6 x = 20, 40, 60, 80 N.
  const Struct& b = At(s, "best").struct_value();
  EXPECT_EQ(At(b, "seq").number_value(), 2);
  const Struct& curve = At(b, "curves").list_value().values(0).struct_value();
  ASSERT_EQ(At(curve, "mean").list_value().values_size(), 4);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(At(curve, "mean").list_value().values(k).number_value(), 20.0 * (k + 1), 1e-9);
  }
  EXPECT_EQ(Call(pool.http_port(), "GET", "/api/campaigns/campaign-99", kViewToken).status, 404);
}

TEST(DashboardApi, TrialHasItsOwnCurves) {
  FakePool pool(Tokens());
  const std::string id = RunGridCampaign(pool);
  const Reply r = Call(pool.http_port(), "GET", "/api/campaigns/" + id + "/trials/1", kViewToken);
  ASSERT_EQ(r.status, 200) << r.body;
  const Struct s = Parse(r.body);
  const Struct& t = At(s, "trial").struct_value();
  EXPECT_EQ(At(t, "seq").number_value(), 1);
  EXPECT_NEAR(At(t, "objective").number_value(), 1.5, kTol);
  // E = 1e6: F = 1e6 x = 10, 20, 30, 40 N on the experiment's grid.
  const Struct& curve = At(s, "curves").list_value().values(0).struct_value();
  EXPECT_EQ(At(curve, "experiment_id").string_value(), "bead");
  ASSERT_EQ(At(curve, "mean").list_value().values_size(), 4);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(At(curve, "mean").list_value().values(k).number_value(), 10.0 * (k + 1), 1e-9);
  }
  EXPECT_EQ(Call(pool.http_port(), "GET", "/api/campaigns/" + id + "/trials/9", kViewToken).status,
            404);
  EXPECT_EQ(Call(pool.http_port(), "GET", "/api/campaigns/" + id + "/trials/1", "").status, 401);
}

TEST(DashboardApi, PoolShowsWorkersQueueAndRate) {
  FakePool pool(Tokens());
  RunGridCampaign(pool);
  const Reply r = Call(pool.http_port(), "GET", "/api/pool", kClientToken);
  ASSERT_EQ(r.status, 200) << r.body;
  const Struct s = Parse(r.body);
  ASSERT_EQ(At(s, "workers").list_value().values_size(), 1);
  const Struct& w = At(s, "workers").list_value().values(0).struct_value();
  EXPECT_EQ(At(w, "id").string_value(), "fake-1");
  EXPECT_EQ(At(w, "backend").string_value(), "cpu");
  EXPECT_EQ(At(w, "device").string_value(), "fake device");
  EXPECT_EQ(At(w, "threads").number_value(), 2);
  EXPECT_EQ(At(w, "status").string_value(), "alive");
  const Struct& q = At(s, "queue").struct_value();
  EXPECT_EQ(At(q, "queued").number_value(), 0);
  EXPECT_EQ(At(q, "leased").number_value(), 0);
  EXPECT_EQ(At(q, "submitted").number_value(), 3);
  EXPECT_EQ(At(q, "succeeded").number_value(), 3);
  // 3 jobs finished within the last 60 s (the test takes far less than that to get here).
  EXPECT_DOUBLE_EQ(At(s, "jobs_per_s").number_value(), 3 / 60.0);
  EXPECT_EQ(At(s, "workers_alive").number_value(), 1);
}

// A job that runs: the pool shows it under its worker with the progress of the heartbeat, and
// the queue counts it as leased.
TEST(DashboardApi, PoolShowsTheRunningJobAndItsProgress) {
  FakePool pool(Tokens(), FakePool::Start::kHolding);
  auto id = pool.engine().Create(GridSpec(), {});
  ASSERT_TRUE(id.ok()) << id.status();
  Struct s;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  bool seen = false;
  while (!seen && std::chrono::steady_clock::now() < deadline) {
    // Waiting on a state: the heartbeat is committed before the worker waits for release.
    const Reply r = Call(pool.http_port(), "GET", "/api/pool", kViewToken);
    ASSERT_EQ(r.status, 200) << r.body;
    s = Parse(r.body);
    const auto& jobs = At(At(s, "workers").list_value().values(0).struct_value(), "jobs");
    seen = jobs.list_value().values_size() == 1 &&
           At(jobs.list_value().values(0).struct_value(), "fraction").number_value() == 0.5;
  }
  ASSERT_TRUE(seen) << "no running job with progress 0.5 within 30 s";
  const Struct& job = At(At(s, "workers").list_value().values(0).struct_value(), "jobs")
                          .list_value()
                          .values(0)
                          .struct_value();
  EXPECT_EQ(At(job, "name").string_value(), *id + "/t1/bead/0");
  EXPECT_EQ(At(job, "steps_per_s").number_value(), 1000);
  EXPECT_EQ(At(At(s, "queue").struct_value(), "leased").number_value(), 1);
  EXPECT_EQ(At(s, "jobs_per_s").number_value(), 0);  // nothing has finished yet
  // While it runs, the campaign has no finished trial and no best (null, not 0).
  const Struct c = Parse(Call(pool.http_port(), "GET", "/api/campaigns/" + *id, kViewToken).body);
  EXPECT_EQ(At(At(c, "campaign").struct_value(), "best_objective").kind_case(), Value::kNullValue);
  const Struct& t1 = At(c, "trials").list_value().values(0).struct_value();
  EXPECT_EQ(At(t1, "state").string_value(), "running");
  EXPECT_EQ(At(t1, "objective").kind_case(), Value::kNullValue);
  EXPECT_EQ(At(t1, "best_so_far").kind_case(), Value::kNullValue);
  EXPECT_EQ(At(c, "best").kind_case(), Value::kNullValue);
  pool.SetHolding(false);
}

TEST(DashboardApi, JobHasCurveAndBondStates) {
  FakePool pool(Tokens());
  const std::string id = RunGridCampaign(pool);
  auto trial = pool.engine().GetTrial(id + "/t3");  // E = 3e6
  ASSERT_TRUE(trial.ok()) << trial.status();
  const std::string job = trial->job_ids(0);
  const Reply r = Call(pool.http_port(), "GET", "/api/jobs/" + job, kViewToken);
  ASSERT_EQ(r.status, 200) << r.body;
  const Struct s = Parse(r.body);
  EXPECT_EQ(At(At(s, "job").struct_value(), "state").string_value(), "succeeded");
  EXPECT_EQ(At(At(s, "job").struct_value(), "campaign_id").string_value(), id);
  const Struct& res = At(s, "result").struct_value();
  const Struct& curve = At(res, "curve").struct_value();
  ASSERT_EQ(At(curve, "piston_force_n").list_value().values_size(), 11);
  // Point 10: x = 5e-5 m, F = 3e6 * 5e-5 = 150 N.
  EXPECT_DOUBLE_EQ(At(curve, "displacement_m").list_value().values(10).number_value(), 5e-5);
  EXPECT_DOUBLE_EQ(At(curve, "piston_force_n").list_value().values(10).number_value(), 150.0);
  const Struct& bonds = At(res, "bond_stats").struct_value();
  ASSERT_EQ(At(bonds, "intact").list_value().values_size(), 3);
  EXPECT_EQ(At(bonds, "intact").list_value().values(2).number_value(), 8);
  EXPECT_EQ(At(bonds, "removed").list_value().values(2).number_value(), 2);
  EXPECT_EQ(At(bonds, "quasi_broken_tension").list_value().values(2).number_value(), 1);
  EXPECT_EQ(At(At(res, "facts").struct_value(), "wall_time_s").number_value(), kJobWallS);
  EXPECT_EQ(Call(pool.http_port(), "GET", "/api/jobs/job-999", kViewToken).status, 404);
}

// The campaign stream sends the detail JSON again when a trial is recorded: hold the worker,
// read the first event (no finished trial), let the worker go, and read until the campaign
// has ended (the stream then closes by itself).
TEST(DashboardStream, CampaignEventsFollowTheTrials) {
  FakePool pool(Tokens(), FakePool::Start::kIdle);
  auto id = pool.engine().Create(GridSpec(), {});
  ASSERT_TRUE(id.ok()) << id.status();
  httplib::Client cli("127.0.0.1", pool.http_port());
  cli.set_read_timeout(60, 0);
  std::string buf;
  std::vector<Struct> events;
  auto r = cli.Get(("/api/stream/campaigns/" + *id).c_str(),
                   {{"Authorization", std::string("Bearer ") + kViewToken}},
                   [&](const char* data, size_t n) {
                     buf.append(data, n);
                     size_t cut;
                     while ((cut = buf.find("\n\n")) != std::string::npos) {
                       const std::string block = buf.substr(0, cut);
                       buf.erase(0, cut + 2);
                       if (absl::StartsWith(block, "data: ")) {
                         events.push_back(Parse(block.substr(6)));
                         if (events.size() == 1) pool.SetWorking(true);
                       }
                     }
                     return true;
                   });
  ASSERT_TRUE(r) << httplib::to_string(r.error());
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "text/event-stream");
  ASSERT_GE(events.size(), 2u);
  const Struct& first = At(events.front(), "campaign").struct_value();
  EXPECT_EQ(At(first, "trials").number_value(), 0);
  EXPECT_EQ(At(first, "state").string_value(), "running");
  const Struct& last = At(events.back(), "campaign").struct_value();
  EXPECT_EQ(At(last, "state").string_value(), "succeeded");
  EXPECT_EQ(At(events.back(), "trials").list_value().values_size(), 3);
  // Every event differs from the one before (unchanged JSON is never sent twice).
  for (size_t i = 1; i < events.size(); ++i) {
    EXPECT_NE(events[i].SerializeAsString(), events[i - 1].SerializeAsString()) << i;
  }
}

TEST(DashboardAccess, ReadsNeedTheViewOrClientTokenActionsTheClientToken) {
  FakePool pool(Tokens(), FakePool::Start::kIdle);  // the campaign stays running
  auto id = pool.engine().Create(GridSpec(), {});
  ASSERT_TRUE(id.ok());
  const int port = pool.http_port();
  EXPECT_EQ(Call(port, "GET", "/api/campaigns", "").status, 401);
  EXPECT_EQ(Call(port, "GET", "/api/campaigns", "wrong").status, 401);
  EXPECT_EQ(Call(port, "GET", "/api/campaigns", kWorkerToken).status, 403);
  EXPECT_EQ(Call(port, "GET", "/api/pool", kViewToken).status, 200);
  EXPECT_EQ(Call(port, "GET", "/api/stream/pool", "").status, 401);
  const std::string pause = "/api/campaigns/" + *id + "/pause";
  EXPECT_EQ(Call(port, "POST", pause, "").status, 401);
  EXPECT_EQ(Call(port, "POST", pause, kViewToken).status, 403);
  EXPECT_EQ(Call(port, "POST", pause, kWorkerToken).status, 403);
  // A page elsewhere cannot send an action even with the token in hand.
  EXPECT_EQ(Call(port, "POST", pause, kClientToken, {{"Origin", "http://evil.example"}}).status,
            403);
  // None of the refused calls changed the campaign.
  EXPECT_EQ(pool.engine().Get(*id, false)->state(), v1::CAMPAIGN_STATE_RUNNING);
  Reply ok = Call(port, "POST", pause, kClientToken);
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_EQ(At(Parse(ok.body), "state").string_value(), "paused");
  EXPECT_EQ(pool.engine().Get(*id, false)->state(), v1::CAMPAIGN_STATE_PAUSED);
  ok = Call(port, "POST", "/api/campaigns/" + *id + "/resume", kClientToken);
  EXPECT_EQ(At(Parse(ok.body), "state").string_value(), "running");
  ok = Call(port, "POST", "/api/campaigns/" + *id + "/cancel", kClientToken);
  EXPECT_EQ(At(Parse(ok.body), "state").string_value(), "cancelled");
  EXPECT_EQ(pool.engine().Get(*id, false)->state(), v1::CAMPAIGN_STATE_CANCELLED);
  // A finished campaign cannot be paused (the engine's FAILED_PRECONDITION).
  EXPECT_EQ(Call(port, "POST", pause, kClientToken).status, 409);
}

TEST(DashboardAccess, WithoutTokensOnlyLoopbackHostsAreServed) {
  FakePool pool({});
  const int port = pool.http_port();
  EXPECT_EQ(Call(port, "GET", "/api/campaigns", "").status, 200);
  // DNS rebinding: a page at evil.example resolving to 127.0.0.1 sends Host: evil.example.
  EXPECT_EQ(Call(port, "GET", "/api/campaigns", "", {{"Host", "evil.example:80"}}).status, 403);
  EXPECT_EQ(Call(port, "GET", "/", "", {{"Host", "evil.example"}}).status, 403);
}

TEST(DashboardAssets, PagesAndScriptsAreServedFromTheBinary) {
  FakePool pool(Tokens());
  const int port = pool.http_port();
  for (const char* path : {"/", "/campaigns", "/campaigns/campaign-1", "/pool", "/jobs/job-1"}) {
    const Reply r = Call(port, "GET", path, "");  // the shell holds no data: no token needed
    EXPECT_EQ(r.status, 200) << path;
    EXPECT_TRUE(absl::StrContains(r.body, "/assets/app.js")) << path;
  }
  const Reply js = Call(port, "GET", "/assets/plot.js", "");
  EXPECT_EQ(js.status, 200);
  EXPECT_TRUE(absl::StartsWith(js.headers.find("Content-Type")->second, "text/javascript"));
  EXPECT_TRUE(absl::StrContains(js.body, "createElementNS"));
  EXPECT_EQ(js.headers.find("Content-Security-Policy")->second.substr(0, 19),
            "default-src 'self';");
  EXPECT_EQ(Call(port, "GET", "/assets/missing.js", "").status, 404);
  // No asset loads anything from elsewhere (offline-first): no URL with a scheme, except the
  // SVG namespace name (an identifier, never fetched).
  for (const auto& a : server::http::EmbeddedAssets()) {
    std::string body(a.body);
    for (size_t at; (at = body.find("http://www.w3.org/")) != std::string::npos;) {
      body.erase(at, 18);
    }
    EXPECT_EQ(body.find("https://"), std::string::npos) << std::string(a.name);
    EXPECT_EQ(body.find("http://"), std::string::npos) << std::string(a.name);
  }
}

TEST(DashboardFlags, NonLoopbackNeedsTheClientToken) {
  auto parse = [](std::vector<std::string> args) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    return server::ParseCoordinatorFlags(static_cast<int>(argv.size()), argv.data());
  };
  auto f = parse({"c", "--db", "x.db", "--http-listen", "127.0.0.1:7480"});
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(f->http_listen, "127.0.0.1:7480");
  auto off = parse({"c", "--db", "x.db", "--http-listen", "0.0.0.0:7480"});
  EXPECT_FALSE(off.ok());
  EXPECT_TRUE(absl::StrContains(off.status().message(), "--http-listen")) << off.status();
  EXPECT_TRUE(parse({"c", "--db", "x.db", "--http-listen", "0.0.0.0:7480", "--client-token", "a",
                     "--http-view-token", "b"})
                  .ok());
  EXPECT_FALSE(parse({"c", "--db", "x.db", "--client-token", "a", "--http-view-token", "a"}).ok());
}

}  // namespace
}  // namespace bpmcal::dashboard_test
