#!/usr/bin/env bash
# MAT output through the CLI: how the format is chosen, and the errors (exit 2, nothing left
# behind) for a bad --format, a MAT file without -o, a path that cannot be written and a run
# refused before it starts. The contents are checked against the CSV by ref_mat.py.
set -u
limber=$1
src=$2
d="$src/diagrams"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
bad() {
    echo "FAIL: $*"
    fail=1
}
# The first bytes tell the versions apart: v7.3 is an HDF5 file with a 512-byte user block
# holding the MAT header; v5 starts with the header text and has no HDF5 signature.
is_v73() { head -c 600 "$1" | tail -c 88 | grep -q HDF; }
is_v5() { head -c 10 "$1" | grep -q '^MATLAB 5.0' && ! is_v73 "$1"; }

"$limber" run "$d/pitch_loop.xml" -o "$tmp/a.mat" || bad "run -o a.mat"
is_v73 "$tmp/a.mat" || bad "a name ending in .mat gives a v7.3 (HDF5) file"
[ -f "$tmp/a.stats.json" ] || bad "a.mat's sidecar is a.stats.json"
"$limber" run "$d/pitch_loop.xml" -o "$tmp/b.mat" --format mat5 || bad "--format mat5"
is_v5 "$tmp/b.mat" || bad "--format mat5 gives a v5 file"
"$limber" run "$d/pitch_loop.xml" -o "$tmp/c.out" --format mat || bad "--format mat"
is_v73 "$tmp/c.out" || bad "--format mat gives v7.3 whatever the name"
"$limber" run "$d/pitch_loop.xml" -o "$tmp/d.mat" --format csv || bad "--format csv"
head -n 1 "$tmp/d.mat" | grep -q '^time,theta,delta$' || bad "--format csv writes CSV whatever the name"

out=$("$limber" run "$d/pitch_loop.xml" -o "$tmp/e.mat" --format hdf 2>&1)
[ $? = 2 ] && echo "$out" | grep -q "limber run: --format needs 'csv', 'mat', 'mat73' or 'mat5', got 'hdf'" || bad "bad --format: $out"
[ ! -e "$tmp/e.mat" ] || bad "a bad --format left a file"
out=$("$limber" run "$d/pitch_loop.xml" --format mat5 2>&1 >/dev/null)
[ $? = 2 ] && echo "$out" | grep -q "a MAT file needs -o FILE" || bad "MAT on stdout: $out"
out=$("$limber" run "$d/pitch_loop.xml" -o "$tmp/no/such/dir/f.mat" 2>&1)
[ $? = 2 ] && echo "$out" | grep -q "cannot write '$tmp/no/such/dir/f.mat': No such file or directory" ||
    bad "unwritable: $out"
[ "$(echo "$out" | wc -l)" = 1 ] || bad "the error is one line (no HDF5 error stack): $out"
out=$("$limber" run "$d/pitch_loop.xml" -o "$tmp/g.mat" --stop-time -1 2>&1)
[ $? = 2 ] || bad "a refused setting: $out"
[ ! -e "$tmp/g.mat" ] && [ ! -e "$tmp/g.stats.json" ] || bad "a run refused before it started left its files"

lin=(linearize "$d/pitch_loop.xml" --at 5 --input ctrl.y --output airframe.theta)
"$limber" "${lin[@]}" -o "$tmp/lin.mat" || bad "linearize -o lin.mat"
is_v73 "$tmp/lin.mat" || bad "linearize -o lin.mat gives v7.3"
"$limber" "${lin[@]}" -o "$tmp/lin5" --format mat5 || bad "linearize --format mat5"
is_v5 "$tmp/lin5" || bad "linearize --format mat5 gives v5"
out=$("$limber" "${lin[@]}" --format mat 2>&1 >/dev/null)
[ $? = 2 ] && echo "$out" | grep -q "a MAT file needs -o FILE" || bad "linearize MAT on stdout: $out"
out=$("$limber" "${lin[@]}" --format csv -o "$tmp/x" 2>&1)
[ $? = 2 ] && echo "$out" | grep -q "limber linearize: --format needs 'json', 'm', 'mat', 'mat73' or 'mat5', got 'csv'" || bad "linearize --format csv: $out"
exit $fail
