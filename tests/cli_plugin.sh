#!/usr/bin/env bash
# Plugin loading from the CLI: every refusal names the file and exits with 2 from run, check,
# blocks and test-block; a good plugin lists and runs like a built-in; a diagram's <use> is found
# on LIMBER_PLUGIN_PATH only. The plugins are built from tests/plugins/*.c by tests/CMakeLists.
set -u
limber=$1
build=$(cd "$(dirname "$limber")" && pwd)
plugins=$build/tests/plugins
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

cat > "$tmp/uses.xml" <<'XML'
<diagram schema="1" name="uses">
  <use library="good"/>
  <simulation stop_time="0.2" solver="euler" step="0.1" output_step="0.1"/>
  <block name="c" type="Constant"><param name="value" value="1.5"/></block>
  <block name="g" type="test.Gain"><param name="k" value="3"/></block>
  <connect from="c.y" to="g.u"/>
  <log signal="g.y" name="y"/>
</diagram>
XML
sed '/<use/d' "$tmp/uses.xml" > "$tmp/plain.xml"

# expect RC MESSAGE COMMAND...: exit code and standard error must be exactly these.
expect() {
    local want_rc=$1 want_msg=$2
    shift 2
    local got_msg got_rc
    got_msg=$("$@" 2>&1 >/dev/null)
    got_rc=$?
    if [ "$got_rc" != "$want_rc" ] || [ "$got_msg" != "$want_msg" ]; then
        echo "FAIL: $*"
        echo "  expected (exit $want_rc): $want_msg"
        echo "  got      (exit $got_rc): $got_msg"
        fail=1
    fi
}

refused() {
    local so=$plugins/$1.so msg="$plugins/$1.so: error: $2"
    expect 2 "$msg" "$limber" run --plugin "$so" "$tmp/plain.xml"
    expect 2 "$msg" "$limber" check --plugin "$so" "$tmp/plain.xml"
    expect 2 "$msg" "$limber" blocks --plugin "$so"
    expect 2 "$msg" "$limber" test-block --plugin "$so"
}

refused abi_major "the plugin library was built for block ABI 2.0, this limber has ABI 1.2: rebuild it against this limber's headers"
refused no_symbol "not a limber plugin: it exports no 'limber_library' symbol (a const lb_library)"
refused short_size "block type 'test.Short' of library 'short' has struct_size 152, less than the 160 bytes of block ABI 1.0"
refused no_namespace "block type 'Gain2' of library 'bare' has no namespace: plugin types are named 'namespace.Type' (for example 'bare.Gain2')"
expect 2 "$plugins/duplicate.so: error: block type 'test.Gain' is defined twice: in $plugins/good.so and in $plugins/duplicate.so" \
    "$limber" run --plugin "$plugins/good.so" --plugin "$plugins/duplicate.so" "$tmp/plain.xml"
expect 2 "$tmp/nothing.so: error: cannot load plugin: $tmp/nothing.so: cannot open shared object file: No such file or directory" \
    "$limber" blocks --plugin "$tmp/nothing.so"
expect 2 "limber run: --plugin needs a value" "$limber" run "$tmp/plain.xml" --plugin

# A built-in block's own file built unchanged as a plugin (tests/plugins/aero_atmosphere.c):
# the plugin's aerotest.Atmosphere gives the built-in Atmosphere's CSV byte for byte.
for ty in Atmosphere aerotest.Atmosphere; do
    cat >"$tmp/atm_$ty.xml" <<EOF
<diagram schema="1" name="atm">
  <simulation stop_time="80" solver="rk4" step="1" output_step="5"/>
  <block name="h" type="Ramp"><param name="slope" value="1000"/><param name="initial" value="-2000"/></block>
  <block name="atm" type="$ty"/>
  <connect from="h.y" to="atm.h"/>
  <log signal="atm.rho"/><log signal="atm.p"/><log signal="atm.T"/><log signal="atm.a"/>
</diagram>
EOF
done
if ! "$limber" run "$tmp/atm_Atmosphere.xml" >"$tmp/atm_builtin.csv" ||
    ! "$limber" run --plugin "$plugins/aero_atmosphere.so" "$tmp/atm_aerotest.Atmosphere.xml" \
        >"$tmp/atm_plugin.csv" || ! cmp -s "$tmp/atm_builtin.csv" "$tmp/atm_plugin.csv" ||
    [ "$(wc -l <"$tmp/atm_plugin.csv")" != 18 ]; then
    echo "FAIL: the built-in Atmosphere built as a plugin differs from the built-in"
    fail=1
fi
"$limber" test-block --plugin "$plugins/aero_atmosphere.so" >/dev/null ||
    { echo "FAIL: conformance of the Atmosphere plugin"; fail=1; }

# <use>: only the search path, and the error lists it.
expect 2 "$tmp/uses.xml:2:3: error: library 'good' is not on the plugin search path: no good.so in /nowhere, $tmp" \
    env LIMBER_PLUGIN_PATH="/nowhere:$tmp" "$limber" check "$tmp/uses.xml"
expect 2 "$tmp/uses.xml:2:3: error: library 'good' is not on the plugin search path: the path is empty (set LIMBER_PLUGIN_PATH)" \
    env -u LIMBER_PLUGIN_PATH "$limber" run "$tmp/uses.xml"
out=$(LIMBER_PLUGIN_PATH="/nowhere:$plugins" "$limber" run "$tmp/uses.xml")
if [ "$out" != "$(printf 'time,y\n0,4.5\n0.1,4.5\n0.2,4.5')" ]; then
    echo "FAIL: run with <use library=\"good\"/> on LIMBER_PLUGIN_PATH gave: $out"
    fail=1
fi
# --plugin instead of the search path satisfies the <use> too.
"$limber" check --plugin "$plugins/good.so" "$tmp/uses.xml" >/dev/null || { echo "FAIL: check --plugin"; fail=1; }

# A good plugin's types are listed and described like built-ins, and pass the suite.
"$limber" blocks --plugin "$plugins/good.so" | grep -q '^test.Gain  *y = k u (a test plugin)$' ||
    { echo "FAIL: blocks --plugin does not list test.Gain"; fail=1; }
"$limber" blocks test.Gain --plugin "$plugins/good.so" | grep -q 'k  *real  *default 2' ||
    { echo "FAIL: blocks test.Gain --plugin"; fail=1; }
"$limber" test-block --plugin "$plugins/good.so" > "$tmp/tb.txt"
rc=$?
if [ $rc != 0 ] || ! grep -q "pass: .* 0 failed, 0 skipped" "$tmp/tb.txt"; then
    echo "FAIL: test-block --plugin good.so (exit $rc)"; cat "$tmp/tb.txt"; fail=1
fi
[ $fail = 0 ] && echo "cli_plugin: ok"
exit $fail
