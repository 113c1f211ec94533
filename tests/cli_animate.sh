#!/usr/bin/env bash
# limber animate, looked at as a person would: the bending and flight pages of the Fig. 1 run
# are loaded in headless Chromium (Debian's chromium; CI runs as root with no display, so
# --no-sandbox, and WebGL through SwiftShader). Each page must run without a script error or
# console message (it writes its state into <body data-status data-frame data-time>, read back
# with --dump-dom; Chromium's console goes to stderr), the slider must go where the URL fragment
# #t= moves it, and a session driven through the DevTools pipe (tests/anim_browser.py: clicks
# into the slider, arrow keys, Play and Pause) must move it as a user would; its two screenshots
# must show a drawing (not blank: tests/anim_png.py decodes them) that differs between them. The command's bad input exits with 2. The numbers on the pages are checked
# against scipy and FlexBeam by tests/ref_anim.py.
# Skipped (exit 77, ctest's SKIP_RETURN_CODE) only when chromium is not installed.
# Run by ctest as: bash cli_animate.sh path-to-limber source-dir
set -u
limber=$1
src=$2
fail=0
bad() {
    echo "FAIL: $*"
    fail=1
}
py=/usr/bin/python3
[ -x "$py" ] || py=python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
stations=0,3,6,9,12,15,18,21,24,27,30

# ---- bad input: exit 2 with a message, no page --------------------------------------------------
"$limber" run "$src/diagrams/paper_fig1.xml" --log body.x_e=x_e --log body.z_e=z_e -q \
    -o "$tmp/f1.csv" || bad "limber run paper_fig1 exited $?"
expect_2() { # expect_2 'message part' args...
    local want=$1 out rc
    shift
    out=$("$limber" animate "$@" 2>&1 >/dev/null)
    rc=$?
    [ "$rc" -eq 2 ] || bad "limber animate $* exited $rc, not 2"
    case $out in
    *"$want"*) ;;
    *) bad "limber animate $*: said '$out', not '$want'" ;;
    esac
}
expect_2 "give --bending SIGNAL" "$tmp/f1.csv" -o "$tmp/x.html"
expect_2 "a single column" "$tmp/f1.csv" --bending theta -o "$tmp/x.html"
expect_2 "no signal 'nope'" "$tmp/f1.csv" --bending nope -o "$tmp/x.html"
expect_2 "--stations gives 3 values" "$tmp/f1.csv" --bending w --stations 0,1,2 -o "$tmp/x.html"
expect_2 "--stations must increase" "$tmp/f1.csv" --bending w --stations 0,3,6,9,12,15,18,21,24,30,27 -o "$tmp/x.html"
expect_2 "name it .html" "$tmp/f1.csv" --bending w -o "$tmp/x.png"
expect_2 "--flight needs --attitude" "$tmp/f1.csv" --flight -o "$tmp/x.html"
expect_2 "need --flight" "$tmp/f1.csv" --bending w --attitude theta -o "$tmp/x.html"
expect_2 "has 2 elements" "$tmp/f1.csv" --flight --attitude slosh --body 0:30 -o "$tmp/x.html"
expect_2 "needs the body's extent" "$tmp/f1.csv" --flight --attitude theta -o "$tmp/x.html"
expect_2 "must lie on the body" "$tmp/f1.csv" --flight --attitude theta --body 0:30 --cg 40 -o "$tmp/x.html"
expect_2 "cannot be read" "$tmp/f1.csv" --flight --attitude theta --body 0:30 --three "$tmp/none" -o "$tmp/x.html"
expect_2 "more than the" "$tmp/f1.csv" --bending w --frames 5000 -o "$tmp/x.html"
expect_2 "cannot read" "$tmp/none.csv" --bending w -o "$tmp/x.html"
[ ! -e "$tmp/x.html" ] || bad "a refused command left a page"

# ---- the pages --------------------------------------------------------------------------------
"$limber" animate "$tmp/f1.csv" --bending w --stations $stations -o "$tmp/bending.html" ||
    bad "animate --bending exited $?"
"$limber" animate "$tmp/f1.csv" --flight --attitude theta --position x_e,z_e --bending w \
    --stations $stations --slosh slosh --tank 18 --cg 15 -o "$tmp/flight.html" ||
    bad "animate --flight exited $?"
# the least a flight page needs: an attitude and the body's extent (no path, bending or slosh)
"$limber" animate "$tmp/f1.csv" --flight --attitude theta --body 0:30 -o "$tmp/flight_min.html" ||
    bad "animate --flight --attitude theta --body 0:30 exited $?"
for p in bending flight flight_min; do
    # self-contained: nothing loaded from elsewhere
    if grep -Eiq '<(script|link|img|iframe)[^>]*(src|href)=' "$tmp/$p.html"; then
        bad "$p.html loads something from outside the page"
    fi
done
grep -q 'THREE.OrbitControls' "$tmp/flight.html" || bad "flight.html does not inline OrbitControls"
grep -q 'REVISION' "$tmp/flight.html" || bad "flight.html does not inline three.js"

# The sanitizer suite (preset asan-clang) sets LIMBER_TEST_BROWSER=0: limber's part above runs
# under ASan+UBSan there, and the browser's part, which checks the pages and not limber's
# memory, runs once, in the gcc suite.
if [ "${LIMBER_TEST_BROWSER:-1}" = 0 ]; then
    echo "cli_animate: the pages are written and checked; LIMBER_TEST_BROWSER=0, so not loaded"
    exit "$fail"
fi
if ! command -v chromium >/dev/null; then
    echo "SKIP: chromium is not installed (Debian package chromium): the pages are not loaded"
    [ "$fail" -eq 0 ] && exit 77
    exit 1
fi
chrome() { # chrome URL args...: headless Chromium with its own profile, bounded in time
    local url=$1
    shift
    timeout 120 chromium --headless --no-sandbox --disable-gpu --use-angle=swiftshader \
        --enable-unsafe-swiftshader --user-data-dir="$tmp/profile" --no-first-run \
        --window-size=1100,900 --virtual-time-budget=4000 "$@" "$url"
}
# the frame the page must show at time T: the last frame at or before T
frame_at() {
    "$py" - "$1" "$2" <<'EOF'
import json, re, sys
text = open(sys.argv[1], encoding="utf-8").read()
d = json.loads(re.search(r'id="limber-data">(.*?)</script>', text, re.S).group(1))
t = float(sys.argv[2])
print(max(k for k, x in enumerate(d["t"]) if x <= t) if t >= d["t"][0] else 0)
EOF
}
for p in bending flight flight_min; do
    # the URL fragment: #t= moves the slider (through its input event) and holds the frame
    t=12.34
    dom=$(chrome "file://$tmp/$p.html#t=$t" --enable-logging=stderr --v=0 --dump-dom \
        2>"$tmp/console.txt")
    body=$(grep -o '<body[^>]*>' <<<"$dom" | head -n 1)
    case $body in
    *'data-status="ok"'*) ;;
    *) bad "$p.html#t=$t: the page says $body" ;;
    esac
    want=$(frame_at "$tmp/$p.html" "$t")
    case $body in
    *"data-frame=\"$want\""*) ;;
    *) bad "$p.html#t=$t: the slider went to ${body#*data-frame=}, not frame $want" ;;
    esac
    grep -q 'id="time">t = 12.3' <<<"$dom" || bad "$p.html#t=$t: the time shown is not t = 12.3..."
    # every console message is a failure but the GPU emulation's own performance notes
    msgs=$(grep 'CONSOLE' "$tmp/console.txt" | grep -v 'GL Driver Message')
    [ -z "$msgs" ] || bad "$p.html#t=$t: console: $msgs"
    [ "$p" = flight_min ] && continue
    # a person's session: click into the slider, step it with the arrow keys, play, pause, and
    # two screenshots, which must show a drawing below the controls and differ
    "$py" "$src/tests/anim_browser.py" "$tmp/$p.html" "$tmp/$p" || bad "$p.html in the browser"
    for shot in a b; do
        if [ -s "$tmp/$p-$shot.png" ]; then
            "$py" "$src/tests/anim_png.py" check "$tmp/$p-$shot.png" 8 120 880 ||
                bad "$p.html: screenshot $shot is blank"
        else
            bad "$p.html: no screenshot $shot"
        fi
    done
    "$py" "$src/tests/anim_png.py" differ "$tmp/$p-a.png" "$tmp/$p-b.png" ||
        bad "$p.html draws the same at 40% and 80% of the run"
done

# a script error in a page is caught, both by the page (data-status) and by the browser test
sed 's/var D = limber.data, s = D.stations/var D = limber.data, s = D.nonexistent.stations/' \
    "$tmp/bending.html" >"$tmp/broken.html"
cmp -s "$tmp/bending.html" "$tmp/broken.html" && bad "the broken page's sed changed nothing"
body=$(chrome "file://$tmp/broken.html#t=1" --dump-dom 2>/dev/null | grep -o '<body[^>]*>' | head -n 1)
case $body in
*'data-status="error: '*) ;;
*) bad "a script error in the page is not reported: $body" ;;
esac
if out=$("$py" "$src/tests/anim_browser.py" "$tmp/broken.html" "$tmp/broken" 2>&1); then
    bad "anim_browser.py passed a page with a script error"
else
    grep -q 'FAIL: exception' <<<"$out" || bad "anim_browser.py on the broken page: $out"
fi
[ "$fail" -eq 0 ] && echo "cli_animate: ok"
exit $fail
