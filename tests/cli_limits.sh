#!/usr/bin/env bash
# Budgets and the growth watchdog from the command line (docs/limits.md): small files that ask
# for huge widths, exponentially many blocks, hours of expression work or gigabytes of
# parameters are refused with exit 2 and a message naming the limit and --limit NAME=N; the
# limit can be raised or lowered; --max-abs stops a run that blows up without overflowing.
# The diagrams are generated here (some are tens of kilobytes).
set -u
limber=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
checks=0
bad() {
    echo "FAIL: $*"
    fail=1
}

# expect RC PATTERN CMD...: the command exits with RC and its stderr matches the grep pattern.
expect() {
    local want_rc=$1 pattern=$2
    shift 2
    checks=$((checks + 1))
    "$@" >"$tmp/out" 2>"$tmp/err"
    local rc=$?
    if [ "$rc" != "$want_rc" ]; then
        bad "$* exited $rc, expected $want_rc: $(head -c 400 "$tmp/err")"
    elif [ -n "$pattern" ] && ! grep -q -- "$pattern" "$tmp/err"; then
        bad "$*: stderr does not match '$pattern': $(head -c 400 "$tmp/err")"
    fi
}

cd "$tmp" || exit 1

# 1. One 4M-wide signal logged 1025 times (33 KB): the row's width wrapped an int and the row
#    copy wrote past its buffer (SIGSEGV in linearize). Now the memory limit refuses it.
{
    echo '<diagram schema="1" name="wide"><simulation stop_time="1" solver="rk4" step="0.5"/>'
    echo '<block name="c" type="Constant"><param name="value" value="zeros(4194304,1)"/></block>'
    for i in $(seq 1 1025); do echo "<log signal=\"c.y\" name=\"s$i\"/>"; done
    echo '</diagram>'
} >wide.xml
for cmd in check run; do
    expect 2 "exceeds the limit memory = 1.074e+09 (raise it with --limit memory=N)" \
        "$limber" $cmd wide.xml
done
expect 2 "exceeds the limit memory" "$limber" linearize wide.xml --at 0.5 --input c.y --output c.y
# Raising memory does not make the row fit an int: a plain error, still not a crash.
expect 2 "an output row holds at most 2147483647" "$limber" check wide.xml --limit memory=none

# 2. A Mux of 500 inputs of 4M values: 16 GB of buffers; of 512, a signal wider than an int.
mux() {
    echo '<diagram schema="1" name="mux"><simulation stop_time="1" solver="rk4" step="0.5"/>'
    echo '<block name="c" type="Constant"><param name="value" value="zeros(4194304,1)"/></block>'
    echo "<block name=\"m\" type=\"Mux\"><param name=\"inputs\" value=\"$1\"/></block>"
    for i in $(seq 1 "$1"); do echo "<connect from=\"c.y\" to=\"m.u$i\"/>"; done
    echo '<log signal="m.y"/></diagram>'
}
mux 500 >mux500.xml
mux 512 >mux512.xml
expect 2 "the run would need 3.36[0-9e+]* bytes.*exceeds the limit memory" "$limber" run mux500.xml
expect 2 "block 'm' (Mux): the inputs are 2.147e+09 values together: a signal holds at most" \
    "$limber" check mux512.xml --limit memory=none

# 3. Subsystems that include the next file twice: 16 files of 1.6 KB gave 65,536 blocks. The
#    budget stops at 50,000: here 10 files whose last holds 100 Gains instantiate 51,200 (the
#    same limit tripped with 1,000 file loads instead of 33,000); with one Gain (1,535 blocks)
#    they pass, unless the limit is lowered.
chain() { # chain FILES GAINS: f0.xml .. f(FILES-1).xml, the last a chain of GAINS Gains
    local n=$1 g=$2 i
    printf '<diagram schema="1" name="top"><simulation stop_time="1" solver="rk4" step="0.5"/>
<block name="c" type="Constant"/><subsystem name="a" src="f1.xml"/><subsystem name="b" src="f1.xml"/>
<block name="s" type="Sum"><param name="signs" value="++"/></block>
<connect from="c.y" to="a.u"/><connect from="c.y" to="b.u"/>
<connect from="a.y" to="s.u1"/><connect from="b.y" to="s.u2"/><log signal="s.y"/></diagram>\n' >f0.xml
    for i in $(seq 1 $((n - 1))); do
        if [ "$i" -eq $((n - 1)) ]; then
            {
                printf '<diagram schema="1" name="f%d"><inport name="u"/><outport name="y"/>\n' "$i"
                for k in $(seq 1 "$g"); do printf '<block name="g%d" type="Gain"/>\n' "$k"; done
                printf '<connect from="u" to="g1.u"/>\n'
                for k in $(seq 2 "$g"); do printf '<connect from="g%d.y" to="g%d.u"/>\n' $((k - 1)) "$k"; done
                printf '<connect from="g%d.y" to="y"/></diagram>\n' "$g"
            } >"f$i.xml"
        else
            printf '<diagram schema="1" name="f%d"><inport name="u"/><outport name="y"/>
<subsystem name="a" src="f%d.xml"/><subsystem name="b" src="f%d.xml"/>
<block name="s" type="Sum"><param name="signs" value="++"/></block>
<connect from="u" to="a.u"/><connect from="u" to="b.u"/>
<connect from="a.y" to="s.u1"/><connect from="b.y" to="s.u2"/><connect from="s.y" to="y"/></diagram>\n' \
                "$i" $((i + 1)) $((i + 1)) >"f$i.xml"
        fi
    done
}
mkdir chainbig chain10
(cd chainbig && chain 10 100)
(cd chain10 && chain 10 1)
expect 2 "the diagram instantiates more than 50000 blocks.*exceeds the limit blocks = 5e+04 (raise it with --limit blocks=N)" \
    "$limber" check chainbig/f0.xml
expect 0 "" "$limber" check chain10/f0.xml
expect 2 "exceeds the limit blocks = 1000" "$limber" check chain10/f0.xml --limit blocks=1000
expect 2 "exceeds the limit blocks = 1000" "$limber" run chain10/f0.xml --limit blocks=1000
expect 0 "" "$limber" run chain10/f0.xml --limit blocks=2000 -o chain.csv

# 4. Expression work: per parameter and per diagram, raised and lowered (a product of two
#    100 x 100 matrices counts 1e6, and each of its three values 1e4). The default stops
#    ones(2048)*ones(2048) (8.6e9) and eye(2048)^1e300 before the work; smaller operands that
#    still pass it (1.25e8 and 2e9) trip the same check without making 32 MB matrices first.
par() {
    echo '<diagram schema="1" name="p"><parameters>'
    local i
    for i in $(seq 1 "$1"); do echo "<param name=\"A$i\" value=\"$2\"/>"; done
    echo '</parameters><simulation stop_time="1" solver="rk4" step="0.5"/>'
    echo '<block name="c" type="Constant"/><log signal="c.y"/></diagram>'
}
par 1 'ones(100)*ones(100)' >flops1.xml
par 10 'ones(100)*ones(100)' >flops10.xml
expect 0 "" "$limber" check flops1.xml
expect 2 "evaluating it takes more than the limit expr_flops = 1e+05 operations (raise it with --limit expr_flops=N)" \
    "$limber" check flops1.xml --limit expr_flops=1e5
expect 2 "parameter 'A7'.*the limit expr_flops_total = 7e+06 operations (raise it with --limit expr_flops_total=N)" \
    "$limber" check flops10.xml --limit expr_flops_total=7e6
expect 2 "evaluating it takes more than the limit expr_flops = 1e+08" "$limber" check \
    "$(par 1 'ones(500)*ones(500)' >mm.xml; echo mm.xml)"
expect 2 "evaluating it takes more than the limit expr_flops = 1e+08" "$limber" run \
    "$(par 1 'eye(100)^1e300' >mp.xml; echo mp.xml)"

# 5. Memory of parameters: 200 zeros(2048) in 9 KB would take 6.7 GB; the default (1 GiB) stops
#    them at the 32nd, after allocating 1 GiB, so here a low limit stops smaller ones at the
#    third (test_limits.c holds the default and the same check through the API).
par 200 'zeros(1024)' >zeros.xml
expect 2 "parameter 'A3' 'zeros(1024)': its value (1024x1024) brings the parameters past the limit memory = 2e+07 bytes (raise it with --limit memory=N)" \
    "$limber" check zeros.xml --limit memory=2e7

# 6. Output bytes, estimated before the run: refused by run, check and mc alike, and raised.
cat >out.xml <<'XML'
<diagram schema="1" name="out"><simulation stop_time="10" solver="rk4" step="1e-3"/>
<block name="c" type="Constant"/><log signal="c.y"/></diagram>
XML
for cmd in check run; do
    expect 2 "the output would take about 5e+05 bytes (1e+04 rows of 2 values at up to 25 bytes each): that exceeds the limit output_bytes = 1e+05 (raise it with --limit output_bytes=N)" \
        "$limber" $cmd out.xml --limit output_bytes=1e5
done
expect 2 "exceeds the limit output_bytes = 1e+05" "$limber" mc out.xml --runs 2 -o mcdir \
    --limit output_bytes=1e5
[ -e mcdir/run_0.csv ] && bad "mc wrote a run past the output limit"
expect 0 "" "$limber" run out.xml --limit output_bytes=1e6 -o out.csv
checks=$((checks + 1))
[ "$(wc -l <out.csv)" = 10002 ] || bad "the run within the raised limit wrote $(wc -l <out.csv) lines"

# 7. Bad --limit values are usage errors.
expect 2 "--limit 'bogus=1' is not NAME=VALUE with NAME one of blocks, expr_flops" \
    "$limber" check out.xml --limit bogus=1
expect 2 "--limit memory needs a positive number or 'none', got '0'" \
    "$limber" run out.xml --limit memory=0
expect 2 "--limit needs a value" "$limber" mc out.xml --runs 1 --limit

# 8. The growth watchdog: fixed-step rk4 at h = 0.01 on x' = -1000 x returns 8e73 with exit 0
#    (documented: only non-finite values stop a run by themselves); --max-abs stops it.
cat >stiff.xml <<'XML'
<diagram schema="1" name="stiff"><simulation stop_time="0.3" solver="rk4" step="0.01"/>
<block name="x" type="Integrator"><param name="x0" value="1"/></block>
<block name="k" type="Gain"><param name="K" value="-1000"/></block>
<connect from="x.y" to="k.u"/><connect from="k.y" to="x.u"/><log signal="x.y"/></diagram>
XML
expect 0 "" "$limber" run stiff.xml -o stiff.csv
checks=$((checks + 1))
tail -n 1 stiff.csv | grep -q '^0.3,8.25[0-9]*e+73$' || bad "stiff rk4 without watchdog: $(tail -n 1 stiff.csv)"
expect 1 "simulation stopped at t = 0.02: output 'y' (element 1) of block 'k' (Gain) is -8.4681e+07, beyond max_abs = 1e+06" \
    "$limber" run stiff.xml --max-abs 1e6 -o stiff.csv
expect 1 "simulation stopped at t = 0.01: output 'y' (element 1) of block 'k' (Gain) is -291000, beyond max_abs = 10000" \
    "$limber" run stiff.xml --max-abs 1e4 -o stiff.csv
# x' = x from 1: the state passes 1e6 at t = ln(1e6) = 13.8, the first step after it names it.
cat >grow.xml <<'XML'
<diagram schema="1" name="grow"><simulation stop_time="30" solver="rk4" step="0.1"/>
<block name="x" type="Integrator"><param name="x0" value="1"/></block>
<connect from="x.y" to="x.u"/><log signal="x.y"/></diagram>
XML
expect 1 "simulation stopped at t = 13.9[0-9]*: continuous state 1 of block 'x' (Integrator) is 1.08[0-9e+]*, beyond max_abs = 1e+06" \
    "$limber" run grow.xml --max-abs 1e6 -o grow.csv
expect 2 "--max-abs needs a positive bound" "$limber" run stiff.xml --max-abs -1
expect 1 "beyond max_abs = 1e+06" "$limber" mc stiff.xml --runs 1 -o mcstiff --max-abs 1e6
expect 2 "--max-abs needs a finite number" "$limber" run stiff.xml --max-abs nan

# 9. The solvers' memory and the delay histories count in memory. bdf-dq's dense Newton matrix
#    and its saved copy for 400 states are 2 * 400^2 * 8 bytes, with the dense LU's pivots and
#    the columns' pointers 2,569,600: refused by check and run before the run, before anything
#    is allocated; under the default limit the same diagram runs; with --solver rk4 too.
cat >jac.xml <<'XML'
<diagram schema="1" name="jac"><simulation stop_time="1" solver="bdf-dq"/>
<block name="x" type="Integrator"><param name="x0" value="ones(400,1)"/></block>
<block name="k" type="Gain"><param name="K" value="-1"/></block>
<connect from="x.y" to="k.u"/><connect from="k.y" to="x.u"/><log signal="x.y"/></diagram>
XML
for cmd in check "run -o jac.csv"; do
    # shellcheck disable=SC2086
    expect 2 "jac.xml:1:32: error: the solver bdf-dq would need 2.625e+06 bytes for 400 states, 2.57e+06 of them for its dense Newton matrices, on top of .* bytes of buffers and parameters: that exceeds the limit memory = 2e+06 (raise it with --limit memory=N)" \
        "$limber" $cmd jac.xml --limit memory=2e6
done
checks=$((checks + 1))
[ -e jac.csv ] && bad "a run refused before it started left jac.csv"
expect 0 "" "$limber" run jac.xml --limit memory=2e6 --solver rk4 --step 0.01 -o jac.csv
expect 0 "" "$limber" check jac.xml
expect 0 "" "$limber" run jac.xml -o jac.csv
# bdf with the blocks' Jacobian: the structure (a dense Gain) is known only when a run starts;
# check works it out as the run does and refuses as the run does.
# 200 states: 2 * 200^2 * 8 + 3 * 200 * 8 = 644,800 bytes of dense matrices.
sed 's/bdf-dq/bdf/; s/ones(400,1)/ones(200,1)/; s/value="-1"/value="-eye(200)"/' jac.xml >jacb.xml
for cmd in check "run -o jacb.csv"; do
    # shellcheck disable=SC2086
    expect 2 "the solver bdf would need .* bytes for 200 states, 6.448e+05 of them for its dense Newton matrices, on top of .* assembling its Jacobian: that exceeds the limit memory = 1e+06" \
        "$limber" $cmd jacb.xml --limit memory=1e6
done
expect 0 "" "$limber" check jacb.xml
# A transport delay of 10 s on 100 values, rk4 at 1e-3: its history doubles from 64 records of
# 101 doubles (after an 88-byte header); at t = 2.048 the 2049th record would double 2048 to
# 4096 (1,654,872 to 3,309,656 bytes), past 2e6. The run stops there, exit 2, with the rows
# up to t = 2 whole and a sidecar that says why; under the default limit it completes.
cat >delay.xml <<'XML'
<diagram schema="1" name="delay"><simulation stop_time="5" solver="rk4" step="1e-3" output_step="0.1"/>
<block name="c" type="Constant"><param name="value" value="ones(100,1)"/></block>
<block name="d" type="TransportDelay"><param name="delay" value="10"/></block>
<connect from="c.y" to="d.u"/><log signal="d.y"/></diagram>
XML
msg="delay.xml:3:1: error: block 'd' (TransportDelay): at t = 2.048 its buffer would grow from 1.655e+06 to 3.31e+06 bytes, the run's memory to 3.3[0-9e+]* bytes: that exceeds the limit memory = 2e+06 (raise it with --limit memory=N)"
expect 2 "$msg" "$limber" run delay.xml -o delay.csv --limit memory=2e6
checks=$((checks + 1))
[ "$(wc -l <err)" = 1 ] || bad "the refused delay printed more than its one line: $(cat err)"
[ "$(wc -l <delay.csv)" = 22 ] && [ "$(tail -n 1 delay.csv | cut -d, -f1)" = 2 ] &&
    awk -F, 'NF != 101 { exit 1 }' delay.csv && [ "$(tail -c 1 delay.csv | od -An -c | tr -d ' ')" = '\n' ] ||
    bad "the refused delay's CSV is not the 21 whole rows up to t = 2: $(wc -l <delay.csv) lines"
grep -q '"complete": false' delay.stats.json && grep -q '"exit_code": 2,' delay.stats.json &&
    grep -q "at t = 2.048 its buffer would grow" delay.stats.json ||
    bad "the refused delay's sidecar: $(cat delay.stats.json)"
expect 0 "" "$limber" run delay.xml -o delay.csv
checks=$((checks + 1))
[ "$(wc -l <delay.csv)" = 52 ] || bad "the delay under the default limit wrote $(wc -l <delay.csv) lines"

echo "cli_limits: $checks checks"
exit $fail
