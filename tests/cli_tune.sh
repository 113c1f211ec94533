#!/usr/bin/env bash
# limber tune on a deliberately detuned loop (tests/tune/detuned_pd.xml: a PD law on a
# statically unstable vehicle whose instability peaks at max-q, with a derivative gain so low
# that the phase margin is about 3 degrees, 2.6 to 3.2, at every instant):
#  1. tune raises the worst phase margin above --pm-min 30 at all four instants, with the other
#     two requirements holding too, and exits 0;
#  2. limber linearize with the tuned --set lines and limber lti margins, run as separate
#     commands, print the very rows of tune's "after" table (same library calls, same doubles);
#  3. the nonlinear run confirms it: with the tuned values the step response settles (the
#     attitude rate after t = 15 s stays under 2e-3 rad/s, against 0.06 for the start values,
#     which ring) and stays bounded;
#  4. bad input gets a clear message and exit 2, an infeasible requirement exit 3.
set -u
limber=$1
src=$2
fail=0
dir=$(mktemp -d "${TMPDIR:-/tmp}/cli_tune.XXXXXX")
trap 'rm -rf "$dir"' EXIT
cd "$dir" || exit 1
diagram=$src/tests/tune/detuned_pd.xml
at=20,40,60,80
req=(--pm-min 30 --gm-min 6 --gm-low-max -6)

check() { # check NAME STATUS: STATUS 0 passes
    if [ "$2" != 0 ]; then
        echo "FAIL: $1"
        fail=1
    fi
}

# 1. Tune.
"$limber" tune "$diagram" --param KP,KD --loop pd.y --at $at "${req[@]}" --bounds KD=0.05:3 \
    --table table.csv -o tuned.args 2> tune.err
rc=$?
check "tune exits 0 (got $rc): $(tail -n 3 tune.err)" $rc
check "tune writes two --set lines" "$([ "$(grep -c '^--set K[PD]=' tuned.args)" = 2 ]; echo $?)"
check "the table has 4 rows before and 4 after" \
    "$([ "$(grep -c '^before,' table.csv)" = 4 ] && [ "$(grep -c '^after,' table.csv)" = 4 ]; echo $?)"
# Columns after "when": t,gm,gm_db,w_pc,pm_deg(6),...,stable(15),fail(16).
bad=$(awk -F, '$1 == "before" && ($6 >= 5 || $16 !~ /pm/)' table.csv)
check "the start values fail the phase margin at every instant ($bad)" "$([ -z "$bad" ]; echo $?)"
bad=$(awk -F, '$1 == "after" && ($6 < 30 || $15 != 1 || $16 != "")' table.csv)
check "after tuning every instant is stable with PM >= 30 ($bad)" "$([ -z "$bad" ]; echo $?)"
check "tune says how many evaluations" "$(grep -q 'evaluations (NLopt COBYLA' tune.err; echo $?)"

# 2. A fresh linearization with the tuned values gives the same table.
# shellcheck disable=SC2046
"$limber" linearize "$diagram" $(cat tuned.args) --at $at --loop pd.y -o fresh.lin.json
check "linearize with the tuned values" $?
"$limber" lti margins fresh.lin.json "${req[@]}" > fresh.csv 2> /dev/null
check "lti margins passes the requirements on the fresh linearization (exit $?)" $?
if ! diff <(tail -n +2 fresh.csv) <(grep '^after,' table.csv | cut -d, -f2-) > diff.txt; then
    echo "FAIL: lti margins on a fresh linearization differs from tune's table:"
    cat diff.txt
    fail=1
fi

# 2b. What was maximized: the worst normalized slack, min over instants of (|PM| - 30)/30,
# (gm_up - 6)/6 and (-6 - gm_low)/6 (docs/lti.md, "Tuning"), computed here from lti margins'
# columns. The tuned values are a local optimum: moving either parameter by 3 % either way
# does not raise it (by more than the search's tolerance).
worst() { # worst LIN.json: the worst slack of its loop
    "$limber" lti margins "$1" 2> /dev/null | awk -F, 'NR > 1 {
        pm = ($5 < 0 ? -$5 : $5); s[1] = (pm - 30) / 30; s[2] = ($9 - 6) / 6; s[3] = (-6 - $7) / 6
        for (i = 1; i <= 3; i++) { v = s[i] > 10 ? 10 : s[i]; if (w == "" || v < w) w = v }
        if ($14 != 1) w = -1 }
        END { printf "%.9g", w }'
}
tuned_worst=$(worst fresh.lin.json)
check "tune's worst slack is the one lti margins gives ($tuned_worst)" \
    "$(grep -q "after: .*worst slack $(printf '%.4g' "$tuned_worst") " tune.err; echo $?)"
kp=$(sed -n 's/^--set KP=//p' tuned.args)
kd=$(sed -n 's/^--set KD=//p' tuned.args)
for move in "1.03 1" "0.97 1" "1 1.03" "1 0.97"; do
    set -- $move
    p=$(awk -v a="$kp" -v f="$1" 'BEGIN { printf "%.17g", a * f }')
    d=$(awk -v a="$kd" -v f="$2" 'BEGIN { printf "%.17g", a * f }')
    "$limber" linearize "$diagram" --set KP="$p" --set KD="$d" --at $at --loop pd.y \
        -o moved.lin.json
    w=$(worst moved.lin.json)
    check "KP x $1, KD x $2: worst slack $w is not above the tuned $tuned_worst" \
        "$(awk -v w="$w" -v t="$tuned_worst" 'BEGIN { exit !(w <= t + 1e-3) }'; echo $?)"
done

# 3. The nonlinear runs: the tuned loop settles, the start values ring.
rate() { # the largest |theta'| after t = 15 s, by differences of the rows (theta is column 2)
    awk -F, 'NR > 2 && $1 >= 15 { d = ($2 - p) / ($1 - pt); if (d < 0) d = -d; if (d > m) m = d }
             NR > 1 { p = $2; pt = $1 } END { printf "%.6g", m }' "$1"
}
# shellcheck disable=SC2046
"$limber" run "$diagram" $(cat tuned.args) -o tuned.csv
check "run with the tuned values" $?
"$limber" run "$diagram" -o start.csv
check "run with the start values" $?
tuned_rate=$(rate tuned.csv)
start_rate=$(rate start.csv)
check "tuned: |theta'| after 15 s is $tuned_rate < 2e-3 (settled)" \
    "$(awk -v r="$tuned_rate" 'BEGIN { exit !(r < 2e-3) }'; echo $?)"
check "start values: |theta'| after 15 s is $start_rate > 2e-2 (rings)" \
    "$(awk -v r="$start_rate" 'BEGIN { exit !(r > 2e-2) }'; echo $?)"
bad=$(awk -F, 'NR > 1 && ($2 > 0.1 || $2 < -0.1)' tuned.csv | head -n 1)
check "tuned: theta stays within twice the command ($bad)" "$([ -z "$bad" ]; echo $?)"

# 4. Bad input and infeasible requirements.
expect_error() { # expect_error NAME CODE PATTERN ARGS...: exit CODE and PATTERN on stderr
    local name=$1 code=$2 pattern=$3
    shift 3
    "$limber" tune "$@" > out.txt 2> err.txt
    local rc=$?
    if [ "$rc" != "$code" ] || ! grep -q -- "$pattern" err.txt; then
        echo "FAIL: $name: exit $rc (want $code), stderr:"
        cat err.txt
        fail=1
    fi
}
base=("$diagram" --loop pd.y --at $at --pm-min 30)
expect_error "unknown parameter" 2 "no top-level parameter 'theta_cmnd'; did you mean 'theta_cmd'" \
    "${base[@]}" --param KP,theta_cmnd
expect_error "an expression start value" 2 "the expression '2\*KP'" "${base[@]}" --param expr_gain
expect_error "bounds of another name" 2 "not one of the --param names" "${base[@]}" --param KP \
    --bounds KD=0:1
expect_error "bounds LO >= HI" 2 "finite LO < HI" "${base[@]}" --param KP --bounds KP=2:1
expect_error "start outside its bounds" 2 "outside" "${base[@]}" --param KP --bounds KP=2:3
expect_error "no requirement" 2 "no requirement" "$diagram" --loop pd.y --at $at --param KP
expect_error "gm-low-max >= 0" 2 "must be < 0 dB" "${base[@]}" --param KP --gm-low-max 3
expect_error "no --loop" 2 "no --loop" "$diagram" --at $at --pm-min 30 --param KP
expect_error "unknown loop signal" 2 "nosuch" "$diagram" --loop nosuch.y --at $at --pm-min 30 \
    --param KP
# KD's default box ends at 4 x 0.15 = 0.6, not enough for 30 degrees at max-q: the best found
# is written and the command says the requirements cannot be met.
expect_error "infeasible within the default box" 3 "cannot all be met within the bounds" \
    "$diagram" --param KP,KD --loop pd.y --at $at "${req[@]}" --max-evals 40
check "the infeasible search still writes its best values" \
    "$([ "$(grep -c '^--set K[PD]=' out.txt)" = 2 ]; echo $?)"

[ $fail = 0 ] && echo "cli_tune: tuned $(tr '\n' ' ' < tuned.args)(|theta'| $start_rate -> $tuned_rate)"
exit $fail
