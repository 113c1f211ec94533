#!/usr/bin/env python3
"""FlightProgram's gravity turn (docs/physics/flight-program.md) against scipy.

A point mass at constant thrust-to-weight ratio n flying a gravity turn (no lift, no drag,
flat Earth, uniform gravity g), with the flight-path angle gamma above the horizontal:

    V'     = g (n - sin gamma)
    gamma' = -g cos(gamma) / V

In the limber diagram the FlightProgram block integrates the second equation itself (mode
gravity_turn, from t_turn = 5 s on, after a vertical rise and a linear pitch-over in its table)
and an Integrator the first, fed back with the block's command. Here both are integrated by
scipy.integrate.solve_ivp (DOP853, rtol 1e-12); before t_turn the speed equation alone, with
gamma(t) the table interpolated by numpy.interp (piecewise, so the table's kinks are segment
ends).

Run as: python3 ref_flight_program.py LIMBER SOURCE_DIR (Debian's python3).
"""
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy import integrate

limber = sys.argv[1]
g, n, V0, t_turn, stop = 9.80665, 1.6, 20.0, 5.0, 120.0
# pitch program: vertical until 2 s, pitched over linearly to 1.45 rad at 5 s
bp, pitch = [0.0, 2.0, 5.0], [np.pi / 2, np.pi / 2, 1.45]

DIAGRAM = f"""<diagram schema="1" name="gravity_turn">
  <simulation stop_time="{stop}" solver="rk4" step="1e-3" output_step="1"/>
  <block name="clock" type="Clock"/>
  <block name="prog" type="FlightProgram">
    <param name="breakpoints" value="[{' '.join(repr(x) for x in bp)}]"/>
    <param name="pitch" value="[pi/2 pi/2 1.45]"/>
    <param name="mode" value="gravity_turn"/><param name="t_turn" value="{t_turn}"/>
  </block>
  <block name="V_dot" type="Fcn"><param name="expr" value="{g}*({n} - sin(u))"/></block>
  <block name="V" type="Integrator"><param name="x0" value="{V0}"/></block>
  <connect from="clock.y" to="prog.x"/>
  <connect from="prog.theta_c" to="V_dot.u"/>
  <connect from="V_dot.y" to="V.u"/>
  <connect from="V.y" to="prog.V"/>
  <log signal="prog.theta_c" name="gamma"/>
  <log signal="V.y" name="V"/>
</diagram>
"""


def main():
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "turn.xml")
        with open(path, "w") as f:
            f.write(DIAGRAM)
        p = subprocess.run([limber, "run", path], capture_output=True, text=True)
        if p.returncode != 0:
            print("FAIL: limber run:", p.returncode, p.stderr)
            return 1
    rows = list(csv.DictReader(p.stdout.splitlines()))
    t = np.array([float(r["time"]) for r in rows])
    gam = np.array([float(r["gamma"]) for r in rows])
    vel = np.array([float(r["V"]) for r in rows])

    # before t_turn: gamma is the table, V' = g (n - sin gamma_table(t))
    def rise(tt, y):
        return [g * (n - np.sin(np.interp(tt, bp, pitch)))]

    seg = [0.0, 2.0, t_turn]  # integrate piecewise so the table's kink is a segment end
    v = V0
    for a, b in zip(seg[:-1], seg[1:]):
        v = integrate.solve_ivp(rise, (a, b), [v], method="DOP853", rtol=1e-13,
                                atol=1e-12).y[0, -1]

    def turn(tt, y):
        V, G = y
        return [g * (n - np.sin(G)), -g * np.cos(G) / V]

    out = t[t >= t_turn]
    sol = integrate.solve_ivp(turn, (t_turn, stop), [v, pitch[-1]], method="DOP853",
                              rtol=1e-12, atol=1e-12, t_eval=out, dense_output=True)
    ref_v = np.concatenate([np.full(np.sum(t < t_turn), np.nan), sol.y[0]])
    ref_g = np.concatenate([np.interp(t[t < t_turn], bp, pitch), sol.y[1]])
    e_g = np.max(np.abs(gam - ref_g))
    mask = t >= t_turn
    e_v = np.max(np.abs(vel[mask] - ref_v[mask]) / ref_v[mask])
    print(f"gravity turn n = {n}, {t_turn}..{stop} s: gamma {gam[0]:.4f} -> {gam[-1]:.4f} rad, "
          f"V {vel[0]:.1f} -> {vel[-1]:.1f} m/s")
    print(f"max |gamma - scipy| = {e_g:.3g} rad, max |V - scipy|/V = {e_v:.3g}")
    failures = 0
    if not (e_g < 1e-8 and e_v < 1e-9):
        print("FAIL: limber and scipy disagree")
        failures += 1
    if not (gam[-1] < 1.0):  # the turn really happened (from 1.45 rad)
        print("FAIL: no turn")
        failures += 1
    return failures


sys.exit(main())
