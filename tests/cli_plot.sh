#!/usr/bin/env bash
# limber plot, checked as a reader would look at the pictures: the PNG is decoded (every chunk's
# CRC, zlib, the PNG row filters) and its pixels looked at; the SVG is parsed (xml.etree): the
# panels are its y axis labels (the only vertical text), the curves its long polylines of the
# palette's colours, the labels and legends its text. The Fig. 1 run is drawn as the README
# shows it, under 150 kB. Errors exit with 2 and leave no image.
set -u
limber=$(cd "$(dirname "$1")" && pwd)/$(basename "$1") # absolute: some checks run elsewhere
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
bytes() { # bytes FILE OFFSET COUNT: the bytes as hex, space separated
    od -An -tx1 -v -j "$2" -N "$3" "$1" | tr -s ' \n' ' ' | sed 's/^ //; s/ $//'
}
be32() { # be32 FILE OFFSET: a big-endian 32-bit number
    local h
    h=$(od -An -tx1 -v -j "$2" -N 4 "$1" | tr -d ' \n')
    echo $((16#$h))
}
hexdump_all() {
    od -An -tx1 -v "$1" | tr -s ' \n' ' '
}

# png_pixels FILE RGBHEX...: decode the PNG (RGB or RGBA, 8 bits, no interlace) and print
# "W H" then, per colour asked for, how many pixels have it within 60 in each channel (an
# antialiased line's core, not its faint edges).
png_pixels() {
    "$py" - "$@" <<'PY'
import struct, sys, zlib
d = open(sys.argv[1], "rb").read()
assert d[:8] == b"\x89PNG\r\n\x1a\n"
i, idat = 8, b""
while i < len(d):
    n, = struct.unpack(">I", d[i:i + 4])
    t, body = d[i + 4:i + 8], d[i + 8:i + 8 + n]
    assert struct.unpack(">I", d[i + 8 + n:i + 12 + n])[0] == zlib.crc32(t + body), t
    if t == b"IHDR":
        w, h, depth, ctype, _, _, lace = struct.unpack(">IIBBBBB", body)
        assert depth == 8 and ctype in (2, 6) and lace == 0, (depth, ctype, lace)
        bpp = 3 if ctype == 2 else 4
    if t == b"IDAT":
        idat += body
    i += 12 + n
raw = zlib.decompress(idat)
stride = w * bpp
assert len(raw) == (stride + 1) * h
rows, prev = [], bytearray(stride)
for y in range(h):
    f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    for x in range(stride):  # the five PNG filters (ISO/IEC 15948, 9.2)
        a = line[x - bpp] if x >= bpp else 0
        b, c = prev[x], prev[x - bpp] if x >= bpp else 0
        if f == 1: line[x] = (line[x] + a) & 255
        elif f == 2: line[x] = (line[x] + b) & 255
        elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        else: assert f == 0, f
    rows.append(bytes(line))
    prev = line
print(w, h)
for col in sys.argv[2:]:
    want = bytes.fromhex(col)
    print(sum(1 for r in rows for x in range(w)
              if max(abs(r[x * bpp + k] - want[k]) for k in range(3)) <= 60))
PY
}

# svg_query FILE WHAT: print what the SVG shows. labels: the vertical texts (the panels' y axis
# labels), one a line, top to bottom; texts: every text; curves: the distinct colours of the
# polylines of more than 20 points (the curves, not ticks or the grid); segments COLOUR: the
# number of segments of that colour's polylines that are neither horizontal nor vertical.
svg_query() {
    "$py" - "$@" <<'PY'
import sys, xml.etree.ElementTree as ET
S = "{http://www.w3.org/2000/svg}"
root = ET.parse(sys.argv[1]).getroot()
what = sys.argv[2]
texts = [("".join(t.itertext()), t.get("transform") or "") for t in root.iter(S + "text")]
if what == "labels":
    lab = [(float(tr.split()[-1].rstrip(")")), s) for s, tr in texts
           if tr.startswith("matrix(0.000000 1.000000")]
    for _, s in sorted(lab, reverse=True):  # y grows upwards in PLplot's group
        print(s)
elif what == "texts":
    for s, _ in texts:
        print(s)
elif what == "clear":
    # The gap in px between the y axes' names (rotated) and the left end of the widest tick
    # label, from the SVG's text positions and DejaVu Sans's advances (a digit 0.636 em, '-'
    # 0.361, '.' 0.318, others taken as 0.65); a name's glyphs reach 0.65 em right of its
    # anchor. Negative: a label runs under the name (its minus sign hidden there).
    adv = lambda s: sum(0.636 if c.isdigit() else 0.361 if c == "-" else 0.318 if c == "."
                        else 0.65 for c in s)
    names, ticks = [], []
    for t in root.iter(S + "text"):
        tr = (t.get("transform") or "").replace("matrix(", "").rstrip(")").split()
        fs = float(t.get("font-size"))
        if tr[:2] == ["0.000000", "1.000000"]:
            names.append(float(tr[4]) + 0.65 * fs)
        elif t.get("text-anchor") == "end" and float(tr[4]) < 200:
            ticks.append(float(tr[4]) - adv("".join(t.itertext())) * fs)
    print("%.1f" % (min(ticks) - max(names)))
else:
    lines = [p for p in root.iter(S + "polyline") if len(p.get("points").split()) > 20]
    if what == "curves":
        print(len({p.get("stroke").upper() for p in lines}))
    else:
        slanted = 0
        for p in lines:
            if p.get("stroke").upper() != sys.argv[3].upper():
                continue
            pts = [tuple(map(float, q.split(","))) for q in p.get("points").split()]
            slanted += sum(1 for (x0, y0), (x1, y1) in zip(pts, pts[1:])
                           if abs(x1 - x0) > 0.01 and abs(y1 - y0) > 0.01)
        print(slanted)
PY
}

has_line() { # has_line SVG texts|labels TEXT: one of them is TEXT
    local all
    all=$(svg_query "$1" "$2")
    grep -qxF -- "$3" <<<"$all"
}

"$limber" run "$src/diagrams/second_order.xml" -o "$dir/so.csv" || {
    echo "FAIL: limber run"
    exit 1
}

# ---- PNG: the size asked for, the curve drawn in the first colour -----------------------------
w=640
h=360
"$limber" plot "$dir/so.csv" -o "$dir/so.png" --width $w --height $h --title "step response"
check "plot exits 0" [ $? -eq 0 ]
check "PNG signature" [ "$(bytes "$dir/so.png" 0 8)" = "89 50 4e 47 0d 0a 1a 0a" ]
check "IHDR first" [ "$(bytes "$dir/so.png" 8 8)" = "00 00 00 0d 49 48 44 52" ]
check "IHDR width $w" [ "$(be32 "$dir/so.png" 16)" = $w ]
check "IHDR height $h" [ "$(be32 "$dir/so.png" 20)" = $h ]
check "ends with IEND" [ "$(bytes "$dir/so.png" $(($(wc -c <"$dir/so.png") - 12)) 12)" = \
    "00 00 00 00 49 45 4e 44 ae 42 60 82" ]
# compressed: far below the 691 kB of the raw pixels
check "PNG compressed (< 60 kB)" [ "$(wc -c <"$dir/so.png")" -lt 60000 ]
px=$(png_pixels "$dir/so.png" 1f77b4 ffffff)
check "PNG decodes to ${w}x$h" [ "$(echo "$px" | sed -n 1p)" = "$w $h" ]
# The first curve is blue (31,119,180): at least as many pixels as the steady state y = 1 drawn
# across half the plot.
check "curve colour present" [ "$(echo "$px" | sed -n 2p)" -gt $((w / 4)) ]
check "mostly white background" [ "$(echo "$px" | sed -n 3p)" -gt $((w * h / 2)) ]

# ---- SVG: one panel, labels, one curve ---------------------------------------------------------
"$limber" plot "$dir/so.csv" -o "$dir/so.svg" --title "step response"
check "SVG written" [ -s "$dir/so.svg" ]
check "SVG: one panel, labelled y" [ "$(svg_query "$dir/so.svg" labels)" = "y" ]
check "SVG: time axis with its unit" has_line "$dir/so.svg" texts "time (s)"
check "SVG: title" has_line "$dir/so.svg" texts "step response"
check "SVG: one curve" [ "$(svg_query "$dir/so.svg" curves)" = 1 ]
"$limber" plot "$dir/so.csv" -o "$dir/so.pdf"
check "PDF written" [ "$(head -c 5 "$dir/so.pdf")" = "%PDF-" ]

# Default output name: the CSV's with .png; a vector signal by its name.
rm -f "$dir/so.png"
"$limber" plot "$dir/so.csv" --signals y
check "default output so.png replaces .csv" [ -s "$dir/so.png" ]
awk -F, 'NR == 1 { print "time,y,x[1],x[2]"; next } { print $1 "," $2 "," $1 "," (-$1) }' \
    "$dir/so.csv" >"$dir/v.csv"
"$limber" plot "$dir/v.csv" --signals x -o "$dir/v.svg"
check "vector signal by name: two curves" [ "$(svg_query "$dir/v.svg" curves)" = 2 ]
check "vector signal: both elements in the legend" \
    [ "$(svg_query "$dir/v.svg" texts | grep -cx 'x\[[12]\]')" = 2 ]
"$limber" plot "$dir/v.csv" --signals 'x[2]' -o "$dir/v2.svg"
check "one element of a vector: one curve" [ "$(svg_query "$dir/v2.svg" curves)" = 1 ]

# ---- jumps and stairs ------------------------------------------------------------------------
# An event's two rows at one instant are a vertical jump: every segment is level or vertical.
printf 'time,s\n0,0\n1,0\n1,1\n2,1\n2,0.5\n3,0.5\n' >"$dir/jump.csv"
"$limber" plot "$dir/jump.csv" -o "$dir/jump.svg"
# (PLplot splits nothing this short: the curve is one polyline of 6 points; ask for it by
# colour with a lower bound than the 20 points of svg_query, so count directly.)
check "jump: no slanted segment" "$py" - "$dir/jump.svg" <<'PY'
import sys, xml.etree.ElementTree as ET
r = ET.parse(sys.argv[1]).getroot()
p = [q for q in r.iter("{http://www.w3.org/2000/svg}polyline")
     if q.get("stroke") == "#1F77B4" and len(q.get("points").split()) > 2]  # not the legend
pts = [tuple(map(float, s.split(","))) for q in p for s in q.get("points").split()]
assert len(pts) == 6, pts
assert all(abs(x1 - x0) < 0.01 or abs(y1 - y0) < 0.01 for (x0, y0), (x1, y1) in zip(pts, pts[1:]))
PY
# The discrete controller's u (a DiscreteTransferFcn) is drawn as stairs; y (continuous) not.
"$limber" run "$src/diagrams/discrete_controller.xml" -o "$dir/dc.csv" || fail=1
"$limber" plot "$dir/dc.csv" --diagram "$src/diagrams/discrete_controller.xml" -o "$dir/dc.svg" \
    --panels 'y;u'
check "discrete u as stairs: no slanted segment" [ "$(svg_query "$dir/dc.svg" segments '#FF7F0E')" = 0 ]
check "continuous y: slanted segments" [ "$(svg_query "$dir/dc.svg" segments '#1F77B4')" -gt 10 ]
"$limber" plot "$dir/so.csv" --stairs y -o "$dir/st.svg"
check "--stairs y: no slanted segment" [ "$(svg_query "$dir/st.svg" segments '#1F77B4')" = 0 ]

# ---- ranges and log axes -----------------------------------------------------------------------
"$limber" plot "$dir/so.csv" --xrange 0:5 --yrange -1:2 -o "$dir/r.svg"
ticks=$(svg_query "$dir/r.svg" texts | tr '\n' ' ')
# PLplot writes the x ticks, then the y ticks, then the labels.
check "--xrange 0:5, --yrange -1:2: ticks 0..5, then -1..2" [ "$ticks" = "0 1 2 3 4 5 -1 0 1 2 y time (s) so.csv y " ]
printf 'time,p\n0,0\n1,10\n2,100\n3,1000\n' >"$dir/log.csv"
msg=$("$limber" plot "$dir/log.csv" --logy -o "$dir/log.svg" 2>&1)
check "--logy exits 0" [ $? -eq 0 ]
check "--logy says which values it leaves out" \
    [ "$msg" = "limber plot: 1 values of p are not > 0 and are left out of the log axis" ]
check "--logy: the curve drawn" [ "$(grep -c '#1F77B4' "$dir/log.svg")" -ge 1 ]

# ---- Fig. 1: the README's picture ------------------------------------------------------------
# Run from the source folder so the sidecar's diagram path (as given to run) resolves: the units
# then come without --diagram.
(cd "$src" && "$limber" run diagrams/paper_fig1.xml -o "$dir/f1.csv") || {
    echo "FAIL: limber run paper_fig1"
    exit 1
}
panels='theta,theta_gyro;delta;w_sensor;slosh;W'
(cd "$src" && "$limber" plot "$dir/f1.csv" --panels "$panels" --title "Fig. 1 run" \
    -o "$dir/f1.png" && "$limber" plot "$dir/f1.csv" --panels "$panels" \
    --title "Fig. 1 run" -o "$dir/f1.svg")
check "Fig. 1 plots exit 0" [ $? -eq 0 ]
size=$(wc -c <"$dir/f1.png")
check "Fig. 1 PNG under 150 kB ($size bytes)" [ "$size" -lt 150000 ]
check "Fig. 1 PNG 800 x 850 (5 panels)" [ "$(png_pixels "$dir/f1.png" | sed -n 1p)" = "800 850" ]
want=$(printf '%s\n' "theta, ... (rad)" "delta (rad)" "w_sensor (m)" "slosh (rad, rad/s)" "W (m/s)")
check "Fig. 1 SVG: 5 panels labelled with units" [ "$(svg_query "$dir/f1.svg" labels)" = "$want" ]
check "Fig. 1 SVG: 8 curves" [ "$(svg_query "$dir/f1.svg" curves)" = 8 ]
for t in theta theta_gyro delta 'w_sensor[1]' 'w_sensor[2]' 'slosh[1]' 'slosh[2]' W "time (s)" \
    "Fig. 1 run"; do
    check "Fig. 1 SVG: text '$t'" has_line "$dir/f1.svg" texts "$t"
done
# From another folder the sidecar's relative path does not resolve: a note, no units, one panel.
msg=$(cd "$dir" && "$limber" plot "$dir/f1.csv" --signals theta,W -o "$dir/nounits.svg" 2>&1)
check "sidecar diagram not found: still drawn" [ -s "$dir/nounits.svg" ]
check "sidecar diagram not found: the note" [ "$msg" = "limber plot: note: the run's diagram \
'diagrams/paper_fig1.xml' (from its sidecar) cannot be read (No such file or directory): no \
units; give --diagram" ]
check "sidecar diagram not found: one panel without units" \
    [ "$(svg_query "$dir/nounits.svg" labels)" = "theta, W" ]
# Every signal, one panel per unit: rad, rad/s, kg^0.5 m, "rad, rad/s", m/s, N m, m.
"$limber" plot "$dir/f1.csv" --diagram "$src/diagrams/paper_fig1.xml" -o "$dir/all.svg"
check "all signals: 7 panels, one per unit" [ "$(svg_query "$dir/all.svg" labels | wc -l)" = 7 ]
check "all signals: the unit N m labels a panel" has_line "$dir/all.svg" labels "My_aero, ... (N m)"
check "all signals: a long legend is cut short" \
    [ "$(svg_query "$dir/all.svg" texts | grep -c '^+ [0-9]* more$')" = 1 ]
"$limber" plot "$dir/f1.csv" --signals theta,delta --diagram "$src/diagrams/paper_fig1.xml" \
    -o "$dir/u.svg"
check "same unit: one panel" [ "$(svg_query "$dir/u.svg" labels)" = "theta, delta (rad)" ]

# limber run --plot: the run's CSV drawn with its diagram's units.
"$limber" run "$src/diagrams/paper_fig1.xml" -o "$dir/rp.csv" --plot "$dir/rp.svg"
check "run --plot exits 0" [ $? -eq 0 ]
check "run --plot: one panel per unit" [ "$(svg_query "$dir/rp.svg" labels | wc -l)" = 7 ]
got=$("$limber" run "$src/diagrams/paper_fig1.xml" --plot "$dir/rp2.svg" 2>&1 >/dev/null)
check "run --plot without -o: exit 2" [ $? -eq 2 ]
check "run --plot without -o: the message" \
    [ "$got" = "limber run: --plot draws the CSV the run writes: it needs -o FILE" ]
got=$("$limber" run "$src/diagrams/paper_fig1.xml" -o "$dir/rp3.csv" --plot "$dir/rp.gif" 2>&1)
check "run --plot FILE.gif: exit 2" [ $? -eq 2 ]
check "run --plot FILE.gif: refused before the run" [ ! -e "$dir/rp3.csv" ]
check "run --plot FILE.gif: the message" [ "$got" = "limber run: --plot FILE: name it .png, .svg or .pdf" ]

# ---- limber lti ... --plot: the Fig. 1 loop at two instants --------------------------------------
"$limber" linearize "$src/diagrams/paper_fig1.xml" --at 2,8 --loop law.y -o "$dir/loop.json" \
    2>/dev/null || fail=1
"$limber" lti bode "$dir/loop.json" --at 8 >"$dir/bode.csv" 2>/dev/null
"$limber" lti bode "$dir/loop.json" --at 8 --plot "$dir/bode.svg" >"$dir/bode2.csv" 2>/dev/null
check "lti bode --plot exits 0" [ $? -eq 0 ]
check "lti bode --plot: the table unchanged on stdout" cmp -s "$dir/bode.csv" "$dir/bode2.csv"
check "lti bode --plot: magnitude and phase panels" \
    [ "$(svg_query "$dir/bode.svg" labels | tr '\n' '|')" = "magnitude (dB)|phase (deg)|" ]
check "lti bode --plot: frequency axis" has_line "$dir/bode.svg" texts "frequency (rad/s)"
check "lti bode --plot: two curves" [ "$(svg_query "$dir/bode.svg" curves)" = 2 ]
"$limber" lti nichols "$dir/loop.json" --at 8 --plot "$dir/nichols.svg" >"$dir/nichols.csv" 2>/dev/null
check "lti nichols: the bode table" cmp -s "$dir/bode.csv" "$dir/nichols.csv"
check "lti nichols --plot: magnitude against phase" \
    [ "$(svg_query "$dir/nichols.svg" labels)" = "magnitude (dB)" ]
check "lti nichols --plot: phase axis" has_line "$dir/nichols.svg" texts "phase (deg)"
"$limber" lti poles "$dir/loop.json" --plot "$dir/poles.svg" >/dev/null
check "lti poles --plot: the complex plane" has_line "$dir/poles.svg" texts "Re (1/s)"
check "lti poles --plot: each instant in the legend" \
    [ "$(svg_query "$dir/poles.svg" texts | grep -c '^t = [28] s$')" = 2 ]
"$limber" lti step "$dir/loop.json" --at 8 --t-end 5 --plot "$dir/step.png" >/dev/null
check "lti step --plot: a PNG" [ "$(bytes "$dir/step.png" 0 8)" = "89 50 4e 47 0d 0a 1a 0a" ]
"$limber" lti margins "$dir/loop.json" >"$dir/margins.csv" 2>/dev/null
"$limber" lti margins "$dir/loop.json" --plot "$dir/margins.svg" >"$dir/margins2.csv" 2>/dev/null
check "lti margins --plot exits 0" [ $? -eq 0 ]
check "lti margins --plot: the table unchanged on stdout" cmp -s "$dir/margins.csv" "$dir/margins2.csv"
check "lti margins --plot: phase, gain and delay margin panels against time" \
    [ "$(svg_query "$dir/margins.svg" labels | tr '\n' '|')" = \
      "phase margin (deg)|gain margins (dB)|delay margin (s)|" ]
check "lti margins --plot: the y tick labels (a phase margin of -22 deg) clear of the axis names" \
    awk -v g="$(svg_query "$dir/margins.svg" clear)" 'BEGIN { exit !(g > 0) }'
check "lti margins --plot: the four margins in the legends" \
    [ "$(svg_query "$dir/margins.svg" texts | grep -cxE 'pm_deg|gm_up_db|gm_low_db|delay_margin_s')" = 4 ]
got=$("$limber" lti tf "$dir/loop.json" --plot "$dir/tf.svg" 2>&1 >/dev/null)
check "lti tf --plot: exit 2" [ $? -eq 2 ]
check "lti tf --plot: the message" \
    [ "$(printf '%s\n' "$got" | head -1)" = "limber lti tf: unknown option '--plot'" ]
got=$("$limber" lti bode "$dir/loop.json" --plot "$dir/b.gif" 2>&1 >/dev/null)
check "lti bode --plot FILE.gif: exit 2, no file" [ $? -eq 2 ]
check "lti bode --plot FILE.gif: no file" [ ! -e "$dir/b.gif" ]

# ---- errors: exit 2 with the message, and no image -------------------------------------------
expect_error() { # expect_error MESSAGE ARGS...
    local want=$1 got rc
    shift
    got=$("$limber" plot "$@" -o "$dir/err.png" 2>&1 >/dev/null)
    rc=$?
    if [ $rc -ne 2 ] || [ "$got" != "$want" ]; then
        echo "FAIL: limber plot $*"
        echo "  expected (exit 2): $want"
        echo "  got      (exit $rc): $got"
        fail=1
    fi
    check "no image after an error ($*)" [ ! -e "$dir/err.png" ]
}
expect_error "limber plot: no signal 'nope' in $dir/so.csv (columns: y)" "$dir/so.csv" \
    --signals y,nope
expect_error "limber plot: no signal 'nope' in $dir/so.csv (columns: y)" "$dir/so.csv" \
    --panels 'y;nope'
expect_error "limber plot: --stairs: no signal 'z' in $dir/so.csv (columns: y)" \
    "$dir/so.csv" --stairs z
expect_error "limber plot: give --signals or --panels, not both" "$dir/so.csv" --signals y \
    --panels y
expect_error "limber plot: --xrange needs LO:HI with LO < HI, got '5:1'" "$dir/so.csv" \
    --xrange 5:1
expect_error "limber plot: cannot read '$dir/missing.csv': No such file or directory" \
    "$dir/missing.csv"
: >"$dir/empty.csv"
expect_error "limber plot: $dir/empty.csv is empty" "$dir/empty.csv"
printf 'time,y\n' >"$dir/header.csv"
expect_error "limber plot: $dir/header.csv has a header but no data rows" "$dir/header.csv"
printf 'time,y\n0,1\n0.5,2\n1,oops\n' >"$dir/text.csv"
expect_error "limber plot: $dir/text.csv:4: column 'y' is not a number: 'oops'" "$dir/text.csv"
printf 'time,y\n0,1\n1\n' >"$dir/short.csv"
expect_error "limber plot: $dir/short.csv:3: fewer fields than the header's 2" "$dir/short.csv"
printf 'x,y\n0,1\n' >"$dir/nohead.csv"
expect_error "limber plot: $dir/nohead.csv:1: the header must start with 'time', got 'x'" \
    "$dir/nohead.csv"
expect_error "limber plot: --width needs a whole number of pixels from 160 to 16384, got '12.5'" \
    "$dir/so.csv" --width 12.5
got=$("$limber" plot "$dir/so.csv" -o "$dir/err.gif" 2>&1)
check "unknown format: exit 2" [ $? -eq 2 ]
check "unknown format: the message" \
    [ "$got" = "limber plot: cannot tell the format of '$dir/err.gif': name it .png, .svg or .pdf" ]
check "unknown format: no file" [ ! -e "$dir/err.gif" ]
got=$("$limber" plot "$dir/so.csv" -o "$dir/nodir/x.png" 2>&1)
check "unwritable path: exit 2" [ $? -eq 2 ]
check "unwritable path: the message" \
    [ "$got" = "limber plot: cannot write '$dir/nodir/x.png': No such file or directory" ]

# ---- --animate -------------------------------------------------------------------------------
# The elastic line of paper_fig1 (its FlexBeam displacement w, 11 stations 3 m apart, logged as
# w[1..11]) as an APNG. Layout by the APNG 1.0 specification: signature, IHDR (8 + 25 bytes),
# acTL (12 + 8) at offset 33, then the first fcTL (12 + 26) at 53 with sequence number 0, the
# first frame in IDAT and the others in fdAT chunks.
st=0,3,6,9,12,15,18,21,24,27,30
f1d="--diagram $src/diagrams/paper_fig1.xml" # (the sidecar's path is relative to $src)
"$limber" plot "$dir/f1.csv" $f1d --animate w --stations $st --frames 12 --scale 100 -o "$dir/w.png"
check "animate exits 0" [ $? -eq 0 ]
check "APNG signature" [ "$(bytes "$dir/w.png" 0 8)" = "89 50 4e 47 0d 0a 1a 0a" ]
check "APNG IHDR first" [ "$(bytes "$dir/w.png" 8 8)" = "00 00 00 0d 49 48 44 52" ]
check "acTL of 8 bytes after IHDR" [ "$(bytes "$dir/w.png" 33 8)" = "00 00 00 08 61 63 54 4c" ]
check "acTL: 12 frames" [ "$(be32 "$dir/w.png" 41)" = 12 ]
check "acTL: loops forever" [ "$(be32 "$dir/w.png" 45)" = 0 ]
check "fcTL of 26 bytes after acTL" [ "$(bytes "$dir/w.png" 53 8)" = "00 00 00 1a 66 63 54 4c" ]
check "first fcTL sequence number 0" [ "$(be32 "$dir/w.png" 61)" = 0 ]
check "fcTL full size" [ "$(be32 "$dir/w.png" 65) $(be32 "$dir/w.png" 69)" = "800 500" ]
check "fcTL offset 0, delay 1/25 s, dispose 0, blend 0" \
    [ "$(bytes "$dir/w.png" 73 14)" = "00 00 00 00 00 00 00 00 00 01 00 19 00 00" ]
check "first frame in IDAT" [ "$(bytes "$dir/w.png" 95 4)" = "49 44 41 54" ]
check "fdAT chunks present" grep -q "66 64 41 54" <(hexdump_all "$dir/w.png")
check "APNG ends with IEND" [ "$(bytes "$dir/w.png" $(($(wc -c <"$dir/w.png") - 12)) 12)" = \
    "00 00 00 00 49 45 4e 44 ae 42 60 82" ]
# Every CRC, the sequence numbers 0, 1, 2, ... over fcTL and fdAT, one fcTL per frame, each
# frame's zlib stream decoding to full-size scanlines holding the blue line, and the frames
# differing (the beam moves).
check "python decodes the APNG" "$py" - "$dir/w.png" 12 <<'PY'
import struct, sys, zlib
d = open(sys.argv[1], "rb").read()
i, seq, frames, fctl = 8, [], [], 0
while i < len(d):
    n, = struct.unpack(">I", d[i:i + 4])
    t, body = d[i + 4:i + 8], d[i + 8:i + 8 + n]
    assert struct.unpack(">I", d[i + 8 + n:i + 12 + n])[0] == zlib.crc32(t + body), t
    if t == b"IHDR":
        w, h = struct.unpack(">II", body[:8])
    if t in (b"fcTL", b"fdAT"):
        seq.append(struct.unpack(">I", body[:4])[0])
    fctl += t == b"fcTL"
    if t == b"IDAT":
        frames.append(body)
    if t == b"fdAT":
        frames.append(body[4:])
    i += 12 + n
assert seq == list(range(len(seq))), seq
assert fctl == len(frames) == int(sys.argv[2]), (fctl, len(frames))
raws = [zlib.decompress(z) for z in frames]
for raw in raws:
    assert len(raw) == (3 * w + 1) * h
    assert b"\x1f\x77\xb4" in raw
assert len(set(raws)) == len(raws), "identical frames"
PY
"$limber" plot "$dir/f1.csv" $f1d --animate w --every 500 -o "$dir/w5.png"
check "--every 500 of 2001 rows: 5 frames (default stations)" [ "$(be32 "$dir/w5.png" 41)" = 5 ]
expect_error "limber plot: --animate needs a vector signal, and 'theta' is a single column" \
    "$dir/f1.csv" $f1d --animate theta
expect_error "limber plot: --stations gives 3 values, but 'w' has 11 elements" \
    "$dir/f1.csv" $f1d --animate w --stations 0,1,2
expect_error "limber plot: --frames 5000 is more than the 2001 rows of $dir/f1.csv" \
    "$dir/f1.csv" $f1d --animate w --frames 5000
expect_error "limber plot: --stations, --frames, --every and --scale need --animate" \
    "$dir/f1.csv" $f1d --scale 10
exit $fail
