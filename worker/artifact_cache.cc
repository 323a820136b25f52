#include "worker/artifact_cache.h"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "common/formats/bed_file.h"
#include "common/formats/sha256.h"
#include "common/net/connection.h"

namespace bpmcal::worker {
namespace {

bool IsSha256(const std::string& s) {
  bool ok = s.size() == 64;
  for (char c : s) ok = ok && ((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'));
  return ok;
}

bool ReadAll(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  *out = s.str();
  return true;
}

}  // namespace

ArtifactCache::ArtifactCache(std::string dir, v1::WorkerService::StubInterface* stub,
                             std::string token)
    : dir_(std::move(dir)), stub_(stub), token_(std::move(token)) {}

absl::StatusOr<std::string> ArtifactCache::Get(const std::string& sha256) {
  if (!IsSha256(sha256)) {
    return absl::InvalidArgumentError(
        absl::StrCat("artifact ", sha256, ": not a SHA-256 (64 lower-case hex digits)"));
  }
  std::lock_guard<std::mutex> lock(mu_);
  const std::string path = dir_ + "/" + sha256;
  std::string bytes;
  if (ReadAll(path, &bytes)) {
    if (Sha256Hex(bytes) == sha256) return bytes;
    std::error_code ec;
    std::filesystem::remove(path, ec);  // a damaged cache entry: fetch it again
  }
  grpc::ClientContext context;
  net::PrepareContext(&context, token_, std::chrono::milliseconds(120000));
  v1::FetchArtifactRequest req;
  req.set_sha256(sha256);
  std::unique_ptr<grpc::ClientReaderInterface<v1::ArtifactChunk>> reader =
      stub_->FetchArtifact(&context, req);
  v1::ArtifactChunk chunk;
  bytes.clear();
  std::uint64_t announced = 0;
  bool first = true;
  while (reader->Read(&chunk)) {
    if (first) announced = chunk.total_size_bytes();
    first = false;
    bytes += chunk.data();
  }
  if (grpc::Status st = reader->Finish(); !st.ok()) {
    absl::Status s = net::ToAbsl(st);
    return absl::Status(s.code(), absl::StrCat("artifact ", sha256, ": ", s.message()));
  }
  fetches_++;
  if (bytes.size() != announced) {
    return absl::DataLossError(absl::StrCat("artifact ", sha256, ": received ", bytes.size(),
                                            " bytes of the announced ", announced));
  }
  if (const std::string got = Sha256Hex(bytes); got != sha256) {
    return absl::DataLossError(
        absl::StrCat("artifact ", sha256, ": the fetched bytes hash to ", got));
  }
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  const std::string temp = path + ".partial";
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) return absl::InternalError(absl::StrCat(temp, ": cannot write the artifact cache"));
  }
  std::filesystem::rename(temp, path, ec);
  if (ec) return absl::InternalError(absl::StrCat(path, ": ", ec.message()));
  return bytes;
}

absl::StatusOr<v1::SimulationSpec> ResolveArtifacts(const v1::SimulationSpec& spec,
                                                    ArtifactCache& cache) {
  if (spec.bed_sha256().empty()) return spec;
  absl::StatusOr<std::string> bytes = cache.Get(spec.bed_sha256());
  if (!bytes.ok()) return bytes.status();
  absl::StatusOr<v1::Bed> bed = ParseBedFile(*bytes, "bed " + spec.bed_sha256());
  if (!bed.ok()) return bed.status();
  return MergeBed(spec, *bed, spec.bed_sha256());
}

}  // namespace bpmcal::worker
