// Test harness for the integration tests: child processes (fork/exec of the
// built binaries, killed when the test ends or the test process dies), a coordinator on a
// free loopback port, read-only SQLite queries on its database, and tiny specs.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/service.grpc.pb.h"
#include "google/protobuf/message.h"
#include "tests/testing/temp_dir.h"

namespace bpmcal::itest {

using TempDir = test_util::TempDir;  // tests/testing/temp_dir.h

// A child process; stdout and stderr go to `log_path`. The child gets SIGKILL when the test
// process dies (PR_SET_PDEATHSIG) and when this object is destroyed while it still runs.
class Process {
 public:
  Process(const std::string& binary, const std::vector<std::string>& args,
          const std::string& log_path, const std::vector<std::string>& extra_env = {});
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  void Signal(int signal_number);
  // True while the child has not exited (reaps it if it has).
  bool Running();
  // Waits up to `timeout` for the exit; returns the exit code (128 + signal for a signal),
  // or -1 on timeout.
  int Wait(std::chrono::milliseconds timeout);
  const std::string& log_path() const { return log_path_; }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  int exit_code_ = -1;
  std::string log_path_;
};

// Reads a whole file ("" when missing).
std::string ReadFile(const std::string& path);
// Parses the JSON file at `path` into *message; a missing or malformed file fails the test
// (ADD_FAILURE naming the path and the parser's reason) and leaves what parsed.
void ReadJsonInto(const std::string& path, google::protobuf::Message* message);
template <typename M>
M ReadJson(const std::string& path) {
  M m;
  ReadJsonInto(path, &m);
  return m;
}

// bpmcal-coordinator on 127.0.0.1 (port 0 -> a free one, or the given port for a restart).
class Coordinator {
 public:
  Coordinator(const std::string& db, const std::string& dir, std::vector<std::string> flags,
              int port = 0);
  // Waits for the port file; false (and the log in `why`) if it did not appear within 15 s.
  bool WaitReady(std::string* why);
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  int port() const { return port_; }
  Process& process() { return *process_; }

 private:
  std::string port_file_;
  int port_ = 0;
  std::unique_ptr<Process> process_;
};

// bpmcal-worker against `address` with fast polling, logging to dir/worker-<id>.log.
std::unique_ptr<Process> StartWorker(const std::string& address, const std::string& dir,
                                     const std::string& id, std::vector<std::string> flags = {});

// Runs the bpmcal CLI to completion (at most `timeout`); returns its exit code and stores
// stdout in *out and stderr in *err.
int RunCli(const std::vector<std::string>& args, const std::string& dir, std::string* out,
           std::string* err, std::chrono::seconds timeout = std::chrono::seconds(60));

// One integer of a read-only query on `db` (e.g. "SELECT COUNT(*) FROM results").
absl::StatusOr<int64_t> QueryInt(const std::string& db, const std::string& sql);
// One text value (e.g. "PRAGMA integrity_check").
absl::StatusOr<std::string> QueryText(const std::string& db, const std::string& sql);

// Two equal spheres (r = 1 mm, E = 10 MPa, rho = 1000 kg/m3) approaching each other at
// 0.1 m/s and colliding, integrated for `steps` steps of 1e-6 s (about 1/5 of the solver's
// recommended step, 5.35e-6 s, physics.md 2.3). Scenario name = `name`.
v1::SimulationSpec TinySpec(const std::string& name, int steps);

// Stubs with a bearer token (empty = none).
struct Clients {
  explicit Clients(const std::string& address);
  std::unique_ptr<v1::CalibrationService::Stub> calibration;
  std::unique_ptr<v1::WorkerService::Stub> worker;
};
void Authorize(grpc::ClientContext* context, const std::string& token,
               std::chrono::milliseconds timeout = std::chrono::milliseconds(10000));

// Submits a one-off job; fails the test (ADD_FAILURE) and returns "" on error.
std::string Submit(v1::CalibrationService::Stub& stub, const v1::SimulationSpec& spec,
                   const std::string& name, const std::string& token = "");
// GetJob; state UNSPECIFIED on error.
v1::Job GetJob(v1::CalibrationService::Stub& stub, const std::string& id,
               const std::string& token = "");
// CancelJob; the RPC's status (the job's own state changes later, through the worker).
grpc::Status CancelJob(v1::CalibrationService::Stub& stub, const std::string& id,
                       const std::string& token = "");
// Polls until every job is in a terminal state or `timeout` passes; returns the last view.
std::vector<v1::Job> WaitTerminal(v1::CalibrationService::Stub& stub,
                                  const std::vector<std::string>& ids,
                                  std::chrono::milliseconds timeout, const std::string& token = "");
// Polls `pred` every 20 ms for up to `timeout`.
bool Eventually(const std::function<bool()>& pred, std::chrono::milliseconds timeout);

}  // namespace bpmcal::itest
