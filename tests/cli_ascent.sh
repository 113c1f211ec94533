#!/usr/bin/env bash
# The ascent demo (examples/ascent/demo.sh, docs/ascent.md), run whole with its pictures:
# exit 0; the rigid vehicle's margins positive in roll, pitch and yaw at every one of the 16
# instants (phase margin and upper gain margin > 0, lower gain margin < 0) and the closed
# loops, rigid and flexible, stable at every instant; max-q where the run's own qbar peaks, one
# of the instants, and its snapshot in the trajectory the same state as the run (a run resumed
# there reproduces the stored run's rows to the last bit); 16 models per lin.json; the PNGs
# and the page written; usage errors exit 2.
# The numbers against independent references: tests/ref_ascent.py.
set -u
limber=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
demo=$src/examples/ascent/demo.sh
# The demo draws (limber plot, lti --plot): under LeakSanitizer the graphics libraries' caches
# are suppressed as in cli_plot.sh.
export LSAN_OPTIONS="suppressions=$src/tests/lsan-graphics.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
out=$tmp/demo

t0=$(date +%s.%N)
bash "$demo" "$limber" "$out" >"$tmp/demo.out" 2>"$tmp/demo.err"
rc=$?
t1=$(date +%s.%N)
if [ $rc -ne 0 ]; then
    echo "FAIL: demo.sh exited $rc"
    cat "$tmp/demo.out" "$tmp/demo.err"
    exit 1
fi
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "demo.sh: %.1f s\n", b - a }'

# margins.csv column NAME at every instant, one per line
col() {
    awk -F, -v want="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == want) c = i; next }
        { print $1, $c }' "$1"
}

# The rigid vehicle's margins, every channel, every instant: phase margin and upper gain
# margin positive, lower gain margin negative (or none: -inf).
for ch in roll pitch yaw; do
    m=$out/rigid_${ch}_margins.csv
    n=$(($(wc -l <"$m") - 1))
    [ "$n" = 16 ] || { echo "FAIL: rigid_${ch}_margins.csv has $n instants, not 16"; fail=1; }
    bad=$(paste -d' ' <(col "$m" pm_deg) <(col "$m" gm_up_db | cut -d' ' -f2) \
                      <(col "$m" gm_low_db | cut -d' ' -f2) |
          awk '!($2 > 0 && $3 > 0 && ($4 < 0 || $4 == "-inf")) { print }')
    if [ -n "$bad" ]; then
        echo "FAIL: the rigid vehicle's $ch margins are not all positive (t pm gm_up gm_low):"
        echo "$bad"
        fail=1
    fi
done
# The closed loops (all channels closed), rigid and flexible: no pole right of 1e-6 at any of
# the 16 instants (lti poles: t,re1,im1,...).
for v in rigid flex; do
    bad=$(awk -F, 'NR > 1 { for (i = 2; i <= NF; i += 2) if ($i + 0 > 1e-6) { print $1; next } }' \
        "$out/${v}_closed_poles.csv")
    n=$(($(wc -l <"$out/${v}_closed_poles.csv") - 1))
    [ -z "$bad" ] && [ "$n" = 16 ] ||
        { echo "FAIL: the $v closed loop: $n instants, unstable at: $bad"; fail=1; }
    for f in "$v.lin.json" "${v}_closed.lin.json"; do
        n=$(grep -c '"t":' "$out/$f")
        [ "$n" = 16 ] || { echo "FAIL: $f holds $n models, not 16"; fail=1; }
    done
done

# Max-q from the CSV, here; the demo's instant; a resumed run from its snapshot.
tq=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "qbar") q = i; next }
    NR == 2 || $q > b { b = $q; t = $1 } END { print t }' "$out/flex.csv")
[ "$tq" = "$(cat "$out/maxq.txt")" ] || { echo "FAIL: max-q at $tq, demo says $(cat "$out/maxq.txt")"; fail=1; }
case ",$(cat "$out/instants.txt")," in
*",$tq,"*) ;;
*) echo "FAIL: max-q $tq is not among the instants $(cat "$out/instants.txt")"; fail=1 ;;
esac
grep -q "max-q: .* at t = $tq s" "$tmp/demo.out" || { echo "FAIL: the demo does not report max-q at $tq"; fail=1; }
stop=$(awk -v t="$tq" 'BEGIN { print t + 10 }')
"$limber" run "$out/flex.xml" -q --log vehicle.pos=pos --log vehicle.quat=quat \
    --log vehicle.beam_pitch.w=w --log vehicle.beam_yaw.w=v \
    --resume "$out/flex.lbt" --at "$tq" --stop-time "$stop" -o "$tmp/resumed.csv" 2>"$tmp/err" ||
    { echo "FAIL: resume at max-q: $(cat "$tmp/err")"; fail=1; }
# The rows from max-q to 10 s later: the resumed run's against the stored run's.
awk -F, -v tq="$tq" -v stop="$stop" 'NR > 1 && $1 >= tq && $1 <= stop' "$out/flex.csv" >"$tmp/stored.rows"
tail -n +2 "$tmp/resumed.csv" >"$tmp/resumed.rows"
if [ "$(wc -l <"$tmp/stored.rows")" -lt 10 ] || ! cmp -s "$tmp/stored.rows" "$tmp/resumed.rows"; then
    echo "FAIL: the run resumed at max-q differs from the stored run"
    diff "$tmp/stored.rows" "$tmp/resumed.rows" | head -4
    fail=1
fi

for f in ascent_run ascent_flex_closed_poles ascent_{rigid,flex}_{pitch,yaw}_{margins,bode}; do
    if [ "$(head -c 8 "$out/$f.png" | od -An -tx1 | tr -d ' \n')" != 89504e470d0a1a0a ] ||
       [ "$(wc -c <"$out/$f.png")" -lt 10000 ]; then
        echo "FAIL: $f.png is not a PNG of a chart"
        fail=1
    fi
done
# The flight page: three.js inlined, a frame per row of the run (301), the path, the bending
# and the slosh.
frames=$(grep -o '"t":\[[^]]*\]' "$out/ascent.html" | head -1 | tr -cd , | wc -c)
if ! grep -q 'THREE' "$out/ascent.html" || [ "$frames" != 300 ] ||
   ! grep -q '"pos":\[' "$out/ascent.html" || ! grep -q '"w":\[' "$out/ascent.html" ||
   ! grep -q '"slosh":\[' "$out/ascent.html"; then
    echo "FAIL: ascent.html is not the flight page of the run ($((frames + 1)) frames)"
    fail=1
fi

# Usage
bash "$demo" >/dev/null 2>&1
[ $? = 2 ] || { echo "FAIL: demo.sh without arguments did not exit 2"; fail=1; }
bash "$demo" "$tmp/no-such-limber" "$tmp/x" >/dev/null 2>&1
[ $? = 2 ] || { echo "FAIL: demo.sh with a missing limber did not exit 2"; fail=1; }
bash "$demo" "$limber" "$tmp/x" --pictures >/dev/null 2>&1
[ $? = 2 ] || { echo "FAIL: demo.sh with an unknown option did not exit 2"; fail=1; }

[ $fail = 0 ] && echo "cli_ascent: ok"
exit $fail
