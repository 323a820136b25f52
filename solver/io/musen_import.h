// Import of a MUSEN 1.74 scene (text export, `EXPORT_TO_TEXT`) and, optionally, a CMusen
// simulator script into one SimulationSpec (docs/musen.md is the user's guide and states how
// every MUSEN setting maps).
//
// Contract
// - Input: the scene text and (may be empty) the script text, with the paths used in messages.
//   Units: MUSEN writes SI, and so does the spec: no conversion.
// - Result: the spec plus two lists of human-readable lines:
//   `unmapped`: MUSEN settings present in the input that bpmcal cannot reproduce (a per-pair
//   interaction that differs between pairs, a rotating geometry, periodic boundaries, an unknown
//   model ...). The spec then holds the documented fallback (docs/musen.md); the caller must not
//   use it silently (bpmcal-sim refuses unless --allow-unmapped).
//   `notes`: what the importer chose or ignored without changing the physics (quaternions of
//   isotropic spheres, generators, output settings, MUSEN defaults that were applied).
// - Errors: INVALID_ARGUMENT "<path>:<line>: <reason>" for a malformed or truncated line (an
//   unknown record key, a missing value, a number that does not parse, an ID that is not a
//   particle, a geometry that references no wall ...); "<path>: <reason>" for a file-level
//   problem (no particles, object line out of order). Nothing is thrown.
// - Pure function of its arguments; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/scenario.pb.h"

namespace bpmcal {

struct MusenImport {
  v1::SimulationSpec spec;
  std::vector<std::string> unmapped;  // empty = everything has an equivalent
  std::vector<std::string> notes;
};

// Relative flatness tolerance of a triangulated plate: every vertex lies within
// kMusenFlatTolerance × (bounding-box diagonal of the plate's vertices) of the plane of its
// first triangle. 1e-6 is far above MUSEN's 17-digit export noise and far below a particle size.
inline constexpr double kMusenFlatTolerance = 1e-6;

// Parses both texts and maps them (see the contract above). `script_text` empty = no script.
absl::StatusOr<MusenImport> ImportMusen(const std::string& scene_text,
                                        const std::string& scene_path,
                                        const std::string& script_text,
                                        const std::string& script_path);

// Reads the files (script_path may be empty) and calls ImportMusen. File errors as
// ReadFileToString (NOT_FOUND / PERMISSION_DENIED naming the path).
absl::StatusOr<MusenImport> ImportMusenFiles(const std::string& scene_path,
                                             const std::string& script_path);

}  // namespace bpmcal
