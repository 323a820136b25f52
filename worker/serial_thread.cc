#include "worker/serial_thread.h"

#include <exception>
#include <utility>

#include "spdlog/spdlog.h"

namespace bpmcal::worker {

SerialThread::SerialThread() : thread_([this] { Loop(); }) {}

SerialThread::~SerialThread() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void SerialThread::Post(std::function<void()> task) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    tasks_.push_back(std::move(task));
  }
  cv_.notify_all();
}

void SerialThread::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || !tasks_.empty(); });
    if (tasks_.empty()) return;  // stop_ and nothing left
    std::function<void()> task = std::move(tasks_.front());
    tasks_.pop_front();
    lock.unlock();
    try {
      task();
    } catch (const std::exception& e) {
      spdlog::error("event=task_threw error=\"{}\"", e.what());
    } catch (...) {
      spdlog::error("event=task_threw error=\"unknown exception\"");
    }
    task = nullptr;  // its captures are released before the lock is taken again
    lock.lock();
  }
}

}  // namespace bpmcal::worker
