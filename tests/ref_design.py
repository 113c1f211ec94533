#!/usr/bin/env python3
"""`limber lti lqr | kalman | lqg | reduce --block` against designs computed here with scipy.

The plant (3 states, 2 inputs, 2 outputs, a nonzero D and a nonzero operating point) is written
as a lin.json. The reference gains come from scipy.linalg.solve_continuous_are (a different
Riccati solver from limber's Schur method): K = R^-1 B' X, L = P C' V^-1 with the dual equation.
From them the reference blocks are formed as docs/lti.md "Design to diagram" states them:
  lqr     u = u0 - K (x - x0)                             (no states: a Gain)
  kalman  xhat' = (A - L C) xhat + (B - L D) (u - u0) + L (y - y0), out x0 + xhat
  lqg     xhat' = (A - B K - L C + L D K) xhat + L (y - y0), u = u0 - K xhat
Checks:
  1. every matrix in the written file equals the reference to 1e-9 relative, and (the file is
     exact) bit for bit the matrices of the regulator lin.json `lti lqg -o` writes;
  2. each block, included with <subsystem src=> in a harness diagram and driven by steps, run
     by `limber run` (rk4, h = 1e-3), reproduces the exact response of the reference: a
     piecewise-constant input is integrated exactly by the zero-order-hold map
     expm([A B; 0 0] h) (scipy.linalg.expm), to 1e-8;
  3. `lti reduce --order 2 --block` of the regulator: the block reproduces the reduced lin.json's
     own exact response, keeps the regulator's ports (y in, u out), and both .xml and .json work;
  4. `lti lqg --block --ts 0.05`: the DiscreteStateSpace equals scipy.signal.cont2discrete
     (zoh) to 1e-9, and its run equals the continuous block's exact response at the samples.
Run as: python3 ref_design.py LIMBER SOURCE_DIR (Debian's python3, for numpy and scipy).
"""
import csv
import io
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

import numpy as np
from scipy import linalg

limber, src = os.path.abspath(sys.argv[1]), sys.argv[2]
failures = 0
checks = 0


def check(name, ok, detail=""):
    global failures, checks
    checks += 1
    if not ok:
        failures += 1
        print("FAIL:", name, detail)


A = np.array([[0.0, 1, 0], [2, -0.5, 1], [0, 0, -3]])
B = np.array([[0.0, 0], [1, 0.5], [0, 2]])
C = np.array([[1.0, 0, 0], [0, 1, 0.2]])
D = np.array([[0.0, 0], [0.1, 0]])
x0, u0, y0 = np.array([0.1, 0, 0.3]), np.array([0.2, -0.1]), np.array([0.1, 0.05])
Q, R = np.diag([1.0, 2, 3]), np.diag([0.5, 1.0])
W, V = np.eye(3), np.diag([0.1, 0.2])

X = linalg.solve_continuous_are(A, B, Q, R)
K = np.linalg.solve(R, B.T @ X)
P = linalg.solve_continuous_are(A.T, C.T, W, V)
L = P @ C.T @ np.linalg.inv(V)
ref = {
    "lqr": dict(A=np.zeros((0, 0)), B=np.zeros((0, 3)), C=np.zeros((2, 0)), D=-K,
                uin=x0, yout=u0),
    "kalman": dict(A=A - L @ C, B=np.hstack([B - L @ D, L]), C=np.eye(3), D=np.zeros((3, 4)),
                   uin=np.concatenate([u0, y0]), yout=x0),
    "lqg": dict(A=A - B @ K - L @ C + L @ D @ K, B=L, C=-K, D=np.zeros((2, 2)), uin=y0, yout=u0),
}

work = tempfile.mkdtemp(prefix="ref_design.")
os.chdir(work)
plant = {"model": "ref_design_plant", "models": [{
    "t": 1.5, "states": ["p.a", "p.b", "p.c"], "inputs": ["u1", "u2"], "outputs": ["y1", "y2"],
    "A": A.tolist(), "B": B.tolist(), "C": C.tolist(), "D": D.tolist(),
    "x0": x0.tolist(), "u0": u0.tolist(), "y0": y0.tolist()}]}
with open("plant.lin.json", "w") as f:
    json.dump(plant, f)
lqr_w, kalman_w = ["--q", "1,2,3", "--r", "0.5,1"], ["--w", "1", "--v", "0.1,0.2"]
weights = {"lqr": lqr_w, "kalman": kalman_w, "lqg": lqr_w + kalman_w}


def lim(*args):
    r = subprocess.run([limber, *args], capture_output=True, text=True)
    if r.returncode != 0:
        print("FAIL: limber", " ".join(args), "exit", r.returncode, r.stderr)
        sys.exit(1)
    return r


def matrices(path):
    """The numbers of the written block file: {param name: array} of the core block, and the
    Constant values by block name; parsed from XML or JSON text without limber."""
    text = open(path).read()
    if path.endswith(".json"):
        doc = json.loads(text)
        params = {}
        for name, blk in doc["blocks"].items():
            for k, v in blk.get("params", {}).items():
                params[(name, k)] = v
    else:
        params = {}
        for blk in re.finditer(r'<block name="([^"]+)" type="[^"]+">(.*?)</block>', text, re.S):
            for k, v in re.findall(r'<param name="([^"]+)" value="([^"]*)"/>', blk.group(2)):
                params[(blk.group(1), k)] = v

    def parse(v):
        rows = [r.split() for r in str(v).strip("[]").split(";")]
        return np.array([[float(x) for x in r] for r in rows if r])
    return {k: parse(v) for k, v in params.items() if k[1] in ("A", "B", "C", "D", "K", "value")}


def zoh_response(sysm, t, u):
    """Exact response at the times t of x' = A x + B u, y = C x + D u, x(0) = 0, to the input u
    (rows per time) held constant over each interval [t_k, t_k+1)."""
    a, b, c, d = sysm["A"], sysm["B"], sysm["C"], sysm["D"]
    n, m = a.shape[0], b.shape[1]
    x = np.zeros(n)
    ys = []
    for k in range(len(t)):
        ys.append(c @ x + d @ u[k] if n else d @ u[k])
        if k + 1 < len(t) and n:
            h = t[k + 1] - t[k]
            M = np.zeros((n + m, n + m))
            M[:n, :n], M[:n, n:] = a, b
            E = linalg.expm(M * h)
            x = E[:n, :n] @ x + E[:n, n:] @ u[k]
    return np.array(ys)


def run_harness(block, inports, steps, out):
    """Include block through src= and drive each inport by a Step (time, before, after); return
    the time column, the input (rows) and the logged outport."""
    lines = ['<diagram schema="1" name="harness">',
             '  <simulation stop_time="3" solver="rk4" step="1e-3" output_step="0.01"/>',
             '  <subsystem name="blk" src="%s"/>' % block]
    for name, (tt, before, after) in zip(inports, steps):
        fmt = lambda v: "[" + " ".join(repr(float(x)) for x in v) + "]"
        lines.append('  <block name="in_%s" type="Step"><param name="time" value="%r"/>'
                     '<param name="before" value="%s"/><param name="after" value="%s"/></block>'
                     % (name, tt, fmt(before), fmt(after)))
        lines.append('  <connect from="in_%s.y" to="blk.%s"/>' % (name, name))
    lines.append('  <log signal="blk.%s" name="out"/>' % out)
    lines.append("</diagram>")
    with open("harness.xml", "w") as f:
        f.write("\n".join(lines) + "\n")
    r = lim("run", "harness.xml")
    rows = list(csv.reader(io.StringIO(r.stdout)))
    data = np.array([[float(x) for x in row] for row in rows[1:]])
    t = data[:, 0]
    u = []
    for tk in t:
        u.append(np.concatenate([np.array(after if tk >= tt - 1e-12 else before, dtype=float)
                                 for (tt, before, after) in steps]))
    return t, np.array(u), data[:, 1:]


def block_response(sysm, t, u):
    """The block with its operating point: yout + G (u - uin)."""
    return sysm["yout"] + zoh_response(sysm, t, u - sysm["uin"])


# 1 + 2: the three designs, in both formats.
for kind, ext in (("lqr", "json"), ("kalman", "xml"), ("lqg", "xml"), ("lqg", "json")):
    name = "%s_block.%s" % (kind, ext)
    r = lim("lti", kind, "plant.lin.json", *weights[kind], "--block", name, "-o", kind + ".out")
    got = matrices(name)
    rf = ref[kind]
    core = "gain" if kind == "lqr" else "ss"
    keys = [("D", "K")] if kind == "lqr" else [(k, k) for k in "ABCD"]
    for rk, fk in keys:
        g = got.get((core, fk))
        ok = g is not None and g.shape == rf[rk].shape and np.allclose(
            g, rf[rk], rtol=1e-9, atol=1e-9 * max(1, np.abs(rf[rk]).max()))
        check("%s %s: %s equals the scipy design" % (name, core, fk), ok,
              "\n%s\nvs\n%s" % (g, rf[rk]))
    ports = {"lqr": (["x"], "u"), "kalman": (["u", "y"], "xhat"), "lqg": (["y"], "u")}[kind]
    check("%s names its ports" % name, all(('"%s"' % p) in open(name).read()
                                              for p in ports[0] + [ports[1]]))
    if kind == "lqg":
        reg = json.load(open("lqg.out"))["models"][0]
        for k in "ABCD":
            check("%s %s is exactly the regulator lin.json's" % (name, k),
                  np.array_equal(got[("ss", k)], np.array(reg[k], dtype=float).reshape(
                      got[("ss", k)].shape)))
        check("regulator lin.json: inputs are the measurements, outputs the commands",
              reg["inputs"] == ["y1", "y2"] and reg["outputs"] == ["u1", "u2"]
              and reg["u0"] == y0.tolist() and reg["y0"] == u0.tolist())
    widths = {"x": 3, "u": 2, "y": 2}
    steps = []
    for i, p in enumerate(ports[0]):
        base = {"x": x0, "u": u0, "y": y0}[p]
        steps.append((0.25 + 0.5 * i, base, base + np.linspace(0.3, -0.2, widths[p])))
    t, u, y = run_harness(name, ports[0], steps, ports[1])
    yr = block_response(rf, t, u)
    err = np.abs(y - yr).max()
    check("%s run by limber reproduces the exact response (max err %.2e)" % (name, err),
          err < 1e-8 and np.abs(yr - rf["yout"]).max() > 1e-2)

# 3: reduce the regulator.
lim("lti", "lqg", "plant.lin.json", *weights["lqg"], "-o", "reg.lin.json")
for ext in ("xml", "json"):
    name = "red.%s" % ext
    r = lim("lti", "reduce", "reg.lin.json", "--order", "2", "--block", name, "-o", "red.lin.json")
    red = json.load(open("red.lin.json"))["models"][0]
    rs = dict(A=np.array(red["A"]), B=np.array(red["B"]), C=np.array(red["C"]),
              D=np.array(red["D"]), uin=np.array(red["u0"]), yout=np.array(red["y0"]))
    check("%s keeps the regulator's ports" % name,
          '"y"' in open(name).read() and '"u"' in open(name).read() and rs["A"].shape == (2, 2))
    t, u, y = run_harness(name, ["y"], [(0.25, y0, y0 + np.array([0.3, -0.2]))], "u")
    yr = block_response(rs, t, u)
    err = np.abs(y - yr).max()
    check("%s run by limber reproduces the reduced model's exact response (max err %.2e)"
          % (name, err), err < 1e-8 and np.abs(yr - u0).max() > 1e-2)

# 4: --ts: the lqg regulator as a DiscreteStateSpace, against scipy.signal.cont2discrete (zoh);
# run by limber with steps on the sample grid, at the sample instants it equals the continuous
# block's exact response (the input is held over each period either way).
from scipy import signal
h = 0.05
ad, bd, cd, dd, _ = signal.cont2discrete((ref["lqg"]["A"], ref["lqg"]["B"], ref["lqg"]["C"],
                                          ref["lqg"]["D"]), h, method="zoh")
r = lim("lti", "lqg", "plant.lin.json", *weights["lqg"], "--block", "dlqg.xml", "--ts", str(h),
        "-o", "dlqg.out")
got = matrices("dlqg.xml")
for k, v in (("A", ad), ("B", bd), ("C", cd), ("D", dd)):
    g = got.get(("ss", k))
    check("dlqg.xml %s equals scipy's zoh discretization" % k,
          g is not None and g.shape == v.shape and np.allclose(g, v, rtol=1e-9, atol=1e-12),
          "\n%s\nvs\n%s" % (g, v))
check("dlqg.xml is a DiscreteStateSpace with sample_time 0.05",
      'type="DiscreteStateSpace"' in open("dlqg.xml").read()
      and '<param name="sample_time" value="0.05"/>' in open("dlqg.xml").read())
t, u, y = run_harness("dlqg.xml", ["y"], [(0.25, y0, y0 + np.array([0.3, -0.2]))], "u")
yr = block_response(ref["lqg"], t, u)
on_grid = np.abs(t / h - np.round(t / h)) < 1e-9
err = np.abs(y[on_grid] - yr[on_grid]).max()
check("dlqg.xml run by limber equals the exact response at the sample instants (max err %.2e)"
      % err, err < 1e-9 and on_grid.sum() > 50)

# Bad input: a --block name without .xml/.json, and --block on a command that has no design.
for args, what in ((["lti", "lqr", "plant.lin.json", "--block", "k.txt"], ".xml or .json"),
                   (["lti", "lqr", "plant.lin.json", "--ts", "0.1"], "--ts needs"),
                   (["lti", "lqr", "plant.lin.json", "--block", "k.xml", "--ts", "-1"], "--ts needs"),
                   (["lti", "poles", "plant.lin.json", "--block", "k.xml"], "unknown option '--block'")):
    r = subprocess.run([limber, *args], capture_output=True, text=True)
    check("%s: exit 2 with a message" % " ".join(args),
          r.returncode == 2 and what in r.stderr, r.stderr)

os.chdir("/")
shutil.rmtree(work)
print("ref_design: %d checks, %d failures" % (checks, failures))
sys.exit(1 if failures else 0)
