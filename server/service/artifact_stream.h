// Artifacts out of the coordinator: the one FetchArtifact stream both services serve (workers
// fetch packed beds a spec names, clients fetch a job's files), and the name rule of a job's
// files (PutJobArtifact).
#pragma once

#include <cstddef>
#include <string>

#include "absl/status/status.h"
#include "bpmcal/v1/service.pb.h"
#include "grpcpp/support/status.h"
#include "grpcpp/support/sync_stream.h"
#include "server/store/read_store.h"

namespace bpmcal::server {

// FetchArtifact chunk size: well under the default 4 MiB gRPC message limit of clients.
inline constexpr size_t kArtifactChunkBytes = 1u << 20;

// Streams the artifact `sha256` to `writer` in chunks of kArtifactChunkBytes (at least one, so
// an empty artifact still tells its kind and size). INVALID_ARGUMENT for a malformed hash,
// NOT_FOUND "sha256: no artifact ..." when absent, CANCELLED when the reader went away.
// Thread-safe (ReadStore is).
grpc::Status StreamArtifact(ReadStore* reads, const std::string& sha256,
                            grpc::ServerWriter<v1::ArtifactChunk>* writer);

// A job file's name: "vtk/" (snapshots) or "bed/" (a bed preparation's bed file) followed by
// 1-128 of [A-Za-z0-9._-], not starting with '.', so
// that a client can write it under its output folder without leaving it. INVALID_ARGUMENT
// "name: ..." otherwise.
absl::Status CheckJobArtifactName(const std::string& name);

}  // namespace bpmcal::server
