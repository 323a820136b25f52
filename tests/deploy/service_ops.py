"""Helpers for the operations tests: start the coordinator and workers as real processes,
drive them with the bpmcal CLI, scrape and parse metrics with Debian's prometheus_client.
Every wait is on a state with a generous deadline; nothing depends on the machine's speed."""
import atexit
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

DEADLINE_S = 120


def scratch_dir():
    """A temporary folder removed when the test process exits (kept if BPMCAL_KEEP_TMP=1)."""
    d = tempfile.mkdtemp(prefix="bpmcal-ops-")
    if os.environ.get("BPMCAL_KEEP_TMP") != "1":
        atexit.register(shutil.rmtree, d, True)
    return d


def wait_for(what, predicate, deadline_s=DEADLINE_S):
    end = time.monotonic() + deadline_s
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)  # polling interval of a deadline wait, not a synchronisation


def log_port(log_path, pattern):
    """The port a process wrote in its log (pattern has one group)."""
    def find():
        try:
            m = re.search(pattern, open(log_path, errors="replace").read())
        except FileNotFoundError:
            return None
        return int(m.group(1)) if m else None
    return wait_for(f"{pattern} in {log_path}", find)


class Cluster:
    """A coordinator on loopback in a scratch folder; workers added on demand."""

    def __init__(self, coordinator, worker, cli, lease_seconds=5):
        self.coordinator, self.worker_bin, self.cli = coordinator, worker, cli
        self.dir = scratch_dir()
        self.db = os.path.join(self.dir, "bpmcal.db")
        self.procs = []
        self.log = os.path.join(self.dir, "coordinator.log")
        port_file = os.path.join(self.dir, "port")
        self.coord_proc = self._spawn(
            [coordinator, "--db", self.db, "--listen", "127.0.0.1:0", "--port-file", port_file,
             "--lease-seconds", str(lease_seconds), "--metrics-listen", "127.0.0.1:0"], self.log)
        wait_for("coordinator port file",
                 lambda: os.path.exists(port_file) and open(port_file).read().strip())
        self.server = "127.0.0.1:" + open(port_file).read().strip()
        self.metrics_port = log_port(self.log, r"event=metrics_serving url=http://\S+ port=(\d+)")

    def _spawn(self, argv, log):
        p = subprocess.Popen(argv, stdout=open(log, "ab"), stderr=subprocess.STDOUT)
        self.procs.append(p)
        return p

    def start_worker(self, name, *flags):
        log = os.path.join(self.dir, f"worker-{name}.log")
        p = self._spawn([self.worker_bin, "--server", self.server, "--id", f"test:{name}",
                         "--threads", "1", "--poll-ms", "200", "--drain-seconds", "1",
                         "--metrics-listen", "127.0.0.1:0",
                         *flags], log)
        port = log_port(log, r"event=metrics_listening address=\S+ port=(\d+)")
        return p, port

    def run_cli(self, *args):
        # Exit 6 = coordinator unreachable: the CLI's connect deadline is short, and on a
        # loaded machine (a parallel ctest) a healthy coordinator can miss it; retry.
        end = time.monotonic() + DEADLINE_S
        while True:
            r = subprocess.run([self.cli, "--server", self.server, *args], capture_output=True,
                               text=True, timeout=DEADLINE_S)
            if r.returncode != 6 or time.monotonic() > end:
                break
        if r.returncode != 0:
            raise AssertionError(f"bpmcal {' '.join(args)}: exit {r.returncode}: {r.stderr}")
        return r.stdout

    def submit(self, spec, name):
        out = self.run_cli("simulate", spec, "--no-wait", "--name", name)
        m = re.search(r"job-\d+", out)
        assert m, f"no job id in {out!r}"
        return m.group(0)

    def job(self, job_id):
        reply = json.loads(self.run_cli("job", job_id, "--json"))
        return reply.get("job", reply)

    def state(self, job_id):
        """QUEUED, LEASED, SUCCEEDED, ... whether the CLI prints the proto enum name or its own
        word (the CLI shows a leased job as "running")."""
        s = str(self.job(job_id).get("state", "")).upper().replace("JOB_STATE_", "")
        return "LEASED" if s == "RUNNING" else s

    def close(self):
        # Workers first (they hand their jobs back to a coordinator that still listens: else
        # each would retry its report for --report-retry-seconds), then the coordinator.
        workers, coordinator = self.procs[1:], self.procs[:1]
        for group in (workers, coordinator):
            for p in group:
                if p.poll() is None:
                    p.send_signal(signal.SIGTERM)
            for p in group:
                try:
                    p.wait(timeout=60)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


def scrape(port, path="/metrics"):
    """{(sample name, frozenset(labels)): value} parsed by prometheus_client."""
    from prometheus_client.parser import text_string_to_metric_families
    with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=30) as r:
        assert r.headers.get("Content-Type", "").startswith("text/plain; version=0.0.4"), r.headers
        text = r.read().decode()
    out = {}
    for family in text_string_to_metric_families(text):
        for s in family.samples:
            out[(s.name, frozenset(s.labels.items()))] = s.value
    return out


def value(samples, name, **labels):
    key = (name, frozenset(labels.items()))
    if key not in samples:
        raise AssertionError(f"no sample {name}{labels}; have {sorted(k[0] for k in samples)}")
    return samples[key]


def http_status(port, path, method="GET"):
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", method=method)
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status
    except urllib.error.HTTPError as e:
        return e.code


def skip_without_prometheus_client():
    try:
        import prometheus_client.parser  # noqa: F401
    except ImportError:
        print("SKIP: python3-prometheus-client not installed (scripts/install-deps.sh)")
        sys.exit(77)
