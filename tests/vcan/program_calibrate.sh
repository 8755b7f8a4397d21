#!/bin/sh
# gravcomp --calibrate against virtual_arm on vcan0, the true arm unlike
# the model (issue 14): the Panda with every link's mass 25 % above the
# model's (--mass-scale 1.25), every centre of mass 2 cm off
# (--com-shift all:0.02,0,0) and joint 3's motor giving 1.3 times the
# torque it is told and reports (--torque-scale 3:1.3).
#   1. gravcomp --calibrate OUT with the nominal model moves the arm through
#      N generated poses and writes OUT; tests/vcan/calib_compare checks
#      OUT against the true arm: every base parameter within 2 % of the
#      largest, every torque scale within 2 % (joint 3's 1.3, the others 1);
#   2. the nominal model drifts more than 0.2 rad in the last 1 s of a 2 s
#      hold; 3. OUT holds within 0.01 rad; 4. SIGINT during the moves
#      stops them and leaves the arm held, a second one ends the run.
# In make test's VM boot (tools/demo/scenarios.sh), default build.
# Usage: program_calibrate.sh BUILD_DIR [POSES]
build=${1:-build}
poses=${2:-8}
# The calibration holds its poses with the PD in the drives (MIT frames):
# no bus delay in the loop, so the averaged torques are quieter. With the
# PD in software (the torque command) the fitted scales here were 1.1-1.5 %
# off in three VM runs and the calibrated model drifted 0.034 rad in one
# (0.2 N m of friction holds only a smaller error); in the drives 0.24 %.
# The SIGINT hold (step 4) is measured with the software PD.
hold=${MDYN_CALIBRATE_HOLD:-drive}
bin=$build/bin
name=program_calibrate
. "$(dirname "$0")/program_lib.sh"
q0=0.3,-0.4,0.2,-2.0,0.3,1.6,0.5
true_arm="--mass-scale 1.25 --com-shift all:0.02,0,0 --torque-scale 3:1.3"
arm="--iface vcan0 --robot panda --q0 $q0 --t-max 60 --coulomb 0.2 --viscous 0.05 --hold 0.3 --quiet --watchdog-ms 150 $true_arm"
# the bus (ctl_bus) and the nominal model; a calibrated model replaces the
# robot (gravcomp refuses --robot with --model)
ctl_bus="--iface vcan0 --motor ak80-9 --t-max 60 --rate 1000 --stale-ms 100 --allow-overload $rt_ctl"
ctl="$ctl_bus --robot panda"
arm="$arm $rt_arm"
t0=$(date +%s.%N)

# start_calibration NAME [ARM OPTIONS] [HOLD]: virtual_arm (its clock runs
# as long as it takes) and gravcomp --calibrate $out/NAME.txt
# --calibrate-hold HOLD (default $hold), both in the background (arm_pid,
# ctl_pid); gravcomp's output in $out/NAME.out, .err.
start_calibration() {
    # shellcheck disable=SC2086
    "$bin/virtual_arm" $arm --duration 100000 --events "$out/$1.arm-events.csv" $2 > /dev/null 2> "$out/$1.arm.err" &
    arm_pid=$!
    sleep 0.3
    # shellcheck disable=SC2086
    "$bin/gravcomp" $ctl --calibrate "$out/$1.txt" --calibrate-poses "$poses" --calibrate-speed 1.0 \
        --calibrate-kp 300,300,300,300,80,80,40 --calibrate-kd 12,12,8,8,1.5,1.5,0.5 --calibrate-hold "${3:-$hold}" \
        --duration 1000 \
        --events "$out/$1.ctl-events.csv" > "$out/$1.out" 2> "$out/$1.err" &
    ctl_pid=$!
}
# wait_line FILE TEXT N: until gravcomp prints TEXT into FILE or exits, at
# most N times 0.1 s.
wait_line() {
    wait_for $ctl_pid "$1" "$2" "$3" || true
}
# 1. the calibration
start_calibration cal
wait_line "$out/cal.err" 'calibration done' 6000
stop_pair $ctl_pid $arm_pid
grep '^calibration:' "$out/cal.out" | head -n 3
grep 'calibration' "$out/cal.err" | tail -n 2
if [ $crc -ne 0 ] || [ ! -s "$out/cal.txt" ]; then
    fail "1 gravcomp --calibrate: exit $crc, $( [ -s "$out/cal.txt" ] && echo "model written" || echo "no model written"): $(tail -n 3 "$out/cal.err")"
elif "$build/tests/vcan/calib_compare" panda 0,0,-9.81 1.25 all:0.02,0,0 3 1.3 "$out/cal.txt" 0.02 > "$out/compare.txt"; then
    pass "1 $(tail -n 1 "$out/compare.txt" | sed 's/^calib_compare: //')"
else
    cat "$out/compare.txt"
    fail "1 the calibrated model is not within 2 % of the true arm (above)"
fi

# run NAME GRAVCOMP-OPTIONS [BASE]: one hold of 2 s of the arm (0.3 s held
# first) by gravcomp BASE (default $ctl) GRAVCOMP-OPTIONS; its drift over
# the last 1 s in $d
run() {
    # shellcheck disable=SC2086
    "$bin/virtual_arm" $arm --duration 2.0 --linger 2 --csv "$out/$1.csv" > /dev/null 2> "$out/$1.arm.err" &
    arm_pid=$!
    # shellcheck disable=SC2086
    "$bin/gravcomp" ${3:-$ctl} $2 --duration 2.3 > "$out/$1.out" 2> "$out/$1.err"; crc=$?
    kill -INT $arm_pid 2>/dev/null; wait $arm_pid
    d=$(drift_last "$out/$1.csv" 1.0 7)
}
run nominal ""
if [ $crc -ne 0 ]; then fail "2 nominal model: gravcomp exit $crc: $(tail -n 2 "$out/nominal.err")"
elif awk -v d="$d" 'BEGIN { exit !(d > 0.2) }'; then pass "2 the nominal model drifts $d rad in the last 1 s (> 0.2)"
else fail "2 the nominal model drifted only $d rad in the last 1 s (want > 0.2: the check would mean nothing)"; fi
if [ -s "$out/cal.txt" ]; then
    run calibrated "--model $out/cal.txt" "$ctl_bus"
    if [ $crc -ne 0 ]; then fail "3 calibrated model: gravcomp exit $crc: $(tail -n 2 "$out/calibrated.err")"
    elif awk -v d="$d" 'BEGIN { exit !(d <= 0.01) }'; then pass "3 the calibrated model holds within $d rad (last 1 s, <= 0.01)"
    else fail "3 the calibrated model drifted $d rad in the last 1 s (> 0.01)"; fi
else
    fail "3 no calibrated model to hold with"
fi

# 4. SIGINT during the moves: they stop and the arm stays held (no drift
# beyond 0.01 rad from 2.5 to 4.0 s after gravcomp's calibration_held
# event, where the nominal model alone lets it fall; before that the arm
# stops from the move's speed against its friction); a second SIGINT ends
# the run, exit 1, saying why.
start_calibration int "--csv $out/int.csv" software
wait_line "$out/int.err" 'calibration: moving through' 600
sleep 1.0
kill -INT $ctl_pid 2>/dev/null
sleep 4.5 # the window below ends 0.5 s before the second SIGINT
held=$(grep -c 'SIGINT: calibration stopped' "$out/int.err")
stop_pair $ctl_pid $arm_pid
d=$(drift_after_event "$out/int.csv" "$out/int.arm-events.csv" "$out/int.ctl-events.csv" calibration_held 2.5 4.0 7)
if [ "$held" != 1 ]; then
    fail "4 SIGINT during the moves: no 'calibration stopped' line: $(tail -n 3 "$out/int.err")"
elif ! awk -v d="$d" 'BEGIN { exit !(d <= 0.01) }'; then
    fail "4 after SIGINT the arm moved $d rad from 2.5 to 4.0 s after the hold (want <= 0.01; 99: no record of that window, 98: the simulator stalled in it)"
elif [ $crc -ne 1 ] || ! grep -q 'interrupted (SIGINT)' "$out/int.err" || [ -e "$out/int.txt" ]; then
    fail "4 the second SIGINT: exit $crc (want 1 and 'interrupted (SIGINT)', no model written): $(tail -n 2 "$out/int.err")"
else
    pass "4 SIGINT during the moves: held within $d rad from 2.5 to 4.0 s after the hold; the second SIGINT: exit 1, no model written"
fi

echo "program_calibrate: $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s for the calibration, the two holds and the interruption"
if [ $fails -ne 0 ]; then
    for f in "$out"/*.err; do echo "--- $f"; tail -n 8 "$f"; done
fi
rm -rf "$out"
[ $fails -eq 0 ]
