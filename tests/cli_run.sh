#!/usr/bin/env bash
# limber run: the CSV format, options overriding the file, the JSON sidecar, trajectories and
# resuming from them, write failures and usage errors (docs/cli.md "limber run",
# docs/trajectory.md). Only POSIX tools (grep, sed, awk, cmp): no jq or python3 in CI.
# Run by ctest as: bash cli_run.sh path-to-limber source-dir (in the build's tests folder).
set -u
limber=$1
src=$2
d=$src/diagrams
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

bad() {
    echo "FAIL: $*"
    fail=1
}

# expect RC MESSAGE ARGS...: limber run ARGS exits with RC and prints exactly MESSAGE (its first
# line; the usage that follows an unknown option is not compared) to standard error.
expect() {
    local want_rc=$1 want_msg=$2 got_rc got_msg
    shift 2
    got_msg=$("$limber" run "$@" 2>&1 >/dev/null | head -n 1)
    got_rc=$("$limber" run "$@" >/dev/null 2>&1; echo $?)
    if [ "$got_rc" != "$want_rc" ] || [ "$got_msg" != "$want_msg" ]; then
        bad "limber run $*"
        echo "  expected (exit $want_rc): $want_msg"
        echo "  got      (exit $got_rc): $got_msg"
    fi
}

# json_value FILE KEY: the text after "KEY": on its line, without a trailing comma.
json_value() {
    sed -n "s/^ *\"$2\": \(.*\)$/\1/p" "$1" | sed 's/,$//' | head -n 1
}

# ---- the CSV ------------------------------------------------------------------------------
# The header and first rows of docs/cli.md's first example: numbers in their shortest round-trip
# text, so the time 0.03 (the double nearest 0.03) prints as 0.03 (Python's repr of it).
"$limber" run "$d/second_order.xml" --stop-time 0.03 --output-step 0.01 >"$tmp/so.csv" ||
    bad "second_order.xml did not run"
[ "$(head -n 1 "$tmp/so.csv")" = "time,y" ] || bad "second_order header: $(head -n 1 "$tmp/so.csv")"
[ "$(wc -l <"$tmp/so.csv")" -eq 5 ] || bad "second_order: expected 4 rows"
[ "$(sed -n 5p "$tmp/so.csv" | cut -d, -f1)" = "0.03" ] ||
    bad "the time 0.03 is not printed as 0.03: $(sed -n 5p "$tmp/so.csv")"
# Every number is a plain decimal or d.ddde+XX with at most 17 significant digits (that each is
# the shortest text reading back as its double: test_numfmt and ref_numfmt.py).
if ! awk -F, 'NR > 1 { for (i = 1; i <= NF; i++) { s = $i
        if (s !~ /^-?[0-9]+(\.[0-9]+)?(e[-+][0-9][0-9]+)?$/) exit 1
        sub(/e.*$/, "", s); gsub(/[-.]/, "", s); sub(/^0+/, "", s); if (length(s) > 17) exit 1 } }' \
    "$tmp/so.csv"; then
    bad "second_order: a number is not in the CSV number form"
fi

# A vector signal gives name[1],name[2],...: log a vector Constant through --log.
cat >"$tmp/vec.xml" <<'EOF'
<diagram schema="1" name="vec">
  <simulation stop_time="0.2" solver="rk4" step="0.1"/>
  <block name="c" type="Constant"><param name="value" value="[1 2 3]"/></block>
  <block name="g" type="Gain"><param name="K" value="2"/></block>
  <connect from="c.y" to="g.u"/>
  <log signal="g.y" name="v"/>
</diagram>
EOF
"$limber" run "$tmp/vec.xml" --log c.y >"$tmp/vec.csv" || bad "vec.xml did not run"
[ "$(head -n 1 "$tmp/vec.csv")" = "time,v[1],v[2],v[3],c.y[1],c.y[2],c.y[3]" ] ||
    bad "vector header: $(head -n 1 "$tmp/vec.csv")"
[ "$(sed -n 2p "$tmp/vec.csv")" = "0,2,4,6,1,2,3" ] || bad "vector row: $(sed -n 2p "$tmp/vec.csv")"

# -o and standard output give the same bytes.
"$limber" run "$d/pitch_loop.xml" >"$tmp/stdout.csv" || bad "pitch_loop.xml to stdout"
"$limber" run "$d/pitch_loop.xml" -o "$tmp/pitch.csv" || bad "pitch_loop.xml -o"
cmp -s "$tmp/stdout.csv" "$tmp/pitch.csv" || bad "-o and standard output differ"
[ ! -e "$tmp/stdout.stats.json" ] || bad "a sidecar was written for a CSV on standard output"
# The rows of README.md's tour (pitch_loop.xml, rk4, step 1e-3, every 0.01 s up to 20 s).
[ "$(sed -n 2p "$tmp/pitch.csv")" = "0,0,2" ] || bad "pitch_loop first row"
[ "$(tail -n 1 "$tmp/pitch.csv")" = "20,0.9996321046612121,0.9996520259331944" ] ||
    bad "pitch_loop last row: $(tail -n 1 "$tmp/pitch.csv")"
[ "$(wc -l <"$tmp/pitch.csv")" -eq 2002 ] || bad "pitch_loop: expected 2001 rows"

# --set and --log (docs/cli.md's third example), and options overriding the file.
"$limber" run "$d/pitch_loop.xml" --set Kp=4 --stop-time 1 --output-step 0.5 \
    --log airframe.plant.y=plant --log err.y >"$tmp/set.csv" || bad "--set/--log run"
printf '%s\n' "time,theta,delta,plant,err.y" "0,0,4,0,1" \
    "0.5,1.344183590960904,-1.2617146341781746,1.344183590960904,-0.3441835909609039" \
    "1,0.5401504283727976,2.0653410557959853,0.5401504283727976,0.4598495716272024" \
    >"$tmp/set.want"
cmp -s "$tmp/set.csv" "$tmp/set.want" || { bad "--set/--log output"; diff "$tmp/set.want" "$tmp/set.csv"; }
"$limber" run "$d/pitch_loop.xml" --start-time 1 --stop-time 2 --output-step 0.25 >"$tmp/ov.csv"
[ "$(cut -d, -f1 "$tmp/ov.csv" | tr '\n' ' ')" = "time 1 1.25 1.5 1.75 2 " ] ||
    bad "--start-time/--stop-time/--output-step: times $(cut -d, -f1 "$tmp/ov.csv" | tr '\n' ' ')"
# --solver and --step override the file's rk4 at 1e-3: euler at 0.1 gives different numbers.
"$limber" run "$d/pitch_loop.xml" --solver euler --step 0.1 --stop-time 1 --output-step 0.5 \
    >"$tmp/eu.csv"
if cmp -s <(sed -n 3p "$tmp/eu.csv") <(grep '^0.5,' "$tmp/pitch.csv"); then
    bad "--solver euler --step 0.1 gave the rk4 result"
fi

# ---- the sidecar --------------------------------------------------------------------------
"$limber" run "$d/pitch_loop.xml" -o "$tmp/p.csv" --stop-time 2 --solver rk4 --set Kp=2 \
    2>"$tmp/stats.txt" || bad "sidecar run"
sc=$tmp/p.stats.json
if [ ! -f "$sc" ]; then
    bad "no sidecar p.stats.json next to p.csv"
else
    for key in limber_version diagram model_hash status exit_code csv settings solver \
        start_time stop_time step rtol atol max_step output_step zero_crossings seed set log \
        trajectory resume stats steps rejected_steps rhs_evals loop_solves loop_iters \
        loop_iters_mean loop_iters_max events sample_hits output_rows snapshots wall_time; do
        grep -q "\"$key\": " "$sc" || bad "the sidecar has no key '$key'"
    done
    [ "$(json_value "$sc" status)" = '"ok"' ] || bad "sidecar status: $(json_value "$sc" status)"
    [ "$(json_value "$sc" exit_code)" = 0 ] || bad "sidecar exit_code"
    [ "$(json_value "$sc" limber_version)" = "\"$("$limber" --version | cut -d' ' -f2)\"" ] ||
        bad "sidecar version: $(json_value "$sc" limber_version)"
    [ "$(json_value "$sc" stop_time)" = 2 ] || bad "sidecar stop_time: $(json_value "$sc" stop_time)"
    [ "$(json_value "$sc" solver)" = '"rk4"' ] || bad "sidecar solver"
    [ "$(json_value "$sc" rtol)" = 9.9999999999999995e-07 ] || bad "sidecar rtol (the default) is $(json_value "$sc" rtol)"
    [ "$(json_value "$sc" output_step)" = 0.01 ] || bad "sidecar output_step (from the diagram)"
    [ "$(json_value "$sc" set)" = '["Kp=2"]' ] || bad "sidecar set: $(json_value "$sc" set)"
    # 2 s of rk4 at 1e-3: 2000 steps of 4 evaluations, rows every 0.01 s.
    [ "$(json_value "$sc" steps)" = 2000 ] || bad "sidecar steps: $(json_value "$sc" steps)"
    [ "$(json_value "$sc" rhs_evals)" = 8000 ] || bad "sidecar rhs_evals"
    [ "$(json_value "$sc" output_rows)" = 201 ] || bad "sidecar output_rows"
    [ "$(json_value "$sc" output_rows)" = "$(($(wc -l <"$tmp/p.csv") - 1))" ] ||
        bad "sidecar output_rows differs from the CSV"
fi
[ ! -s "$tmp/stats.txt" ] || bad "statistics printed without --stats: $(cat "$tmp/stats.txt")"
hash1=$(json_value "$sc" model_hash)
echo "$hash1" | grep -Eq '^"[0-9a-f]{16}"$' || bad "model_hash is not 16 hex digits: $hash1"
"$limber" run "$d/pitch_loop.xml" -o "$tmp/p2" || bad "second sidecar run"
hash2=$(json_value "$tmp/p2.stats.json" model_hash)
[ "$hash1" = "$hash2" ] || bad "the same diagram gives two hashes: $hash1 $hash2"
"$limber" run "$d/multirate.xml" -o "$tmp/m0.csv" || bad "multirate.xml"
hash3=$(json_value "$tmp/m0.stats.json" model_hash)
[ -n "$hash3" ] && [ "$hash1" != "$hash3" ] || bad "two diagrams give the same hash $hash1"
"$limber" run "$d/pitch_loop.xml" -o "$tmp/p4.csv" --set Kp=3 || bad "--set Kp=3"
[ "$(json_value "$tmp/p4.stats.json" model_hash)" != "$hash1" ] ||
    bad "a changed parameter keeps the hash"
# multirate: 801 rows, 881 sample hits (docs/cli.md), and --stats on standard error.
[ "$(json_value "$tmp/m0.stats.json" sample_hits)" = 881 ] || bad "multirate sample hits"
line=$("$limber" run "$d/multirate.xml" --stats -o "$tmp/m1.csv" 2>&1)
case $line in
"limber run: 8000 steps, 0 rejected, 32000 right-hand-side evaluations, 0 algebraic-loop solves (0.00 iterations mean, 0 max), 0 events, 881 sample hits, 801 output rows, "*" s wall time") ;;
*) bad "--stats line: $line" ;;
esac
# An algebraic loop (y = sin t - 0.5 y^3, as in test_loops.c) is counted: one Newton solve per
# evaluation, each of at least one iteration, the mean between 1 and the max.
cat >"$tmp/loop.xml" <<'EOF'
<diagram schema="1" name="cubic">
  <simulation stop_time="1" solver="rk4" step="0.01"/>
  <block name="src" type="Sine"/>
  <block name="sum" type="Sum"><param name="signs" value="+-"/></block>
  <block name="cube" type="Fcn"><param name="expr" value="0.5*u^3"/></block>
  <block name="acc" type="Integrator"/>
  <connect from="src.y" to="sum.u1"/>
  <connect from="sum.y" to="cube.u"/>
  <connect from="cube.y" to="sum.u2"/>
  <connect from="sum.y" to="acc.u"/>
</diagram>
EOF
"$limber" run "$tmp/loop.xml" -o "$tmp/loop.csv" || bad "loop.xml did not run"
solves=$(json_value "$tmp/loop.stats.json" loop_solves)
iters=$(json_value "$tmp/loop.stats.json" loop_iters)
max=$(json_value "$tmp/loop.stats.json" loop_iters_max)
mean=$(json_value "$tmp/loop.stats.json" loop_iters_mean)
rhs=$(json_value "$tmp/loop.stats.json" rhs_evals)
if ! awk -v s="$solves" -v i="$iters" -v m="$max" -v a="$mean" -v r="$rhs" \
    'BEGIN { exit !(s >= r && i >= s && m >= 1 && a >= 1 && a <= m && (a - i / s)^2 < 1e-20) }'; then
    bad "loop statistics: $solves solves, $iters iterations, mean $mean, max $max, $rhs rhs"
fi
# Strings are escaped: a quote and a backslash in the diagram's name.
mkdir -p "$tmp/we\"ird\\dir"
cp "$d/second_order.xml" "$tmp/we\"ird\\dir/so.xml"
"$limber" run "$tmp/we\"ird\\dir/so.xml" --stop-time 0.1 -o "$tmp/esc.csv" || bad "escaped path run"
grep -qF 'we\"ird\\dir/so.xml",' "$tmp/esc.stats.json" || bad "the diagram path is not escaped"
# A failed run writes its sidecar too, with the message and exit code 1.
"$limber" run "$src/tests/bad_run/blowup.xml" -o "$tmp/blow.csv" 2>/dev/null
[ "$(json_value "$tmp/blow.stats.json" exit_code)" = 1 ] || bad "failed run: sidecar exit_code"
json_value "$tmp/blow.stats.json" status | grep -q 'error: simulation failed' ||
    bad "failed run: sidecar status $(json_value "$tmp/blow.stats.json" status)"

# ---- trajectories and resuming ------------------------------------------------------------
# resume_check NAME DIAGRAM T SNAPSHOT-OPTIONS...: a run that stores snapshots, then a run that
# resumes at T, must give exactly the original rows from T on, and its first row is at T.
resume_check() {
    local name=$1 diagram=$2 at=$3 n
    shift 3
    "$limber" run "$diagram" -o "$tmp/$name.csv" --trajectory "$tmp/$name.lbt" "$@" ||
        bad "$name: the run storing snapshots failed"
    "$limber" run "$diagram" -o "$tmp/$name.r.csv" --resume "$tmp/$name.lbt" --at "$at" ||
        bad "$name: the resumed run failed"
    [ "$(head -n 1 "$tmp/$name.r.csv")" = "$(head -n 1 "$tmp/$name.csv")" ] ||
        bad "$name: the resumed CSV has another header"
    [ "$(sed -n 2p "$tmp/$name.r.csv" | cut -d, -f1)" = "$at" ] ||
        bad "$name: the resumed CSV starts at $(sed -n 2p "$tmp/$name.r.csv" | cut -d, -f1)"
    n=$(awk -F, -v t="$at" 'NR > 1 && $1 + 0 >= t - 1e-9' "$tmp/$name.csv" | wc -l)
    [ "$n" -gt 1 ] || bad "$name: no rows after $at"
    [ "$(($(wc -l <"$tmp/$name.r.csv") - 1))" -eq "$n" ] ||
        bad "$name: the resumed CSV has $(($(wc -l <"$tmp/$name.r.csv") - 1)) rows, not $n"
    if ! cmp -s <(tail -n "$n" "$tmp/$name.csv") <(tail -n +2 "$tmp/$name.r.csv"); then
        bad "$name: resuming at $at does not reproduce the original rows"
        diff <(tail -n "$n" "$tmp/$name.csv") <(tail -n +2 "$tmp/$name.r.csv") | head -n 6
    fi
    echo "$name: resumed at $at, $n rows identical"
}
resume_check pitch "$d/pitch_loop.xml" 10 --snapshot-every 1
resume_check pitch_at "$d/pitch_loop.xml" 7.5 --snapshot-at 2.5,7.5 --snapshot-at 12
resume_check multirate "$d/multirate.xml" 3 --snapshot-every 0.5 --snapshot-at 3.25
resume_check multirate_off "$d/multirate.xml" 3.25 --snapshot-every 0.5 --snapshot-at 3.25
[ "$(json_value "$tmp/pitch.stats.json" snapshots)" = 21 ] ||
    bad "snapshots every 1 s over 20 s: $(json_value "$tmp/pitch.stats.json" snapshots), not 21"
# The file starts with the magic and the endianness marker 0x01020304 (docs/trajectory.md).
[ "$(head -c 8 "$tmp/pitch.lbt")" = "LBTRAJ02" ] || bad "trajectory magic"
# A record cut short (a crash while writing) is ignored: the snapshots before it still load.
size=$(wc -c <"$tmp/pitch.lbt")
head -c $((size - 10)) "$tmp/pitch.lbt" >"$tmp/cut.lbt"
"$limber" run "$d/pitch_loop.xml" --resume "$tmp/cut.lbt" --at 19 -o "$tmp/cut.csv" ||
    bad "a truncated trajectory is refused"
expect 2 "limber run: '$tmp/cut.lbt' has no snapshot at t = 20; it has 20 snapshots, the first at t = 0, the last at t = 19" \
    "$d/pitch_loop.xml" --resume "$tmp/cut.lbt" --at 20
# A time not in the file, a short list in full, another model, not a trajectory.
expect 2 "limber run: '$tmp/pitch.lbt' has no snapshot at t = 10.5; it has 21 snapshots, the first at t = 0, the last at t = 20" \
    "$d/pitch_loop.xml" --resume "$tmp/pitch.lbt" --at 10.5
expect 2 "limber run: '$tmp/pitch_at.lbt' has no snapshot at t = 3; its 3 snapshots are at: t = 2.5, 7.5, 12" \
    "$d/pitch_loop.xml" --resume "$tmp/pitch_at.lbt" --at 3
expect 2 "$tmp/pitch.lbt: error: the trajectory was written for another model (hash ${hash1//\"/} by limber 0.1.0; this model has hash ${hash3//\"/})" \
    "$d/multirate.xml" --resume "$tmp/pitch.lbt" --at 10 -o "$tmp/none.csv"
expect 2 "$d/pitch_loop.xml: error: bad trajectory file: not a limber trajectory" \
    "$d/multirate.xml" --resume "$d/pitch_loop.xml" --at 10
[ ! -e "$tmp/none.csv" ] || bad "a refused resume left a CSV"
# A failing run keeps a valid trajectory of the snapshots it stored.
"$limber" run "$src/tests/bad_run/blowup.xml" -o "$tmp/b.csv" --trajectory "$tmp/b.lbt" \
    --snapshot-every 0.25 2>/dev/null
[ $? = 1 ] || bad "blowup.xml with a trajectory: exit code"
"$limber" run "$src/tests/bad_run/blowup.xml" -o "$tmp/b2.csv" --resume "$tmp/b.lbt" --at 0.5 \
    2>/dev/null
[ "$(sed -n 2p "$tmp/b2.csv" | cut -d, -f1)" = 0.5 ] ||
    bad "resuming a failed run's trajectory at 0.5: $(sed -n 2p "$tmp/b2.csv")"
# A trajectory that cannot grow (a 4 KiB file-size limit stands in for a full disk) stops the run
# with exit 1 and the reason; the snapshots written before stay readable. A pitch_loop record is
# 204 bytes after a 286-byte header (docs/trajectory.md), so 18 fit in 4096 bytes.
msg=$(trap '' XFSZ; ulimit -f 4; "$limber" run "$d/pitch_loop.xml" -o /dev/null \
    --trajectory "$tmp/small.lbt" --snapshot-every 1 2>&1; echo "rc=$?")
[ "$msg" = "$tmp/small.lbt: error: cannot write a snapshot: File too large
rc=1" ] || bad "a trajectory write failure: $msg"
expect 2 "limber run: '$tmp/small.lbt' has no snapshot at t = 19; it has 18 snapshots, the first at t = 0, the last at t = 17" \
    "$d/pitch_loop.xml" --resume "$tmp/small.lbt" --at 19
# Options the engine refuses before the run starts leave no file behind.
expect 2 "$d/pitch_loop.xml:8:3: error: snapshot time 30 is outside the run [0, 20]" \
    "$d/pitch_loop.xml" -o "$tmp/late.csv" --trajectory "$tmp/late.lbt" --snapshot-at 30
[ ! -e "$tmp/late.csv" ] && [ ! -e "$tmp/late.lbt" ] && [ ! -e "$tmp/late.stats.json" ] ||
    bad "a refused snapshot time left files behind"

# ---- zero crossings -----------------------------------------------------------------------
"$limber" run "$d/deadzone_saturation.xml" --solver dopri5 -o "$tmp/zc_on.csv" \
    --zero-crossings on || bad "--zero-crossings on"
"$limber" run "$d/deadzone_saturation.xml" --solver dopri5 -o "$tmp/zc_off.csv" \
    --zero-crossings off || bad "--zero-crossings off"
[ "$(json_value "$tmp/zc_on.stats.json" zero_crossings)" = '"on"' ] || bad "sidecar zero_crossings"
[ "$(json_value "$tmp/zc_off.stats.json" events)" = 0 ] || bad "events counted with detection off"
[ "$(json_value "$tmp/zc_on.stats.json" events)" -gt 0 ] ||
    bad "no events located in deadzone_saturation.xml with detection on"

# ---- write failures and usage errors ------------------------------------------------------
if [ -w /dev/full ]; then
    expect 1 "limber run: cannot write '/dev/full': No space left on device" \
        "$d/pitch_loop.xml" -o /dev/full
fi
expect 2 "limber run: cannot write '$tmp/no/such/dir.csv': No such file or directory" \
    "$d/pitch_loop.xml" -o "$tmp/no/such/dir.csv"
expect 2 "limber run: unknown option '--bogus'" "$d/pitch_loop.xml" --bogus
expect 2 "limber run: option '--snapshot' is ambiguous: --snapshot-every or --snapshot-at?" \
    "$d/pitch_loop.xml" --snapshot 1
expect 2 "limber run: --trajectory needs --snapshot-every or --snapshot-at" \
    "$d/pitch_loop.xml" --trajectory "$tmp/x.lbt"
expect 2 "limber run: --snapshot-every and --snapshot-at need --trajectory FILE" \
    "$d/pitch_loop.xml" --snapshot-every 1
expect 2 "limber run: --snapshot-every needs a positive interval, got '0'" \
    "$d/pitch_loop.xml" --trajectory "$tmp/x.lbt" --snapshot-every 0
expect 2 "limber run: --snapshot-every needs a number, got 'often'" \
    "$d/pitch_loop.xml" --trajectory "$tmp/x.lbt" --snapshot-every often
expect 2 "limber run: --snapshot-at needs times separated by commas (T1,T2,...), got '1,,2'" \
    "$d/pitch_loop.xml" --trajectory "$tmp/x.lbt" --snapshot-at 1,,2
expect 2 "limber run: --snapshot-at needs times separated by commas (T1,T2,...), got '1,x'" \
    "$d/pitch_loop.xml" --trajectory "$tmp/x.lbt" --snapshot-at 1,x
expect 2 "limber run: --resume needs --at T, the time of the snapshot to start from" \
    "$d/pitch_loop.xml" --resume "$tmp/pitch.lbt"
expect 2 "limber run: --at needs --resume FILE" "$d/pitch_loop.xml" --at 3
expect 2 "limber run: --at needs a number, got '3s'" \
    "$d/pitch_loop.xml" --resume "$tmp/pitch.lbt" --at 3s
expect 2 "limber run: --at needs a value" "$d/pitch_loop.xml" --resume "$tmp/pitch.lbt" --at
expect 2 "limber run: --zero-crossings needs 'on' or 'off', got 'yes'" \
    "$d/pitch_loop.xml" --zero-crossings yes
expect 2 "limber run: --stop-time needs a number, got 'soon'" "$d/pitch_loop.xml" --stop-time soon
expect 2 "limber run: --set needs NAME=EXPR, got 'Kp'" "$d/pitch_loop.xml" --set Kp
expect 2 "limber run: more than one diagram file ('$d/pitch_loop.xml' and 'x.xml')" \
    "$d/pitch_loop.xml" x.xml
[ ! -e "$tmp/x.lbt" ] || bad "a usage error left a trajectory file"

# ---- option conventions (tools/opts.h): --opt=value, prefixes, suggestions, "--" ------------
expect 2 "limber run: unknown option '--stpo-time'; did you mean '--stop-time'?" \
    "$d/pitch_loop.xml" --stpo-time 2
expect 2 "limber run: --stats takes no value" "$d/pitch_loop.xml" --stats=yes
expect 2 "limber run: unknown option '-x'" "$d/pitch_loop.xml" -x
expect 2 "limber run: no diagram file given" --stop-time 1
expect 2 "limber run: --stop-time needs a number, got 'soon'" "$d/pitch_loop.xml" --stop-time=soon
"$limber" run "$d/pitch_loop.xml" --stop-time 2 -o "$tmp/sep.csv" || bad "--stop-time 2"
"$limber" run --stop-time=2 --output="$tmp/eq.csv" "$d/pitch_loop.xml" || bad "--stop-time=2"
"$limber" run --stop-t 2 -o"$tmp/pre.csv" -- "$d/pitch_loop.xml" || bad "--stop-t 2 (a prefix)"
cmp -s "$tmp/sep.csv" "$tmp/eq.csv" || bad "--opt=value differs from --opt value"
cmp -s "$tmp/sep.csv" "$tmp/pre.csv" || bad "a unique prefix differs from the whole name"
[ "$(tail -n 1 "$tmp/sep.csv" | cut -d, -f1)" = 2 ] || bad "--stop-time 2 did not stop at 2"
"$limber" run --help | grep -q '^  --stop-time T         simulation stop time$' ||
    bad "--help lacks the --stop-time line"

[ "$fail" = 0 ] && echo "cli_run: all checks passed"
exit $fail
