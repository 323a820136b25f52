// The coordinator's Prometheus metrics (docs/service.md "Metrics"), rendered from the queue's
// and the store's own statistics at scrape time.
#pragma once

#include <string>

#include "server/queue/job_queue.h"
#include "server/store/sqlite_store.h"

namespace bpmcal::server {

// The exposition text (format 0.0.4) for one scrape. `queue` and `store` must be alive for
// the call; thread-safe (both take their own locks).
std::string RenderCoordinatorMetrics(JobQueue& queue, SqliteStore& store);

}  // namespace bpmcal::server
