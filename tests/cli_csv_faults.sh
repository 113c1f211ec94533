#!/bin/bash
# Output that survives faults (issue 14, item 5; docs/cli.md "Output files and interruption"):
#  1. log names with a comma, a quote or a line break are quoted in the CSV header (RFC 4180),
#     so a name cannot forge columns or rows; Python's csv module is the reader;
#  2. a write that fails part-way (a file size limit, as a full disk would) leaves the CSV cut
#     back to its last complete row, and the sidecar says "complete": false with the reason;
#  3. the sidecar is written whole or not at all (temporary file + rename): when it cannot be
#     written whole there is none (and no temporary file), never a cut JSON;
#  4. SIGTERM and SIGINT stop the run at its next row: exit 143 / 130, one line on stderr,
#     complete rows, a sidecar with "complete": false;
#  5. an output that is the diagram, the resumed trajectory or another output is refused (exit
#     2, nothing overwritten), and the message shows control characters of a path escaped.
# Run as: bash cli_csv_faults.sh LIMBER SRC-DIR
limber=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
fails=0
checks=0
bad() {
    echo "FAIL: $*"
    fails=$((fails + 1))
}
# Background jobs of a script ignore SIGINT unless job control is on.
set -m

# The CSV parses (Python's csv module), every row has as many fields as the header, and the
# file ends with a newline. Prints the header fields as a Python list.
parse_csv() {
    "$py" - "$1" <<'PY'
import csv, sys
data = open(sys.argv[1], newline="").read()
assert data.endswith("\n"), "no final newline"
rows = list(csv.reader(data.splitlines(True)))
assert all(len(r) == len(rows[0]) for r in rows), "a row with another field count"
for r in rows[1:]:
    [float(x) for x in r]
print(rows[0])
PY
}
# A JSON field of a sidecar, printed by Python (exits non-zero when the file is not JSON).
json_field() {
    "$py" -c 'import json, sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' "$1" "$2"
}

# ---- 1. names quoted in the header ------------------------------------------------------------
cat >"$tmp/names.xml" <<'XML'
<diagram schema="1" name="names">
  <block name="c" type="Constant"><param name="value" value="[1 2]"/></block>
  <block name="k" type="Constant"><param name="value" value="3"/></block>
  <log signal="c.y" name="a,b&#10;1,2,3"/>
  <log signal="k.y" name="say &quot;hi&quot;"/>
  <simulation stop_time="0.2" output_step="0.1"/>
</diagram>
XML
checks=$((checks + 1))
"$limber" run "$tmp/names.xml" -o "$tmp/names.csv" 2>"$tmp/names.err"
head=$(parse_csv "$tmp/names.csv")
want="['time', 'a,b\\n1,2,3[1]', 'a,b\\n1,2,3[2]', 'say \"hi\"']"
[ "$head" = "$want" ] || bad "quoted names: header $head, expected $want"
[ "$("$py" -c 'import csv,sys; print(len(list(csv.reader(open(sys.argv[1], newline="")))))' \
    "$tmp/names.csv")" = 4 ] || bad "quoted names: not a header and 3 rows"

# A model that runs as long as we like: a section driven by a sine, one row per step.
cat >"$tmp/long.xml" <<'XML'
<diagram schema="1" name="long">
  <parameters><param name="w" value="1"/></parameters>
  <block name="src" type="Sine"><param name="frequency" value="w"/></block>
  <block name="tf" type="TransferFcn"><param name="num" value="1"/>
    <param name="den" value="[1 0.4 1]"/></block>
  <connect from="src.y" to="tf.u"/>
  <log signal="tf.y" name="y"/>
  <simulation solver="rk4" step="1e-3" output_step="1e-3" stop_time="20"/>
</diagram>
XML

# ---- 2. a write that fails part-way ----------------------------------------------------------
# A file size limit of 16 KiB (SIGXFSZ ignored, so write(2) fails with EFBIG) cuts the 20 000
# rows; the 64 KiB buffer is written in one write(2) that stops inside a row.
checks=$((checks + 1))
(trap '' XFSZ; ulimit -f 16; exec "$limber" run "$tmp/long.xml" -o "$tmp/big.csv") 2>"$tmp/big.err"
rc=$?
[ "$rc" = 1 ] || bad "size limit: exit code $rc, expected 1"
grep -q "limber run: cannot write '.*big.csv': File too large" "$tmp/big.err" ||
    bad "size limit: message $(cat "$tmp/big.err")"
parse_csv "$tmp/big.csv" >/dev/null 2>"$tmp/big.py" || bad "size limit: CSV not whole rows: $(tail -n 2 "$tmp/big.py")"
[ "$(wc -c <"$tmp/big.csv")" -gt 8000 ] || bad "size limit: the rows before the limit are gone"
[ "$(json_field "$tmp/big.stats.json" complete)" = False ] || bad "size limit: sidecar not complete: false"
json_field "$tmp/big.stats.json" reason | grep -q "File too large" ||
    bad "size limit: sidecar reason $(json_field "$tmp/big.stats.json" reason)"

# ---- 3. the sidecar whole or not at all ------------------------------------------------------
# A --set expression of 3000 characters (spaces, then 1) makes the sidecar larger than a 2 KiB
# limit, the CSV (three rows) is not. The run itself succeeds; the sidecar cannot be written
# whole.
checks=$((checks + 1))
expr="$(printf '%3000s' 1)"
(trap '' XFSZ; ulimit -f 2; exec "$limber" run "$tmp/long.xml" --stop-time 2e-3 --set "w=$expr" \
    -o "$tmp/side.csv") 2>"$tmp/side.err"
rc=$?
[ "$rc" = 1 ] || bad "sidecar limit: exit code $rc, expected 1"
if [ -e "$tmp/side.stats.json" ]; then
    json_field "$tmp/side.stats.json" complete >/dev/null 2>&1 || bad "sidecar limit: a cut sidecar"
fi
ls "$tmp" | grep -q 'tmp-' && bad "sidecar limit: a temporary file was left: $(ls "$tmp")"
grep -q "cannot write '.*side.stats.json'" "$tmp/side.err" ||
    bad "sidecar limit: message $(cat "$tmp/side.err")"

# ---- 4. SIGTERM and SIGINT --------------------------------------------------------------------
for sig in TERM INT; do
    checks=$((checks + 1))
    want=$([ $sig = TERM ] && echo 143 || echo 130)
    "$limber" run "$tmp/long.xml" --stop-time 1e6 -o "$tmp/$sig.csv" 2>"$tmp/$sig.err" &
    pid=$!
    sleep 1
    kill -$sig "$pid"
    wait "$pid"
    rc=$?
    [ "$rc" = "$want" ] || bad "SIG$sig: exit code $rc, expected $want"
    [ "$(wc -l <"$tmp/$sig.err")" = 1 ] || bad "SIG$sig: not one line: $(cat "$tmp/$sig.err")"
    grep -qx "limber run: interrupted by SIG$sig at t = [0-9.e+-]*; the output holds the rows up to there" \
        "$tmp/$sig.err" || bad "SIG$sig: message $(cat "$tmp/$sig.err")"
    parse_csv "$tmp/$sig.csv" >/dev/null 2>&1 || bad "SIG$sig: the CSV is not whole rows"
    [ "$(json_field "$tmp/$sig.stats.json" complete 2>/dev/null)" = False ] ||
        bad "SIG$sig: no sidecar with complete: false"
    [ "$(json_field "$tmp/$sig.stats.json" exit_code 2>/dev/null)" = "$want" ] ||
        bad "SIG$sig: the sidecar's exit code"
    # The last row is the one the message names.
    last=$(tail -n 1 "$tmp/$sig.csv" | cut -d, -f1)
    grep -q "at t = $last;" "$tmp/$sig.err" || bad "SIG$sig: last row at $last, message $(cat "$tmp/$sig.err")"
done

# ---- 5. outputs that would overwrite an input or each other -----------------------------------
cp "$tmp/names.xml" "$tmp/keep.xml"
checks=$((checks + 1))
"$limber" run "$tmp/keep.xml" -o "$tmp/keep.xml" 2>"$tmp/same.err"
rc=$?
[ "$rc" = 2 ] || bad "-o the diagram: exit code $rc, expected 2"
cmp -s "$tmp/keep.xml" "$tmp/names.xml" || bad "-o the diagram: the diagram was overwritten"
grep -q "is the same file as the diagram" "$tmp/same.err" || bad "-o the diagram: message $(cat "$tmp/same.err")"
checks=$((checks + 1))
"$limber" run "$tmp/names.xml" -o "$tmp/x.csv" --trajectory "$tmp/./x.csv" --snapshot-every 0.1 \
    2>"$tmp/two.err"
rc=$?
[ "$rc" = 2 ] || bad "-o = --trajectory: exit code $rc, expected 2"
[ -e "$tmp/x.csv" ] && bad "-o = --trajectory: a file was written"
grep -q "is the same file as --trajectory" "$tmp/two.err" || bad "-o = --trajectory: message $(cat "$tmp/two.err")"
checks=$((checks + 1))
"$limber" run "$tmp/names.xml" -o "$tmp/t.csv" --trajectory "$tmp/t.traj" --snapshot-every 0.1 2>/dev/null
"$limber" run "$tmp/names.xml" --resume "$tmp/t.traj" --at 0.1 --trajectory "$tmp/t.traj" \
    --snapshot-every 0.1 -o "$tmp/t2.csv" 2>"$tmp/res.err"
rc=$?
[ "$rc" = 2 ] || bad "--trajectory = --resume: exit code $rc, expected 2"
grep -q "is the same file as --resume" "$tmp/res.err" || bad "--trajectory = --resume: message $(cat "$tmp/res.err")"
# A control character in a path is shown escaped, never sent to the terminal raw.
checks=$((checks + 1))
esc=$'\x1b'
cp "$tmp/names.xml" "$tmp/e${esc}[2J.xml"
"$limber" run "$tmp/e${esc}[2J.xml" -o "$tmp/e${esc}[2J.xml" 2>"$tmp/esc.err"
rc=$?
[ "$rc" = 2 ] || bad "escaped path: exit code $rc, expected 2"
grep -q "$esc" "$tmp/esc.err" && bad "escaped path: a raw ESC in the message"
grep -qF 'e\x1b[2J.xml' "$tmp/esc.err" || bad "escaped path: message $(cat -v "$tmp/esc.err")"

echo "$checks checks, $fails failures"
[ "$fails" = 0 ]
