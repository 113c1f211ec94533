#!/usr/bin/env bash
# Parallel efficiency of limber mc (issue 13: 1000 runs of a small diagram on 2 cores, in threads
# and in 2 MPI ranks, against the same campaign on 1 core; the target is >= 0.9).
#
#   bash bench/mc_scaling.sh [path-to-limber] [runs] [reps]     (defaults: build/limber 1000 3)
#
# Efficiency = T1 / (2 T2): T1 the wall time of --jobs 1, T2 that of --jobs 2 or of
# mpirun -n 2; each the fastest of `reps` repetitions (the least disturbed by other load). The
# CPU ratio (CPU time of 1 core over that of 2) shows the cost of the parallel machinery apart
# from the machine's load: 1.0 means the two-core runs did no extra work. The load average and
# the core count are printed before and after, because on a shared machine wall times measure
# the neighbours too. The three summaries and runs tables must be byte-identical.
#
# The MPI campaign pays a fixed cost the others do not: mpirun starting its daemon and the two
# processes, MPI_Init and MPI_Finalize, the same whatever the number of runs (timestamps inside
# limber, docs/benchmarks.md, put none of it in limber's own code). The script
# measures each fixed cost as the wall time of the same campaign with 2 runs (L1 on 1 core, LM
# under mpirun; their 2 runs are 0.2 % of 1000 runs' work) and prints a second MPI line with it
# taken out of both sides: (T1 - L1) / (2 (TM - LM)), the efficiency of the runs once launched,
# and the CPU ratio likewise.
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
limber=$(realpath "${1:-$here/build/limber}")
runs=${2:-1000}
reps=${3:-3}
diagram=$here/diagrams/pitch_loop.xml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
campaign=(mc "$diagram" --runs "$runs" --seed 13 --vary 'Kp=normal(2,0.2)' --stats-at 20 -q)
mpi=(mpirun --allow-run-as-root --oversubscribe --mca btl self,vader -n 2)

# best NAME CMD...: the fastest wall time (and its CPU time) of reps runs, as "wall cpu".
best() {
    local name=$1 b_wall="" b_cpu="" i
    shift
    for ((i = 0; i < reps; i++)); do
        rm -rf "$name"
        /usr/bin/time -f "%e %U %S" -o "$name.time" "$@" -o "$name" 2>/dev/null >/dev/null ||
            { echo "limber failed: $*" >&2; exit 1; }
        read -r w u s <"$name.time"
        local c
        c=$(awk -v u="$u" -v s="$s" 'BEGIN { printf "%.2f", u + s }')
        if [ -z "$b_wall" ] || awk -v a="$w" -v b="$b_wall" 'BEGIN { exit !(a < b) }'; then
            b_wall=$w
            b_cpu=$c
        fi
    done
    echo "$b_wall $b_cpu"
}

echo "limber mc scaling: $runs runs of pitch_loop.xml (one compile per run), best of $reps"
echo "cores: $(nproc); load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
read -r t1 c1 <<<"$(best one "$limber" "${campaign[@]}" --jobs 1)"
read -r tt ct <<<"$(best threads "$limber" "${campaign[@]}" --jobs 2)"
have_mpi=0
if command -v mpirun >/dev/null && ldd "$limber" | grep -q 'libmpi\.so'; then
    have_mpi=1
    read -r tm cm <<<"$(best ranks "${mpi[@]}" "$limber" "${campaign[@]}" --jobs 1)"
    # the fixed costs: the same campaigns with 2 runs
    short=("${campaign[@]}")
    short[3]=2
    read -r l1 lc1 <<<"$(best one_launch "$limber" "${short[@]}" --jobs 1)"
    read -r lm lcm <<<"$(best ranks_launch "${mpi[@]}" "$limber" "${short[@]}" --jobs 1)"
fi
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-22s %8s %8s %11s %10s\n' "" "wall s" "cpu s" "efficiency" "cpu ratio"
printf '%-22s %8.2f %8.2f %11s %10s\n' "1 core (--jobs 1)" "$t1" "$c1" "1" "1"
awk -v t1="$t1" -v c1="$c1" -v t="$tt" -v c="$ct" \
    'BEGIN { printf "%-22s %8.2f %8.2f %11.3f %10.3f\n", "2 threads (--jobs 2)", t, c, t1 / (2 * t), c1 / c }'
if [ "$have_mpi" = 1 ]; then
    awk -v t1="$t1" -v c1="$c1" -v t="$tm" -v c="$cm" \
        'BEGIN { printf "%-22s %8.2f %8.2f %11.3f %10.3f\n", "2 MPI ranks (mpirun)", t, c, t1 / (2 * t), c1 / c }'
    awk -v t1="$t1" -v l1="$l1" -v t="$tm" -v lm="$lm" -v c1="$c1" -v lc1="$lc1" -v c="$cm" -v lcm="$lcm" \
        'BEGIN { printf "%-22s %8.2f %8.2f %11.3f %10.3f\n", "  less the launch", t - lm, c - lcm, (t1 - l1) / (2 * (t - lm)), (c1 - lc1) / (c - lcm) }'
    printf 'fixed cost (a 2-run campaign): %.2f s wall, %.2f s CPU on 1 core; %.2f s wall, %.2f s CPU under mpirun -n 2 (launch, MPI_Init, MPI_Finalize)\n' "$l1" "$lc1" "$lm" "$lcm"
else
    echo "2 MPI ranks: skipped (limber built without MPI, or no mpirun)"
fi
for d in threads $([ "$have_mpi" = 1 ] && echo ranks); do
    cmp -s one/summary_0of1.csv "$d/summary_0of1.csv" && cmp -s one/runs_0of1.csv "$d/runs_0of1.csv" ||
        { echo "FAIL: $d's summary or runs table differs from the 1-core campaign's"; exit 1; }
done
echo "summaries and runs tables: identical"
