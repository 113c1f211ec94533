#!/usr/bin/env bash
# Seed corpora for the fuzz targets, collected from the tree into OUT (one folder per target):
#   fuzz/corpus.sh LIMBER-BINARY OUT
# Diagrams from diagrams/ and tests/ (good and bad ones), every parameter expression they hold
# plus a few hand-written ones, lin.json files written by `limber linearize`, and trajectories
# of the diagram fuzz_trajectory compiles. Nothing here is committed: the seeds follow the tree.
set -euo pipefail
limber=$1
out=$2
src=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"/{xml,json,expr,lin_json,trajectory}

n=0
for f in "$src"/diagrams/*.xml "$src"/diagrams/subsystems/*.xml "$src"/tests/*/*.xml; do
    n=$((n + 1)); cp "$f" "$out/xml/$n-$(basename "$f")"
done
for f in "$src"/diagrams/*.json "$src"/diagrams/subsystems/*.json "$src"/tests/*/*.json; do
    n=$((n + 1)); cp "$f" "$out/json/$n-$(basename "$f")"
done

# Expressions: every value="..." of the XML diagrams (entities decoded), each once.
/usr/bin/python3 - "$out/expr" "$src"/diagrams/*.xml "$src"/diagrams/subsystems/*.xml "$src"/tests/*/*.xml <<'PY'
import hashlib, html, re, sys
out = sys.argv[1]
seen = set()
extra = ["1+2*3", "-2^2", "2^3^2", "[1 2; 3 4]'", "K*v'", "x(1)", "K(2,1)", "u(3)*t",
         "sin(t)+cos(u(1))", "max(K)", "min([1 NaN 3])", "eye(3)^-1", "diag([1 2 3])",
         "zeros(2,3)", "ones(3)*2", "atan2(u(2), u(1))", "numel(v)", "size(K,1)",
         "1e308*10", "[1 -2]", "[1 - 2]", "x == 0.5 && t > 0", "~(1 < 2) | 0", "floor(-2.5)",
         "round(2.5)", "log(0)", "sqrt(-1)", "abs(-3)", "exp(710)", "K.^2 ./ K", "v .* v",
         # ranges, 'end' and ':' indices, reductions, constructors, tables (issue 15)
         "1:5", "0:0.1:1", "5:-1:1", "1:0", "1:[]", "[0 1:3 9]", "-1:0.5:x", "1:1e12",
         "0:1e-300:1", "v(end)", "v(2:end)", "v(end:-1:1)", "K(:, 1)", "K(2, :)", "K(:)'",
         "K(end, end)", "v([3 1])", "v(min(end, 5))", "u(end)", "u(end-1)*t", "K(:, [1 2])",
         "sum(v)", "sum(K, 2)", "prod(K)", "cumsum(v)", "cumsum(K, 2)", "max(K, [], 2)",
         "min(K, [], 1)", "any(K > 2)", "all(v)", "length(K)", "sum([])", "linspace(0, 1, 5)",
         "linspace(x, 2)", "repmat(v, 2, 3)", "repmat(K, [2 1])", "kron(K, eye(2))",
         "diag(v, 1)", "diag(K, -1)", "interp1([0 1 3], [10 20 0], x)",
         "interp1(v, 1.5)", "interp1([0 1], [1 2; 3 4], [0.5 0.25])", "sum(u)*t",
         "interp1(v, K(1), u(1))", "repmat(ones(1000), 1000, 1000)",
         "kron(eye(2000), eye(2000))"]
for f in sys.argv[2:]:
    try:
        text = open(f, encoding="utf-8", errors="replace").read()
    except OSError:
        continue
    for m in re.finditer(r'value="([^"]*)"', text):
        extra.append(html.unescape(m.group(1)))
for e in extra:
    if e in seen or len(e) > 4096:
        continue
    seen.add(e)
    name = hashlib.sha1(e.encode()).hexdigest()[:16]
    open(f"{out}/{name}", "w").write(e)
PY

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# lin.json: a MIMO model at two instants, a loop, and the tests' own.
"$limber" linearize "$src/diagrams/pitch_loop.xml" --at 2,5 --input ctrl.y --output airframe.theta \
    -o "$out/lin_json/pitch_io.json" >/dev/null
"$limber" linearize "$src/diagrams/pitch_loop.xml" --at 5 --loop ctrl.y \
    -o "$out/lin_json/pitch_loop.json" >/dev/null
for f in $(find "$src/tests" -name '*.lin.json'); do cp "$f" "$out/lin_json/"; done

# Trajectories of the diagram fuzz/trajectory.c compiles (same hash): one snapshot and several.
"$limber" run "$src/diagrams/deadtime_pi.xml" -o "$tmp/a.csv" --trajectory "$out/trajectory/one.lbt" \
    --snapshot-at 1 >/dev/null
"$limber" run "$src/diagrams/deadtime_pi.xml" -o "$tmp/b.csv" --trajectory "$out/trajectory/many.lbt" \
    --snapshot-every 0.5 >/dev/null

for t in xml json expr lin_json trajectory; do
    echo "fuzz/corpus.sh: $t: $(ls "$out/$t" | wc -l) seeds"
done
