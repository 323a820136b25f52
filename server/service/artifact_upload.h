// One artifact arriving in PutArtifact chunks: the size limit, the SHA-256 content hash (computed
// as the bytes arrive, so nothing is hashed twice) and the checks of kind and declared hash. The
// handler only moves chunks in and the finished artifact to the store.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "bpmcal/v1/service.pb.h"

namespace bpmcal::server {

// Largest artifact PutArtifact accepts; SQLite's default SQLITE_MAX_LENGTH is 1e9 bytes.
inline constexpr size_t kMaxArtifactBytes = 512u << 20;

// Lowercase hex SHA-256 of `bytes` (64 characters).
std::string Sha256Hex(const std::string& bytes);

class ArtifactUpload {
 public:
  struct Finished {
    std::string sha256;  // of the bytes received (lowercase hex)
    std::string kind;
    std::shared_ptr<const std::string> bytes;
  };

  explicit ArtifactUpload(size_t max_bytes = kMaxArtifactBytes);
  ~ArtifactUpload();
  ArtifactUpload(const ArtifactUpload&) = delete;
  ArtifactUpload& operator=(const ArtifactUpload&) = delete;

  // Appends one chunk; the first chunk's kind and sha256 are the artifact's (later chunks' are
  // ignored). RESOURCE_EXHAUSTED "data: artifact larger than <max> bytes" once the total would
  // pass max_bytes (the upload is then spoiled: Finish fails too). INTERNAL if SHA-256 is
  // unavailable.
  absl::Status Add(const v1::PutArtifactChunk& chunk);

  // Ends the upload. INVALID_ARGUMENT "stream: no chunks", "kind: ..." (CheckIdentifier),
  // "sha256: must be 64 lower-case hex digits" or "sha256: mismatch, declared X but the data
  // hash to Y". Call at most once. Not thread-safe (one handler owns it).
  absl::StatusOr<Finished> Finish();

 private:
  struct Hasher;
  std::unique_ptr<Hasher> hasher_;
  const size_t max_bytes_;
  absl::Status status_;
  bool first_ = true;
  std::string kind_;
  std::string declared_sha256_;
  std::shared_ptr<std::string> bytes_ = std::make_shared<std::string>();
};

}  // namespace bpmcal::server
