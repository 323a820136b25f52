#include "common/experiment/content_hash.h"

#include <openssl/evp.h>

#include <cstdint>
#include <cstring>

#include "absl/strings/str_cat.h"

namespace bpmcal::experiment {
namespace {

void PutU64(std::string& out, uint64_t v) {
  for (int b = 0; b < 8; ++b) out += static_cast<char>((v >> (8 * b)) & 0xff);
}

void PutDoubles(std::string& out, const google::protobuf::RepeatedField<double>& values) {
  PutU64(out, static_cast<uint64_t>(values.size()));
  for (double v : values) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    PutU64(out, bits);
  }
}

}  // namespace

std::string CanonicalBytes(const v1::Experiment& experiment) {
  std::string out = "bpmcal.experiment.v1";
  PutU64(out, static_cast<uint64_t>(experiment.repetitions_size()));
  for (const v1::Repetition& r : experiment.repetitions()) {
    for (int b = 0; b < 4; ++b) out += static_cast<char>((r.start_index() >> (8 * b)) & 0xff);
    PutDoubles(out, r.time_s());
    PutDoubles(out, r.displacement_m());
    PutDoubles(out, r.force_n());
  }
  PutDoubles(out, experiment.curve().x());
  PutDoubles(out, experiment.curve().mean());
  PutDoubles(out, experiment.curve().std());
  return out;
}

std::string ContentHash(const v1::Experiment& experiment) {
  const std::string bytes = CanonicalBytes(experiment);
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr);
  std::string hex;
  for (unsigned int i = 0; i < length; ++i)
    absl::StrAppend(&hex, absl::Hex(digest[i], absl::kZeroPad2));
  return hex;
}

}  // namespace bpmcal::experiment
