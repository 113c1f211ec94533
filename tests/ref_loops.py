#!/usr/bin/env python3
"""Nonlinear algebraic loops (tests/loops/*.xml) against scipy.optimize.

Each diagram is a loop y = g(y); its equations are written again here, the reference solution
comes from scipy (brentq on a bracket for one unknown, fsolve for several, checked to be a
root), and limber's logged values must match it. For the loops meant to exercise the line
search and the fallbacks, plain undamped Newton from the same start (0) with exact derivatives
is run here too and must fail, so that the diagram really is one plain Newton cannot solve.

Run as: python3 ref_loops.py LIMBER SOURCE_DIR (Debian's python3, for numpy and scipy).
"""
import csv
import math
import os
import re
import subprocess
import sys
import tempfile
import warnings

import numpy as np
from scipy import optimize

# Plain Newton is expected to overflow on the diagrams built to defeat it, and fsolve warns when
# it cannot improve on a root that is already exact: neither is a failure here.
warnings.simplefilter("ignore", RuntimeWarning)

limber, src = sys.argv[1], sys.argv[2]
loops = os.path.join(src, "tests", "loops")
failures = 0


def fail(msg):
    global failures
    failures += 1
    print("FAIL:", msg)


def run(name, *extra):
    """Run a diagram; returns (rows as dicts of floats, the --stats line)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.csv")
        p = subprocess.run([limber, "run", os.path.join(loops, name), "-o", out, "--stats",
                            *extra], capture_output=True, text=True)
        if p.returncode != 0:
            fail(f"{name}: exit {p.returncode}: {p.stderr.strip()}")
            return [], ""
        with open(out) as f:
            rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    return rows, p.stderr.strip()


def iters(stats):
    m = re.search(r"\(([0-9.]+) iterations mean, (\d+) max\)", stats)
    return (float(m.group(1)), int(m.group(2))) if m else (float("nan"), -1)


def plain_newton(F, J, z0, n_iter=50):
    """Undamped Newton with exact derivatives; the root, or None when it does not converge."""
    z = np.array(z0, dtype=float)
    for _ in range(n_iter):
        f = np.atleast_1d(F(z))
        if np.max(np.abs(f)) <= 1e-12:
            return z
        try:
            z = z - np.linalg.solve(np.atleast_2d(J(z)), f)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(z)):
            return None
    return None


# name, residual F(z) = g(z) - z, its Jacobian, the reference, whether plain Newton must fail,
# the logged columns.
def cardano(p, q):
    """The real root of z^3 + p z + q = 0 when it has one real root (4 p^3 + 27 q^2 > 0)."""
    d = math.sqrt(q * q / 4 + p ** 3 / 27)
    return np.cbrt(-q / 2 + d) + np.cbrt(-q / 2 - d)


scalar_cases = [
    # y = 1 - y^3: F = 1 - z^3 - z; plain Newton converges (the "5 steps").
    ("self_cubic.xml", lambda z: 1 - z ** 3 - z, lambda z: -3 * z ** 2 - 1, False,
     cardano(1.0, -1.0), (0.0, 1.0)),
    # y = y + atan(5 (2 - y)): F = atan(5 (2 - z)); Newton from 0 diverges.
    ("atan.xml", lambda z: np.arctan(5 * (2 - z)), lambda z: -5 / (1 + 25 * (2 - z) ** 2), True,
     2.0, (0.0, 3.0)),
    # y = 3 y - y^3 - 2: F = -(z^3 - 2 z + 2); Newton from 0 cycles 0, 1, 0, ...
    ("newton_cycle.xml", lambda z: 2 * z - z ** 3 - 2, lambda z: 2 - 3 * z ** 2, True,
     cardano(-2.0, 2.0), (-3.0, 0.0)),
    # y = y + 8 - y^3: F = 8 - z^3, F'(0) = 0.
    ("flat_start.xml", lambda z: 8 - z ** 3, lambda z: -3 * z ** 2, True, 2.0, (0.0, 3.0)),
]

for name, F, J, newton_fails, closed, bracket in scalar_cases:
    ref = optimize.brentq(lambda z: float(F(z)), *bracket, xtol=1e-15, rtol=1e-15)
    if abs(ref - closed) > 1e-12:
        fail(f"{name}: brentq {ref!r} and the closed form {closed!r} disagree")
    pn = plain_newton(lambda z: F(z[0]), lambda z: J(z[0]), [0.0])
    if newton_fails and pn is not None and abs(pn[0] - ref) < 1e-8:
        fail(f"{name}: plain Newton from 0 converges, so the diagram does not exercise the "
             "line search or the fallback")
    if not newton_fails and (pn is None or abs(pn[0] - ref) > 1e-8):
        fail(f"{name}: plain Newton from 0 should converge here")
    rows, stats = run(name)
    err = max((abs(r["y"] - ref) for r in rows), default=math.inf)
    mean, mx = iters(stats)
    print(f"{name}: y = {ref:.15g} (brentq), max error {err:.2g}; plain Newton from 0 "
          f"{'fails' if pn is None or abs(pn[0] - ref) > 1e-8 else 'converges'}; limber: "
          f"{mx} iterations in the first solve, {mean:.2f} mean")
    # The loop solver's test is on the tear residual (loop_rtol 1e-10): the logged g(z) is
    # within a few 1e-10 of the root; 1e-8 leaves room for |g'| up to 100.
    if not err <= 1e-8:
        fail(f"{name}: limber's y is {err:.3g} from the reference")

# y1^3 + y2^3 = 9, y1 - y2 = 1, written as y = y + F(y): the only real solution is (2, 1).
def F_flat(z):
    return np.array([9 - z[0] ** 3 - z[1] ** 3, z[0] - z[1] - 1])


def J_flat(z):
    return np.array([[-3 * z[0] ** 2, -3 * z[1] ** 2], [1.0, -1.0]])


ref = optimize.fsolve(F_flat, [1.5, 0.5], fprime=J_flat, xtol=1e-14)
if np.max(np.abs(F_flat(ref))) > 1e-12 or np.max(np.abs(ref - [2, 1])) > 1e-12:
    fail(f"vector_flat.xml: fsolve gives {ref}")
pn = plain_newton(F_flat, J_flat, [0.0, 0.0])
if pn is not None:
    fail("vector_flat.xml: plain Newton from 0 converges")
rows, stats = run("vector_flat.xml")
err = max((max(abs(r["y1"] - ref[0]), abs(r["y2"] - ref[1])) for r in rows), default=math.inf)
mean, mx = iters(stats)
print(f"vector_flat.xml: y = ({ref[0]:.15g}, {ref[1]:.15g}) (fsolve), max error {err:.2g}; "
      f"plain Newton from 0 fails (singular Jacobian); limber: {mx} iterations in the first "
      f"solve, {mean:.2f} mean")
if not err <= 1e-8:
    fail(f"vector_flat.xml: limber is {err:.3g} from the reference")

# y1^2 + y2^2 = 4, y2 = 1 - exp(y1): two solutions; from 0 the Jacobian is singular and the
# gradient of |F|^2 is 0 (a saddle). limber must give one of the two, each found by fsolve.
def F_saddle(z):
    return np.array([4 - z[0] ** 2 - z[1] ** 2, 1 - math.exp(z[0]) - z[1]])


def J_saddle(z):
    return np.array([[-2 * z[0], -2 * z[1]], [-math.exp(z[0]), -1.0]])


roots = [optimize.fsolve(F_saddle, s0, fprime=J_saddle, xtol=1e-14) for s0 in ([-2, 1], [1, -2])]
for rt in roots:
    if np.max(np.abs(F_saddle(rt))) > 1e-12:
        fail(f"vector_saddle.xml: fsolve did not converge: {rt}")
if np.max(np.abs(roots[0] - roots[1])) < 1e-3:
    fail("vector_saddle.xml: fsolve found the same solution twice")
pn = plain_newton(F_saddle, J_saddle, [0.0, 0.0])
if pn is not None:
    fail("vector_saddle.xml: plain Newton from 0 converges")
rows, stats = run("vector_saddle.xml")
err = max((min(max(abs(r["y1"] - rt[0]), abs(r["y2"] - rt[1])) for rt in roots) for r in rows),
          default=math.inf)
mean, mx = iters(stats)
print(f"vector_saddle.xml: solutions ({roots[0][0]:.15g}, {roots[0][1]:.15g}) and "
      f"({roots[1][0]:.15g}, {roots[1][1]:.15g}) (fsolve); limber gives "
      f"({rows[0]['y1'] if rows else math.nan:.15g}, {rows[0]['y2'] if rows else math.nan:.15g}), "
      f"max error {err:.2g}; plain Newton from 0 fails (singular Jacobian); limber: {mx} "
      f"iterations in the first solve")
if not err <= 1e-8:
    fail(f"vector_saddle.xml: limber is {err:.3g} from both solutions")

# y1 = sin t + 0.5 cos y2, y2 = 0.3 y1^3 - 0.2 y2 + t / 10, at every output row.
rows, stats = run("vector_sine.xml")
worst, guess = 0.0, np.zeros(2)
for r in rows:
    t = r["time"]

    def F_sine(z, t=t):
        return np.array([math.sin(t) + 0.5 * math.cos(z[1]) - z[0],
                         0.3 * z[0] ** 3 - 0.2 * z[1] + t / 10 - z[1]])

    sol = optimize.fsolve(F_sine, guess, xtol=1e-14)
    if np.max(np.abs(F_sine(sol))) > 1e-12:
        fail(f"vector_sine.xml: fsolve did not converge at t = {t}")
    guess = sol
    worst = max(worst, abs(r["y1"] - sol[0]), abs(r["y2"] - sol[1]))
mean, mx = iters(stats)
print(f"vector_sine.xml: {len(rows)} rows, max error vs fsolve {worst:.2g}; limber: {mx} "
      f"iterations at most, {mean:.2f} mean")
if len(rows) != 21 or not worst <= 1e-8:
    fail(f"vector_sine.xml: {len(rows)} rows, max error {worst:.3g}")

# y = y^3 through a LoopGuess: the guess picks the solution (-1, 0 or 1).
for g0, want in ((0, 0.0), (0.9, 1.0), (-0.9, -1.0)):
    rows, stats = run("guess.xml", "--set", f"g0={g0}")
    err = max((abs(r["y"] - want) for r in rows), default=math.inf)
    mean, mx = iters(stats)
    print(f"guess.xml with g0 = {g0}: y = {want} expected, max error {err:.2g}; limber: {mx} "
          f"iterations in the first solve")
    if not err <= 1e-8:
        fail(f"guess.xml with g0 = {g0}: y is {err:.3g} from {want}")

print("ref_loops:", "OK" if failures == 0 else f"{failures} failures")
sys.exit(1 if failures else 0)
