// RunSimulationBatch (solver/scenario/batch.h): members of one batch give the same bits as the
// same specs run alone, stop on their own rules, and fail alone.
#include "solver/scenario/batch.h"

#include <array>
#include <string>
#include <vector>

#include "common/formats/spec_file.h"
#include "gtest/gtest.h"
#include "solver/scenario/run.h"
#include "tests/physics/physics_testing.h"

namespace bpmcal {
namespace {

v1::SimulationSpec Example(const std::string& name) {
  absl::StatusOr<v1::SimulationSpec> spec =
      LoadSpecFile(std::string(BPMCAL_SOURCE_DIR) + "/examples/" + name + "/spec.json");
  EXPECT_TRUE(spec.ok()) << spec.status();
  return spec.ok() ? *spec : v1::SimulationSpec{};
}

// Deterministic bytes of a result without the machine facts (physics_testing.h).
std::string Bytes(v1::SimulationResult r) {
  physics_testing::ClearNondeterministicFacts(&r);
  return physics_testing::DeterministicBytes(r);
}

TEST(BatchTest, MembersAreBitIdenticalToLoneRunsAndFailAlone) {
  std::vector<v1::SimulationSpec> specs;
  specs.push_back(Example("coarse-aerogel"));
  specs.back().mutable_scenario()->mutable_stop()->set_max_force_n(1.0);
  specs.push_back(specs.back());
  specs.back().mutable_scene()->mutable_agglomerate()->set_seed(2);
  specs.back().mutable_scenario()->mutable_stop()->set_max_force_n(0.5);  // stops earlier
  specs.push_back(Example("bonded-pair"));
  specs.push_back(Example("bonded-pair"));
  specs.back().mutable_scenario()->set_time_step_s(-1.0);  // invalid: fails alone
  const std::vector<absl::StatusOr<v1::SimulationResult>> batch = RunSimulationBatch(specs);
  ASSERT_EQ(batch.size(), specs.size());
  for (std::size_t k = 0; k + 1 < specs.size(); ++k) {
    ASSERT_TRUE(batch[k].ok()) << k << ": " << batch[k].status();
    absl::StatusOr<v1::SimulationResult> alone = RunSimulation(specs[k]);
    ASSERT_TRUE(alone.ok()) << alone.status();
    EXPECT_EQ(Bytes(*batch[k]), Bytes(*alone)) << "member " << k;
  }
  // Each stopped on its own rule: different stop forces give different step counts.
  EXPECT_EQ(batch[0]->facts().stop_reason(), v1::STOP_REASON_FORCE);
  EXPECT_EQ(batch[1]->facts().stop_reason(), v1::STOP_REASON_FORCE);
  EXPECT_NE(batch[0]->facts().steps(), batch[1]->facts().steps());
  EXPECT_EQ(batch[2]->facts().stop_reason(), v1::STOP_REASON_TIME);
  EXPECT_EQ(batch[3].status().code(), absl::StatusCode::kInvalidArgument);
}

// Per-member callbacks (the worker's per-job heartbeat, cancel and VTK files): each member's
// progress and snapshots are exactly those of the same spec run alone, cancelling one member
// stops only it, and the others keep the bits of their lone runs.
TEST(BatchTest, EachMembersCallbacksConcernItAlone) {
  std::vector<v1::SimulationSpec> specs(3, Example("bonded-pair"));
  for (v1::SimulationSpec& s : specs)
    s.mutable_scenario()->mutable_outputs()->set_progress_interval_steps(500);
  specs[1].mutable_scene()->mutable_particles(1)->mutable_velocity_m_s()->set_x(0.02);
  specs[1].mutable_scenario()->mutable_outputs()->set_vtk_interval_s(5e-5);  // 5 snapshots
  int progress[3] = {0, 0, 0}, snapshots[3] = {0, 0, 0}, polls[3] = {0, 0, 0};
  std::vector<MemberCallbacks> members(3);
  for (int k = 0; k < 3; ++k) {
    members[k].on_progress = [&progress, k](const RunProgress&) { ++progress[k]; };
    members[k].on_snapshot = [&snapshots, k](const Snapshot&) { ++snapshots[k]; };
    // Member 2 is cancelled at its first poll; the others never.
    members[k].cancelled = [&polls, k] { return ++polls[k] >= 1 && k == 2; };
  }
  const std::vector<absl::StatusOr<v1::SimulationResult>> batch =
      RunSimulationBatch(specs, {}, nullptr, members);
  ASSERT_EQ(batch.size(), 3u);
  EXPECT_EQ(batch[2].status().code(), absl::StatusCode::kCancelled) << batch[2].status();
  EXPECT_EQ(polls[2], 1);  // stopped at its first poll
  EXPECT_EQ(progress[2], 1);
  for (int k = 0; k < 2; ++k) {
    ASSERT_TRUE(batch[k].ok()) << k << ": " << batch[k].status();
    int lone_progress = 0, lone_snapshots = 0;
    RunOptions lone;
    lone.on_progress = [&](const RunProgress&) { ++lone_progress; };
    lone.on_snapshot = [&](const Snapshot&) { ++lone_snapshots; };
    absl::StatusOr<v1::SimulationResult> alone = RunSimulation(specs[k], lone);
    ASSERT_TRUE(alone.ok()) << alone.status();
    EXPECT_EQ(Bytes(*batch[k]), Bytes(*alone)) << "member " << k;
    // 4,000 steps at a report every 500: 8 reports, each member its own.
    EXPECT_EQ(progress[k], 8) << "member " << k;
    EXPECT_EQ(progress[k], lone_progress) << "member " << k;
    EXPECT_EQ(snapshots[k], lone_snapshots) << "member " << k;
  }
  EXPECT_EQ(snapshots[0], 0);  // no vtk_interval_s: none
  EXPECT_GE(snapshots[1], 5);  // t = 0, 50, 100, 150, 200 us (and the final state if apart)
  EXPECT_EQ(snapshots[2], 0);
}

// The streaming form hands each member over the moment it ends: a member that fails
// validation before anything runs; the short member (4,000 steps) while the long one (10 times
// its end time, 40,000 steps) still has progress reports to make; the long one last. The outcomes
// are the bits of lone runs (handing over early changes nothing).
TEST(BatchTest, EachMemberIsHandedOverWhenItEnds) {
  std::vector<v1::SimulationSpec> specs(3, Example("bonded-pair"));
  for (v1::SimulationSpec& s : specs)
    s.mutable_scenario()->mutable_outputs()->set_progress_interval_steps(500);
  specs[1].mutable_scenario()->mutable_dynamic()->set_end_time_s(2e-3);  // the long one
  specs[2].mutable_scenario()->set_time_step_s(-1.0);                    // invalid
  int progress[3] = {0, 0, 0};
  std::vector<MemberCallbacks> members(3);
  for (int k = 0; k < 3; ++k) {
    members[k].on_progress = [&progress, k](const RunProgress&) { ++progress[k]; };
  }
  std::vector<std::size_t> order;
  std::vector<std::array<int, 3>> progress_then;  // every member's reports at each hand-over
  std::vector<absl::StatusOr<v1::SimulationResult>> out(3, absl::UnknownError("not handed"));
  RunSimulationBatch(specs, {}, nullptr, members,
                     [&](std::size_t k, absl::StatusOr<v1::SimulationResult> r) {
                       order.push_back(k);
                       progress_then.push_back({progress[0], progress[1], progress[2]});
                       out[k] = std::move(r);
                     });
  ASSERT_EQ(order, (std::vector<std::size_t>{2, 0, 1}));
  EXPECT_EQ(out[2].status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(progress_then[0], (std::array<int, 3>{0, 0, 0}));  // before any step
  // 4,000 steps at a report every 500: the short one's 8th, handed over at once, while the
  // long one has reports left to make. (Both advance one block per batch step; a block ends
  // at the next bond statistics, every 1/200 of the end time by default: 20 steps for the
  // short one, 200 for the long one, so the long one is at ~33,000 steps by then.)
  EXPECT_EQ(progress_then[1][0], 8);
  EXPECT_LT(progress_then[1][1], 80);
  EXPECT_EQ(progress_then[2], (std::array<int, 3>{8, 80, 0}));
  for (int k = 0; k < 2; ++k) {
    ASSERT_TRUE(out[k].ok()) << k << ": " << out[k].status();
    absl::StatusOr<v1::SimulationResult> alone = RunSimulation(specs[k]);
    ASSERT_TRUE(alone.ok()) << alone.status();
    EXPECT_EQ(Bytes(*out[k]), Bytes(*alone)) << "member " << k;
  }
  EXPECT_EQ(out[0]->facts().steps(), 4000u);
  EXPECT_EQ(out[1]->facts().steps(), 40000u);
}

TEST(BatchTest, SpeedUpAndBedSpecsRunAloneAndCallbackCountMustMatch) {
  v1::SimulationSpec plain = Example("bonded-pair");
  EXPECT_TRUE(RunsInBatch(plain));
  v1::SimulationSpec speed_up = plain;
  speed_up.mutable_scenario()->mutable_speed_up();
  EXPECT_FALSE(RunsInBatch(speed_up));
  v1::SimulationSpec bed = plain;
  bed.set_bed_sha256(std::string(64, 'a'));
  EXPECT_FALSE(RunsInBatch(bed));
  // One callback set for two specs: a caller's mistake, refused for every member.
  const std::vector<absl::StatusOr<v1::SimulationResult>> out =
      RunSimulationBatch({plain, plain}, {}, nullptr, std::vector<MemberCallbacks>(1));
  ASSERT_EQ(out.size(), 2u);
  for (const auto& r : out) EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace bpmcal
