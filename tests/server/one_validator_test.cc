// One validator (issue 7 item 4): the same spec gets the same verdict and message from every
// entry point — THE validator (common/formats/validate.h), the spec loader behind `bpmcal-sim
// validate|run` and `bpmcal simulate`'s local check, the `bpmcal-sim validate` program, the
// coordinator's SubmitSimulation handler (over an in-process server) and the worker's path
// (RunSimulation). Each case is one disagreement that existed before:
//   - Δt above the stability limit passed validate and the coordinator, failed on the worker;
//   - bad agglomerate parameters passed submission and failed on the worker;
//   - an unknown bonded_contact enum passed validate/run and was refused by the coordinator.
#include <spawn.h>
#include <sys/wait.h>

#include <fcntl.h>

#include <chrono>
#include <cmath>
#include <fstream>

#include "bpmcal/v1/service.grpc.pb.h"
#include "common/formats/spec_file.h"
#include "common/formats/validate.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "server/service/coordinator_server.h"
#include "solver/scenario/run.h"
#include "tests/testing/specs.h"
#include "tests/testing/temp_dir.h"

extern char** environ;

namespace bpmcal {
namespace {

using test_util::TempDir;

v1::SimulationSpec ValidSpec() { return test_util::OneParticleSpec(); }

// A small agglomerate (N = round(0.3 (1 mm / 0.3 mm)³) = 11, loose enough for the packing to
// converge), E_b = 1 GPa bonds, a dynamic run.
v1::SimulationSpec AgglomerateSpec() {
  v1::SimulationSpec spec = ValidSpec();
  spec.mutable_scene()->clear_particles();
  v1::AgglomerateSpec* a = spec.mutable_scene()->mutable_agglomerate();
  a->set_diameter_m(1e-3);
  a->set_particle_radius_m(150e-6);
  a->set_solid_fraction(0.3);
  a->set_bond_radius_m(100e-6);
  v1::BondLaw* b = spec.mutable_scene()->mutable_bond_law();
  b->set_youngs_modulus_pa(1e9);
  b->set_poisson_ratio(0.3);
  b->set_elastic_only(true);
  return spec;
}

struct Verdict {
  absl::StatusCode code;
  std::string message;  // THE validator's message: "<field path>: <reason>"
};

class OneValidatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto store = server::SqliteStore::Open(dir_.File("c.db"));
    ASSERT_TRUE(store.ok()) << store.status();
    server::ServerOptions o;
    o.listen = "127.0.0.1:0";
    auto started = server::CoordinatorServer::Start(std::move(*store), o);
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = std::move(*started);
    client_ = v1::CalibrationService::NewStub(grpc::CreateChannel(
        "127.0.0.1:" + std::to_string(server_->port()), grpc::InsecureChannelCredentials()));
  }

  // bpmcal-sim validate FILE: exit code and stderr.
  std::pair<int, std::string> SimValidate(const std::string& file) {
    std::vector<std::string> args = {BPMCAL_SIM, "validate", file};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    const std::string err = dir_.File("stderr.txt"), out = dir_.File("stdout.txt");
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = -1;
    EXPECT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
    int status = 0;
    waitpid(pid, &status, 0);
    std::ifstream in(err);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text};
  }

  grpc::Status Submit(const v1::SimulationSpec& spec) {
    v1::SubmitSimulationRequest req;
    *req.mutable_spec() = spec;
    v1::SubmitSimulationResponse resp;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    return client_->SubmitSimulation(&ctx, req, &resp);
  }

  // Runs `spec` through every entry point and expects `want` from each.
  void ExpectEverywhere(const v1::SimulationSpec& spec, const Verdict& want) {
    const absl::Status direct = ValidateSpec(spec);
    EXPECT_EQ(direct.code(), want.code) << direct;
    EXPECT_EQ(direct.message(), want.message);

    const std::string file = dir_.Write("spec.json", ToJson(spec));
    const absl::StatusOr<v1::SimulationSpec> loaded = LoadSpecFile(file);  // bpmcal simulate
    EXPECT_EQ(loaded.status().code(), want.code) << loaded.status();
    EXPECT_EQ(loaded.status().message(), file + ": " + want.message);

    const auto [exit_code, err] = SimValidate(file);
    EXPECT_EQ(exit_code, 3) << err;  // kBadInput
    EXPECT_EQ(err, "bpmcal-sim: " + file + ": " + want.message + "\n");

    const grpc::Status submitted = Submit(spec);
    EXPECT_EQ(static_cast<int>(submitted.error_code()), static_cast<int>(want.code))
        << submitted.error_message();
    EXPECT_EQ(submitted.error_message(), "spec." + want.message);

    const absl::StatusOr<v1::SimulationResult> ran = RunSimulation(spec);  // the worker's path
    EXPECT_EQ(ran.status().code(), want.code) << ran.status();
    EXPECT_EQ(ran.status().message(), want.message);
  }

  TempDir dir_{"bpmcal-one-validator-test"};
  std::unique_ptr<server::CoordinatorServer> server_;
  std::unique_ptr<v1::CalibrationService::Stub> client_;
};

TEST_F(OneValidatorTest, ValidSpecsPassEverywhere) {
  for (const v1::SimulationSpec& spec : {ValidSpec(), AgglomerateSpec()}) {
    EXPECT_TRUE(ValidateSpec(spec).ok()) << ValidateSpec(spec);
    const std::string file = dir_.Write("ok.json", ToJson(spec));
    EXPECT_TRUE(LoadSpecFile(file).ok()) << LoadSpecFile(file).status();
    const auto [exit_code, err] = SimValidate(file);
    EXPECT_EQ(exit_code, 0) << err;
    const grpc::Status submitted = Submit(spec);
    EXPECT_TRUE(submitted.ok()) << submitted.error_message();
  }
}

TEST_F(OneValidatorTest, TimeStepAboveTheStabilityLimitIsRefusedEverywhere) {
  // Rayleigh time of the particle: π 1e-3 sqrt(1000 / (1e9 / 2.6)) / (0.1631·0.3 + 0.8766)
  // = 5.47326e-6 s (hand calculation). The contact modes at ξ = 0.05 r* are slower (8.3e-6 s
  // normal, 9.1e-6 s tangential, with m* = m/2), so the Rayleigh time is the limit.
  v1::SimulationSpec spec = ValidSpec();
  spec.mutable_scenario()->set_time_step_s(1e-5);
  const double limit = internal::SpecStabilityLimit(spec);
  EXPECT_NEAR(limit, 5.47326e-6, 1e-11);
  ExpectEverywhere(spec, {absl::StatusCode::kFailedPrecondition,
                          std::string(internal::CheckTimeStep(1e-5, limit, false).message())});
  const std::string message(internal::CheckTimeStep(1e-5, limit, false).message());
  EXPECT_EQ(message.rfind("scenario.time_step_s: dt = 1e-05 s exceeds the stability limit "
                          "5.47326e-06 s",
                          0),
            0u)
      << message;
}

TEST_F(OneValidatorTest, AgglomerateTimeStepIsCheckedFromItsParameters) {
  // No packing is generated: the bound comes from two particles bonded at 2r + max(gap_min,
  // -tolerance) and at 2r + gap_max. It must not exceed the limit of the scene the run prepares
  // (here 7.03e-7 s, set by the shear-arm coupling of the longest bonds).
  v1::SimulationSpec spec = AgglomerateSpec();
  const double bound = internal::SpecStabilityLimit(spec);
  v1::StructureStats stats;
  absl::StatusOr<v1::Scene> prepared = PrepareScene(spec.scene(), &stats);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  ASSERT_TRUE(stats.packing_converged());  // the bound is stated for a converged packing
  ASSERT_GT(stats.bonds(), 0u);
  const double actual = internal::StabilityLimit(*prepared);
  EXPECT_GT(bound, 0.0);
  EXPECT_LE(bound, actual);
  // Tight within the spread of bond lengths: the longest possible bond (2r + 50 µm) is at most
  // 1/6 longer than any real one, and T ∝ L0^-1/2 in that mode: bound > sqrt(300/350) actual.
  EXPECT_GT(bound, std::sqrt(300.0 / 350.0) * actual);
  spec.mutable_scenario()->set_time_step_s(2.0 * bound);
  ExpectEverywhere(spec,
                   {absl::StatusCode::kFailedPrecondition,
                    std::string(internal::CheckTimeStep(2.0 * bound, bound, false).message())});
}

TEST_F(OneValidatorTest, BadAgglomerateParametersAreRefusedEverywhere) {
  v1::SimulationSpec spec = AgglomerateSpec();
  spec.mutable_scene()->mutable_agglomerate()->set_particle_radius_m(0.6e-3);  // > D/2
  ExpectEverywhere(spec, {absl::StatusCode::kInvalidArgument,
                          "scene.agglomerate.particle_radius_m: must be > 0 and < diameter_m/2"});
  spec = AgglomerateSpec();
  spec.mutable_scene()->mutable_agglomerate()->set_solid_fraction(0.8);  // > FCC
  ExpectEverywhere(spec, {absl::StatusCode::kInvalidArgument,
                          "scene.agglomerate.solid_fraction: must be > 0 and < 0.7405 (densest "
                          "sphere packing)"});
}

TEST_F(OneValidatorTest, UnknownBondedContactIsRefusedEverywhere) {
  v1::SimulationSpec spec = ValidSpec();
  spec.mutable_scene()->set_bonded_contact(static_cast<v1::BondedContact>(7));
  ExpectEverywhere(spec, {absl::StatusCode::kInvalidArgument,
                          "scene.bonded_contact: unknown BondedContact value 7"});
}

}  // namespace
}  // namespace bpmcal
