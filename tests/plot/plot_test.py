#!/usr/bin/python3
"""tools/bpmcal-plot and `bpmcal-sim plot` on generated folders: files exist, PNGs are PNGs of a
sensible size, SVGs parse as XML and hold the expected curves (by their "curve-..." ids), the
expected number of data points per curve, and the axis labels."""

import argparse
import os
import re
import shutil
import subprocess
import sys
import unittest
import xml.etree.ElementTree as ET

ARGS = None
SVG = "{http://www.w3.org/2000/svg}"


def check_png(test, path):
    with open(path, "rb") as f:
        head = f.read(24)
    test.assertEqual(head[:8], b"\x89PNG\r\n\x1a\n", path)
    test.assertEqual(head[12:16], b"IHDR", path)
    width, height = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
    test.assertGreater(width, 300, path)
    test.assertGreater(height, 200, path)


def svg(test, path):
    """(root, {gid: element}, [text strings]) of an SVG file; fails if it does not parse."""
    root = ET.parse(path).getroot()
    test.assertEqual(root.tag, SVG + "svg", path)
    ids = {e.get("id"): e for e in root.iter() if e.get("id")}
    texts = ["".join(e.itertext()).strip() for e in root.iter(SVG + "text")]
    return root, ids, texts


def vertices(group):
    """Number of vertices of the (first) path in an SVG group: M/L commands."""
    path = next(group.iter(SVG + "path"))
    return len(re.findall(r"[ML]", path.get("d")))


def curves(ids):
    return sorted(k for k in ids if k.startswith("curve-"))


class RunPlots(unittest.TestCase):
    def make_run(self, name, kind):
        d = os.path.join(ARGS.work, name)
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        subprocess.run([ARGS.sample, d, kind], check=True)
        return d

    def test_bed_run_writes_every_picture(self):
        d = self.make_run("bed", "bed")
        out = subprocess.run([ARGS.tool, "run", d], capture_output=True, text=True)
        self.assertEqual(out.returncode, 0, out.stderr)
        names = ["force_displacement", "stress_strain", "bond_states", "bond_stress_heatmap"]
        for n in names:
            check_png(self, os.path.join(d, "plots", n + ".png"))
        self.assertEqual(sorted(out.stdout.split()),
                         sorted(os.path.join(d, "plots", f"{n}.{e}") for n in names
                                for e in ("png", "svg")))

        _, ids, texts = svg(self, os.path.join(d, "plots", "force_displacement.svg"))
        self.assertEqual(curves(ids), ["curve-bottom-force", "curve-piston-force"])
        self.assertEqual(vertices(ids["curve-piston-force"]), 41)  # sample_run.cc: 41 points
        self.assertIn("displacement [mm]", texts)
        self.assertIn("force [N]", texts)

        _, ids, texts = svg(self, os.path.join(d, "plots", "stress_strain.svg"))
        self.assertEqual(curves(ids), ["curve-stress"])
        self.assertEqual(vertices(ids["curve-stress"]), 41)
        self.assertIn("strain [-]", texts)
        self.assertIn("stress [kPa]", texts)

        _, ids, texts = svg(self, os.path.join(d, "plots", "bond_states.svg"))
        self.assertEqual(curves(ids), ["curve-intact", "curve-quasi-broken-compression",
                                       "curve-quasi-broken-tension", "curve-removed"])
        self.assertEqual(vertices(ids["curve-removed"]), 6)  # 6 bond samples

        root, _, texts = svg(self, os.path.join(d, "plots", "bond_stress_heatmap.svg"))
        self.assertEqual(len(list(root.iter(SVG + "image"))), 2)  # the cells and the colour bar
        self.assertIn("bond normal stress [kPa] (tension +)", texts)
        self.assertIn("bonds per bin", texts)
        # The stress axis spans the histogram edges, -200 .. 200 kPa.
        self.assertIn("200", texts)
        self.assertIn("\u2212200", texts)

    def test_single_bead_has_no_stress_strain(self):
        d = self.make_run("single", "single")
        out = subprocess.run([ARGS.tool, "run", d, "--out", os.path.join(d, "pics")],
                             capture_output=True, text=True)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertEqual(sorted(os.listdir(os.path.join(d, "pics"))),
                         sorted(f"{n}.{e}" for n in ("force_displacement", "bond_states",
                                                    "bond_stress_heatmap")
                                for e in ("png", "svg")))

    def test_bad_input_names_the_file(self):
        d = self.make_run("broken", "single")
        os.remove(os.path.join(d, "curve.csv"))
        out = subprocess.run([ARGS.tool, "run", d], capture_output=True, text=True)
        self.assertEqual(out.returncode, 3)
        self.assertIn(os.path.join(d, "curve.csv") + ": no such file", out.stderr)
        with open(os.path.join(d, "curve.csv"), "w") as f:
            f.write("time_s,displacement_m\n0,0\n")
        out = subprocess.run([ARGS.tool, "run", d], capture_output=True, text=True)
        self.assertEqual(out.returncode, 3)
        self.assertIn("curve.csv:1: missing column(s) piston_force_n", out.stderr)

    def test_bpmcal_sim_plot_runs_the_tool(self):
        d = self.make_run("sim", "bed")
        out = subprocess.run([ARGS.sim, "plot", d, "--out", os.path.join(d, "p")],
                             capture_output=True, text=True)
        self.assertEqual(out.returncode, 0, out.stderr)
        check_png(self, os.path.join(d, "p", "stress_strain.png"))
        svg(self, os.path.join(d, "p", "bond_states.svg"))
        env = dict(os.environ, BPMCAL_PLOT=os.path.join(d, "no-such-tool"))
        out = subprocess.run([ARGS.sim, "plot", d], capture_output=True, text=True, env=env)
        self.assertEqual(out.returncode, 1)
        self.assertIn("bpmcal-plot was not found", out.stderr)


class VtkFiles(unittest.TestCase):
    """`bpmcal-sim run --vtk` on examples/bonded-pair: the .pvd collections and every .vtp they
    name are checked the way a VTK XML reader reads them (counts against array lengths)."""

    def values(self, array):
        return (array.text or "").split()

    def check_vtp(self, path, time):
        root = ET.parse(path).getroot()
        self.assertEqual((root.tag, root.get("type")), ("VTKFile", "PolyData"), path)
        field = {a.get("Name"): self.values(a) for a in root.find("PolyData/FieldData")}
        self.assertEqual(float(field["TimeValue"][0]), time, path)
        piece = root.find("PolyData/Piece")
        n = int(piece.get("NumberOfPoints"))
        self.assertEqual(len(self.values(piece.find("Points/DataArray"))), 3 * n, path)
        for a in piece.find("PointData"):
            self.assertEqual(len(self.values(a)), n * int(a.get("NumberOfComponents", "1")), path)
        cells = 0
        for kind, count in (("Verts", "NumberOfVerts"), ("Lines", "NumberOfLines"),
                            ("Polys", "NumberOfPolys")):
            arrays = {a.get("Name"): [int(v) for v in self.values(a)] for a in piece.find(kind)}
            conn, offsets = arrays["connectivity"], arrays["offsets"]
            self.assertEqual(len(offsets), int(piece.get(count)), path)
            self.assertEqual(offsets[-1] if offsets else 0, len(conn), path)
            self.assertTrue(all(0 <= i < n for i in conn), path)
            cells += len(offsets)
        for a in piece.find("CellData"):
            self.assertEqual(len(self.values(a)), cells, path)
        return n, cells

    def test_pvd_time_series_with_final_state_and_walls(self):
        d = os.path.join(ARGS.work, "vtk-run")
        shutil.rmtree(d, ignore_errors=True)
        spec = os.path.join(ARGS.source, "examples", "bonded-pair", "spec.json")
        out = subprocess.run([ARGS.sim, "run", spec, "--out", d, "--vtk-interval", "3e-5",
                              "--quiet"], capture_output=True, text=True)
        self.assertEqual(out.returncode, 0, out.stderr)
        # Interval snapshots at 0, 3e-5, ..., 1.8e-4 s (7), the final one at the end, 2e-4 s.
        for series, points, cells in (("particles", 2, 2), ("bonds", 2, 1), ("walls", 4, 1)):
            root = ET.parse(os.path.join(d, "vtk", series + ".pvd")).getroot()
            self.assertEqual(root.get("type"), "Collection")
            sets = root.findall("Collection/DataSet")
            self.assertEqual(len(sets), 8, series)
            times = [float(s.get("timestep")) for s in sets]
            self.assertEqual(times, sorted(times))
            self.assertEqual(times[0], 0.0)
            self.assertAlmostEqual(times[-1], 2e-4, delta=1e-12)
            for s, t in zip(sets, times):
                self.assertEqual(self.check_vtp(os.path.join(d, "vtk", s.get("file")), t),
                                 (points, cells), s.get("file"))


class CampaignPlots(unittest.TestCase):
    def test_campaign_export_folder(self):
        d = os.path.join(ARGS.work, "campaign")
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        with open(os.path.join(d, "trials.csv"), "w") as f:
            f.write("seq,state,objective,E_b,E_p,r2_bead-a\n"
                    "1,DONE,0.5,1e5,2e5,0.5\n2,DONE,0.3,1.1e5,2e5,0.7\n3,FAILED,,1.2e5,2e5,\n"
                    "4,DONE,0.4,1.05e5,2.1e5,0.6\n5,DONE,0.1,1.0e5,2.2e5,0.9\n")
        with open(os.path.join(d, "experiment_bead-a.csv"), "w") as f:
            f.write("x,mean,std\n" + "".join(f"{k * 1e-5},{k * 0.1},{0.01 * k}\n"
                                              for k in range(30)))
        with open(os.path.join(d, "best_bead-a.csv"), "w") as f:
            f.write("x,y\n" + "".join(f"{k * 1e-5},{k * 0.11}\n" for k in range(25)))
        out = subprocess.run([ARGS.tool, "campaign", d], capture_output=True, text=True)
        self.assertEqual(out.returncode, 0, out.stderr)
        for n in ("fit_bead-a", "objective", "parameters"):
            check_png(self, os.path.join(d, "plots", n + ".png"))
        _, ids, texts = svg(self, os.path.join(d, "plots", "fit_bead-a.svg"))
        self.assertIn("band-experiment", ids)
        self.assertEqual(curves(ids), ["curve-best-simulation", "curve-experiment-mean"])
        self.assertEqual(vertices(ids["curve-best-simulation"]), 25)
        self.assertIn("experiment bead-a", texts)
        _, ids, texts = svg(self, os.path.join(d, "plots", "objective.svg"))
        self.assertEqual(curves(ids), ["curve-best-so-far", "curve-objective"])
        # Markers: one <use> per finished trial (the failed one has no objective).
        self.assertEqual(len(list(ids["curve-objective"].iter(SVG + "use"))), 4)
        self.assertIn("trial", texts)
        _, ids, texts = svg(self, os.path.join(d, "plots", "parameters.svg"))
        self.assertEqual(curves(ids), ["curve-param-E_b", "curve-param-E_p"])
        self.assertEqual(vertices(ids["curve-param-E_b"]), 5)
        self.assertIn("E_b", texts)
        self.assertIn("E_p", texts)


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    for a in ("--sample", "--tool", "--sim", "--work", "--source"):
        p.add_argument(a, required=True)
    ARGS, rest = p.parse_known_args()
    os.makedirs(ARGS.work, exist_ok=True)
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
