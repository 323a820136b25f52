#include "server/service/artifact_upload.h"

#include <openssl/evp.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/service/validate.h"

namespace bpmcal::server {
namespace {

std::string Hex(const unsigned char* p, unsigned n) {
  std::string out;
  for (unsigned i = 0; i < n; ++i) absl::StrAppendFormat(&out, "%02x", p[i]);
  return out;
}

}  // namespace

struct ArtifactUpload::Hasher {
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx{EVP_MD_CTX_new(), EVP_MD_CTX_free};
};

std::string Sha256Hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned n = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &n, EVP_sha256(), nullptr);
  return Hex(digest, n);
}

ArtifactUpload::ArtifactUpload(size_t max_bytes)
    : hasher_(std::make_unique<Hasher>()), max_bytes_(max_bytes) {
  if (!hasher_->ctx || EVP_DigestInit_ex(hasher_->ctx.get(), EVP_sha256(), nullptr) != 1) {
    status_ = absl::InternalError("SHA-256 unavailable");
  }
}

ArtifactUpload::~ArtifactUpload() = default;

absl::Status ArtifactUpload::Add(const v1::PutArtifactChunk& chunk) {
  if (!status_.ok()) return status_;
  if (first_) {
    kind_ = chunk.kind();
    declared_sha256_ = chunk.sha256();
    first_ = false;
  }
  if (bytes_->size() + chunk.data().size() > max_bytes_) {
    status_ = absl::ResourceExhaustedError(
        absl::StrCat("data: artifact larger than ", max_bytes_, " bytes"));
    return status_;
  }
  EVP_DigestUpdate(hasher_->ctx.get(), chunk.data().data(), chunk.data().size());
  bytes_->append(chunk.data());
  return absl::OkStatus();
}

absl::StatusOr<ArtifactUpload::Finished> ArtifactUpload::Finish() {
  if (!status_.ok()) return status_;
  if (first_) return absl::InvalidArgumentError("stream: no chunks");
  if (absl::Status s = CheckIdentifier(kind_, "kind", true); !s.ok()) return s;
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned digest_len = 0;
  EVP_DigestFinal_ex(hasher_->ctx.get(), digest, &digest_len);
  const std::string actual = Hex(digest, digest_len);
  if (!declared_sha256_.empty()) {
    if (absl::Status s = CheckSha256(declared_sha256_, "sha256"); !s.ok()) return s;
    if (declared_sha256_ != actual) {
      return absl::InvalidArgumentError(absl::StrCat(
          "sha256: mismatch, declared ", declared_sha256_, " but the data hash to ", actual));
    }
  }
  return Finished{actual, kind_, std::move(bytes_)};
}

}  // namespace bpmcal::server
