#include "common/formats/bed_file.h"

#include <cstring>

#include "absl/strings/str_cat.h"
#include "common/formats/sha256.h"
#include "common/formats/spec_file.h"
#include "common/formats/validate.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"

namespace bpmcal {
namespace {

constexpr char kMagic[8] = {'B', 'P', 'M', 'C', 'B', 'E', 'D', '\n'};
constexpr std::size_t kHeader = 52, kTrailer = 32;

std::string Deterministic(const google::protobuf::Message& m) {
  std::string out;
  {
    google::protobuf::io::StringOutputStream raw(&out);
    google::protobuf::io::CodedOutputStream coded(&raw);
    coded.SetSerializationDeterministic(true);
    m.SerializeToCodedStream(&coded);
  }
  return out;
}

void PutLe(std::string& out, std::uint64_t v, int bytes) {
  for (int b = 0; b < bytes; ++b) out += static_cast<char>((v >> (8 * b)) & 0xff);
}

std::uint64_t GetLe(const std::string& s, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int b = 0; b < bytes; ++b)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[at + b])) << (8 * b);
  return v;
}

absl::Status Loss(const std::string& what, const std::string& reason) {
  return absl::DataLossError(absl::StrCat(what, ": ", reason));
}

// Index checks of a parsed bed: nothing in it may point outside it.
absl::Status CheckConsistent(const v1::Bed& bed, const std::string& what) {
  if (auto st = ValidateBedSpec(bed.spec()); !st.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": ", st.message()));
  }
  const v1::Scene& s = bed.scene();
  const std::uint32_t n = s.particles_size();
  if (n == 0) return Loss(what, "inconsistent: the bed has no particles");
  for (int b = 0; b < s.bonds_size(); ++b) {
    if (s.bonds(b).i() >= n || s.bonds(b).j() >= n || s.bonds(b).i() == s.bonds(b).j())
      return Loss(what, absl::StrCat("inconsistent: bond ", b, " joins particles out of range"));
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    if (s.particles(i).agglomerate() >= bed.spec().bead_count())
      return Loss(what, absl::StrCat("inconsistent: particle ", i, " has bead id ",
                                     s.particles(i).agglomerate()));
  }
  bool die = false, bottom = false;
  for (const v1::Wall& w : s.walls()) {
    die = die || (w.name() == "die" && w.has_cylinder());
    bottom = bottom || (w.name() == "bottom" && w.has_plane());
  }
  if (!die || !bottom) return Loss(what, "inconsistent: walls \"die\" and \"bottom\" are missing");
  return absl::OkStatus();
}

}  // namespace

std::string BedSpecHash(const v1::BedSpec& spec) { return Sha256Hex(Deterministic(spec)); }

std::string SerializeBedFile(const v1::Bed& bed) {
  const std::string payload = Deterministic(bed);
  std::string out(kMagic, sizeof kMagic);
  PutLe(out, kBedFileVersion, 4);
  PutLe(out, payload.size(), 8);
  out += Sha256Raw(Deterministic(bed.spec()));
  out += payload;
  out += Sha256Raw(out);
  return out;
}

absl::StatusOr<v1::Bed> ParseBedFile(const std::string& bytes, const std::string& what) {
  if (bytes.size() < kHeader + kTrailer) {
    return Loss(what, absl::StrCat("truncated: ", bytes.size(), " bytes, a bed file has at least ",
                                   kHeader + kTrailer));
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    return Loss(what, "not a bed file (bad magic)");
  const std::uint64_t version = GetLe(bytes, 8, 4);
  if (version != kBedFileVersion) {
    return Loss(what, absl::StrCat("bed file version ", version,
                                   " is not supported (this build "
                                   "reads version ",
                                   kBedFileVersion, ")"));
  }
  const std::uint64_t length = GetLe(bytes, 12, 8);
  const std::uint64_t expected = kHeader + kTrailer + length;
  if (length > bytes.size() || bytes.size() < expected) {
    return Loss(what, absl::StrCat("truncated: the header announces ", expected,
                                   " bytes, the file has ", bytes.size()));
  }
  if (bytes.size() > expected) {
    return Loss(what, absl::StrCat("corrupted: ", bytes.size() - expected,
                                   " trailing bytes after the announced ", expected));
  }
  const std::string_view body(bytes.data(), kHeader + length);
  if (Sha256Raw(body) != bytes.substr(kHeader + length))
    return Loss(what, "corrupted: checksum mismatch");
  v1::Bed bed;
  if (!bed.ParseFromArray(bytes.data() + kHeader, static_cast<int>(length)))
    return Loss(what, "corrupted: the payload does not parse");
  if (Sha256Raw(Deterministic(bed.spec())) != bytes.substr(20, 32))
    return Loss(what, "corrupted: the spec hash does not match the spec");
  if (auto st = CheckConsistent(bed, what); !st.ok()) return st;
  return bed;
}

absl::Status SaveBedFile(const v1::Bed& bed, const std::string& path) {
  return WriteFileAtomically(path, SerializeBedFile(bed));
}

absl::StatusOr<v1::Bed> LoadBedFile(const std::string& path) {
  absl::StatusOr<std::string> bytes = ReadFileToString(path);
  if (!bytes.ok()) return bytes.status();
  return ParseBedFile(*bytes, path);
}

absl::StatusOr<v1::SimulationSpec> MergeBed(const v1::SimulationSpec& spec, const v1::Bed& bed,
                                            const std::string& bed_sha256) {
  const v1::Scene& s = spec.scene();
  if (s.particles_size() > 0 || s.bonds_size() > 0 || s.walls_size() > 0 || s.has_agglomerate()) {
    return absl::InvalidArgumentError(
        "scene: with a bed the scene holds only materials and laws (no particles, bonds, walls "
        "or agglomerate)");
  }
  if (!spec.scenario().has_compaction())
    return absl::InvalidArgumentError("scenario.compaction: a bed is compacted (set compaction)");
  v1::SimulationSpec out = spec;
  v1::Scene* scene = out.mutable_scene();
  *scene->mutable_particles() = bed.scene().particles();
  *scene->mutable_bonds() = bed.scene().bonds();
  *scene->mutable_walls() = bed.scene().walls();
  v1::Compaction* c = out.mutable_scenario()->mutable_compaction();
  if (c->die_diameter_m() == 0.0) c->set_die_diameter_m(bed.facts().die_diameter_m());
  if (c->bed_height_m() == 0.0) c->set_bed_height_m(bed.facts().height_max_m());
  out.set_bed_sha256(bed_sha256);
  return out;
}

absl::StatusOr<BedCompactionFiles> LoadBedCompactionFiles(const std::string& spec_path,
                                                          const std::string& bed_path) {
  BedCompactionFiles out;
  absl::StatusOr<std::string> text = ReadFileToString(spec_path);
  if (!text.ok()) return text.status();
  if (absl::Status st = ParseJson(*text, "", &out.spec); !st.ok())
    return absl::InvalidArgumentError(absl::StrCat(spec_path, ": ", st.message()));
  absl::StatusOr<std::string> bytes = ReadFileToString(bed_path);
  if (!bytes.ok()) return bytes.status();
  out.bytes = *std::move(bytes);
  absl::StatusOr<v1::Bed> bed = ParseBedFile(out.bytes, bed_path);
  if (!bed.ok()) return bed.status();
  out.sha256 = Sha256Hex(out.bytes);
  if (!out.spec.bed_sha256().empty() && out.spec.bed_sha256() != out.sha256) {
    return absl::InvalidArgumentError(absl::StrCat(spec_path, ": bed_sha256: names bed ",
                                                   out.spec.bed_sha256(), ", but ", bed_path,
                                                   " has ", out.sha256));
  }
  out.spec.set_bed_sha256(out.sha256);
  absl::StatusOr<v1::SimulationSpec> merged = MergeBed(out.spec, *bed, out.sha256);
  if (!merged.ok())
    return absl::InvalidArgumentError(absl::StrCat(spec_path, ": ", merged.status().message()));
  if (absl::Status st = ValidateSpec(*merged); !st.ok())
    return absl::Status(st.code(), absl::StrCat(spec_path, " with ", bed_path, ": ", st.message()));
  out.merged = *std::move(merged);
  return out;
}

}  // namespace bpmcal
