// ArtifactCache against an in-process fake of WorkerService.FetchArtifact: fetched and verified
// by hash, served from the disk cache the second time, a damaged cache entry fetched again,
// bytes that do not match their hash refused.
#include "worker/artifact_cache.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <mutex>

#include <unistd.h>

#include "common/formats/sha256.h"

namespace bpmcal::worker {
namespace {

class FakeStore final : public v1::WorkerService::Service {
 public:
  grpc::Status FetchArtifact(grpc::ServerContext*, const v1::FetchArtifactRequest* req,
                             grpc::ServerWriter<v1::ArtifactChunk>* writer) override {
    std::lock_guard<std::mutex> lock(mu);
    ++calls;
    if (req->sha256() != sha) return grpc::Status(grpc::StatusCode::NOT_FOUND, "no such artifact");
    // Three chunks, as the coordinator streams large files.
    const std::string& b = serve;
    for (std::size_t at = 0, k = 0; k < 3; ++k) {
      const std::size_t n = k < 2 ? b.size() / 3 : b.size() - at;
      v1::ArtifactChunk c;
      if (k == 0) {
        c.set_kind("packed-bed");
        c.set_total_size_bytes(b.size());
      }
      c.set_data(b.substr(at, n));
      at += n;
      writer->Write(c);
    }
    return grpc::Status::OK;
  }
  std::mutex mu;
  std::string sha, serve;
  int calls = 0;
};

class ArtifactCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(&fake_);
    server_ = builder.BuildAndStart();
    ASSERT_NE(port, 0);
    stub_ = v1::WorkerService::NewStub(grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                                           grpc::InsecureChannelCredentials()));
    dir_ = std::filesystem::temp_directory_path() /
           ("bpmcal-artifact-test-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    bytes_ = std::string(100000, 'b') + "the end";
    fake_.sha = Sha256Hex(bytes_);
    fake_.serve = bytes_;
  }
  void TearDown() override {
    server_->Shutdown();
    std::filesystem::remove_all(dir_);
  }
  FakeStore fake_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::WorkerService::Stub> stub_;
  std::filesystem::path dir_;
  std::string bytes_;
};

TEST_F(ArtifactCacheTest, FetchesVerifiesAndCachesByHash) {
  ArtifactCache cache(dir_.string(), stub_.get(), "");
  absl::StatusOr<std::string> a = cache.Get(fake_.sha);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(*a, bytes_);
  EXPECT_TRUE(std::filesystem::exists(dir_ / fake_.sha));
  absl::StatusOr<std::string> b = cache.Get(fake_.sha);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(*b, bytes_);
  EXPECT_EQ(fake_.calls, 1);  // the second read came from the cache
  EXPECT_EQ(cache.fetches(), 1);
  // A new cache on the same folder (a restarted worker) fetches nothing.
  ArtifactCache again(dir_.string(), stub_.get(), "");
  ASSERT_TRUE(again.Get(fake_.sha).ok());
  EXPECT_EQ(fake_.calls, 1);
}

TEST_F(ArtifactCacheTest, DamagedCacheEntryIsFetchedAgain) {
  ArtifactCache cache(dir_.string(), stub_.get(), "");
  ASSERT_TRUE(cache.Get(fake_.sha).ok());
  {
    std::ofstream out(dir_ / fake_.sha, std::ios::binary | std::ios::trunc);
    out << "damaged";
  }
  absl::StatusOr<std::string> a = cache.Get(fake_.sha);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(*a, bytes_);
  EXPECT_EQ(fake_.calls, 2);
}

TEST_F(ArtifactCacheTest, BytesThatDoNotMatchTheirHashAreRefused) {
  fake_.serve = bytes_.substr(0, bytes_.size() - 1) + "X";  // same size, other content
  ArtifactCache cache(dir_.string(), stub_.get(), "");
  absl::StatusOr<std::string> a = cache.Get(fake_.sha);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_NE(a.status().message().find("hash to"), std::string::npos) << a.status();
  EXPECT_FALSE(std::filesystem::exists(dir_ / fake_.sha));  // nothing half-trusted is kept
}

TEST_F(ArtifactCacheTest, UnknownHashAndNonHashAreNamed) {
  ArtifactCache cache(dir_.string(), stub_.get(), "");
  absl::StatusOr<std::string> a = cache.Get(std::string(64, 'a'));
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), absl::StatusCode::kNotFound);
  absl::StatusOr<std::string> b = cache.Get("xyz");
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(ArtifactCacheTest, SpecWithoutBedIsUnchanged) {
  ArtifactCache cache(dir_.string(), stub_.get(), "");
  v1::SimulationSpec spec;
  spec.mutable_scenario()->set_name("x");
  absl::StatusOr<v1::SimulationSpec> r = ResolveArtifacts(spec, cache);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->scenario().name(), "x");
  EXPECT_EQ(fake_.calls, 0);
}

}  // namespace
}  // namespace bpmcal::worker
