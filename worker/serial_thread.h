// One background thread that runs posted tasks one after the other, in the order posted. The
// worker reports the members of a batch on one (worker.cc): a member's uploads and CompleteJob
// or FailJob (with their retries, up to the report budget) run there while the runner thread
// goes on stepping the batch's other members.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>

namespace bpmcal::worker {

class SerialThread {
 public:
  SerialThread();
  // Runs every task already posted, then joins the thread (blocks until the last has run).
  ~SerialThread();
  SerialThread(const SerialThread&) = delete;
  SerialThread& operator=(const SerialThread&) = delete;

  // Queues `task` to run after the ones posted before it. Thread-safe. A task should not
  // throw; one that does is logged (event=task_threw) and the next runs (no exception leaves
  // the thread). May throw std::bad_alloc (the queue could not grow).
  void Post(std::function<void()> task);

 private:
  void Loop();

  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> tasks_;  // guarded by mu_
  bool stop_ = false;                        // guarded by mu_; set by the destructor
  std::thread thread_;                       // last: starts once the members above exist
};

}  // namespace bpmcal::worker
