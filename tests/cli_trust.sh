#!/usr/bin/env bash
# A stranger's tarball (docs/security.md): a diagram, an evil .so beside it (its constructor
# writes a marker file; it has no limber_library symbol) and src= attributes pointing outside
# the diagram's folder, run with default settings from inside the unpacked folder. limber must
# load no code, open nothing outside the folder, and say why in one line each, with exit 2.
# "Opens nothing" is observed with a FIFO outside: a writer blocked on it finishes its open only
# if some process opens the FIFO for reading.
set -u
limber=$1
build=$(cd "$(dirname "$limber")" && pwd)
limber=$build/$(basename "$limber")
evil=$build/tests/plugins/evil.so
tmp=$(mktemp -d)
writer=
trap '[ -n "$writer" ] && kill "$writer" 2>/dev/null; rm -rf "$tmp"' EXIT
fail=0
out=$tmp/outside
tb=$tmp/tarball
mkdir -p "$out" "$tb/lib" "$tb/adir"
export LIMBER_EVIL_MARKER=$tmp/marker
unset LIMBER_PLUGIN_PATH

sub() { # a subsystem file: y = 2 u
    cat >"$1" <<'XML'
<diagram schema="1" name="sub">
  <inport name="u"/><outport name="y"/>
  <block name="g" type="Gain"><param name="K" value="2"/></block>
  <connect from="u" to="g.u"/><connect from="g.y" to="y"/>
</diagram>
XML
}
diagram() { # diagram FILE SRC [USE]: one subsystem from SRC, optionally a <use library>
    {
        echo '<diagram schema="1" name="stranger">'
        [ -n "${3:-}" ] && echo "  <use library=\"$3\"/>"
        echo '  <simulation stop_time="0.2" solver="euler" step="0.1"/>'
        echo '  <block name="c" type="Constant"><param name="value" value="1"/></block>'
        echo "  <subsystem name=\"s\" src=\"$2\"/>"
        echo '  <connect from="c.y" to="s.u"/>'
        echo '  <log signal="s.y"/>'
        echo '</diagram>'
    } >"$1"
}
sub "$out/secret.xml"
sub "$tb/lib/inner.xml"
mkfifo "$out/fifo.xml" "$tb/pipe.xml"
cp "$evil" "$tb/evil.so"
ln -s ../outside/secret.xml "$tb/link_secret.xml"
ln -s ../outside/missing.xml "$tb/link_missing.xml"
diagram "$tb/diagram.xml" ../outside/fifo.xml evil
diagram "$tb/abs.xml" "$out/secret.xml"
diagram "$tb/dotdot.xml" lib/../../outside/secret.xml
diagram "$tb/link_secret_d.xml" link_secret.xml
diagram "$tb/link_missing_d.xml" link_missing.xml
diagram "$tb/pipe_d.xml" pipe.xml
diagram "$tb/dir_d.xml" adir
diagram "$tb/inner_d.xml" lib/inner.xml
diagram "$tb/uses.xml" lib/inner.xml evil
diagram "$tb/outside_ok.xml" ../outside/secret.xml

# expect RC MESSAGE ARGS...: run limber in the tarball folder (under a 20 s timeout: a hang is a
# failure); standard error must be exactly MESSAGE, one line.
expect() {
    local want_rc=$1 want_msg=$2 got_msg got_rc
    shift 2
    got_msg=$(cd "$tb" && timeout 20 "$limber" "$@" 2>&1 >/dev/null)
    got_rc=$?
    if [ "$got_rc" != "$want_rc" ] || [ "$got_msg" != "$want_msg" ]; then
        echo "FAIL: limber $* (in the tarball)"
        echo "  expected (exit $want_rc): $want_msg"
        echo "  got      (exit $got_rc): $got_msg"
        fail=1
    fi
}
outside_msg() { # FILE LINE COL SRC
    echo "$1:$2:$3: error: '$4' is outside the diagram's folder: limber reads subsystem files only inside the folder of the diagram it was given (--allow-path DIR adds one)"
}

# 1. The tarball as shipped: its src= names a FIFO outside; refused before any look-up. A writer
#    waits on the FIFO: it gets past its open only if limber opens the FIFO.
( exec 3>"$out/fifo.xml"; echo opened >"$tmp/fifo_opened" ) &
writer=$!
sleep 0.3
for cmd in check run; do
    expect 2 "$(outside_msg diagram.xml 5 23 ../outside/fifo.xml)" $cmd diagram.xml
done
sleep 0.3
if [ -e "$tmp/fifo_opened" ]; then
    echo "FAIL: limber opened the FIFO outside the diagram's folder"
    fail=1
fi
kill "$writer" 2>/dev/null
wait "$writer" 2>/dev/null
writer=

# 2. Outside by its text: absolute, or through ../ (no file is looked at).
expect 2 "$(outside_msg abs.xml 4 23 "$out/secret.xml")" check abs.xml
expect 2 "$(outside_msg dotdot.xml 4 23 lib/../../outside/secret.xml)" check dotdot.xml

# 3. Out through a symbolic link: the answer of a missing file, whether the target exists or
#    not (a diagram cannot probe the disk).
expect 2 "link_secret_d.xml:4:23: error: cannot open 'link_secret.xml': No such file or directory" \
    check link_secret_d.xml
expect 2 "link_missing_d.xml:4:23: error: cannot open 'link_missing.xml': No such file or directory" \
    check link_missing_d.xml

# 4. Inside but not a regular file: refused at once, no hang on the FIFO.
expect 2 "pipe_d.xml:4:23: error: cannot read 'pipe.xml': not a regular file (a diagram is read from a file)" \
    run pipe_d.xml
expect 2 "dir_d.xml:4:23: error: cannot read 'adir': not a regular file (a diagram is read from a file)" \
    check dir_d.xml
expect 2 "limber: error: cannot read '/dev/stdin': not a regular file (a diagram is read from a file)" \
    check /dev/stdin </dev/null

# 5. The evil .so beside the diagram: never found with default settings, nor through a relative
#    LIMBER_PLUGIN_PATH entry; refused unloaded from its symbol table even when the user puts
#    the folder on the path. The marker file of its constructor never appears.
expect 2 "uses.xml:2:3: error: library 'evil' is not on the plugin search path: the path is empty (set LIMBER_PLUGIN_PATH)" \
    run uses.xml
LIMBER_PLUGIN_PATH=. expect 2 "uses.xml:2:3: error: library 'evil' is not on the plugin search path: no evil.so in . (ignored: not absolute)" \
    run uses.xml
LIMBER_PLUGIN_PATH=$tb expect 2 "$tb/evil.so: error: not a limber plugin: it exports no 'limber_library' symbol (a const lb_library)" \
    run uses.xml
expect 2 "evil.so: error: not a limber plugin: it exports no 'limber_library' symbol (a const lb_library)" \
    run --plugin evil.so inner_d.xml
if [ -e "$LIMBER_EVIL_MARKER" ]; then
    echo "FAIL: evil.so ran code"
    fail=1
fi

# 6. What stays allowed: a src= inside the folder tree runs; a folder outside once the user
#    allows it with --allow-path.
expect 0 "" run inner_d.xml
expect 2 "$(outside_msg outside_ok.xml 4 23 ../outside/secret.xml)" run outside_ok.xml
expect 0 "" run --allow-path "$out" outside_ok.xml
expect 0 "" check --allow-path ../outside outside_ok.xml
expect 2 "limber: error: --allow-path '$tmp/nowhere': not a folder" run --allow-path "$tmp/nowhere" inner_d.xml

exit $fail
