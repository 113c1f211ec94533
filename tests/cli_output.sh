#!/bin/bash
# The CSV writer (tools/csv.c): rows are buffered and written whole, so a run that is interrupted
# (SIGINT, SIGTERM) or fails midway leaves complete rows only; rows waiting in the buffer are
# written when the signal comes and on the time budget (1 s); a write that fails is a clear
# error with exit code 1. Run as: bash cli_output.sh LIMBER SRC-DIR
limber=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
checks=0
bad() {
    echo "FAIL: $*"
    fails=$((fails + 1))
}
# Background jobs of a script ignore SIGINT unless job control is on (and the writer leaves an
# ignored signal ignored, as nohup wants).
set -m

# A second-order section driven by a sine: a run as long as we like, two logged signals.
cat >"$tmp/long.xml" <<'XML'
<diagram schema="1" name="long">
  <block name="src" type="Sine"/>
  <block name="tf" type="TransferFcn"><param name="num" value="1"/>
    <param name="den" value="[1 0.4 1]"/></block>
  <connect from="src.y" to="tf.u"/>
  <log signal="src.y" name="u"/><log signal="tf.y" name="y"/>
</diagram>
XML

# Every line after the header has exactly 3 numeric fields, and the file ends with a newline.
complete_rows() {
    local f=$1
    [ -s "$f" ] || return 1
    [ "$(head -n 1 "$f")" = "time,u,y" ] || return 1
    [ "$(tail -c 1 "$f" | od -An -c | tr -d ' ')" = '\n' ] || return 1
    awk -F, 'NR > 1 && (NF != 3 || $0 !~ /^[-0-9.e+]+,[-0-9.e+]+,[-0-9.e+]+$/) { exit 1 }' "$f"
}
rows() { echo $(($(wc -l <"$1") - 1)); }

# 1. SIGINT during a run whose rows come slowly (one per 10^4 steps): after 0.8 s nothing has
#    been written by the budgets (64 KiB, 1 s), so the rows in the file are the handler's.
checks=$((checks + 1))
"$limber" run "$tmp/long.xml" --solver rk4 --step 1e-6 --output-step 1e-2 --stop-time 1e6 \
    -o "$tmp/int.csv" 2>"$tmp/int.err" &
pid=$!
sleep 0.8
kill -INT "$pid"
wait "$pid"
rc=$?
[ "$rc" = 130 ] || bad "SIGINT: exit status $rc, expected 130 (killed by SIGINT)"
complete_rows "$tmp/int.csv" || bad "SIGINT: the CSV has an incomplete row: $(tail -c 200 "$tmp/int.csv")"
[ "$(rows "$tmp/int.csv")" -ge 1 ] || bad "SIGINT: the buffered rows were not written"
echo "SIGINT after 0.8 s: $(rows "$tmp/int.csv") complete rows"

# 2. SIGTERM during a run writing one row per step: many buffer writes, then the handler's.
checks=$((checks + 1))
"$limber" run "$tmp/long.xml" --solver rk4 --step 1e-5 --output-step 1e-5 --stop-time 1e4 \
    -o "$tmp/term.csv" 2>"$tmp/term.err" &
pid=$!
sleep 1.5
kill -TERM "$pid"
wait "$pid"
rc=$?
[ "$rc" = 143 ] || bad "SIGTERM: exit status $rc, expected 143 (killed by SIGTERM)"
complete_rows "$tmp/term.csv" || bad "SIGTERM: the CSV has an incomplete row: $(tail -c 200 "$tmp/term.csv")"
[ "$(rows "$tmp/term.csv")" -ge 1000 ] || bad "SIGTERM: only $(rows "$tmp/term.csv") rows"
# The rows are the run's, in order, with nothing repeated: times strictly increasing.
awk -F, 'NR > 2 && !($1 + 0 > prev) { exit 1 } NR > 1 { prev = $1 + 0 }' "$tmp/term.csv" ||
    bad "SIGTERM: the times do not increase row by row"
echo "SIGTERM after 1.5 s: $(rows "$tmp/term.csv") complete rows"

# 3. The time budget: a slow run shows its rows within about a second, without a signal.
checks=$((checks + 1))
"$limber" run "$tmp/long.xml" --solver rk4 --step 1e-6 --output-step 1e-2 --stop-time 1e6 \
    -o "$tmp/slow.csv" 2>/dev/null &
pid=$!
n=0
for _ in $(seq 1 40); do
    sleep 0.25
    n=$(($(wc -l <"$tmp/slow.csv" 2>/dev/null || echo 0)))
    [ "$n" -ge 2 ] && break
done
[ "$n" -ge 2 ] || bad "time budget: no row written within 10 s of a slow run"
complete_rows "$tmp/slow.csv" || bad "time budget: incomplete rows while running"
kill -TERM "$pid"
wait "$pid"

# 4. A run that fails midway (the solver gives up) leaves complete rows and exits with 1.
checks=$((checks + 1))
"$limber" run "$src/tests/bad_run/blowup.xml" -o "$tmp/blow.csv" 2>"$tmp/blow.err"
rc=$?
[ "$rc" = 1 ] || bad "blowup: exit code $rc, expected 1"
[ "$(tail -c 1 "$tmp/blow.csv" | od -An -c | tr -d ' ')" = '\n' ] ||
    bad "blowup: the CSV does not end with a complete row"
awk -F, 'NR == 1 { n = NF } NF != n { exit 1 }' "$tmp/blow.csv" || bad "blowup: a row is incomplete"
[ "$(rows "$tmp/blow.csv")" -ge 1 ] || bad "blowup: no rows before the failure"

# 5. A write that fails: a clear error, exit code 1, for -o and for the standard output.
if [ -w /dev/full ]; then
    checks=$((checks + 2))
    "$limber" run "$tmp/long.xml" --stop-time 1 -o /dev/full 2>"$tmp/full.err"
    rc=$?
    [ "$rc" = 1 ] || bad "/dev/full: exit code $rc, expected 1"
    grep -qx "limber run: cannot write '/dev/full': No space left on device" "$tmp/full.err" ||
        bad "/dev/full: message $(cat "$tmp/full.err")"
    "$limber" run "$tmp/long.xml" --stop-time 1 >/dev/full 2>"$tmp/full1.err"
    rc=$?
    [ "$rc" = 1 ] || bad "stdout on /dev/full: exit code $rc, expected 1"
    grep -qx "limber run: cannot write the standard output: No space left on device" \
        "$tmp/full1.err" || bad "stdout on /dev/full: message $(cat "$tmp/full1.err")"
fi

# 6. limber mc: SIGINT while two threads write their runs' CSVs; every CSV left is complete.
checks=$((checks + 1))
"$limber" mc "$tmp/long.xml" --runs 4 --jobs 2 --per-run -o "$tmp/mc" --solver rk4 --step 1e-5 \
    --output-step 1e-5 --stop-time 1e4 2>/dev/null &
pid=$!
sleep 1.5
kill -INT "$pid"
wait "$pid"
rc=$?
[ "$rc" = 130 ] || bad "mc SIGINT: exit status $rc, expected 130"
n=0
for f in "$tmp"/mc/run_*.csv; do
    [ -e "$f" ] || continue
    n=$((n + 1))
    complete_rows "$f" || bad "mc SIGINT: $(basename "$f") has an incomplete row"
done
[ "$n" -ge 1 ] || bad "mc SIGINT: no run CSV left"
echo "mc SIGINT after 1.5 s: $n run CSVs, all complete"

echo "$((checks - fails)) passed, $fails failed"
[ "$fails" = 0 ]
