#!/usr/bin/env python3
"""bench/musen/bead_to_musen.py writes the scene MUSEN is timed on; this test reads that output
back with bpmcal's own MUSEN importer (`bpmcal-sim import musen`, checked against a scene MUSEN
wrote itself: tests/fixtures/musen) and asserts that it is the bead and compaction we time:

- every particle (position, radius) and bond (ends, radius, initial length) of the generated paper
  bead, exactly (17-digit repr round trip);
- the materials, the contact laws and all seven bond-law parameters of bench/cuda/paper_bead_0p3.json;
- the compaction: bottom plate at the lowest particle bottom, piston 0.1 r_max above the top
  (solver/scenario/protocol.cc's default gap), 0.3 m/s, dt 5e-8 s;
- END_TIME = (gap + 2.82 mm) / 0.3 m/s = (15.25 um + 2820 um) / 0.3 m/s = 9.4508333 ms, by hand.
usage: roundtrip_test.py BPMCAL_SIM REPO_ROOT
"""
import json
import math
import os
import subprocess
import sys
import tempfile


def check(cond, what):
    if not cond:
        raise SystemExit(f"FAIL: {what}")


def vec(d, key):
    v = d.get(key, {})
    return (v.get("x", 0.0), v.get("y", 0.0), v.get("z", 0.0))


def main():
    sim, repo = sys.argv[1], sys.argv[2]
    spec_path = os.path.join(repo, "bench/cuda/paper_bead_0p3.json")
    spec = json.load(open(spec_path))
    with tempfile.TemporaryDirectory() as tmp:
        scene_path = os.path.join(tmp, "bead.json")
        subprocess.run([sim, "generate", spec_path, "--out", scene_path], check=True,
                       stdout=subprocess.DEVNULL)
        out = os.path.join(tmp, "musen")
        subprocess.run([sys.executable, os.path.join(repo, "bench/musen/bead_to_musen.py"),
                        "--spec", spec_path, "--scene", scene_path, "--out", out], check=True,
                       stdout=subprocess.DEVNULL)
        info = dict(l.split(" ", 1) for l in open(os.path.join(out, "scene-info.txt")).read().splitlines())
        end_time = float(info["full_end_time_s"])
        script = open(os.path.join(out, "sim-script.in")).read()
        for k, v in (("@TYPE@", "GPU"), ("@END_TIME@", repr(end_time)), ("@SAVING_STEP@", "1e-4"),
                     ("@RESULT@", "r.mdem")):
            script = script.replace(k, v)
        check("@" not in script, "every placeholder of sim-script.in is filled")
        open(os.path.join(out, "sim.txt"), "w").write(script)
        imported = os.path.join(tmp, "imported.json")
        # No --allow-unmapped: anything bpmcal could not reproduce fails the import.
        r = subprocess.run([sim, "import", "musen", os.path.join(out, "scene.txt"), "--script",
                            os.path.join(out, "sim.txt"), "--out", imported],
                           capture_output=True, text=True)
        check(r.returncode == 0, f"import musen succeeds without UNMAPPED lines:\n{r.stdout}{r.stderr}")
        back = json.load(open(imported))
        gen = json.load(open(scene_path))
    gen = gen.get("scene", gen)
    s, sc = back["scene"], back["scenario"]

    # particles and bonds, bit for bit
    check(len(s["particles"]) == len(gen["particles"]) == 690, "690 particles")
    check(len(s["bonds"]) == len(gen["bonds"]) == 2650, "2650 bonds")
    for a, b in zip(s["particles"], gen["particles"]):
        check(vec(a, "position_m") == vec(b, "position_m") and a["radius_m"] == b["radius_m"],
              f"particle {a} == {b}")
    for a, b in zip(s["bonds"], gen["bonds"]):
        check((a.get("i", 0), a.get("j", 0)) == (b.get("i", 0), b.get("j", 0)), f"bond ends {a} {b}")
        check(a["radius_m"] == b["radius_m"], f"bond radius {a} {b}")
        check(a["initial_length_m"] == b["initial_length_m"], f"bond length {a} {b}")

    # laws (the spec's values; tension parameters: physics.md's defaults 0.05, 0, 0.1, 0.5)
    want_law = dict(spec["scene"]["bond_law"], tension_yield_strain=0.05, tension_softening_ratio=0.0,
                    tension_interlocking_ratio=0.1, break_strain=0.5)
    for k, v in want_law.items():
        check(math.isclose(s["bond_law"].get(k, 0.0), v, rel_tol=1e-15), f"bond_law.{k} = {v}")
    for key in ("particle_contact", "wall_contact"):
        for k, v in spec["scene"][key].items():
            check(math.isclose(s[key][k], v, rel_tol=1e-15), f"{key}.{k} = {v}")
    mats = {m["name"]: m for m in s["materials"]}
    for want, name in ((spec["scene"]["materials"][0], "PART"), (spec["scene"]["materials"][1], "WALL")):
        for k in ("youngs_modulus_pa", "poisson_ratio", "density_kg_m3"):
            check(math.isclose(mats[name][k], want[k], rel_tol=1e-15), f"material {name}.{k}")
    check(s["bonded_contact"] == "BONDED_CONTACT_NEVER", "CONNECTED_PP_CONTACT NO -> NEVER")

    # compaction set-up (protocol.cc: bottom at the lowest bottom, piston at top + 0.1 r_max)
    z = [vec(p, "position_m")[2] for p in gen["particles"]]
    r = [p["radius_m"] for p in gen["particles"]]
    bottom = min(zi - ri for zi, ri in zip(z, r))
    top = max(zi + ri for zi, ri in zip(z, r))
    walls = {w["name"]: w for w in s["walls"]}
    check(math.isclose(vec(walls["bottom"]["plane"], "point_m")[2], bottom, rel_tol=1e-15), "bottom z")
    check(math.isclose(vec(walls["piston"]["plane"], "point_m")[2], top + 0.1 * 152.5e-6,
                       rel_tol=1e-15), "piston z = top + 0.1 r")
    check(math.isclose(sc["compaction"]["piston_velocity_m_s"], 0.3, rel_tol=1e-15), "v_p 0.3 m/s")
    check(math.isclose(sc["time_step_s"], 5e-8, rel_tol=1e-15), "dt 5e-8 s")
    check(math.isclose(end_time, (15.25e-6 + 2.82e-3) / 0.3, rel_tol=1e-12), "END_TIME by hand")
    check(math.isclose(sc["stop"]["max_time_s"], end_time, rel_tol=1e-15), "max_time_s = END_TIME")
    check(vec(s, "gravity_m_s2") == (0.0, 0.0, 0.0), "no gravity (the spec has none)")
    print("ok: 690 particles, 2650 bonds, laws and compaction round-trip through import musen")


if __name__ == "__main__":
    main()
