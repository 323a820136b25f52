#!/usr/bin/env python3
"""Die diameter that reproduces the paper's bed heights (physics.md §1 "Packed beds").

Prepares beds of 100, 125 and 150 beads (`bpmcal-sim bed prepare`) for each die diameter and
seed given, and prints H0 (highest particle top) and its 95th percentile per bed, their mean and
standard deviation per (size, diameter), and per size the diameter at which the mean H0 meets
the paper's height (13.77, 15.87, 17.97 mm), interpolated linearly in 1/D^2 (H0 ~ V / (phi A)).

usage: bench/beds/die_diameter.py --sim build/solver/bpmcal-sim --bead coarse14|coarse82|paper
           --diameters 17,19,21 --seeds 1,2 [--sizes 100,125,150] [--out DIR] [--threads N]
           [--jobs N] [--backend cpu|cuda]
The bead: coarse14 = 0.5 mm primary particles (14 per 3.28 mm bead), coarse82 = the
coarse-aerogel example's 0.3 mm particles (82 per bead), paper = the paper's own bead
(152.5 um particles, solid fraction 0.555: ~690 per bead; examples/bed-100/bed.json).
--jobs N prepares N beds at once (separate processes; give each --threads 1 on a CPU).
"""
import argparse
import concurrent.futures
import json
import os
import statistics
import subprocess
import sys
import time

PAPER_MM = {100: 13.77, 125: 15.87, 150: 17.97}
BEADS = {
    "coarse14": {"particle_radius_m": 0.0005, "solid_fraction": 0.4, "bond_gap_max_m": 0.00015,
                 "bond_radius_m": 0.0004, "time_step_s": 1.6e-6},
    "coarse82": {"particle_radius_m": 0.0003, "solid_fraction": 0.5, "bond_gap_max_m": 0.0001,
                 "bond_radius_m": 0.00024, "time_step_s": 8e-7},
    # The bed examples' bead and step (examples/bed-100/bed.json); bonds from the recipe's
    # defaults, as there.
    "paper": {"particle_radius_m": 0.0001525, "solid_fraction": 0.555, "time_step_s": 5e-8},
}


def bed_spec(n, d_mm, seed, bead):
    b = dict(BEADS[bead])
    dt = b.pop("time_step_s")
    b.update({"diameter_m": 0.00328, "seed": 1})
    return {
        "bead_count": n, "bead": b, "copies": "BEAD_COPIES_ROTATED_TEMPLATE",
        "die_diameter_m": d_mm * 1e-3, "seed": seed, "time_step_s": dt,
        "die_material": 1, "floor_material": 1,
        "base": {
            "materials": [
                {"name": "alginate aerogel", "youngs_modulus_pa": 5e6, "poisson_ratio": 0.2,
                 "density_kg_m3": 90},
                {"name": "steel", "youngs_modulus_pa": 2.1e11, "poisson_ratio": 0.3,
                 "density_kg_m3": 7850}],
            # Table 3 of the paper (physics.md §5); the die wall with the same friction.
            "particle_contact": {"restitution": 0.5, "sliding_friction": 0.5,
                                 "rolling_friction": 0.045},
            "wall_contact": {"restitution": 0.5, "sliding_friction": 0.5,
                             "rolling_friction": 0.045},
            "bond_law": {"youngs_modulus_pa": 4e6, "poisson_ratio": 0.2, "yield_strain": 0.0352,
                         "softening_ratio": -1, "interlocking_ratio": 35}},
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sim", required=True)
    ap.add_argument("--bead", default="coarse14", choices=sorted(BEADS))
    ap.add_argument("--diameters", default="17,19,21")
    ap.add_argument("--seeds", default="1,2")
    ap.add_argument("--sizes", default="100,125,150")
    ap.add_argument("--out", default="out/die-diameter")
    ap.add_argument("--threads", default="0")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--backend", default="cpu", choices=["cpu", "cuda"])
    a = ap.parse_args()
    diameters = [float(x) for x in a.diameters.split(",")]
    seeds = [int(x) for x in a.seeds.split(",")]
    sizes = [int(x) for x in a.sizes.split(",")]
    os.makedirs(a.out, exist_ok=True)
    beds = [(n, d, s) for n in sizes for d in diameters for s in seeds]

    def prepare(bed):
        n, d, s = bed
        tag = f"{a.bead}-n{n}-d{d:g}-s{s}"
        spec_path = os.path.join(a.out, tag + ".json")
        with open(spec_path, "w") as f:
            json.dump(bed_spec(n, d, s, a.bead), f, indent=1)
        bed_dir = os.path.join(a.out, tag)
        cmd = [a.sim, "bed", "prepare", spec_path, "--out", bed_dir, "--overwrite", "--quiet",
               "--threads", a.threads]
        if a.backend != "cpu":
            cmd += ["--backend", a.backend]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        with open(os.path.join(bed_dir, "bed.json")) as f:
            info = json.load(f)
        fa = info["facts"]
        row = (n, d, s, 1e3 * fa["height_max_m"], 1e3 * fa["height_p95_m"],
               fa.get("settled", False), fa["settling_time_s"], info["wall_time_s"])
        print("bed n=%d D=%g mm seed=%d: H0 %.3f mm, p95 %.3f mm, settled %s after "
              "%.3f s model time, wall %.1f s" % row, flush=True)
        return row

    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        rows = list(pool.map(prepare, beds))
    print("\nsize  D [mm]  seeds  H0 mean ± std [mm]  p95 mean ± std [mm]  paper [mm]")
    fit = {}
    for n in sizes:
        pts = []
        for d in diameters:
            h = [r[3] for r in rows if r[0] == n and r[1] == d]
            p = [r[4] for r in rows if r[0] == n and r[1] == d]
            sd = statistics.stdev(h) if len(h) > 1 else 0.0
            sp = statistics.stdev(p) if len(p) > 1 else 0.0
            print(f"{n:4d}  {d:6g}  {len(h):5d}  {statistics.mean(h):8.3f} ± {sd:.3f}"
                  f"       {statistics.mean(p):8.3f} ± {sp:.3f}      {PAPER_MM[n]}")
            pts.append((1.0 / d ** 2, statistics.mean(h)))
        pts.sort()
        target = PAPER_MM[n]
        for (x0, h0), (x1, h1) in zip(pts, pts[1:]):
            if (h0 - target) * (h1 - target) <= 0 and h1 != h0:
                x = x0 + (target - h0) * (x1 - x0) / (h1 - h0)
                fit[n] = x ** -0.5
    for n in sizes:
        print(f"{n} beads: paper height {PAPER_MM[n]} mm at D = "
              + (f"{fit[n]:.2f} mm" if n in fit else "outside the diameters tried"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
