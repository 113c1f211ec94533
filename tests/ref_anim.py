#!/usr/bin/python3
"""The numbers limber animate puts on its pages, against references made another way.

1. The elastic line's slope and curvature at the stations (anim_spline.c, LAPACK dgtsv) against
   scipy.interpolate.CubicSpline with the same end conditions (natural at both ends for
   --boundary free; zero slope at the first station and natural at the last for clamped), on
   random data and uneven stations.
2. The slope of the Fig. 1 run's elastic line against FlexBeam's own `slope` output logged in the
   same run: FlexBeam interpolates each mode shape by the same spline (docs/physics/flex-beam.md),
   and the spline of a sum is the sum of the splines, so the two must agree to rounding although
   one is computed mode by mode (Thomas algorithm, in the block) and the other from the logged w.
3. The flight page's attitude as a quaternion body to NED: from a pitch angle, from 3-2-1 Euler
   angles (against scipy.spatial.transform.Rotation.from_euler('ZYX')) and from a quaternion
   (normalized); the position as north, east, down; the frames' times and rows.

Run as: python3 ref_anim.py path-to-limber source-dir
"""
import json
import os
import re
import subprocess
import sys
import tempfile

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

limber, src = sys.argv[1], sys.argv[2]
failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)
        print("FAIL:", msg)


def run(*args):
    p = subprocess.run([limber, *args], capture_output=True, text=True)
    if p.returncode != 0:
        print("FAIL: limber", " ".join(args), "exited", p.returncode, p.stderr)
        sys.exit(1)
    return p


def page_data(path):
    text = open(path, encoding="utf-8").read()
    m = re.search(r'<script type="application/json" id="limber-data">(.*?)</script>', text, re.S)
    if not m:
        print("FAIL: no limber-data in", path)
        sys.exit(1)
    return json.loads(m.group(1))


def read_csv(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
    return names, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def rel_err(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


tmp = tempfile.mkdtemp(prefix="ref_anim_")

# ---- 1. the spline against scipy --------------------------------------------------------------
rng = np.random.default_rng(12)
st = np.cumsum(rng.uniform(0.5, 3.0, 9))
rows = rng.normal(size=(40, st.size)) * 1e-3
times = np.arange(rows.shape[0]) * 0.05
csv = os.path.join(tmp, "random.csv")
with open(csv, "w") as f:
    f.write("time," + ",".join(f"w[{i + 1}]" for i in range(st.size)) + "\n")
    for t, r in zip(times, rows):
        f.write(repr(float(t)) + "," + ",".join(repr(float(x)) for x in r) + "\n")
stations = ",".join(repr(float(s)) for s in st)
for boundary, bc in (("free", "natural"), ("clamped", ((1, 0.0), (2, 0.0)))):
    out = os.path.join(tmp, f"random_{boundary}.html")
    run("animate", csv, "--bending", "w", "--stations", stations, "--boundary", boundary, "-o", out)
    d = page_data(out)
    check(d["boundary"] == boundary, f"boundary {d['boundary']} != {boundary}")
    check(np.array_equal(d["stations"], st), "stations not written exactly")
    check(np.array_equal(d["w"], rows), f"{boundary}: w not written exactly (shortest round trip)")
    check(np.array_equal(d["t"], times), f"{boundary}: times not written exactly")
    e1 = e2 = 0.0
    for k in range(rows.shape[0]):
        cs = CubicSpline(st, rows[k], bc_type=bc)
        e1 = max(e1, rel_err(d["d1"][k], cs(st, 1)))
        e2 = max(e2, rel_err(d["d2"][k], cs(st, 2)))
    print(f"spline {boundary}: max relative error slope {e1:.2e}, curvature {e2:.2e} (scipy CubicSpline)")
    check(e1 < 1e-12 and e2 < 1e-12, f"{boundary}: spline derivatives differ from scipy: {e1:.2e} {e2:.2e}")

# ---- 2. the Fig. 1 run against FlexBeam's logged slope ------------------------------------------
csv = os.path.join(tmp, "f1.csv")
run("run", os.path.join(src, "diagrams/paper_fig1.xml"), "--log", "beam.slope=slope",
    "--stop-time", "5", "-q", "-o", csv)
names, v = read_csv(csv)
wcols = [names.index(f"w[{i}]") for i in range(1, 12)]
scols = [names.index(f"slope[{i}]") for i in range(1, 12)]
out = os.path.join(tmp, "f1.html")
run("animate", csv, "--bending", "w", "--stations", "0,3,6,9,12,15,18,21,24,27,30",
    "--every", "1", "--diagram", os.path.join(src, "diagrams/paper_fig1.xml"), "-o", out)
d = page_data(out)
check(len(d["t"]) == v.shape[0], f"--every 1: {len(d['t'])} frames for {v.shape[0]} rows")
check(d["unit"] == "m", f"unit of w from the diagram: {d['unit']}")
slope = v[:, scols]
e = rel_err(d["d1"], slope)
print(f"Fig. 1, 0-5 s: slope from the spline of w against FlexBeam's slope: max error {e:.2e} "
      f"of max |slope| {np.max(np.abs(slope)):.3e} rad")
check(e < 1e-9, f"the slope of w differs from FlexBeam's slope output by {e:.2e}")
check(np.max(np.abs(slope)) > 1e-5, "the run has no bending to compare")
# The default frames: every row up to 500, spread evenly from the first row to the last.
out = os.path.join(tmp, "f1_default.html")
run("animate", csv, "--bending", "w", "--stations", "0,3,6,9,12,15,18,21,24,27,30", "-o", out)
d = page_data(out)
want = np.rint(np.arange(500) * (v.shape[0] - 1) / 499).astype(int)
check(np.array_equal(d["t"], v[want, 0]), "default frames are not 500 rows spread evenly")
check(np.array_equal(d["w"], v[want][:, wcols]), "default frames' w are not their rows' w")

# ---- 3. attitude and position ----------------------------------------------------------------
n = 30
eul = np.column_stack([rng.uniform(-3, 3, n), rng.uniform(-1.5, 1.5, n), rng.uniform(-3, 3, n)])
quat = rng.normal(size=(n, 4)) * 3
pos = rng.normal(size=(n, 3)) * 100
csv = os.path.join(tmp, "att.csv")
cols = (["theta"] + [f"eul[{i}]" for i in (1, 2, 3)] + [f"q[{i}]" for i in (1, 2, 3, 4)] +
        [f"pos[{i}]" for i in (1, 2, 3)] + ["x_e", "z_e", "psi"])
with open(csv, "w") as f:
    f.write("time," + ",".join(cols) + "\n")
    for k in range(n):
        vals = [k * 0.1, eul[k, 1], *eul[k], *quat[k], *pos[k], pos[k, 0], pos[k, 2], eul[k, 0]]
        f.write(",".join(repr(float(x)) for x in vals) + "\n")


def flight(att, extra):
    out = os.path.join(tmp, "fl.html")
    run("animate", csv, "--flight", "--attitude", att, "--body", "0:30", "--three",
        "/usr/share/javascript/three", *extra, "-o", out)
    return page_data(out)


def same_rotation(qa, qb):
    """quaternions equal up to their sign (q and -q are one rotation)"""
    qa, qb = np.asarray(qa), np.asarray(qb)
    return np.max(np.minimum(np.abs(qa - qb), np.abs(qa + qb)).max(axis=1))


if os.path.exists("/usr/share/javascript/three/three.min.js"):
    d = flight("theta", ["--position", "x_e,z_e", "--slosh", "psi"])
    th = eul[:, 1]
    ref = np.column_stack([np.cos(th / 2), 0 * th, np.sin(th / 2), 0 * th])
    e = same_rotation(d["quat"], ref)
    print(f"attitude from theta: max error {e:.2e}")
    check(e < 1e-15, f"quaternion of a pitch angle off by {e:.2e}")
    check(np.array_equal(np.asarray(d["pos"]), np.column_stack([pos[:, 0], 0 * th, pos[:, 2]])),
          "position x_e,z_e is not (north, 0, down)")
    check(np.array_equal(d["slosh"], eul[:, 0]), "slosh angle not written exactly")
    d = flight("eul", ["--position", "pos"])
    r = Rotation.from_euler("ZYX", np.column_stack([eul[:, 2], eul[:, 1], eul[:, 0]]))
    xyzw = r.as_quat()
    ref = np.column_stack([xyzw[:, 3], xyzw[:, :3]])
    e = same_rotation(d["quat"], ref)
    print(f"attitude from 3-2-1 Euler angles: max error {e:.2e} (scipy Rotation.from_euler('ZYX'))")
    check(e < 1e-14, f"quaternion of Euler angles off by {e:.2e}")
    check(np.array_equal(np.asarray(d["pos"]), pos), "position vector not written exactly")
    d = flight("q", [])
    ref = quat / np.linalg.norm(quat, axis=1)[:, None]
    e = same_rotation(d["quat"], ref)
    check(e < 1e-15, f"normalized quaternion off by {e:.2e}")
    check(d["pos"] is None, "no --position: pos is not null")
else:
    print("note: no three.js (Debian libjs-three): the flight page's numbers are not checked")

if failures:
    sys.exit(1)
print("ref_anim: ok")
