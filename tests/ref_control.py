#!/usr/bin/env python3
"""The control blocks (blocks/control) against scipy, on the examples of docs/examples/control.

1. sweep_filters.xml: the Chirp against scipy.signal.chirp (an independent sweep: scipy's
   cosine with phi = -90 degrees is our sine; linear and logarithmic), and the Notch and the
   filtered PID against their transfer functions realized by scipy.signal.tf2ss and integrated
   by scipy.integrate.solve_ivp, driven by scipy's sweep:
     Notch  (s^2 + 2 zz w s + w^2) / (s^2 + 2 zp w s + w^2)
     PID    P + I/s + D N s/(s + N) = ((P + D N) s^2 + (P N + I) s + I N) / (s^2 + N s)
2. scheduled_pd_notch.xml: the gain-scheduled PD pitch loop with its bending notch, integrated
   again here with scipy.integrate.solve_ivp from the equations of docs/control-blocks.md: the
   plant's time-varying controllable canonical form with the coefficients interpolated by
   numpy.interp, the notch's canonical form, the PD's filter state, the gains from gains.csv
   read with numpy. Checks that the schedule is continuous in between its points and that the
   CSV next to the diagram is what the block used.

Run as: python3 ref_control.py LIMBER SOURCE_DIR (Debian's python3, for numpy and scipy).
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy import integrate, signal

limber, src = sys.argv[1], sys.argv[2]
examples = os.path.join(src, "docs", "examples", "control")
failures = 0


def fail(msg):
    global failures
    failures += 1
    print("FAIL:", msg)


def run(name):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.csv")
        p = subprocess.run([limber, "run", os.path.join(examples, name), "-o", out],
                           capture_output=True, text=True)
        if p.returncode != 0:
            fail(f"{name}: exit {p.returncode}: {p.stderr.strip()}")
            return None
        with open(out) as f:
            rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def check(name, got, want, tol):
    err = float(np.max(np.abs(got - want)))
    print(f"{name}: max |limber - scipy| = {err:.3g} (tolerance {tol:g})")
    if not err <= tol:
        fail(f"{name}: {err:.3g} > {tol:g}")


# ---- 1. sweep through the notch and the PID -------------------------------------------------
d = run("sweep_filters.xml")
if d is not None:
    t = d["time"]
    lin = signal.chirp(t, f0=0.1, t1=20, f1=6, method="linear", phi=-90)
    log = signal.chirp(t, f0=0.1, t1=20, f1=6, method="logarithmic", phi=-90)
    check("Chirp linear vs scipy.signal.chirp", d["sweep"], lin, 1e-9)
    check("Chirp log vs scipy.signal.chirp", d["logsweep"], log, 1e-9)
    w, zz, zp = 15.0, 0.05, 0.5
    P, I, D, N = 2.0, 1.5, 0.3, 40.0
    cases = [("Notch", [1, 2 * zz * w, w * w], [1, 2 * zp * w, w * w], "linear", "notch"),
             ("PID", [P + D * N, P * N + I, I * N], [1, N, 0], "logarithmic", "pid")]
    for name, num, den, method, key in cases:
        # scipy's own realization of the transfer function (tf2ss), driven by scipy's sweep
        # evaluated at any instant (no sampled input to interpolate), integrated by solve_ivp.
        A, B, C, Dm = signal.tf2ss(num, den)

        def u(tt, method=method):
            return signal.chirp(tt, f0=0.1, t1=20, f1=6, method=method, phi=-90)

        sol = integrate.solve_ivp(lambda tt, x: A @ x + B[:, 0] * u(tt), (0, 20),
                                  np.zeros(A.shape[0]), t_eval=t, rtol=1e-12, atol=1e-14,
                                  method="DOP853")
        y = (C @ sol.y)[0] + Dm[0, 0] * u(t)
        check(f"{name} vs scipy tf2ss + solve_ivp", d[key], y, 1e-7)

# ---- 2. the scheduled PD pitch loop ---------------------------------------------------------
d = run("scheduled_pd_notch.xml")
if d is not None:
    gains = np.genfromtxt(os.path.join(examples, "gains.csv"), delimiter=",", comments="#",
                          skip_header=3)
    tg, Pg, Dg = gains[:, 0], gains[:, 1], gains[:, 3]
    tb = np.array([0, 40, 60, 80, 120.0])
    ab = np.array([0.5, 1.5, 2.5, 1.2, 0.3])  # den rows [1 0 -a]
    b, N, w, zz, zp = 2.0, 50.0, 20.0, 0.02, 0.5

    def rhs(t, x):
        p0, p1, n0, n1, xf = x
        a = np.interp(t, tb, ab)  # held beyond the ends, as the block's clamped table
        theta = b * p1  # y = c x with num [0 0 b] over den [1 0 -a]: c = [0, b]
        notch = theta + 2 * w * (zz - zp) * n0  # d = 1, c = [2 w (zz - zp), 0]
        e = (0.1 if t >= 10 else 0.0) - notch
        P, D = np.interp(t, tg, Pg), np.interp(t, tg, Dg)
        delta = P * e + D * N * (e - xf)
        return [delta + a * p1, p0, theta - 2 * zp * w * n0 - w * w * n1, n0, N * (e - xf)]

    # Integrated piecewise between the step and the breakpoints (the kinks), as the engine
    # lands on them.
    t = d["time"]
    edges = [0, 10, 40, 60, 80, 120]
    x = np.zeros(5)
    theta = np.zeros_like(t)
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (t >= lo) & (t <= hi)
        sol = integrate.solve_ivp(rhs, (lo, hi), x, t_eval=t[sel], rtol=1e-11, atol=1e-13,
                                  method="DOP853")
        theta[sel] = b * sol.y[1]
        x = integrate.solve_ivp(rhs, (lo, hi), x, rtol=1e-11, atol=1e-13, method="DOP853").y[:, -1]
    check("scheduled PD + notch loop: theta vs solve_ivp", d["theta"], theta, 1e-7)

sys.exit(1 if failures else 0)
