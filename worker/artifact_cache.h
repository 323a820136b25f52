// Artifacts a job names by SHA-256 (a prepared bed: SimulationSpec.bed_sha256), fetched from the
// coordinator's store (WorkerService.FetchArtifact), verified by hash and cached on disk by hash,
// so a worker fetches each bed once however many compactions of it it runs.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/statusor.h"
#include "bpmcal/v1/scenario.pb.h"
#include "bpmcal/v1/service.grpc.pb.h"

namespace bpmcal::worker {

class ArtifactCache {
 public:
  // `dir`: the cache folder (created on first use; files are named by their hash). `stub` is
  // borrowed and must outlive the cache; `token` is the worker-role token (may be empty).
  ArtifactCache(std::string dir, v1::WorkerService::StubInterface* stub, std::string token);

  // The bytes whose SHA-256 is `sha256` (64 lower-case hex digits). From dir/<sha256> when that
  // file's bytes hash to it (a file that does not is removed and fetched again); otherwise
  // fetched, verified and written atomically (temporary file + rename). Errors:
  // INVALID_ARGUMENT (not a hash), NOT_FOUND (the coordinator has no such artifact), DATA_LOSS
  // (the fetched bytes hash to something else or their size is not the announced one), the RPC's
  // status otherwise (e.g. UNAVAILABLE), INTERNAL for a cache folder that cannot be written.
  // Thread-safe (one fetch at a time).
  absl::StatusOr<std::string> Get(const std::string& sha256);

  int fetches() const { return fetches_.load(); }  // artifacts fetched over the wire

 private:
  const std::string dir_;
  v1::WorkerService::StubInterface* const stub_;
  const std::string token_;
  std::mutex mu_;
  std::atomic<int> fetches_{0};
};

// The spec a worker runs for `spec`: unchanged without bed_sha256; with it, the bed file from
// `cache`, checked (ParseBedFile) and merged (MergeBed). Errors as ArtifactCache::Get, or the
// bed file's DATA_LOSS / INVALID_ARGUMENT.
absl::StatusOr<v1::SimulationSpec> ResolveArtifacts(const v1::SimulationSpec& spec,
                                                    ArtifactCache& cache);

}  // namespace bpmcal::worker
