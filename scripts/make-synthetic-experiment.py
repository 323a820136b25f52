#!/usr/bin/python3
"""Makes a synthetic experiment for a campaign: instrument CSVs of the campaign's own scenarios
simulated by the solver at known parameter values, plus measurement noise.

  scripts/make-synthetic-experiment.py EXAMPLE_DIR [--sim build/solver/bpmcal-sim]

EXAMPLE_DIR holds campaign.json and truth.json. truth.json gives "values" (parameter name ->
true value; the others keep the scenario's) and "noise_seed". For each experiment of the
campaign, repetition file k of its `source.files` (paths relative to EXAMPLE_DIR) is that
experiment's scenario run with the true values and the k-th replicate seed, written the way a
Texture Analyzer would: Time [s], Distance [mm], Force [gf]; 0.2 mm of travel in air before
contact (force 0), a sample every 10 um, Gaussian noise of 1 % of the force (std), a resolution
of 0.01 gf; time = distance / the experiment's probe_speed_m_s. The noise comes from Python's
random.Random(noise_seed + file number) (Mersenne Twister; gauss() is stable across CPython
versions), so the files are the same bits every time. The files are committed; this script is
only needed to change them. Needs the campaign's experiments to be single beads with a
source, and as many replicate seeds as files (or none: then every file uses the scenario's
own seed).
"""

import argparse
import csv
import json
import os
import random
import re
import subprocess
import sys
import tempfile

NOISE_REL = 0.01  # std of the force noise, fraction of the force
RESOLUTION_GF = 0.01  # the instrument's force resolution
GF = 9.80665e-3  # N per gram-force
AIR_MM = 0.2  # travel before contact
STEP_MM = 0.01  # distance between samples


def set_path(spec, path, value):
    """Sets a campaign parameter path ("scene.materials[0].youngs_modulus_pa") in a spec dict."""
    node = spec
    parts = path.split(".")
    for i, part in enumerate(parts):
        m = re.fullmatch(r"([A-Za-z0-9_]+)(?:\[(\d+)\])?", part)
        if not m:
            raise ValueError(f"bad path segment {part!r} in {path}")
        name, index = m.group(1), m.group(2)
        last = i == len(parts) - 1
        if index is not None:
            node = node[name][int(index)]
            if last:
                raise ValueError(f"{path} names an element, not a number")
        elif last:
            node[name] = value
        else:
            node = node.setdefault(name, {})


def interpolate(xs, ys, x):
    """Linear interpolation of the solver curve at x (xs increasing); None past its end."""
    lo, hi = 0, len(xs) - 1
    if x > xs[hi]:
        return None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    if xs[hi] == xs[lo]:
        return ys[lo]
    t = (x - xs[lo]) / (xs[hi] - xs[lo])
    return ys[lo] + t * (ys[hi] - ys[lo])


def simulate(sim, spec, work, tag):
    path = os.path.join(work, f"spec_{tag}.json")
    with open(path, "w") as f:
        json.dump(spec, f)
    out = os.path.join(work, f"run_{tag}")
    # One thread: the result is the same bits with any count, and on a shared machine one
    # thread per run is the fastest.
    subprocess.run([sim, "run", path, "--out", out, "--threads", "1"], check=True,
                   stdout=subprocess.DEVNULL)
    xs, ys = [], []
    with open(os.path.join(out, "curve.csv")) as f:
        for row in csv.DictReader(f):
            x = float(row["displacement_m"])
            if xs and x <= xs[-1]:
                continue  # a repeated displacement (piston at rest for a step)
            xs.append(x)
            ys.append(float(row["piston_force_n"]))
    return xs, ys


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("example_dir")
    ap.add_argument("--sim", default=os.path.join(root, "build/solver/bpmcal-sim"))
    args = ap.parse_args()
    with open(os.path.join(args.example_dir, "campaign.json")) as f:
        campaign = json.load(f)
    with open(os.path.join(args.example_dir, "truth.json")) as f:
        truth = json.load(f)
    paths = {p["name"]: p["path"] for p in campaign["parameters"]}
    file_number = 0
    with tempfile.TemporaryDirectory() as work:
        for experiment in campaign["experiments"]:
            x = experiment["experiment"]
            files = x["source"]["files"]
            replicates = experiment.get("replicates", {})
            seeds = replicates.get("seeds", [])
            if seeds and len(seeds) < len(files):
                sys.exit(f"{x['id']}: {len(files)} files but {len(seeds)} replicate seeds")
            for k, name in enumerate(files):
                spec = json.loads(json.dumps(experiment["scenario"]))
                for pname, value in truth["values"].items():
                    set_path(spec, paths[pname], value)
                if seeds:
                    set_path(spec, replicates["seed_path"], seeds[k])
                xs, ys = simulate(args.sim, spec, work, f"{x['id']}_{k}")
                file_number += 1
                rng = random.Random(truth["noise_seed"] + file_number)
                rows = []
                i = 0
                while True:
                    d_mm = -AIR_MM + i * STEP_MM
                    i += 1
                    f_n = 0.0 if d_mm <= 0 else interpolate(xs, ys, d_mm * 1e-3)
                    if f_n is None:
                        break
                    f_gf = f_n / GF * (1 + NOISE_REL * rng.gauss(0, 1))
                    f_gf = round(f_gf / RESOLUTION_GF) * RESOLUTION_GF
                    t_s = (d_mm + AIR_MM) * 1e-3 / x["probe_speed_m_s"]
                    rows.append((f"{t_s:.6f}", f"{d_mm + AIR_MM:.4f}", f"{f_gf:.2f}"))
                path = os.path.join(args.example_dir, name)
                os.makedirs(os.path.dirname(path), exist_ok=True)
                with open(path, "w", newline="") as f:
                    w = csv.writer(f, lineterminator="\n")
                    w.writerow(["Time", "Distance", "Force"])
                    w.writerows(rows)
                print(f"{path}: {len(rows)} rows, up to {xs[-1] * 1e3:.3f} mm, {ys[-1]:.3f} N")
    return 0


if __name__ == "__main__":
    sys.exit(main())
