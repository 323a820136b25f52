// Fuzz target: the coordinator's artifact reader (server/service/artifact_upload.h), which
// takes PutArtifact's client stream chunk by chunk. The input is a sequence of chunks, each a
// 2-byte little-endian length and that many bytes of a serialized PutArtifactChunk (a chunk
// that does not parse ends the stream); the size limit is 4 KiB so that the limit is reached.
// Properties beyond "no crash, no leak, no UB" (ASan/UBSan/LSan):
// - every refusal names what is wrong: its message starts with "data:", "kind:", "sha256:" or
//   "stream:";
// - an accepted artifact holds exactly the chunks' data in order, at most the limit, its kind is
//   the first chunk's, and its sha256 is the SHA-256 of the bytes (and the declared one, if any).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "google/protobuf/stubs/logging.h"

#include "server/service/artifact_upload.h"

namespace {

constexpr size_t kLimit = 4096;

[[noreturn]] void Violation(const char* what, const std::string& detail) {
  std::fprintf(stderr, "property violated: %s: %s\n", what, detail.c_str());
  std::abort();
}

bool NamesField(const absl::Status& s) {
  const std::string msg(s.message());
  for (const char* p : {"data:", "kind:", "sha256:", "stream:"}) {
    if (msg.rfind(p, 0) == 0) return true;
  }
  return false;
}

}  // namespace

// Protobuf logs every malformed input it parses (e.g. invalid UTF-8 in a string field) to
// stderr; at thousands of inputs a second that is most of the time spent. Refusals are checked
// through the returned statuses instead.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  bpmcal::server::ArtifactUpload upload(kLimit);
  std::string sent, first_kind, first_sha;
  bool any = false;
  size_t at = 0;
  while (at + 2 <= size) {
    const size_t n = std::min<size_t>(data[at] | (data[at + 1] << 8), size - at - 2);
    bpmcal::v1::PutArtifactChunk chunk;
    if (!chunk.ParseFromArray(data + at + 2, static_cast<int>(n))) break;
    at += 2 + n;
    if (!any) {
      first_kind = chunk.kind();
      first_sha = chunk.sha256();
      any = true;
    }
    const absl::Status added = upload.Add(chunk);
    if (!added.ok()) {
      if (!NamesField(added)) Violation("Add refusal does not name a field", added.ToString());
      return 0;
    }
    sent += chunk.data();
  }
  absl::StatusOr<bpmcal::server::ArtifactUpload::Finished> done = upload.Finish();
  if (!done.ok()) {
    if (!NamesField(done.status()))
      Violation("refusal does not name a field", done.status().ToString());
    return 0;
  }
  if (!any || *done->bytes != sent || sent.size() > kLimit) Violation("bytes differ", "");
  if (done->kind != first_kind) Violation("kind is not the first chunk's", done->kind);
  if (done->sha256 != bpmcal::server::Sha256Hex(sent)) Violation("sha256 wrong", done->sha256);
  if (!first_sha.empty() && first_sha != done->sha256) Violation("declared sha256 ignored", "");
  return 0;
}
