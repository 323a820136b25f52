#include "worker/heartbeat.h"

#include <algorithm>
#include <vector>

#include "common/net/connection.h"
#include "spdlog/spdlog.h"

namespace bpmcal::worker {

Heartbeater::Heartbeater(v1::WorkerService::StubInterface* stub, std::string worker_id,
                         std::string token, std::chrono::milliseconds interval)
    : stub_(stub),
      worker_id_(std::move(worker_id)),
      token_(std::move(token)),
      interval_(std::max(interval, std::chrono::milliseconds(20))),
      thread_([this] { Loop(); }) {}

Heartbeater::~Heartbeater() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

std::shared_ptr<LeaseState> Heartbeater::Track(const std::string& lease_id) {
  auto state = std::make_shared<LeaseState>(lease_id);
  std::lock_guard<std::mutex> lock(mu_);
  leases_[lease_id] = state;
  return state;
}

void Heartbeater::Untrack(const std::string& lease_id) {
  std::lock_guard<std::mutex> lock(mu_);
  leases_.erase(lease_id);
}

void Heartbeater::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    if (cv_.wait_for(lock, interval_, [this] { return stop_; })) break;
    std::vector<std::shared_ptr<LeaseState>> snapshot;
    for (auto& [id, state] : leases_) snapshot.push_back(state);
    lock.unlock();
    for (auto& state : snapshot) Beat(*state);
    lock.lock();
  }
}

void Heartbeater::Beat(LeaseState& lease) {
  v1::HeartbeatRequest request;
  request.set_worker_id(worker_id_);
  request.set_lease_id(lease.lease_id);
  {
    std::lock_guard<std::mutex> lock(lease.mu);
    *request.mutable_progress() = lease.progress;
  }
  v1::HeartbeatResponse response;
  grpc::ClientContext context;
  net::PrepareContext(&context, token_, std::max(interval_, std::chrono::milliseconds(1000)));
  const grpc::Status status = stub_->Heartbeat(&context, request, &response);
  if (status.ok()) {
    if (response.cancel() && !lease.cancel.exchange(true)) {
      spdlog::info("event=cancel_requested lease={}", lease.lease_id);
    }
    if (!response.lease_valid() && !lease.invalid.exchange(true)) {
      spdlog::warn("event=lease_invalid lease={} reason=\"heartbeat says lease not valid\"",
                   lease.lease_id);
    }
  } else if (status.error_code() == grpc::StatusCode::NOT_FOUND) {
    if (!lease.invalid.exchange(true)) {
      spdlog::warn("event=lease_invalid lease={} reason=\"{}\"", lease.lease_id,
                   status.error_message());
    }
  } else {
    spdlog::warn("event=heartbeat_failed lease={} code={} error=\"{}\"", lease.lease_id,
                 static_cast<int>(status.error_code()), status.error_message());
  }
}

}  // namespace bpmcal::worker
