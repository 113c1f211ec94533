#!/usr/bin/env python3
"""MassProperties and RigidBody6DOFVariableMass (terms="full") against scipy, made another way
(docs/physics/variable-mass.md):

1. MassProperties: a dry structure with products of inertia, a cylinder and a sphere tank
   drained at constant flows. Each tank's liquid is integrated slice by slice with
   scipy.integrate.quad (volume, first and second moments of the slices of radius a(z)), its
   depth found with scipy.optimize.brentq on the quad volume, the parts combined about the
   system CG with the parallel-axis theorem; the rates are central differences of that in t.
   limber's closed forms must agree (m, x_cg, I to 1e-10 relative, rates to 1e-7).
2. The 3D flight of that vehicle with two off-axis nozzles, constant body force and moment,
   tumbling: scipy.integrate.solve_ivp integrates the control-volume balances themselves, in the
   inertial frame, with a rotation matrix (no quaternion, no dI/dt term, no gyroscopic term
   written out):
       c' = (P + mdot R e_mean) / m                  (P = m c' + mdot (c - r_e): Reynolds)
       P' = R F + sum_k mdot_k r_e,k'                 (the flow leaving with the exit's speed)
       H' = R M + sum_k mdot_k (R e_k) x (r_e,k' - c')   (H about the CG, inertial)
       R' = R [Omega]x,   Omega = I^-1 R^T H
   with r_e,k' = c' + R (Omega x e_k - rho_c'), the mass properties from part 1 (splines in t of
   the quad values). limber's CG position, velocity, rates and attitude must agree.

Run as: python3 ref_varmass.py LIMBER SOURCE_DIR (Debian's python3, for numpy and scipy).
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy import integrate, interpolate, optimize

limber = sys.argv[1]
failures = 0


def fail(msg):
    global failures
    failures += 1
    print("FAIL:", msg)


def check(name, got, want, tol, scale=None):
    scale = np.max(np.abs(want)) if scale is None else scale
    err = float(np.max(np.abs(np.asarray(got) - np.asarray(want)))) / (scale if scale > 0 else 1)
    print(f"{name}: max |limber - scipy| / scale = {err:.3g} (tolerance {tol:g})")
    if not err <= tol:
        fail(f"{name}: {err:.3g} > {tol:g}")


# ---- the vehicle ------------------------------------------------------------------------------
M_DRY, X_DRY = 1500.0, 9.0
I_DRY = np.array([[600.0, 12.0, -7.0], [12.0, 9.0e4, 40.0], [-7.0, 40.0, 8.8e4]])
TANKS = [("cylinder", 1.2, 18.0, 1140.0, 4000.0), ("sphere", 1.0, 8.5, 810.0, 3000.0)]
FLOW = [25.0, 12.0]
EXITS = [(22.0, 0.7, 0.3), (22.0, -0.7, 0.3)]
T_END = 100.0


def section2(kind, R, z):
    return R * R if kind == "cylinder" else z * (2.0 * R - z)


def liquid(kind, R, x_b, rho, p):
    """Mass, CG station, axial and transverse inertia (about its CG) of p kg, by quadrature."""
    if p <= 0:
        return 0.0, x_b, 0.0, 0.0, 0.0
    vol = lambda h: integrate.quad(lambda z: np.pi * section2(kind, R, z), 0, h,
                                   epsabs=0, epsrel=1.2e-14)[0]
    h_max = 2 * R if kind == "sphere" else 1e3
    h = optimize.brentq(lambda hh: rho * vol(hh) - p, 0, h_max, xtol=1e-15, rtol=1e-15)

    def q(f):
        return integrate.quad(f, 0, h, epsabs=0, epsrel=1.2e-14)[0]

    a2 = lambda z: section2(kind, R, z)
    m = rho * np.pi * q(a2)
    zc = rho * np.pi * q(lambda z: a2(z) * z) / m
    # A disc of radius a: axial a^2/2 per unit mass, transverse a^2/4 about its own diameter.
    Ja = rho * np.pi * q(lambda z: a2(z) ** 2 / 2)
    Jpole = rho * np.pi * q(lambda z: a2(z) * (a2(z) / 4 + z * z))
    return m, x_b - zc, Ja, Jpole - m * zc * zc, h


def props(t):
    parts = [(M_DRY, X_DRY, I_DRY)]
    depths = []
    for (kind, R, x_b, rho, p0), f in zip(TANKS, FLOW):
        m, s, Ja, Jt, h = liquid(kind, R, x_b, rho, p0 - f * t)
        parts.append((m, s, np.diag([Ja, Jt, Jt])))
        depths.append(h)
    m = sum(p[0] for p in parts)
    x_cg = sum(p[0] * p[1] for p in parts) / m
    I = np.zeros((3, 3))
    for mk, sk, Jk in parts:
        d = np.array([x_cg - sk, 0.0, 0.0])  # body x of the part's CG: x_cg - s
        I += Jk + mk * (d @ d * np.eye(3) - np.outer(d, d))
    return m, x_cg, I, depths


def run_limber(xml):
    with tempfile.TemporaryDirectory() as tmp:
        path, out = os.path.join(tmp, "d.xml"), os.path.join(tmp, "out.csv")
        with open(path, "w") as f:
            f.write(xml)
        p = subprocess.run([limber, "run", path, "-o", out], capture_output=True, text=True)
        if p.returncode != 0:
            fail(f"limber exit {p.returncode}: {p.stderr.strip()}")
            return None
        with open(out) as f:
            rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def cols(d, name, n):
    return np.stack([d[f"{name}[{i + 1}]"] for i in range(n)], axis=1)


def vec(v):
    return "[" + " ".join(repr(float(x)) for x in np.ravel(v)) + "]"


def mat(A):
    return "[" + "; ".join(" ".join(repr(float(x)) for x in row) for row in A) + "]"


MP_BLOCK = f"""
<block name="flow" type="Constant"><param name="value" value="{vec(FLOW)}"/></block>
<block name="mp" type="MassProperties">
  <param name="m_dry" value="{M_DRY!r}"/><param name="x_dry" value="{X_DRY!r}"/>
  <param name="I_dry" value="{mat(I_DRY)}"/><param name="tank" value="cylinder sphere"/>
  <param name="R" value="{vec([t[1] for t in TANKS])}"/>
  <param name="x_tank" value="{vec([t[2] for t in TANKS])}"/>
  <param name="rho_liquid" value="{vec([t[3] for t in TANKS])}"/>
  <param name="m_p0" value="{vec([t[4] for t in TANKS])}"/></block>
<connect from="flow.y" to="mp.flow"/>
"""

# ---- 1. MassProperties against quadrature ------------------------------------------------------
d = run_limber(f"""<diagram schema="1" name="mp">
<simulation stop_time="{T_END}" solver="rk4" step="0.01" output_step="10"/>{MP_BLOCK}
<log signal="mp.m" name="m"/><log signal="mp.mdot" name="mdot"/>
<log signal="mp.x_cg" name="x_cg"/><log signal="mp.x_cg_dot" name="x_cg_dot"/>
<log signal="mp.I" name="I"/><log signal="mp.I_dot" name="I_dot"/><log signal="mp.h" name="h"/>
</diagram>""")
if d is not None:
    t = d["time"]
    ref = [props(tt) for tt in t]
    dt = 1e-3
    rate = [[(a - b) / (2 * dt) for a, b in zip(props(tt + dt)[:3], props(tt - dt)[:3])]
            for tt in t]
    check("MassProperties m", d["m"], [r[0] for r in ref], 1e-12)
    check("MassProperties x_cg", d["x_cg"], [r[1] for r in ref], 1e-12)
    check("MassProperties I", cols(d, "I", 9), [r[2].ravel() for r in ref], 1e-10)
    check("MassProperties h", cols(d, "h", 2), [r[3] for r in ref], 1e-10)
    check("MassProperties mdot", d["mdot"], [r[0] for r in rate], 1e-9)
    check("MassProperties x_cg_dot", d["x_cg_dot"], [r[1] for r in rate], 1e-7)
    check("MassProperties I_dot", cols(d, "I_dot", 9), [r[2].ravel() for r in rate], 1e-7)

# ---- 2. the 3D flight against the control-volume balances --------------------------------------
F_B = np.array([1.1e5, 300.0, -200.0])
M_B = np.array([80.0, -500.0, 350.0])
OMEGA0 = np.array([0.3, 0.1, -0.2])
V0 = np.array([100.0, 2.0, -1.0])
EULER0 = np.array([0.1, 0.2, 0.3])
T_FLY = 60.0

d = run_limber(f"""<diagram schema="1" name="fly">
<simulation stop_time="{T_FLY}" solver="adams" rtol="1e-13" atol="1e-14" output_step="1"/>
{MP_BLOCK}
<block name="F" type="Constant"><param name="value" value="{vec(F_B)}"/></block>
<block name="M" type="Constant"><param name="value" value="{vec(M_B)}"/></block>
<block name="body" type="RigidBody6DOFVariableMass">
  <param name="terms" value="full"/>
  <param name="x_exit" value="{vec([e[0] for e in EXITS])}"/>
  <param name="y_exit" value="{vec([e[1] for e in EXITS])}"/>
  <param name="z_exit" value="{vec([e[2] for e in EXITS])}"/>
  <param name="V0" value="{vec(V0)}"/><param name="omega0" value="{vec(OMEGA0)}"/>
  <param name="euler0" value="{vec(EULER0)}"/></block>
<connect from="F.y" to="body.F"/><connect from="M.y" to="body.M"/>
<connect from="mp.m" to="body.m"/><connect from="mp.I" to="body.I"/>
<connect from="mp.mdot" to="body.mdot"/><connect from="mp.I_dot" to="body.I_dot"/>
<connect from="mp.x_cg" to="body.x_cg"/><connect from="mp.x_cg_dot" to="body.x_cg_dot"/>
<log signal="body.pos" name="pos"/><log signal="body.V_e" name="Ve"/>
<log signal="body.omega" name="w"/><log signal="body.quat" name="q"/>
</diagram>""")


def euler_R(e):
    """Body to inertial, 3-2-1 (yaw psi, pitch theta, roll phi)."""
    ph, th, ps = e
    Rz = np.array([[np.cos(ps), -np.sin(ps), 0], [np.sin(ps), np.cos(ps), 0], [0, 0, 1]])
    Ry = np.array([[np.cos(th), 0, np.sin(th)], [0, 1, 0], [-np.sin(th), 0, np.cos(th)]])
    Rx = np.array([[1, 0, 0], [0, np.cos(ph), -np.sin(ph)], [0, np.sin(ph), np.cos(ph)]])
    return Rz @ Ry @ Rx


def quat_R(q):
    q = q / np.linalg.norm(q)
    a, b, c, dd = q
    return np.array([[a*a + b*b - c*c - dd*dd, 2*(b*c - a*dd), 2*(b*dd + a*c)],
                     [2*(b*c + a*dd), a*a - b*b + c*c - dd*dd, 2*(c*dd - a*b)],
                     [2*(b*dd - a*c), 2*(c*dd + a*b), a*a - b*b - c*c + dd*dd]])


if d is not None:
    # The mass properties as splines of their quadrature values on a fine grid.
    grid = np.linspace(0, T_FLY, 601)
    tab = [props(tt) for tt in grid]
    sm = interpolate.CubicSpline(grid, [r[0] for r in tab])
    sx = interpolate.CubicSpline(grid, [r[1] for r in tab])
    sI = interpolate.CubicSpline(grid, np.array([r[2].ravel() for r in tab]))
    mdot = -sum(FLOW)

    def rhs(t, y):
        c, P, R, H = y[0:3], y[3:6], y[6:15].reshape(3, 3), y[15:18]
        m, x_cg, I = sm(t), sx(t), sI(t).reshape(3, 3)
        rho_c_dot = np.array([-sx(t, 1), 0.0, 0.0])
        w = np.linalg.solve(I, R.T @ H)
        es = [np.array([x_cg - s, yy, zz]) for s, yy, zz in EXITS]
        e_mean = sum(es) / len(es)
        cdot = (P + mdot * R @ e_mean) / m
        Pdot = R @ F_B
        Hdot = R @ M_B
        for e in es:
            re_dot = cdot + R @ (np.cross(w, e) - rho_c_dot)
            Pdot = Pdot + mdot / len(es) * re_dot
            Hdot = Hdot + mdot / len(es) * np.cross(R @ e, re_dot - cdot)
        W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        return np.concatenate([cdot, Pdot, (R @ W).ravel(), Hdot])

    m0, x0, I0, _ = props(0.0)
    R0 = euler_R(EULER0)
    c0dot = R0 @ V0
    es0 = [np.array([x0 - s, yy, zz]) for s, yy, zz in EXITS]
    P0 = m0 * c0dot - mdot * R0 @ (sum(es0) / len(es0))  # P = m c' + mdot (c - r_e)
    y0 = np.concatenate([np.zeros(3), P0, R0.ravel(), R0 @ I0 @ OMEGA0])
    t = d["time"]
    sol = integrate.solve_ivp(rhs, (0, T_FLY), y0, t_eval=t, method="DOP853", rtol=1e-12,
                              atol=1e-12)
    if not sol.success:
        fail("solve_ivp: " + sol.message)
    else:
        Y = sol.y.T
        cdot = np.array([rhs(tt, yy)[0:3] for tt, yy in zip(t, Y)])
        w = np.array([np.linalg.solve(sI(tt).reshape(3, 3), yy[6:15].reshape(3, 3).T @ yy[15:18])
                      for tt, yy in zip(t, Y)])
        Rl = [quat_R(q) for q in cols(d, "q", 4)]
        check("3D flight, CG position", cols(d, "pos", 3), Y[:, 0:3], 1e-9)
        check("3D flight, CG velocity", cols(d, "Ve", 3), cdot, 1e-9)
        check("3D flight, body rates", cols(d, "w", 3), w, 1e-8)
        check("3D flight, attitude", np.array([r.ravel() for r in Rl]), Y[:, 6:15], 1e-8,
              scale=1.0)
        print(f"3D flight: rates at {T_FLY:g} s limber {cols(d, 'w', 3)[-1]}, scipy {w[-1]}")

sys.exit(1 if failures else 0)
