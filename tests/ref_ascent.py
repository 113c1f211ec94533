#!/usr/bin/env python3
"""The ascent demo (examples/ascent/demo.sh, docs/ascent.md) against references made here.

Runs the demo without pictures, then checks at max-q:
  1. the margins: limber lti margins --all (every crossing) and the summary row, against a
     crossing search on the loop's modal expansion L(jw) = sum_k c_k b_k / (jw - lambda_k) + D
     (numpy.linalg.eig, no linear solve, no unwrapped phase), each crossing refined by
     scipy.optimize.brentq; the closed loop's poles by numpy's eigenvalues of A - B C / (1 + D);
  2. the rigid linear model: the entries dw'/dw, dq'/dw and dq'/dq of the body against the
     closed form of DistributedAero's forces (docs/physics/aerodynamics.md: the local angle
     alpha_i = alpha - r_i q / V + slope_i, F_i = -qbar S cn_i alpha_i, My = -sum r_i F_i, with
     alpha = atan2(w, u), V = |(u, w)| and qbar = rho V^2 / 2) differentiated by hand, at the
     operating point the lin.json records, with the rigid file's mass, CG and inertia;
  3. the instants: max-q (largest qbar of flex.csv) is one of the 16 instants, and the lin.json
     model there starts from the run's state at that row (V from its x0 equals the CSV's V);
  4. the rigid data file: valid against schemas/vehicle.schema.json; the flexible file with its
     slosh mass m1 (NASA SP-106's formula, J1' root from scipy.special.jnp_zeros) lumped onto
     the structure: the same total mass and first moment.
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
    poles = np.linalg.eigvals(A - B @ C / (1 + D))
    return out, poles


def check_margins(name, lin, margins_csv, crossings_csv, t, w_min, w_max):
    m = model_at(lin, t)
    ref, poles = crossings(m, w_min, w_max)
    got = rows(crossings_csv)
    check(len(got) == len(ref), f"{name}: {len(got)} crossings at max-q, reference {len(ref)}")
    for r, (kind, w, margin, delay) in zip(got, ref):
        dg = float(r["delay_margin_s"])
        check(r["kind"] == kind and abs(float(r["w"]) / w - 1) < 1e-7
              and abs(float(r["margin"]) - margin) < 1e-6
              and (math.isnan(delay) and math.isnan(dg) or abs(dg - delay) < 1e-7),
              f"{name}: {r['kind']} at {r['w']}: {r['margin']} (delay {dg}); "
              f"reference {kind} at {w:.12g}: {margin:.12g} (delay {delay:.12g})")
    s = [r for r in rows(margins_csv) if float(r["t"]) == t][0]
    pms = [x[2] for x in ref if x[0] == "phase_margin_deg"]
    low = [x[2] for x in ref if x[0] == "gain_margin_db" and x[2] < 0]
    up = [x[2] for x in ref if x[0] == "gain_margin_db" and x[2] >= 0]
    pm = min(pms, key=abs)
    check(abs(float(s["pm_deg"]) - pm) < 1e-6, f"{name}: pm_deg {s['pm_deg']}, reference {pm}")
    check(abs(float(s["gm_low_db"]) - max(low)) < 1e-6,
          f"{name}: gm_low_db {s['gm_low_db']}, reference {max(low)}")
    check(abs(float(s["gm_up_db"]) - min(up)) < 1e-6,
          f"{name}: gm_up_db {s['gm_up_db']}, reference {min(up)}")
    dm = min(x[3] for x in ref if x[0] == "phase_margin_deg")
    check(abs(float(s["delay_margin_s"]) - dm) < 1e-7,
          f"{name}: delay_margin_s {s['delay_margin_s']}, reference {dm}")
    mr = poles.real.max()
    check(abs(float(s["max_re"]) - mr) < 1e-8 and s["stable"] == "1" and mr <= 1e-6,
          f"{name}: max_re {s['max_re']} stable {s['stable']}, reference {mr:.3g}")
    print(f"{name} at max-q (t = {t}): pm {pm:.4f} deg, gain margins {max(low):.4f} / "
          f"{min(up):.4f} dB, delay margin {dm:.5f} s, {len(ref)} crossings: agree")


# ---- 2. the rigid body's aerodynamic derivatives in closed form -----------------------------

def check_rigid_closed_form(vehicle, lin, csv_rows, t):
    m = model_at(lin, t)
    st = m["states"]
    iu, iw, iq = (st.index(f"vehicle.body.x{k}") for k in (1, 2, 3))
    u, w, q = m["x0"][iu], m["x0"][iw], m["x0"][iq]
    s = np.array(vehicle["stations"], float)
    mi = np.array(vehicle["structure"]["masses"], float)
    cn = np.array(vehicle["aerodynamics"]["cn"], float)
    S = float(vehicle["aerodynamics"]["S_ref"])
    M0 = mi.sum()
    x_cg = (mi * s).sum() / M0   # the file gives no "mass": the defaults of docs/vehicle-file.md
    Iyy = (mi * (s - x_cg) ** 2).sum()
    row = [r for r in csv_rows if float(r["time"]) == t][0]
    V = math.hypot(u, w)
    rho = 2 * float(row["qbar"]) / float(row["V"]) ** 2   # the atmosphere at the run's altitude
    qbar = rho * V * V / 2
    alpha = math.atan2(w, u)
    r = x_cg - s
    # The frozen beam's slope enters alpha_i as a constant (1e-7 rad here): left out, its
    # share of the derivatives below (through rho w alpha_i) is below 1e-9 relative.
    alpha_i = alpha - r * q / V
    dqbar_dw = rho * w
    dalpha_i_dw = u / V ** 2 + r * q * w / V ** 3
    dFz_dw = -S * (cn * (dqbar_dw * alpha_i + qbar * dalpha_i_dw)).sum()
    dMy_dw = S * (cn * r * (dqbar_dw * alpha_i + qbar * dalpha_i_dw)).sum()
    dMy_dq = S * (cn * r * qbar * (-r / V)).sum()
    A = np.array(m["A"], float)
    for name, got, want in (("dw'/dw", A[iw, iw], dFz_dw / M0),
                            ("dq'/dw", A[iq, iw], dMy_dw / Iyy),
                            ("dq'/dq", A[iq, iq], dMy_dq / Iyy)):
        check(abs(got / want - 1) < 1e-8,
              f"rigid at max-q: {name} = {got!r}, closed form {want!r} (relative "
              f"{abs(got / want - 1):.2g})")
        print(f"rigid at max-q: {name} = {got:.10g}, closed form {want:.10g}, "
              f"relative difference {abs(got / want - 1):.1e}")
    # mu_alpha = dq'/dalpha: the airframe's static instability, for the page
    mu = dMy_dw / Iyy * V
    print(f"rigid at max-q: mu_alpha = {mu:.4f} 1/s^2 (static instability, sqrt {math.sqrt(mu):.4f} 1/s)")


# ---- 4. the rigid file is the flexible one with the slosh mass frozen in --------------------

def check_rigid_file(rigid, flex, flex_xml_run):
    try:
        import jsonschema
        with open(os.path.join(src, "schemas", "vehicle.schema.json")) as f:
            jsonschema.validate(rigid, json.load(f))
        check(True, "")
    except ImportError:
        print("ref_ascent: python3-jsonschema missing, schema not checked")
    except Exception as e:  # jsonschema.ValidationError and friends
        check(False, f"ascent_rigid.json against the schema: {e}")
    same = [k for k in flex if k not in ("name", "description", "sources", "structure", "mass",
                                         "tanks")]
    for k in same:
        check(rigid.get(k) == flex[k], f"ascent_rigid.json: '{k}' differs from the flexible file's")
    check("tanks" not in rigid and "mass" not in rigid, "ascent_rigid.json: no tanks, no mass")
    tank = flex["tanks"][0]
    R, h, rho = tank["radius"], tank["fill"], tank["density"]
    xi = special.jnp_zeros(1, 1)[0]
    m1 = rho * math.pi * R * R * h * 2 * math.tanh(xi * h / R) / ((h / R) * xi * (xi * xi - 1))
    info = flex_xml_run  # Slosh's info: [omega1, m1, L1, hinge, slosh-mass station, zeta]
    check(abs(info[1] / m1 - 1) < 1e-12, f"Slosh's m1 {info[1]!r}, SP-106 {m1!r}")
    s = np.array(flex["stations"], float)
    mf = np.broadcast_to(np.array(flex["structure"]["masses"], float), s.shape)
    mr = np.array(rigid["structure"]["masses"], float)
    check(abs(mr.sum() - (mf.sum() + m1)) < 1e-9 * mr.sum(),
          f"rigid total mass {mr.sum()!r}, flexible + m1 {mf.sum() + m1!r}")
    check(abs((mr * s).sum() - ((mf * s).sum() + m1 * info[4])) < 1e-9 * (mr * s).sum(),
          f"rigid first moment {(mr * s).sum()!r}, flexible + m1 at {info[4]}: "
          f"{(mf * s).sum() + m1 * info[4]!r}")


with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "demo")
    p = subprocess.run(["bash", demo, limber, out, "--no-pictures"], capture_output=True,
                       text=True)
    check(p.returncode == 0, f"demo.sh exit {p.returncode}:\n{p.stdout}\n{p.stderr}")
    if p.returncode != 0:
        print(f"ref_ascent: {checks} checks, {failures} failures")
        sys.exit(1)
    flex_rows = rows(os.path.join(out, "flex.csv"))
    rigid_rows = rows(os.path.join(out, "rigid.csv"))
    with open(os.path.join(out, "maxq.txt")) as f:
        tq = float(f.read())
    with open(os.path.join(out, "instants.txt")) as f:
        at = [float(x) for x in f.read().split(",")]

    # 3. max-q and the instants, from the run's own output
    qs = [float(r["qbar"]) for r in flex_rows]
    i = int(np.argmax(qs))
    check(float(flex_rows[i]["time"]) == tq, f"max-q of flex.csv at {flex_rows[i]['time']}, "
          f"the demo says {tq}")
    check(len(at) == 16 and tq in at and at == sorted(at), f"instants {at}")
    for v, rr in (("rigid", rigid_rows), ("flex", flex_rows)):
        lin = os.path.join(out, f"{v}_pitch.lin.json")
        with open(lin) as f:
            ts = [mm["t"] for mm in json.load(f)["models"]]
        check(ts == at, f"{v}: the lin.json's instants {ts}, the demo's {at}")
        m = model_at(lin, tq)
        x0 = dict(zip(m["states"], m["x0"]))
        row = [r for r in rr if float(r["time"]) == tq][0]
        Vlin = math.hypot(x0["vehicle.body.x1"], x0["vehicle.body.x2"])
        check(abs(Vlin / float(row["V"]) - 1) < 1e-12 and
              x0["vehicle.body.x4"] == float(row["theta"]),
              f"{v}: the model at max-q starts from V {Vlin!r}, theta {x0['vehicle.body.x4']!r};"
              f" the run's row: {row['V']}, {row['theta']}")

    # 1. the margins at max-q, both vehicles
    for v in ("rigid", "flex"):
        check_margins(v, os.path.join(out, f"{v}_pitch.lin.json"),
                      os.path.join(out, f"{v}_pitch_margins.csv"),
                      os.path.join(out, f"{v}_pitch_maxq_crossings.csv"), tq, 0.01, 100)

    # 2. the rigid model's derivatives
    with open(os.path.join(src, "examples", "ascent", "ascent_rigid.json")) as f:
        rigid = json.load(f)
    with open(os.path.join(src, "examples", "vehicles", "ascent_vehicle.json")) as f:
        flex = json.load(f)
    check_rigid_closed_form(rigid, os.path.join(out, "rigid_pitch.lin.json"), rigid_rows, tq)

    # 4. the rigid file; Slosh's info from a short run of the flexible diagram
    p = subprocess.run([limber, "run", os.path.join(out, "flex.xml"), "--stop-time", "0.01",
                        "--log", "vehicle.lox.info=info", "-q"], capture_output=True, text=True)
    check(p.returncode == 0, f"run flex.xml for the slosh info: {p.stderr}")
    last = list(csv.DictReader(p.stdout.splitlines()))[-1]
    info = [float(last[f"info[{k}]"]) for k in range(1, 7)]
    check_rigid_file(rigid, flex, info)

print(f"ref_ascent: {checks} checks, {failures} failures")
sys.exit(1 if failures else 0)
