#!/usr/bin/env python3
"""The free vehicle with two sloshing tanks (Slosh2Axis frame="body" on RigidBody6DOF, no
external load, no gravity) against scipy, made another way (docs/physics/slosh.md, "Rotating
frame"; tests/test_aero_momentum.c checks the momenta of limber's run alone).

The reference writes the multibody system from scratch in the inertial frame, with Cartesian
bobs and Lagrange multipliers instead of limber's body-frame rod coordinates:

    M0 a_O = sum_i N_i e_i                                (the rods pull the hinges)
    I0 alpha = -Omega x I0 Omega + sum_i r_h,i x (N_i R^T e_i)      (body axes)
    m_i x_i'' = -N_i e_i                                  (each bob)
    (x_i - h_i) . (x_i'' - h_i'') = -|x_i' - h_i'|^2     (the rod length, differentiated twice)

with h_i = r_O + R r_h,i the hinge, h_i'' = a_O + R (alpha x r_h,i + Omega x (Omega x r_h,i)),
e_i = (x_i - h_i) / L_i. At every evaluation the 8 unknowns (a_O, alpha, N_1, N_2) come from one
linear solve; R' = R [Omega]x. The tanks' m1, L1 and hinge stations come from the SP-106
cylinder formulas written here again. solve_ivp (DOP853, rtol 1e-12) over 20 s; limber (rk4,
h = 1e-3) must agree on the body's rates, position and attitude and on the bobs' inertial
positions (1e-8 of their scale), and limber must keep the momenta and the kinetic energy (the
undamped rods do no work: a check on the tension's consistency that the momenta do not make) to
1e-10; the reference's own drifts are printed.

Run as: python3 ref_momentum.py LIMBER SOURCE_DIR (Debian's python3, for numpy and scipy).
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy import integrate

limber = sys.argv[1]
failures = 0


def fail(msg):
    global failures
    failures += 1
    print("FAIL:", msg)


def check(name, err, tol):
    print(f"{name}: {err:.3g} (tolerance {tol:g})")
    if not err <= tol:
        fail(f"{name}: {err:.3g} > {tol:g}")


XI = 1.8411837813406593
M0, X_CG = 40000.0, 22.0
I0 = np.array([[1.5e5, 2e3, -1e3], [2e3, 5e6, 3e3], [-1e3, 3e3, 5.4e6]])
V0, W0, EUL0, POS0 = [40.0, 2.0, -3.0], [0.12, 0.35, -0.28], [0.1, 0.2, 0.3], [5.0, -3.0, 2.0]
# (R, x_tank, fill depth, sigma0, sigma0')
TANKS = [(1.5, 30.0, 2.0, [0.25, -0.15], [0.3, 0.4]), (1.2, 36.0, 2.0, [-0.1, 0.15], [0.2, -0.1])]
T_END = 20.0


def cylinder(R, h, rho=1000.0):
    """SP-106 first mode of an upright cylinder: m1, L1, hinge height above the bottom."""
    x = XI * h / R
    mT = rho * np.pi * R * R * h
    m1 = mT * 2 * np.tanh(x) / (x * (XI * XI - 1))
    L1 = R / (XI * np.tanh(x))
    h_hinge = h - (R / XI) * (np.cosh(x) - 2) / np.sinh(x)
    return m1, L1, h_hinge


def diagram():
    tanks = ""
    for k, (R, xt, h, s0, r0) in enumerate(TANKS, 1):
        tanks += (f'<block name="s{k}" type="Slosh2Axis"><param name="R" value="{R}"/>'
                  f'<param name="x_tank" value="{xt}"/><param name="x_cg" value="{X_CG}"/>'
                  f'<param name="damping" value="0"/><param name="frame" value="body"/>'
                  f'<param name="state0" value="[{s0[0]} {s0[1]}]"/>'
                  f'<param name="rate0" value="[{r0[0]} {r0[1]}]"/></block>'
                  f'<block name="acc{k}" type="Accelerometer3"><param name="x_sensor" '
                  f'value="{xt}"/></block>'
                  f'<block name="ax{k}" type="Gain"><param name="K" value="[1 0 0]"/>'
                  f'<param name="multiplication" value="matrix"/></block>'
                  f'<block name="lat{k}" type="Gain"><param name="K" value="[0 1 0; 0 0 1]"/>'
                  f'</block>'
                  f'<connect from="h.y" to="s{k}.h"/><connect from="body.a" to="acc{k}.a"/>'
                  f'<connect from="body.omega" to="acc{k}.omega"/>'
                  f'<connect from="body.omega_dot" to="acc{k}.omega_dot"/>'
                  f'<connect from="xcg.y" to="acc{k}.x_cg"/>'
                  f'<connect from="z.y" to="acc{k}.pitch_w_ddot acc{k}.yaw_w_ddot"/>'
                  f'<connect from="acc{k}.y" to="ax{k}.u lat{k}.u"/>'
                  f'<connect from="ax{k}.y" to="s{k}.a"/><connect from="lat{k}.y" '
                  f'to="s{k}.a_lat"/><connect from="wmux.y" to="s{k}.omega_dot"/>'
                  f'<connect from="s{k}.F" to="Fsum.u{k}"/><connect from="s{k}.M" '
                  f'to="Msum.u{k}"/>'
                  f'<log signal="s{k}.state"/><log signal="s{k}.info"/>')
    return (f'<diagram schema="1" name="free"><simulation stop_time="{T_END}" solver="rk4" '
            f'step="1e-3" output_step="0.1" loop_rtol="1e-14" loop_atol="1e-14"/>'
            f'<block name="h" type="Constant"><param name="value" value="2"/></block>'
            f'<block name="z" type="Constant"><param name="value" value="0"/></block>'
            f'<block name="xcg" type="Constant"><param name="value" value="{X_CG}"/></block>'
            f'<block name="body" type="RigidBody6DOF"><param name="mass" value="{M0}"/>'
            f'<param name="inertia" value="[1.5e5 2e3 -1e3; 2e3 5e6 3e3; -1e3 3e3 5.4e6]"/>'
            f'<param name="V0" value="[40 2 -3]"/><param name="omega0" value="[0.12 0.35 -0.28]"/>'
            f'<param name="euler0" value="[0.1 0.2 0.3]"/><param name="pos0" value="[5 -3 2]"/>'
            f'</block><block name="wmux" type="Mux"/>'
            f'<block name="Fsum" type="Sum"/><block name="Msum" type="Sum"/>'
            f'<connect from="body.omega_dot" to="wmux.u1"/><connect from="body.omega" '
            f'to="wmux.u2"/><connect from="Fsum.y" to="body.F"/>'
            f'<connect from="Msum.y" to="body.M"/>{tanks}'
            f'<log signal="body.omega"/><log signal="body.quat"/><log signal="body.pos"/>'
            f'<log signal="body.V"/></diagram>')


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


def col(d, name, n):
    return np.stack([d[f"{name}[{i}]"] for i in range(1, n + 1)], axis=1)


def euler_to_R(e):
    """Body-to-inertial rotation of 3-2-1 Euler angles (roll, pitch, yaw)."""
    cr, sr, cp, sp, cy, sy = (np.cos(e[0]), np.sin(e[0]), np.cos(e[1]), np.sin(e[1]),
                              np.cos(e[2]), np.sin(e[2]))
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def quat_to_R(q):
    a, b, c, d = q / np.linalg.norm(q)
    return np.array([[a*a + b*b - c*c - d*d, 2*(b*c - a*d), 2*(b*d + a*c)],
                     [2*(b*c + a*d), a*a - b*b + c*c - d*d, 2*(c*d - a*b)],
                     [2*(b*d - a*c), 2*(c*d + a*b), a*a - b*b - c*c + d*d]])


def skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


PARAMS = [cylinder(R, h) for (R, xt, h, _, _) in TANKS]
MASS = [p[0] for p in PARAMS]
LEN = [p[1] for p in PARAMS]
RH = [np.array([X_CG - (xt - p[2]), 0.0, 0.0]) for (R, xt, h, _, _), p in zip(TANKS, PARAMS)]
I0_INV = np.linalg.inv(I0)


def unpack(y):
    rO, vO, R, W = y[0:3], y[3:6], y[6:15].reshape(3, 3), y[15:18]
    xs = [y[18:21], y[24:27]]
    us = [y[21:24], y[27:30]]
    return rO, vO, R, W, xs, us


def rhs(t, y):
    rO, vO, R, W, xs, us = unpack(y)
    A = np.zeros((8, 8))
    b = np.zeros(8)
    A[0:3, 0:3] = M0 * np.eye(3)
    A[3:6, 3:6] = I0
    b[3:6] = -np.cross(W, I0 @ W)
    for i in range(2):
        h = rO + R @ RH[i]
        hd = vO + R @ np.cross(W, RH[i])
        dvec = xs[i] - h
        e = dvec / LEN[i]
        A[0:3, 6 + i] = -e
        A[3:6, 6 + i] = -np.cross(RH[i], R.T @ e)
        # (x - h) . (-N e / m - a_O - R (alpha x r_h) - R (W x (W x r_h))) = -|u - h'|^2
        A[6 + i, 0:3] = dvec
        A[6 + i, 3:6] = np.cross(RH[i], R.T @ dvec)
        A[6 + i, 6 + i] = dvec @ e / MASS[i]
        b[6 + i] = (us[i] - hd) @ (us[i] - hd) - dvec @ (R @ np.cross(W, np.cross(W, RH[i])))
    z = np.linalg.solve(A, b)
    aO, alpha, N = z[0:3], z[3:6], z[6:8]
    dy = np.empty_like(y)
    dy[0:3], dy[3:6] = vO, aO
    dy[6:15] = (R @ skew(W)).reshape(9)
    dy[15:18] = alpha
    for i in range(2):
        e = (xs[i] - rO - R @ RH[i]) / LEN[i]
        dy[18 + 6 * i:21 + 6 * i] = us[i]
        dy[21 + 6 * i:24 + 6 * i] = -N[i] * e / MASS[i]
    return dy


def initial():
    R = euler_to_R(EUL0)
    W = np.array(W0)
    vO = R @ np.array(V0)
    y = np.concatenate([POS0, vO, R.reshape(9), W, np.zeros(12)])
    for i, (_, _, _, s0, r0) in enumerate(TANKS):
        s, sd = np.array(s0), np.array(r0)
        ex = -np.sqrt(1 - s @ s)
        e = np.array([ex, s[0], s[1]])
        ed = np.array([-(s @ sd) / ex, sd[0], sd[1]])
        rho = RH[i] + LEN[i] * e
        y[18 + 6 * i:21 + 6 * i] = POS0 + R @ rho
        y[21 + 6 * i:24 + 6 * i] = vO + R @ (np.cross(W, rho) + LEN[i] * ed)
    return y


def invariants(rO, vO, R, W, xs, us):
    Mt = M0 + sum(MASS)
    rc = (M0 * rO + sum(m * x for m, x in zip(MASS, xs))) / Mt
    P = M0 * vO + sum(m * u for m, u in zip(MASS, us))
    H = R @ (I0 @ W) + M0 * np.cross(rO - rc, vO) + \
        sum(m * np.cross(x - rc, u) for m, x, u in zip(MASS, xs, us))
    E = 0.5 * M0 * vO @ vO + 0.5 * W @ I0 @ W + sum(0.5 * m * u @ u for m, u in zip(MASS, us))
    return P, H, E


def main():
    d = run_limber(diagram())
    if d is None:
        return 1
    t = d["time"]
    # The analog's parameters: limber's info against the formulas written here.
    for i in range(2):
        info = col(d, f"s{i + 1}.info", 6)[0]
        check(f"tank {i + 1}: m1, L1, hinge station against SP-106 (relative)",
              max(abs(info[1] / MASS[i] - 1), abs(info[2] / LEN[i] - 1),
                  abs(info[3] - (X_CG - RH[i][0])) / TANKS[i][1]), 1e-13)
    sol = integrate.solve_ivp(rhs, (0, T_END), initial(), method="DOP853", t_eval=t,
                              rtol=1e-12, atol=1e-12)
    if not sol.success:
        fail(f"solve_ivp: {sol.message}")
        return 1
    W_l, q_l, pos_l, V_l = (col(d, "body.omega", 3), col(d, "body.quat", 4),
                            col(d, "body.pos", 3), col(d, "body.V", 3))
    errs = {"rates": 0.0, "position": 0.0, "attitude": 0.0, "bobs": 0.0}
    init_l = init_r = None
    inv_l = {"P": 0.0, "H": 0.0, "E": 0.0}
    inv_r = {"P": 0.0, "H": 0.0, "E": 0.0}
    constraint = 0.0
    for k in range(len(t)):
        rO, vO, R, W, xs, us = unpack(sol.y[:, k])
        Rl = quat_to_R(q_l[k])
        errs["rates"] = max(errs["rates"], np.max(np.abs(W_l[k] - W)) / np.max(np.abs(W0)))
        errs["position"] = max(errs["position"], np.max(np.abs(pos_l[k] - rO)) /
                               (np.linalg.norm(V0) * T_END))
        errs["attitude"] = max(errs["attitude"], np.max(np.abs(Rl - R)))
        # limber's bobs, from its states, in the inertial frame (position and velocity).
        xs_l, us_l = [], []
        for i in range(2):
            st = col(d, f"s{i + 1}.state", 4)[k]
            s, sd = st[0:2], st[2:4]
            ex = -np.sqrt(1 - s @ s)
            e = np.array([ex, s[0], s[1]])
            ed = np.array([-(s @ sd) / ex, sd[0], sd[1]])
            rho = RH[i] + LEN[i] * e
            xs_l.append(pos_l[k] + Rl @ rho)
            us_l.append(Rl @ (V_l[k] + np.cross(W_l[k], rho) + LEN[i] * ed))
            errs["bobs"] = max(errs["bobs"], np.max(np.abs(xs_l[i] - xs[i])) / LEN[i])
            constraint = max(constraint, abs(np.linalg.norm(xs[i] - rO - R @ RH[i]) / LEN[i] - 1))
        Pl, Hl, El = invariants(pos_l[k], Rl @ V_l[k], Rl, W_l[k], xs_l, us_l)
        Pr, Hr, Er = invariants(rO, vO, R, W, xs, us)
        if k == 0:
            init_l, init_r = (Pl, Hl, El), (Pr, Hr, Er)
        inv_l["P"] = max(inv_l["P"], np.linalg.norm(Pl - init_l[0]) / np.linalg.norm(init_l[0]))
        inv_l["H"] = max(inv_l["H"], np.linalg.norm(Hl - init_l[1]) / np.linalg.norm(init_l[1]))
        inv_l["E"] = max(inv_l["E"], abs(El - init_l[2]) / init_l[2])
        inv_r["P"] = max(inv_r["P"], np.linalg.norm(Pr - init_r[0]) / np.linalg.norm(init_r[0]))
        inv_r["H"] = max(inv_r["H"], np.linalg.norm(Hr - init_r[1]) / np.linalg.norm(init_r[1]))
        inv_r["E"] = max(inv_r["E"], abs(Er - init_r[2]) / init_r[2])
    print(f"reference: rod lengths kept to {constraint:.3g}; P, H, E kept to "
          f"{inv_r['P']:.3g}, {inv_r['H']:.3g}, {inv_r['E']:.3g}")
    check("limber against scipy: body rates (of |omega0|)", errs["rates"], 1e-8)
    check("limber against scipy: position (of |V0| T)", errs["position"], 1e-8)
    check("limber against scipy: attitude matrix", errs["attitude"], 1e-8)
    check("limber against scipy: bobs' inertial positions (of L1)", errs["bobs"], 1e-8)
    check("limber: linear momentum, largest relative change", inv_l["P"], 1e-10)
    check("limber: angular momentum about the mass centre, largest relative change",
          inv_l["H"], 1e-10)
    check("limber: kinetic energy (undamped rods do no work), largest relative change",
          inv_l["E"], 1e-10)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
