#!/bin/sh
# The 7-DOF arm on two buses, closed loop on vcan0 and vcan1 (created here
# when missing), in the VM boot of `make test`'s check_demo
# (tools/demo/scenarios.sh short): virtual_arm serves the Panda's joints 0-3
# on vcan0 and 4-6 on vcan1 (--iface vcan0:0-3,vcan1:4-6), gravcomp drives
# both from one bus file with two [bus NAME] sections, one controller
# cycle. The run: the arm holds; then every motor of vcan1 stops answering
# for 0.1 s (--silent-bus 1:T0:T1): the whole arm goes to the safe state,
# the joints on vcan0 too (the safe command is pure damping, the MIT
# motors' kd, as in the demo's scenario 4: the arm sinks instead of
# falling); once vcan1 answers again, gravcomp re-enables its motors,
# resumes and the arm holds again. Criteria in
# tests/vcan/check_two_buses.py, each named by the events it uses.
# Then a second run: a bus-off error frame on vcan1 (injected with cansend,
# as a controller's driver reports it) puts the arm in the safe state, and
# gravcomp's messages name the bus that went bus-off, not only "bus-off".
# Then a third: gravcomp --calibrate over both buses with the hold's PD in
# the drives (--calibrate-hold drive), four poses from a file.
# Usage: tests/vcan/check_two_buses.sh BUILD_DIR OUTDIR
set -u
. "$(dirname "$0")/../../tools/wait_for.sh"
build=$1
out=$2
mkdir -p "$out"
rm -f "$out"/*
ip link show vcan0 >/dev/null 2>&1 || { echo "check_two_buses: vcan0 does not exist" >&2; exit 1; }
if ! ip link show vcan1 >/dev/null 2>&1; then
    ip link add dev vcan1 type vcan && ip link set vcan1 up ||
        { echo "check_two_buses: cannot create vcan1 (needs root and the vcan module)" >&2; exit 1; }
fi
command -v candump >/dev/null 2>&1 || { echo "check_two_buses: candump (can-utils) is missing" >&2; exit 1; }

# The demo's arm (tools/demo/scenarios.sh): the Panda tilted by 30 degrees,
# MIT motors with a +-60 N m range, the Panda's friction near rest.
robot=panda
gravity=0,-4.905,-8.496
q0=0.3,-0.4,0.2,-2.0,0.3,1.6,0.5
stale_ms=20
safe_damping=5
silent_from=1.2
silent_to=${MDYN_TWO_BUSES_SILENT_TO:-1.3}
duration=5.2 # 3.9 s after the silence: the arm coasts about 2 s once resumed
rt_arm=""
rt_ctl=""
if chrt -f 1 true 2>/dev/null; then
    rt_ctl="--rt-priority 80"
    rt_arm="--rt-priority 70"
fi

# Motor IDs 1..7 as virtual_arm numbers them (joint j: FIRST_ID + j, on
# whichever interface it is); replies on master ID 0 on each bus.
{
    echo "[bus shoulder]"
    echo "interface = vcan0"
    echo "[bus wrist]"
    echo "interface = vcan1"
    echo "[motor ak80-9-60]"
    echo "p = -12.5 12.5"
    echo "v = -50 50"
    echo "t = -60 60"
    echo "kp = 0 500"
    echo "kd = 0 5"
    for j in 0 1 2 3 4 5 6; do
        echo "[joint j$j]"
        if [ "$j" -le 3 ]; then echo "bus = shoulder"; else echo "bus = wrist"; fi
        echo "protocol = mit"
        echo "node_id = $((j + 1))"
        echo "reply_id = 0"
        echo "motor = ak80-9-60"
        echo "torque_limit = 60"
        echo "stale_after_us = $((stale_ms * 1000))"
    done
} > "$out/two-buses.conf"

"$build/bin/gravcomp" --check --config "$out/two-buses.conf" --robot "$robot" --gravity "$gravity" \
    --allow-overload > "$out/check.txt" 2>&1 || { cat "$out/check.txt" >&2; exit 1; }

# The three runs' arm (its joints 0-3 on vcan0, 4-6 on vcan1) and
# controller. vcan has no bit rate: the load check assumes 1 Mbit/s, where
# the 4-joint bus is above 90 % at 1 kHz (--check prints it), so it is
# waived (--allow-overload).
arm_cmd="$build/bin/virtual_arm --iface vcan0:0-3,vcan1:4-6 --robot $robot --gravity $gravity --q0 $q0 --t-max 60
    --coulomb 0.5 --viscous 0.6 --hold 0.5 --watchdog-ms 25 --quiet $rt_arm"
ctl_cmd="$build/bin/gravcomp --config $out/two-buses.conf --robot $robot --gravity $gravity --rate 1000
    --allow-overload $rt_ctl"

candump -L vcan0 > "$out/vcan0.log" 2>/dev/null &
dump0=$!
candump -L vcan1 > "$out/vcan1.log" 2>/dev/null &
dump1=$!
# shellcheck disable=SC2086
$arm_cmd --silent-bus 1:$silent_from:$silent_to --duration $duration --linger 60 --csv "$out/arm.csv" \
    --events "$out/arm-events.csv" > "$out/arm.txt" 2>&1 &
arm=$!
sleep 0.3
# shellcheck disable=SC2086
$ctl_cmd --auto-resume 50 --safe-damping $safe_damping --summary-kv --duration 120 --events "$out/ctl-events.csv" \
    > "$out/ctl.txt" 2> "$out/ctl.err" &
ctl=$!
wait_for $arm "$out/arm-events.csv" ',end,' 1200 || true
stop_pair $ctl $arm
kill $dump0 $dump1 2>/dev/null
wait $dump0 2>/dev/null
wait $dump1 2>/dev/null
cat "$out/ctl.txt"
status=0
if [ $arc -ne 0 ] || [ $crc -ne 0 ]; then
    echo "check_two_buses: virtual_arm exit $arc, gravcomp exit $crc" >&2
    cat "$out/arm.txt" "$out/ctl.err" >&2
    status=1
fi
python3 tests/vcan/check_two_buses.py "$out" "$stale_ms" "$safe_damping" || status=1

# Bus-off on vcan1 at about 1 s of the controller's run, no --auto-resume:
# the run ends in the safe state (exit 1) and says which bus.
command -v cansend >/dev/null 2>&1 || { echo "check_two_buses: cansend (can-utils) is missing" >&2; exit 1; }
# shellcheck disable=SC2086
$arm_cmd --duration 60 > "$out/busoff-arm.txt" 2>&1 &
arm=$!
sleep 0.3
# shellcheck disable=SC2086
$ctl_cmd --safe-damping $safe_damping --duration 2 > "$out/busoff-ctl.txt" 2> "$out/busoff-ctl.err" &
ctl=$!
sleep 1
# An error frame: CAN_ERR_FLAG (0x20000000) with the class CAN_ERR_BUSOFF
# (0x40); cansend takes an 8-digit ID with the error flag as an error frame.
cansend vcan1 20000040#0000000000000000 || { echo "check_two_buses: cansend of the bus-off frame failed" >&2; status=1; }
wait $ctl
crc=$?
kill -INT $arm 2>/dev/null
wait $arm
want="the run ended in the safe state: bus-off on wrist (vcan1) (1 time)"
if [ $crc -ne 1 ] || ! grep -qF "$want" "$out/busoff-ctl.err"; then
    echo "check_two_buses: FAIL: bus-off on vcan1: gravcomp exit $crc (want 1) and stderr without '$want':" >&2
    cat "$out/busoff-ctl.err" >&2
    status=1
else
    echo "check_two_buses: bus-off on vcan1: $(grep -F 'SAFE STATE' "$out/busoff-ctl.err" | head -n 1)"
fi
# The calibration over both buses, with the PD in the drives (--calibrate-hold
# drive): 4 poses near q0, from a file. The fit itself is checked over one
# bus by program_calibrate.sh, and one bus against two bit for bit in
# tests/integration/test_calibrate.c; here: the sequence runs to its end
# over both buses, every pose measured, the model written and loadable, and
# the MIT commands on each bus carry the PD (kp > 0) while it runs. Four
# poses fit the arm loosely (a torque scale came out 0.90 here); loaded
# with torque limits of 40 N m, which a motor of +-60 N m at that scale
# still delivers (at 60, gravcomp refuses the model, naming the joint).

printf '%s\n' "0.3 -0.5 0.2 -2.1 0.3 1.6 0.5" "0.5 -0.3 0.4 -1.9 0.5 1.8 0.7" \
    "0.1 -0.6 0.0 -2.2 0.1 1.4 0.3" "0.4 -0.2 -0.1 -1.8 0.0 1.7 0.6" > "$out/cal-poses.txt"
candump -L vcan0 > "$out/cal-vcan0.log" 2>/dev/null &
dump0=$!
candump -L vcan1 > "$out/cal-vcan1.log" 2>/dev/null &
dump1=$!
# shellcheck disable=SC2086
$arm_cmd --duration 100000 > "$out/cal-arm.txt" 2>&1 &
arm=$!
sleep 0.3
# shellcheck disable=SC2086
$ctl_cmd --duration 1000 --calibrate "$out/cal.txt" --poses "$out/cal-poses.txt" --calibrate-speed 1.0 \
    --calibrate-kp 300,300,300,300,80,80,40 --calibrate-kd 12,12,8,8,1.5,1.5,0.5 --calibrate-hold drive \
    --events "$out/cal-ctl-events.csv" > "$out/cal-ctl.txt" 2> "$out/cal-ctl.err" &
ctl=$!
wait_for $ctl "$out/cal-ctl.err" 'calibration done' 3000 || true
stop_pair $ctl $arm
kill $dump0 $dump1 2>/dev/null
wait $dump0 2>/dev/null
wait $dump1 2>/dev/null
poses=$(grep -c ',calibration_pose,' "$out/cal-ctl-events.csv" 2>/dev/null)
plan="the hold's PD in the drives of joints 0,1,2,3,4,5,6"
# MIT commands (8 bytes to motor IDs 1..7) with kp (12 bits: byte 3's low
# nibble, byte 4) above 0, per bus
pd0=$(awk '$3 ~ /^00[1-4]#/ { d = substr($3, 5); if (length(d) == 16 && (substr(d, 8, 1) substr(d, 9, 2)) != "000") n++ } END { print n + 0 }' "$out/cal-vcan0.log")
pd1=$(awk '$3 ~ /^00[5-7]#/ { d = substr($3, 5); if (length(d) == 16 && (substr(d, 8, 1) substr(d, 9, 2)) != "000") n++ } END { print n + 0 }' "$out/cal-vcan1.log")
if [ $crc -ne 0 ] || [ "$poses" != 4 ] || ! grep -qF "$plan" "$out/cal-ctl.txt" || [ ! -s "$out/cal.txt" ] ||
    [ "$pd0" -lt 1000 ] || [ "$pd1" -lt 1000 ]; then
    echo "check_two_buses: FAIL: calibration over two buses: gravcomp exit $crc (want 0), $poses poses measured (want 4)," \
        "plan line with '$plan': $(grep -qF "$plan" "$out/cal-ctl.txt" && echo yes || echo no)," \
        "model $( [ -s "$out/cal.txt" ] && echo written || echo missing), PD frames $pd0 on vcan0 and $pd1 on vcan1 (want >= 1000 each):" >&2
    tail -n 5 "$out/cal-ctl.err" >&2
    status=1
elif sed 's/^torque_limit = 60$/torque_limit = 40/' "$out/two-buses.conf" > "$out/cal-use.conf" &&
    ! "$build/bin/gravcomp" --check --config "$out/cal-use.conf" --model "$out/cal.txt" --gravity $gravity \
        --allow-overload > "$out/cal-check.txt" 2>&1; then
    echo "check_two_buses: FAIL: the model calibrated over two buses does not load:" >&2
    cat "$out/cal-check.txt" >&2
    status=1
else
    echo "check_two_buses: ok   calibration over two buses, PD in the drives: 4 poses measured, $pd0 PD commands on" \
        "vcan0 and $pd1 on vcan1, the model written and loaded ($(grep 'residual rms' "$out/cal-ctl.txt" | sed 's/^calibration: //'))"
fi
exit $status
