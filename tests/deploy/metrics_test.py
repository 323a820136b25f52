"""Prometheus metrics of a real coordinator and worker, scraped over HTTP and parsed with
Debian's python3-prometheus-client, after known events:
  1. 3 jobs submitted, no worker: queue depth queued=3, submitted=3, started=0, 0 workers.
  2. a worker runs them: queued=0, leased=0, started=3, finished{succeeded}=3, 3 dispatch
     latencies observed, DB commits observed, 1 worker alive; the worker reports 3 successful
     runs, steps = the sum of the jobs' steps, busy time > 0, GPU memory 0 (CPU backend).
  3. a worker holding a job (stalled by the test-only fault flag) is killed with SIGKILL: the
     lease expires, leases_expired=1, requeued=1.
  4. any path but /metrics is 404, a POST is 405.
Usage: metrics_test.py COORDINATOR WORKER CLI SPEC
"""
import sys

import service_ops as ops


def main():
    ops.skip_without_prometheus_client()
    coordinator, worker, cli, spec = sys.argv[1:5]
    # 5 s leases: heartbeats (every 1.25 s) stay well inside them on a loaded machine, so no
    # lease expires by accident, and step 3 waits only ~5 s for the deliberate one.
    c = ops.Cluster(coordinator, worker, cli, lease_seconds=5)
    try:
        # 1.
        jobs = [c.submit(spec, f"metrics-{i}") for i in range(3)]
        m = ops.scrape(c.metrics_port)
        assert ops.value(m, "bpmcal_jobs", state="queued") == 3, m
        assert ops.value(m, "bpmcal_jobs", state="leased") == 0
        assert ops.value(m, "bpmcal_jobs_submitted_total") == 3
        assert ops.value(m, "bpmcal_jobs_started_total") == 0
        assert ops.value(m, "bpmcal_workers_alive") == 0
        assert ops.value(m, "bpmcal_dispatch_latency_seconds_count") == 0
        commits_before = ops.value(m, "bpmcal_db_commit_seconds_count")
        assert commits_before >= 3, "each submission is committed before it is answered"

        # 2.
        w1, w1_port = c.start_worker("w1")
        ops.wait_for("3 jobs SUCCEEDED", lambda: all(c.state(j) == "SUCCEEDED" for j in jobs))
        m = ops.scrape(c.metrics_port)
        assert ops.value(m, "bpmcal_jobs", state="queued") == 0
        assert ops.value(m, "bpmcal_jobs", state="leased") == 0
        assert ops.value(m, "bpmcal_jobs_started_total") == 3
        assert ops.value(m, "bpmcal_jobs_finished_total", state="succeeded") == 3
        assert ops.value(m, "bpmcal_jobs_finished_total", state="failed") == 0
        assert ops.value(m, "bpmcal_dispatch_latency_seconds_count") == 3
        assert ops.value(m, "bpmcal_dispatch_latency_seconds_bucket", le="+Inf") == 3
        assert ops.value(m, "bpmcal_db_commit_seconds_count") > commits_before
        # Alive = heard from within one lease: wait on it rather than sample it once.
        ops.wait_for("1 worker alive", lambda: ops.value(
            ops.scrape(c.metrics_port), "bpmcal_workers_alive") == 1)
        assert ops.value(m, "bpmcal_leases_expired_total") == 0

        steps = 0
        for j in jobs:
            progress = c.job(j).get("progress", {})
            steps += int(progress.get("steps", 0))
        wm = ops.scrape(w1_port)
        assert ops.value(wm, "bpmcal_worker_runs_total", outcome="succeeded") == 3, wm
        assert ops.value(wm, "bpmcal_worker_runs_total", outcome="failed") == 0
        assert ops.value(wm, "bpmcal_worker_reports_completed_total") == 3
        worker_steps = ops.value(wm, "bpmcal_worker_steps_total")
        assert worker_steps > 0
        if steps:  # the job's last progress report carries the final step count
            assert worker_steps >= steps, (worker_steps, steps)
        assert ops.value(wm, "bpmcal_worker_busy_seconds_total") > 0
        assert ops.value(wm, "bpmcal_worker_steps_per_second") > 0
        assert ops.value(wm, "bpmcal_worker_busy") == 0
        assert ops.value(wm, "bpmcal_worker_gpu_memory_bytes") == 0
        assert ops.value(wm, "bpmcal_worker_threads") == 1

        # 3.
        w1.terminate()
        assert w1.wait(timeout=ops.DEADLINE_S) == 0
        w2, _ = c.start_worker("w2", "--fault-stall-on-job-name", "stall")
        stalled = c.submit(spec, "stall")
        ops.wait_for("stall job LEASED", lambda: c.state(stalled) == "LEASED")
        w2.kill()
        w2.wait()
        ops.wait_for("lease expiry counted", lambda: ops.value(
            ops.scrape(c.metrics_port), "bpmcal_leases_expired_total") == 1)
        m = ops.scrape(c.metrics_port)
        assert ops.value(m, "bpmcal_jobs_requeued_total") == 1
        assert ops.value(m, "bpmcal_jobs", state="queued") == 1
        assert ops.value(m, "bpmcal_jobs_started_total") == 4

        # 4.
        assert ops.http_status(c.metrics_port, "/") == 404
        assert ops.http_status(c.metrics_port, "/metrics", method="POST") == 405
        assert ops.http_status(c.metrics_port, "/metrics?x=1") == 200
    finally:
        c.close()
    print("PASS: coordinator and worker metrics match the events")
    return 0


if __name__ == "__main__":
    sys.exit(main())
