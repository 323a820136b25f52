// TLS from certificate files: a self-signed certificate made with the openssl command line
// (skipped when the tool is missing), a client that trusts it, and a plaintext client that
// cannot talk to the TLS port.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bpmcal/v1/service.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "server/service/coordinator_server.h"

namespace bpmcal::server {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(TlsTest, ServesTlsWithCertificateFiles) {
  const fs::path dir =
      fs::temp_directory_path() / ("bpmcal_tls_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string cmd =
      "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 1 "
      "-subj /CN=localhost -addext subjectAltName=DNS:localhost,IP:127.0.0.1 -keyout " +
      (dir / "key.pem").string() + " -out " + (dir / "cert.pem").string() + " 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) GTEST_SKIP() << "openssl command line not available";
  auto store = SqliteStore::Open((dir / "tls.db").string());
  ASSERT_TRUE(store.ok()) << store.status();
  ServerOptions o;
  o.listen = "127.0.0.1:0";
  o.tls_cert_pem = Slurp(dir / "cert.pem");
  o.tls_key_pem = Slurp(dir / "key.pem");
  auto server = CoordinatorServer::Start(std::move(*store), o);
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string target = "localhost:" + std::to_string((*server)->port());

  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = o.tls_cert_pem;
  auto tls =
      v1::CalibrationService::NewStub(grpc::CreateChannel(target, grpc::SslCredentials(ssl)));
  v1::ListJobsResponse resp;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::Status s = tls->ListJobs(&ctx, {}, &resp);
  EXPECT_TRUE(s.ok()) << s.error_message();

  auto plain = v1::CalibrationService::NewStub(
      grpc::CreateChannel(target, grpc::InsecureChannelCredentials()));
  grpc::ClientContext ctx2;
  ctx2.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
  EXPECT_EQ(plain->ListJobs(&ctx2, {}, &resp).error_code(), grpc::StatusCode::UNAVAILABLE);
  server->reset();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace bpmcal::server
