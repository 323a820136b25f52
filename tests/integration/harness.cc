#include "tests/integration/harness.h"

#include <fcntl.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "google/protobuf/util/json_util.h"

extern char** environ;

namespace bpmcal::itest {
namespace {

using std::chrono::milliseconds;

// fork + exec with stdout -> out_path and stderr -> err_path. Everything the child needs is
// prepared before fork(): between fork and exec only async-signal-safe calls are allowed in a
// multi-threaded parent (gRPC has threads).
pid_t Spawn(const std::string& binary, const std::vector<std::string>& args,
            const std::string& out_path, const std::string& err_path,
            const std::vector<std::string>& extra_env) {
  std::vector<std::string> argv_s = {binary};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_s;
  for (char** e = environ; *e != nullptr; ++e) env_s.push_back(*e);
  env_s.insert(env_s.end(), extra_env.begin(), extra_env.end());
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);
  const int out_fd = open(out_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  const int err_fd = err_path == out_path
                         ? out_fd
                         : open(err_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before prctl
    dup2(out_fd, STDOUT_FILENO);
    dup2(err_fd, STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    execve(binary.c_str(), argv.data(), envp.data());
    _exit(127);
  }
  close(out_fd);
  if (err_fd != out_fd) close(err_fd);
  return pid;
}

int DecodeStatus(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace

Process::Process(const std::string& binary, const std::vector<std::string>& args,
                 const std::string& log_path, const std::vector<std::string>& extra_env)
    : log_path_(log_path) {
  pid_ = Spawn(binary, args, log_path, log_path, extra_env);
}

Process::~Process() {
  if (Running()) {
    kill(pid_, SIGKILL);
    Wait(milliseconds(5000));
  }
}

void Process::Signal(int signal_number) {
  if (!reaped_ && pid_ > 0) kill(pid_, signal_number);
}

bool Process::Running() {
  if (reaped_ || pid_ <= 0) return false;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    reaped_ = true;
    exit_code_ = DecodeStatus(status);
    return false;
  }
  return r == 0;
}

int Process::Wait(milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (Running()) {
    if (std::chrono::steady_clock::now() >= end) return -1;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return exit_code_;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void ReadJsonInto(const std::string& path, google::protobuf::Message* message) {
  const std::string text = ReadFile(path);
  const auto status = google::protobuf::util::JsonStringToMessage(text, message);
  if (text.empty() || !status.ok()) {
    ADD_FAILURE() << path << ": " << (text.empty() ? "missing or empty" : status.ToString());
  }
}

Coordinator::Coordinator(const std::string& db, const std::string& dir,
                         std::vector<std::string> flags, int port)
    : port_file_(absl::StrCat(dir, "/coordinator-",
                              std::chrono::steady_clock::now().time_since_epoch().count(),
                              ".port")) {
  std::vector<std::string> args = {
      "--db", db, "--listen", absl::StrCat("127.0.0.1:", port), "--port-file", port_file_};
  args.insert(args.end(), flags.begin(), flags.end());
  process_ = std::make_unique<Process>(BPMCAL_COORDINATOR_BIN, args, dir + "/coordinator.log");
}

bool Coordinator::WaitReady(std::string* why) {
  const bool ok = Eventually(
      [&] {
        const std::string text = ReadFile(port_file_);
        if (text.empty() || text.back() != '\n') return false;
        return absl::SimpleAtoi(absl::StripAsciiWhitespace(text), &port_) && port_ > 0;
      },
      milliseconds(15000));
  if (!ok && why != nullptr) {
    *why = absl::StrCat("coordinator not ready; log:\n", ReadFile(process_->log_path()));
  }
  return ok;
}

std::unique_ptr<Process> StartWorker(const std::string& address, const std::string& dir,
                                     const std::string& id, std::vector<std::string> flags) {
  std::vector<std::string> args = {"--server",  address,     "--id",
                                   id,          "--poll-ms", "300",
                                   "--threads", "1",         "--report-retry-seconds",
                                   "30"};
  args.insert(args.end(), flags.begin(), flags.end());
  std::string file_id = id;  // ids may hold characters a file name cannot (tests of bad ids)
  std::replace(file_id.begin(), file_id.end(), '/', '_');
  return std::make_unique<Process>(BPMCAL_WORKER_BIN, args,
                                   absl::StrCat(dir, "/worker-", file_id, ".log"));
}

int RunCli(const std::vector<std::string>& args, const std::string& dir, std::string* out,
           std::string* err, std::chrono::seconds timeout) {
  static int counter = 0;
  const std::string base = absl::StrCat(dir, "/cli-", ++counter);
  std::filesystem::remove(base + ".out");
  std::filesystem::remove(base + ".err");
  const pid_t pid = Spawn(BPMCAL_CLI_BIN, args, base + ".out", base + ".err", {});
  const auto end = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  int code = -1;
  for (;;) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      code = DecodeStatus(status);
      break;
    }
    if (std::chrono::steady_clock::now() >= end) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(milliseconds(20));
  }
  if (out != nullptr) *out = ReadFile(base + ".out");
  if (err != nullptr) *err = ReadFile(base + ".err");
  return code;
}

namespace {

template <typename T, typename Read>
absl::StatusOr<T> QueryOne(const std::string& db, const std::string& sql, Read read) {
  sqlite3* conn = nullptr;
  if (sqlite3_open_v2(db.c_str(), &conn, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    std::string msg = conn ? sqlite3_errmsg(conn) : "out of memory";
    sqlite3_close(conn);
    return absl::UnavailableError(absl::StrCat("open ", db, ": ", msg));
  }
  sqlite3_busy_timeout(conn, 5000);
  sqlite3_stmt* stmt = nullptr;
  absl::StatusOr<T> result = absl::InternalError("no row");
  if (sqlite3_prepare_v2(conn, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
    result = absl::InvalidArgumentError(absl::StrCat(sql, ": ", sqlite3_errmsg(conn)));
  } else if (sqlite3_step(stmt) == SQLITE_ROW) {
    result = read(stmt);
  } else {
    result = absl::InternalError(absl::StrCat(sql, ": ", sqlite3_errmsg(conn)));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(conn);
  return result;
}

}  // namespace

absl::StatusOr<int64_t> QueryInt(const std::string& db, const std::string& sql) {
  return QueryOne<int64_t>(db, sql, [](sqlite3_stmt* s) { return sqlite3_column_int64(s, 0); });
}

absl::StatusOr<std::string> QueryText(const std::string& db, const std::string& sql) {
  return QueryOne<std::string>(db, sql, [](sqlite3_stmt* s) {
    const unsigned char* t = sqlite3_column_text(s, 0);
    return std::string(t != nullptr ? reinterpret_cast<const char*>(t) : "");
  });
}

v1::SimulationSpec TinySpec(const std::string& name, int steps) {
  v1::SimulationSpec spec;
  v1::Scene* scene = spec.mutable_scene();
  v1::Material* m = scene->add_materials();
  m->set_name("test");
  m->set_youngs_modulus_pa(1e7);
  m->set_poisson_ratio(0.2);
  m->set_density_kg_m3(1000);
  scene->mutable_particle_contact()->set_restitution(0.5);
  scene->mutable_particle_contact()->set_sliding_friction(0.3);
  scene->mutable_wall_contact()->set_restitution(0.5);
  for (int k = 0; k < 2; ++k) {
    v1::Particle* p = scene->add_particles();
    p->set_radius_m(1e-3);
    p->mutable_position_m()->set_x(k == 0 ? -1.05e-3 : 1.05e-3);
    p->mutable_velocity_m_s()->set_x(k == 0 ? 0.1 : -0.1);
  }
  v1::Scenario* sc = spec.mutable_scenario();
  sc->set_name(name);
  sc->set_time_step_s(1e-6);
  sc->mutable_dynamic()->set_end_time_s(steps * 1e-6);
  sc->mutable_dynamic()->add_output_times_s(steps * 1e-6);
  // Progress (and cancellation polls) every 1000 steps.
  sc->mutable_outputs()->set_progress_interval_steps(1000);
  return spec;
}

Clients::Clients(const std::string& address) {
  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  calibration = v1::CalibrationService::NewStub(channel);
  worker = v1::WorkerService::NewStub(channel);
}

void Authorize(grpc::ClientContext* context, const std::string& token, milliseconds timeout) {
  if (!token.empty()) context->AddMetadata("authorization", "Bearer " + token);
  context->set_deadline(std::chrono::system_clock::now() + timeout);
}

std::string Submit(v1::CalibrationService::Stub& stub, const v1::SimulationSpec& spec,
                   const std::string& name, const std::string& token) {
  v1::SubmitSimulationRequest req;
  *req.mutable_spec() = spec;
  req.set_name(name);
  v1::SubmitSimulationResponse resp;
  grpc::ClientContext ctx;
  Authorize(&ctx, token);
  grpc::Status s = stub.SubmitSimulation(&ctx, req, &resp);
  if (!s.ok()) {
    ADD_FAILURE() << "SubmitSimulation(" << name << "): " << s.error_message();
    return "";
  }
  return resp.job().id();
}

v1::Job GetJob(v1::CalibrationService::Stub& stub, const std::string& id,
               const std::string& token) {
  v1::GetJobRequest req;
  req.set_id(id);
  v1::GetJobResponse resp;
  grpc::ClientContext ctx;
  Authorize(&ctx, token);
  if (!stub.GetJob(&ctx, req, &resp).ok()) return v1::Job();
  return resp.job();
}

grpc::Status CancelJob(v1::CalibrationService::Stub& stub, const std::string& id,
                       const std::string& token) {
  v1::CancelJobRequest req;
  req.set_id(id);
  v1::CancelJobResponse resp;
  grpc::ClientContext ctx;
  Authorize(&ctx, token);
  return stub.CancelJob(&ctx, req, &resp);
}

std::vector<v1::Job> WaitTerminal(v1::CalibrationService::Stub& stub,
                                  const std::vector<std::string>& ids, milliseconds timeout,
                                  const std::string& token) {
  std::vector<v1::Job> jobs(ids.size());
  Eventually(
      [&] {
        bool all = true;
        for (size_t i = 0; i < ids.size(); ++i) {
          const v1::JobState s = jobs[i].state();
          if (s == v1::JOB_STATE_SUCCEEDED || s == v1::JOB_STATE_FAILED ||
              s == v1::JOB_STATE_CANCELLED) {
            continue;
          }
          jobs[i] = GetJob(stub, ids[i], token);
          const v1::JobState t = jobs[i].state();
          all &= (t == v1::JOB_STATE_SUCCEEDED || t == v1::JOB_STATE_FAILED ||
                  t == v1::JOB_STATE_CANCELLED);
        }
        return all;
      },
      timeout);
  return jobs;
}

bool Eventually(const std::function<bool()>& pred, milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (pred()) return true;
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(milliseconds(20));
  }
}

}  // namespace bpmcal::itest
