#!/usr/bin/env python3
"""`limber lti margins` against an independent crossing search in numpy/scipy.

The reference never unwraps a phase. On a dense log grid (4000 points per decade) it evaluates
L(jw) = C (jwI - A)^-1 B + D by numpy.linalg.solve, finds
  - gain crossovers where |L| - 1 changes sign,
  - phase crossovers where Im L changes sign with Re L < 0 (L real and negative),
refines each by scipy.optimize.brentq on the same function, and adds the two ends of the axis:
w = 0 when L(0) = D - C A^-1 B is finite and negative, w = inf when D < 0. The phase margin is
180 + angle(L) in (-180, 180], the delay margin (pm, plus 360 when negative) / w in radians, and
the closed loop is stable when every eigenvalue of A - B C / (1 + D) has a negative real part.

Models: (1) a batch of four instants of a rigid, aerodynamically unstable vehicle under a PD law
with an actuator, a first-order Pade delay and a lightly damped bending mode, built here by series
connection (its lower gain margin is a/K, the closed form derived in tests/test_lti.c); (1b) the
rigid PD loop with actuator and TransportDelay as a diagram, linearized by `limber linearize
--loop law.y` at the same four (a, K), lower gain margin a/K to 1e-6 relative; (2) the
paper's Fig. 1 vehicle, `limber linearize diagrams/paper_fig1.xml --loop law.y` at t = 2 and 5,
as tools/bootstrap demo does it. Both go through `limber lti margins --all` and the summary, and
the requirement flags and exit code 3 are checked on (1).

Run as: python3 ref_margins.py LIMBER SOURCE_DIR (Debian's python3, for numpy and scipy).
"""
import csv
import io
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy import optimize

limber, src = sys.argv[1], sys.argv[2]
failures = 0
checks = 0


def fail(msg):
    global failures
    failures += 1
    print("FAIL:", msg)


def check(cond, msg):
    global checks
    checks += 1
    if not cond:
        fail(msg)


# ---- state-space helpers (for building the synthetic loop) ----------------------------------

def ss(A, B, C, D):
    return (np.atleast_2d(np.array(A, float)), np.array(B, float).reshape(-1, 1),
            np.array(C, float).reshape(1, -1), float(D))


def series(g1, g2):
    """g2 after g1."""
    A1, B1, C1, D1 = g1
    A2, B2, C2, D2 = g2
    n1, n2 = A1.shape[0], A2.shape[0]
    A = np.zeros((n1 + n2, n1 + n2))
    A[:n1, :n1] = A1
    A[n1:, n1:] = A2
    A[n1:, :n1] = B2 @ C1
    B = np.vstack([B1, B2 * D1])
    C = np.hstack([D2 * C1, C2])
    return A, B, C, D2 * D1


def vehicle_loop(a, K, Td, wa=50.0, za=0.7, tau=0.02, wb=30.0, zb=0.005, kb=0.15):
    """A PD law on a rigid body theta'' = a theta + delta whose rate gyro also sees the bending
    rate q' of a lightly damped mode q'' = delta - 2 zb wb q' - wb^2 q, after an actuator and a
    Pade delay: L = act pade K ((1 + Td s) / (s^2 - a) + kb s / (s^2 + 2 zb wb s + wb^2)).
    The bending term vanishes at s = 0, so L(0) = -K / a."""
    act = ss([[0, 1], [-wa * wa, -2 * za * wa]], [0, 1], [wa * wa, 0], 0)
    pade = ss([[-2 / tau]], [1], [4 / tau], -1)  # (1 - s tau/2) / (1 + s tau/2)
    A = np.zeros((4, 4))
    A[0, 1], A[1, 0] = 1, a
    A[2, 3], A[3, 2], A[3, 3] = 1, -wb * wb, -2 * zb * wb
    plant = ss(A, [0, 1, 0, 1], K * np.array([1, Td, 0, kb]), 0)
    return series(series(act, pade), plant)


def lin_json(models):
    out = {"limber_version": "ref", "model": "ref_margins", "models": []}
    for t, (A, B, C, D) in models:
        n = A.shape[0]
        out["models"].append({
            "t": t, "states": [f"x{i + 1}" for i in range(n)], "inputs": ["u"], "outputs": ["y"],
            "A": A.tolist(), "B": B.tolist(), "C": C.tolist(), "D": [[D]]})
    return json.dumps(out)


# ---- the reference --------------------------------------------------------------------------

def freq(A, B, C, D, w):
    """L(jw) for an array of w, by linear solves in chunks."""
    n = A.shape[0]
    out = np.empty(len(w), complex)
    eye = np.eye(n)
    for k in range(0, len(w), 2000):
        ws = w[k:k + 2000]
        M = 1j * ws[:, None, None] * eye[None] - A[None]
        x = np.linalg.solve(M, np.broadcast_to(B, (len(ws), n, 1)))
        out[k:k + 2000] = (C @ x)[:, 0, 0] + D
    return out


def reference(model, w_min, w_max):
    A, B, C, D = model
    A = np.array(A, float)
    B = np.array(B, float).reshape(-1, 1)
    C = np.array(C, float).reshape(1, -1)
    D = float(np.array(D).ravel()[0])
    ndec = math.log10(w_max / w_min)
    w = np.logspace(math.log10(w_min), math.log10(w_max), int(4000 * ndec) + 1)
    L = freq(A, B, C, D, w)
    one = lambda x: freq(A, B, C, D, np.array([x]))[0]
    rows = []  # (kind, w, margin, delay)
    try:
        if np.linalg.cond(A) < 1e12:
            L0 = D - (C @ np.linalg.solve(A, B))[0, 0]
            if L0 < 0:
                rows.append(("gain_margin_db", 0.0, -20 * math.log10(-L0), math.nan))
    except np.linalg.LinAlgError:
        pass
    g = np.abs(L) - 1
    im = L.imag
    for i in range(len(w) - 1):
        if (im[i] < 0) != (im[i + 1] < 0) and L.real[i] < 0 and L.real[i + 1] < 0:
            wc = optimize.brentq(lambda x: one(x).imag, w[i], w[i + 1], xtol=1e-14 * w[i],
                                 rtol=1e-15)
            rows.append(("gain_margin_db", wc, -20 * math.log10(abs(one(wc))), math.nan))
        if (g[i] < 0) != (g[i + 1] < 0):
            wc = optimize.brentq(lambda x: abs(one(x)) - 1, w[i], w[i + 1], xtol=1e-14 * w[i],
                                 rtol=1e-15)
            pm = math.degrees(np.angle(one(wc))) + 180
            pm = pm - 360 if pm > 180 else pm
            rows.append(("phase_margin_deg", wc, pm, math.radians(pm + (360 if pm < 0 else 0)) / wc))
    if D < 0:
        rows.append(("gain_margin_db", math.inf, -20 * math.log10(-D), math.nan))
    rows.sort(key=lambda r: (r[1], r[0] != "gain_margin_db"))
    poles = np.linalg.eigvals(A - B @ C / (1 + D)) if A.shape[0] else np.array([])
    return rows, poles


# ---- limber ---------------------------------------------------------------------------------

def lti(*args):
    p = subprocess.run([limber, "lti", *args], capture_output=True, text=True)
    return p.returncode, list(csv.DictReader(io.StringIO(p.stdout))), p.stderr


def compare(name, path, models, w_min, w_max):
    """Crossings and summary of every model of path against the reference."""
    rc, rows, err = lti("margins", path, "--all", "--w-min", str(w_min), "--w-max", str(w_max))
    check(rc == 0, f"{name}: --all exit {rc}: {err}")
    rc, summ, err = lti("margins", path, "--w-min", str(w_min), "--w-max", str(w_max))
    check(rc == 0, f"{name}: summary exit {rc}: {err}")
    worst_pm = None
    for k, (t, model) in enumerate(models):
        ref, poles = reference(model, w_min, w_max)
        got = [r for r in rows if float(r["t"]) == t]
        check(len(got) == len(ref),
              f"{name} t={t}: {len(got)} crossings, reference {len(ref)}:\n  "
              + "\n  ".join(f"{r['kind']} {r['w']} {r['margin']}" for r in got) + "\n ref "
              + "\n  ".join(f"{r[0]} {r[1]:.12g} {r[2]:.12g}" for r in ref))
        for r, (kind, wr, mr, dr) in zip(got, ref):
            wg, mgot, dg = float(r["w"]), float(r["margin"]), float(r["delay_margin_s"])
            okw = (wg == wr) if wr in (0.0, math.inf) else abs(wg / wr - 1) < 1e-7
            check(r["kind"] == kind and okw and abs(mgot - mr) < 1e-6 and
                  (math.isnan(dr) and math.isnan(dg) or abs(dg - dr) < 1e-7 * max(1, dr)),
                  f"{name} t={t}: {r['kind']} w={wg} margin={mgot} delay={dg}; "
                  f"reference {kind} w={wr:.12g} margin={mr:.12g} delay={dr:.12g}")
        s = summ[k]
        stable = bool(np.all(poles.real < 0))
        check(int(float(s["stable"])) == int(stable), f"{name} t={t}: stable {s['stable']}, "
              f"reference {stable} (max re {poles.real.max():.3g})")
        check(abs(float(s["max_re"]) - poles.real.max()) < 1e-8 * max(1, abs(poles.real).max()),
              f"{name} t={t}: max_re {s['max_re']}, reference {poles.real.max():.12g}")
        low = [m for kd, _, m, _ in ref if kd == "gain_margin_db" and m < 0]
        up = [m for kd, _, m, _ in ref if kd == "gain_margin_db" and m >= 0]
        pms = [m for kd, _, m, _ in ref if kd == "phase_margin_deg"]
        if low:
            check(abs(float(s["gm_low_db"]) - max(low)) < 1e-6, f"{name} t={t}: gm_low_db")
        if up:
            check(abs(float(s["gm_up_db"]) - min(up)) < 1e-6, f"{name} t={t}: gm_up_db")
        if pms:
            pm = min(pms, key=abs)
            check(abs(float(s["pm_deg"]) - pm) < 1e-6, f"{name} t={t}: pm_deg {s['pm_deg']}, "
                  f"reference {pm}")
            if worst_pm is None or abs(pm) < abs(worst_pm[1]):
                worst_pm = (t, pm)
    rc, worst, err = lti("margins", path, "--worst", "--w-min", str(w_min), "--w-max", str(w_max))
    wpm = [r for r in worst if r["margin"] == "pm_deg"]
    check(rc == 0 and wpm and worst_pm and float(wpm[0]["t"]) == worst_pm[0],
          f"{name}: --worst pm at {wpm}, reference {worst_pm}")
    return summ


with tempfile.TemporaryDirectory() as tmp:
    # (1) The synthetic vehicle at four instants: a and K change along the flight.
    inst = [(10.0, 0.8, 2.4), (30.0, 2.0, 5.0), (50.0, 3.5, 6.0), (70.0, 1.2, 3.0)]
    inst_pd = [(a, K) for _, a, K in inst]
    models = [(t, vehicle_loop(a, K, 0.6)) for t, a, K in inst]
    path = os.path.join(tmp, "rigid.lin.json")
    with open(path, "w") as f:
        f.write(lin_json(models))
    summ = compare("rigid PD + actuator + delay + bending", path, models, 1e-3, 1e4)
    for s, (t, a, K) in zip(summ, inst):
        # Lower gain margin a / K (closed form, tests/test_lti.c), at w = 0, to 1e-6 relative.
        # The bending mode's static gain kb s^2/(...) is 0 at s = 0, so it does not change L(0).
        check(float(s["w_gm_low"]) == 0 and
              abs(10 ** (float(s["gm_low_db"]) / 20) / (a / K) - 1) < 1e-6,
              f"t={t}: lower gain margin {s['gm_low_db']} dB at w={s['w_gm_low']}, "
              f"closed form a/K = {a / K} ({20 * math.log10(a / K)} dB)")
    # Requirements: flags per instant and exit 3.
    gl = [float(s["gm_low_db"]) for s in summ]
    lim = (sorted(gl)[1] + sorted(gl)[2]) / 2  # two instants pass, two fail
    rc, rows, err = lti("margins", path, "--w-min", "1e-3", "--w-max", "1e4", "--gm-low-max",
                        str(lim))
    want = ["gm_low" if g > lim else "" for g in gl]
    check(rc == 3 and [r["fail"] for r in rows] == want,
          f"--gm-low-max {lim}: exit {rc}, flags {[r['fail'] for r in rows]}, want {want}")
    rc, rows, err = lti("margins", path, "--w-min", "1e-3", "--w-max", "1e4", "--gm-low-max",
                        str(max(gl) + 0.1), "--pm-min", "1")
    check(rc == 0 and all(r["fail"] == "" for r in rows), f"passing requirements: exit {rc}")

    # (1b) The same rigid PD loop as a diagram, through `limber linearize --loop`: a StateSpace
    # body theta'' = a theta + delta with outputs (theta, theta'), the law delta = -K (theta +
    # Td theta') as a matrix Gain, a second-order actuator and a TransportDelay (a Pade model of
    # order 2 in the linearization; unit DC gain). Several flight conditions by --set a=.. K=..;
    # the lower gain margin must be a / K (A6 / (K1 K_theta)) to 1e-6 relative, at w = 0.
    xml = os.path.join(tmp, "rigid_pd.xml")
    with open(xml, "w") as f:
        f.write("""<diagram schema="1" name="rigid_pd">
  <parameters>
    <param name="a" value="2"/> <param name="K" value="5"/> <param name="Td" value="0.6"/>
  </parameters>
  <simulation stop_time="2" solver="rk4" step="1e-3"/>
  <block name="body" type="StateSpace">
    <param name="A" value="[0 1; a 0]"/><param name="B" value="[0; 1]"/>
    <param name="C" value="[1 0; 0 1]"/><param name="D" value="0"/>
  </block>
  <block name="law" type="Gain">
    <param name="K" value="[-K, -K*Td]"/><param name="multiplication" value="matrix"/>
  </block>
  <block name="actuator" type="TransferFcn">
    <param name="num" value="2500"/><param name="den" value="[1 70 2500]"/>
  </block>
  <block name="lag" type="TransportDelay"><param name="delay" value="0.02"/></block>
  <connect from="body.y" to="law.u"/>
  <connect from="law.y" to="actuator.u"/>
  <connect from="actuator.y" to="lag.u"/>
  <connect from="lag.y" to="body.u"/>
</diagram>
""")
    for a, K in inst_pd:
        lj = os.path.join(tmp, f"pd_{a}_{K}.lin.json")
        p = subprocess.run([limber, "linearize", xml, "--at", "1", "--loop", "law.y", "--set",
                            f"a={a}", "--set", f"K={K}", "-o", lj], capture_output=True, text=True)
        check(p.returncode == 0, f"linearize rigid_pd a={a} K={K}: {p.stderr}")
        if p.returncode != 0:
            continue
        with open(lj) as f:
            m = json.load(f)["models"][0]
        s = compare(f"rigid_pd.xml a={a} K={K}", lj, [(m["t"], (m["A"], m["B"], m["C"], m["D"]))],
                    1e-3, 1e4)[0]
        check(float(s["w_gm_low"]) == 0 and
              abs(10 ** (float(s["gm_low_db"]) / 20) / (a / K) - 1) < 1e-6 and s["stable"] == "1",
              f"rigid_pd.xml a={a} K={K}: lower gain margin {s['gm_low_db']} dB at "
              f"w={s['w_gm_low']}, closed form a/K = {a / K}")

    # (2) The paper's vehicle, as tools/bootstrap demo linearizes it.
    lbt = os.path.join(tmp, "fig1.lbt")
    loop = os.path.join(tmp, "fig1_loop.json")
    diag = os.path.join(src, "diagrams", "paper_fig1.xml")
    p = subprocess.run([limber, "run", diag, "-o", os.path.join(tmp, "fig1.csv"),
                        "--trajectory", lbt, "--snapshot-at", "2,5"], capture_output=True,
                       text=True)
    check(p.returncode == 0, f"run paper_fig1: {p.stderr}")
    p = subprocess.run([limber, "linearize", diag, "--trajectory", lbt, "--at", "2,5",
                        "--loop", "law.y", "-o", loop], capture_output=True, text=True)
    check(p.returncode == 0, f"linearize paper_fig1: {p.stderr}")
    if p.returncode == 0:
        with open(loop) as f:
            doc = json.load(f)
        models = [(m["t"], (m["A"], m["B"], m["C"], m["D"])) for m in doc["models"]]
        compare("paper_fig1 --loop law.y", loop, models, 0.1, 100)

print(f"ref_margins: {checks} checks, {failures} failures")
sys.exit(1 if failures else 0)
