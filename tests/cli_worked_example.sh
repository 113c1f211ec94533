#!/usr/bin/env bash
# The worked example of docs/lti.md ("Worked example: tuning a launch vehicle through max-q")
# cannot rot: every "$ " command between its worked-example markers is run here, in
# order, from a folder where docs/ is the source tree's, and what the text shows after each
# command is compared with what it printed (numbers to 2e-3 relative: the tuned values depend on
# the optimizer's path, which rounding may move within its tolerance; the evaluation count is not
# compared). Then what the text says is checked from the files the commands wrote:
#  - the lower gain margin at max-q (t = 60 s, a breakpoint: a = 2.6, b = 3) is the rigid loop's
#    closed form a / (P (b - a g_b)), P = (w_c^2 + a) / b, with g_b = 0.004 the bending mode's
#    static gain to the sensor, for the start and the tuned w_c (1e-6 relative);
#  - tune's "after" table is the table of lti margins on the fresh linearization, row for row;
#  - the nonlinear run with the tuned values keeps the gimbal inside its limits and halves the
#    attitude peak of the first guess during the gust;
#  - the Bode plot marks the margins of the table and the pole map labels the bending mode.
set -u
limber=$1
src=$2
py=/usr/bin/python3
[ -x "$py" ] || py=python3
fail=0
# The pictures go through PLplot, cairo and fontconfig, whose process-lifetime caches a
# sanitizer build reports as leaks (as in cli_plot.sh).
export LSAN_OPTIONS="suppressions=$src/tests/lsan-graphics.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
dir=$(mktemp -d "${TMPDIR:-/tmp}/cli_worked_example.XXXXXX")
trap 'rm -rf "$dir"' EXIT
cd "$dir" || exit 1
ln -s "$src/docs" docs

# The commands and the output the text shows after each, as a script: "#cmd" and "#out" lines.
"$py" - "$src/docs/lti.md" > example.txt <<'PY'
import sys
text = open(sys.argv[1], encoding="utf-8").read()
begin = text.index("<!-- worked-example:begin")
end = text.index("<!-- worked-example:end -->")
lines = text[begin:end].splitlines()
i, inside = 0, False
while i < len(lines):
    line = lines[i]
    if line.startswith("```"):
        inside = not inside
        i += 1
        continue
    if inside and line.startswith("$ "):
        cmd = line[2:]
        while cmd.endswith("\\"):
            i += 1
            cmd = cmd[:-1] + " " + lines[i].strip()
        print("#cmd " + cmd)
    elif inside:
        print("#out " + line)
    i += 1
PY
n_cmds=$(grep -c '^#cmd ' example.txt)
if [ "$n_cmds" -lt 10 ]; then
    echo "FAIL: found only $n_cmds commands in the worked example of docs/lti.md"
    exit 1
fi

# Run each command; its output goes to out.N, the text's to want.N.
limber() { "$limber" "$@"; }
k=0
while IFS= read -r line; do
    case $line in
    "#cmd "*)
        k=$((k + 1))
        : > "want.$k"
        printf '%s\n' "${line#\#cmd }" > "cmd.$k"
        ;;
    "#out "*) printf '%s\n' "${line#\#out }" >> "want.$k" ;;
    esac
done < example.txt
for i in $(seq 1 "$k"); do
    eval "$(cat "cmd.$i")" > "out.$i" 2> "err.$i"
    rc=$?
    if [ $rc != 0 ] && ! grep -q 'echo "exit' "cmd.$i"; then
        echo "FAIL: command $i exited $rc: $(cat "cmd.$i")"
        head -n 5 "err.$i"
        fail=1
    fi
    # what the text shows on standard output (a shown line from stderr, the worst summary
    # of lti margins, comes last in the text and is looked for in err.N)
    if ! "$py" - "want.$i" "out.$i" "err.$i" <<'PY'; then
import re, sys
want = [l for l in open(sys.argv[1]).read().splitlines()]
got = open(sys.argv[2]).read().splitlines()
err = open(sys.argv[3]).read().splitlines()
num = re.compile(r"-?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?|nan|-?inf")
def same(a, b):
    if "evaluations (NLopt" in a:
        return re.sub(r"\d+ evaluations", "", a) == re.sub(r"\d+ evaluations", "", b)
    ta, tb = num.split(a), num.split(b)
    na, nb = num.findall(a), num.findall(b)
    if ta != tb or len(na) != len(nb):
        return False
    for x, y in zip(na, nb):
        if x in ("nan", "inf", "-inf") or y in ("nan", "inf", "-inf"):
            if x != y:
                return False
        elif abs(float(x) - float(y)) > 2e-3 * max(abs(float(x)), abs(float(y)), 1e-9):
            return False
    return True
ok = True
g = 0
for w in want:
    if g < len(got) and same(w, got[g]):
        g += 1
    elif any(same(w, e) for e in err):
        pass
    else:
        print("FAIL: the text shows %r, the command printed %r" % (w, got[g] if g < len(got) else ""))
        ok = False
        break
if ok and g != len(got):
    print("FAIL: the command printed more than the text shows: %r" % got[g])
    ok = False
sys.exit(0 if ok else 1)
PY
        echo "  (command $i: $(cat "cmd.$i"))"
        fail=1
    fi
done

# ---- what the text says, from the files ----------------------------------------------------------
check() { # check NAME STATUS
    if [ "$2" != 0 ]; then
        echo "FAIL: $1"
        fail=1
    fi
}
args=$(cat maxq.args 2>/dev/null)
# The closed form of the lower gain margin at max-q, for the start and the tuned w_c.
"$py" - maxq.args <<'PY' || fail=1
import math, sys
vals = dict(l.split()[1].split("=") for l in open(sys.argv[1]) if l.startswith("--set"))
a, b, g_b = 2.6, 3.0, 0.004
for name, wc in (("start", 1.2), ("tuned", float(vals["w_c"]))):
    P = (wc**2 + a) / b
    open(name + ".gm_low", "w").write("%.17g\n" % (20 * math.log10(a / (P * (b - a * g_b)))))
PY
for which in start tuned; do
    got=$("$limber" lti margins "maxq_$which.lin.json" --at 60 --w-min 0.01 --w-max 200 |
          tail -n 1 | cut -d, -f7)
    want=$(cat "$which.gm_low")
    check "$which: lower gain margin at max-q $got dB = a/(P (b - a g_b)) = $want dB" \
        "$(awk -v g="$got" -v w="$want" 'BEGIN { d = g - w; if (d < 0) d = -d; exit !(d <= 1e-6 * -w) }'; echo $?)"
done
"$limber" lti margins maxq_tuned.lin.json --w-min 0.01 --w-max 200 --pm-min 30 --gm-min 6 \
    --gm-low-max -6 > fresh.csv 2> /dev/null
check "lti margins on the tuned linearization passes (exit $?)" $?
if ! diff <(tail -n +2 fresh.csv) <(grep '^after,' maxq_tune.csv | cut -d, -f2-) > diff.txt; then
    echo "FAIL: tune's table differs from lti margins on the fresh linearization:"
    head -n 6 diff.txt
    fail=1
fi
peak() { # peak CSV COLUMN: the largest magnitude of a column
    awk -F, -v c="$2" 'NR > 1 { v = $c < 0 ? -$c : $c; if (v > m) m = v } END { printf "%.6g", m }' "$1"
}
tuned_theta=$(peak maxq_tuned.csv 2)
start_theta=$(peak maxq_start.csv 2)
tuned_delta=$(peak maxq_tuned.csv 3)
check "tuned run: the gimbal peak $tuned_delta stays inside the 0.15 rad limits" \
    "$(awk -v d="$tuned_delta" 'BEGIN { exit !(d < 0.15) }'; echo $?)"
check "tuned run: the attitude peak $tuned_theta is at most 0.6 x the first guess's $start_theta" \
    "$(awk -v t="$tuned_theta" -v s="$start_theta" 'BEGIN { exit !(t <= 0.6 * s) }'; echo $?)"
bend=$(awk -F, 'NR > 1 && $1 > 30 { v = $4 < 0 ? -$4 : $4; if (v > m) m = v } END { printf "%.6g", m }' \
    maxq_tuned.csv)
check "tuned run: the bending response after 30 s, $bend rad, stays below 2e-4 rad" \
    "$(awk -v b="$bend" 'BEGIN { exit !(b < 2e-4) }'; echo $?)"
# The numbers the text gives for the run (0.044, 0.081, 0.049 rad), to their 2 digits.
for pair in "$tuned_theta 0.044" "$start_theta 0.081" "$tuned_delta 0.049"; do
    set -- $pair
    check "the text's $2 is the run's $1" \
        "$(awk -v g="$1" -v w="$2" 'BEGIN { exit !(sprintf("%.2g", g) + 0 == w + 0) }'; echo $?)"
done
for f in maxq_bode.png maxq_poles.png maxq_run.png; do
    check "$f is a PNG" "$([ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ]; echo $?)"
done

# The pictures mark what the tables say: the same plots as SVG, their texts read back.
svg_texts() {
    "$py" - "$1" <<'PY'
import sys, xml.etree.ElementTree as ET
for t in ET.parse(sys.argv[1]).getroot().iter("{http://www.w3.org/2000/svg}text"):
    print("".join(t.itertext()))
PY
}
"$limber" lti bode maxq_tuned.lin.json --at 60 --w-min 0.1 --w-max 100 --plot bode.svg > /dev/null
pm=$(awk -F, 'NR == 2 { printf "%.3g", $5 }' <("$limber" lti margins maxq_tuned.lin.json --at 60 \
    --w-min 0.1 --w-max 100))
svg_texts bode.svg > bode.txt
check "the Bode plot marks the phase margin PM $pm° of lti margins" "$(grep -qx "PM $pm°" bode.txt; echo $?)"
check "the Bode plot writes the lower gain margin at w = 0" \
    "$(grep -q '^ GM -7.3 dB at ω = 0$' bode.txt; echo $?)"
check "the Bode plot draws the 0 dB and -180 deg lines" \
    "$(grep -qx '0 dB' bode.txt && grep -qx -- '-180 deg' bode.txt; echo $?)"
"$limber" lti poles maxq_tuned.lin.json --plot poles.svg > /dev/null
svg_texts poles.svg > poles.txt
wn=$("$limber" lti modes maxq_tuned.lin.json --at 105 | awk -F, '$6 ~ /^bending/ { printf "%.3g", $4 }')
check "the pole map labels the bending mode at $wn rad/s (lti modes)" \
    "$(grep -q "^bending: $wn rad/s, ζ 0.01" poles.txt; echo $?)"

[ $fail = 0 ] && echo "cli_worked_example: $k commands of docs/lti.md run and checked; tuned $args"
exit $fail
