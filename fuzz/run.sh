#!/usr/bin/env bash
# Run the libFuzzer targets (docs/fuzzing.md):
#   fuzz/run.sh [-t SECONDS] [-j PARALLEL] [BUILD-DIR] [TARGET...]
# BUILD-DIR is a build of the asan-clang or fuzz preset (default build-asan-clang); TARGET is
# among xml json expr lin_json trajectory (default: all). Each target runs SECONDS (default 60)
# on its corpus in BUILD-DIR/fuzz-corpus/TARGET, seeded by fuzz/corpus.sh on first use, with a
# 10 s timeout per input; PARALLEL targets at once (default 1). Findings (crash-*, timeout-*,
# leak-*, oom-*) land in BUILD-DIR/fuzz-artifacts/TARGET/. Prints one line per target with its
# executions and findings; exits 1 when any target found something.
set -uo pipefail
secs=60
jobs=1
while getopts "t:j:" o; do
    case $o in
    t) secs=$OPTARG ;;
    j) jobs=$OPTARG ;;
    *) echo "usage: fuzz/run.sh [-t SECONDS] [-j PARALLEL] [BUILD-DIR] [TARGET...]" >&2; exit 2 ;;
    esac
done
shift $((OPTIND - 1))
src=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$src/build-asan-clang}
[ $# -gt 0 ] && shift
build=$(cd "$build" && pwd) || exit 2
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(xml json expr lin_json trajectory)

if [ ! -d "$build/fuzz-corpus" ]; then
    limber=$build/limber
    [ -x "$src/build/limber" ] && limber=$src/build/limber # faster than a sanitized one
    "$src/fuzz/corpus.sh" "$limber" "$build/fuzz-corpus" || exit 2
fi

max_len() {
    case $1 in
    expr) echo 1024 ;;
    lin_json) echo 16384 ;;
    trajectory) echo 65536 ;;
    *) echo 16384 ;;
    esac
}

run_one() {
    local t=$1 bin=$build/fuzz/fuzz_$1 art=$build/fuzz-artifacts/$1 log=$build/fuzz-artifacts/$1.log
    mkdir -p "$art" "$build/fuzz-corpus/$t"
    if [ ! -x "$bin" ]; then
        echo "fuzz $t: no $bin (configure with the asan-clang or fuzz preset)"
        return 1
    fi
    # Finding an input is the point, so no stop at the first one: -fork keeps going and
    # counts; the sanitizers abort a child on any report (-fno-sanitize-recover).
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        "$bin" "$build/fuzz-corpus/$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
        -max_len="$(max_len "$t")" -print_final_stats=1 -artifact_prefix="$art/" \
        -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 >"$log" 2>&1
    local execs found
    execs=$(grep -E '^#[0-9]+' "$log" | tail -n 1 | sed -E 's/^#([0-9]+).*/\1/')
    found=$(find "$art" -type f | wc -l)
    echo "fuzz $t: ${secs}s, ${execs:-0} executions, corpus $(ls "$build/fuzz-corpus/$t" | wc -l), findings $found$([ "$found" -gt 0 ] && echo " in $art")"
    [ "$found" -eq 0 ]
}

status=0
running=0
for t in "${targets[@]}"; do
    run_one "$t" &
    running=$((running + 1))
    if [ "$running" -ge "$jobs" ]; then
        wait -n || status=1
        running=$((running - 1))
    fi
done
while [ "$running" -gt 0 ]; do
    wait -n || status=1
    running=$((running - 1))
done
exit $status
