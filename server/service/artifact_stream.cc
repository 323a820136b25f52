#include "server/service/artifact_stream.h"

#include <algorithm>
#include <optional>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "server/service/status_map.h"
#include "server/service/validate.h"

namespace bpmcal::server {

grpc::Status StreamArtifact(ReadStore* reads, const std::string& sha256,
                            grpc::ServerWriter<v1::ArtifactChunk>* writer) {
  BPMCAL_RETURN_IF_ERROR(CheckSha256(sha256, "sha256"));
  absl::StatusOr<std::optional<Artifact>> artifact = reads->GetArtifact(sha256);
  BPMCAL_RETURN_IF_ERROR(artifact.status());
  if (!artifact->has_value()) {
    return ToGrpcStatus(absl::NotFoundError(absl::StrCat("sha256: no artifact ", sha256)));
  }
  const std::string& bytes = (*artifact)->bytes;
  size_t offset = 0;
  do {
    v1::ArtifactChunk chunk;
    if (offset == 0) {
      chunk.set_kind((*artifact)->kind);
      chunk.set_total_size_bytes(bytes.size());
    }
    const size_t n = std::min(kArtifactChunkBytes, bytes.size() - offset);
    chunk.set_data(bytes.substr(offset, n));
    offset += n;
    if (!writer->Write(chunk)) return grpc::Status(grpc::StatusCode::CANCELLED, "client went away");
  } while (offset < bytes.size());
  return grpc::Status::OK;
}

absl::Status CheckJobArtifactName(const std::string& name) {
  // "vtk/": snapshots (worker/vtk_series.h); "bed/": a bed preparation's file
  // (worker/solver_job.h kBedJobFileName).
  std::string prefix;
  for (const char* p : {"vtk/", "bed/"}) {
    if (absl::StartsWith(name, p)) prefix = p;
  }
  if (prefix.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "name: must start with \"vtk/\" or \"bed/\", got \"", name.substr(0, 64), "\""));
  }
  const std::string file = name.substr(prefix.size());
  if (file.empty() || file.size() > 128 || file[0] == '.') {
    return absl::InvalidArgumentError(
        "name: the file name must have 1-128 characters, no leading '.'");
  }
  for (char c : file) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) {
      return absl::InvalidArgumentError(
          absl::StrCat("name: only [A-Za-z0-9._-] after \"", prefix, "\""));
    }
  }
  return absl::OkStatus();
}

}  // namespace bpmcal::server
