#!/usr/bin/env bash
# The progress line (tools/progress.c): on a terminal, run, mc and linearize rewrite one line on
# standard error ("\r... \033[K") while they work and erase it at the end; with --quiet, or when
# standard error is not a terminal, nothing. script(1) (util-linux) gives the command a pty.
# Run by ctest as: bash cli_progress.sh path-to-limber source-dir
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
d="$src/diagrams"
# paper_fig2 simulates 600 s in about a second or more: several updates a quarter second apart.
long=("$d/paper_fig2.xml")

# Not a terminal: standard error holds nothing but what the command prints anyway.
"$limber" run "${long[@]}" -o "$tmp/a.csv" 2>"$tmp/pipe.err" || bad "limber run exited $?"
[ ! -s "$tmp/pipe.err" ] || bad "a progress line on a pipe: $(head -c 200 "$tmp/pipe.err")"

if ! command -v script >/dev/null; then
    echo "cli_progress: script (util-linux) is not installed; the terminal checks are skipped"
    exit $fail
fi
tty_run() { # tty_run OUT ARGS...: limber ARGS on a pty; what the terminal saw goes to OUT
    local out=$1 cmd
    shift
    cmd=$(printf '%q ' "$limber" "$@")
    script -qec "$cmd" /dev/null >"$out" </dev/null
}

tty_run "$tmp/run.tty" run "${long[@]}" -o "$tmp/b.csv" || bad "limber run on a pty exited $?"
cmp -s "$tmp/a.csv" "$tmp/b.csv" || bad "the CSV written on a terminal differs"
lines=$(tr '\r' '\n' <"$tmp/run.tty" | grep -c '^limber run: t = .* of 600 (.*%), .* simulated s/s, .* left')
[ "$lines" -ge 2 ] || bad "limber run showed $lines progress lines: $(head -c 300 "$tmp/run.tty" | od -c | head)"
# The percentage is the simulated time over the span, rounded down (t itself is printed to 6
# digits, hence the tolerance of one), and the time grows from line to line.
tr '\r' '\n' <"$tmp/run.tty" | sed -n 's/^limber run: t = \([0-9.e+]*\) of 600 (\([0-9]*\)%).*/\1 \2/p' |
    awk '{ want = 100 * $1 / 600; if ($2 > want || $2 < want - 1) { print "t = " $1 ": " $2 "%, expected " want " rounded down"; bad = 1 }
           if (NR > 1 && $1 <= prev) { print "t went back: " prev " then " $1; bad = 1 }; prev = $1 }
         END { exit bad }' || bad "the progress lines' numbers"
# The line is erased at the end: the last thing written is "\r\033[K".
[ "$(tail -c 4 "$tmp/run.tty" | od -An -c | tr -d ' ')" = '\r033[K' ] ||
    bad "the progress line is not erased at the end: $(tail -c 20 "$tmp/run.tty" | od -c)"

tty_run "$tmp/quiet.tty" run "${long[@]}" -o "$tmp/c.csv" --quiet || bad "limber run --quiet exited $?"
[ ! -s "$tmp/quiet.tty" ] || bad "--quiet still showed: $(head -c 200 "$tmp/quiet.tty")"

tty_run "$tmp/mc.tty" mc "$d/paper_fig2.xml" --runs 3 -o "$tmp/mc" || bad "limber mc on a pty exited $?"
tr '\r' '\n' <"$tmp/mc.tty" | grep -q '^limber mc: [12] of 3 runs ([0-9]*%), .* runs/s, .* left' ||
    bad "limber mc showed no progress: $(tr '\r' '\n' <"$tmp/mc.tty" | head -c 300)"
tr '\r' '\n' <"$tmp/mc.tty" | sed 's/\x1b\[K//g' | grep -q '^limber mc: shard 0/1: 3 runs, 3 ok' ||
    bad "limber mc's summary line is missing on a terminal"

tty_run "$tmp/lin.tty" linearize "$d/paper_fig1.xml" --at 2,5,8 --loop law.y -o "$tmp/l.json" ||
    bad "limber linearize on a pty exited $?"
[ -s "$tmp/l.json" ] || bad "linearize wrote no model"
# Its line (elapsed time only: the engine reports no progress while linearizing) appears when it
# takes longer than a quarter second; whatever was shown is well-formed and erased.
if [ -s "$tmp/lin.tty" ]; then
    tr '\r' '\n' <"$tmp/lin.tty" | grep -v '^$' | sed 's/\x1b\[K//g' | grep -v '^$' |
        grep -vq '^limber linearize: simulating to and linearizing at 3 instants, [0-9.]* s$' &&
        bad "limber linearize's line: $(head -c 300 "$tmp/lin.tty" | od -c | head)"
    [ "$(tail -c 4 "$tmp/lin.tty" | od -An -c | tr -d ' ')" = '\r033[K' ] ||
        bad "linearize's line is not erased at the end"
fi
echo "cli_progress: $lines progress lines of limber run checked"
exit $fail
