#!/bin/sh
# gravcomp --calibrate set up with --check (no CAN access): the plan line
# (poses generated or read, base parameters, which torque scales are
# fitted and why the others are not), and every refusal with exit 2 and a
# message naming the option or file:line: the --calibrate-* options
# without --calibrate, with --no-comp or --payload, --poses and
# --calibrate-poses together, a pose file that cannot be opened, a pose
# with the wrong count, one beyond a joint's limits, gains with the wrong
# count; in the fixed-point build the refusal of the fit itself. The
# closed loop is tests/vcan/program_calibrate.sh.
# Usage: tests/integration/check_gravcomp_calibrate.sh BUILD_DIR SCALAR
build=${1:-build}
scalar=${2:-double}
gc=$build/bin/gravcomp
[ -x "$gc" ] || { echo "check_gravcomp_calibrate: $gc is missing (make test-build)" >&2; exit 1; }
script=check_gravcomp_calibrate
. "$(dirname "$0")/lib_check.sh"
base="--iface vcan0 --robot panda --t-max 60 --allow-overload --check"

# refused NAME WANT ARGS...: gravcomp $base ARGS exits 2 with WANT on stderr
# shellcheck disable=SC2086
refused() { n=$1 w=$2; shift 2; expect_refusal "$n" "$w" "$gc" $base "$@"; }

printf '0 0 0\n' > "$tmp/short.txt"
printf '# two poses\n0 0 0 -2 0 1.6 0.5\n\n0 0.3 0 -2 0 1.6 3.5\n' > "$tmp/beyond.txt"
printf '0 -0.3 0 -2 0 1.6 0.5\n0 0.3 0.5 -1.5 0.4 1.2 0.5\n0 0.6 -0.5 -2.2 -0.4 2.0 0.5\n0.5 -0.6 1.0 -1.0 1.0 1.0 0.5\n' > "$tmp/four.txt"
refused "--poses without --calibrate" "--poses and --calibrate-* go with --calibrate OUT" --poses "$tmp/four.txt"
refused "--calibrate-kp without --calibrate" "--poses and --calibrate-* go with --calibrate OUT" --calibrate-kp 100
refused "--calibrate with --no-comp" "--calibrate: not with --no-comp" --calibrate "$tmp/out.txt" --no-comp
refused "--calibrate with --payload" "--calibrate: not with --payload" --calibrate "$tmp/out.txt" --payload 6:0.3
refused "--poses and --calibrate-poses" "not with both --poses and --calibrate-poses" --calibrate "$tmp/out.txt" \
    --poses "$tmp/four.txt" --calibrate-poses 6
refused "--calibrate-poses 1" "--calibrate-poses" --calibrate "$tmp/out.txt" --calibrate-poses 1
refused "--calibrate-speed 9" "--calibrate-speed" --calibrate "$tmp/out.txt" --calibrate-speed 9
refused "--calibrate-hold without --calibrate" "--poses and --calibrate-* go with --calibrate OUT" --calibrate-hold drive
refused "--calibrate-hold motor" "--calibrate-hold 'motor': software or drive" --calibrate "$tmp/out.txt" --calibrate-hold motor

if [ "$scalar" = fixed ]; then
    refused "the fit in Q16.16" "the fixed-point build does not fit: use a double or float build" --calibrate "$tmp/out.txt"
    [ $status -eq 0 ] && say "the fixed-point build refuses --calibrate, and its options are checked"
    exit $status
fi
refused "a missing pose file" "--poses /nonexistent/poses.txt: cannot open" --calibrate "$tmp/out.txt" --poses /nonexistent/poses.txt
refused "a pose of 3 numbers" "short.txt:1: 3 positions, the model has 7 joints" --calibrate "$tmp/out.txt" --poses "$tmp/short.txt"
refused "a pose beyond joint 6's limits" "beyond.txt:4: joint 6: 3.5 rad is beyond its limits" --calibrate "$tmp/out.txt" \
    --poses "$tmp/beyond.txt"
refused "--calibrate-kp with 2 values" "--calibrate-kp has 2 values: give one (every joint) or 7" --calibrate "$tmp/out.txt" \
    --calibrate-kp 1,2

# accepted: the plan line, generated and from a file
"$gc" $base --calibrate "$tmp/out.txt" --calibrate-poses 8 > "$tmp/out" 2> "$tmp/err"
rc=$?
want="calibration: 8 poses generated (design condition number"
if [ $rc -eq 0 ] && grep -qF "$want" "$tmp/out" && grep -qF "torque scales fitted on joints 2,3 (reference joint 1; 0 sees no gravity" "$tmp/out" &&
    grep -qF "the hold's PD in software" "$tmp/out"; then
    say "ok: generated poses: $(grep '^calibration:' "$tmp/out")"
else
    bad "8 generated poses: exit $rc, no '$want' with the scales of joints 2,3 and the PD in software:"
    cat "$tmp/out" "$tmp/err" >&2
fi
# the PD in the drives: every joint of this MIT bus has one
"$gc" $base --calibrate "$tmp/out.txt" --calibrate-poses 8 --calibrate-hold drive > "$tmp/out" 2> "$tmp/err"
rc=$?
want="the hold's PD in the drives of joints 0,1,2,3,4,5,6"
if [ $rc -eq 0 ] && grep -qF "$want" "$tmp/out"; then
    say "ok: --calibrate-hold drive: $want"
else
    bad "--calibrate-hold drive: exit $rc, no '$want':"
    cat "$tmp/out" "$tmp/err" >&2
fi
"$gc" $base --calibrate "$tmp/out.txt" --poses "$tmp/four.txt" > "$tmp/out" 2> "$tmp/err"
rc=$?
if [ $rc -eq 0 ] && grep -qF "calibration: 4 poses from $tmp/four.txt" "$tmp/out"; then
    say "ok: a pose file: $(grep '^calibration:' "$tmp/out" | cut -c1-60)..."
else
    bad "four poses from a file: exit $rc:"
    cat "$tmp/out" "$tmp/err" >&2
fi
[ -e "$tmp/out.txt" ] && bad "--check wrote the model file"
[ $status -eq 0 ] && say "the set-up of --calibrate and its refusals as documented"
exit $status
