// bpmcal-worker's command line (docs/service.md "bpmcal-worker").
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "worker/worker.h"

namespace bpmcal::worker {

struct WorkerFlags {
  WorkerConfig config;
  std::string server;       // --server, env BPMCAL_SERVER, default net::DefaultLocalAddress()
  std::string tls_ca_file;  // --tls-ca
  std::string backend = "cpu";
  int device = 0;              // --device (CUDA backend)
  int threads = 0;             // --threads: most threads per job; 0 = usable cores (threads.h)
  std::string metrics_listen;  // --metrics-listen; "" = no metrics endpoint
  std::string log_level = "info";
  bool help = false;
  bool version = false;  // --version
};

// The --help text.
std::string WorkerUsage();

// Parses argv (without argv[0]). Environment: BPMCAL_SERVER, BPMCAL_WORKER_TOKEN, read
// through `getenv` (pass a fake in tests). Returns INVALID_ARGUMENT naming the flag for an
// unknown flag, a missing or malformed value, or a value out of range, and for a positional
// argument (the worker takes none).
absl::StatusOr<WorkerFlags> ParseWorkerFlags(const std::vector<std::string>& args,
                                             const std::function<const char*(const char*)>& getenv);

}  // namespace bpmcal::worker
