#!/usr/bin/env bash
# The ascent demo (docs/ascent.md): a launch vehicle assembled from its data file and flown
# 0-150 s through max-q, first rigid (the paper's first design stage), then with bending and
# slosh; its trajectory stored, linearized at 16 instants, the margins per instant, the plots
# and the 3D animation.
#
#   usage: examples/ascent/demo.sh LIMBER OUTDIR [--no-pictures]
#
# LIMBER is the limber binary (build/limber), OUTDIR the folder for every file it writes
# (created). --no-pictures leaves out the PNGs and the HTML page (the numbers only).
# Exit status: 0 when every check passes; 3 when a margin requirement fails (limber lti
# margins' code); 1 when another check fails; 2 on bad usage.
set -euo pipefail

usage() { echo "usage: $0 LIMBER OUTDIR [--no-pictures]" >&2; exit 2; }
[ $# -ge 2 ] && [ $# -le 3 ] || usage
LIMBER=$1
OUT=$2
PICTURES=1
if [ $# -eq 3 ]; then
    [ "$3" = --no-pictures ] || usage
    PICTURES=0
fi
[ -x "$LIMBER" ] || { echo "$0: '$LIMBER' is not an executable" >&2; exit 2; }
HERE=$(cd "$(dirname "$0")" && pwd)

# ---- the vehicle and its analysis points: what changes for another vehicle file ----------
FLEX=$HERE/../vehicles/ascent_vehicle.json   # the flexible vehicle: bending and slosh
RIGID=$HERE/ascent_rigid.json                # the same vehicle rigid (see its "sources")
# One loop per control plane, PLANE=SIGNAL: the loop is broken at the autopilot's gimbal
# command SIGNAL (limber linearize --loop). The pitch-plane assembler has one plane.
LOOPS="pitch=autopilot.law.y"
# Blocks frozen at their operating values in every linear model: the flight program (the
# gravity turn integrates the flight-path angle, whose own divergence g sin(gamma)/V belongs to
# the trajectory, not to the attitude loop: the command is an input of the loop) and its clock.
# The rigid models freeze the beam too, and would freeze the tanks.
FROZEN="program clock"
FROZEN_RIGID="program clock vehicle.beam"
# The drawing: the beam's stations, the tank's bottom and the CG (from the vehicle file), the
# signals the flight page reads.
STATIONS=0,3,6,9,12,15,18,21,24,27,30
TANK=18
CG=15
RUN_LOGS=(--log vehicle.beam.w=w --log vehicle.x_e=x_e --log vehicle.z_e=z_e)
ANIMATE=(--attitude theta --position x_e,z_e --bending w --stations "$STATIONS"
         --slosh lox_state --tank "$TANK" --cg "$CG")
# The margins: the frequency range of the search (the drift of the trajectory below it, the
# actuator above), the closed-loop poles counted as marginal (the position x_e is an exact
# integrator: its pole is 0), and the requirements (exit 3 when one fails).
W_RANGE=(--w-min 0.01 --w-max 100)
DRIFT=(--drift-max 1e-6)
REQ_RIGID=(--pm-min 25 --gm-min 6 --gm-low-max -6)
REQ_FLEX=(--gm-min 3 --gm-low-max -6)
# The rigid vehicle must hold the flight program after the pitch-over within this (rad).
TRACK_MAX=0.01
# ------------------------------------------------------------------------------------------

mkdir -p "$OUT"
say() { printf '%s\n' "$*"; }
fail() { printf '%s: %s\n' "$0" "$*" >&2; exit 1; }

# The blocks of a diagram but the frozen ones, comma-separated (limber check lists them).
subgraph() {
    "$LIMBER" check "$1" | awk -v frozen=" $2 " '
        /^blocks:/ { on = 1; getline; next }
        /^$/ { on = 0 }
        on && index(frozen, " " $1 " ") == 0 { printf "%s%s", sep, $1; sep = "," }'
}

# Column NAME of CSV at the row where column qbar is largest: prints "time value".
at_maxq() {
    awk -F, -v want="$2" '
        NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "qbar") q = i; if ($i == want) c = i }
                  if (!q || !c) exit 1; next }
        NR == 2 || $q > best { best = $q; t = $1; v = $c }
        END { print t, v }' "$1"
}

# The largest |theta - theta_c| at or after time T0.
track_error() {
    awk -F, -v t0="$2" '
        NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "theta") a = i; if ($i == "theta_c") b = i }
                  next }
        $1 >= t0 { e = $a - $b; if (e < 0) e = -e; if (e > m) m = e }
        END { printf "%.3g\n", m }' "$1"
}

start=$(date +%s.%N)

say "== assemble"
"$LIMBER" vehicle assemble "$RIGID" -o "$OUT/rigid.xml"
"$LIMBER" vehicle assemble "$FLEX" -o "$OUT/flex.xml"
"$LIMBER" check "$OUT/rigid.xml" | sed -n 1p
"$LIMBER" check "$OUT/flex.xml" | sed -n 1p

# Both runs store a snapshot every output row, so every instant of the CSV can be linearized.
for v in rigid flex; do
    say "== fly the $v vehicle 0-150 s"
    "$LIMBER" run "$OUT/$v.xml" -q --stats "${RUN_LOGS[@]}" -o "$OUT/$v.csv" \
        --trajectory "$OUT/$v.lbt" --snapshot-every 0.5 2>&1
done

err=$(track_error "$OUT/rigid.csv" 15)
say "rigid: largest |theta - theta_c| after 15 s: $err rad"
awk -v e="$err" -v m="$TRACK_MAX" 'BEGIN { exit !(e < m) }' \
    || fail "the rigid vehicle leaves its flight program by $err rad (more than $TRACK_MAX)"

# Max-q from the flexible run's own output, and the 16 instants: every 10 s from 5 s, and max-q.
read -r TMAXQ QMAX < <(at_maxq "$OUT/flex.csv" qbar) || fail "no qbar column in flex.csv"
read -r _ HMAXQ < <(at_maxq "$OUT/flex.csv" altitude)
say "max-q: $QMAX Pa at t = $TMAXQ s, altitude $HMAXQ m"
AT=$({ seq 5 10 145; echo "$TMAXQ"; } | sort -g -u | paste -sd, -)
say "instants: $AT"
echo "$TMAXQ" > "$OUT/maxq.txt"
echo "$AT" > "$OUT/instants.txt"

for spec in $LOOPS; do
    plane=${spec%%=*}
    loop=${spec#*=}
    for v in rigid flex; do
        if [ $v = rigid ]; then frozen=$FROZEN_RIGID; req=("${REQ_RIGID[@]}")
        else frozen=$FROZEN; req=("${REQ_FLEX[@]}"); fi
        lin=$OUT/${v}_$plane.lin.json
        say "== $v, $plane: linearize at the 16 instants, loop broken at $loop"
        "$LIMBER" linearize "$OUT/$v.xml" --trajectory "$OUT/$v.lbt" --at "$AT" \
            --blocks "$(subgraph "$OUT/$v.xml" "$frozen")" --loop "$loop" -o "$lin"
        say "== $v, $plane: margins per instant (requirements: ${req[*]})"
        rc=0
        "$LIMBER" lti margins "$lin" "${W_RANGE[@]}" "${DRIFT[@]}" "${req[@]}" \
            -o "$OUT/${v}_${plane}_margins.csv" 2> "$OUT/${v}_${plane}_margins.txt" || rc=$?
        cat "$OUT/${v}_${plane}_margins.txt"
        [ $rc -eq 0 ] || { echo "$0: the $v vehicle fails its $plane requirements" >&2; exit $rc; }
        awk -F, -v tq="$TMAXQ" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
            $1 + 0 == tq + 0 { printf "  at max-q (t = %s s): phase margin %.1f deg at %.2f rad/s, gain margins %+.1f / %+.1f dB, delay margin %.3f s\n",
                $1, $c["pm_deg"], $c["w_gc"], $c["gm_low_db"], $c["gm_up_db"], $c["delay_margin_s"] }' \
            "$OUT/${v}_${plane}_margins.csv"
        # Every crossing at max-q: the flexible loop's worst one is a bending crossing.
        "$LIMBER" lti margins "$lin" --all --at "$TMAXQ" "${W_RANGE[@]}" \
            -o "$OUT/${v}_${plane}_maxq_crossings.csv"
        sed 's/^/    /' "$OUT/${v}_${plane}_maxq_crossings.csv"
    done
done

if [ $PICTURES -eq 1 ]; then
    say "== pictures"
    "$LIMBER" plot "$OUT/flex.csv" -o "$OUT/ascent_run.png" --height 900 \
        --panels 'theta,theta_c;alpha;qbar;altitude;engine_delta;eta;lox_state' \
        --title 'the flexible vehicle through ascent, 0-150 s'
    for spec in $LOOPS; do
        plane=${spec%%=*}
        for v in rigid flex; do
            "$LIMBER" lti margins "$OUT/${v}_$plane.lin.json" "${W_RANGE[@]}" "${DRIFT[@]}" \
                --plot "$OUT/ascent_${v}_${plane}_margins.png" > /dev/null 2>&1
            "$LIMBER" lti bode "$OUT/${v}_$plane.lin.json" --at "$TMAXQ" --w-min 0.1 --w-max 100 \
                --plot "$OUT/ascent_${v}_${plane}_bode.png" > /dev/null
        done
        "$LIMBER" lti poles "$OUT/flex_$plane.lin.json" --plot "$OUT/ascent_flex_${plane}_poles.png" > /dev/null
    done
    "$LIMBER" animate "$OUT/flex.csv" --flight "${ANIMATE[@]}" \
        --title 'ascent: the flexible vehicle, 0-150 s' -o "$OUT/ascent.html"
    ls "$OUT"/ascent*.png "$OUT/ascent.html" | sed "s|^$OUT/|  |"
fi

awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { printf "== done in %.1f s\n", e - s }'
