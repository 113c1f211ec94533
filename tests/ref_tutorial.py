#!/usr/bin/env python3
"""docs/tutorial-first-diagram.md stays true: every command it shows is run and its output
compared with the page, and the page's numbers are checked against the closed-form solution of
its mass-spring-damper.

The files the commands use are the page's own code blocks, built up as the page builds them:
the empty <diagram> of step 1, the fragments of steps 2-4 put inside it (without the last
<connect> for the console block that shows the "not connected" error), then "the whole file"
and the JSON file. Each ```console block is run in order in one scratch folder, with `limber` on
the PATH; a line "$ CMD" is a command (bash), the lines after it are what it prints (standard
output and error together). Text must match exactly; numbers within 1e-12 relative, so the
test holds across compilers but catches any stale number.

The reference: m x'' + c x' + k x = F for a unit step at t0 = 0.5, m = 2, c = 1.2, k = 8
(wn = 2 rad/s, zeta = 0.15), underdamped step response from rest,
  x(t) = F/k (1 - exp(-zeta wn tau) (cos wd tau + zeta/sqrt(1-zeta^2) sin wd tau)),
  v(t) = F/k wn/sqrt(1-zeta^2) exp(-zeta wn tau) sin wd tau,   tau = t - t0 >= 0,
wd = wn sqrt(1 - zeta^2) (any vibration text, e.g. Ogata, Modern Control Engineering, 5.3).

Run as: python3 ref_tutorial.py LIMBER SRC-DIR [--write]. With --write the console blocks'
outputs are replaced by what the commands print now (after a change that moves the numbers;
then read the prose claims the test reports and fix them by hand).
"""
import math
import os
import re
import subprocess
import sys
import tempfile

DOC = "docs/tutorial-first-diagram.md"
NUM = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
FAILS = []


def fail(msg):
    FAILS.append(msg)
    print("FAIL: " + msg)


def fences(lines):
    """The fenced blocks of the page: (language, first body line, end line) as indices."""
    out, i = [], 0
    while i < len(lines):
        m = re.match(r"^```(\w*)\s*$", lines[i])
        if not m:
            i += 1
            continue
        j = i + 1
        while j < len(lines) and lines[j].rstrip() != "```":
            j += 1
        out.append((m.group(1), i + 1, j))
        i = j + 1
    return out


def same_line(want, got):
    """Equal text, numbers equal to 1e-12 relative (exactly, for integers)."""
    wn, gn = NUM.findall(want), NUM.findall(got)
    if NUM.sub("#", want) != NUM.sub("#", got) or len(wn) != len(gn):
        return False
    for a, b in zip(wn, gn):
        x, y = float(a), float(b)
        if x != y and abs(x - y) > 1e-12 * max(abs(x), abs(y)):
            return False
    return True


class Files:
    """The diagram files as the page builds them."""

    def __init__(self, work):
        self.work = work
        self.head = self.tail = None
        self.fragments = []

    def write(self, name, text):
        with open(os.path.join(self.work, name), "w") as f:
            f.write(text)

    def so_far(self, drop_last_connect=False):
        body = []
        for frag in self.fragments:
            body.extend(frag)
        if drop_last_connect:
            k = max(i for i, line in enumerate(body) if line.lstrip().startswith("<connect"))
            body = body[:k] + body[k + 1:]
        return "\n".join([self.head] + body + [self.tail]) + "\n"

    def take(self, lang, body):
        text = "\n".join(body) + "\n"
        if lang == "json":
            self.write("msd.json", text)
        elif lang == "xml" and body and body[0].startswith("<diagram") and len(body) == 2:
            self.head, self.tail = body
            self.write("msd.xml", text)
        elif lang == "xml" and any(line.startswith("<diagram") for line in body):
            self.write("msd.xml", text)  # the whole file
        elif lang == "xml" and body and body[0].startswith("  ") and self.head:
            self.fragments.append(body)
            self.write("msd.xml", self.so_far())


def run_console(files, body, path_env):
    """Run one console block; return the (first line, expected, got) of each command."""
    results, i = [], 0
    while i < len(body):
        if not body[i].startswith("$ "):
            fail("console line %r is not a command" % body[i])
            i += 1
            continue
        cmd, j = body[i][2:], i + 1
        while j < len(body) and not body[j].startswith("$ "):
            j += 1
        want = body[i + 1:j]
        broken = any("is not connected" in line for line in want)
        if broken:
            files.write("msd.xml", files.so_far(drop_last_connect=True))
        p = subprocess.run(["bash", "-c", cmd], cwd=files.work, env=path_env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if broken:
            files.write("msd.xml", files.so_far())
        got = p.stdout.splitlines()
        while got and not got[-1].strip():
            got.pop()  # a trailing blank line is not shown on the page
        results.append((i, want, got))
        i = j
    return results


def closed_form(t):
    m, c, k, t0 = 2.0, 1.2, 8.0, 0.5
    wn, zeta = math.sqrt(k / m), c / (2 * math.sqrt(k * m))
    s = math.sqrt(1 - zeta * zeta)
    wd = wn * s
    tau = t - t0
    if tau <= 0:
        return 0.0, 0.0
    e = math.exp(-zeta * wn * tau)
    return (1 / k) * (1 - e * (math.cos(wd * tau) + zeta / s * math.sin(wd * tau))), \
        (1 / k) * wn / s * e * math.sin(wd * tau)


def read_csv(path):
    with open(path) as f:
        rows = [line.strip().split(",") for line in f if line.strip()]
    return rows[0], [[float(v) for v in r] for r in rows[1:]]


def check_reference(work, text):
    """The tutorial's CSVs against the closed form, and the prose's numbers."""
    head, rows = read_csv(os.path.join(work, "msd.csv"))
    ix, iv = head.index("x"), head.index("v")
    ex = max(abs(r[ix] - closed_form(r[0])[0]) for r in rows)
    ev = max(abs(r[iv] - closed_form(r[0])[1]) for r in rows)
    print("dopri5 (rtol 1e-6): largest error x %.3g m, v %.3g m/s over %d rows" % (ex, ev,
                                                                                   len(rows)))
    # rtol 1e-6 of a 0.2 m, 0.25 m/s motion: a global error of a few 1e-7 at most.
    if not (ex < 1e-6 and ev < 1e-6):
        fail("dopri5 is further from the closed form than its tolerance allows")
    _, rk = read_csv(os.path.join(work, "msd_rk4.csv"))
    erk = max(abs(r[ix] - closed_form(r[0])[0]) for r in rk)
    print("rk4 (h = 1e-3): largest error x %.3g m" % erk)
    # A 4th-order method lands on the Step's time event: its error is of order h^4 (the page
    # says "within 1e-13 of the exact solution").
    if not erk < 1e-13:
        fail("rk4 at h = 1e-3 is %.2g from the closed form; the page says within 1e-13" % erk)
    if "within 1e-13 of the exact solution" not in text:
        fail("the sentence on rk4's accuracy is gone: update this test with the page")
    diff = abs(rk[-1][ix] - rows[-1][ix])
    m = re.search(r"agrees with the adaptive `dopri5` result to about (\S+),", text)
    if not m:
        fail("the rk4/dopri5 comparison sentence is gone")
    else:
        said = float(m.group(1))
        print("rk4 - dopri5 at t = 10: %.3g (the page says about %g)" % (diff, said))
        if not (said / 3 <= diff <= said * 3):
            fail("the page says rk4 and dopri5 agree to about %g at t = 10; they differ by %.2g"
                 % (said, diff))
    # The first peak: 0.125 (1 + exp(-pi zeta / sqrt(1 - zeta^2))) at pi / wd after the step.
    zeta = 0.15
    peak = 0.125 * (1 + math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2)))
    after = math.pi / (2 * math.sqrt(1 - zeta ** 2))
    for value, shown in ((peak, "%.4f m" % peak), (after, "%.3f s after" % after),
                         (0.5 + after, "t = %.3f s" % (0.5 + after))):
        if shown not in text:
            fail("the page should say %s (the closed form's first peak)" % shown)
    best = max(rows, key=lambda r: r[ix])
    if abs(best[ix] - closed_form(best[0])[0]) > 1e-6:
        fail("the largest x row differs from the closed form")


def main():
    if len(sys.argv) < 3:
        print("usage: ref_tutorial.py LIMBER SRC-DIR [--write]")
        return 2
    limber, src = os.path.abspath(sys.argv[1]), sys.argv[2]
    write = "--write" in sys.argv[3:]
    doc = os.path.join(src, DOC)
    with open(doc) as f:
        lines = f.read().split("\n")
    with tempfile.TemporaryDirectory() as work:
        bindir = os.path.join(work, ".bin")
        os.mkdir(bindir)
        os.symlink(limber, os.path.join(bindir, "limber"))
        env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""),
                   LC_ALL="C")
        files = Files(work)
        edits, n_cmds = [], 0
        for lang, start, end in fences(lines):
            body = lines[start:end]
            if lang != "console":
                files.take(lang, body)
                continue
            for i, want, got in run_console(files, body, env):
                n_cmds += 1
                ok = len(want) == len(got) and all(same_line(a, b) for a, b in zip(want, got))
                if not ok and not write:
                    fail("%s:%d: `%s` printed something else" % (DOC, start + i + 1,
                                                                 body[i][2:]))
                    for line in got[:20]:
                        print("    got:  " + line)
                    for line in want[:20]:
                        print("    page: " + line)
                if not ok:
                    edits.append((start + i + 1, start + i + 1 + len(want), got))
        if write and edits:
            for a, b, got in reversed(edits):
                lines[a:b] = got
            with open(doc, "w") as f:
                f.write("\n".join(lines))
            print("rewrote %d command outputs in %s" % (len(edits), DOC))
        print("ref_tutorial: %d commands of %s run" % (n_cmds, DOC))
        if n_cmds < 10:
            fail("fewer than 10 commands found: is the page still made of console blocks?")
        check_reference(work, "\n".join(lines))
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main())
