"""
The expression language's MATLAB operations (docs/format.md, section 4) checked another way:
numpy, and an independent Python port of the algorithms MATLAB documents where numpy's differ.

Each case is a parameter expression given to a Constant block and logged through a one-step run
of limber, with size(expr) logged beside it; the CSV's first row is compared with the reference:

- ranges a:s:b: the element count and every element equal (bit for bit) to a port of MathWorks'
  colonop.m written here from its description (count by floor/round with the tolerance
  2 eps max(|a|, |b|), elements from both ends, the middle one (a + last) / 2), and within 4 ulp
  of numpy's a + i s;
- linspace: bit for bit MATLAB's formula a + (i (b - a)) / (n - 1) with exact ends, and within
  2 ulp of numpy.linspace;
- repmat, kron, diag: numpy.tile, numpy.kron, numpy.diag, exactly (no rounding in them);
- sum, prod, cumsum, min, max, any, all along the first non-singleton dimension and along a
  given one: numpy along axis 0 / 1 (sums of integers and halves: exact);
- interp1 'linear': numpy.interp, to 1e-14;
- indexing with ranges, 'end' and ':': numpy slicing of the same matrix (column-major for one
  index, numpy order='F').

Run as: python3 ref_expr.py LIMBER SRC-DIR.
"""
import csv
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

EPS = np.finfo(float).eps


def colonop(a, s, b):
    """MATLAB's a:s:b, after colonop.m (MathWorks, 'How does the colon operator work')."""
    if s == 0 or (a < b and s < 0) or (a > b and s > 0):
        return []
    tol = 2.0 * EPS * max(abs(a), abs(b))
    sig = 1.0 if s > 0 else -1.0
    if a == math.floor(a) and s == 1:
        n = math.floor(b) - a
    elif a == math.floor(a) and s == math.floor(s):
        q = math.floor(a / s)
        r = a - q * s
        n = math.floor((b - r) / s) - math.floor((a - r) / s)
    else:
        n = round_half_away((b - a) / s)
        if sig * (a + n * s - b) > tol:
            n -= 1
    n = int(n)
    last = a + n * s
    if sig * (last - b) > -tol:
        last = b
    out = [0.0] * (n + 1)
    k = n // 2
    out[0] = a
    out[n] = last
    for i in range(1, k + 1):
        out[i] = a + i * s
        out[n - i] = last - i * s
    if n % 2 == 0:
        out[k] = (a + last) / 2.0
    return out


def round_half_away(x):
    return math.floor(x + 0.5) if x >= 0 else -math.floor(-x + 0.5)


def matlab_linspace(a, b, n):
    n1 = n - 1
    y = [a + (i * (b - a)) / n1 for i in range(n)]
    y[0], y[-1] = a, b
    return y


def lit(m):
    """A matrix literal that reads back to exactly these doubles."""
    m = np.atleast_2d(np.asarray(m, dtype=float))
    return "[" + "; ".join(" ".join(repr(float(x)) for x in row) for row in m) + "]"


M = np.array([[1.5, -2.0, 3.0, 0.5], [4.0, 0.0, -1.0, 2.5], [-3.5, 6.0, 2.0, -0.5]])
A = np.array([[1.0, 2.0], [3.0, 4.0]])
B = np.array([[0.5, -1.0, 2.0], [3.0, 0.25, -4.0]])
X = np.array([0.0, 0.3, 1.1, 2.0, 3.7, 5.0])
Y = np.array([1.0, -0.4, 2.2, 0.7, 3.3, -1.9])
XQ = np.array([0.0, 0.15, 0.3, 0.9, 1.7, 2.0, 3.01, 4.99, 5.0])
V = np.array([3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0])

PARAMS = {"M": M, "A": A, "B": B, "X": X, "Y": Y, "XQ": XQ, "V": V}

RANGES = [(0, 0.1, 1), (1, 0.2, 2), (0, 1 / 3, 1), (-5, 0.7, 3.1), (0, 0.1, 0.3),
          (10, -0.3, 1), (1e6, 0.1, 1e6 + 1), (1, 1, 17), (-4, 3, 20), (2.5, 1, 9), (7, -2, -6),
          (0.05, 0.05, 2.5)]
LINSPACES = [(0, 1, 7), (-3, 8, 13), (1e-3, 2e5, 33), (5, -5, 4)]


def cases():
    """(name, expression, expected array (2-D), comparison)."""
    out = []
    for k, (a, s, b) in enumerate(RANGES):
        expr = "%r:%r:%r" % (float(a), float(s), float(b))
        out.append(("r%d" % k, expr, np.array([colonop(a, s, b)]), "exact"))
        n = len(colonop(a, s, b))
        out.append(("ra%d" % k, expr, np.array([a + np.arange(n) * s]), "ulp4"))
    for k, (a, b, n) in enumerate(LINSPACES):
        expr = "linspace(%r, %r, %d)" % (float(a), float(b), n)
        out.append(("l%d" % k, expr, np.array([matlab_linspace(a, b, n)]), "exact"))
        out.append(("ln%d" % k, expr, np.array([np.linspace(a, b, n)]), "ulp2"))
    out += [
        ("rep1", "repmat(A, 2, 3)", np.tile(A, (2, 3)), "exact"),
        ("rep2", "repmat(B, [3 1])", np.tile(B, (3, 1)), "exact"),
        ("kron1", "kron(A, B)", np.kron(A, B), "exact"),
        ("kron2", "kron(B, eye(2))", np.kron(B, np.eye(2)), "exact"),
        ("diag1", "diag(V, 2)", np.diag(V, 2), "exact"),
        ("diag2", "diag(M, -1)", np.diag(M, -1).reshape(-1, 1), "exact"),
        ("diag3", "diag(M, 2)", np.diag(M, 2).reshape(-1, 1), "exact"),
        ("sum1", "sum(M)", M.sum(axis=0, keepdims=True), "exact"),
        ("sum2", "sum(M, 2)", M.sum(axis=1, keepdims=True), "exact"),
        ("sum3", "sum(V)", np.array([[V.sum()]]), "exact"),
        ("prod1", "prod(M)", M.prod(axis=0, keepdims=True), "exact"),
        ("prod2", "prod(M, 2)", M.prod(axis=1, keepdims=True), "exact"),
        ("cum1", "cumsum(M)", M.cumsum(axis=0), "exact"),
        ("cum2", "cumsum(M, 2)", M.cumsum(axis=1), "exact"),
        ("cum3", "cumsum(V')", V.cumsum().reshape(-1, 1), "exact"),
        ("min1", "min(M)", M.min(axis=0, keepdims=True), "exact"),
        ("max2", "max(M, [], 2)", M.max(axis=1, keepdims=True), "exact"),
        ("max3", "max(V)", np.array([[V.max()]]), "exact"),
        ("any1", "any(M > 3)", (M > 3).any(axis=0, keepdims=True).astype(float), "exact"),
        ("all1", "all(M, 2)", (M != 0).all(axis=1, keepdims=True).astype(float), "exact"),
        ("interp1", "interp1(X, Y, XQ)", np.array([np.interp(XQ, X, Y)]), "1e-14"),
        ("interp2", "interp1(X', Y', XQ')", np.interp(XQ, X, Y).reshape(-1, 1), "1e-14"),
        ("ix1", "M(2, :)", M[1:2, :], "exact"),
        ("ix2", "M(:, 2:end)", M[:, 1:], "exact"),
        ("ix3", "M(end, end)", M[-1:, -1:], "exact"),
        ("ix4", "M([3 1], [4 2])", M[np.ix_([2, 0], [3, 1])], "exact"),
        ("ix5", "V(end:-1:1)", np.array([V[::-1]]), "exact"),
        ("ix6", "M(:)'", np.array([M.flatten(order="F")]), "exact"),
        ("ix7", "M(2:2:end)", np.array([M.flatten(order="F")[1::2]]), "exact"),
        ("ix8", "V(2:3:end)", np.array([V[1::3]]), "exact"),
    ]
    return out


def diagram(cs):
    lines = ['<diagram schema="1">',
             '  <simulation stop_time="0.001" solver="rk4" step="0.001"/>',
             "  <parameters>"]
    for name, value in PARAMS.items():
        lines.append('    <param name="%s" value="%s"/>' % (name, lit(value)))
    lines.append("  </parameters>")
    for name, expr, _, _ in cs:
        for prefix, text in (("v_", expr), ("s_", "size(%s)" % expr)):
            lines.append('  <block name="%s%s" type="Constant"><param name="value" value="%s"/>'
                         "</block>" % (prefix, name, text.replace("&", "&amp;")
                                       .replace("<", "&lt;").replace('"', "&quot;")))
            lines.append('  <log signal="%s%s.y" name="%s%s"/>' % (prefix, name, prefix, name))
    lines.append("</diagram>")
    return "\n".join(lines) + "\n"


def first_row(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, row = rows[0], rows[1]
    cols = {}
    for h, v in zip(header[1:], row[1:]):
        cols.setdefault(h.split("[")[0], []).append(float(v))
    return cols


def ulps(a, b):
    return abs(a - b) / max(np.spacing(max(abs(a), abs(b))), np.finfo(float).tiny)


def main():
    limber = sys.argv[1]
    cs = cases()
    fails = 0
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "expr.xml")
        out = os.path.join(tmp, "expr.csv")
        with open(src, "w") as f:
            f.write(diagram(cs))
        r = subprocess.run([limber, "run", src, "-o", out], capture_output=True, text=True)
        if r.returncode != 0:
            print("ref_expr: limber run failed:", r.stderr)
            return 1
        got = first_row(out)
    for name, expr, want, how in cs:
        shape = got["s_" + name]
        vals = np.array(got["v_" + name])
        if tuple(int(x) for x in shape) != want.shape:
            print("FAIL %s: size(%s) is %s, reference %s" % (name, expr, shape, want.shape))
            fails += 1
            continue
        ref = want.flatten()  # row-major, as a Constant block writes a matrix
        for k, (g, w) in enumerate(zip(vals, ref)):
            ok = {"exact": g == w, "ulp4": ulps(g, w) <= 4, "ulp2": ulps(g, w) <= 2,
                  "1e-14": abs(g - w) <= 1e-14 * (1 + abs(w))}[how]
            if not ok:
                print("FAIL %s: %s element %d is %r, reference %r (%s)" % (name, expr, k, g, w,
                                                                        how))
                fails += 1
                break
    print("ref_expr: %d cases, %d failures" % (len(cs), fails))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
