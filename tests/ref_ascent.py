#!/usr/bin/env python3
"""The ascent demo (examples/ascent/demo.sh, docs/ascent.md) against references made here.

Runs the demo without pictures (the spatial vehicle examples/vehicles/ascent_3d.json, rigid and
flexible), then checks:
  1. the margins at max-q of each channel (roll, pitch, yaw: the diagonal pairs of the 3 x 3
     loop broken at the autopilot's output), rigid and flexible: limber lti margins --all
     (every crossing) and the summary row, against a crossing search on the pair's modal
     expansion L(jw) = sum_k c_k b_k / (jw - lambda_k) + D (numpy.linalg.eig, no linear solve,
     no unwrapped phase), each crossing refined by scipy.optimize.brentq;
  2. the same margins loop at a time (the two other channels closed, computed here from the
     3 x 3 model): pitch is decoupled from roll and yaw, so its margins are the same; roll and
     yaw couple weakly (printed); every loop-at-a-time closed loop is stable;
  3. the closed loop: the poles of the demo's closed-loop linearization (a second, separate
     linearization) are the eigenvalues of A - B (I + D)^-1 C of the open one, at all 16
     instants, and none is unstable;
  4. the rigid linear model at max-q: the entries dw'/dw, dq'/dw, dq'/dq (pitch) and dv'/dv,
     dr'/dv, dr'/dr (yaw) of the 6-DOF body against the closed form of DistributedAero3D's
     forces (alpha*_i = alpha - r_i q / V, beta*_i = beta + r_i r / V, F_z,i = -qbar S cn_i
     alpha*_i, F_y,i = -qbar S cn_i beta*_i, M_y = -sum r_i F_z,i, M_z = sum r_i F_y,i, with
     alpha = atan2(w, u), beta = asin(v / V), qbar = rho V^2 / 2, cn_i interpolated in Mach)
     differentiated by hand, plus the variable-mass terms in the rates (jet damping, -I_dot
     Omega: docs/physics/variable-mass.md), at the operating point the lin.json records, with
     the mass properties of a run resumed at max-q;
  5. the instants: max-q (largest qbar of flex.csv) is one of the 16 instants, and the lin.json
     model there starts from the run's state at that row (V and the quaternion of its x0 equal
     the CSV's).
Run as: python3 ref_ascent.py LIMBER SOURCE_DIR (Debian's python3, for numpy and scipy).
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
from scipy import optimize, special

limber, src = os.path.abspath(sys.argv[1]), sys.argv[2]
demo = os.path.join(src, "examples", "ascent", "demo.sh")
checks = failures = 0


def check(cond, msg):
    global checks, failures
    checks += 1
    if not cond:
        failures += 1
        print("FAIL:", msg)


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def model_at(path, t):
    with open(path) as f:
        ms = [m for m in json.load(f)["models"] if m["t"] == t]
    return ms[0] if ms else None


# ---- 1. margins from the modal expansion ----------------------------------------------------

def crossings(m, w_min, w_max):
    A = np.array(m["A"], float)
    B = np.array(m["B"], float).reshape(-1, 1)
    C = np.array(m["C"], float).reshape(1, -1)
    D = float(np.array(m["D"]).ravel()[0])
    lam, V = np.linalg.eig(A)
    b = np.linalg.solve(V, B).ravel()
    c = (C @ V).ravel()
    res = c * b
    keep = np.abs(res) > 0  # uncontrollable or unobservable modes add nothing

    def L(w):
        w = np.atleast_1d(np.asarray(w, float))
        return (res[keep][None, :] / (1j * w[:, None] - lam[keep][None, :])).sum(1) + D

    w = np.logspace(math.log10(w_min), math.log10(w_max), 20001)
    Lw = L(w)
    out = []
    for i in range(len(w) - 1):
        a, z = Lw[i], Lw[i + 1]
        if (a.imag < 0) != (z.imag < 0) and a.real < 0 and z.real < 0:
            wc = optimize.brentq(lambda x: L(x)[0].imag, w[i], w[i + 1], xtol=1e-15 * w[i])
            out.append(("gain_margin_db", wc, -20 * math.log10(abs(L(wc)[0])), math.nan))
        if (abs(a) < 1) != (abs(z) < 1):
            wc = optimize.brentq(lambda x: abs(L(x)[0]) - 1, w[i], w[i + 1], xtol=1e-15 * w[i])
            pm = math.degrees(math.atan2(L(wc)[0].imag, L(wc)[0].real)) + 180
            pm = pm - 360 if pm > 180 else pm
            out.append(("phase_margin_deg", wc, pm, math.radians(pm % 360) / wc))
    # The two ends, as limber lti margins takes them (docs/lti.md): w = 0 when L(0) is finite,
    # real and negative; w = inf when D < 0 (here the linearizer's rounding, |D| ~ 1e-36, gives
    # a "margin" of some 700 dB there).
    if np.linalg.cond(A) < 1e12:
        L0 = D - (C @ np.linalg.solve(A, B))[0, 0]
        if L0 < 0:
            out.insert(0, ("gain_margin_db", 0.0, -20 * math.log10(-L0), math.nan))
    if D < 0:
        out.append(("gain_margin_db", math.inf, -20 * math.log10(-D), math.nan))
    poles = np.linalg.eigvals(A - B @ C / (1 + D))
    return out, poles


CHANNELS = (("roll", 0), ("pitch", 1), ("yaw", 2))
W_MIN, W_MAX = 0.01, 100


def pair(m, i):
    """The diagonal pair i of the 3 x 3 loop: the other channels open."""
    A, B, C, D = (np.array(m[k], float) for k in "ABCD")
    return {"A": A, "B": B[:, [i]], "C": C[[i], :], "D": D[[i]][:, [i]]}


def loop_at_a_time(m, i):
    """Channel i's loop with the other two closed by u_o = -y_o (negative feedback)."""
    A, B, C, D = (np.array(m[k], float) for k in "ABCD")
    o = [k for k in range(B.shape[1]) if k != i]
    K = np.linalg.inv(np.eye(len(o)) + D[np.ix_(o, o)])
    return {"A": A - B[:, o] @ K @ C[o, :],
            "B": B[:, [i]] - B[:, o] @ K @ D[np.ix_(o, [i])],
            "C": C[[i], :] - D[np.ix_([i], o)] @ K @ C[o, :],
            "D": D[[i]][:, [i]] - D[np.ix_([i], o)] @ K @ D[np.ix_(o, [i])]}


def summary(ref):
    pms = [x[2] for x in ref if x[0] == "phase_margin_deg"]
    low = [x[2] for x in ref if x[0] == "gain_margin_db" and x[2] < 0]
    up = [x[2] for x in ref if x[0] == "gain_margin_db" and x[2] >= 0]
    dms = [x[3] for x in ref if x[0] == "phase_margin_deg"]
    return (min(pms, key=abs) if pms else math.inf, max(low) if low else -math.inf,
            min(up) if up else math.inf, min(dms) if dms else math.inf)


def num(x):
    return float(x)  # Python reads inf, -inf and nan as limber writes them


def check_margins(name, m, margins_csv, crossings_csv, i):
    t = m["t"]
    ref, poles = crossings(pair(m, i), W_MIN, W_MAX)
    got = rows(crossings_csv)
    check(len(got) == len(ref), f"{name}: {len(got)} crossings at max-q, reference {len(ref)}")
    for r, (kind, w, margin, delay) in zip(got, ref):
        dg = num(r["delay_margin_s"])
        okw = num(r["w"]) == w if w in (0.0, math.inf) else abs(num(r["w"]) / w - 1) < 1e-7
        check(r["kind"] == kind and okw
              and abs(num(r["margin"]) - margin) < 1e-6
              and (math.isnan(delay) and math.isnan(dg) or abs(dg - delay) < 1e-7),
              f"{name}: {r['kind']} at {r['w']}: {r['margin']} (delay {dg}); "
              f"reference {kind} at {w:.12g}: {margin:.12g} (delay {delay:.12g})")
    s = [r for r in rows(margins_csv) if num(r["t"]) == t][0]
    pm, low, up, dm = summary(ref)
    for col, want in (("pm_deg", pm), ("gm_low_db", low), ("gm_up_db", up),
                      ("delay_margin_s", dm)):
        g = num(s[col])
        check(g == want if math.isinf(want) else abs(g - want) < 1e-6,
              f"{name}: {col} {s[col]}, reference {want!r}")
    # The pair closed alone (the other channels open): limber's max_re, the same matrix here.
    check(abs(num(s["max_re"]) - poles.real.max()) < 1e-8,
          f"{name}: max_re {s['max_re']}, reference {poles.real.max():.12g}")
    print(f"{name} at max-q (t = {t}): pm {pm:.4f} deg, gain margins {low:.4f} / {up:.4f} dB, "
          f"delay margin {dm:.5f} s, {len(ref)} crossings: agree")
    # Loop at a time.
    lat, lpoles = crossings(loop_at_a_time(m, i), W_MIN, W_MAX)
    check(len(lat) == len(ref), f"{name}: loop at a time {len(lat)} crossings, pair {len(ref)}")
    diff = max((abs(a[2] - b[2]) for a, b in zip(lat, ref)), default=0)
    limit = 1e-6 if name.endswith("pitch") else 0.01
    check(diff < limit, f"{name}: loop-at-a-time margins differ from the pair's by {diff:.3g} "
          f"(limit {limit})")
    check(lpoles.real.max() <= 1e-6, f"{name}: loop at a time unstable: {lpoles.real.max()}")
    print(f"{name}: loop at a time (other channels closed): margins within {diff:.2g} dB or "
          f"degree of the pair's; closed loop max re {lpoles.real.max():.3g}")


def check_closed(name, lin, closed):
    with open(lin) as f:
        opens = json.load(f)["models"]
    with open(closed) as f:
        closeds = json.load(f)["models"]
    check([m["t"] for m in opens] == [m["t"] for m in closeds], f"{name}: instants differ")
    worst = 0.0
    top = -math.inf
    for mo, mc in zip(opens, closeds):
        A, B, C, D = (np.array(mo[k], float) for k in "ABCD")
        want = np.linalg.eigvals(A - B @ np.linalg.solve(np.eye(D.shape[0]) + D, C))
        got = np.linalg.eigvals(np.array(mc["A"], float))
        check(len(want) == len(got), f"{name} t={mo['t']}: {len(got)} poles, {len(want)}")
        # each pole of one set against the nearest of the other
        d = max(np.min(np.abs(want[:, None] - got[None, :]), axis=1) / np.maximum(1, np.abs(want)))
        worst = max(worst, d)
        top = max(top, got.real.max())
    check(worst < 1e-6, f"{name}: closed-loop poles differ from the open model closed by "
          f"{worst:.3g}")
    check(top <= 1e-6, f"{name}: a closed-loop pole at re {top}")
    print(f"{name}: closed-loop poles = eig(A - B (I + D)^-1 C) of the open model to {worst:.1e} "
          f"at the 16 instants; largest real part {top:.3g}")


# ---- 4. the rigid body's aerodynamic derivatives in closed form -----------------------------

def check_rigid_closed_form(vehicle, m, row, mp):
    """mp: the mass block's outputs at the instant (m, I, I_dot, mdot)."""
    st = m["states"]
    x0 = dict(zip(st, m["x0"]))
    ix = {k: st.index(f"vehicle.body.x{n}") for k, n in
          (("u", 1), ("v", 2), ("w", 3), ("p", 4), ("q", 5), ("r", 6))}
    u, v, w = (x0[f"vehicle.body.x{n}"] for n in (1, 2, 3))
    q, r_ = x0["vehicle.body.x5"], x0["vehicle.body.x6"]
    s = np.array(vehicle["stations"], float)
    aero = vehicle["aerodynamics"]
    S = float(aero["S_ref"])
    x_cg = float(row["x_cg"])
    mass, I, I_dot, mdot = mp["m"], mp["I"], mp["I_dot"], mp["mdot"]
    Iyy, Izz = I[4], I[8]
    check(all(I[k] == 0 for k in (1, 2, 3, 5, 6, 7)), f"the rigid inertia is not diagonal: {I}")
    V = math.sqrt(u * u + v * v + w * w)
    rho = 2 * float(row["qbar"]) / float(row["V"]) ** 2  # the atmosphere at the run's altitude
    a_sound = float(row["V"]) / float(row["mach"])
    qbar = rho * V * V / 2
    mach = V / a_sound
    # cn per station at this Mach number, linear between the table's rows, and its slope
    if "mach" in aero:
        tab = np.array(aero["cn"], float)
        mb = np.array(aero["mach"], float)
        k = int(np.clip(np.searchsorted(mb, mach) - 1, 0, len(mb) - 2))
        dcn = (tab[k + 1] - tab[k]) / (mb[k + 1] - mb[k])
        cn = tab[k] + dcn * (mach - mb[k])
    else:
        cn = np.array(aero["cn"], float) * np.ones(len(s))
        dcn = np.zeros(len(s))
    alpha = math.atan2(w, u)
    beta = math.asin(v / V)
    r = x_cg - s
    check(v == 0 and r_ == 0, f"the operating point leaves the pitch plane: v {v}, r {r_}")
    alpha_i = alpha - r * q / V
    # pitch: d/dw of qbar (rho w), of cn (through Mach = V / a) and of alpha_i
    # (alpha = atan2(w, u); V in r q / V)
    dM_dw = w / V / a_sound
    da_dw = u / (u * u + w * w) + r * q * w / V ** 3
    dload_dw = rho * w * cn * alpha_i + qbar * dcn * dM_dw * alpha_i + qbar * cn * da_dw
    dFz_dw = -S * dload_dw.sum()
    dMy_dw = S * (r * dload_dw).sum()
    dMy_dq = S * (cn * r * qbar * (-r / V)).sum()
    # yaw, at v = r = 0: beta = asin(v / V), d beta / dv = 1 / V; beta_i = 0 there (so the
    # qbar and Mach terms vanish)
    dload_dv = qbar * cn / V
    dFy_dv = -S * dload_dv.sum()
    dMz_dv = -S * (r * dload_dv).sum()
    dMz_dr = -S * (r * cn * qbar * (r / V)).sum()
    # The variable-mass terms of docs/physics/variable-mass.md (VM2) that depend on the rates:
    # jet damping sum mdot_k e_k x (Omega x e_k), mdot_k = mdot / K, e_k = (x_cg - x_exit, y_k,
    # z_k): in pitch mdot mean(e_x^2 + e_z^2) q, in yaw mdot mean(e_x^2 + e_y^2) r; and -I_dot
    # Omega. (Omega x (I Omega) adds nothing at p = 0.)
    ex = np.array([x_cg - e["gimbal_station"] for e in vehicle["engines"]])
    ey = np.array([e.get("y_gimbal", 0.0) for e in vehicle["engines"]])
    ez = np.array([e.get("z_gimbal", 0.0) for e in vehicle["engines"]])
    jet_q = mdot * np.mean(ex ** 2 + ez ** 2) - I_dot[4]
    jet_r = mdot * np.mean(ex ** 2 + ey ** 2) - I_dot[8]
    A = np.array(m["A"], float)
    for name, got, want in (("dw'/dw", A[ix["w"], ix["w"]], dFz_dw / mass),
                            ("dq'/dw", A[ix["q"], ix["w"]], dMy_dw / Iyy),
                            ("dq'/dq", A[ix["q"], ix["q"]], (dMy_dq + jet_q) / Iyy),
                            ("dv'/dv", A[ix["v"], ix["v"]], dFy_dv / mass),
                            ("dr'/dv", A[ix["r"], ix["v"]], dMz_dv / Izz),
                            ("dr'/dr", A[ix["r"], ix["r"]], (dMz_dr + jet_r) / Izz)):
        check(abs(got / want - 1) < 1e-8,
              f"rigid at max-q: {name} = {got!r}, closed form {want!r} (relative "
              f"{abs(got / want - 1):.2g})")
        print(f"rigid at max-q: {name} = {got:.10g}, closed form {want:.10g}, "
              f"relative difference {abs(got / want - 1):.1e}")
    print(f"rigid at max-q: Mach {mach:.4f}, mass {mass:.1f} kg, Iyy {Iyy:.6g} kg m^2; "
          f"jet damping and -I_dot make {jet_q / Iyy:.5g} of dq'/dq")
    # mu_alpha = dq'/dalpha: the airframe's static instability, for the page
    mu = dMy_dw / Iyy * V
    print(f"rigid at max-q: mu_alpha = {mu:.4f} 1/s^2 (sqrt {math.sqrt(mu):.4f} 1/s)")


with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "demo")
    p = subprocess.run(["bash", demo, limber, out, "--no-pictures"], capture_output=True,
                       text=True)
    check(p.returncode == 0, f"demo.sh exit {p.returncode}:\n{p.stdout}\n{p.stderr}")
    if p.returncode != 0:
        print(f"ref_ascent: {checks} checks, {failures} failures")
        sys.exit(1)
    csvs = {v: rows(os.path.join(out, f"{v}.csv")) for v in ("rigid", "flex")}
    with open(os.path.join(out, "maxq.txt")) as f:
        tq = float(f.read())
    with open(os.path.join(out, "instants.txt")) as f:
        at = [float(x) for x in f.read().split(",")]

    # 5. max-q and the instants, from the run's own output
    qs = [float(r["qbar"]) for r in csvs["flex"]]
    i = int(np.argmax(qs))
    check(float(csvs["flex"][i]["time"]) == tq, f"max-q of flex.csv at "
          f"{csvs['flex'][i]['time']}, the demo says {tq}")
    check(len(at) == 16 and tq in at and at == sorted(at), f"instants {at}")
    models = {}
    for v in ("rigid", "flex"):
        lin = os.path.join(out, f"{v}.lin.json")
        with open(lin) as f:
            ts = [mm["t"] for mm in json.load(f)["models"]]
        check(ts == at, f"{v}: the lin.json's instants {ts}, the demo's {at}")
        m = models[v] = model_at(lin, tq)
        x0 = dict(zip(m["states"], m["x0"]))
        row = [r for r in csvs[v] if float(r["time"]) == tq][0]
        Vlin = math.sqrt(sum(x0[f"vehicle.body.x{n}"] ** 2 for n in (1, 2, 3)))
        quat = [x0[f"vehicle.body.x{n}"] for n in (7, 8, 9, 10)]
        check(abs(Vlin / float(row["V"]) - 1) < 1e-12 and
              quat == [float(row[f"quat[{k}]"]) for k in (1, 2, 3, 4)],
              f"{v}: the model at max-q starts from V {Vlin!r}, quaternion {quat}; the run's "
              f"row: {row['V']}, {[row[f'quat[{k}]'] for k in (1, 2, 3, 4)]}")

    # 1, 2. the margins at max-q, both vehicles, every channel
    for v in ("rigid", "flex"):
        for ch, k in CHANNELS:
            check_margins(f"{v} {ch}", models[v], os.path.join(out, f"{v}_{ch}_margins.csv"),
                          os.path.join(out, f"{v}_{ch}_maxq_crossings.csv"), k)
        # 3. the closed loop
        check_closed(v, os.path.join(out, f"{v}.lin.json"),
                     os.path.join(out, f"{v}_closed.lin.json"))

    # 4. the rigid model's derivatives; the mass and inertia from a short run
    with open(os.path.join(src, "examples", "vehicles", "ascent_3d.json")) as f:
        vehicle = json.load(f)
    # the mass block's outputs at max-q: a run resumed from the snapshot there
    p = subprocess.run([limber, "run", os.path.join(out, "rigid.xml"), "-q", "--resume",
                        os.path.join(out, "rigid.lbt"), "--at", repr(tq), "--stop-time",
                        repr(tq + 0.5), "--log", "vehicle.mass.I=I", "--log",
                        "vehicle.mass.I_dot=I_dot", "--log", "vehicle.mass.mdot=mdot",
                        "--log", "vehicle.mass.m=m"], capture_output=True, text=True)
    check(p.returncode == 0, f"resume rigid.xml at max-q for the mass properties: {p.stderr}")
    first = list(csv.DictReader(p.stdout.splitlines()))[0]
    check(float(first["time"]) == tq, f"the resumed run starts at {first['time']}, not {tq}")
    mp = {"m": float(first["m"]), "mdot": float(first["mdot"]),
          "I": [float(first[f"I[{k}]"]) for k in range(1, 10)],
          "I_dot": [float(first[f"I_dot[{k}]"]) for k in range(1, 10)]}
    row = [r for r in csvs["rigid"] if float(r["time"]) == tq][0]
    check(mp["m"] == float(row["mass"]), f"mass {mp['m']} at max-q, the run's {row['mass']}")
    check_rigid_closed_form(vehicle, models["rigid"], row, mp)

print(f"ref_ascent: {checks} checks, {failures} failures")
sys.exit(1 if failures else 0)
