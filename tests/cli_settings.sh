#!/usr/bin/env bash
# Settings given on the command line are checked like the file's and refused with exit 2,
# naming the setting and its value and blaming the command line (not the file's <simulation>);
# `limber mc` and `limber linearize` refuse the same. Also: --set of a name the diagram does not
# define is refused with a suggestion, and linearize points may be named by the input port they
# feed. The file's own settings are pinned in tests/bad/set_*.
set -u
limber=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
fail=0
count=0
bad() {
    echo "FAIL: $*"
    fail=1
}
# expect RC MESSAGE ARGS...: the exit code and the whole of standard error; no CSV left behind.
expect() {
    local want_rc=$1 want_msg=$2 got_rc got_msg
    shift 2
    rm -f out.csv
    got_msg=$("$limber" "$@" 2>&1 >/dev/null)
    got_rc=$?
    if [ "$got_rc" != "$want_rc" ] || [ "$got_msg" != "$want_msg" ]; then
        bad "limber $*"
        echo "  expected (exit $want_rc): $want_msg"
        echo "  got      (exit $got_rc): $got_msg"
    fi
    [ ! -e out.csv ] || bad "limber $*: left out.csv behind"
    count=$((count + 1))
}
cat >g.xml <<'XML'
<diagram schema="1" name="g">
  <parameters><param name="gain" value="2"/></parameters>
  <simulation stop_time="1" solver="rk4" step="0.01"/>
  <block name="c" type="Constant"/>
  <block name="k" type="Gain"><param name="K" value="gain"/></block>
  <connect from="c.y" to="k.u"/>
</diagram>
XML
cat >g.json <<'JSON'
{
  "schema": 1,
  "name": "g",
  "parameters": {"gain": 2},
  "simulation": {"stop_time": 1, "solver": "dopri5", "start_time": 0.5},
  "blocks": {"c": {"type": "Constant"}, "k": {"type": "Gain", "params": {"K": "gain"}}},
  "connections": [{"from": "c.y", "to": "k.u"}]
}
JSON
"$limber" check g.json >/dev/null || bad "g.json does not pass limber check"
cl="(from the command line)"
for f in g.xml g.json; do
    expect 2 "limber: error: setting 'output_step' must be positive, got -1 $cl" \
        run $f -o out.csv --output-step -1
    expect 2 "limber: error: setting 'output_step' must be positive, got 0 $cl" \
        run $f -o out.csv --output-step 0
    expect 2 "limber: error: setting 'max_step' must not be negative, got -1 $cl" \
        run $f -o out.csv --max-step -1
    expect 2 "limber: error: setting 'step' must be positive, got 0 $cl" \
        run $f -o out.csv --solver rk4 --step 0
    expect 2 "limber: error: setting 'step' must be positive, got -0.1 $cl" \
        run $f -o out.csv --step -0.1
    expect 2 "limber: error: setting 'rtol' must be positive, got 0 $cl" run $f -o out.csv --rtol 0
    expect 2 "limber: error: setting 'rtol' must be at least 2.2e-16 and below 1, got 2 $cl" \
        run $f -o out.csv --rtol 2
    expect 2 "limber: error: setting 'atol' must be positive (and not subnormal), got -1e-09 $cl" \
        run $f -o out.csv --atol -1e-9
    expect 2 "limber: error: stop_time (1) must be after start_time (5, from the command line)" \
        run $f -o out.csv --start-time 5
    expect 2 "limber: error: stop_time (-3, from the command line) must be after start_time (-2, from the command line)" \
        run $f -o out.csv --start-time -2 --stop-time -3
    expect 2 "limber: error: the run from start_time -1e+308 to stop_time 1e+308 is too long to represent $cl" \
        run $f -o out.csv --start-time -1e308 --stop-time 1e308
    expect 2 "limber: error: setting 'step' (1e-12) is too small to advance time from 10000 to 10001: it must be at least 8.88e-12 $cl" \
        run $f -o out.csv --start-time 1e4 --stop-time 10001 --solver euler --step 1e-12
    expect 2 "limber: error: output_step (1e-12, from the command line) gives more than 1e10 rows from start_time (0, from the command line) to stop_time (1)" \
        run $f -o out.csv --start-time 0 --output-step 1e-12
    expect 2 "limber: error: output_step (the step: 0.01, from the command line) gives more than 1e10 rows from start_time (0, from the command line) to stop_time (1e+09, from the command line)" \
        run $f -o out.csv --start-time 0 --stop-time 1e9 --solver rk4 --step 0.01
    expect 2 "limber: error: unknown solver 'rk5' $cl; choose one of euler, heun, rk4, dopri5, bdf, bdf-dq, adams, adams-fixed; did you mean 'rk4'?" \
        run $f -o out.csv --solver rk5
    expect 2 "limber: error: unknown solver 'DOPRI5' $cl; choose one of euler, heun, rk4, dopri5, bdf, bdf-dq, adams, adams-fixed; did you mean 'dopri5'?" \
        run $f -o out.csv --solver DOPRI5
    expect 2 "limber run: --step needs a finite number of normal size, got '1e-310'" \
        run $f -o out.csv --step 1e-310
    expect 2 "limber run: --stop-time needs a finite number of normal size, got '1e400'" \
        run $f -o out.csv --stop-time 1e400
    expect 2 "limber run: --output-step needs a finite number of normal size, got 'inf'" \
        run $f -o out.csv --output-step inf
    expect 2 "limber run: --rtol needs a finite number of normal size, got 'nan'" \
        run $f -o out.csv --rtol nan
    expect 2 "limber run: --set Gain=3: the diagram defines no top-level parameter 'Gain'; did you mean 'gain'?" \
        run $f -o out.csv --set Gain=3
    expect 2 "limber run: --set zzz=3: the diagram defines no top-level parameter 'zzz'" \
        run $f -o out.csv --set zzz=3
    expect 2 "limber: error: setting 'max_step' must not be negative, got -1 $cl" \
        mc $f --runs 2 -o mcdir --max-step -1
    expect 2 "limber: error: setting 'step' must be positive, got 0 $cl" \
        linearize $f --at 0.5 --input c --output k --solver rk4 --step 0
    expect 2 "limber linearize: --set gian=1: the diagram defines no top-level parameter 'gian'; did you mean 'gain'?" \
        linearize $f --at 0.5 --input c --output k --set gian=1
    [ ! -e mcdir ] || bad "limber mc left its output folder behind for refused settings"
done
# Not given means the default; max_step 0 asks for the automatic bound, and is accepted.
"$limber" run g.xml -o ok.csv --max-step 0 --solver dopri5 || bad "--max-step 0 refused"
[ "$(tail -n 1 ok.csv)" = "1,1,2" ] || bad "the run with --max-step 0 ended with $(tail -n 1 ok.csv)"
# A file value is overridden by a good one from the command line (the precedence is unchanged).
"$limber" run g.json -o ok.csv --start-time 0 --output-step 0.25 || bad "g.json --start-time 0"
[ "$(cut -d, -f1 ok.csv | tr '\n' ' ')" = "time 0 0.25 0.5 0.75 1 " ] ||
    bad "g.json rows: $(cut -d, -f1 ok.csv | tr '\n' ' ')"

# linearize: an input port names the signal that drives it. pitch_loop's plant.u inside
# airframe is driven by ctrl.y (through airframe.delta), and err.u2 by airframe.theta.
d="$src/diagrams"
"$limber" linearize "$d/pitch_loop.xml" --at 5 --input ctrl.y --output airframe.theta -o a.json ||
    bad "linearize --input ctrl.y"
"$limber" linearize "$d/pitch_loop.xml" --at 5 --input airframe.plant.u --output err.u2 -o b.json ||
    bad "linearize --input airframe.plant.u --output err.u2"
# The same model, only the point names differ.
if ! diff <(grep -v '"name"\|"inputs"\|"outputs"' a.json) <(grep -v '"name"\|"inputs"\|"outputs"' b.json) >/dev/null; then
    bad "an input port did not mean the signal that drives it"
fi
grep -q 'airframe.plant.u' b.json || bad "the model does not keep the name the input was given by"
expect 2 "limber: error: opening 'airframe.plant.u' names no signal of the diagram" \
    linearize "$d/pitch_loop.xml" --at 5 --input ctrl.y --output ctrl.y --open airframe.plant.u
echo "cli_settings: $count refused command lines checked"
exit $fail
