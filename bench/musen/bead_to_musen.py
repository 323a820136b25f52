#!/usr/bin/env python3
"""Writes one bpmcal compaction (a spec plus its explicit scene) as MUSEN 1.74 input.

  bead_to_musen.py --spec SPEC.json --scene SCENE.json --out DIR

SPEC.json: a bpmcal SimulationSpec with a compaction scenario (e.g. bench/cuda/paper_bead_0p3.json).
SCENE.json: the same scene with explicit particles and bonds, from
            `bpmcal-sim generate SPEC.json --out SCENE.json` (bpmcal's own packing and bonds).
DIR gets
  scene.txt          MUSEN's text scene format (the one CImportFromText reads and docs/musen.md maps):
                     compounds, interactions, particles, solid bonds, the bottom plate and the piston;
  import-script.txt  CMusen job: scene.txt -> scene.mdem (IMPORT_FROM_TEXT);
  sim-script.in      CMusen SIMULATOR job with @TYPE@ (CPU or GPU), @END_TIME@, @SAVING_STEP@ and
                     @RESULT@ left for device-run.sh to fill in; it monitors the piston force
                     (piston-TYPE.csv: time, total force on the piston at every saving step);
  scene-info.txt     what was written (counts, wall positions, the full-compaction end time).

The compaction is bpmcal's (solver/scenario/protocol.cc): the bottom plate at the lowest particle
bottom, the piston at the highest particle top plus initial_gap_m (0 -> 0.1 r_max), moving along -z
at piston_velocity_m_s; the full run ends after the piston has travelled gap + max_displacement_m.
Mapping of laws and parameters: docs/musen.md (read there in the import direction). Where bpmcal and
MUSEN differ the choice is printed and written to scene-info.txt. Python 3 standard library only;
SI units throughout.
"""
import argparse
import json
import math
import os

PLATE_MARGIN = 2.5e-3  # plates extend this far beyond the bead's xy extent (a compacted bead widens)
DOMAIN_MARGIN = 1.0e-3  # MUSEN's simulation domain beyond plates and piston


def f(x):
    return repr(float(x))


def vec(d, key):
    v = d.get(key, {})
    return (float(v.get("x", 0.0)), float(v.get("y", 0.0)), float(v.get("z", 0.0)))


def square(z, half, up):
    """Two triangles covering [-half, half]^2 at height z; MUSEN's normal (p2-p1)x(p3-p1) is +z if up."""
    a, b, c, d = (-half, -half, z), (half, -half, z), (half, half, z), (-half, half, z)
    t = [(a, b, c), (a, c, d)]
    return t if up else [(p, r, q) for p, q, r in t]


def material(scene, index, default_index):
    return scene["materials"][index if index is not None else default_index]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--spec", required=True)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    spec = json.load(open(a.spec))
    scene = json.load(open(a.scene))
    scene = scene.get("scene", scene)
    sc = spec["scenario"]
    comp = sc["compaction"]
    notes = []

    parts, bonds = scene["particles"], scene["bonds"]
    if not parts or not bonds:
        raise SystemExit("bead_to_musen: the scene has no explicit particles or bonds "
                         "(run `bpmcal-sim generate` first)")
    if scene.get("walls"):
        raise SystemExit("bead_to_musen: scenes with their own walls are not handled")
    if any(p.get("material", 0) != 0 for p in parts):
        raise SystemExit("bead_to_musen: only one particle material is handled")
    pm = scene["materials"][0]
    wm = scene["materials"][int(comp.get("piston_material", 0))]
    law = scene["bond_law"]
    pc, wc = scene["particle_contact"], scene["wall_contact"]
    if pc != wc:
        raise SystemExit("bead_to_musen: particle and wall contact laws differ; not handled")
    if law.get("elastic_only") or law.get("viscous_damping"):
        raise SystemExit("bead_to_musen: only the elasto-plastic (aerogel) bond law is handled")
    g = vec(scene, "gravity_m_s2")

    x = [vec(p, "position_m") for p in parts]
    r = [float(p["radius_m"]) for p in parts]
    if any(any(vec(p, k)) for p in parts for k in ("velocity_m_s", "angular_velocity_rad_s")):
        notes.append("particle velocities are not written (MUSEN starts at rest here)")
    bottom = min(xi[2] - ri for xi, ri in zip(x, r))
    top = max(xi[2] + ri for xi, ri in zip(x, r))
    rmax = max(r)
    gap = float(comp.get("initial_gap_m", 0.0)) or 0.1 * rmax
    v = float(comp["piston_velocity_m_s"])
    piston_z = top + gap
    travel = gap + float(sc["stop"]["max_displacement_m"])
    end_time = travel / v
    half = max(max(abs(xi[0]) + ri, abs(xi[1]) + ri) for xi, ri in zip(x, r)) + PLATE_MARGIN
    dt = float(sc["time_step_s"])

    lines = []
    # compounds: 0 density, 7 Young's modulus, 8/9 normal/tangential strength (unused by these
    # models), 10 Poisson ratio
    comps = [("PART", "Particle", pm["density_kg_m3"], pm["youngs_modulus_pa"], pm["poisson_ratio"]),
             ("BOND", "BondMaterial", pm["density_kg_m3"], law["youngs_modulus_pa"], law["poisson_ratio"]),
             ("WALL", "Wall", wm["density_kg_m3"], wm["youngs_modulus_pa"], wm["poisson_ratio"])]
    for key, name, rho, e, nu in comps:
        lines.append(f"32 {key} {name} 0 {f(rho)} 7 {f(e)} 8 1e+11 9 1e+11 10 {f(nu)}")
    keys = [c[0] for c in comps]
    for i, k1 in enumerate(keys):
        for k2 in keys[i:]:
            c = wc if "WALL" in (k1, k2) else pc
            lines.append(f"33 {k1} {k2} 200 {f(c['restitution'])} 201 {f(c['sliding_friction'])} "
                         f"202 {f(c['rolling_friction'])}")
    for i, (xi, ri) in enumerate(zip(x, r)):
        lines.append(f"0 {i} 1 1 5 {f(ri)} {f(ri)} 23 PART 24 0 1e+300 2 0 "
                     f"12 {' '.join(f(c) for c in xi)} 15 0 0 0 16 0 0 0 31 1 0 0 0")
    oid = len(parts)
    for b in bonds:
        i, j = int(b.get("i", 0)), int(b.get("j", 0))
        length = float(b.get("initial_length_m", 0.0)) or math.dist(x[i], x[j])
        lines.append(f"0 {oid} 1 9 5 {i} {j} {f(2.0 * float(b['radius_m']))} {f(length)} 23 BOND "
                     f"24 0 1e+300 2 0 45 0 0 0")
        oid += 1
    # plates: type 14 triangles of compound WALL; 26 is the motion (type, intervals,
    # then per interval t0 t1 v(3) centre(3) omega(3))
    for name, key, z, up, motion in (("Bottom", "GEOM_BOTTOM", bottom, True, "0 0"),
                                      ("Piston", "GEOM_PISTON", piston_z, False,
                                       f"1 1 0 1000 0 0 {f(-v)} 0 0 0 0 0 0")):
        first = oid
        for t in square(z, half, up):
            lines.append(f"0 {oid} 1 14 5 23 WALL 24 0 1e+300 2 0 44 {' '.join(f(c) for p in t for c in p)}")
            oid += 1
        lines.append(f"25 {name} {key} 0 0 0 0 0")
        lines.append(f"26 {motion}")
        lines.append(f"27 {oid - first} {' '.join(str(k) for k in range(first, oid))}")
    m = half + DOMAIN_MARGIN
    lines.append(f"22 {f(-m)} {f(-m)} {f(bottom - DOMAIN_MARGIN)} {f(m)} {f(m)} {f(piston_z + DOMAIN_MARGIN)}")
    lines += ["28 0 0 0 0 0 0 0 0 0 0", "29 0", "30 0"]

    # bonded contact: MUSEN knows only "always" (YES) and "never" (NO) for bonded pairs
    bc = scene.get("bonded_contact", "BONDED_CONTACT_ALWAYS")
    connected = "YES" if bc == "BONDED_CONTACT_ALWAYS" else "NO"
    if bc not in ("BONDED_CONTACT_ALWAYS", "BONDED_CONTACT_NEVER"):
        notes.append(f"bonded_contact {bc} has no MUSEN equivalent: CONNECTED_PP_CONTACT NO "
                     "(bonded pairs never touch while the bond exists)")
    sb = {  # MUSEN's ModelSBAerogel keys; unset tension fields take physics.md's (= MUSEN's) defaults
        "PLASTIC_STRAIN_COMPR": abs(law["yield_strain"]),
        "SOFTNESS_RATIO_COMPR": law["softening_ratio"],
        "HARDNESS_RATIO_COMPR": law["interlocking_ratio"],
        "PLASTIC_STRAIN_TENS": law.get("tension_yield_strain", 0.05),
        "SOFTNESS_RATIO_TENS": law.get("tension_softening_ratio", 0.0),
        "HARDNESS_RATIO_TENS": law.get("tension_interlocking_ratio", 0.1),
        "BREAK_STRAIN_TENS": law.get("break_strain", 0.5),
    }
    os.makedirs(a.out, exist_ok=True)
    open(os.path.join(a.out, "scene.txt"), "w").write("\n".join(lines) + "\n")
    open(os.path.join(a.out, "import-script.txt"), "w").write(
        "JOB\nSOURCE_FILE ./scene.txt\nRESULT_FILE ./scene.mdem\nCOMPONENT IMPORT_FROM_TEXT\n")
    sim = [
        "JOB", "SOURCE_FILE ./scene.mdem", "RESULT_FILE ./@RESULT@", "COMPONENT SIMULATOR",
        "SIMULATOR_TYPE @TYPE@",
        "MODEL_PP ModelPPHertzMindlin", "MODEL_PW ModelPWHertzMindlin", "MODEL_SB ModelSBAerogel",
        "MODEL_SB_PARAMS " + " ".join(f"{k} {f(val)}" for k, val in sb.items()),
        f"CONNECTED_PP_CONTACT {connected}",
        f"SIMULATION_STEP {f(dt)}", "VARIABLE_TIME_STEP NO",
        "END_TIME @END_TIME@", "SAVING_STEP @SAVING_STEP@",
        f"EXT_ACCEL {' '.join(f(c) for c in g)}",
        # the piston force at every saving step: a check that the run did the physics
        "MONITOR GeometriesAnalyzer ForceTotal Piston ./piston-@TYPE@.csv",
    ]
    open(os.path.join(a.out, "sim-script.in"), "w").write("\n".join(sim) + "\n")
    info = [
        f"particles {len(parts)}", f"bonds {len(bonds)}", f"time_step_s {f(dt)}",
        f"bottom_z_m {f(bottom)}", f"piston_z_m {f(piston_z)}", f"gap_m {f(gap)}",
        f"piston_velocity_m_s {f(v)}", f"plate_half_width_m {f(half)}",
        f"full_end_time_s {f(end_time)}", f"full_steps {round(end_time / dt)}",
    ] + [f"note {n}" for n in notes]
    open(os.path.join(a.out, "scene-info.txt"), "w").write("\n".join(info) + "\n")
    print("\n".join(info))


if __name__ == "__main__":
    main()
