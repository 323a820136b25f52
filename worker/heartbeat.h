// Heartbeats for the leases a worker holds, from one background thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "bpmcal/v1/service.grpc.pb.h"

namespace bpmcal::worker {

// What the heartbeat thread learnt about one lease, and the progress it reports. Shared
// between the job thread (writes progress, reads flags) and the heartbeat thread.
struct LeaseState {
  explicit LeaseState(std::string id) : lease_id(std::move(id)) {}
  const std::string lease_id;
  std::atomic<bool> cancel{false};   // HeartbeatResponse.cancel: stop, FailJob non-retryable
  std::atomic<bool> invalid{false};  // lease expired/superseded (lease_valid=false, NOT_FOUND)
  std::mutex mu;
  v1::JobProgress progress;  // guarded by mu
  void SetProgress(const v1::JobProgress& p) {
    std::lock_guard<std::mutex> lock(mu);
    progress = p;
  }
};

// Sends Heartbeat(worker_id, lease_id, progress) for every tracked lease every `interval`,
// from its own thread, starting one interval after construction. An RPC error is logged and
// the next tick tries again (the lease may survive a short coordinator outage). `stub` is
// borrowed and must outlive this object. Track/Untrack are thread-safe. The destructor stops
// and joins the thread (at most one RPC deadline, = max(interval, 1 s), later).
class Heartbeater {
 public:
  Heartbeater(v1::WorkerService::StubInterface* stub, std::string worker_id, std::string token,
              std::chrono::milliseconds interval);
  ~Heartbeater();
  Heartbeater(const Heartbeater&) = delete;
  Heartbeater& operator=(const Heartbeater&) = delete;

  std::shared_ptr<LeaseState> Track(const std::string& lease_id);
  void Untrack(const std::string& lease_id);

 private:
  void Loop();
  void Beat(LeaseState& lease);

  v1::WorkerService::StubInterface* const stub_;
  const std::string worker_id_;
  const std::string token_;
  const std::chrono::milliseconds interval_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;                                          // guarded by mu_
  std::map<std::string, std::shared_ptr<LeaseState>> leases_;  // guarded by mu_
  std::thread thread_;
};

}  // namespace bpmcal::worker
