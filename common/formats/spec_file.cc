#include "common/formats/spec_file.h"

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"
#include "common/formats/json_syntax.h"
#include "common/formats/validate.h"
#include "google/protobuf/util/json_util.h"

namespace bpmcal {
namespace {

// Protobuf 3.21 reports "(a.b[2].c): reason" for a bad value and "(a.b[2]) name: Cannot find
// field." for an unknown one; anything else is a syntax error. Rewritten as "field: reason".
std::string Reword(absl::string_view msg, const std::string& prefix) {
  if (absl::ConsumePrefix(&msg, "(")) {
    const size_t close = msg.find(')');
    if (close != absl::string_view::npos) {
      std::string path = std::string(msg.substr(0, close));
      absl::string_view rest = msg.substr(close + 1);
      if (absl::ConsumePrefix(&rest, " ")) {  // unknown field: "(parent) name: Cannot find field."
        const size_t colon = rest.find(':');
        if (colon != absl::string_view::npos && absl::StrContains(rest, "Cannot find field")) {
          return absl::StrCat(prefix, path, path.empty() ? "" : ".", rest.substr(0, colon),
                              ": unknown field (see docs/scene-format.md)");
        }
      }
      absl::ConsumePrefix(&rest, ":");
      absl::ConsumePrefix(&rest, " ");
      return absl::StrCat(prefix, path, ": ", rest);
    }
  }
  // Unknown field at the top level: "name: Cannot find field."
  if (const size_t colon = msg.find(": Cannot find field.");
      colon != absl::string_view::npos && msg.find(' ') == colon + 1) {
    return absl::StrCat(prefix, msg.substr(0, colon), ": unknown field (see docs/scene-format.md)");
  }
  absl::ConsumePrefix(&msg, ": ");
  // Syntax errors: a reason line, then a snippet of the input at the error and a caret line.
  const size_t eol = msg.find('\n');
  std::string out = absl::StrCat("invalid JSON: ", msg.substr(0, eol));
  if (eol != absl::string_view::npos) {
    absl::string_view snippet = msg.substr(eol + 1);
    snippet = snippet.substr(0, snippet.find('\n'));
    if (!snippet.empty()) absl::StrAppend(&out, " (at: ", snippet.substr(0, 40), ")");
  }
  return out;
}

absl::Status WithFile(const std::string& path, const absl::Status& status) {
  return absl::Status(status.code(), absl::StrCat(path, ": ", status.message()));
}

template <class M>
absl::StatusOr<M> ParseFile(const std::string& path, const std::string& prefix) {
  absl::StatusOr<std::string> text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  M message;
  if (absl::Status st = ParseJson(*text, prefix, &message); !st.ok()) return WithFile(path, st);
  return message;
}

}  // namespace

absl::StatusOr<std::string> ReadFileToString(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    const std::string reason = absl::StrCat(path, ": cannot read: ", std::strerror(err));
    if (err == ENOENT) return absl::NotFoundError(reason);
    if (err == EACCES) return absl::PermissionDeniedError(reason);
    return absl::InvalidArgumentError(reason);
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return absl::InternalError(absl::StrCat(path, ": read error"));
  return buffer.str();
}

absl::Status ParseJson(const std::string& json, const std::string& field_prefix,
                       google::protobuf::Message* message) {
  // Syntax first (json_syntax.h): line and column, and no trailing commas.
  if (absl::Status syntax = CheckJsonSyntax(json); !syntax.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("invalid JSON at ", syntax.message()));
  }
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;  // a misspelt field must not be silently dropped
  const auto status = google::protobuf::util::JsonStringToMessage(json, message, options);
  if (status.ok()) return absl::OkStatus();
  return absl::InvalidArgumentError(Reword(status.message().as_string(), field_prefix));
}

std::string ToJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  std::string out;
  // Cannot fail for our messages (no Any fields); an empty string would be caught by callers.
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  return out;
}

absl::Status WriteFileAtomically(const std::string& path, const std::string& text) {
  std::string temp = path + ".partial-XXXXXX";
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) {
    return absl::PermissionDeniedError(
        absl::StrCat(path, ": cannot create file: ", std::strerror(errno)));
  }
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  const bool ok = done == text.size() && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok || std::rename(temp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(temp.c_str());
    return absl::InternalError(absl::StrCat(path, ": write failed: ", std::strerror(err)));
  }
  return absl::OkStatus();
}

absl::StatusOr<v1::SimulationSpec> LoadSpecFile(const std::string& path) {
  absl::StatusOr<v1::SimulationSpec> spec = ParseFile<v1::SimulationSpec>(path, "");
  if (!spec.ok()) return spec.status();
  if (absl::Status st = ValidateSpec(*spec); !st.ok()) return WithFile(path, st);
  return spec;
}

absl::StatusOr<v1::SimulationSpec> LoadSceneAndScenario(const std::string& scene_path,
                                                        const std::string& scenario_path) {
  absl::StatusOr<v1::Scene> scene = ParseFile<v1::Scene>(scene_path, "scene.");
  if (!scene.ok()) return scene.status();
  absl::StatusOr<v1::Scenario> scenario = ParseFile<v1::Scenario>(scenario_path, "scenario.");
  if (!scenario.ok()) return scenario.status();
  v1::SimulationSpec spec;
  *spec.mutable_scene() = *std::move(scene);
  *spec.mutable_scenario() = *std::move(scenario);
  if (absl::Status st = ValidateSpec(spec); !st.ok()) {
    const bool in_scenario = absl::StartsWith(st.message(), "scenario");
    return WithFile(in_scenario ? scenario_path : scene_path, st);
  }
  return spec;
}

absl::StatusOr<v1::Scene> LoadSceneFile(const std::string& path) {
  absl::StatusOr<std::string> text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  v1::Scene scene;
  const absl::Status as_scene = ParseJson(*text, "scene.", &scene);
  if (as_scene.ok()) return scene;
  // A bare agglomerate spec ({"diameterM": ..., "seed": ...}) is accepted too.
  v1::AgglomerateSpec spec;
  if (ParseJson(*text, "scene.agglomerate.", &spec).ok()) {
    *scene.mutable_agglomerate() = spec;
    return scene;
  }
  // ... and so is a whole SimulationSpec, whose scene is taken.
  v1::SimulationSpec full;
  if (ParseJson(*text, "", &full).ok()) return full.scene();
  return WithFile(path, as_scene);
}

}  // namespace bpmcal
