#include "solver/cli/bed_command.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/formats/bed_file.h"
#include "common/formats/sha256.h"
#include "common/formats/spec_file.h"
#include "common/formats/staged_dir.h"
#include "common/formats/validate.h"
#include "solver/scenario/bed.h"

namespace bpmcal {

int PrepareBedCommand(const std::string& bed_json, const std::string& out_dir, bool overwrite,
                      const RunOptions& options, std::string* error) {
  auto fail = [&](const absl::Status& st, int code) {
    *error = std::string(st.message());
    return code;
  };
  absl::StatusOr<std::string> text = ReadFileToString(bed_json);
  if (!text.ok()) return fail(text.status(), 3);
  v1::BedSpec spec;
  if (absl::Status st = ParseJson(*text, "bed.", &spec); !st.ok())
    return fail(absl::InvalidArgumentError(absl::StrCat(bed_json, ": ", st.message())), 3);
  if (absl::Status st = ValidateBedSpec(spec); !st.ok())
    return fail(absl::InvalidArgumentError(absl::StrCat(bed_json, ": ", st.message())), 3);
  absl::StatusOr<StagedDir> dir = StagedDir::Create(out_dir, overwrite);
  if (!dir.ok()) return fail(dir.status(), 6);
  absl::StatusOr<PreparedBed> prepared = PrepareBed(spec, options);
  if (!prepared.ok()) {
    const absl::StatusCode c = prepared.status().code();
    const int code = c == absl::StatusCode::kCancelled         ? 5
                     : c == absl::StatusCode::kInvalidArgument ? 3
                                                               : 4;
    return fail(prepared.status(), code);
  }
  const std::string bytes = SerializeBedFile(prepared->bed);
  const std::string sha = Sha256Hex(bytes);
  const v1::BedFacts& f = prepared->bed.facts();
  std::string summary = absl::StrCat(
      "{\n  \"bed_sha256\": \"", sha, "\",\n  \"spec_sha256\": \"", BedSpecHash(spec),
      "\",\n  \"wall_time_s\": ", absl::StrFormat("%.6g", prepared->wall_time_s),
      ",\n  \"placement_wall_time_s\": ", absl::StrFormat("%.6g", prepared->placement_wall_time_s),
      ",\n  \"settling_steps_per_s\": ", absl::StrFormat("%.6g", prepared->settling.steps_per_s()),
      ",\n  \"threads\": ", prepared->settling.threads(), ",\n  \"facts\": ", ToJson(f), "\n}\n");
  const std::string d = dir->path();
  absl::Status st = WriteFileAtomically(d + "/bed.bpmbed", bytes);
  if (st.ok()) st = WriteFileAtomically(d + "/bed.json", summary);
  if (st.ok()) st = WriteFileAtomically(d + "/bed-spec.json", ToJson(spec));
  if (st.ok()) st = dir->Commit();
  if (!st.ok()) return fail(st, 6);
  std::printf(
      "bed: %u beads, %u particles, %u bonds; H0 %.6g mm (95th percentile %.6g mm), bead "
      "fraction %.4f\nsettling %s after %.6g s model time (%llu steps, E_kin/particle %.3g J, "
      "threshold %.3g J); wall time %.3g s\nsha256 %s\nwrote %s\n",
      f.beads(), f.particles(), f.bonds(), 1e3 * f.height_max_m(), 1e3 * f.height_p95_m(),
      f.bead_solid_fraction(), f.settled() ? "settled" : "NOT settled (max time reached)",
      f.settling_time_s(), static_cast<unsigned long long>(f.settling_steps()),
      f.kinetic_energy_per_particle_j(), f.threshold_j(), prepared->wall_time_s, sha.c_str(),
      out_dir.c_str());
  return 0;
}

absl::StatusOr<v1::SimulationSpec> LoadBedCompaction(const std::string& spec_json,
                                                     const std::string& bed_file) {
  absl::StatusOr<BedCompactionFiles> files = LoadBedCompactionFiles(spec_json, bed_file);
  if (!files.ok()) return files.status();
  return std::move(files->merged);
}

}  // namespace bpmcal
