#include "worker/flags.h"

#include <unistd.h>

#include <climits>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "common/base/logging.h"
#include "common/net/default_address.h"

namespace bpmcal::worker {

std::string WorkerUsage() {
  return R"(bpmcal-worker: pulls simulation jobs from bpmcal-coordinator and runs them.

Usage: bpmcal-worker [flags]
  --server ADDR          coordinator host:port or unix:PATH (env BPMCAL_SERVER; default
                         the per-user socket unix:$XDG_RUNTIME_DIR/bpmcal.sock, or
                         unix:/tmp/bpmcal-$UID/bpmcal.sock without XDG_RUNTIME_DIR)
  --token T              worker-role token (env BPMCAL_WORKER_TOKEN)
  --tls-ca FILE          PEM CA bundle: connect with TLS (default plaintext)
  --id NAME              stable worker id (default <hostname>:cpu or <hostname>:gpu<N>)
  --backend cpu|cuda     solver backend (default cpu)
  --device N             CUDA device index (default 0)
  --threads N            most OpenMP threads per job (default 0: the usable cores); each
                         job uses fewer when it is small (1 per 2000 particles + bonds),
                         never more than the cores (docs/performance.md "Threads")
  --batch K              acquire up to K jobs at once and run them as one batch (--max-batch
                         is the same flag; default: 1 on the CPU, one job per multiprocessor
                         on a GPU): each job keeps its own progress, cancel, lease and
                         result, reported as soon as it ends; speed-up and bed jobs run
                         alone
  --poll-ms N            long-poll bound of AcquireJob in ms (default 10000)
  --drain-seconds S      on SIGTERM/SIGINT: let the running job finish for S s, then hand it
                         back (default 30)
  --report-retry-seconds S  total time to retry CompleteJob/FailJob (default 120)
  --vtk-mib N            most MiB of VTK snapshots one job uploads (jobs whose spec sets
                         scenario.outputs.vtk_interval_s; default 64, 0 = none); over it the
                         first snapshots and the last state are kept
  --metrics-listen ADDR  serve Prometheus metrics at http://ADDR/metrics (default off;
                         e.g. 127.0.0.1:9741; plain HTTP)
  --log-level L          debug|info|warn|error (default info)
  --version              print the version and exit
  --fault-crash-on-job-name NAME
                         TEST ONLY: abort() when starting a job with this name (poison-job
                         tests). Never use in production.
  --fault-stall-on-job-name NAME
                         TEST ONLY: for a job with this name, hold the run at its first
                         progress report until it is cancelled, drained or its lease is lost,
                         so tests can act "mid-job" whatever the machine's speed.
  --help

Exit codes: 0 clean shutdown, 2 usage error (or registration refused as invalid, e.g. --id),
7 token refused by the coordinator, 1 other.
)";
}

namespace {

absl::Status BadValue(const std::string& flag, const std::string& value, const char* why) {
  return absl::InvalidArgumentError(absl::StrCat(flag, ": ", why, " (got \"", value, "\")"));
}

absl::Status ParseInt(const std::string& flag, const std::string& value, int min, int max,
                      int* out) {
  if (!absl::SimpleAtoi(value, out) || *out < min || *out > max) {
    return BadValue(flag, value,
                    absl::StrCat("must be an integer in [", min, ", ", max, "]").c_str());
  }
  return absl::OkStatus();
}

absl::Status ParseSeconds(const std::string& flag, const std::string& value,
                          std::chrono::milliseconds* out) {
  double s = 0;
  if (!absl::SimpleAtod(value, &s) || !(s >= 0) || s > 1e6) {
    return BadValue(flag, value, "must be a number of seconds in [0, 1e6]");
  }
  *out = std::chrono::milliseconds(static_cast<int64_t>(s * 1000.0));
  return absl::OkStatus();
}

std::string Hostname() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0 || buf[0] == '\0') return "localhost";
  return buf;
}

}  // namespace

absl::StatusOr<WorkerFlags> ParseWorkerFlags(
    const std::vector<std::string>& args, const std::function<const char*(const char*)>& getenv) {
  auto env = [&getenv](const char* name, const char* fallback) {
    const char* v = getenv(name);
    return std::string((v != nullptr && v[0] != '\0') ? v : fallback);
  };
  WorkerFlags f;
  f.server =
      env("BPMCAL_SERVER", net::DefaultLocalAddress(getenv("XDG_RUNTIME_DIR"), getuid()).c_str());
  f.config.token = env("BPMCAL_WORKER_TOKEN", "");  // the coordinator reads the same name
  f.config.hostname = Hostname();
  for (size_t i = 0; i < args.size(); ++i) {
    std::string flag = args[i];
    std::string value;
    bool has_inline = false;
    if (const size_t eq = flag.find('='); flag.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
      has_inline = true;
    }
    if (flag == "--help" || flag == "-h") {
      f.help = true;
      continue;
    }
    if (flag == "--version") {
      f.version = true;
      continue;
    }
    if (flag.rfind("--", 0) != 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("unexpected argument '", flag, "' (bpmcal-worker takes only flags)"));
    }
    if (!has_inline) {
      if (i + 1 >= args.size())
        return absl::InvalidArgumentError(absl::StrCat(flag, ": needs a value"));
      value = args[++i];
    }
    int n = 0;
    absl::Status st;
    if (flag == "--server") {
      f.server = value;
    } else if (flag == "--token") {
      f.config.token = value;
    } else if (flag == "--tls-ca") {
      f.tls_ca_file = value;
    } else if (flag == "--id") {
      if (value.empty()) return BadValue(flag, value, "must not be empty");
      f.config.worker_id = value;
    } else if (flag == "--backend") {
      if (value != "cpu" && value != "cuda") return BadValue(flag, value, "must be cpu or cuda");
      f.backend = value;
    } else if (flag == "--device") {
      st = ParseInt(flag, value, 0, 1023, &f.device);
    } else if (flag == "--threads") {
      st = ParseInt(flag, value, 0, 4096, &f.threads);
    } else if (flag == "--batch" || flag == "--max-batch") {
      st = ParseInt(flag, value, 1, 1024, &n);
      f.config.max_batch = static_cast<uint32_t>(n);
    } else if (flag == "--poll-ms") {
      st = ParseInt(flag, value, 1, 600000, &n);
      f.config.poll_wait_ms = static_cast<uint32_t>(n);
    } else if (flag == "--drain-seconds") {
      st = ParseSeconds(flag, value, &f.config.drain);
    } else if (flag == "--report-retry-seconds") {
      st = ParseSeconds(flag, value, &f.config.report_retry_budget);
    } else if (flag == "--vtk-mib") {
      st = ParseInt(flag, value, 0, 1024, &n);
      f.config.file_budget_bytes = static_cast<size_t>(n) << 20;
    } else if (flag == "--metrics-listen") {
      f.metrics_listen = value;
    } else if (flag == "--log-level") {
      if (!IsLogLevel(value)) {
        return BadValue(flag, value, "must be debug, info, warn or error");
      }
      f.log_level = value;
    } else if (flag == "--fault-crash-on-job-name") {
      f.config.fault_crash_on_job_name = value;
    } else if (flag == "--fault-stall-on-job-name") {
      f.config.fault_stall_on_job_name = value;
    } else {
      return absl::InvalidArgumentError(absl::StrCat(flag, ": unknown flag (see --help)"));
    }
    if (!st.ok()) return st;
  }
  if (f.config.worker_id.empty()) {
    f.config.worker_id = absl::StrCat(f.config.hostname, f.backend == "cpu" ? ":cpu" : ":gpu",
                                      f.backend == "cpu" ? "" : std::to_string(f.device));
  }
  return f;
}

}  // namespace bpmcal::worker
