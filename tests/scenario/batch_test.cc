// RunSimulationBatch (solver/scenario/batch.h): members of one batch give the same bits as the
// same specs run alone, stop on their own rules, and fail alone.
#include "solver/scenario/batch.h"

#include <string>
#include <vector>

#include "common/formats/spec_file.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "gtest/gtest.h"
#include "solver/scenario/run.h"

namespace bpmcal {
namespace {

v1::SimulationSpec Example(const std::string& name) {
  absl::StatusOr<v1::SimulationSpec> spec =
      LoadSpecFile(std::string(BPMCAL_SOURCE_DIR) + "/examples/" + name + "/spec.json");
  EXPECT_TRUE(spec.ok()) << spec.status();
  return spec.ok() ? *spec : v1::SimulationSpec{};
}

// Deterministic bytes of a result without the machine facts (wall time, speed, device).
std::string Bytes(v1::SimulationResult r) {
  v1::RunFacts* f = r.mutable_facts();
  f->clear_wall_time_s();
  f->clear_steps_per_s();
  f->clear_device();
  f->clear_threads();
  std::string s;
  google::protobuf::io::StringOutputStream out(&s);
  google::protobuf::io::CodedOutputStream coded(&out);
  coded.SetSerializationDeterministic(true);
  r.SerializeToCodedStream(&coded);
  coded.Trim();
  return s;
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

}  // namespace
}  // namespace bpmcal
