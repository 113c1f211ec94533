#!/usr/bin/env bash
# limber mc and limber mc-merge (docs/montecarlo.md): run i gives the same files whichever shard
# or job count runs it, merged shard summaries equal the one-machine summary number for number,
# the sampled statistics agree with their distributions, bad input exits with 2, and failed runs
# are recorded and counted. Only POSIX tools (awk, cmp, grep, sed).
# Run by ctest as: bash cli_mc.sh path-to-limber source-dir (in the build's tests folder).
set -u
limber=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
fail=0

bad() {
    echo "FAIL: $*"
    fail=1
}

# expect RC MESSAGE ARGS...: limber ARGS exits with RC and the first line on stderr is MESSAGE.
expect() {
    local want_rc=$1 want_msg=$2 got_rc got_msg
    shift 2
    got_msg=$("$limber" "$@" 2>&1 >/dev/null)
    got_rc=$?
    got_msg=$(printf '%s\n' "$got_msg" | head -n 1)
    if [ "$got_rc" != "$want_rc" ] || [ "$got_msg" != "$want_msg" ]; then
        bad "limber $*"
        echo "  expected (exit $want_rc): $want_msg"
        echo "  got      (exit $got_rc): $got_msg"
    fi
}

# json_value FILE KEY: the text after "KEY": on its line, without a trailing comma.
json_value() {
    sed -n "s/^ *\"$2\": \(.*\)$/\1/p" "$1" | sed 's/,$//' | head -n 1
}

# Two noise channels (seeded by the run), through a varied gain, into integrators starting at a
# varied x0.
cat >det.xml <<'EOF'
<diagram schema="1" name="mc_det">
  <parameters><param name="K" value="1"/><param name="x0" value="0"/></parameters>
  <simulation stop_time="1" solver="rk4" step="0.05" output_step="0.25"/>
  <block name="n" type="BandLimitedWhiteNoise">
    <param name="sample_time" value="0.1"/><param name="width" value="2"/>
  </block>
  <block name="g" type="Gain"><param name="K" value="K"/></block>
  <block name="x" type="Integrator"><param name="x0" value="x0"/></block>
  <connect from="n.y" to="g.u"/>
  <connect from="g.y" to="x.u"/>
  <log signal="g.y" name="u"/>
  <log signal="x.y" name="x"/>
</diagram>
EOF
cat >gain.xml <<'EOF'
<diagram schema="1" name="mc_gain">
  <parameters><param name="K" value="2"/></parameters>
  <simulation stop_time="1" solver="rk4" step="0.5"/>
  <block name="c" type="Constant"/>
  <block name="g" type="Gain"><param name="K" value="K"/></block>
  <connect from="c.y" to="g.u"/>
  <log signal="g.y" name="y"/>
</diagram>
EOF
# x' = x^2 escapes to infinity at t = 1 / x0: x0 = 4 fails before the stop time 0.5.
cat >blow.xml <<'EOF'
<diagram schema="1" name="mc_blow">
  <parameters><param name="x0" value="1"/></parameters>
  <simulation stop_time="0.5" solver="rk4" step="0.01" output_step="0.1"/>
  <block name="x" type="Integrator"><param name="x0" value="x0"/></block>
  <block name="sq" type="Fcn"><param name="expr" value="u^2"/></block>
  <connect from="x.y" to="sq.u"/>
  <connect from="sq.y" to="x.u"/>
  <log signal="x.y" name="x"/>
</diagram>
EOF

# ---- determinism: run 3 of an 8-run campaign, wherever it runs ------------------------------
campaign=(mc det.xml --runs 8 --seed 7 --vary 'K=normal(1,0.2)' --vary 'x0=uniform(-1,1)'
    --stats-at 0.5,1 --per-run --metric 'peak=max_abs(x[1])' --envelope 'x[2]' --percentiles 25,75)
"$limber" "${campaign[@]}" -o one 2>/dev/null || bad "the 8-run campaign failed"
"$limber" "${campaign[@]}" -o alone --shard 3/8 2>/dev/null || bad "--shard 3/8 failed"
"$limber" "${campaign[@]}" -o jobs --jobs 2 2>/dev/null || bad "--jobs 2 failed"
"$limber" "${campaign[@]}" -o split --shard 0/2 2>/dev/null || bad "--shard 0/2 failed"
"$limber" "${campaign[@]}" -o split --shard 1/2 --jobs 3 2>/dev/null || bad "--shard 1/2 failed"
for d in alone jobs split; do
    for f in run_3.csv run_3.json; do
        cmp -s "one/$f" "$d/$f" || bad "$d/$f differs from the one-machine campaign's"
    done
done
[ "$(ls alone | tr "\n" " ")" = "envelope_3of8.csv journal_3of8.txt metrics_3of8.csv metrics_3of8.json run_3.csv run_3.json runs_3of8.csv summary_3of8.csv " ] ||
    bad "--shard 3/8 wrote $(ls alone | tr '\n' ' ')"
[ "$(ls split | grep -c '^run_.*\.csv$')" = 8 ] || bad "the 2-shard split did not write 8 runs"
# The runs really differ (noise seed S + i, parameters drawn per run), and run 3's seed is 7 + 3.
cmp -s one/run_2.csv one/run_3.csv && bad "runs 2 and 3 gave the same CSV"
[ "$(json_value one/run_3.json seed)" = 10 ] || bad "run 3's seed: $(json_value one/run_3.json seed)"
[ "$(json_value one/run_3.json status)" = '"ok"' ] || bad "run 3's status"
# The drawn x0 is the integrator's initial value: the CSV's first x[1] (column 4).
x0=$(grep '"params"' one/run_3.json | sed -n 's/.*"x0": \([^,}]*\).*/\1/p')
# (the same double: the CSV prints its shortest text, the JSON %.17g)
awk -v a="$(sed -n 2p one/run_3.csv | cut -d, -f4)" -v b="$x0" 'BEGIN { exit !(a + 0 == b + 0) }' ||
    bad "run 3's x(0) is not its drawn x0 ($x0): $(sed -n 2p one/run_3.csv)"
awk -v x="$x0" 'BEGIN { exit !(x >= -1 && x <= 1) }' || bad "x0 = $x0 is outside uniform(-1,1)"

# ---- merging shards gives the one-machine summary, number for number -------------------------
"$limber" mc-merge split 2>/dev/null || bad "mc-merge of the 2-shard split failed"
"$limber" "${campaign[@]}" -o three --shard 0/3 2>/dev/null &&
    "$limber" "${campaign[@]}" -o three --shard 1/3 2>/dev/null &&
    "$limber" "${campaign[@]}" -o three --shard 2/3 2>/dev/null || bad "the 3-shard split failed"
"$limber" mc-merge three 2>/dev/null || bad "mc-merge of the 3-shard split failed"
[ "$(wc -l <one/summary_0of1.csv)" = 9 ] || bad "the summary has not 4 columns x 2 instants"
# The merged summary is the one-machine summary byte for byte: every statistic is a function of
# the exact sums, and the sums are written as their canonical partials. The per-run tables
# merge into the one-machine table too.
for m in split three; do
    cmp -s one/summary_0of1.csv "$m/summary.csv" ||
        bad "mc-merge $m: the merged summary differs from the one-machine summary"
    cmp -s one/runs_0of1.csv "$m/runs.csv" ||
        bad "mc-merge $m: the merged runs table differs from the one-machine table"
    # The metrics and envelopes, rebuilt from the shards' journals: their percentiles are
    # order statistics of every run's value, the same whatever the split.
    for f in metrics.csv metrics.json envelope.csv; do
        cmp -s "one/${f%.*}_0of1.${f#*.}" "$m/$f" ||
            bad "mc-merge $m: the merged $f differs from the one-machine campaign's"
    done
done
# The table: one row per run, by run, with the drawn values as run_<i>.json has them.
[ "$(head -n 1 one/runs_0of1.csv)" = "run,exit_code,K,x0,peak,status" ] ||
    bad "runs table header: $(head -n 1 one/runs_0of1.csv)"
[ "$(cut -d, -f1 one/runs_0of1.csv | tr '\n' ' ')" = "run 0 1 2 3 4 5 6 7 " ] ||
    bad "runs table rows: $(cut -d, -f1 one/runs_0of1.csv | tr '\n' ' ')"
[ "$(sed -n 5p one/runs_0of1.csv | cut -d, -f4)" = "$x0" ] ||
    bad "runs table: run 3's x0 is $(sed -n 5p one/runs_0of1.csv | cut -d, -f4), its JSON says $x0"
grep -q '^u\[1\],0.5,8,' one/summary_0of1.csv || bad "no u[1] row at t = 0.5 with 8 runs"
# The summary's mean and std of x[2] at t = 1 match the run CSVs (awk, two-pass formula).
want=$(for i in 0 1 2 3 4 5 6 7; do tail -n 1 "one/run_$i.csv" | cut -d, -f5; done |
    awk '{ v[NR] = $1; s += $1 } END { m = s / NR; for (i = 1; i <= NR; i++) q += (v[i] - m) ^ 2
          printf "%.12g %.12g", m, sqrt(q / (NR - 1)) }')
got=$(awk -F, '$1 == "x[2]" && $2 == 1 { printf "%.12g %.12g", $4, $5 }' one/summary_0of1.csv)
[ "$got" = "$want" ] || bad "x[2] at t = 1: summary says mean, std = $got; the CSVs give $want"

# ---- statistics: K ~ normal(2, 0.5) through a Gain of a Constant 1, 200 runs ----------------
"$limber" mc gain.xml --runs 200 --vary 'K=normal(2, 0.5)' -o normal --jobs 2 2>/dev/null ||
    bad "the normal campaign failed"
# mean within 4 sigma / sqrt(N) of 2, std within 15 % of 0.5, 200 runs counted.
awk -F, 'NR == 2 { se = 0.5 / sqrt(200)
         if ($3 != 200 || ($4 - 2) ^ 2 > (4 * se) ^ 2 || ($5 - 0.5) ^ 2 > (0.15 * 0.5) ^ 2) exit 1
         found = 1 } END { exit !found }' normal/summary_0of1.csv ||
    bad "normal(2, 0.5): $(sed -n 2p normal/summary_0of1.csv | cut -d, -f1-7)"
# uniform(1,3): mean 2 and std 2 / sqrt(12) (closed form); min and max inside [1, 3].
"$limber" mc gain.xml --runs 200 --vary 'K=uniform(1,3)' -o uniform 2>/dev/null ||
    bad "the uniform campaign failed"
awk -F, 'NR == 2 { sd = 2 / sqrt(12); se = sd / sqrt(200)
         if (($4 - 2) ^ 2 > (4 * se) ^ 2 || ($5 - sd) ^ 2 > (0.15 * sd) ^ 2 || $6 < 1 || $7 > 3)
             exit 1
         found = 1 } END { exit !found }' uniform/summary_0of1.csv ||
    bad "uniform(1,3): $(sed -n 2p uniform/summary_0of1.csv | cut -d, -f1-7)"
# list(1,2,3) cycles with the run number: runs 0..5 take 1 2 3 1 2 3.
"$limber" mc gain.xml --runs 6 --vary 'K=list(1, 2, 3)' -o list --per-run 2>/dev/null ||
    bad "the list campaign failed"
got=$(for i in 0 1 2 3 4 5; do grep '"params"' "list/run_$i.json" | sed -n 's/.*"K": \([^,}]*\).*/\1/p'; done |
    tr '\n' ' ')
[ "$got" = "1 2 3 1 2 3 " ] || bad "list(1,2,3) gave $got"
[ "$(sed -n 2p list/summary_0of1.csv | cut -d, -f1-7)" = "y,1,6,2,0.89442719099991586,1,3" ] ||
    bad "list summary: $(sed -n 2p list/summary_0of1.csv | cut -d, -f1-7)"

# ---- failed runs: recorded, counted, and the others go on --------------------------------------
msg=$("$limber" mc blow.xml --runs 8 --vary 'x0=list(1,4,1,1)' --jobs 2 -o blow --per-run 2>&1 >/dev/null)
rc=$?
[ "$rc" = 1 ] || bad "a campaign with failed runs exits with $rc, not 1"
echo "$msg" | grep -q '^limber mc: shard 0/1: 8 runs, 6 ok, 2 failed, 8 compiled systems; summary in blow/summary_0of1.csv$' ||
    bad "failed runs not counted: $msg"
echo "$msg" | grep -q "^limber mc: run 5: blow.xml:.*diverges" || bad "run 5's failure not shown"
[ "$(json_value blow/run_1.json exit_code)" = 1 ] || bad "run 1's exit code"
json_value blow/run_1.json status | grep -q 'is inf (the model diverges)' || bad "run 1's status"
[ "$(json_value blow/run_2.json status)" = '"ok"' ] || bad "run 2 should have succeeded"
[ -s blow/run_1.csv ] || bad "the failed run left no CSV prefix"
grep -q '^1,1,4,blow.xml:.*is inf (the model diverges)$' blow/runs_0of1.csv ||
    bad "run 1's failure is not in the runs table: $(sed -n 3p blow/runs_0of1.csv)"
[ "$(grep -c ',0,1,ok$' blow/runs_0of1.csv)" = 6 ] || bad "the runs table lacks the 6 good runs"
[ "$(sed -n 2p blow/summary_0of1.csv | cut -d, -f1-3)" = "x,0.5,6" ] ||
    bad "the summary does not count the 6 successful runs: $(sed -n 2p blow/summary_0of1.csv)"
# Merged from 2 shards, the failed runs are in the metrics' counts as on one machine.
bm=(mc blow.xml --runs 8 --vary 'x0=list(1,4,1,1)' --metric 'top=max(x)' --envelope x -q)
"$limber" "${bm[@]}" -o bm1 2>/dev/null
"$limber" "${bm[@]}" -o bm2 --shard 0/2 2>/dev/null
"$limber" "${bm[@]}" -o bm2 --shard 1/2 2>/dev/null
"$limber" mc-merge bm2 2>/dev/null || bad "mc-merge of the failing campaign failed"
for f in metrics.csv metrics.json envelope.csv runs.csv; do
    cmp -s "bm1/${f%.*}_0of1.${f#*.}" "bm2/$f" || bad "mc-merge with failed runs: $f differs"
done
grep -q '"ok": 6,' bm2/metrics.json && grep -q '"failed": 2,' bm2/metrics.json ||
    bad "the merged metrics.json does not count 6 ok and 2 failed runs"
# A shard without its journal, or with a line cut short, is said; the summary is still merged.
cp -r bm2 bmj
rm bmj/journal_1of2.txt
got=$("$limber" mc-merge bmj 2>&1 >/dev/null)
rc=$?
[ "$rc" = 1 ] && [ "$(echo "$got" | tail -n 1)" = "limber mc-merge: the metrics and envelopes are not merged: 'bmj/journal_1of2.txt' is missing (a shard run under mpirun keeps no journal)" ] ||
    bad "mc-merge without a journal (exit $rc): $got"
[ -s bmj/summary.csv ] || bad "mc-merge without a journal merged no summary"
printf 'R 9 0' >>bm2/journal_0of2.txt
got=$("$limber" mc-merge bm2 2>&1 >/dev/null)
rc=$?
[ "$rc" = 2 ] && [ "$(echo "$got" | tail -n 1)" = "limber mc-merge: bm2/journal_0of2.txt:$(wc -l <bm2/journal_0of2.txt | awk '{ print $1 + 1 }'): the journal's last line is cut short (the shard was interrupted: complete it with --resume)" ] ||
    bad "mc-merge of a cut journal (exit $rc): $got"
# A --stats-at instant past the end fails every run (exit 1); a solver the engine refuses
# before any run begins is bad input (exit 2).
expect 1 "limber mc: run 0: the --stats-at time 5 is outside the run's output rows (the last at t = 1)" \
    mc gain.xml --runs 2 --stats-at 5 -o late
expect 2 "limber: error: unknown solver 'nosuch' (from the command line); choose one of euler, heun, rk4, dopri5, bdf, bdf-dq, adams, adams-fixed" \
    mc gain.xml --runs 1 --solver nosuch -o nosolver
# Settings the engine refuses are refused before the first run, named and blamed on the
# command line; a misspelt --set name is refused with a suggestion.
expect 2 "limber: error: setting 'step' must be positive, got 0 (from the command line)" \
    mc gain.xml --runs 2 --solver rk4 --step 0 -o zerostep
expect 2 "limber: error: setting 'output_step' must be positive, got -1 (from the command line)" \
    mc gain.xml --runs 2 --output-step -1 -o negout
expect 2 "limber mc: --set k=3: the diagram defines no top-level parameter 'k'; did you mean 'K'?" \
    mc gain.xml --runs 2 --set k=3 -o setk

# ---- bad input: exit 2 ---------------------------------------------------------------------
dists="normal(mu,sigma), uniform(a,b), list(v1,v2,...), truncnormal(mu,sigma,a,b), lognormal(mu,sigma) or discrete(v1,v2,...)"
expect 2 "limber mc: --vary needs NAME=DIST (for example K=normal(2,0.5)), got 'K'" \
    mc gain.xml --runs 2 --vary K
expect 2 "limber mc: --vary needs NAME=DIST (for example K=normal(2,0.5)), got '1K=normal(1,2)'" \
    mc gain.xml --runs 2 --vary '1K=normal(1,2)'
expect 2 "limber mc: --vary K: unknown distribution 'gauss'; use $dists" \
    mc gain.xml --runs 2 --vary 'K=gauss(1,2)'
expect 2 "limber mc: --vary K: expected $dists, got 'normal(1,2'" \
    mc gain.xml --runs 2 --vary 'K=normal(1,2'
expect 2 "limber mc: --vary K: expected $dists, got 'normal(1,2)x'" \
    mc gain.xml --runs 2 --vary 'K=normal(1,2)x'
expect 2 "limber mc: --vary K: normal(mu,sigma) needs 2 numbers, got 1 in 'normal(1)'" \
    mc gain.xml --runs 2 --vary 'K=normal(1)'
expect 2 "limber mc: --vary K: uniform(a,b) needs 2 numbers, got 3 in 'uniform(1,2,3)'" \
    mc gain.xml --runs 2 --vary 'K=uniform(1,2,3)'
expect 2 "limber mc: --vary K: 'x' is not a number (in 'normal(1,x)')" \
    mc gain.xml --runs 2 --vary 'K=normal(1,x)'
expect 2 "limber mc: --vary K: '' is not a number (in 'list(1,,2)')" \
    mc gain.xml --runs 2 --vary 'K=list(1,,2)'
expect 2 "limber mc: --vary K: sigma must not be negative, got -2" \
    mc gain.xml --runs 2 --vary 'K=normal(1,-2)'
expect 2 "limber mc: --vary K: uniform(a,b) needs a <= b, got a = 3, b = 1" \
    mc gain.xml --runs 2 --vary 'K=uniform(3,1)'
expect 2 "limber mc: --vary K: list needs at least one number" \
    mc gain.xml --runs 2 --vary 'K=list( )'
expect 2 "limber mc: --vary Kx: the diagram has no top-level parameter 'Kx'" \
    mc gain.xml --runs 2 --vary 'Kx=normal(1,2)' -o nokx
expect 2 "limber mc: --vary K is given twice" \
    mc gain.xml --runs 2 --vary 'K=normal(1,2)' --vary 'K=list(1)'
expect 2 "limber mc: K is given by both --set and --vary" \
    mc gain.xml --runs 2 --set K=3 --vary 'K=normal(1,2)'
[ -e nokx ] && bad "a refused campaign created its output folder"
for s in 3/2 2 a/b -1/2 0/0 1/2x /2; do
    expect 2 "limber mc: --shard needs I/K with 0 <= I < K (for example 0/4), got '$s'" \
        mc gain.xml --runs 2 --shard "$s"
done
expect 2 "limber mc: --runs N is required" mc gain.xml
expect 2 "limber mc: --runs needs a whole number from 1 to 1000000000, got '0'" mc gain.xml --runs 0
expect 2 "limber mc: --jobs needs a whole number from 1 to 256, got '0'" mc gain.xml --runs 1 --jobs 0
expect 2 "limber mc: --seed needs a whole number from 0 to 2^53, got '1.5'" mc gain.xml --runs 1 --seed 1.5
expect 2 "limber mc: --stats-at needs times separated by commas (T1,T2,...), got '1,,2'" \
    mc gain.xml --runs 1 --stats-at 1,,2
expect 2 "limber mc: unknown option '--bogus'" mc gain.xml --runs 1 --bogus

# ---- metrics and envelopes: x = K t (an Integrator of a Constant K), whose metrics are closed forms
cat >ramp.xml <<'XML'
<diagram schema="1" name="mc_ramp">
  <parameters><param name="K" value="1"/></parameters>
  <simulation stop_time="4" solver="rk4" step="0.01" output_step="0.5"/>
  <block name="c" type="Constant"><param name="value" value="K"/></block>
  <block name="x" type="Integrator"/>
  <connect from="c.y" to="x.u"/>
  <log signal="x.y" name="x"/>
</diagram>
XML
# K = 1, 2, 0.5, 3, -1 (list): max |x| = 4|K|, min = min(0, 4K), x(1.25) = 1.25 K, time above 1 =
# 4 - 1/K (0 for K < 0), rms over [0, 3] = |K| sqrt(3) (sqrt(mean of K^2 t^2)), first above 1 =
# 1/K (never, nan, for K = -1). The straight lines between rows are exact for a ramp.
"$limber" mc ramp.xml --runs 5 --vary 'K=list(1,2,0.5,3,-1)' --metric 'peak=max_abs(x)' \
    --metric 'lo=min(x)' --metric 'mid=at(x,1.25)' --metric 'above=time_above(x,1)' \
    --metric 'r=rms(x,0,3)' --metric 'first=first_above(x,1)' --envelope x --percentiles 0,50,100 \
    -o ramp 2>/dev/null || bad "the metrics campaign failed"
[ "$(ls ramp | tr "\n" " ")" = "envelope_0of1.csv journal_0of1.txt metrics_0of1.csv metrics_0of1.json runs_0of1.csv summary_0of1.csv " ] ||
    bad "without --per-run the campaign wrote $(ls ramp | tr '\n' ' ')"
[ "$(head -n 1 ramp/runs_0of1.csv)" = "run,exit_code,K,peak,lo,mid,above,r,first,status" ] ||
    bad "the metrics' columns: $(head -n 1 ramp/runs_0of1.csv)"
awk -F, 'NR > 1 { K = $3; e = 1e-12 * 16
    want[4] = 4 * (K < 0 ? -K : K); want[5] = (K < 0 ? 4 * K : 0); want[6] = 1.25 * K
    want[7] = (K > 0 ? 4 - 1 / K : 0); want[8] = (K < 0 ? -K : K) * sqrt(3)
    for (c = 4; c <= 8; c++) if ((($c - want[c]) ^ 2) > e * e) { print "run " $1 " column " c ": " $c " != " want[c]; bad = 1 }
    if (K > 0 && (($9 - 1 / K) ^ 2) > e * e) { print "run " $1 " first: " $9; bad = 1 }
    if (K < 0 && $9 != "nan") { print "run " $1 " first should be nan: " $9; bad = 1 } }
    END { exit bad }' ramp/runs_0of1.csv || bad "the metrics differ from their closed forms"
# The summary of the metrics: peak over 4, 8, 2, 12, 4: min 2 (run 2), max 12 (run 3), median 4;
# first is missing in one run; the mean of peak is 30 / 5.
awk -F, '$1 == "peak" { if ($2 != 5 || $3 != 0 || ($4 - 6) ^ 2 > 1e-24 || $6 != 2 || $7 != 2 ||
    ($8 - 12) ^ 2 > 1e-24 || $9 != 3 || $10 != 2 || $11 != 4) exit 1; found = 1 }
    $1 == "first" { if ($2 != 4 || $3 != 1) exit 1 } END { exit !found }' ramp/metrics_0of1.csv ||
    bad "peak's summary: $(grep '^peak' ramp/metrics_0of1.csv)"
grep -q '"name": "peak", "definition": "max_abs(x)", "count": 5, "missing": 0, "mean": 6.0000000000000' ramp/metrics_0of1.json ||
    bad "metrics_0of1.json: $(grep peak ramp/metrics_0of1.json)"
/usr/bin/python3 -c 'import json, sys; json.load(open(sys.argv[1]))' ramp/metrics_0of1.json ||
    bad "metrics_0of1.json is not JSON"
# The envelope at t = 2: x is 2K for K = 1, 2, 0.5, 3, -1: min -2, median 2, max 6, mean 2.2.
[ "$(head -n 1 ramp/envelope_0of1.csv)" = "time,x.min,x.p0,x.p50,x.p100,x.max,x.mean" ] ||
    bad "envelope header: $(head -n 1 ramp/envelope_0of1.csv)"
[ "$(wc -l <ramp/envelope_0of1.csv)" = 10 ] || bad "the envelope has not 9 instants (output step 0.5)"
awk -F, '$1 == 2 { if (($2 + 2) ^ 2 > 1e-24 || ($4 - 2) ^ 2 > 1e-24 || ($6 - 6) ^ 2 > 1e-24 ||
    ($7 - 2.2) ^ 2 > 1e-24) exit 1; found = 1 } END { exit !found }' ramp/envelope_0of1.csv ||
    bad "the envelope at t = 2: $(grep '^2,' ramp/envelope_0of1.csv)"
# Percentiles of 200 normal draws K ~ normal(2, 0.5) at t = 4 (x = 4K): the median within 5 sigma
# of 8 (the count below the exact median is Binomial(200, 1/2): sd sqrt(50)).
"$limber" mc ramp.xml --runs 200 --vary 'K=normal(2,0.5)' --metric 'end=at(x,4)' -o pct 2>/dev/null ||
    bad "the percentile campaign failed"
below=$(awk -F, 'NR > 1 && $4 < 8 { n++ } END { print n + 0 }' pct/runs_0of1.csv)
awk -v n="$below" 'BEGIN { exit !((n - 100) ^ 2 <= 25 * 50) }' || bad "$below of 200 runs below the median"
awk -F, '$1 == "end" { m = $11 } END { exit !(m > 7.5 && m < 8.5) }' pct/metrics_0of1.csv ||
    bad "the median of end: $(grep '^end' pct/metrics_0of1.csv)"
# The same metrics, split over 2 threads, give the same files.
"$limber" mc ramp.xml --runs 200 --vary 'K=normal(2,0.5)' --metric 'end=at(x,4)' -o pct2 --jobs 2 \
    2>/dev/null || bad "the 2-thread percentile campaign failed"
for f in metrics_0of1.csv metrics_0of1.json runs_0of1.csv; do
    cmp -s "pct/$f" "pct2/$f" || bad "2 threads: $f differs"
done
# Bad metrics are refused before any run.
expect 2 "limber mc: --metric needs NAME=KIND(SIGNAL,...) (for example peak=max_abs(theta)), got 'max_abs(x)'" \
    mc ramp.xml --runs 2 --metric 'max_abs(x)'
expect 2 "limber mc: --metric p: unknown metric 'maxabs'; use max_abs(SIGNAL), max(SIGNAL), min(SIGNAL), at(SIGNAL,T), time_above(SIGNAL,X), time_below(SIGNAL,X), rms(SIGNAL,T0,T1), first_above(SIGNAL,X) or first_below(SIGNAL,X)" \
    mc ramp.xml --runs 2 --metric 'p=maxabs(x)'
expect 2 "limber mc: --metric p: at(SIGNAL,T) needs a signal and 1 number, got 'at(x)'" \
    mc ramp.xml --runs 2 --metric 'p=at(x)'
expect 2 "limber mc: --metric p: rms(SIGNAL,T0,T1) needs T0 < T1, got T0 = 3, T1 = 1" \
    mc ramp.xml --runs 2 --metric 'p=rms(x,3,1)'
expect 2 "limber mc: metric p: the runs log no column 'y' (columns: x)" \
    mc ramp.xml --runs 2 --metric 'p=max(y)' -o nop
expect 2 "limber mc: --envelope: the runs log no column 'y' (columns: x)" \
    mc ramp.xml --runs 2 --envelope y -o nop
expect 2 "limber mc: metric K: the name is taken (by another metric, a dispersed parameter, or a column of runs_<I>of<K>.csv: run, exit_code, status)" \
    mc ramp.xml --runs 2 --vary 'K=list(1)' --metric 'K=max(x)'
expect 2 "limber mc: --percentiles: a percentile lies in [0, 100], got 101" \
    mc ramp.xml --runs 2 --percentiles 50,101
# A metric instant outside the rows fails the run, as a --stats-at instant does.
expect 1 "limber mc: run 0: metric p: at(x,9) is outside the run's output rows (the last at t = 4)" \
    mc ramp.xml --runs 1 --metric 'p=at(x,9)' -o late9
[ -e nop ] && bad "a refused metric created its output folder"

# ---- interrupted campaigns: SIGTERM writes the summary of the finished runs, --resume completes it
# (a background job of a script ignores SIGINT, so SIGTERM stands for both here)
cat >slow.xml <<'XML'
<diagram schema="1" name="mc_slow">
  <parameters><param name="K" value="1"/><param name="h" value="0.0002"/></parameters>
  <simulation stop_time="500" solver="rk4" step="h" output_step="1"/>
  <block name="n" type="BandLimitedWhiteNoise"><param name="sample_time" value="0.1"/></block>
  <block name="g" type="Gain"><param name="K" value="K"/></block>
  <block name="x" type="Integrator"/>
  <connect from="n.y" to="g.u"/>
  <connect from="g.y" to="x.u"/>
  <log signal="x.y" name="x"/>
</diagram>
XML
# Run 0 takes 50 times fewer steps than runs 1 and 2: SIGTERM comes once run 0 is in, while run
# 1 runs (2.5 million steps).
slow=(mc slow.xml --runs 3 --vary 'K=normal(1,0.1)' --vary 'h=list(0.01,0.0002,0.0002)'
    --metric 'p=max_abs(x)' --envelope x --envelope-step 100 -q)
"$limber" "${slow[@]}" -o cut 2>cut.err &
pid=$!
n=0
for ((k = 0; k < 600 && n < 1; k++)); do
    sleep 0.1
    n=$(grep -c '^R' cut/journal_0of1.txt 2>/dev/null)
    n=${n:-0}
done
kill -TERM "$pid"
wait "$pid"
rc=$?
done_runs=$(grep -c '^R' cut/journal_0of1.txt)
if [ "$done_runs" -lt 3 ]; then
    [ "$rc" = 143 ] || bad "an interrupted campaign exits with $rc, not 143"
    grep -q "^limber mc: interrupted by SIGTERM: $done_runs of 3 runs finished, the summary is of those; --resume completes the campaign$" cut.err ||
        bad "the interrupted campaign says: $(cat cut.err)"
    [ "$(wc -l <cut/runs_0of1.csv)" = $((done_runs + 1)) ] ||
        bad "the interrupted campaign's table has not its $done_runs finished runs"
    grep -q "^x,500,$done_runs," cut/summary_0of1.csv || bad "the interrupted summary: $(sed -n 2p cut/summary_0of1.csv)"
else
    echo "note: the campaign ended before SIGTERM came; only --resume of a complete journal is checked"
fi
# A line cut short by a crash is not a finished run: --resume drops it and runs that run again.
printf 'R 2 0 1 1 0x1p+0 1 0x1p+0' >>cut/journal_0of1.txt
"$limber" "${slow[@]}" -o cut --resume 2>/dev/null || bad "--resume failed"
"$limber" "${slow[@]}" -o whole 2>/dev/null || bad "the uninterrupted campaign failed"
for f in summary_0of1.csv runs_0of1.csv metrics_0of1.csv metrics_0of1.json envelope_0of1.csv; do
    cmp -s "whole/$f" "cut/$f" || bad "interrupted and resumed: $f differs from the uninterrupted campaign's"
done
[ "$(grep -c '^R' cut/journal_0of1.txt)" = 3 ] || bad "the resumed journal has not 3 runs"
# The journal belongs to its campaign; none, or another's, is refused.
expect 2 "limber mc: --resume: 'cut/journal_0of1.txt' is the journal of another campaign (its first line: $(head -n 1 cut/journal_0of1.txt)); give the command line it was started with" \
    mc slow.xml --runs 4 --vary 'K=normal(1,0.1)' --vary 'h=list(0.01,0.0002,0.0002)' --metric 'p=max_abs(x)' --envelope x --envelope-step 100 -q -o cut --resume
expect 2 "limber mc: --resume: cannot read 'fresh/journal_0of1.txt': No such file or directory" \
    mc gain.xml --runs 2 -o fresh --resume

# ---- compile once: without --vary every run shares one compiled system -------------------------
# Runs differ only by their noise seed. One thread and three threads on the one shared system give
# the same files, each run its own numbers, and the last line counts a single compiled system.
msg1=$("$limber" mc det.xml --runs 6 --per-run -o once1 2>&1 >/dev/null | tail -n 1)
msg3=$("$limber" mc det.xml --runs 6 --per-run --jobs 3 -o once3 2>&1 >/dev/null | tail -n 1)
echo "$msg3" | grep -q '^limber mc: shard 0/1: 6 runs, 6 ok, 0 failed, 1 compiled system; ' ||
    bad "mc without --vary compiles once (got: $msg3)"
echo "$msg1" | grep -q ', 1 compiled system; ' || bad "mc --jobs 1 without --vary compiles once"
for i in 0 1 2 3 4 5; do
    cmp -s "once1/run_$i.csv" "once3/run_$i.csv" || bad "shared system: run $i differs between 1 and 3 jobs"
done
cmp -s once1/run_0.csv once1/run_1.csv && bad "shared system: runs 0 and 1 drew the same noise"
# The summaries are the same, byte for byte, whatever order the threads finish in.
cmp -s once1/summary_0of1.csv once3/summary_0of1.csv || bad "shared system: summaries differ"

# ---- a SLURM job array's task is a shard when --shard is not given ----------------------------
SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2 "$limber" "${campaign[@]}" -o slurm 2>/dev/null ||
    bad "the SLURM array task failed"
cmp -s split/summary_1of2.csv slurm/summary_1of2.csv || bad "SLURM task 1 of 2 is not shard 1/2"
# --array=1-5:2 (tasks 1, 3, 5): task 5 is the third, shard 2/3.
SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_STEP=2 SLURM_ARRAY_TASK_COUNT=3 \
    "$limber" "${campaign[@]}" -o slurm3 2>/dev/null || bad "the stepped SLURM array task failed"
cmp -s three/summary_2of3.csv slurm3/summary_2of3.csv || bad "SLURM task 5 of 1-5:2 is not shard 2/3"
SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2 "$limber" "${campaign[@]}" -o slurm0 --shard 0/2 \
    2>/dev/null || bad "--shard under a SLURM array failed"
[ -e slurm0/summary_0of2.csv ] || bad "--shard does not override SLURM_ARRAY_TASK_ID"
SLURM_ARRAY_TASK_ID=4 SLURM_ARRAY_TASK_COUNT=2 expect 2 \
    "limber mc: SLURM_ARRAY_TASK_ID=4 with SLURM_ARRAY_TASK_COUNT=2, SLURM_ARRAY_TASK_MIN=(unset), SLURM_ARRAY_TASK_STEP=(unset) is not a shard; give --shard I/K" \
    mc gain.xml --runs 2

# ---- mc-merge refuses incomplete or mixed folders ------------------------------------------------
rm three/summary_1of3.csv
expect 2 "limber mc-merge: 'three' lacks the summaries of 1 of 3 shards: summary_1of3.csv" mc-merge three
cp split/summary_0of2.csv three/
expect 2 "limber mc-merge: 'three' holds summaries of two splits (of 2 and of 3 shards)" mc-merge three
mkdir empty
expect 2 "limber mc-merge: no shard summaries (summary_<I>of<K>.csv) in 'empty'" mc-merge empty

exit $fail
