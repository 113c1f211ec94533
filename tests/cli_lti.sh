#!/usr/bin/env bash
# limber lti on small lin.json files written here: batch rows for poles and margins, the CSV
# shapes of the curve commands, and clear errors (exit 2, file name, JSON pointer) for bad input.
# Reference margins: L = K / (s (s+1) (s+2)) has GM = 6 / K at w = sqrt(2) (closed form).
set -u
limber=$1
fail=0
dir=$(mktemp -d "${TMPDIR:-/tmp}/cli_lti.XXXXXX")
trap 'rm -rf "$dir"' EXIT
cd "$dir" || exit 1

model() { # model T K: K / (s (s+1) (s+2)) in companion form at time T
    printf '{"t": %s, "states": ["p.x1", "p.x2", "p.x3"], "inputs": ["ctrl.y"], "outputs": ["p.y"],
 "A": [[0, 1, 0], [0, 0, 1], [0, -2, -3]], "B": [[0], [0], [1]], "C": [[%s, 0, 0]], "D": [[0]],
 "x0": [0, 0, 0], "u0": [0], "y0": [0], "methods": {"p": "exact"}}' "$1" "$2"
}
{
    echo '{"limber_version": "0.1.0", "model": "loop", "model_hash": "ab12", "models": ['
    model 0 1; echo ','; model 1 2; echo ','; model 2 4
    echo ']}'
} > batch.lin.json

expect() { # expect NAME CONDITION-RESULT
    if [ "$2" != 0 ]; then
        echo "FAIL: $1"
        fail=1
    fi
}

out=$("$limber" lti poles batch.lin.json); rc=$?
expect "poles exit code $rc" $rc
expect "poles: 3 rows + header" "$([ "$(echo "$out" | wc -l)" = 4 ]; echo $?)"
expect "poles: t first" "$([ "$(echo "$out" | cut -d, -f1 | tr '\n' ' ')" = "t 0 1 2 " ]; echo $?)"

out=$("$limber" lti margins batch.lin.json); rc=$?
expect "margins exit code $rc" $rc
expect "margins: 3 rows + header" "$([ "$(echo "$out" | wc -l)" = 4 ]; echo $?)"
# GM = 6 / K for K = 1, 2, 4 at w = sqrt(2).
bad=$(echo "$out" | awk -F, 'NR > 1 { K = 2 ^ (NR - 2); if ((($2 - 6 / K) ^ 2) > 1e-12 ||
      (($4 - sqrt(2)) ^ 2) > 1e-12) print }')
expect "margins: GM 6/K at sqrt 2 ($bad)" "$([ -z "$bad" ]; echo $?)"

out=$("$limber" lti bode batch.lin.json --at 1 --w-min 0.1 --w-max 10 --points 7 2>/dev/null)
expect "bode: header" "$([ "$(echo "$out" | head -n 1)" = "w,mag_db,phase_deg" ]; echo $?)"
expect "bode: 7 points" "$([ "$(echo "$out" | wc -l)" = 8 ]; echo $?)"
out=$("$limber" lti step batch.lin.json --at 2 --t-end 1 --points 11)
expect "step: header and rows" "$([ "$(echo "$out" | head -n 1)" = "t,y" ] &&
    [ "$(echo "$out" | wc -l)" = 12 ]; echo $?)"
out=$("$limber" lti tf batch.lin.json --at 2)
expect "tf: 4 / (s^3 + 3 s^2 + 2 s)" "$([ "$(echo "$out" | tail -n 1)" = \
    "2,ctrl.y,p.y,0 0 0 4,1 3 2 0" ]; echo $?)"
"$limber" lti modes batch.lin.json > /dev/null
expect "modes runs" $?

# LQR of the double integrator with Q = I, R = 1: K = [1, sqrt 3] (Riccati equation by hand).
printf '{"models": [{"states": ["x", "v"], "inputs": ["f"], "outputs": ["pos"],
 "A": [[0, 1], [0, 0]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]]}]}\n' > di.lin.json
out=$("$limber" lti lqr di.lin.json)
expect "lqr: K = [1, sqrt 3] ($out)" "$([ "$out" = "$(printf 't,input,x,v\n0,f,1,1.73205080756888')" ]; echo $?)"

# ---- bad input: exit 2, a message naming the file, never a crash ----
bad_case() { # bad_case NAME EXPECTED-TEXT ARGS...
    local name=$1 want=$2
    shift 2
    local msg rc
    msg=$("$limber" lti "$@" 2>&1 >/dev/null)
    rc=$?
    if [ "$rc" != 2 ] || [[ "$msg" != *"$want"* ]]; then
        echo "FAIL: $name: exit $rc, message: $msg"
        echo "  expected exit 2 and: $want"
        fail=1
    fi
}
echo '{"models": [ {"t": 1,, } ]}' > malformed.lin.json
printf '{"models": [{"states": ["a", "b"], "inputs": ["u"], "outputs": ["y"],\n "A": [[0, 1]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]]}]}\n' > sizes.lin.json
bad_case "unknown input" "batch.lin.json: error: model 0 (t = 0) has no input 'nope'" \
    margins batch.lin.json --input nope
bad_case "unknown output" "has no output 'q'" bode batch.lin.json --output q
bad_case "malformed" "malformed.lin.json:1:" poles malformed.lin.json
bad_case "matrix sizes" "sizes.lin.json:2:7: error: A has 1 rows, expected 2 (the number of states) (at /models/0/A)" \
    poles sizes.lin.json
bad_case "missing file" "cannot open 'none.lin.json'" poles none.lin.json
bad_case "unknown command" "unknown command 'frob'" frob batch.lin.json
bad_case "bad number" "--points needs a whole number from 2 to" bode batch.lin.json --points x

echo "cli_lti: done"
exit $fail
