#!/usr/bin/env bash
# The option conventions every command shares (tools/opts.h, docs/cli.md "Options"): --help
# exits 0 with a usage line, an unknown option gets exit 2 and "limber CMD: ...", --opt=value
# equals --opt value; the generated bash completion offers each command's options and choices;
# the generated man pages format without a warning.
# Run by ctest as: bash cli_options.sh path-to-limber source-dir
set -u
limber=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
fail=0
bad() {
    echo "FAIL: $*"
    fail=1
}
d="$src/diagrams"

# 1. --help and unknown options, for every command the registry lists.
cmds="run check blocks convert linearize new-block test-block mc mc-merge completion man schema
      lti-tf lti-poles lti-zeros lti-bode lti-margins lti-step lti-impulse lti-modes lti-lqr
      lti-kalman lti-reduce lti-compare"
for c in $cmds; do
    words=${c/-/ }
    case $c in new-block | test-block | mc-merge) words=$c ;; esac
    # shellcheck disable=SC2086
    out=$("$limber" $words --help 2>&1) || bad "limber $words --help exited $?"
    [[ $out == "usage: limber $words "* ]] || bad "limber $words --help: $(echo "$out" | head -n 1)"
    # shellcheck disable=SC2086
    msg=$("$limber" $words --no-such-option 2>&1 >/dev/null)
    rc=$?
    [ $rc = 2 ] || bad "limber $words --no-such-option exited $rc"
    [ "$(echo "$msg" | head -n 1)" = "limber $words: unknown option '--no-such-option'" ] ||
        bad "limber $words --no-such-option: $msg"
done

# 2. --opt=value is --opt value, for a command of each kind of value.
"$limber" run "$d/pitch_loop.xml" --stop-time 3 --solver=rk4 --step=0.01 -o a.csv &&
    "$limber" run "$d/pitch_loop.xml" --stop-time=3 --solver rk4 --step 0.01 --output=b.csv ||
    bad "run with --opt=value"
cmp -s a.csv b.csv || bad "run: --opt=value and --opt value differ"
"$limber" linearize "$d/pitch_loop.xml" --at=5 --input=ctrl.y --output=airframe.theta \
    --format=m -o a.m && "$limber" linearize "$d/pitch_loop.xml" --at 5 --input ctrl.y \
    --output airframe.theta --format m -o b.m || bad "linearize with --opt=value"
cmp -s a.m b.m || bad "linearize: --opt=value and --opt value differ"
expect_msg() { # expect_msg MESSAGE ARGS...: exit 2 and this first line on standard error
    local want=$1 got rc
    shift
    got=$("$limber" "$@" 2>&1 >/dev/null | head -n 1)
    rc=$("$limber" "$@" >/dev/null 2>&1; echo $?)
    [ "$rc" = 2 ] && [ "$got" = "$want" ] || bad "limber $*: exit $rc, '$got', expected '$want'"
}
expect_msg "limber linearize: --format needs 'json', 'm', 'mat', 'mat73' or 'mat5', got 'hdf'" \
    linearize "$d/pitch_loop.xml" --at 5 --input ctrl.y --output ctrl.y --format=hdf
expect_msg "limber linearize: --pade-order needs a whole number from 1 to 10, got '11'" \
    linearize "$d/pitch_loop.xml" --at 5 --input ctrl.y --output ctrl.y --pade-order=11
expect_msg "limber tune: --pade-order needs a whole number from 1 to 10, got '0'" \
    tune "$d/pitch_loop.xml" --param Kp --loop ctrl.y --at 5 --pm-min 30 --pade-order=0
# The shared linearizer options (cli_opts_lin) reach linearize: three Pade states for the delay.
"$limber" linearize "$d/deadtime_pi.xml" --at 1 --input limit.y --output plant.y \
    --blocks dead,plant --pade-order 3 --format m -o pade.m || bad "linearize --pade-order 3"
grep -q "StateName = {'dead.pade1', 'dead.pade2', 'dead.pade3', 'plant.x1'}" pade.m ||
    bad "linearize --pade-order 3: $(grep StateName pade.m)"
expect_msg "limber mc: --jobs needs a whole number from 1 to 256, got '300'" \
    mc "$d/pitch_loop.xml" --runs=2 --jobs=300
expect_msg "limber lti: unknown command 'bod'; did you mean 'bode'?" lti bod x.lin.json
expect_msg "limber: unknown command 'rnu'; did you mean 'run'?" rnu
expect_msg "limber convert: no file given" convert
expect_msg "limber convert: unexpected argument 'c'" convert a b c
expect_msg "limber lti bode: unknown option '--worst'" lti bode x.lin.json --worst
expect_msg "limber completion: only bash is supported, not 'zsh'" completion zsh
expect_msg "limber run: --set needs a value" run "$d/pitch_loop.xml" --set

# 3. Completion: the script is valid bash, and completes what the tables declare.
"$limber" completion bash >limber.bash || bad "limber completion bash exited $?"
bash -n limber.bash || bad "the completion script is not valid bash"
complete_words() { # complete_words WORD...: what _limber offers for the last word
    # shellcheck disable=SC1091
    bash -c 'source ./limber.bash; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _limber;
             printf "%s\n" "${COMPREPLY[@]}"' _ "$@"
}
[ "$(complete_words limber ru)" = run ] || bad "completion of 'ru': $(complete_words limber ru)"
[ "$(complete_words limber run x.xml --stop-t)" = --stop-time ] ||
    bad "completion of --stop-t: $(complete_words limber run x.xml --stop-t)"
[ "$(complete_words limber run x.xml --solver rk | tr '\n' ' ')" = "rk4 " ] ||
    bad "completion of --solver rk: $(complete_words limber run x.xml --solver rk)"
[ "$(complete_words limber run x.xml --zero-crossings = o | tr '\n' ' ')" = "on off " ] ||
    bad "completion of --zero-crossings=o: $(complete_words limber run x.xml --zero-crossings = o)"
[ "$(complete_words limber lti bo)" = bode ] || bad "completion of lti bo"
[ "$(complete_words limber lti margins f.json --wo)" = --worst ] || bad "completion of --wo"
[ -z "$(complete_words limber lti bode f.json --wo)" ] || bad "bode offers --worst"
[ "$(complete_words limber mc f.xml --ru)" = --runs ] || bad "completion of mc --ru"

# 4. Man pages: one per command and lti command; each formats without a warning.
"$limber" man --dir man || bad "limber man --dir exited $?"
for p in limber limber-run limber-mc limber-linearize limber-lti limber-lti-bode \
    limber-lti-compare limber-plot limber-completion; do
    [ -s "man/$p.1" ] || bad "no man page $p.1"
done
if command -v groff >/dev/null; then
    for f in man/*.1; do
        warn=$(groff -man -Tutf8 -ww -z "$f" 2>&1)
        [ -z "$warn" ] || bad "$f: groff: $warn"
    done
    groff -man -Tascii -P-cbou man/limber-run.1 2>/dev/null | grep -q -- '--stop-time T' ||
        bad "limber-run.1 does not list --stop-time T"
else
    echo "cli_options: groff is not installed; the man pages are not formatted"
fi
"$limber" man run | cmp -s - man/limber-run.1 || bad "limber man run differs from limber-run.1"

echo "cli_options: $(echo $cmds | wc -w) commands' help and errors, completion, $(ls man | wc -l) man pages"
exit $fail
