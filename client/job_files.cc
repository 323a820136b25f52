#include "client/job_files.h"

#include <map>
#include <memory>
#include <set>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "common/net/connection.h"

namespace bpmcal::client {
namespace {

constexpr char kPrefix[] = "vtk/";
constexpr const char* kSeries[] = {"particles", "bonds", "walls"};

// The values of attribute `attr` ("file", "timestep") of the DataSet lines of a .pvd.
std::vector<std::string> Attributes(const std::string& pvd, const std::string& attr) {
  std::vector<std::string> out;
  const std::string key = absl::StrCat(" ", attr, "=\"");
  for (size_t at = pvd.find("<DataSet"); at != std::string::npos;
       at = pvd.find("<DataSet", at + 1)) {
    const size_t end = pvd.find("/>", at);
    const size_t k = pvd.find(key, at);
    if (k == std::string::npos || k > end) continue;
    const size_t v = k + key.size();
    out.push_back(pvd.substr(v, pvd.find('"', v) - v));
  }
  return out;
}

absl::StatusOr<std::string> Download(const CliContext& cli, const v1::JobArtifact& a) {
  v1::FetchArtifactRequest request;
  request.set_sha256(a.sha256());
  grpc::ClientContext context;
  // A large file may take longer than one unary call's deadline.
  net::PrepareContext(&context, cli.args.token, std::chrono::milliseconds(120000));
  std::unique_ptr<grpc::ClientReaderInterface<v1::ArtifactChunk>> reader =
      cli.stub->FetchArtifact(&context, request);
  std::string bytes;
  v1::ArtifactChunk chunk;
  while (reader->Read(&chunk)) bytes += chunk.data();
  if (grpc::Status s = reader->Finish(); !s.ok()) return net::ToAbsl(s);
  if (bytes.size() != a.size_bytes()) {
    return absl::DataLossError(absl::StrCat(a.name(), ": received ", bytes.size(),
                                            " bytes, the coordinator lists ", a.size_bytes()));
  }
  return bytes;
}

}  // namespace

absl::StatusOr<VtkSeriesFiles> FetchJobVtk(const CliContext& cli, const std::string& job_id) {
  v1::ListJobArtifactsRequest request;
  request.set_job_id(job_id);
  v1::ListJobArtifactsResponse listed;
  grpc::ClientContext context;
  cli.Prepare(&context);
  if (grpc::Status s = cli.stub->ListJobArtifacts(&context, request, &listed); !s.ok()) {
    return net::ToAbsl(s);
  }
  std::map<std::string, const v1::JobArtifact*> by_name;
  for (const v1::JobArtifact& a : listed.artifacts()) {
    // The coordinator admits only "vtk/" + [A-Za-z0-9._-] names; check again before writing.
    const std::string file = a.name().substr(std::min(a.name().size(), sizeof(kPrefix) - 1));
    if (!absl::StartsWith(a.name(), kPrefix) || file.empty() || file[0] == '.' ||
        absl::StrContains(file, "/")) {
      continue;
    }
    by_name[a.name()] = &a;
  }
  if (by_name.empty()) {
    return absl::NotFoundError(absl::StrCat(
        "job ", job_id,
        " has no VTK snapshots: its worker uploaded none (a worker with --vtk-mib 0, or one "
        "older than job files). Fetch without --vtk, then: bpmcal-sim run DIR/spec.json --out "
        "VTKDIR --vtk (same spec and backend, same bits)"));
  }
  VtkSeriesFiles out;
  std::map<std::string, std::string> bytes;
  std::set<std::string> wanted;
  for (const char* series : kSeries) {
    const std::string pvd = absl::StrCat(kPrefix, series, ".pvd");
    if (!by_name.count(pvd)) {
      return absl::NotFoundError(absl::StrCat("job ", job_id, ": its VTK series is incomplete (",
                                              pvd,
                                              " missing; the upload failed, see the "
                                              "worker's log event=job_files_incomplete)"));
    }
    absl::StatusOr<std::string> text = Download(cli, *by_name[pvd]);
    if (!text.ok()) return text.status();
    for (const std::string& f : Attributes(*text, "file")) wanted.insert(kPrefix + f);
    if (std::string(series) == "particles") {
      const std::vector<std::string> times = Attributes(*text, "timestep");
      out.snapshots = static_cast<int>(times.size());
      if (!times.empty()) {
        (void)absl::SimpleAtod(times.front(), &out.first_time_s);
        (void)absl::SimpleAtod(times.back(), &out.last_time_s);
      }
    }
    bytes[pvd] = std::move(*text);
  }
  for (const std::string& name : wanted) {
    auto it = by_name.find(name);
    if (it == by_name.end()) {
      return absl::NotFoundError(absl::StrCat("job ", job_id, ": its VTK series is incomplete (",
                                              name,
                                              " missing; the upload failed, see the "
                                              "worker's log event=job_files_incomplete)"));
    }
    absl::StatusOr<std::string> data = Download(cli, *it->second);
    if (!data.ok()) return data.status();
    bytes[name] = std::move(*data);
  }
  for (auto& [name, data] : bytes) out.files.emplace_back(name, std::move(data));
  return out;
}

}  // namespace bpmcal::client
