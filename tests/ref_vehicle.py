#!/usr/bin/env python3
"""limber vehicle assemble (docs/vehicle-file.md) against the references it must match.

1. The test vehicle's data file examples/vehicles/test_vehicle.json, assembled to XML and to
   JSON, reproduces the hand-written diagrams/vehicle_pitch.xml (docs/physics/test-vehicle.md):
   every logged signal of the two runs agrees within 1e-9 (absolute, each signal scaled by its
   largest magnitude when that is above 1), and the XML and JSON assemblies run identically.
2. schemas/vehicle.schema.json (hand-written) accepts every vehicle file in examples/vehicles/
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

limber, src = sys.argv[1], sys.argv[2]
failures = 0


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
    hand = table(sh("run", os.path.join(src, "diagrams", "vehicle_pitch.xml")))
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

# ---- 2. the schema ------------------------------------------------------------------------------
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
               "bad_sensor_ref.json", "duplicate_name.json", "stations_order.json"}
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
