// Loading scene / scenario / spec files: protobuf JSON parsed by protobuf itself
// (proto/bpmcal/v1/*.proto are the one definition of the format; docs/scene-format.md).
#pragma once

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "bpmcal/v1/scenario.pb.h"
#include "bpmcal/v1/scene.pb.h"

namespace bpmcal {

// Reads a SimulationSpec JSON file ({"scene": ..., "scenario": ...}), then runs ValidateSpec.
// Errors carry ONE message "<path>: <field path>: <reason>", e.g.
//   "examples/x.json: scene.particles[2].radius_m: must be > 0";
// unreadable file: NOT_FOUND / PERMISSION_DENIED ("<path>: cannot read: <strerror>");
// JSON syntax, wrong type or unknown field: INVALID_ARGUMENT with protobuf's reason and the
// field path; failed validation: ValidateSpec's code (INVALID_ARGUMENT, or FAILED_PRECONDITION
// for a time step above the stability limit) and message (common/formats/validate.h).
// Thread-safe (no shared state).
absl::StatusOr<v1::SimulationSpec> LoadSpecFile(const std::string& path);

// Same for a scene file plus a scenario file; the error names whichever file holds the bad
// field (paths starting "scene." -> scene_path, "scenario." -> scenario_path).
absl::StatusOr<v1::SimulationSpec> LoadSceneAndScenario(const std::string& scene_path,
                                                        const std::string& scenario_path);

// Reads a scene file for `bpmcal-sim generate`: a Scene JSON, a bare AgglomerateSpec JSON
// (returned as a Scene with only `agglomerate` set) or a SimulationSpec (its scene). Parsing only:
// the scene is not validated (ExpandAgglomerate checks the agglomerate). Errors as above, field
// paths prefixed "scene.".
absl::StatusOr<v1::Scene> LoadSceneFile(const std::string& path);

// Parses `json` into `message`; `field_prefix` ("scene.", "scenario." or "") is prepended to
// field paths in errors. INVALID_ARGUMENT "<field>: <reason>", or for a syntax error (checked
// strictly first, json_syntax.h: trailing commas are refused) "invalid JSON at line L, column
// C: <reason>".
absl::Status ParseJson(const std::string& json, const std::string& field_prefix,
                       google::protobuf::Message* message);

// Whole file as a string. NOT_FOUND / PERMISSION_DENIED / INTERNAL naming the path.
absl::StatusOr<std::string> ReadFileToString(const std::string& path);

// Protobuf JSON of `message`, indented, proto field names, defaults omitted (so the output
// reads like a hand-written file and parses back to the same message).
std::string ToJson(const google::protobuf::Message& message);

// Writes `text` to `path` via a temporary sibling file that is renamed into place, so `path`
// is either the old file or the complete new one. Errors name the path.
absl::Status WriteFileAtomically(const std::string& path, const std::string& text);

}  // namespace bpmcal
