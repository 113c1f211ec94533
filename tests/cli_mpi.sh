#!/usr/bin/env bash
# limber mc under mpirun (docs/montecarlo.md, "MPI"): 2 ranks give the summary, the runs table and
# every run's files byte for byte as 1 thread, 2 threads and 2 merged shards do; rank 0 gets every
# rank's results over MPI, not through files (each rank writes to its own folder here); a failed
# run is recorded and the campaign goes on; bad input is said once and exits with 2.
# Run by ctest as: bash cli_mpi.sh path-to-limber source-dir. Skipped (exit 0, "SKIP") when limber
# was built without MPI or mpirun is missing. CI runs as root: mpirun needs --allow-run-as-root,
# and --oversubscribe lets 2 ranks start on a machine that reports fewer free slots.
set -u
limber=$1
if ! command -v mpirun >/dev/null || ! ldd "$limber" | grep -q 'libmpi\.so'; then
    echo "SKIP: limber is built without MPI or mpirun is missing"
    exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
fail=0
# OpenMPI keeps allocations to the end of the process (MPI_Finalize frees few of them, in
# libmpi and in the components it loads, whose frames LeakSanitizer cannot name), so under the
# sanitizer preset leak checking is off for the ranks; limber's own allocations on these paths
# are checked without MPI by cli_mc.sh and cli_campaign.sh.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
# Shared memory only: no network probing on a CI machine.
mpi=(mpirun --allow-run-as-root --oversubscribe --mca btl self,vader)

bad() {
    echo "FAIL: $*"
    fail=1
}

cat >det.xml <<'XML'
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
XML
# x' = x^2 escapes to infinity at t = 1 / x0: the runs drawing x0 = 4 fail before t = 0.5.
cat >blow.xml <<'XML'
<diagram schema="1" name="mc_blow">
  <parameters><param name="x0" value="1"/></parameters>
  <simulation stop_time="0.5" solver="rk4" step="0.01" output_step="0.1"/>
  <block name="x" type="Integrator"><param name="x0" value="x0"/></block>
  <block name="sq" type="Fcn"><param name="expr" value="u^2"/></block>
  <connect from="x.y" to="sq.u"/>
  <connect from="sq.y" to="x.u"/>
  <log signal="x.y" name="x"/>
</diagram>
XML

# ---- 1 thread, 2 threads, 2 ranks (1 and 2 threads each), 2 shards merged: the same bytes ----
campaign=(mc det.xml --runs 23 --seed 11 --vary 'K=normal(1,0.2)' --vary 'x0=uniform(-1,1)'
    --stats-at 0.5,1 --per-run --metric 'peak=max_abs(x[1])' --metric 'up=first_above(x[2],0.1)'
    --metric 'r=rms(u[1],0,1)' --envelope 'x[1],x[2]' --percentiles 10,50,90)
"$limber" "${campaign[@]}" -o serial 2>/dev/null || bad "the serial campaign failed"
"$limber" "${campaign[@]}" -o threads --jobs 2 2>/dev/null || bad "the 2-thread campaign failed"
msg=$("${mpi[@]}" -n 2 "$limber" "${campaign[@]}" -o ranks 2>&1 >/dev/null)
rc=$?
[ "$rc" = 0 ] || bad "mpirun -n 2 exited with $rc: $msg"
echo "$msg" | grep -q '^limber mc: shard 0/1: 23 runs, 23 ok, 0 failed, 23 compiled systems on 2 MPI ranks; summary in ranks/summary_0of1.csv$' ||
    bad "the 2-rank campaign's last line: $msg"
[ "$(echo "$msg" | grep -c '^limber mc: shard')" = 1 ] || bad "more than one rank wrote the summary line"
"${mpi[@]}" -n 2 "$limber" "${campaign[@]}" -o ranks2 --jobs 2 >/dev/null 2>&1 ||
    bad "mpirun -n 2 with --jobs 2 failed"
"$limber" "${campaign[@]}" -o shards --shard 0/2 2>/dev/null &&
    "$limber" "${campaign[@]}" -o shards --shard 1/2 2>/dev/null &&
    "$limber" mc-merge shards 2>/dev/null || bad "the 2-shard campaign failed"
for d in threads ranks ranks2; do
    for f in summary_0of1.csv runs_0of1.csv metrics_0of1.csv metrics_0of1.json envelope_0of1.csv; do
        cmp -s "serial/$f" "$d/$f" || bad "$d: $f differs from the serial one"
    done
    for i in 0 7 22; do
        cmp -s "serial/run_$i.csv" "$d/run_$i.csv" || bad "$d: run_$i.csv differs"
        cmp -s "serial/run_$i.json" "$d/run_$i.json" || bad "$d: run_$i.json differs"
    done
done
cmp -s serial/summary_0of1.csv shards/summary.csv || bad "the merged shards' summary differs from the serial one"
cmp -s serial/runs_0of1.csv shards/runs.csv || bad "the merged shards' runs table differs from the serial one"
for f in metrics.csv metrics.json envelope.csv; do
    cmp -s "serial/${f%.*}_0of1.${f#*.}" "shards/$f" || bad "the merged shards' $f differs from the serial one"
done
[ "$(wc -l <serial/runs_0of1.csv)" = 24 ] || bad "the runs table has not 23 rows"

[ "$(wc -l <serial/envelope_0of1.csv)" = 6 ] || bad "the envelope has not 5 instants (output step 0.25)"
grep -q '^peak,23,0,' serial/metrics_0of1.csv || bad "peak is not counted over 23 runs"

# ---- no shared folder: each rank writes its own (MPMD launch); rank 0 still sums every run ----
# (200 longer runs, so that rank 1 surely gets some before rank 0 has run them all)
long=(mc det.xml --runs 200 --seed 5 --vary 'K=normal(1,0.2)' --stop-time 20 --stats-at 10,20
    --per-run --metric 'peak=max_abs(x[1])' --envelope 'x[2]' --envelope-step 2)
"$limber" "${long[@]}" -o long 2>/dev/null || bad "the serial long campaign failed"
"${mpi[@]}" -n 1 "$limber" "${long[@]}" -o own0 : -n 1 "$limber" "${long[@]}" -o own1 \
    >/dev/null 2>&1 || bad "the campaign with a folder per rank failed"
for f in summary_0of1.csv runs_0of1.csv metrics_0of1.json envelope_0of1.csv; do
    cmp -s "long/$f" "own0/$f" || bad "rank 0's $f does not hold every rank's runs"
done
[ -e own1/summary_0of1.csv ] && bad "rank 1 wrote a summary"
n0=$(ls own0 | grep -c '^run_.*\.json$')
n1=$(ls own1 | grep -c '^run_.*\.json$')
[ "$n1" -gt 0 ] || bad "rank 1 ran no run (the test shows nothing then)"
[ $((n0 + n1)) = 200 ] || bad "the ranks ran $n0 + $n1 runs, not 200"

# ---- a run that fails is recorded, the others go on ---------------------------------------
msg=$("${mpi[@]}" -n 2 "$limber" mc blow.xml --runs 8 --vary 'x0=list(1,4,1,1)' -o blow 2>&1 >/dev/null)
rc=$?
[ "$rc" = 1 ] || bad "a 2-rank campaign with failed runs exits with $rc, not 1"
echo "$msg" | grep -q '^limber mc: shard 0/1: 8 runs, 6 ok, 2 failed, 8 compiled systems on 2 MPI ranks; ' ||
    bad "failed runs not counted: $msg"
echo "$msg" | grep -q "^limber mc: run 5: blow.xml:.*diverges" || bad "run 5's failure not shown: $msg"
grep -q '^1,1,4,blow.xml:.*is inf (the model diverges)$' blow/runs_0of1.csv ||
    bad "run 1's failure is not in the runs table"
grep -q '^5,1,4,blow.xml:.*is inf (the model diverges)$' blow/runs_0of1.csv ||
    bad "run 5's failure is not in the runs table"
[ "$(grep -c ',0,1,ok$' blow/runs_0of1.csv)" = 6 ] || bad "the runs table lacks the 6 good runs"
[ "$(sed -n 2p blow/summary_0of1.csv | cut -d, -f1-3)" = "x,0.5,6" ] ||
    bad "the summary does not count the 6 successful runs: $(sed -n 2p blow/summary_0of1.csv)"

# ---- bad input: exit 2 on every rank, said once --------------------------------------------
msg=$("${mpi[@]}" -n 2 "$limber" mc det.xml --runs 4 --vary 'K=gauss(1,2)' -o nope 2>&1 >/dev/null)
rc=$?
[ "$rc" = 2 ] || bad "a bad --vary under mpirun exits with $rc, not 2"
[ "$(echo "$msg" | grep -c "unknown distribution 'gauss'")" = 1 ] ||
    bad "the bad --vary is not said exactly once: $msg"
[ -e nope ] && bad "a refused campaign created its output folder"
msg=$("${mpi[@]}" -n 2 "$limber" mc det.xml --runs 4 -o serial --resume 2>&1 >/dev/null)
rc=$?
[ "$rc" = 2 ] && [ "$(echo "$msg" | head -n 1)" = "limber mc: --resume runs without mpirun (rank 0 keeps no journal of the other ranks' runs)" ] ||
    bad "--resume under mpirun (exit $rc): $msg"

exit $fail
