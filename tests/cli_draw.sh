#!/usr/bin/env bash
# limber draw: the drawing of a diagram shows every block and every connection of its file. The
# expected counts are read from the XML files themselves (python's xml.etree, following src=
# into the subsystem files), the drawn ones from Graphviz's SVG (its node and edge groups, which
# carry the class limber gives them). Also: ports as table cells, signal names on the edges,
# algebraic loops and logged signals marked, PNG and PDF by extension, errors with exit 2.
set -u
limber=$1
src=$(cd "$2" && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# Under the sanitizer build: the graphics libraries' own lifetime caches are not limber's leaks.
export LSAN_OPTIONS="suppressions=$src/tests/lsan-graphics.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
fail=0
py=/usr/bin/python3
[ -x "$py" ] || py=python3
check() { # check DESCRIPTION COMMAND...: fail when the command fails
    local what=$1
    shift
    if ! "$@"; then
        echo "FAIL: $what"
        fail=1
    fi
}

# expected FILE DEPTH: "blocks ports connections logs" the file holds, subsystems opened DEPTH
# levels deep (a closed subsystem counts as one block, its insides not at all).
expected() {
    "$py" - "$@" <<'PY'
import os, sys, xml.etree.ElementTree as ET
def walk(scope, folder, level, depth, top):
    blocks = ports = conns = 0
    if not top:
        ports += len(scope.findall("inport")) + len(scope.findall("outport"))
    for c in scope.findall("connect"):
        conns += len(c.get("to").split())
    blocks += len(scope.findall("block"))
    for s in scope.findall("subsystem"):
        if level >= depth:
            blocks += 1
            continue
        body, f = s, folder
        if s.get("src"):
            path = os.path.join(folder, s.get("src"))
            body, f = ET.parse(path).getroot(), os.path.dirname(path)
        b, p, c = walk(body, f, level + 1, depth, False)
        blocks, ports, conns = blocks + b, ports + p, conns + c
    return blocks, ports, conns
path, depth = sys.argv[1], int(sys.argv[2])
root = ET.parse(path).getroot()
b, p, c = walk(root, os.path.dirname(path), 0, depth, True)
print(b, p, c, len(root.findall("log")))
PY
}

# drawn SVG: "blocks ports connections logs" in the drawing, then the feedback edges, the
# blocks of algebraic loops and the edges between them.
drawn() {
    "$py" - "$1" <<'PY'
import sys, xml.etree.ElementTree as ET
S = "{http://www.w3.org/2000/svg}"
root = ET.parse(sys.argv[1]).getroot()
cls = [g.get("class", "").split() for g in root.iter(S + "g")]
def n(*want):
    return sum(1 for c in cls if all(w in c for w in want))
print(n("node", "block"), n("node", "inport") + n("node", "outport"), n("edge", "connection"),
      n("node", "log"))
print(n("edge", "feedback"), n("node", "algebraic-loop"), n("edge", "algebraic-loop"))
PY
}

svg_texts() {
    "$py" - "$1" <<'PY'
import sys, xml.etree.ElementTree as ET
for t in ET.parse(sys.argv[1]).getroot().iter("{http://www.w3.org/2000/svg}text"):
    print("".join(t.itertext()))
PY
}

# ---- Fig. 1: every block and connection, at every depth ----------------------------------------
f1=$src/diagrams/paper_fig1.xml
for depth in 0 1 2; do
    "$limber" draw "$f1" --depth $depth -o "$dir/f1_$depth.svg" 2>"$dir/err"
    check "draw --depth $depth exits 0" [ $? -eq 0 ]
    check "draw --depth $depth: Graphviz says nothing" [ ! -s "$dir/err" ]
    want=$(expected "$f1" $depth)
    got=$(drawn "$dir/f1_$depth.svg" | sed -n 1p)
    check "Fig. 1 depth $depth: blocks ports connections logs drawn = in the file ($want; got $got)" \
        [ "$got" = "$want" ]
done
# The default opens every subsystem: the same as the deepest.
"$limber" draw "$f1" -o "$dir/f1.svg"
check "default depth: all open" [ "$(drawn "$dir/f1.svg" | sed -n 1p)" = "$(expected "$f1" 99)" ]
# The counter itself, against grep on the file: top-level blocks and subsystems, connection
# targets (each to="a b" is two), logs.
nb=$(($(grep -c '^  <block ' "$f1") + $(grep -c '^  <subsystem ' "$f1")))
nc=$(grep -o '<connect from="[^"]*" to="[^"]*"' "$f1" | sed 's/.*to="//; s/"$//' | wc -w)
check "the counter agrees with grep at depth 0" \
    [ "$(expected "$f1" 0)" = "$nb 0 $nc $(grep -c '<log ' "$f1")" ]
texts=$(svg_texts "$dir/f1.svg")
for t in body RigidBodyPitch theta alpha Fx Fz My beam FlexBeam slope_s w_ddot_s delta_ddot \
    "gust (subsystems/disturbance.xml)" W_stab BandLimitedWhiteNoise u1 u2 u3; do
    check "Fig. 1 drawing: text '$t'" grep -qxF -- "$t" <<<"$texts"
done
# The control loop closes through the vehicle: feedback edges are marked; no algebraic loop.
fb=$(drawn "$dir/f1.svg" | sed -n 2p)
check "Fig. 1: feedback edges marked, no algebraic loop ($fb)" \
    bash -c "read f b e <<<'$fb'; [ \$f -gt 0 ] && [ \$b = 0 ] && [ \$e = 0 ]"

# ---- an algebraic loop: sum -> cube -> sum -----------------------------------------------------
"$limber" draw "$src/diagrams/implicit_loop.xml" -o "$dir/loop.svg"
check "implicit_loop: every block and connection" \
    [ "$(drawn "$dir/loop.svg" | sed -n 1p)" = "$(expected "$src/diagrams/implicit_loop.xml" 9)" ]
check "implicit_loop: its 2 blocks and 2 edges highlighted" \
    bash -c "[ \"\$(echo '$(drawn "$dir/loop.svg" | sed -n 2p)' | cut -d' ' -f2-)\" = '2 2' ]"

# ---- formats ----------------------------------------------------------------------------------
"$limber" draw "$f1" --depth 0 -o "$dir/f1.png"
check "PNG by extension" [ "$(od -An -tx1 -N8 "$dir/f1.png" | tr -d ' \n')" = "89504e470d0a1a0a" ]
"$limber" draw "$f1" --depth 0 -o "$dir/f1.pdf"
check "PDF by extension" [ "$(head -c 5 "$dir/f1.pdf")" = "%PDF-" ]
cp "$src/diagrams/second_order.xml" "$dir/so.xml"
"$limber" draw "$dir/so.xml"
check "default output: FILE.svg" [ -s "$dir/so.svg" ]

# ---- errors -----------------------------------------------------------------------------------
expect_error() { # expect_error MESSAGE ARGS...
    local want=$1 got rc
    shift
    got=$("$limber" draw "$@" 2>&1 >/dev/null)
    rc=$?
    if [ $rc -ne 2 ] || [ "$got" != "$want" ]; then
        echo "FAIL: limber draw $*"
        echo "  expected (exit 2): $want"
        echo "  got      (exit $rc): $got"
        fail=1
    fi
}
expect_error "limber draw: cannot tell the format of '$dir/x.gif': name it .svg, .png or .pdf" \
    "$f1" -o "$dir/x.gif"
check "no file for an unknown format" [ ! -e "$dir/x.gif" ]
expect_error "limber draw: --depth needs a whole number from 0 to 1000, got '1.5'" \
    "$f1" --depth 1.5
expect_error "limber draw: cannot write '$dir/no/x.svg': No such file or directory" \
    "$f1" -o "$dir/no/x.svg"
got=$("$limber" draw "$dir/missing.xml" -o "$dir/m.svg" 2>&1)
check "a missing diagram: exit 2" [ $? -eq 2 ]
check "a missing diagram: no drawing" [ ! -e "$dir/m.svg" ]
exit $fail
