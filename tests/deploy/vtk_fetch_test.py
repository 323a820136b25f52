"""VTK snapshots of a job, end to end over loopback (a real coordinator, real workers, the CLI):
  1. the coarse bead (examples/coarse-aerogel, 82 particles, 245 bonds) compacted by 0.2 mm
     with scenario.outputs.vtk_interval_s = 0.2 ms runs as a job; `bpmcal fetch ID --out DIR
     --vtk` writes DIR/vtk/. Every .pvd and .vtp parses as XML (Python's xml.etree); the .pvd
     lists floor(T / I) + 1 interval snapshots plus the final state at the job's model time T
     (summary.json); snapshot k is at the first step with t >= t_(k-1) + I, so
     k I <= t_k <= k (I + dt); every particles file has 82 points, and its TimeValue equals the
     .pvd's timestep; the bonds at t = 0 are the 245 of the structure.
  2. the files are byte for byte those `bpmcal-sim run SPEC --vtk` writes (same spec, same
     backend, same bits: run.h's contract).
  3. a worker with --vtk-mib 1 (2 mm of compaction at 0.2 ms intervals makes ~4 MB): the job's
     files fit 1 MiB, keep the first snapshots of the full series (identical bytes) and the
     final state at T.
  4. refusals, nothing written (exit 8): a job whose spec has no interval; a job run by a
     worker with --vtk-mib 0.
Usage: vtk_fetch_test.py COORDINATOR WORKER CLI SIM COARSE_SPEC
"""
import copy
import json
import math
import os
import signal
import subprocess
import sys
import xml.etree.ElementTree as ET

import service_ops as ops

INTERVAL_S = 2e-4


def spec_file(base, path, **changes):
    s = copy.deepcopy(base)
    sc = s["scenario"]
    sc["stop"] = {"max_displacement_m": changes.get("displacement_m", 2e-4)}
    sc.setdefault("outputs", {})["vtk_interval_s"] = changes.get("interval_s", INTERVAL_S)
    with open(path, "w") as f:
        json.dump(s, f)
    return path


def fetch(c, job, out, *extra):
    return subprocess.run([c.cli, "--server", c.server, "fetch", job, "--out", out, "--vtk",
                           *extra], capture_output=True, text=True, timeout=ops.DEADLINE_S)


def series(vtk_dir, name):
    """[(timestep, file)] of one .pvd, parsed as XML."""
    root = ET.parse(os.path.join(vtk_dir, f"{name}.pvd")).getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection", root.attrib
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


def field_time(root):
    for a in root.iter("DataArray"):
        if a.get("Name") == "TimeValue":
            return float(a.text)
    raise AssertionError("no TimeValue field")


def check_series(vtk_dir, summary, interval_s, expect_whole=True):
    T = summary["facts"]["model_time_s"]
    dt = summary["facts"]["time_step_s"]
    n_particles = summary["structure"]["particles"]
    n_bonds = summary["structure"]["bonds"]
    parts = series(vtk_dir, "particles")
    assert [f for _, f in series(vtk_dir, "bonds")] == [f.replace("particles", "bonds")
                                                       for _, f in parts]
    assert len(series(vtk_dir, "walls")) == len(parts)
    times = [t for t, _ in parts]
    assert times[-1] == T, (times[-1], T)  # the final state, at the job's model time
    if expect_whole:
        assert len(times) == math.floor(T / interval_s) + 2, (len(times), T)
    for k, t in enumerate(times[:-1]):
        assert k * interval_s - 1e-15 <= t <= k * (interval_s + dt) + 1e-15, (k, t)
    for k, (t, f) in enumerate(parts):
        root = ET.parse(os.path.join(vtk_dir, f)).getroot()
        piece = next(root.iter("Piece"))
        assert int(piece.get("NumberOfPoints")) == n_particles, (f, piece.attrib)
        assert int(piece.get("NumberOfVerts")) == n_particles
        points = next(root.iter("Points")).find("DataArray").text.split()
        assert len(points) == 3 * n_particles
        assert field_time(root) == t, (f, field_time(root), t)
        bonds = ET.parse(os.path.join(vtk_dir, f.replace("particles", "bonds"))).getroot()
        lines = int(next(bonds.iter("Piece")).get("NumberOfLines"))
        assert lines <= n_bonds and (k > 0 or lines == n_bonds), (k, lines, n_bonds)
        ET.parse(os.path.join(vtk_dir, f.replace("particles", "walls")))
    return times


def stop(p):
    p.send_signal(signal.SIGTERM)
    assert p.wait(timeout=ops.DEADLINE_S) == 0


def main():
    coordinator, worker, cli, sim, coarse = sys.argv[1:6]
    base = json.load(open(coarse))
    c = ops.Cluster(coordinator, worker, cli, lease_seconds=5)
    d = c.dir
    try:
        # 1.
        spec = spec_file(base, os.path.join(d, "bead.json"))
        w, _ = c.start_worker("w1")
        job = c.submit(spec, "vtk-bead")
        ops.wait_for(f"{job} SUCCEEDED", lambda: c.state(job) == "SUCCEEDED")
        out = os.path.join(d, "fetched")
        r = fetch(c, job, out)
        assert r.returncode == 0, r
        summary = json.load(open(os.path.join(out, "summary.json")))
        assert summary["structure"]["particles"] == 82 and summary["structure"]["bonds"] == 245
        times = check_series(os.path.join(out, "vtk"), summary, INTERVAL_S)
        assert f"{len(times)} snapshots" in r.stdout, r.stdout

        # 2.
        local = os.path.join(d, "local")
        subprocess.run([sim, "run", spec, "--out", local, "--vtk", "--quiet"], check=True,
                       timeout=ops.DEADLINE_S)
        names = sorted(os.listdir(os.path.join(local, "vtk")))
        assert names == sorted(os.listdir(os.path.join(out, "vtk"))), names
        for n in names:
            a = open(os.path.join(local, "vtk", n), "rb").read()
            b = open(os.path.join(out, "vtk", n), "rb").read()
            assert a == b, f"{n} differs between the job and bpmcal-sim run"

        # 3. (the full series of the same spec from bpmcal-sim, to compare the kept prefix)
        stop(w)
        long_spec = spec_file(base, os.path.join(d, "long.json"), displacement_m=2e-3)
        long_local = os.path.join(d, "long-local")
        subprocess.run([sim, "run", long_spec, "--out", long_local, "--vtk", "--quiet"],
                       check=True, timeout=ops.DEADLINE_S)
        full = series(os.path.join(long_local, "vtk"), "particles")
        full_bytes = sum(os.path.getsize(os.path.join(long_local, "vtk", f))
                         for f in os.listdir(os.path.join(long_local, "vtk")))
        assert full_bytes > 2 * 2**20, full_bytes  # the budget must bite
        w, _ = c.start_worker("w2", "--vtk-mib", "1")
        job = c.submit(long_spec, "vtk-budget")
        ops.wait_for(f"{job} SUCCEEDED", lambda: c.state(job) == "SUCCEEDED")
        out = os.path.join(d, "budget")
        r = fetch(c, job, out)
        assert r.returncode == 0, r
        vtk = os.path.join(out, "vtk")
        kept = sum(os.path.getsize(os.path.join(vtk, f)) for f in os.listdir(vtk))
        assert kept <= 2**20, kept
        summary = json.load(open(os.path.join(out, "summary.json")))
        times = check_series(vtk, summary, INTERVAL_S, expect_whole=False)
        assert 2 < len(times) < len(full), (len(times), len(full))
        assert times[:-1] == [t for t, _ in full[:len(times) - 1]]
        for k in range(len(times) - 1):
            for s in ("particles", "bonds", "walls"):
                f = f"{s}_{k:06d}.vtp"
                assert open(os.path.join(vtk, f), "rb").read() == open(
                    os.path.join(long_local, "vtk", f), "rb").read(), f
        assert times[-1] == full[-1][0]  # the end state is kept

        # 4.
        stop(w)
        w, _ = c.start_worker("w3", "--vtk-mib", "0")
        job = c.submit(spec, "vtk-none")
        no_interval = copy.deepcopy(base)
        no_interval["scenario"]["stop"] = {"max_displacement_m": 2e-4}
        no_interval["scenario"]["outputs"]["vtk_interval_s"] = 0
        plain = os.path.join(d, "plain.json")
        json.dump(no_interval, open(plain, "w"))
        job_plain = c.submit(plain, "vtk-plain")
        ops.wait_for("both SUCCEEDED",
                     lambda: c.state(job) == "SUCCEEDED" and c.state(job_plain) == "SUCCEEDED")
        r = fetch(c, job, os.path.join(d, "none"))
        assert r.returncode == 8 and "uploaded none" in r.stderr, r
        assert not os.path.exists(os.path.join(d, "none"))
        r = fetch(c, job_plain, os.path.join(d, "plain"))
        assert r.returncode == 8 and "vtk_interval_s = 0" in r.stderr, r
        assert not os.path.exists(os.path.join(d, "plain"))
    finally:
        c.close()
    print("PASS: a job's VTK snapshots travel as artifacts, whole or within the budget")
    return 0


if __name__ == "__main__":
    sys.exit(main())
