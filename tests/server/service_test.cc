// The gRPC handlers through a real in-process server on loopback (port picked by the OS),
// with client/worker tokens configured.
#include <openssl/sha.h>

#include <cmath>
#include <filesystem>

#include "bpmcal/v1/service.grpc.pb.h"
#include "common/formats/bed_file.h"
#include "common/formats/spec_file.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "server/service/coordinator_server.h"
#include "tests/testing/specs.h"
#include "tests/testing/temp_dir.h"

namespace bpmcal::server {
namespace {

namespace fs = std::filesystem;

constexpr char kClientToken[] = "client-secret";
constexpr char kWorkerToken[] = "worker-secret";
constexpr int kMaxMessageBytes = 4 << 20;  // small limit so the oversize test stays cheap

v1::SimulationSpec ValidSpec() { return test_util::OneParticleSpec(); }

class ServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tmp_.path();
    auto store = SqliteStore::Open((dir_ / "c.db").string());
    ASSERT_TRUE(store.ok()) << store.status();
    ServerOptions o;
    o.listen = "127.0.0.1:0";
    o.queue.lease_ms = 2000;
    o.queue.heartbeat_ms = 500;
    o.client_token = kClientToken;
    o.worker_token = kWorkerToken;
    o.max_message_bytes = kMaxMessageBytes;
    auto server = CoordinatorServer::Start(std::move(*store), o);
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = std::move(*server);
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(server_->port()),
                                   grpc::InsecureChannelCredentials());
    client_ = v1::CalibrationService::NewStub(channel_);
    worker_ = v1::WorkerService::NewStub(channel_);
  }
  void TearDown() override { server_.reset(); }

  static std::unique_ptr<grpc::ClientContext> Ctx(const std::string& token) {
    auto ctx = std::make_unique<grpc::ClientContext>();
    if (!token.empty()) ctx->AddMetadata("authorization", "Bearer " + token);
    ctx->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    return ctx;
  }

  grpc::Status Submit(const v1::SubmitSimulationRequest& req, v1::SubmitSimulationResponse* resp,
                      const std::string& token = kClientToken) {
    return client_->SubmitSimulation(Ctx(token).get(), req, resp);
  }

  std::string RegisterCpuWorker(const std::string& id) {
    v1::RegisterWorkerRequest req;
    req.set_worker_id(id);
    req.mutable_capabilities()->set_backend(v1::BACKEND_CPU);
    v1::RegisterWorkerResponse resp;
    grpc::Status s = worker_->RegisterWorker(Ctx(kWorkerToken).get(), req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(resp.lease_ms(), 2000u);
    EXPECT_EQ(resp.lease_seconds(), 2u);
    EXPECT_EQ(resp.heartbeat_interval_ms(), 500u);
    return resp.worker_id();
  }

  // Expects INVALID_ARGUMENT whose message starts with `field` + ":".
  static void ExpectInvalid(const grpc::Status& s, const std::string& field) {
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
    EXPECT_EQ(s.error_message().rfind(field + ":", 0), 0u) << s.error_message();
  }

  test_util::TempDir tmp_{"bpmcal-service-test"};  // removed with its files after the test
  fs::path dir_;
  std::unique_ptr<CoordinatorServer> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::CalibrationService::Stub> client_;
  std::unique_ptr<v1::WorkerService::Stub> worker_;
};

TEST_F(ServiceTest, TokensAndRoles) {
  v1::ListJobsRequest req;
  v1::ListJobsResponse resp;
  EXPECT_EQ(client_->ListJobs(Ctx("").get(), req, &resp).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(client_->ListJobs(Ctx("nonsense").get(), req, &resp).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(client_->ListJobs(Ctx(kWorkerToken).get(), req, &resp).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_TRUE(client_->ListJobs(Ctx(kClientToken).get(), req, &resp).ok());

  v1::RegisterWorkerRequest reg;
  reg.mutable_capabilities()->set_backend(v1::BACKEND_CPU);
  v1::RegisterWorkerResponse reg_resp;
  EXPECT_EQ(worker_->RegisterWorker(Ctx("").get(), reg, &reg_resp).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(worker_->RegisterWorker(Ctx(kClientToken).get(), reg, &reg_resp).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_TRUE(worker_->RegisterWorker(Ctx(kWorkerToken).get(), reg, &reg_resp).ok());
  EXPECT_EQ(reg_resp.worker_id().rfind("w-", 0), 0u);  // assigned id
}

TEST_F(ServiceTest, BadSubmissionsNameTheField) {
  v1::SubmitSimulationRequest req;
  v1::SubmitSimulationResponse resp;
  ExpectInvalid(Submit(req, &resp), "spec");
  *req.mutable_spec() = ValidSpec();
  req.mutable_spec()->mutable_scenario()->set_time_step_s(0);
  ExpectInvalid(Submit(req, &resp), "spec.scenario.time_step_s");
  *req.mutable_spec() = ValidSpec();
  req.mutable_spec()->mutable_scene()->mutable_particles(0)->set_radius_m(-1);
  ExpectInvalid(Submit(req, &resp), "spec.scene.particles[0].radius_m");
  *req.mutable_spec() = ValidSpec();  // a rule only the solver's ValidateSpec knows
  req.mutable_spec()->mutable_scene()->mutable_particle_contact()->set_restitution(0);
  ExpectInvalid(Submit(req, &resp), "spec.scene.particle_contact.restitution");
  *req.mutable_spec() = ValidSpec();
  req.mutable_requirements()->set_backend(static_cast<v1::Backend>(7));  // not in the enum
  grpc::Status s = Submit(req, &resp);
  ExpectInvalid(s, "requirements.backend");
  EXPECT_NE(s.error_message().find("unknown Backend value 7"), std::string::npos);
  req.mutable_requirements()->set_backend(v1::BACKEND_CPU);
  req.set_max_attempts(1000);
  ExpectInvalid(Submit(req, &resp), "max_attempts");
  req.set_max_attempts(0);
  EXPECT_TRUE(Submit(req, &resp).ok());
  EXPECT_EQ(resp.job().max_attempts(), 3u);  // the coordinator's default
  EXPECT_EQ(resp.job().state(), v1::JOB_STATE_QUEUED);
}

TEST_F(ServiceTest, BadWorkerCallsNameTheField) {
  v1::RegisterWorkerRequest reg;
  v1::RegisterWorkerResponse reg_resp;
  ExpectInvalid(worker_->RegisterWorker(Ctx(kWorkerToken).get(), reg, &reg_resp), "capabilities");
  reg.mutable_capabilities();  // present, backend UNSPECIFIED
  ExpectInvalid(worker_->RegisterWorker(Ctx(kWorkerToken).get(), reg, &reg_resp),
                "capabilities.backend");
  reg.mutable_capabilities()->set_backend(v1::BACKEND_CPU);
  reg.set_worker_id("has space");
  ExpectInvalid(worker_->RegisterWorker(Ctx(kWorkerToken).get(), reg, &reg_resp), "worker_id");

  v1::HeartbeatRequest hb;
  v1::HeartbeatResponse hb_resp;
  hb.set_worker_id("w1");
  ExpectInvalid(worker_->Heartbeat(Ctx(kWorkerToken).get(), hb, &hb_resp), "lease_id");
  hb.set_lease_id("job-000001/00");
  hb.mutable_progress()->set_fraction(1.5);
  ExpectInvalid(worker_->Heartbeat(Ctx(kWorkerToken).get(), hb, &hb_resp), "progress.fraction");

  v1::ListJobsRequest list;
  list.set_limit(20000);
  v1::ListJobsResponse list_resp;
  ExpectInvalid(client_->ListJobs(Ctx(kClientToken).get(), list, &list_resp), "limit");
  list.set_limit(0);
  list.set_state(static_cast<v1::JobState>(42));
  ExpectInvalid(client_->ListJobs(Ctx(kClientToken).get(), list, &list_resp), "state");

  v1::AcquireJobRequest acq;
  acq.set_worker_id("never-registered");
  v1::AcquireJobResponse acq_resp;
  EXPECT_EQ(worker_->AcquireJob(Ctx(kWorkerToken).get(), acq, &acq_resp).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(ServiceTest, OversizedMessageIsRefusedNotFatal) {
  v1::SubmitSimulationRequest req;
  *req.mutable_spec() = ValidSpec();
  req.set_name(std::string(kMaxMessageBytes + 1, 'x'));
  v1::SubmitSimulationResponse resp;
  EXPECT_EQ(Submit(req, &resp).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  req.set_name("ok");
  EXPECT_TRUE(Submit(req, &resp).ok());  // the server lives on
}

// Issue 7 item 2: a small spec asking for a huge resource is refused at submission naming the
// field and the limit (10k materials took 4.7 GB through the n² contact table on a worker).
TEST_F(ServiceTest, SpecOverAResourceLimitIsRefusedAtSubmission) {
  v1::SubmitSimulationRequest req;
  *req.mutable_spec() = ValidSpec();
  for (int m = 0; m < 10000; ++m)
    *req.mutable_spec()->mutable_scene()->add_materials() = req.spec().scene().materials(0);
  v1::SubmitSimulationResponse resp;
  grpc::Status s = Submit(req, &resp);
  ExpectInvalid(s, "spec.scene.materials");
  EXPECT_NE(s.error_message().find("10001 materials, more than the limit 256"), std::string::npos)
      << s.error_message();
  *req.mutable_spec() = ValidSpec();
  for (int k = 0; k < 100000; ++k)
    req.mutable_spec()->mutable_scenario()->mutable_dynamic()->add_output_times_s(1e-9 * k);
  ExpectInvalid(Submit(req, &resp), "spec.scenario.dynamic.output_times_s");
}

// Issue 7 item 9: a refused upload is answered with its status after the client's last
// chunk, not by resetting the stream under its writes: every Write of an 8 MB upload with a
// bad kind (refused at the first chunk) or without a token succeeds, and Finish carries the
// reason.
TEST_F(ServiceTest, RefusedArtifactUploadEndsWithItsStatusNotAReset) {
  for (const std::string token : {std::string(kClientToken), std::string()}) {
    v1::PutArtifactResponse resp;
    auto ctx = Ctx(token);
    auto writer = client_->PutArtifact(ctx.get(), &resp);
    for (int k = 0; k < 8; ++k) {
      v1::PutArtifactChunk c;
      if (k == 0) c.set_kind("not a kind!");
      c.set_data(std::string(1'000'000, 'a'));
      ASSERT_TRUE(writer->Write(c)) << "chunk " << k << " with token '" << token << "'";
    }
    writer->WritesDone();
    const grpc::Status s = writer->Finish();
    if (token.empty()) {
      EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED) << s.error_message();
    } else {
      ExpectInvalid(s, "kind");
    }
  }
}

// Issue 7 item 5: a result with a non-finite number is not stored as SUCCEEDED: CompleteJob
// answers INVALID_ARGUMENT naming the field and the job is FAILED with that reason.
TEST_F(ServiceTest, NonFiniteResultFailsTheJobNamingTheField) {
  const std::string w = RegisterCpuWorker("host:cpu0");
  v1::SubmitSimulationRequest req;
  *req.mutable_spec() = ValidSpec();
  v1::SubmitSimulationResponse sub;
  ASSERT_TRUE(Submit(req, &sub).ok());
  v1::AcquireJobRequest acq;
  acq.set_worker_id(w);
  acq.set_wait_ms(1000);
  v1::AcquireJobResponse leases;
  ASSERT_TRUE(worker_->AcquireJob(Ctx(kWorkerToken).get(), acq, &leases).ok());
  ASSERT_EQ(leases.leases_size(), 1);
  v1::CompleteJobRequest done;
  done.set_worker_id(w);
  done.set_lease_id(leases.leases(0).lease_id());
  done.mutable_result()->add_histogram_edges_pa(0.0);
  done.mutable_result()->add_histogram_edges_pa(std::nan(""));
  v1::CompleteJobResponse done_resp;
  grpc::Status s = worker_->CompleteJob(Ctx(kWorkerToken).get(), done, &done_resp);
  ExpectInvalid(s, "result.histogram_edges_pa[1]");
  v1::GetJobRequest get;
  get.set_id(sub.job().id());
  v1::GetJobResponse got;
  ASSERT_TRUE(client_->GetJob(Ctx(kClientToken).get(), get, &got).ok());
  EXPECT_EQ(got.job().state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(got.job().error().rfind("result.histogram_edges_pa[1]: not finite", 0), 0u)
      << got.job().error();
}

// Raw bytes in, raw bytes out: Debian's gRPC installs no generated stubs for grpc.health.v1
// and the reflection service, so the tests speak their wire format directly.
std::string Bytes(const grpc::ByteBuffer& b) {
  std::vector<grpc::Slice> slices;
  std::string out;
  if (b.Dump(&slices).ok()) {
    for (const grpc::Slice& s : slices)
      out.append(reinterpret_cast<const char*>(s.begin()), s.size());
  }
  return out;
}

// One request, one reply on `method` without a token (bidirectional streaming is used for
// both: a unary method is a stream of one message each way on the wire).
grpc::Status RawCall(const std::shared_ptr<grpc::Channel>& channel, const std::string& method,
                     const std::string& request, std::string* reply) {
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  std::unique_ptr<grpc::GenericClientAsyncReaderWriter> call = stub.PrepareCall(&ctx, method, &cq);
  auto step = [&cq](void* tag) {
    void* got = nullptr;
    bool ok = false;
    return cq.Next(&got, &ok) && got == tag && ok;
  };
  grpc::Slice slice(request);
  grpc::ByteBuffer out(&slice, 1), in;
  bool ok = (call->StartCall(reinterpret_cast<void*>(1)), step(reinterpret_cast<void*>(1)));
  ok = ok && (call->Write(out, reinterpret_cast<void*>(2)), step(reinterpret_cast<void*>(2)));
  ok = ok && (call->WritesDone(reinterpret_cast<void*>(3)), step(reinterpret_cast<void*>(3)));
  if (ok && (call->Read(&in, reinterpret_cast<void*>(4)), step(reinterpret_cast<void*>(4)))) {
    *reply = Bytes(in);
  }
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(5));
  step(reinterpret_cast<void*>(5));
  cq.Shutdown();
  void* tag = nullptr;
  bool ignored = false;
  while (cq.Next(&tag, &ignored)) {
  }
  return status;
}

// Issue 7 item 8: health checking and reflection stay open without a token (probes and
// tooling need them) but carry no job data: the health reply is the serving status alone, the
// reflection service list names the services, and neither holds a submitted job's id, name or
// spec, while every job RPC without a token is refused.
TEST_F(ServiceTest, HealthAndReflectionAreOpenButHoldNoJobData) {
  v1::SubmitSimulationRequest req;
  *req.mutable_spec() = ValidSpec();
  req.set_name("private-job-name-4711");
  v1::SubmitSimulationResponse resp;
  ASSERT_TRUE(Submit(req, &resp).ok());
  const std::string id = resp.job().id();

  std::string health;
  grpc::Status h = RawCall(channel_, "/grpc.health.v1.Health/Check", "", &health);
  ASSERT_TRUE(h.ok()) << h.error_message();
  EXPECT_EQ(health, std::string("\x08\x01"));  // HealthCheckResponse{status: SERVING}, nothing else

  // ServerReflectionRequest{list_services: ""}: field 7, length-delimited, empty.
  std::string services;
  grpc::Status r =
      RawCall(channel_, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
              std::string("\x3a\x00", 2), &services);
  ASSERT_TRUE(r.ok()) << r.error_message();
  EXPECT_NE(services.find("bpmcal.v1.CalibrationService"), std::string::npos);
  EXPECT_NE(services.find("bpmcal.v1.WorkerService"), std::string::npos);
  for (const std::string& secret : {id, req.name()}) {
    EXPECT_EQ(health.find(secret), std::string::npos) << secret;
    EXPECT_EQ(services.find(secret), std::string::npos) << secret;
  }
  v1::ListJobsRequest list;
  v1::ListJobsResponse jobs;
  EXPECT_EQ(client_->ListJobs(Ctx("").get(), list, &jobs).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(ServiceTest, FullCycleRecordsOnceAndCancelReachesHeartbeat) {
  const std::string w = RegisterCpuWorker("host:cpu0");
  v1::SubmitSimulationRequest req;
  *req.mutable_spec() = ValidSpec();
  req.set_name("first");
  v1::SubmitSimulationResponse sub;
  ASSERT_TRUE(Submit(req, &sub).ok());

  v1::AcquireJobRequest acq;
  acq.set_worker_id(w);
  acq.set_max_jobs(4);
  acq.set_wait_ms(1000);
  v1::AcquireJobResponse leases;
  ASSERT_TRUE(worker_->AcquireJob(Ctx(kWorkerToken).get(), acq, &leases).ok());
  ASSERT_EQ(leases.leases_size(), 1);
  const v1::Lease& lease = leases.leases(0);
  EXPECT_EQ(lease.job_id(), sub.job().id());
  EXPECT_EQ(lease.attempt(), 1u);
  EXPECT_EQ(lease.job_name(), "first");  // the worker logs it and matches fault flags on it
  EXPECT_EQ(lease.spec().SerializeAsString(), ValidSpec().SerializeAsString());

  v1::CompleteJobRequest done;
  done.set_worker_id(w);
  done.set_lease_id(lease.lease_id());
  done.mutable_result()->mutable_facts()->set_steps(10);
  v1::CompleteJobResponse done_resp;
  ASSERT_TRUE(worker_->CompleteJob(Ctx(kWorkerToken).get(), done, &done_resp).ok());
  EXPECT_TRUE(done_resp.recorded());
  ASSERT_TRUE(worker_->CompleteJob(Ctx(kWorkerToken).get(), done, &done_resp).ok());
  EXPECT_FALSE(done_resp.recorded());  // duplicate: OK, ignored

  v1::GetJobResultRequest get;
  get.set_id(sub.job().id());
  v1::GetJobResultResponse got;
  ASSERT_TRUE(client_->GetJobResult(Ctx(kClientToken).get(), get, &got).ok());
  EXPECT_EQ(got.job().state(), v1::JOB_STATE_SUCCEEDED);
  EXPECT_EQ(got.result().facts().steps(), 10u);
  get.set_id("job-424242");
  EXPECT_EQ(client_->GetJobResult(Ctx(kClientToken).get(), get, &got).error_code(),
            grpc::StatusCode::NOT_FOUND);

  // A second job, cancelled while leased: the heartbeat tells the worker.
  req.set_name("second");
  ASSERT_TRUE(Submit(req, &sub).ok());
  ASSERT_TRUE(worker_->AcquireJob(Ctx(kWorkerToken).get(), acq, &leases).ok());
  ASSERT_EQ(leases.leases_size(), 1);
  v1::CancelJobRequest cancel;
  cancel.set_id(sub.job().id());
  v1::CancelJobResponse cancelled;
  ASSERT_TRUE(client_->CancelJob(Ctx(kClientToken).get(), cancel, &cancelled).ok());
  EXPECT_TRUE(cancelled.job().cancel_requested());
  v1::HeartbeatRequest hb;
  hb.set_worker_id(w);
  hb.set_lease_id(leases.leases(0).lease_id());
  hb.mutable_progress()->set_fraction(0.5);
  v1::HeartbeatResponse hb_resp;
  ASSERT_TRUE(worker_->Heartbeat(Ctx(kWorkerToken).get(), hb, &hb_resp).ok());
  EXPECT_TRUE(hb_resp.lease_valid());
  EXPECT_TRUE(hb_resp.cancel());
  v1::GetJobRequest get_job;
  get_job.set_id(sub.job().id());
  v1::GetJobResponse job_now;
  ASSERT_TRUE(client_->GetJob(Ctx(kClientToken).get(), get_job, &job_now).ok());
  EXPECT_EQ(job_now.job().progress().fraction(), 0.5);  // the heartbeat's value, stored
  EXPECT_EQ(job_now.job().worker_id(), "host:cpu0");

  // ListJobs: newest first; filtered by state.
  v1::ListJobsRequest list;
  v1::ListJobsResponse listed;
  ASSERT_TRUE(client_->ListJobs(Ctx(kClientToken).get(), list, &listed).ok());
  ASSERT_EQ(listed.jobs_size(), 2);
  EXPECT_EQ(listed.jobs(0).name(), "second");
  list.set_state(v1::JOB_STATE_SUCCEEDED);
  ASSERT_TRUE(client_->ListJobs(Ctx(kClientToken).get(), list, &listed).ok());
  ASSERT_EQ(listed.jobs_size(), 1);
  EXPECT_EQ(listed.jobs(0).name(), "first");

  v1::ListWorkersResponse workers;
  ASSERT_TRUE(client_->ListWorkers(Ctx(kClientToken).get(), {}, &workers).ok());
  ASSERT_EQ(workers.workers_size(), 1);
  EXPECT_EQ(workers.workers(0).id(), "host:cpu0");
  EXPECT_TRUE(workers.workers(0).alive());
  ASSERT_EQ(workers.workers(0).job_ids_size(), 1);
  EXPECT_EQ(workers.workers(0).job_ids(0), sub.job().id());
}

std::string Sha256Hex(const std::string& data) {
  unsigned char d[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(data.data()), data.size(), d);
  std::string hex;
  for (unsigned char c : d) {
    static const char* kDigits = "0123456789abcdef";
    hex += kDigits[c >> 4];
    hex += kDigits[c & 15];
  }
  return hex;
}

TEST_F(ServiceTest, ArtifactsRoundTripInChunksAndAreHashChecked) {
  // FIPS 180-2 test vector: SHA-256("abc").
  ASSERT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  std::string data(2'500'000, '\0');
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>((i * 7919) % 251);
  const std::string sha = Sha256Hex(data);
  {
    v1::PutArtifactResponse resp;
    auto ctx = Ctx(kClientToken);
    auto writer = client_->PutArtifact(ctx.get(), &resp);
    for (size_t off = 0; off < data.size(); off += 1'000'000) {
      v1::PutArtifactChunk c;
      if (off == 0) {
        c.set_kind("packed-bed");
        c.set_sha256(sha);
      }
      c.set_data(data.substr(off, 1'000'000));
      ASSERT_TRUE(writer->Write(c));
    }
    writer->WritesDone();
    grpc::Status s = writer->Finish();
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(resp.sha256(), sha);
    EXPECT_EQ(resp.size_bytes(), data.size());
  }
  {  // a declared hash that does not match the bytes
    v1::PutArtifactResponse resp;
    auto ctx = Ctx(kClientToken);
    auto writer = client_->PutArtifact(ctx.get(), &resp);
    v1::PutArtifactChunk c;
    c.set_kind("packed-bed");
    c.set_sha256(sha);
    c.set_data("other bytes");
    writer->Write(c);
    writer->WritesDone();
    ExpectInvalid(writer->Finish(), "sha256");
  }
  v1::FetchArtifactRequest req;
  req.set_sha256(sha);
  auto ctx = Ctx(kWorkerToken);
  auto reader = worker_->FetchArtifact(ctx.get(), req);
  v1::ArtifactChunk chunk;
  std::string got;
  int chunks = 0;
  while (reader->Read(&chunk)) {
    if (chunks == 0) {
      EXPECT_EQ(chunk.kind(), "packed-bed");
      EXPECT_EQ(chunk.total_size_bytes(), data.size());
    }
    got += chunk.data();
    ++chunks;
  }
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_EQ(chunks, 3);  // ceil(2.5 MB / 1 MiB) = 3
  EXPECT_TRUE(got == data);
  req.set_sha256(std::string(64, '0'));
  auto ctx2 = Ctx(kWorkerToken);
  auto missing = worker_->FetchArtifact(ctx2.get(), req);
  while (missing->Read(&chunk)) {
  }
  EXPECT_EQ(missing->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
}

// A compaction of a stored bed: refused while the bed is not uploaded, accepted (validated as
// merged with the bed) once it is; the job keeps the unmerged spec with its bed_sha256.
TEST_F(ServiceTest, BedCompactionIsValidatedAgainstTheStoredBed) {
  const std::string fixtures = BPMCAL_FIXTURES_DIR;
  absl::StatusOr<BedCompactionFiles> files =
      LoadBedCompactionFiles(fixtures + "/beds/compact8.json", fixtures + "/beds/bed8.bpmbed");
  ASSERT_TRUE(files.ok()) << files.status();
  v1::SubmitSimulationRequest req;
  *req.mutable_spec() = files->spec;
  v1::SubmitSimulationResponse resp;
  grpc::Status before = Submit(req, &resp);
  EXPECT_EQ(before.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << before.error_message();
  EXPECT_EQ(before.error_message().rfind("spec.bed_sha256:", 0), 0u) << before.error_message();
  {
    v1::PutArtifactResponse put;
    auto ctx = Ctx(kClientToken);
    auto writer = client_->PutArtifact(ctx.get(), &put);
    v1::PutArtifactChunk c;
    c.set_kind(kBedArtifactKind);
    c.set_sha256(files->sha256);
    c.set_data(files->bytes);
    ASSERT_TRUE(writer->Write(c));
    writer->WritesDone();
    grpc::Status s = writer->Finish();
    ASSERT_TRUE(s.ok()) << s.error_message();
  }
  grpc::Status after = Submit(req, &resp);
  ASSERT_TRUE(after.ok()) << after.error_message();
  EXPECT_EQ(resp.job().state(), v1::JOB_STATE_QUEUED);
  // The merged spec's rules apply: a bad law in the spec is named with its field.
  req.mutable_spec()->mutable_scene()->mutable_bond_law()->set_youngs_modulus_pa(-1);
  ExpectInvalid(Submit(req, &resp), "spec.scene.bond_law.youngs_modulus_pa");
  // A bed named by something that is not a hash.
  *req.mutable_spec() = files->spec;
  req.mutable_spec()->set_bed_sha256("nope");
  ExpectInvalid(Submit(req, &resp), "spec.bed_sha256");
}

}  // namespace
}  // namespace bpmcal::server
