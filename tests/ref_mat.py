"""
MAT files written by limber (tools/mat.c, through libmatio) read back by real clients and
compared with limber's own text outputs, which are the reference:

1. `limber run -o out.mat` (v7.3, read with h5py) and `--format mat5` (read with
   scipy.io.loadmat) against `limber run -o out.csv` of the same run: `time` and every signal
   hold exactly the doubles of the CSV (the CSV prints each double's shortest round-trip text,
   so parsing it gives the same double back and equality is exact, not within a tolerance).
   Names are checked: made valid MATLAB identifiers, unique, the originals in limber.signals.
   limber.settings is compared with the run's stats.json sidecar, limber.complete is true.
2. A run that fails (tests/bad_run/diverge_rk4.xml) still writes its rows, equal to the CSV's
   rows of the same failed run, with limber.complete false and the error in limber.status.
3. `limber linearize --at 2,5 -o lin.mat` (a batch: 3-D A, B, C, D) and a single instant,
   against `-o lin.json` of the same linearization: every matrix entry, the operating point,
   the times and the state, input and output names.
4. Where octave-cli is installed, Octave loads both files and builds ss(A, B, C, D); otherwise
   that part is skipped (and says so).

Run as: python3 ref_mat.py LIMBER SRC-DIR (with Debian's python3, which has scipy and h5py).
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np
import scipy.io

LIMBER, SRC = sys.argv[1], sys.argv[2]
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)
    return ok


def run(*args, expect=0):
    p = subprocess.run([LIMBER, *args], capture_output=True, text=True)
    if p.returncode != expect:
        print(p.stdout, p.stderr)
        raise SystemExit(f"FAIL: limber {' '.join(args)} exited {p.returncode}, expected {expect}")
    return p


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]], dtype=float)


def same(a, b):
    """Bit-for-bit equality of two float arrays of one shape (NaN equal to NaN)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


# ---- readers: one dictionary {name: value} whatever the version ------------------------------


def h5_value(f, node):
    """A MATLAB value stored in a v7.3 file, as numpy arrays in MATLAB's shape, strings as str,
    cells as lists, structs as dicts."""
    if isinstance(node, h5py.Group):
        return {k: h5_value(f, node[k]) for k in node.keys()}
    cls = node.attrs.get("MATLAB_class", b"").decode()
    data = node[()]
    if node.attrs.get("MATLAB_empty", 0):
        # an empty array holds its MATLAB dimensions, in MATLAB's order
        if cls == "char":
            return ""
        return [] if cls == "cell" else np.zeros(tuple(int(d) for d in data))
    if cls == "char":
        return "".join(chr(c) for c in np.asarray(data).T.flatten())
    if cls == "cell":
        # column-major: the transpose of what h5py shows
        return [h5_value(f, f[r]) for r in np.asarray(data).T.flatten(order="F")]
    if cls == "logical":
        return bool(np.asarray(data).flatten()[0])
    return np.asarray(data).T  # HDF5 holds the dimensions reversed


def load73(path):
    with h5py.File(path, "r") as f:
        return {k: h5_value(f, f[k]) for k in f.keys() if k != "#refs#"}


def v5_value(v):
    if isinstance(v, np.ndarray) and v.dtype.names:
        return {k: v5_value(v[0, 0][k]) for k in v.dtype.names}
    if isinstance(v, np.ndarray) and v.dtype == object:
        return [v5_value(x) for x in v.flatten(order="F")]
    if isinstance(v, np.ndarray) and v.dtype.kind == "U":
        return str(v[0]) if v.size else ""
    if isinstance(v, np.ndarray) and v.dtype == np.uint8 and v.size == 1:
        return bool(v[0, 0])  # the logical 'complete'
    return v


def load5(path):
    m = scipy.io.loadmat(path, mat_dtype=False)
    return {k: v5_value(v) for k, v in m.items() if not k.startswith("__")}


def scalar(x):
    return float(np.asarray(x).flatten()[0])


# ---- 1. runs ---------------------------------------------------------------------------------

VEC = """<diagram schema="1" name="vec">
  <simulation stop_time="1" solver="dopri5" output_step="0.01"/>
  <block name="src" type="Sine"/>
  <block name="g" type="Gain"><param name="K" value="2"/></block>
  <block name="mux" type="Mux"><param name="inputs" value="3"/></block>
  <block name="int" type="Integrator"/>
  <connect from="src.y" to="g.u mux.u1 int.u"/>
  <connect from="g.y" to="mux.u2"/>
  <connect from="int.y" to="mux.u3"/>
  <log signal="mux.y" name="mux.y"/>
  <log signal="g.y" name="mux_y"/>
  <log signal="src" name="time"/>
  <log signal="int" name="end"/>
  <log signal="g" name="2nd gain"/>
</diagram>
"""
# What tools/mat.c must make of those names: '.' and ' ' become '_', a clash gets _2, 'time'
# is the file's own, 'end' is a MATLAB keyword, a name must start with a letter.
VEC_VARS = ["mux_y", "mux_y_2", "time_2", "end_", "x2nd_gain"]


def check_run(tmp, diagram, label, vars_expected=None, expect=0):
    csv_path = os.path.join(tmp, label + ".csv")
    run("run", diagram, "-o", csv_path, expect=expect)
    header, table = read_csv(csv_path)
    for version, ext, loader in (("mat73", ".mat", load73), ("mat5", ".v5.mat", load5)):
        mat_path = os.path.join(tmp, label + ext)
        args = ["run", diagram, "-o", mat_path]
        if version == "mat5":
            args += ["--format", "mat5"]
        run(*args, expect=expect)
        m = loader(mat_path)
        tag = f"{label} ({version})"
        lim = m["limber"]
        names, variables = lim["signals"], lim["variables"]
        widths = [int(w) for w in np.asarray(lim["widths"]).flatten()]
        check(same(m["time"], table[:, :1]), f"{tag}: time is not the CSV's time column")
        if vars_expected is not None:
            check(variables == vars_expected, f"{tag}: variables {variables}, expected {vars_expected}")
        check(len(set(variables)) == len(variables), f"{tag}: variable names not unique")
        col, want_header = 1, ["time"]
        for name, var, w in zip(names, variables, widths):
            want_header += [name] if w == 1 else [f"{name}[{k + 1}]" for k in range(w)]
            check(var in m, f"{tag}: no variable {var} for signal {name}")
            if var in m:
                check(same(m[var], table[:, col:col + w]),
                      f"{tag}: {var} (signal {name}) differs from the CSV columns")
            col += w
        check(want_header == header, f"{tag}: signals {names} x widths {widths} do not give the CSV header {header}")
        check(col == table.shape[1], f"{tag}: the widths cover {col} of {table.shape[1]} columns")
        check(lim["units"] == [""] * len(names), f"{tag}: units {lim['units']}")
        check(lim["version"] == run("--version").stdout.split()[1], f"{tag}: version {lim['version']}")
        check(lim["diagram"] == diagram, f"{tag}: diagram {lim['diagram']}")
        # The settings are the sidecar's (written from the same lb_sim_options).
        with open(mat_path[: -len(".mat")] + ".stats.json") as f:
            side = json.load(f)
        s = lim["settings"]
        check(s["solver"] == side["settings"]["solver"], f"{tag}: solver {s['solver']}")
        for k in ("start_time", "stop_time", "step", "rtol", "atol", "max_step", "output_step", "seed"):
            want = side["settings"][k]
            got = scalar(s[k])
            check((want is None and math.isnan(got)) or got == want, f"{tag}: settings.{k} = {got}, sidecar {want}")
        check(lim["model_hash"] == side["model_hash"], f"{tag}: model_hash")
        check(lim["complete"] == (expect == 0), f"{tag}: complete = {lim['complete']}")
        check(lim["status"] == side["status"], f"{tag}: status '{lim['status']}', sidecar '{side['status']}'")
    return table


def part_runs(tmp):
    pitch = os.path.join(SRC, "diagrams", "pitch_loop.xml")
    t = check_run(tmp, pitch, "pitch", ["theta", "delta"])
    check(t.shape == (2001, 3), f"pitch_loop rows {t.shape}")
    vec = os.path.join(tmp, "vec.xml")
    with open(vec, "w") as f:
        f.write(VEC)
    t = check_run(tmp, vec, "vec", VEC_VARS)
    check(t.shape == (101, 1 + 3 + 4), f"vec rows {t.shape}")
    # 2. a run that fails leaves its rows and says it is incomplete
    bad = os.path.join(SRC, "tests", "bad_run", "diverge_rk4.xml")
    t = check_run(tmp, bad, "diverge", ["u", "plant"], expect=1)
    check(10 < t.shape[0] < 2001, f"the failed run has {t.shape[0]} rows")
    print(f"ref_mat: runs: pitch_loop, vec (5 names made identifiers), a failed run; v7.3 and v5 equal the CSV")


# ---- 3. linear models ------------------------------------------------------------------------


def check_lin(tmp, label, at, diagram=None, inputs="ctrl.y", outputs="airframe.theta,ctrl.y"):
    diagram = diagram or os.path.join(SRC, "diagrams", "pitch_loop.xml")
    common = ["linearize", diagram, "--at", at, "--input", inputs, "--output", outputs]
    js = os.path.join(tmp, label + ".json")
    run(*common, "-o", js)
    with open(js) as f:
        ref = json.load(f)
    models = ref["models"]
    K = len(models)
    for version, ext, loader in (("mat73", ".mat", load73), ("mat5", ".v5.mat", load5)):
        path = os.path.join(tmp, label + ext)
        run(*common, "-o", path, *(["--format", "mat5"] if version == "mat5" else []))
        m = loader(path)
        tag = f"{label} ({version})"
        for q in "ABCD":
            got = np.asarray(m[q], dtype=float)
            rows = len(models[0]["states"] if q in "AB" else models[0]["outputs"])
            cols = len(models[0]["states"] if q in "AC" else models[0]["inputs"])
            want = np.stack([np.array(mod[q], dtype=float).reshape(rows, cols) for mod in models], axis=2)
            if K == 1:
                want = want[:, :, 0]
            check(got.ndim == (3 if K > 1 else 2), f"{tag}: {q} has {got.ndim} dimensions")
            check(same(got, want), f"{tag}: {q} differs from lin.json")
        for q in ("x0", "u0", "y0"):
            want = np.array([mod[q] for mod in models], dtype=float).reshape(K, -1).T
            check(same(m[q], want), f"{tag}: {q} differs from lin.json")
        check(same(m["t"], np.array([[mod["t"]] for mod in models])), f"{tag}: t differs")
        for q in ("states", "inputs", "outputs"):
            check(m[q] == models[0][q], f"{tag}: {q} {m[q]} vs {models[0][q]}")
        check(m["limber"]["model_hash"] == ref["model_hash"], f"{tag}: model_hash")
        check(m["limber"]["model"] == ref["model"], f"{tag}: model")
    return K


GAIN = """<diagram schema="1" name="gain">
  <block name="s" type="Sine"/>
  <block name="g" type="Gain"><param name="K" value="3"/></block>
  <connect from="s.y" to="g.u"/>
</diagram>
"""


def part_lin(tmp):
    k = check_lin(tmp, "lin_batch", "1,2.5,5")
    check(k == 3, f"batch of {k}")
    check_lin(tmp, "lin_one", "5")
    # A model without states: A, B, C and x0 are empty (0 x 0 x K, ...), D holds the gain.
    gain = os.path.join(tmp, "gain.xml")
    with open(gain, "w") as f:
        f.write(GAIN)
    check_lin(tmp, "lin_gain", "1,2", gain, "s.y", "g.y")
    check_lin(tmp, "lin_gain1", "1", gain, "s.y", "g.y")
    print("ref_mat: linearize: batches and single instants, with and without states, v7.3 and v5, equal lin.json")


# ---- 4. Octave -----------------------------------------------------------------------------


def part_octave(tmp):
    octave = shutil.which("octave-cli")
    if not octave:
        print("ref_mat: octave-cli is not installed: the Octave part is skipped")
        return
    for f in ("pitch.mat", "pitch.v5.mat", "lin_one.mat", "lin_one.v5.mat"):
        path = os.path.join(tmp, f)
        script = (f"s = load('{path}');"
                  "if isfield(s, 'A'), pkg load control; sys = ss(s.A, s.B, s.C, s.D); "
                  "disp(size(sys.a, 1)); else disp(numel(s.time)); end")
        p = subprocess.run([octave, "--no-gui", "--quiet", "--eval", script], capture_output=True, text=True)
        check(p.returncode == 0, f"octave could not load {f}: {p.stderr.strip()}")
    print("ref_mat: Octave loaded the files")


with tempfile.TemporaryDirectory() as tmp:
    part_runs(tmp)
    part_lin(tmp)
    part_octave(tmp)
if failures:
    print(f"ref_mat: {len(failures)} failure(s)")
    sys.exit(1)
print("ref_mat: ok")
