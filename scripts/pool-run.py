#!/usr/bin/env python3
"""One host, one coordinator, N workers: runs a calibration campaign over a worker pool and
measures it (issue 14). Workers are `bpmcal-worker --backend B --device D`, one per GPU by
default (devices assigned round-robin, so --workers 2 --devices 0 puts two workers on one GPU;
with --backend cpu the devices are ignored). Optionally kills one worker with SIGKILL once
--kill-after results are stored and it holds a lease, and checks that every job is recorded exactly once.

    scripts/pool-run.py --build build --workers 4 --backend cuda --devices 0,1,2,3 \\
        --campaign examples/demo/campaign.json --max-evaluations 24 --kill-after 10 --out out/pool4

Prints, and writes to OUT/pool.json: workers, wall time of the campaign, succeeded jobs,
jobs/s, particle-steps/s (sum over jobs of steps x particles, over the campaign's wall time),
the coordinator's CPU seconds, the database commit latency (mean and the bucket holding the 99th
percentile, from its Prometheus histogram), jobs that ran more than once (lease expired after
the kill) and the best parameters as 17 significant digits (the bits, to compare with a run of
another pool size). Exit 0 when the campaign succeeded and every job has exactly one result.
Standard library only (python3 with sqlite3); runs on the GPU machines' image too.
"""
import argparse
import json
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(predicate, timeout_s, what):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.1)
    sys.exit(f"pool-run: timed out waiting for {what}")


def db_query(db, sql):
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=30)
    try:
        return con.execute(sql).fetchall()
    finally:
        con.close()


def proc_cpu_seconds(pid):
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime


def histogram(metrics_text, name):
    buckets, total, count = [], 0.0, 0.0
    for line in metrics_text.splitlines():
        if line.startswith(name + "_bucket{"):
            le = line.split('le="', 1)[1].split('"', 1)[0]
            buckets.append((float("inf") if le == "+Inf" else float(le), float(line.split()[-1])))
        elif line.startswith(name + "_sum"):
            total = float(line.split()[-1])
        elif line.startswith(name + "_count"):
            count = float(line.split()[-1])
    p99 = next((le for le, c in buckets if count and c >= 0.99 * count), None)
    return {"count": count, "mean_s": total / count if count else None, "p99_bucket_le_s": p99}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build", help="build tree (server/, worker/, client/)")
    ap.add_argument("--bin", help="folder holding the three binaries instead (a device pack's bin/)")
    ap.add_argument("--workers", type=int, required=True)
    ap.add_argument("--backend", default="cpu", choices=["cpu", "cuda"])
    ap.add_argument("--devices", default="0", help="comma-separated GPU ordinals")
    ap.add_argument("--threads", type=int, default=1, help="CPU worker threads per job")
    ap.add_argument("--max-batch", type=int, default=0, help="worker --max-batch (0: its default)")
    ap.add_argument("--campaign", default="examples/demo/campaign.json")
    ap.add_argument("--max-evaluations", type=int, default=0, help="override stop.max_evaluations")
    ap.add_argument("--kill-after", type=int, default=0,
                    help="SIGKILL worker 1 once this many results are stored and it holds a job")
    ap.add_argument("--out", required=True)
    ap.add_argument("--timeout-s", type=float, default=3600)
    a = ap.parse_args()

    def binary(rel):
        return str(Path(a.bin) / Path(rel).name) if a.bin else str(Path(a.build) / rel)

    coordinator, worker, cli = (binary("server/bpmcal-coordinator"), binary("worker/bpmcal-worker"),
                                binary("client/bpmcal"))
    out = Path(a.out)
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    out = out.resolve()
    src = Path(a.campaign).resolve()
    campaign = json.loads(src.read_text())
    if a.max_evaluations:
        campaign.setdefault("stop", {})["max_evaluations"] = a.max_evaluations
    if (src.parent / "data").is_dir():  # experiment sources are relative to the campaign file
        shutil.copytree(src.parent / "data", out / "data")
    (out / "campaign.json").write_text(json.dumps(campaign, indent=1))

    procs = []
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    db = out / "bpmcal.db"
    metrics_port = free_port()
    coord = subprocess.Popen(
        [coordinator, "--db", str(db), "--listen", "127.0.0.1:0", "--port-file", str(out / "port"),
         "--metrics-listen", f"127.0.0.1:{metrics_port}"],
        stdout=open(out / "coordinator.log", "w"), stderr=subprocess.STDOUT, env=env)
    procs.append(coord)
    try:
        wait_for(lambda: (out / "port").exists() and (out / "port").read_text().strip(), 60,
                 "the coordinator's port file")
        server = "127.0.0.1:" + (out / "port").read_text().split()[0]
        env["BPMCAL_SERVER"] = server
        devices = [d for d in a.devices.split(",") if d != ""]
        workers = []
        for k in range(a.workers):
            cmd = [worker, "--id", f"pool-w{k + 1}", "--backend", a.backend, "--poll-ms", "200",
                   "--threads", str(a.threads)]
            if a.backend == "cuda":
                cmd += ["--device", devices[k % len(devices)]]
            if a.max_batch:
                cmd += ["--max-batch", str(a.max_batch)]
            w = subprocess.Popen(cmd, stdout=open(out / f"worker-{k + 1}.log", "w"),
                                 stderr=subprocess.STDOUT, env=env)
            workers.append(w)
            procs.append(w)

        killed = {}
        start = time.monotonic()
        submit = subprocess.Popen([cli, "campaign", "submit", str(out / "campaign.json"), "--wait"],
                                  stdout=open(out / "submit.log", "w"), stderr=subprocess.STDOUT,
                                  env=env)

        def killer():
            while submit.poll() is None and a.kill_after:
                try:
                    done = db_query(db, "SELECT count(*) FROM results")[0][0]
                    held = db_query(db, "SELECT id FROM jobs WHERE state = 2 AND lease_owner = 'pool-w1'")
                except sqlite3.Error:  # not created yet, or busy: look again
                    done, held = 0, []
                if done >= a.kill_after and held:  # mid-job: its leases must expire and move
                    workers[0].send_signal(signal.SIGKILL)
                    killed.update(at_results=done, held=[r[0] for r in held])
                    return
                time.sleep(0.2)

        threading.Thread(target=killer, daemon=True).start()
        rc = submit.wait(timeout=a.timeout_s)
        wall = time.monotonic() - start
        coordinator_cpu = proc_cpu_seconds(coord.pid)
        metrics = urllib.request.urlopen(f"http://127.0.0.1:{metrics_port}/metrics", timeout=30).read().decode()

        ids = [r[0] for r in db_query(db, "SELECT id FROM jobs WHERE state = 3 ORDER BY seq")]
        results_per_job = db_query(db, "SELECT count(*) FROM jobs j LEFT JOIN results r ON r.job_id = j.id "
                                       "WHERE j.state = 3 GROUP BY j.id HAVING count(r.job_id) != 1")
        reruns = db_query(db, "SELECT id, attempts FROM jobs WHERE attempts > 1 ORDER BY seq")
        steps = dict(db_query(db, "SELECT job_id, steps FROM results"))
        particle_steps = 0
        for job in ids:  # particles of each job's bead, from its summary
            d = out / "fetch" / job
            subprocess.run([cli, "fetch", job, "--out", str(d)], check=True, env=env,
                           stdout=subprocess.DEVNULL)
            summary = json.loads((d / "summary.json").read_text())
            particle_steps += steps[job] * int(summary["structure"]["particles"])
        listing = json.loads(subprocess.run([cli, "campaign", "list", "--json"], check=True, env=env,
                                            capture_output=True, text=True).stdout)
        cid = listing["campaigns"][-1]["id"]
        best = json.loads(subprocess.run([cli, "campaign", "best", cid, "--json"], check=True,
                                         env=env, capture_output=True, text=True).stdout)
        report = {
            "workers": a.workers, "backend": a.backend, "devices": devices,
            "campaign_exit": rc, "campaign": cid, "wall_s": round(wall, 3),
            "jobs_succeeded": len(ids), "jobs_per_s": len(ids) / wall,
            "particle_steps_per_s": particle_steps / wall,
            "coordinator_cpu_s": coordinator_cpu,
            "db_commit": histogram(metrics, "bpmcal_db_commit_seconds"),
            "jobs_without_exactly_one_result": len(results_per_job),
            "killed": killed, "jobs_run_more_than_once": reruns,
            "best_objective": best.get("bestObjective"),
            "best": {p["name"]: f"{p['value']:.17g}" for p in best.get("best", [])},
        }
        (out / "pool.json").write_text(json.dumps(report, indent=1))
        print(json.dumps(report, indent=1))
        ok = rc == 0 and not results_per_job and (not a.kill_after or killed)
        return 0 if ok else 1
    finally:
        for p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


if __name__ == "__main__":
    sys.exit(main())
