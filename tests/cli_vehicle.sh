#!/usr/bin/env bash
# limber vehicle assemble (docs/vehicle-file.md): every vehicle file in examples/vehicles/ is
# assembled to XML and JSON, accepted by limber check and run; standard output gets the same
# XML as -o; the golden bad files of tests/bad_vehicle/ (NAME.json with NAME.json.err: the exit
# code, then the exact message) fail as recorded; usage errors exit 2.
set -u
limber=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

expect_rc() { # want command...
    local want=$1
    shift
    "$@" >"$tmp/out" 2>"$tmp/err"
    local rc=$?
    if [ "$rc" != "$want" ]; then
        echo "FAIL: $* exited $rc, expected $want"
        cat "$tmp/err"
        fail=1
    fi
}

good="$src/examples/vehicles/test_vehicle.json"
count=0
for v in "$src"/examples/vehicles/*.json; do
    name=$(basename "$v" .json)
    expect_rc 0 "$limber" vehicle assemble "$v" -o "$tmp/$name.xml"
    expect_rc 0 "$limber" vehicle assemble "$v" -o "$tmp/$name.json"
    expect_rc 0 "$limber" check "$tmp/$name.xml"
    expect_rc 0 "$limber" check "$tmp/$name.json"
    "$limber" vehicle assemble "$v" >"$tmp/$name.stdout.xml"
    if ! cmp -s "$tmp/$name.stdout.xml" "$tmp/$name.xml"; then
        echo "FAIL: $name: standard output differs from -o $name.xml"
        fail=1
    fi
    expect_rc 0 "$limber" run "$tmp/$name.xml" -o "$tmp/$name.csv"
    if [ "$(wc -l <"$tmp/$name.csv")" -lt 10 ]; then
        echo "FAIL: $name: the run wrote fewer than 10 lines"
        fail=1
    fi
    count=$((count + 1))
done
if [ "$count" -lt 2 ]; then
    echo "FAIL: fewer than 2 vehicle files in examples/vehicles"
    fail=1
fi

# The generated diagram names the plant's standard ports.
for port in '<inport name="delta_c"/>' '<outport name="theta"/>' '<outport name="gyro"/>' \
    'type="FlightProgram"' '<subsystem name="autopilot">'; do
    if ! grep -qF "$port" "$tmp/test_vehicle.xml"; then
        echo "FAIL: test_vehicle.xml lacks $port"
        fail=1
    fi
done

# The spatial example: the rigid stage (--rigid) assembles, checks and runs too, without the
# bending and slosh blocks; the standard ports of the spatial plant and autopilot are there.
a3d="$src/examples/vehicles/ascent_3d.json"
expect_rc 0 "$limber" vehicle assemble "$a3d" --rigid -o "$tmp/rigid.xml"
expect_rc 0 "$limber" check "$tmp/rigid.xml"
expect_rc 0 "$limber" run "$tmp/rigid.xml" --stop-time 5 -o "$tmp/rigid.csv"
for absent in 'type="FlexBeam"' 'type="Slosh2Axis"'; do
    if grep -qF "$absent" "$tmp/rigid.xml"; then
        echo "FAIL: the rigid vehicle has $absent"
        fail=1
    fi
done
for port in '<inport name="delta_c"/>' '<inport name="wind"/>' '<outport name="euler"/>' \
    '<outport name="quat"/>' '<outport name="att_gyro_quat"/>' '<inport name="psi_c"/>' \
    'type="RigidBody6DOFVariableMass"' 'type="MassProperties"' 'type="DistributedAero3D"' \
    'type="GimbaledEngine2Axis"' 'type="Slosh2Axis"' 'type="RateGyro3"' \
    '<block name="beam_yaw" type="FlexBeam">' '<block name="aero_Fz" type="ScheduledGain">'; do
    if ! grep -qF "$port" "$tmp/ascent_3d.xml"; then
        echo "FAIL: ascent_3d.xml lacks $port"
        fail=1
    fi
done
expect_rc 2 "$limber" vehicle assemble "$good" --rigid -o "$tmp/out.xml"
grep -q -- "--rigid is for the spatial model" "$tmp/err" || { echo "FAIL: no --rigid message"; fail=1; }

# Golden bad files.
nbad=0
cd "$src/tests/bad_vehicle" || exit 1
for f in *.json; do
    exp="$f.err"
    if [ ! -f "$exp" ]; then
        echo "FAIL: $f has no $exp"
        fail=1
        continue
    fi
    want_rc=$(head -n 1 "$exp")
    want_msg=$(tail -n +2 "$exp")
    got_msg=$("$limber" vehicle assemble "$f" -o "$tmp/bad.xml" 2>&1 >/dev/null)
    got_rc=$?
    if [ "$got_rc" != "$want_rc" ] || [ "$got_msg" != "$want_msg" ]; then
        echo "FAIL: limber vehicle assemble $f"
        echo "  expected (exit $want_rc): $want_msg"
        echo "  got      (exit $got_rc): $got_msg"
        fail=1
    fi
    if [ -e "$tmp/bad.xml" ]; then
        echo "FAIL: $f: a diagram was written for a bad file"
        rm -f "$tmp/bad.xml"
        fail=1
    fi
    nbad=$((nbad + 1))
done
if [ "$nbad" -lt 10 ]; then
    echo "FAIL: fewer than 10 bad vehicle files"
    fail=1
fi

# Usage.
expect_rc 2 "$limber" vehicle
expect_rc 2 "$limber" vehicle asemble "$good"
grep -q "did you mean 'assemble'" "$tmp/err" || { echo "FAIL: no suggestion"; fail=1; }
expect_rc 2 "$limber" vehicle assemble
expect_rc 2 "$limber" vehicle assemble "$good" -o "$tmp/out.txt"
grep -q "use .xml or .json" "$tmp/err" || { echo "FAIL: no format message"; fail=1; }
expect_rc 2 "$limber" vehicle assemble "$tmp/no_such_file.json"
grep -q "cannot open" "$tmp/err" || { echo "FAIL: no open message"; fail=1; }
expect_rc 0 "$limber" vehicle --help
expect_rc 0 "$limber" vehicle assemble --help
grep -q -- "--output" "$tmp/out" || { echo "FAIL: assemble --help lacks --output"; fail=1; }

echo "cli_vehicle: $count vehicle files assembled and run, $nbad bad files checked"
exit $fail
