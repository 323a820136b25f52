"""Online backup and retention of the coordinator's database, on real processes.
  Backup (while a job is running and heartbeating, i.e. the coordinator is writing, and
  while a second worker runs more jobs):
    - exit 0; the copy passes PRAGMA integrity_check, is one self-contained file
      (journal_mode delete), holds exactly the jobs submitted before the backup, and every
      result in it has all its curve points (results and curve rows are one commit);
    - a second backup to the same file is refused (exit 1) and leaves it unchanged;
    - a coordinator starts on the copy and lists those jobs.
  Prune --retain-days 30 (while a coordinator serves the database):
    - --dry-run reports what would go and deletes nothing;
    - finished jobs older than 30 days go with their results, curve points and events;
      recent finished jobs and an old QUEUED job stay; an old artifact no live job names
      goes, an old one a QUEUED job names, an old one a kept job links as a file
      (job_artifacts) and a recent one stay; an old job's file links go with it; no orphan
      rows remain.
Usage: backup_prune_test.py COORDINATOR WORKER CLI SPEC
"""
import os
import re
import sqlite3
import subprocess
import sys
import time

import service_ops as ops

DAY_MS = 86400000


def run(argv, expect):
    r = subprocess.run(argv, capture_output=True, text=True, timeout=ops.DEADLINE_S)
    assert r.returncode == expect, f"{argv}: exit {r.returncode}, wanted {expect}: {r.stderr}"
    return r.stdout


def rows(db, sql, *args):
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        return con.execute(sql, args).fetchall()
    finally:
        con.close()


def check_backup(copy, submitted_before, submitted_after):
    assert rows(copy, "PRAGMA integrity_check") == [("ok",)]
    assert rows(copy, "PRAGMA journal_mode") == [("delete",)]
    n = rows(copy, "SELECT COUNT(*) FROM jobs")[0][0]
    assert submitted_before <= n <= submitted_after, (n, submitted_before, submitted_after)
    for job_id, in rows(copy, "SELECT job_id FROM results"):
        points = rows(copy, "SELECT COUNT(*) FROM curve_points WHERE job_id = ?", job_id)[0][0]
        assert points > 0, f"{job_id}: result without its curve in the copy"
    return n


def main():
    coordinator, worker, cli, spec = sys.argv[1:5]
    c = ops.Cluster(coordinator, worker, cli, lease_seconds=5)
    try:
        # ---- backup while the coordinator writes ----
        c.start_worker("a", "--fault-stall-on-job-name", "stall")
        stalled = c.submit(spec, "stall")
        ops.wait_for("stall job LEASED", lambda: c.state(stalled) == "LEASED")
        c.start_worker("b", "--fault-stall-on-job-name", "stall")
        jobs = [c.submit(spec, f"backup-{i}") for i in range(5)]
        copy1 = os.path.join(c.dir, "backup1.db")
        out = run([coordinator, "backup", "--db", c.db, "--out", copy1], 0)
        assert "integrity ok" in out, out
        n1 = check_backup(copy1, 6, 6)
        assert re.search(rf"jobs={n1}\b", out), out
        ops.wait_for("5 jobs SUCCEEDED", lambda: all(c.state(j) == "SUCCEEDED" for j in jobs))
        assert c.state(stalled) == "LEASED"  # still heartbeating: the DB is being written
        copy2 = os.path.join(c.dir, "backup2.db")
        run([coordinator, "backup", "--db", c.db, "--out", copy2], 0)
        check_backup(copy2, 6, 6)
        assert rows(copy2, "SELECT COUNT(*) FROM results")[0][0] == 5
        live_points = rows(c.db, "SELECT COUNT(*) FROM curve_points")[0][0]
        assert rows(copy2, "SELECT COUNT(*) FROM curve_points")[0][0] == live_points
        before = open(copy2, "rb").read()
        run([coordinator, "backup", "--db", c.db, "--out", copy2], 1)
        assert open(copy2, "rb").read() == before, "a refused backup changed the file"
    finally:
        c.close()

    # A coordinator on the copy (a restore is: stop, copy the backup into place, start).
    db = copy2
    c3 = ClusterOn(coordinator, worker, cli, db)
    try:
        listed = c3.run_cli("jobs", "--json", "--limit", "100")
        assert len(set(re.findall(r'"job-\d+"', listed))) == 6, listed
    finally:
        c3.close()

    # ---- prune (on the restored copy; its stalled job was LEASED when copied) ----
    now = int(time.time() * 1000)
    con = sqlite3.connect(db)
    finished = [r[0] for r in con.execute("SELECT id FROM jobs WHERE state = 3 ORDER BY seq")]
    assert len(finished) == 5, finished
    old, recent = finished[:3], finished[3:]
    for j in old:
        con.execute("UPDATE jobs SET updated_ms = ? WHERE id = ?", (now - 40 * DAY_MS, j))
    # The stalled job was handed back at shutdown: QUEUED, and old, it must stay.
    con.execute("UPDATE jobs SET updated_ms = ? WHERE state = 1", (now - 40 * DAY_MS,))
    live = [r[0] for r in con.execute("SELECT id FROM jobs WHERE state IN (1, 2)")]
    assert len(live) == 1, live
    sha_keep, sha_drop, sha_new, sha_linked = "a" * 64, "b" * 64, "c" * 64, "d" * 64
    seq = con.execute("SELECT MAX(seq) + 1 FROM jobs").fetchone()[0]
    con.execute("INSERT INTO jobs (id, seq, spec, state, max_attempts, created_ms, updated_ms) "
                "VALUES (?, ?, ?, 1, 3, ?, ?)",
                (f"job-{seq:06d}", seq, b"\x0a\x40" + sha_keep.encode(), now, now))
    for sha, created in ((sha_keep, now - 40 * DAY_MS), (sha_drop, now - 40 * DAY_MS),
                         (sha_new, now), (sha_linked, now - 40 * DAY_MS)):
        con.execute("INSERT INTO artifacts (sha256, kind, size_bytes, bytes, created_ms) "
                    "VALUES (?, 'test', 1, x'00', ?)", (sha, created))
    # Job files (migrations/0008): an old job's link goes with the job; a recent job's link
    # keeps its artifact even though the artifact itself is old.
    for job, sha in ((old[0], sha_drop), (recent[0], sha_linked)):
        con.execute("INSERT INTO job_artifacts (job_id, lease_id, name, sha256, created_ms) "
                    "VALUES (?, ?, 'vtk/particles.pvd', ?, ?)", (job, job + "/l", sha, now))
    con.commit()
    q = ",".join("?" * len(old))
    expect_points = con.execute(f"SELECT COUNT(*) FROM curve_points WHERE job_id IN ({q})", old).fetchone()[0]
    expect_events = con.execute(f"SELECT COUNT(*) FROM events WHERE job_id IN ({q})", old).fetchone()[0]
    total_jobs = con.execute("SELECT COUNT(*) FROM jobs").fetchone()[0]
    con.close()
    assert expect_points > 0 and expect_events > 0
    want = (f"jobs=3 results=3 curve_points={expect_points} events={expect_events} "
            "artifacts=1 job_artifacts=1")

    c4 = ClusterOn(coordinator, worker, cli, db)  # prune while the coordinator serves
    try:
        out = run([coordinator, "prune", "--db", db, "--retain-days", "30", "--dry-run"], 0)
        assert f"would delete older than 30 days: {want}" in out, out
        assert rows(db, "SELECT COUNT(*) FROM jobs")[0][0] == total_jobs
        out = run([coordinator, "prune", "--db", db, "--retain-days", "30"], 0)
        assert f"deleted older than 30 days: {want}" in out, out
        run([coordinator, "prune", "--db", db, "--retain-days", "0"], 2)
        kept = {r[0] for r in rows(db, "SELECT id FROM jobs")}
        assert not kept & set(old), kept
        assert set(recent) <= kept and set(live) <= kept
        assert len(kept) == total_jobs - 3
        for table in ("results", "curve_points", "events", "job_artifacts"):
            orphans = rows(db, f"SELECT COUNT(*) FROM {table} WHERE job_id IS NOT NULL AND "
                               "job_id NOT IN (SELECT id FROM jobs)")[0][0]
            assert orphans == 0, f"{table}: {orphans} orphan rows"
        for j in recent:
            assert rows(db, "SELECT COUNT(*) FROM curve_points WHERE job_id = ?", j)[0][0] > 0
        shas = {r[0] for r in rows(db, "SELECT sha256 FROM artifacts")}
        assert shas == {sha_keep, sha_new, sha_linked}, shas
        assert rows(db, "SELECT job_id, sha256 FROM job_artifacts") == [(recent[0], sha_linked)]
        # The running coordinator still answers, and no longer knows a pruned job.
        assert c4.state(recent[0]) == "SUCCEEDED"
        r = subprocess.run([cli, "--server", c4.server, "job", old[0]], capture_output=True)
        assert r.returncode == 8, r
    finally:
        c4.close()
    print("PASS: online backups consistent; prune keeps live and recent rows only")
    return 0


class ClusterOn(ops.Cluster):
    """A coordinator on an existing database file."""

    def __init__(self, coordinator, worker, cli, db):
        self.coordinator, self.worker_bin, self.cli = coordinator, worker, cli
        self.dir = ops.scratch_dir()
        self.db = db
        self.procs = []
        self.log = os.path.join(self.dir, "coordinator.log")
        port_file = os.path.join(self.dir, "port")
        self._spawn([coordinator, "--db", db, "--listen", "127.0.0.1:0", "--port-file",
                     port_file], self.log)
        ops.wait_for("coordinator port file",
                     lambda: os.path.exists(port_file) and open(port_file).read().strip())
        self.server = "127.0.0.1:" + open(port_file).read().strip()


if __name__ == "__main__":
    sys.exit(main())
