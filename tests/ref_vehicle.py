#!/usr/bin/env python3
"""limber vehicle assemble (docs/vehicle-file.md) against the references it must match.

1. The test vehicle's data file examples/vehicles/test_vehicle.json, assembled to XML and to
   JSON, reproduces the hand-written diagrams/vehicle_pitch.xml (docs/physics/test-vehicle.md):
   every logged signal of the two runs agrees within 1e-9 (absolute, each signal scaled by its
   largest magnitude when that is above 1), and the XML and JSON assemblies run identically.
2. The ascent example examples/vehicles/ascent_vehicle.json: its vertical rise against the
   closed form of constant thrust under uniform gravity, then the attitude on the program
   through max-q.
3. schemas/vehicle.schema.json (hand-written) accepts every vehicle file in examples/vehicles/
   and refuses each file of tests/bad_vehicle/ whose fault a schema can express (the others,
   listed below, are limber's own rules: lengths per station, stations on the structure,
   references between sections, names taken twice, JSON syntax).

Run as: python3 ref_vehicle.py LIMBER SOURCE_DIR (Debian's python3, for numpy and jsonschema).
"""
import csv
import glob
import io
import json
import os
import subprocess
import sys
import tempfile

import jsonschema
import numpy as np
from scipy.special import jnp_zeros

limber, src = sys.argv[1], sys.argv[2]
failures = 0
XI1 = float(jnp_zeros(1, 1)[0])  # first zero of J1': the cylinder's first slosh mode


def fail(msg):
    global failures
    failures += 1
    print("FAIL:", msg)


def sh(*args):
    p = subprocess.run([limber, *args], capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"limber {' '.join(args)}: exit {p.returncode}: {p.stderr.strip()}")
    return p.stdout


def table(text):
    rows = list(csv.DictReader(io.StringIO(text)))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]} if rows else {}


# ---- 1. the assembled pitch plane against the hand-written one -------------------------------
# hand-written column -> assembled column
SAME = {"theta": "theta", "alpha": "alpha", "q": "q", "delta": "engine_delta",
        "q_gyro": "gyro", "eta[1]": "eta[1]", "eta[2]": "eta[2]", "slosh[1]": "slosh_state[1]",
        "slosh[2]": "slosh_state[2]", "a_x": "a_x", "qbar": "qbar"}

with tempfile.TemporaryDirectory() as tmp:
    vfile = os.path.join(src, "examples", "vehicles", "test_vehicle.json")
    runs = {}
    for ext in ("xml", "json"):
        out = os.path.join(tmp, "assembled." + ext)
        sh("vehicle", "assemble", vfile, "-o", out)
        sh("check", out)
        runs[ext] = table(sh("run", out))
    # The hand-written file rounds the first zero of J1' to 1.841184 in its m1 (the axial balance
    # and the slosh's axial acceleration), where the Slosh block and the assembler use the
    # exact root: its frozen condition is then off by 6e-7 m/s^2 along x. Compared with the
    # root it should have; the root itself comes from scipy here.
    hand = table(sh("run", os.path.join(src, "diagrams", "vehicle_pitch.xml"),
                    "--set", f"xi1={XI1!r}"))
    a = runs["xml"]
    if not a or not hand or len(a["time"]) != len(hand["time"]):
        fail("the runs have different lengths")
    else:
        worst = 0.0
        for h, k in SAME.items():
            scale = max(1.0, float(np.max(np.abs(hand[h]))))
            err = float(np.max(np.abs(a[k] - hand[h]))) / scale
            worst = max(worst, err)
            if not err <= 1e-9:
                fail(f"{k} differs from vehicle_pitch.xml's {h} by {err:.3g}")
        print(f"assembled test vehicle vs vehicle_pitch.xml: {len(SAME)} signals, "
              f"{len(a['time'])} rows, largest difference {worst:.3g}")
        if np.max(np.abs(hand["q_gyro"])) < 1e-4:
            fail("the reference run shows no motion: the comparison would prove nothing")
    if runs["json"].keys() != a.keys() or any(
            not np.array_equal(runs["json"][k], a[k]) for k in a):
        fail("the JSON assembly does not run like the XML one")

# ---- 1b. bending given as a compliance matrix instead of EI ------------------------------------
# The cantilever (clamped at the first station) influence coefficients of a uniform beam,
# C_ij = x_i^2 (3 x_j - x_i) / (6 EI) for x_i <= x_j (x measured from the clamp), written into
# the vehicle file instead of EI: FlexBeam projects a given compliance onto the free-free body
# as it does the one it integrates from EI, so both runs must agree.
with open(os.path.join(src, "examples", "vehicles", "test_vehicle.json")) as f:
    tv = json.load(f)
x = np.array(tv["stations"], dtype=float) - tv["stations"][0]
EI = tv["structure"].pop("EI")
lo, hi = np.minimum.outer(x, x), np.maximum.outer(x, x)
C = lo**2 * (3 * hi - lo) / (6 * EI)
tv["structure"]["compliance"] = C.tolist()
with tempfile.TemporaryDirectory() as tmp:
    vfile = os.path.join(tmp, "compliance.json")
    with open(vfile, "w") as f:
        json.dump(tv, f)
    out = os.path.join(tmp, "compliance.xml")
    sh("vehicle", "assemble", vfile, "-o", out)
    comp = table(sh("run", out))
if comp and a:
    worst = 0.0
    for k in SAME.values():
        scale = max(1.0, float(np.max(np.abs(a[k]))))
        worst = max(worst, float(np.max(np.abs(comp[k] - a[k]))) / scale)
    print(f"bending from a compliance matrix vs from EI: largest difference {worst:.3g}")
    if not worst <= 1e-9:
        fail("the compliance matrix and EI give different vehicles")

# ---- 2. the ascent: its vertical rise in closed form, then the program followed -------------
# Vertical with delta = 0 the body's axial force is T - m1 T/(M0 + m1) - M0 g (the slosh mass
# rides on the specific force T/(M0 + m1)), so u' = T/(M0 + m1) - g exactly: V = V0 + a t,
# h = V0 t + a t^2 / 2 until the pitch-over at 8 s. m1 from NASA SP-106's first-mode mass of
# the upright cylinder (docs/physics/slosh.md), here with numpy and scipy's root.
with open(os.path.join(src, "examples", "vehicles", "ascent_vehicle.json")) as f:
    av = json.load(f)
tank, eng = av["tanks"][0], av["engines"][0]
R, h, rho = tank["radius"], tank["fill"], tank["density"]
xi1 = XI1
m1 = rho * np.pi * R**2 * h * 2 * np.tanh(xi1 * h / R) / ((h / R) * xi1 * (xi1**2 - 1))
M0 = av["structure"]["masses"] * len(av["stations"])
acc = eng["thrust"] / (M0 + m1) - 9.80665
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "ascent.xml")
    sh("vehicle", "assemble", os.path.join(src, "examples", "vehicles", "ascent_vehicle.json"),
       "-o", out)
    asc = table(sh("run", out))
if asc:
    t = asc["time"]
    rise = t <= 8
    V0 = av["flight"]["V"]
    e_v = np.max(np.abs(asc["V"][rise] - (V0 + acc * t[rise])) / (V0 + acc * t[rise]))
    e_h = np.max(np.abs(asc["altitude"][rise] - (V0 * t[rise] + acc * t[rise]**2 / 2)))
    print(f"ascent, vertical rise 0-8 s: max |V - closed form|/V = {e_v:.3g}, "
          f"max |h - closed form| = {e_h:.3g} m (a = {acc:.6f} m/s^2)")
    if not (e_v < 1e-9 and e_h < 1e-6):
        fail("the vertical rise departs from its closed form")
    turn = t >= 15
    track = np.max(np.abs(asc["theta"][turn] - asc["theta_c"][turn]))
    k = int(np.argmax(asc["qbar"]))
    print(f"ascent, 15-150 s: max |theta - theta_c| = {track:.3g} rad; max-q {asc['qbar'][k]:.0f} Pa "
          f"at {t[k]:.1f} s, {asc['altitude'][k]:.0f} m; at 150 s V = {asc['V'][-1]:.0f} m/s, "
          f"h = {asc['altitude'][-1]:.0f} m, theta = {asc['theta'][-1]:.3f} rad")
    if not track < 0.01:
        fail("the ascent does not follow its flight program")
    if not (20 < t[k] < 140 and asc["qbar"][-1] < 0.2 * asc["qbar"][k]):
        fail("no max-q inside the ascent")
    if not (np.all(np.diff(asc["altitude"]) > 0) and asc["theta"][-1] < 0.5):
        fail("the ascent did not climb and turn")

# ---- 3. the schema ------------------------------------------------------------------------------
with open(os.path.join(src, "schemas", "vehicle.schema.json")) as f:
    schema = json.load(f)
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)
good = sorted(glob.glob(os.path.join(src, "examples", "vehicles", "*.json")))
if not good:
    fail("no vehicle files in examples/vehicles")
for path in good:
    with open(path) as f:
        errors = list(validator.iter_errors(json.load(f)))
    for e in errors:
        fail(f"{os.path.basename(path)}: the schema refuses it: {e.message}")
# faults only limber's reader can see (no JSON Schema keyword expresses them)
LIMBER_ONLY = {"syntax_error.json", "wrong_length.json", "off_structure.json",
               "bad_sensor_ref.json", "duplicate_name.json", "stations_order.json",
               "unsymmetric_compliance.json",
               # the spatial model's rules across sections and lengths
               "spatial_key_in_pitch.json", "spatial_no_ixx.json", "propellant_no_isp.json",
               "mass_table_length.json", "mach_row_length.json",
               "fill_table_constant_mass.json", "frozen_variable_mass.json"}
bad = sorted(glob.glob(os.path.join(src, "tests", "bad_vehicle", "*.json")))
for path in bad:
    name = os.path.basename(path)
    if name in LIMBER_ONLY:
        continue
    with open(path) as f:
        doc = json.load(f)
    if validator.is_valid(doc):
        fail(f"{name}: the schema accepts a file limber refuses")
print(f"schema: {len(good)} vehicle files accepted, "
      f"{len(bad) - len(LIMBER_ONLY)} bad files refused")
sys.exit(1 if failures else 0)
