#include "server/metrics/coordinator_metrics.h"

#include "common/metrics/metrics.h"

namespace bpmcal::server {

std::string RenderCoordinatorMetrics(JobQueue& queue, SqliteStore& store) {
  const QueueStats q = queue.GetStats();
  const SqliteStore::WriteStats w = store.GetWriteStats();
  metrics::TextWriter out;
  out.Family("bpmcal_jobs", "gauge", "Live jobs in the queue, by state");
  out.Sample("bpmcal_jobs", static_cast<double>(q.queued), {{"state", "queued"}});
  out.Sample("bpmcal_jobs", static_cast<double>(q.leased), {{"state", "leased"}});
  out.Counter("bpmcal_jobs_submitted_total", "New jobs accepted since start",
              static_cast<double>(q.submitted));
  out.Counter("bpmcal_jobs_started_total", "Leases granted to workers since start",
              static_cast<double>(q.started));
  out.Family("bpmcal_jobs_finished_total", "counter", "Jobs that ended since start, by state");
  out.Sample("bpmcal_jobs_finished_total", static_cast<double>(q.succeeded),
             {{"state", "succeeded"}});
  out.Sample("bpmcal_jobs_finished_total", static_cast<double>(q.failed), {{"state", "failed"}});
  out.Sample("bpmcal_jobs_finished_total", static_cast<double>(q.cancelled),
             {{"state", "cancelled"}});
  out.Counter("bpmcal_jobs_requeued_total",
              "Attempts handed back to the queue (retryable failure or lease expiry)",
              static_cast<double>(q.requeued));
  out.Counter("bpmcal_leases_expired_total", "Leases that expired without a report",
              static_cast<double>(q.leases_expired));
  out.Gauge("bpmcal_workers_alive", "Workers heard from within one lease period",
            static_cast<double>(q.workers_alive));
  out.Gauge("bpmcal_workers_known", "Workers registered now or before a restart",
            static_cast<double>(q.workers_known));
  out.Family("bpmcal_dispatch_latency_seconds", "histogram",
             "Time from a job becoming QUEUED to its lease");
  out.HistogramSamples("bpmcal_dispatch_latency_seconds", q.dispatch_seconds);
  out.Family("bpmcal_db_commit_seconds", "histogram",
             "SQLite write group, BEGIN to the end of COMMIT (fsync included)");
  out.HistogramSamples("bpmcal_db_commit_seconds", store.CommitLatency());
  out.Counter("bpmcal_db_write_batches_total", "Write batches applied",
              static_cast<double>(w.batches));
  out.Counter("bpmcal_db_checkpoints_total", "Background WAL checkpoints completed",
              static_cast<double>(w.checkpoints));
  return out.text();
}

}  // namespace bpmcal::server
