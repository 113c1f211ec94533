#!/usr/bin/env bash
# The ascent demo (docs/ascent.md): the spatial launch vehicle assembled from its data file and
# flown 0-150 s through max-q in 3D, first rigid (the paper's first design stage), then with
# bending in both planes and two-axis slosh; its trajectory stored, linearized at 16 instants,
# the margins per instant in roll, pitch and yaw, the plots and the 3D animation.
#
#   usage: examples/ascent/demo.sh LIMBER OUTDIR [--no-pictures]
#
# LIMBER is the limber binary (build/limber), OUTDIR the folder for every file it writes
# (created). --no-pictures leaves out the PNGs and the HTML page (the numbers only).
# Exit status: 0 when every check passes; 3 when a margin requirement fails; 1 when another
# check fails (the closed loop unstable at an instant, the vehicle off its flight program);
# 2 on bad usage.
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
VEHICLE=$HERE/../vehicles/ascent_3d.json
# The rigid vehicle is the same file assembled with --rigid: no bending, no slosh, the liquid
# carried rigidly.
# The loop is broken at the autopilot's output, the channel commands [roll, pitch, yaw] before
# the engine mixer (limber linearize --loop: a 3 x 3 loop transfer); each channel's margins are
# those of its diagonal pair, CHANNEL=INDEX.
LOOP=autopilot.law.y
CHANNELS="roll=1 pitch=2 yaw=3"
PLOT_CHANNELS="pitch yaw"   # the channels drawn (margins against time, Bode at max-q)
# Blocks frozen at their operating values in every linear model: the flight program (the
# gravity turn integrates the flight-path angle, whose own divergence g sin(gamma)/V belongs to
# the trajectory, not to the attitude loop: the command is an input of the loop) and its clock.
FROZEN="program clock"
# What the runs log beyond the diagram's own logs, and what the flight page draws.
LOGS_RIGID=(--log vehicle.pos=pos --log vehicle.quat=quat)
LOGS_FLEX=("${LOGS_RIGID[@]}" --log vehicle.beam_pitch.w=w --log vehicle.beam_yaw.w=v)
ANIMATE=(--attitude quat --position pos --bending w --stations 0,3,6,9,12,15,18,21,24,27,30
         --slosh 'lox_state[2]' --tank 18)
# The page turns the body about one station: the CG at max-q (the run's x_cg column there).
CG_COLUMN=x_cg
# The attitude must hold the flight program after the pitch-over (15 s) within TRACK_MAX rad:
# ANGLE=COMMAND columns of the run.
TRACK="euler[2]=theta_c euler[3]=psi_c"
TRACK_MAX=0.01
# The margins: the frequency range of the search (the trajectory's drift below it, the
# actuator above); the closed-loop poles counted as marginal (the horizontal position is an
# exact integrator: poles at 0); the requirements of every channel at every instant (the
# flexible loop's phase margin is a bending crossing's: none asked).
W_RANGE=(--w-min 0.01 --w-max 100)
DRIFT=1e-6
REQ_RIGID="pm_min=10 gm_up_min=3 gm_low_max=-3"
REQ_FLEX="gm_up_min=1 gm_low_max=-3"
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

# Column NAME of CSV at time T.
column_at() { # CSV NAME T
    awk -F, -v want="$2" -v t="$3" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == want) c = i
                                              if (!c) exit 1; next }
        $1 + 0 == t + 0 { print $c; exit }' "$1"
}

# The row of CSV where column qbar is largest: prints "time qbar altitude".
at_maxq() {
    awk -F, '
        NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "qbar") q = i; if ($i == "altitude") h = i }
                  if (!q || !h) exit 1; next }
        NR == 2 || $q > best { best = $q; t = $1; alt = $h }
        END { print t, best, alt }' "$1"
}

# The largest |ANGLE - COMMAND| at or after time T0.
track_error() { # CSV T0 ANGLE COMMAND
    awk -F, -v t0="$2" -v a="$3" -v b="$4" '
        NR == 1 { for (i = 1; i <= NF; i++) { if ($i == a) ia = i; if ($i == b) ib = i }
                  if (!ia || !ib) exit 1; next }
        $1 >= t0 { e = $ia - $ib; if (e < 0) e = -e; if (e > m) m = e }
        END { printf "%.3g\n", m }' "$1"
}

# The instants whose closed-loop poles (lti poles' table) have a real part above DRIFT.
unstable_instants() {
    awk -F, -v d="$DRIFT" 'NR > 1 { m = -1e300
        for (i = 2; i <= NF; i += 2) if ($i != "" && $i + 0 > m) m = $i + 0
        if (m > d) printf "%s (max re %g) ", $1, m }' "$1"
}

# The instants of a margins table that fail REQ ("pm_min=.. gm_up_min=.. gm_low_max=..").
failing_instants() { # CSV REQ
    awk -F, -v req="$2" '
        function num(s) { return s == "inf" ? 1e308 : s == "-inf" ? -1e308 : s + 0 }
        BEGIN { q["pm_min"] = -1; q["gm_up_min"] = -1e308; q["gm_low_max"] = 1e308
                n = split(req, r, " "); for (k = 1; k <= n; k++) { split(r[k], kv, "="); q[kv[1]] = kv[2] } }
        NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        { pm = num($c["pm_deg"]); if (pm < 0) pm = -pm; why = ""
          if (pm < q["pm_min"]) why = why " |pm| " $c["pm_deg"]
          if (num($c["gm_up_db"]) < q["gm_up_min"]) why = why " gm_up " $c["gm_up_db"]
          if (num($c["gm_low_db"]) > q["gm_low_max"]) why = why " gm_low " $c["gm_low_db"]
          if (why != "") printf "t = %s:%s; ", $1, why }' "$1"
}

start=$(date +%s.%N)

say "== assemble $(basename "$VEHICLE"), rigid and flexible"
"$LIMBER" vehicle assemble "$VEHICLE" --rigid -o "$OUT/rigid.xml"
"$LIMBER" vehicle assemble "$VEHICLE" -o "$OUT/flex.xml"
"$LIMBER" check "$OUT/rigid.xml" | sed -n 1p
"$LIMBER" check "$OUT/flex.xml" | sed -n 1p

# Both runs store a snapshot every output row, so every instant of the CSV can be linearized.
# They run side by side.
say "== fly the rigid and the flexible vehicle 0-150 s"
"$LIMBER" run "$OUT/rigid.xml" -q --stats "${LOGS_RIGID[@]}" -o "$OUT/rigid.csv" \
    --trajectory "$OUT/rigid.lbt" --snapshot-every 0.5 2> "$OUT/rigid.run.txt" & pid=$!
"$LIMBER" run "$OUT/flex.xml" -q --stats "${LOGS_FLEX[@]}" -o "$OUT/flex.csv" \
    --trajectory "$OUT/flex.lbt" --snapshot-every 0.5 2> "$OUT/flex.run.txt" ||
    { cat "$OUT/flex.run.txt" >&2; fail "the flexible run failed"; }
wait $pid || { cat "$OUT/rigid.run.txt" >&2; fail "the rigid run failed"; }
for v in rigid flex; do
    say "$v: $(cat "$OUT/$v.run.txt")"
    for pair in $TRACK; do
        err=$(track_error "$OUT/$v.csv" 15 "${pair%%=*}" "${pair#*=}") ||
            fail "$v.csv lacks the columns ${pair%%=*}, ${pair#*=}"
        say "$v: largest |${pair%%=*} - ${pair#*=}| after 15 s: $err rad"
        awk -v e="$err" -v m="$TRACK_MAX" 'BEGIN { exit !(e < m) }' ||
            fail "the $v vehicle leaves its flight program by $err rad (more than $TRACK_MAX)"
    done
done

# Max-q from the flexible run's own output, and the 16 instants: every 10 s from 5 s, and max-q.
read -r TMAXQ QMAX HMAXQ < <(at_maxq "$OUT/flex.csv") || fail "no qbar or altitude in flex.csv"
say "max-q: $QMAX Pa at t = $TMAXQ s, altitude $HMAXQ m"
AT=$({ seq 5 10 145; echo "$TMAXQ"; } | sort -g -u | paste -sd, -)
say "instants: $AT"
echo "$TMAXQ" > "$OUT/maxq.txt"
echo "$AT" > "$OUT/instants.txt"

rc_req=0
for v in rigid flex; do
    if [ $v = rigid ]; then req=$REQ_RIGID; else req=$REQ_FLEX; fi
    blocks=$(subgraph "$OUT/$v.xml" "$FROZEN")
    say "== $v: linearize at the 16 instants, the loop broken at $LOOP, and closed"
    "$LIMBER" linearize "$OUT/$v.xml" --trajectory "$OUT/$v.lbt" --at "$AT" \
        --blocks "$blocks" --loop "$LOOP" -o "$OUT/$v.lin.json"
    "$LIMBER" linearize "$OUT/$v.xml" --trajectory "$OUT/$v.lbt" --at "$AT" \
        --blocks "$blocks" --input "$LOOP" --output "$LOOP" -o "$OUT/${v}_closed.lin.json"
    "$LIMBER" lti poles "$OUT/${v}_closed.lin.json" -o "$OUT/${v}_closed_poles.csv"
    bad=$(unstable_instants "$OUT/${v}_closed_poles.csv")
    [ -z "$bad" ] || fail "the $v closed loop is unstable at t = $bad"
    say "$v: the closed loop (all channels) stable at the 16 instants (poles above $DRIFT: none)"
    for spec in $CHANNELS; do
        ch=${spec%%=*}
        pair=(--input "$LOOP[${spec#*=}]" --output "$LOOP[${spec#*=}]")
        m=$OUT/${v}_${ch}_margins.csv
        plot=()
        case " $PLOT_CHANNELS " in *" $ch "*)
            [ $PICTURES -eq 1 ] && plot=(--plot "$OUT/ascent_${v}_${ch}_margins.png") ;;
        esac
        "$LIMBER" lti margins "$OUT/$v.lin.json" "${pair[@]}" "${W_RANGE[@]}" "${plot[@]}" \
            -o "$m" 2> "$OUT/${v}_${ch}_margins.txt" ||
            { cat "$OUT/${v}_${ch}_margins.txt" >&2; fail "limber lti margins failed ($v, $ch)"; }
        "$LIMBER" lti margins "$OUT/$v.lin.json" "${pair[@]}" --all --at "$TMAXQ" \
            "${W_RANGE[@]}" -o "$OUT/${v}_${ch}_maxq_crossings.csv"
        awk -F, -v tq="$TMAXQ" -v name="$v $ch" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
            function db(s) { return s ~ /inf/ ? s : sprintf("%+.1f", s) }
            $1 + 0 == tq + 0 { printf "%s at max-q: phase margin %.1f deg at %.2f rad/s, gain margins %s / %s dB, delay margin %.3f s\n",
                name, $c["pm_deg"], $c["w_gc"], db($c["gm_low_db"]), db($c["gm_up_db"]), $c["delay_margin_s"] }' "$m"
        bad=$(failing_instants "$m" "$req")
        if [ -n "$bad" ]; then
            echo "$0: the $v vehicle's $ch channel fails $req at $bad" >&2
            rc_req=3
        fi
    done
done
[ $rc_req -eq 0 ] || exit $rc_req
say "requirements: rigid $REQ_RIGID, flexible $REQ_FLEX: met in every channel at every instant"

if [ $PICTURES -eq 1 ]; then
    say "== pictures"
    "$LIMBER" plot "$OUT/flex.csv" -o "$OUT/ascent_run.png" --width 900 --height 1250 \
        --panels 'euler[2],theta_c;alpha,beta;qbar;altitude;engine_l_delta_y;eta_pitch;eta_yaw;lox_state' \
        --title 'the flexible spatial vehicle through ascent, 0-150 s'
    for v in rigid flex; do
        for spec in $CHANNELS; do
            ch=${spec%%=*}
            case " $PLOT_CHANNELS " in *" $ch "*) ;; *) continue ;; esac
            pair=(--input "$LOOP[${spec#*=}]" --output "$LOOP[${spec#*=}]")
            "$LIMBER" lti bode "$OUT/$v.lin.json" "${pair[@]}" --at "$TMAXQ" --w-min 0.1 \
                --w-max 100 --plot "$OUT/ascent_${v}_${ch}_bode.png" > /dev/null
        done
    done
    "$LIMBER" lti poles "$OUT/flex_closed.lin.json" --plot "$OUT/ascent_flex_closed_poles.png" > /dev/null
    cg=$(column_at "$OUT/flex.csv" "$CG_COLUMN" "$TMAXQ") || fail "no $CG_COLUMN in flex.csv"
    "$LIMBER" animate "$OUT/flex.csv" --flight "${ANIMATE[@]}" --cg "$cg" \
        --title 'ascent: the flexible spatial vehicle, 0-150 s' -o "$OUT/ascent.html"
    ls "$OUT"/ascent*.png "$OUT/ascent.html" | sed "s|^$OUT/|  |"
fi

awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { printf "== done in %.1f s\n", e - s }'
