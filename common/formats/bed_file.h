// The bed file: a prepared packed bed (bed.proto `Bed`) as a versioned binary artifact
// (docs/scene-format.md "Bed files"), and the merge of a bed into a compaction spec.
//
// Layout (integers little-endian):
//   0   8 bytes  magic "BPMCBED\n"
//   8   u32      format version (kBedFileVersion)
//   12  u64      payload length L
//   20  32 bytes SHA-256 of the spec: the deterministic serialization of Bed.spec
//   52  L bytes  payload: the deterministic protobuf serialization of the Bed
//   52+L 32 bytes SHA-256 of bytes [0, 52 + L)
// Doubles travel as their IEEE-754 bits (protobuf fixed64), so a bed survives a save/load
// bit for bit. The file's content hash (the artifact id in the coordinator's store) is the
// SHA-256 of all its bytes.
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "bpmcal/v1/bed.pb.h"
#include "bpmcal/v1/scenario.pb.h"

namespace bpmcal {

inline constexpr std::uint32_t kBedFileVersion = 1;
inline constexpr char kBedArtifactKind[] = "packed-bed";
// The job file (PutJobArtifact name) of a bed preparation job (SimulationSpec.bed_prepare).
inline constexpr char kBedJobFileName[] = "bed/bed.bpmbed";

// Hex SHA-256 of the deterministic serialization of `spec`: two equal recipes (seed included)
// have the same hash, so a campaign prepares each (spec, seed) once. Thread-safe.
std::string BedSpecHash(const v1::BedSpec& spec);

// The file bytes of `bed` (layout above). Deterministic: the same Bed gives the same bytes.
std::string SerializeBedFile(const v1::Bed& bed);

// Parses file bytes. Nothing is returned unless every check passes, in this order:
// length >= 84, magic, version == kBedFileVersion, 84 + L == size ("truncated" or "trailing
// bytes"), the trailing SHA-256 ("corrupted: checksum mismatch"), the payload parses, the
// spec hash matches, and the bed is consistent (ValidateBedSpec of its spec; bond and
// agglomerate indices within range; walls "die" and "bottom" present). Errors are
// DATA_LOSS "<what>: <reason>" (INVALID_ARGUMENT for a bad spec inside); `what` names the source
// in the message (e.g. the path). Thread-safe.
absl::StatusOr<v1::Bed> ParseBedFile(const std::string& bytes, const std::string& what);

// Writes atomically (WriteFileAtomically); errors name the path.
absl::Status SaveBedFile(const v1::Bed& bed, const std::string& path);
// Reads and parses `path`; errors as ReadFileToString and ParseBedFile, naming the path.
absl::StatusOr<v1::Bed> LoadBedFile(const std::string& path);

// The compaction of a bed: `spec` with its scene's particles, bonds and walls taken from the
// bed (the spec's scene must hold none of them, nor an agglomerate: it gives materials, laws
// and gravity), and scenario.compaction.die_diameter_m / bed_height_m set from the bed's facts
// where they are 0. `bed_sha256` (the file's hash) is recorded in the returned spec. The result
// still has to pass ValidateSpec (RunSimulation calls it). INVALID_ARGUMENT naming the field
// when the spec's scene is not empty or the scenario is not a compaction. Pure.
absl::StatusOr<v1::SimulationSpec> MergeBed(const v1::SimulationSpec& spec, const v1::Bed& bed,
                                            const std::string& bed_sha256);

// The files of a bed compaction (`bpmcal-sim bed compact SPEC.json --bed FILE`, `bpmcal
// simulate SPEC.json --bed FILE`): SPEC.json parsed (its scene holds only materials and laws), the
// bed file read and checked (ParseBedFile), and MergeBed validated (ValidateSpec). `spec` is the
// unmerged spec with bed_sha256 set (what a job carries), `merged` what runs, `bytes` the file,
// `sha256` its hash. A bed_sha256 already in SPEC.json must equal the file's. Errors name the
// file that holds the problem.
struct BedCompactionFiles {
  v1::SimulationSpec spec;
  v1::SimulationSpec merged;
  std::string bytes;
  std::string sha256;
};
absl::StatusOr<BedCompactionFiles> LoadBedCompactionFiles(const std::string& spec_path,
                                                          const std::string& bed_path);

}  // namespace bpmcal
