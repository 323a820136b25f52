#!/usr/bin/python3
"""Makes the demo's synthetic experiment: instrument CSVs of the coarse bead compacted by the
solver itself at known moduli, plus measurement noise.

  examples/demo/make_experiment.py [--sim build/solver/bpmcal-sim] [--out examples/demo/data]

For each replicate seed of the campaign's only experiment (campaign.json: seeds 1 and 2, two
beads packed differently) it runs that experiment's scenario with E_b and E_p set to TRUTH,
then writes one repetition file repN.csv the way a Texture Analyzer would: Time [s],
Distance [mm], Force [gf], with 0.2 mm of travel in air before contact (force 0), a sample
every 10 um, Gaussian noise of 1 % of the force (std) and a resolution of 0.01 gf. The noise
comes from Python's random.Random(NOISE_SEED + N) (Mersenne Twister; gauss() is stable across
CPython versions), so the files are the same bits every time; they are committed, and this
script is only needed to change them. truth.json records what made them.
"""

import argparse
import csv
import json
import os
import random
import subprocess
import sys
import tempfile

TRUTH = {"E_b": 4.0e6, "E_p": 5.0e6}  # Pa: the paper's Table 2 single-bead values
NOISE_SEED = 20261215
NOISE_REL = 0.01  # std of the force noise, fraction of the force
RESOLUTION_GF = 0.01  # the instrument's force resolution
GF = 9.80665e-3  # N per gram-force
AIR_MM = 0.2  # travel before contact
STEP_MM = 0.01  # distance between samples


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


def simulate(sim, scenario, seed, work):
    spec = json.loads(json.dumps(scenario))
    spec["scene"]["bond_law"]["youngs_modulus_pa"] = TRUTH["E_b"]
    spec["scene"]["materials"][0]["youngs_modulus_pa"] = TRUTH["E_p"]
    spec["scene"]["agglomerate"]["seed"] = seed
    path = os.path.join(work, f"spec_{seed}.json")
    with open(path, "w") as f:
        json.dump(spec, f)
    out = os.path.join(work, f"run_{seed}")
    subprocess.run([sim, "run", path, "--out", out], check=True, stdout=subprocess.DEVNULL)
    xs, ys = [], []
    with open(os.path.join(out, "curve.csv")) as f:
        for row in csv.DictReader(f):
            x = float(row["displacement_m"])
            if xs and x <= xs[-1]:
                continue  # a repeated displacement (piston at rest for a step)
            xs.append(x)
            ys.append(float(row["piston_force_n"]))
    return xs, ys, spec["scenario"]["compaction"]["piston_velocity_m_s"]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sim", default=os.path.join(here, "../../build/solver/bpmcal-sim"))
    ap.add_argument("--out", default=os.path.join(here, "data"))
    args = ap.parse_args()
    with open(os.path.join(here, "campaign.json")) as f:
        campaign = json.load(f)
    experiment = campaign["experiments"][0]
    seeds = experiment["replicates"]["seeds"]
    os.makedirs(args.out, exist_ok=True)
    with tempfile.TemporaryDirectory() as work:
        for n, seed in enumerate(seeds, start=1):
            xs, ys, speed = simulate(args.sim, experiment["scenario"], seed, work)
            rng = random.Random(NOISE_SEED + n)
            rows = []
            k = 0
            while True:
                d_mm = -AIR_MM + k * STEP_MM
                k += 1
                f_n = 0.0 if d_mm <= 0 else interpolate(xs, ys, d_mm * 1e-3)
                if f_n is None:
                    break
                f_gf = f_n / GF * (1 + NOISE_REL * rng.gauss(0, 1))
                f_gf = round(f_gf / RESOLUTION_GF) * RESOLUTION_GF
                t_s = (d_mm + AIR_MM) * 1e-3 / speed
                rows.append((f"{t_s:.6f}", f"{d_mm + AIR_MM:.4f}", f"{f_gf:.2f}"))
            path = os.path.join(args.out, f"rep{n}.csv")
            with open(path, "w", newline="") as f:
                w = csv.writer(f, lineterminator="\n")
                w.writerow(["Time", "Distance", "Force"])
                w.writerows(rows)
            print(f"{path}: seed {seed}, {len(rows)} rows, up to {xs[-1] * 1e3:.3f} mm, "
                  f"{ys[-1]:.3f} N")
    truth = dict(TRUTH)
    truth.update({"seeds": seeds, "noise_seed": NOISE_SEED, "noise_rel": NOISE_REL,
                  "resolution_gf": RESOLUTION_GF})
    with open(os.path.join(args.out, "truth.json"), "w") as f:
        json.dump(truth, f, indent=2)
        f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
