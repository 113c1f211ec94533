#!/usr/bin/env bash
# limber mc --campaign FILE: a campaign file equal to a command line gives the same runs and
# summary, bit for bit; the command line overrides the file; a correlation of the identity
# draws what independent parameters draw; the JSON and XML spellings of one campaign write the
# same bytes; and every bad campaign file in tests/bad/campaign_files/NAME.xml or NAME.json
# gives exactly NAME.xml.err or NAME.json.err (exit code on the first line).
# Run by ctest as: bash cli_campaign.sh path-to-limber source-dir.
set -u
limber=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

bad() {
    echo "FAIL: $*"
    fail=1
}

cd "$tmp" || exit 1
# Two noise channels through a gain K into integrators starting at x0, and a second gain L.
cat >det.xml <<'EOF'
<diagram schema="1" name="mc_det">
  <parameters><param name="K" value="1"/><param name="x0" value="0"/><param name="L" value="1"/>
    <param name="M" value="1"/></parameters>
  <simulation stop_time="1" solver="rk4" step="0.05" output_step="0.25"/>
  <block name="n" type="BandLimitedWhiteNoise">
    <param name="sample_time" value="0.1"/><param name="width" value="2"/>
  </block>
  <block name="g" type="Gain"><param name="K" value="K"/></block>
  <block name="x" type="Integrator"><param name="x0" value="x0"/></block>
  <block name="c" type="Constant"/>
  <block name="l" type="Gain"><param name="K" value="L*M"/></block>
  <connect from="n.y" to="g.u"/>
  <connect from="g.y" to="x.u"/>
  <connect from="c.y" to="l.u"/>
  <log signal="g.y" name="u"/>
  <log signal="x.y" name="x"/>
  <log signal="l.y" name="l"/>
</diagram>
EOF

# ---- the file and the command line: the same campaign ------------------------------------------
cli=(mc det.xml --runs 12 --seed 7 --vary 'K=normal(1,0.2)' --vary 'x0=uniform(-1,1)'
    --vary 'L=list(1,2,3)' --set M=2 --stats-at 0.5,1 --solver heun --step 0.025)
cat >same.xml <<'EOF'
<campaign schema="1" runs="12" seed="7" stats_at="0.5 1">
  <vary name="K" dist="normal" mu="1" sigma="0.2"/>
  <vary name="x0" dist="uniform" a="-1" b="1"/>
  <vary name="L" dist="list" values="1 2 3"/>
  <set name="M" value="2"/>
  <simulation solver="heun" step="0.025"/>
</campaign>
EOF
"$limber" "${cli[@]}" -o cli --per-run 2>/dev/null || bad "the command-line campaign failed"
"$limber" mc det.xml --campaign same.xml -o file --per-run 2>/dev/null || bad "the campaign file failed"
cmp -s cli/summary_0of1.csv file/summary_0of1.csv || bad "the campaign file's summary differs from the command line's"
for i in 0 5 11; do
    cmp -s "cli/run_$i.csv" "file/run_$i.csv" || bad "run $i's CSV differs between file and command line"
done
grep -q '"set": \["M=2"\]' file/run_3.json || bad "the file's <set> is not in run_3.json"
grep -q '"K": "normal(1,0.20000000000000001)"' file/run_3.json ||
    bad "run_3.json does not name the file's distribution: $(grep '"vary"' file/run_3.json)"
# The --jobs and shards of a campaign file give the same numbers as one thread.
"$limber" mc det.xml --campaign same.xml -o split --shard 0/2 --jobs 2 2>/dev/null &&
    "$limber" mc det.xml --campaign same.xml -o split --shard 1/2 2>/dev/null &&
    "$limber" mc-merge split 2>/dev/null || bad "the 2-shard campaign-file split failed"
cmp -s split/summary.csv cli/summary_0of1.csv ||
    bad "the merged shards of the campaign file differ from the one-machine summary"

# ---- the command line overrides the file ---------------------------------------------------------
# --runs and --seed replace the file's; --vary K replaces the file's K; --set x0 fixes the file's
# x0; --stats-at replaces the file's instants; --step replaces the file's step.
"$limber" mc det.xml --campaign same.xml --runs 5 --seed 3 --vary 'K=uniform(0,1)' --set x0=0.5 \
    --stats-at 1 --step 0.05 -o over --per-run 2>/dev/null || bad "the overridden campaign failed"
"$limber" mc det.xml --runs 5 --seed 3 --vary 'K=uniform(0,1)' --vary 'L=list(1,2,3)' \
    --set M=2 --set x0=0.5 --stats-at 1 --solver heun --step 0.05 -o over_cli 2>/dev/null ||
    bad "the overriding command line alone failed"
[ "$(ls over | grep -c '^run_.*\.json$')" = 5 ] || bad "--runs 5 did not override the file's 12"
cmp -s over/summary_0of1.csv over_cli/summary_0of1.csv ||
    bad "file + overrides differ from the same campaign on the command line"
grep -q '"seed": 5,' over/run_2.json || bad "--seed 3 did not override the file's seed 7"

# ---- correlation -----------------------------------------------------------------------------------
# The identity correlation draws the independent values, bit for bit.
cat >indep.xml <<'EOF'
<campaign runs="20" seed="2" stats_at="1">
  <vary name="L" dist="normal" mu="1" sigma="0.1"/>
  <vary name="M" dist="lognormal" mu="0" sigma="0.2"/>
</campaign>
EOF
sed 's|</campaign>|  <correlation names="L M"><row>1 0</row><row>0 1</row></correlation>\n</campaign>|' \
    indep.xml >ident.xml
"$limber" mc det.xml --campaign indep.xml -o indep 2>/dev/null || bad "the independent campaign failed"
"$limber" mc det.xml --campaign ident.xml -o ident 2>/dev/null || bad "the identity-correlated campaign failed"
cmp -s indep/summary_0of1.csv ident/summary_0of1.csv || bad "the identity correlation changed the draws"
# A correlation of 0.8 changes them, and a --set of a correlated parameter drops it from the
# correlation (the rest is drawn as before).
sed 's|<row>1 0</row><row>0 1</row>|<row>1 0.8</row><row>0.8 1</row>|' ident.xml >corr.xml
"$limber" mc det.xml --campaign corr.xml -o corr 2>/dev/null || bad "the correlated campaign failed"
cmp -s indep/summary_0of1.csv corr/summary_0of1.csv && bad "a correlation of 0.8 changed nothing"
"$limber" mc det.xml --campaign corr.xml --set M=1 -o corr_set 2>/dev/null ||
    bad "--set of a correlated parameter failed"
"$limber" mc det.xml --campaign indep.xml --set M=1 -o indep_set 2>/dev/null || bad "indep --set M failed"
cmp -s corr_set/summary_0of1.csv indep_set/summary_0of1.csv ||
    bad "--set M did not drop M from the correlation"
# A --vary that replaces a correlated parameter must be of the normal family.
got=$("$limber" mc det.xml --campaign corr.xml --vary 'M=uniform(0,1)' -o x 2>&1 >/dev/null)
rc=$?
[ "$rc" = 2 ] && [ "$got" = "limber mc: --vary M: M is correlated (corr.xml:4:3); a correlation mixes normal and lognormal parameters only" ] ||
    bad "a uniform --vary of a correlated parameter (exit $rc): $got"
got=$("$limber" mc det.xml --campaign nosuch.xml -o x 2>&1 >/dev/null)
[ "$got" = "limber mc: cannot read the campaign file 'nosuch.xml': No such file or directory" ] ||
    bad "a missing campaign file: $got"

# ---- metrics, envelopes and percentiles from the file are the command line's --------------------
cat >metrics.xml <<'XML'
<campaign runs="9" seed="4" percentiles="10 90" per_run="off">
  <vary name="K" dist="normal" mu="1" sigma="0.2"/>
  <metric name="peak" value="max_abs(x[1])"/>
  <metric name="cross" value="first_above(x[2], 0.05)"/>
  <envelope signals="x[1] u[2]" step="0.5"/>
</campaign>
XML
"$limber" mc det.xml --campaign metrics.xml -o mfile 2>/dev/null || bad "the metrics campaign file failed"
"$limber" mc det.xml --runs 9 --seed 4 --vary 'K=normal(1,0.2)' --metric 'peak=max_abs(x[1])' \
    --metric 'cross=first_above(x[2],0.05)' --envelope 'x[1],u[2]' --envelope-step 0.5 \
    --percentiles 10,90 -o mcli 2>/dev/null || bad "the metrics command line failed"
for f in runs_0of1.csv metrics_0of1.csv envelope_0of1.csv; do
    cmp -s "mfile/$f" "mcli/$f" || bad "the campaign file's $f differs from the command line's"
done
[ "$(head -n 1 mfile/envelope_0of1.csv)" = "time,x[1].min,x[1].p10,x[1].p90,x[1].max,x[1].mean,u[2].min,u[2].p10,u[2].p90,u[2].max,u[2].mean" ] ||
    bad "the file's envelope: $(head -n 1 mfile/envelope_0of1.csv)"
# A --metric of the file's name replaces it; --percentiles replaces the file's.
"$limber" mc det.xml --campaign metrics.xml --metric 'peak=max(x[1])' --percentiles 50 -o mover \
    2>/dev/null || bad "overriding the file's metric failed"
grep -q '"name": "peak", "definition": "max(x\[1\])"' mover/metrics_0of1.json ||
    bad "--metric peak did not replace the file's peak"
[ "$(head -n 1 mover/metrics_0of1.csv | awk -F, '{ print $NF }')" = p50 ] ||
    bad "--percentiles 50 did not replace the file's"

# ---- the JSON spelling of a campaign is the XML's, byte for byte -----------------------------------
# Every element and attribute of the XML form, in one campaign: each distribution, a correlation,
# <set>, <log>, <simulation>, metrics, an envelope, percentiles, per_run.
cat >full.xml <<'XML'
<campaign schema="1" runs="7" seed="11" stats_at="0.5,1" percentiles="10 50 90" per_run="on"
          jobs="2" output="fx">
  <vary name="K" dist="normal" mu="1" sigma="0.2"/>
  <vary name="x0" dist="truncnormal" mu="0" sigma="0.5" a="-0.4" b="0.6"/>
  <vary name="M" dist="lognormal" mu="0" sigma="0.1"/>
  <correlation names="K M"><row>1 -0.3</row><row>-0.3 1</row></correlation>
  <vary name="L" dist="discrete" values="1 2 3" weights="1 2 1"/>
  <set name="K2" value="0.1"/>
  <log signal="c.y" name="c"/>
  <simulation solver="heun" step="0.025" stop_time="1" zero_crossings="off"/>
  <metric name="peak" value="max_abs(x[1])"/>
  <metric name="late" value="rms(u[1], 0.5, 1)"/>
  <envelope signals="x[2] l" step="0.25"/>
</campaign>
XML
cat >full.json <<'JSON'
{
  "schema": 1, "runs": 7, "seed": 11, "stats_at": [0.5, 1], "percentiles": [10, 50, 90],
  "per_run": "on", "jobs": 2, "output": "fj",
  "vary": {
    "K": {"dist": "normal", "mu": 1, "sigma": 0.2},
    "x0": {"dist": "truncnormal", "mu": 0, "sigma": 0.5, "a": -0.4, "b": 0.6},
    "M": {"dist": "lognormal", "mu": 0, "sigma": 0.1},
    "L": {"dist": "discrete", "values": [1, 2, 3], "weights": [1, 2, 1]}
  },
  "correlation": {"names": ["K", "M"], "rows": [[1, -0.3], [-0.3, 1]]},
  "set": {"K2": 0.1},
  "log": [{"signal": "c.y", "name": "c"}],
  "simulation": {"solver": "heun", "step": 0.025, "stop_time": 1, "zero_crossings": false},
  "metrics": {"peak": "max_abs(x[1])", "late": "rms(u[1], 0.5, 1)"},
  "envelope": {"signals": ["x[2]", "l"], "step": 0.25}
}
JSON
# det.xml with a parameter K2 for the <set>
sed 's|<param name="M" value="1"/>|<param name="M" value="1"/><param name="K2" value="0"/>|' \
    det.xml >det2.xml
"$limber" mc det2.xml --campaign full.xml 2>/dev/null || bad "the full XML campaign failed"
"$limber" mc det2.xml --campaign full.json 2>/dev/null || bad "the full JSON campaign failed"
# (The journal's lines come in the order the 2 jobs finish their runs: compared sorted.)
n=0
for f in fx/*; do
    case $f in
    */journal_*) cmp -s <(sort "$f") <(sort "fj/${f#fx/}") ;;
    *) cmp -s "$f" "fj/${f#fx/}" ;;
    esac || bad "the JSON campaign's ${f#fx/} differs from the XML's"
    n=$((n + 1))
done
[ "$n" = 20 ] || bad "the full campaign wrote $n files, not 20 (7 runs x 2, runs, summary, metrics x 2, envelope, journal)"
grep -q '"set": \["K2=0.1"\]' fj/run_0.json || bad "the JSON <set>: $(grep '"set"' fj/run_0.json)"

# ---- the dispersed Fig. 1 campaign of docs/montecarlo.md runs (2 short runs) -------------------
msg=$("$limber" mc "$src/diagrams/paper_fig1.xml" --campaign "$src/docs/campaigns/paper_fig1.xml" \
    --runs 2 --jobs 1 --per-run -o fig1 2>&1 >/dev/null)
echo "$msg" | grep -q '^limber mc: shard 0/1: 2 runs, 2 ok, 0 failed, 2 compiled systems; ' ||
    bad "the Fig. 1 campaign: $msg"
grep -q '"params": {"M0": ' fig1/run_1.json || bad "the Fig. 1 campaign's run_1.json has no drawn M0"
[ "$(cut -d, -f1 fig1/metrics_0of1.csv | tr '\n' ' ')" = "metric theta_peak alpha_peak delta_peak delta_near_stop t_4p5mrad theta_rms_late My_aero_peak " ] ||
    bad "the Fig. 1 campaign's metrics: $(cut -d, -f1 fig1/metrics_0of1.csv | tr '\n' ' ')"
[ "$(wc -l <fig1/envelope_0of1.csv)" = 202 ] || bad "the Fig. 1 envelope has not 201 instants"
# Its two spellings (docs/campaigns/paper_fig1.xml, .json) are one campaign.
"$limber" mc "$src/diagrams/paper_fig1.xml" --campaign "$src/docs/campaigns/paper_fig1.json" \
    --runs 2 --jobs 1 --per-run -o fig1j 2>/dev/null || bad "the Fig. 1 JSON campaign failed"
for f in fig1/*; do
    cmp -s "$f" "fig1j/${f#fig1/}" || bad "docs/campaigns/paper_fig1.json's ${f#fig1/} differs from paper_fig1.xml's"
done

# ---- golden bad campaign files -------------------------------------------------------------------
count=0
cd "$src/tests/bad/campaign_files" || exit 1
for f in *.xml *.json; do
    exp="$f.err"
    if [ ! -f "$exp" ]; then
        bad "$f has no $exp"
        continue
    fi
    want_rc=$(head -n 1 "$exp")
    want_msg=$(tail -n +2 "$exp")
    got_msg=$("$limber" mc "$tmp/det.xml" --campaign "$f" -o "$tmp/bad_out" 2>&1 >/dev/null)
    got_rc=$?
    if [ "$got_rc" != "$want_rc" ] || [ "$got_msg" != "$want_msg" ]; then
        bad "limber mc --campaign $f"
        echo "  expected (exit $want_rc): $want_msg"
        echo "  got      (exit $got_rc): $got_msg"
    fi
    count=$((count + 1))
done
[ -e "$tmp/bad_out" ] && bad "a refused campaign created its output folder"
[ "$count" -ge 40 ] || bad "only $count bad campaign files"
echo "cli_campaign: $count bad campaign files checked"
exit $fail
