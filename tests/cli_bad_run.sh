#!/usr/bin/env bash
# Diagrams that are valid but fail while running: tests/bad_run/NAME.xml has NAME.xml.err with
# the expected exit code (first line) and error text. The CSV written before the failure must
# be a valid prefix: a header, whole rows of the same number of fields, a final newline.
set -u
limber=$1
src=$2
cd "$src/tests/bad_run" || exit 1
# A folder of our own: the run also writes its sidecar (out.stats.json) next to the CSV, and
# removing the folder removes both.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
out=$tmp/out.csv
fail=0
for f in *.xml; do
    want_rc=$(head -n 1 "$f.err")
    want_msg=$(tail -n +2 "$f.err")
    got_msg=$("$limber" run "$f" -o "$out" 2>&1 >/dev/null)
    got_rc=$?
    if [ "$got_rc" != "$want_rc" ] || [ "$got_msg" != "$want_msg" ]; then
        echo "FAIL: limber run $f"
        echo "  expected (exit $want_rc): $want_msg"
        echo "  got      (exit $got_rc): $got_msg"
        fail=1
    fi
    if ! head -n 1 "$out" | grep -q '^time'; then
        echo "FAIL: $f: the CSV has no header"
        fail=1
    fi
    if [ -s "$out" ] && [ "$(tail -c 1 "$out" | od -An -c | tr -d ' ')" != '\n' ]; then
        echo "FAIL: $f: the CSV ends in the middle of a row"
        fail=1
    fi
    if ! awk -F, 'NR == 1 { n = NF } NF != n { exit 1 }' "$out"; then
        echo "FAIL: $f: the CSV has rows of different lengths"
        fail=1
    fi
    if ! grep -q "\"exit_code\": $want_rc," "$tmp/out.stats.json"; then
        echo "FAIL: $f: the sidecar does not record exit code $want_rc"
        fail=1
    fi
    echo "$f: exit $got_rc, $(($(wc -l <"$out") - 1)) rows before the failure"
    rm -f "$out" "$tmp/out.stats.json"
done
exit $fail
