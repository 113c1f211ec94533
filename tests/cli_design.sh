#!/usr/bin/env bash
# Design to diagram, the whole chain on a nonlinear diagram (docs/lti.md "Design to diagram"):
# linearize tests/design/pitch_plant.xml (an aerodynamically unstable rigid pitch axis, poles
# +-sqrt(2), behind a saturated actuator) -> lti lqg -> lti reduce the regulator from 3 states
# to 2 with --block reg.xml -> tests/design/pitch_lqg.xml includes reg.xml with src= and closes
# the loop through the saturation. Checks: the plant is unstable; the closed loop linearized at
# t = 10 is stable with margins (pm >= 30 deg, upper gm >= 6 dB); the nonlinear run saturates
# (|u| reaches the 0.5 limit) and still settles, to the steady state the linear closed loop
# predicts (its exact step response from dist.y, `lti step`), to 1e-6.
# The numbers of the blocks themselves are checked against scipy in tests/ref_design.py.
set -u
limber=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
src=$2
fail=0
dir=$(mktemp -d "$PWD/cli_design.XXXXXX")
trap 'rm -rf "$dir"' EXIT
cp "$src"/tests/design/pitch_plant.xml "$src"/tests/design/pitch_lqg.xml "$dir"/ || exit 1
cd "$dir" || exit 1

expect() { # expect NAME CONDITION-RESULT
    if [ "$2" != 0 ]; then
        echo "FAIL: $1"
        fail=1
    fi
}

"$limber" linearize pitch_plant.xml --at 0 --input cmd.y --output plant.y -o plant.lin.json
expect "linearize the plant" $?
poles=$("$limber" lti poles plant.lin.json)
echo "plant poles: $(echo "$poles" | tail -1)"
echo "$poles" | tail -1 | awk -F, '{u = 0; for (i = 2; i <= NF; i += 2) if ($i > 0.1) u = 1; exit !u}'
expect "the plant has an unstable pole" $?

"$limber" lti lqg plant.lin.json --q 0,10,1 --r 1 --w 1 --v 1e-3 -o reg.lin.json
expect "lti lqg" $?
grep -q '"states": \["xhat.act.x1", "xhat.plant.x1", "xhat.plant.x2"\]' reg.lin.json
expect "the full regulator has the plant's 3 states" $?
"$limber" lti reduce reg.lin.json --order 2 --block reg.xml -o red.lin.json 2> reduce.err
expect "lti reduce --block" $?
cat reduce.err
grep -q 'wrote reg.xml (t = 0, 2 states): in y = \[plant.y\]; out u = \[cmd.y\]' reduce.err
expect "reduced regulator: order 2, measurement in, command out" $?
grep -q '<inport name="y"/>' reg.xml && grep -q '<outport name="u"/>' reg.xml
expect "reg.xml has the regulator's ports" $?

# The closed loop around the nonlinear diagram.
"$limber" linearize pitch_lqg.xml --at 10 --loop reg.u -o loop.lin.json
expect "linearize the closed loop" $?
margins=$("$limber" lti margins loop.lin.json --pm-min 30 --gm-min 6)
rc=$?
echo "$margins"
expect "closed loop stable with pm >= 30 deg and gm >= 6 dB (exit $rc)" $rc
echo "$margins" | tail -1 | awk -F, '{exit !($14 == 1)}'
expect "margins row says stable" $?

"$limber" run pitch_lqg.xml -o run.csv
expect "limber run pitch_lqg.xml" $?
awk -F, 'NR > 1 && ($3 <= -0.5 || $3 >= 0.5) {s = 1} END {exit !s}' run.csv
expect "the command reaches the saturation limit" $?
theta_end=$(tail -1 run.csv | cut -d, -f2)
theta_prev=$(awk -F, '$1 == 19 {print $2}' run.csv)
"$limber" linearize pitch_lqg.xml --at 10 --input dist.y --output plant.y -o dist.lin.json
expect "linearize dist -> theta" $?
ss=$("$limber" lti step dist.lin.json --t-end 60 --points 61 | tail -1 | cut -d, -f2)
echo "theta(19) = $theta_prev, theta(20) = $theta_end, linear steady state 0.1 * $ss"
awk -v a="$theta_end" -v b="$theta_prev" -v s="$ss" \
    'BEGIN {d = a - 0.1 * s; e = a - b; exit !(d < 1e-6 && d > -1e-6 && e < 1e-6 && e > -1e-6)}'
expect "the nonlinear run settles to the linear closed loop's steady state" $?

# An unstabilizable plant (B = 0 for an unstable mode) is refused, not given a useless gain.
cat > bad.lin.json <<'JSON'
{"models": [{"states": ["a", "b"], "inputs": ["u"], "outputs": ["y"], "A": [[0, 1], [2, 0]],
 "B": [[0], [0]], "C": [[1, 0]], "D": [[0]]}]}
JSON
"$limber" lti lqg bad.lin.json --block bad.xml > /dev/null 2> bad.err
rc=$?
[ "$rc" = 2 ] && grep -q 'stabilizable' bad.err && [ ! -e bad.xml ]
expect "unstabilizable plant refused with exit 2 (got $rc: $(cat bad.err))" $?

exit $fail
