#!/usr/bin/env python3
"""The spatial vehicle of limber vehicle assemble ("model": "spatial", docs/vehicle-file.md)
against references made another way.

1. Its pitch plane equals the pitch-plane model of today (RigidBodyPitch, FlexBeam, Slosh,
   GimbaledEngine, DistributedAero, the single-axis sensors and the one-channel law) for the
   ascent example examples/vehicles/ascent_vehicle.json flown 0-150 s: with constant mass, no
   yaw or roll input and the linearised pendulum the spatial model's equations reduce exactly
   to the pitch-plane ones, so every pitch signal must agree (1e-9 of its peak).
2. A symmetric vehicle's yaw plane equals its pitch plane: the same vehicle standing on the pad,
   open loop, with a gimbal step in delta_y and, in a second run, in -delta_z. Turned by -90 deg
   about its axis (x, y, z) -> (x, z, -y) the one run is the other, and the vertical is an axis
   of symmetry of gravity and the atmosphere, so r = -q, v = w, beta = alpha, the yaw beam's
   modes are the pitch beam's, the slosh moves along y as it did along z (1e-12 of each peak).
3. The rocket equation: the ascent example in vacuum without gravity (cn = 0, g = 0, no gimbal
   command), its mass from the propellant the engines draw: V - V0 = Isp g0 ln(m0/m(t)) with
   m0 and the flow computed here from the file's tanks and engines (rigid and flexible, 1e-9
   relative). The same with the mass from a table over time in two pieces of different slopes
   (and the tanks' fill tables driving the slosh): V - V0 = sum T/|mdot_k| ln(m_k/m_k+1).
4. Coefficients against Mach: a Mach table whose rows are all 1.3 cn flies like the constant
   coefficients 1.3 cn (the ScheduledGains on the unit-coefficient loads and the resultant Gains
   against DistributedAero3D's own sums), 1e-9; the loads of the ascent example against numpy's
   interpolation of its table at the logged Mach number (1e-12). The moving CG: the ascent with
   its engines' and tanks' moments taken about another reference station and moved to the CG
   flies the same (1e-9).
5. The spatial ascent example examples/vehicles/ascent_3d.json, rigid (--rigid) and flexible,
   0-150 s: it follows its flight program through max-q.

Run as: python3 ref_vehicle3d.py LIMBER SOURCE_DIR (Debian's python3, for numpy).
"""
import copy
import io
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

limber, src = sys.argv[1], sys.argv[2]
failures = 0
G0 = 9.80665  # standard gravity, the g0 of the specific impulse


def fail(msg):
    global failures
    failures += 1
    print("FAIL:", msg)


def load(name):
    with open(os.path.join(src, "examples", "vehicles", name)) as f:
        return json.load(f)


def assemble(tmp, vehicle, name, *opts):
    vfile = os.path.join(tmp, name + ".json")
    with open(vfile, "w") as f:
        json.dump(vehicle, f)
    out = os.path.join(tmp, name + "_diagram.json")
    p = subprocess.run([limber, "vehicle", "assemble", vfile, "-o", out, *opts],
                       capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"assemble {name}: exit {p.returncode}: {p.stderr.strip()}")
        return None
    with open(out) as f:
        return json.load(f)


def run(tmp, diagram, name, *opts):
    path = os.path.join(tmp, name + "_run.json")
    with open(path, "w") as f:
        json.dump(diagram, f)
    p = subprocess.run([limber, "run", path, *opts], capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"run {name}: exit {p.returncode}: {p.stderr.strip()}")
        return None
    return np.genfromtxt(io.StringIO(p.stdout), delimiter=",", names=True)


def fly(tmp, vehicle, name, *opts, extra_logs=(), edit=None):
    d = assemble(tmp, vehicle, name, *opts)
    if d is None:
        return None
    for sig, as_name in extra_logs:
        d["log"].append({"signal": sig, "name": as_name})
    if edit is not None:
        edit(d)
    return run(tmp, d, name)


def compare(title, a, b, pairs, tol):
    """Largest |a - sign b| over the run, relative to each signal's peak (at least 1e-300)."""
    worst, where = 0.0, ""
    for x, y, sign in pairs:
        peak = float(np.max(np.abs(a[x])))
        if peak == 0.0:
            fail(f"{title}: {x} never moves: the comparison would prove nothing")
            continue
        err = float(np.max(np.abs(a[x] - sign * b[y]))) / peak
        if err > worst:
            worst, where = err, x
        if not err <= tol:
            fail(f"{title}: {x} vs {y}: {err:.3g} of its peak {peak:.3g} (required {tol:g})")
    print(f"{title}: {len(pairs)} signals, {len(a['time'])} rows, largest difference "
          f"{worst:.3g} of the peak ({where})")


with tempfile.TemporaryDirectory() as tmp:
    # ---- 1. the spatial pitch plane against the pitch-plane model ---------------------------
    pitch = load("ascent_vehicle.json")
    spatial = copy.deepcopy(pitch)
    spatial["model"] = "spatial"
    spatial["mass"]["Ixx"] = 5e4
    for t in spatial["tanks"]:
        t["pendulum"] = "linear"  # Slosh2Axis with small_angle: in one plane exactly Slosh
    P = fly(tmp, pitch, "pitch")
    S = fly(tmp, spatial, "spatial")
    if P is not None and S is not None:
        compare("spatial pitch plane vs the pitch-plane ascent 0-150 s", P, S,
                [("theta", "euler2", 1), ("q", "omega2", 1), ("alpha", "alpha", 1),
                 ("V", "V", 1), ("altitude", "altitude", 1), ("qbar", "qbar", 1),
                 ("engine_delta", "engine_delta_y", 1), ("gyro", "gyro2", 1),
                 ("att_gyro", "att_gyro2", 1), ("acc", "acc3", 1), ("eta1", "eta_pitch1", 1),
                 ("eta2", "eta_pitch2", 1), ("lox_state1", "lox_state2", 1),
                 ("lox_state2", "lox_state4", 1), ("theta_c", "theta_c", 1)], 1e-9)
        for k in ("euler1", "euler3", "omega1", "omega3", "beta", "eta_yaw1",
                  "engine_delta_z"):
            if np.max(np.abs(S[k])) != 0.0:
                fail(f"the symmetric pitch-plane ascent moves {k}: {np.max(np.abs(S[k])):.3g}")

    # ---- 2. the yaw plane equals the pitch plane ---------------------------------------------
    sym = copy.deepcopy(spatial)
    del sym["control"], sym["program"]
    sym["tanks"][0]["pendulum"] = "spherical"
    sym["simulation"]["stop_time"] = 8
    logs = (("vehicle.V_body", "Vb"), ("vehicle.pos", "pos"))

    def command(value):
        def edit(d):
            d["blocks"]["gimbal_command"]["params"]["value"] = value
        return edit

    A = fly(tmp, sym, "sym_pitch", extra_logs=logs, edit=command("[0 0.002 0]"))
    B = fly(tmp, sym, "sym_yaw", extra_logs=logs, edit=command("[0 0 -0.002]"))
    if A is not None and B is not None:
        compare("yaw plane (delta_z = -0.002) vs pitch plane (delta_y = 0.002), 0-8 s on the pad",
                A, B,
                [("omega2", "omega3", -1), ("Vb3", "Vb2", 1), ("Vb1", "Vb1", 1),
                 ("pos1", "pos2", 1), ("altitude", "altitude", 1), ("alpha", "beta", 1),
                 ("qbar", "qbar", 1), ("engine_delta_y", "engine_delta_z", -1),
                 ("gyro2", "gyro3", -1), ("acc3", "acc2", 1), ("acc1", "acc1", 1),
                 ("eta_pitch1", "eta_yaw1", 1), ("eta_pitch2", "eta_yaw2", 1),
                 ("lox_state2", "lox_state1", 1), ("lox_state4", "lox_state3", 1)], 1e-12)

    # ---- 3. the rocket equation --------------------------------------------------------------
    a3d = load("ascent_3d.json")
    vac = copy.deepcopy(a3d)
    vac["flight"]["gravity"] = 0
    vac["aerodynamics"] = {"S_ref": vac["aerodynamics"]["S_ref"],
                           "cn": [0.0] * len(vac["stations"])}
    del vac["control"], vac["program"]
    # jet_damping: with no rotation none of its terms acts; "full" adds the internal flow's
    # -2 mdot rho_c', which the rocket equation leaves out (docs/physics/variable-mass.md)
    vac["mass"]["terms"] = "jet_damping"
    m0 = vac["mass"]["dry_mass"] + sum(t["density"] * math.pi * t["radius"]**2 * t["fill"]
                                       for t in vac["tanks"])
    isp = vac["engines"][0]["isp"]
    if any(e["isp"] != isp for e in vac["engines"]):
        fail("the rocket-equation check wants one Isp")
    thrust = sum(e["thrust"] for e in vac["engines"])
    flow = thrust / (isp * G0)
    V0 = vac["flight"]["V"]
    for opts in ((), ("--rigid",)):
        R = fly(tmp, vac, "vacuum" + "".join(opts).replace("-", "_"), *opts)
        if R is None:
            continue
        t = R["time"]
        m = m0 - flow * t
        dv = isp * G0 * np.log(m0 / m)
        e_v = float(np.max(np.abs(R["V"] - V0 - dv) / dv[-1]))
        e_m = float(np.max(np.abs(R["mass"] - m) / m0))
        print(f"rocket equation{' (rigid)' if opts else ''}: m {m0:.1f} -> {m[-1]:.1f} kg in "
              f"{t[-1]:g} s, dv = {dv[-1]:.9f} m/s; max |V - V0 - Isp g0 ln(m0/m)|/dv = "
              f"{e_v:.3g}, max |m - (m0 - flow t)|/m0 = {e_m:.3g}")
        if not (e_v < 1e-9 and e_m < 1e-12):
            fail("the vacuum burn departs from the rocket equation")
        if not np.max(np.abs(R["omega2"])) == 0.0:
            fail("the vacuum burn turns")

    # a mass table over time, two pieces of different slopes, the tanks' fill over it
    tab = copy.deepcopy(vac)
    times, masses = [0.0, 60.0, 150.0], [45000.0, 30000.0, 20000.0]
    tab["mass"] = {"variation": "time", "times": times, "m": masses, "x_cg": [17.5, 17.2, 16.0],
                   "I": [[4e4, 2.0e6, 2.0e6], [3.5e4, 1.7e6, 1.7e6], [3e4, 1.4e6, 1.4e6]],
                   "terms": "jet_damping"}
    for k, t in enumerate(tab["tanks"]):
        t.pop("share", None)
        t["fill_table"] = [t["fill"], 0.6 * t["fill"], 0.05 * t["fill"]]
    for e in tab["engines"]:
        del e["isp"]
    R = fly(tmp, tab, "table")
    if R is not None:
        t = R["time"]
        mdot = [(masses[k + 1] - masses[k]) / (times[k + 1] - times[k]) for k in range(2)]
        m = np.where(t <= times[1], masses[0] + mdot[0] * t, masses[1] + mdot[1] * (t - times[1]))
        dv = np.where(t <= times[1], thrust / -mdot[0] * np.log(masses[0] / m),
                      thrust / -mdot[0] * np.log(masses[0] / masses[1])
                      + thrust / -mdot[1] * np.log(masses[1] / m))
        e_v = float(np.max(np.abs(R["V"] - V0 - dv) / dv[-1]))
        print(f"mass table (two pieces, tanks draining): dv(150) = {dv[-1]:.9f} m/s, "
              f"max |V - V0 - sum T/|mdot| ln(m_k/m)|/dv = {e_v:.3g}")
        if not e_v < 1e-9:
            fail("the mass-table burn departs from its closed form")

    # ---- 4. coefficients against Mach ---------------------------------------------------------
    const = copy.deepcopy(a3d)
    base = np.array(load("ascent_vehicle.json")["aerodynamics"]["cn"], dtype=float)
    const["aerodynamics"] = {"S_ref": 7, "cn": (1.3 * base).tolist()}
    table = copy.deepcopy(a3d)
    table["aerodynamics"] = {"S_ref": 7, "mach": [0, 2, 5], "cn": [(1.3 * base).tolist()] * 3}
    C = fly(tmp, const, "mach_const")
    T = fly(tmp, table, "mach_table")
    if C is not None and T is not None:
        compare("Mach table of equal rows 1.3 cn vs constant 1.3 cn, ascent 0-150 s", C, T,
                [(k, k, 1) for k in ("euler2", "omega2", "alpha", "V", "qbar", "mach",
                                     "engine_l_delta_y", "eta_pitch1", "lox_state2")],
                1e-9)

    # the lookup itself: ascent_3d's loads against numpy's interpolation of its table at the
    # logged Mach number, -qbar S_ref cn_i(M) alpha*_i, their sum and moment about x_ref
    aero = a3d["aerodynamics"]
    n = len(a3d["stations"])
    logs = [("vehicle.aero.alpha_local", "al"), ("vehicle.aero.beta_local", "bl"),
            ("vehicle.aero_F.y", "F"), ("vehicle.aero_M.y", "M")]
    t0 = time.monotonic()
    FLEX = fly(tmp, a3d, "ascent_3d", extra_logs=logs)
    flex_wall = time.monotonic() - t0
    R = FLEX
    if R is not None:
        mach_bp = np.array(aero["mach"])
        cn = np.array(aero["cn"])
        s_i = np.array(a3d["stations"], dtype=float)
        x_ref = a3d["mass"]["x_dry"]
        al = np.stack([R[f"al{i + 1}"] for i in range(n)], axis=1)
        bl = np.stack([R[f"bl{i + 1}"] for i in range(n)], axis=1)
        c = np.stack([np.interp(R["mach"], mach_bp, cn[:, i]) for i in range(n)], axis=1)
        Fz = -R["qbar"][:, None] * aero["S_ref"] * c * al
        Fy = -R["qbar"][:, None] * aero["S_ref"] * c * bl
        ref = {"F2": Fy.sum(1), "F3": Fz.sum(1), "M2": -((x_ref - s_i) * Fz).sum(1),
               "M3": ((x_ref - s_i) * Fy).sum(1)}
        worst = 0.0
        for k in ("F3", "M2"):
            peak = float(np.max(np.abs(ref[k])))
            worst = max(worst, float(np.max(np.abs(R[k] - ref[k]))) / peak)
        for k in ("F2", "M3"):
            worst = max(worst, float(np.max(np.abs(R[k] - ref[k]))) / float(np.max(np.abs(ref["F3"]))))
        print(f"Mach table: the loads of ascent_3d (Mach {R['mach'].min():.2f} to "
              f"{R['mach'].max():.2f}) against numpy's interpolation of the file's table: "
              f"{worst:.3g} of the peak")
        if not worst < 1e-12:
            fail("the Mach-table loads differ from the table interpolated")
        if not (R["mach"].max() > aero["mach"][-2] and R["mach"].min() < aero["mach"][1]):
            fail("the ascent does not cross the Mach table")

    # the moving CG: the engines and tanks take their moments about the fixed station x_ref
    # and the diagram moves them to the current CG; the flight must not depend on the station
    # chosen (x_dry = 15 by default, here 5 m ahead of it), or the move is wrong
    d = assemble(tmp, a3d, "x_ref")
    if d is not None:
        R1 = FLEX
        R2 = run(tmp, d, "x_ref_10", "--set", "x_ref=10")
        if R1 is not None and R2 is not None:
            compare("ascent_3d with its moments moved from x_ref = 10 instead of 15", R1, R2,
                    [(k, k, 1) for k in ("euler2", "omega2", "alpha", "V", "qbar",
                                         "engine_l_delta_y", "engine_r_delta_y", "eta_pitch1",
                                         "lox_state2", "fuel_state2", "x_cg")], 1e-9)

    # ---- 5. the spatial ascent, rigid and flexible --------------------------------------------
    for opts in (("--rigid",), ()):
        if opts:
            t0 = time.monotonic()
            R = fly(tmp, a3d, "ascent_3d_rigid", *opts)
            wall = time.monotonic() - t0
        else:
            R, wall = FLEX, flex_wall
        if R is None:
            continue
        t = R["time"]
        turn = t >= 20
        track = float(np.max(np.abs(R["euler2"][turn] - R["theta_c"][turn])))
        k = int(np.argmax(R["qbar"]))
        print(f"ascent_3d{' --rigid' if opts else ''}: {wall:.1f} s to assemble and run 0-150 s; "
              f"max |theta - theta_c| from 20 s {track:.3g} rad; max-q {R['qbar'][k]:.0f} Pa at "
              f"{t[k]:.1f} s, {R['altitude'][k]:.0f} m, Mach {R['mach'][k]:.2f}; at 150 s "
              f"V = {R['V'][-1]:.0f} m/s, h = {R['altitude'][-1]:.0f} m, m = {R['mass'][-1]:.0f} kg")
        if not track < 0.01:
            fail("the spatial ascent does not follow its flight program")
        if not (20 < t[k] < 140 and R["qbar"][-1] < 0.2 * R["qbar"][k]):
            fail("no max-q inside the spatial ascent")
        if not np.max(np.abs(R["euler1"])) < 1e-6:
            fail(f"the spatial ascent rolls: {np.max(np.abs(R['euler1'])):.3g} rad")

sys.exit(1 if failures else 0)
