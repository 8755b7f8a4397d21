#!/bin/sh
# virtual_arm on vcan0 (which must exist and be up), end to end, run inside
# the VM boot of `make test`'s check_demo (tools/demo/scenarios.sh short):
#  1. for each protocol (mit, mit-damiao, cia402, odrive, robstride,
#     myactuator, and mit-damiao over CAN FD on an FD-capable vcan, MTU 72)
#     gravcomp holds the arm that virtual_arm simulates,
#     configured by a bus file written here; a Damiao drive configured with
#     another TMAX (--damiao-range) is refused by gravcomp's range check,
#     with the message naming the joint and both ranges;
#  2. each fault option of virtual_arm produces its fault, seen in its CSV and
#     events and in a candump capture of the bus; for the Robstride and
#     MyActuator drive faults also that gravcomp sees them and goes safe
#     (its handling of the others: tests/vcan/program_recovery.sh and the
#     jointbus vcan tests).
# The criteria are in tests/vcan/check_virtual_arm.py, each named by the
# events it uses. Usage: tests/vcan/check_virtual_arm.sh BUILD_DIR OUTDIR
set -u
. "$(dirname "$0")/../../tools/wait_for.sh"
build=$1
out=$2
mkdir -p "$out"
rm -f "$out"/*
ip link show vcan0 >/dev/null 2>&1 || { echo "check_virtual_arm: vcan0 does not exist" >&2; exit 1; }
command -v candump >/dev/null 2>&1 || { echo "check_virtual_arm: candump (can-utils) is missing" >&2; exit 1; }

robot=mit_arm3
q0=0.3,-0.6,0.9
ifc=vcan0
arm="$build/bin/virtual_arm --robot $robot --q0 $q0 --hold 0.5 --linger 30 --quiet"
ctl="$build/bin/gravcomp --robot $robot --rate 1000 --summary-kv"
# The fault runs show what virtual_arm does, so gravcomp must not undo it:
# no automatic resume, and the drives enabled once, at the start (its own
# recovery is tested by tests/vcan/program_recovery.sh).
no_recovery="--reenable-ms 0"
rt_arm=""
rt_ctl=""
if chrt -f 1 true 2>/dev/null; then
    rt_ctl="--rt-priority 80"
    rt_arm="--rt-priority 70"
fi

# bus PROTOCOL FILE: three joints of one protocol, IDs as virtual_arm's defaults
# (mit-damiao-fd: mit-damiao on an FD bus, FD frames with bit-rate switch).
bus() {
    {
        echo "[bus]"
        echo "interface = $ifc"
        [ "$1" != mit-damiao-fd ] || { echo "fd = yes"; echo "bitrate = 1000000"; echo "data_bitrate = 5000000"; }
        echo "retry_us = 10000"
        echo "sequence_timeout_us = 4000000"
        for j in 0 1 2; do
            echo "[joint j$j]"
            echo "protocol = ${1%-fd}"
            echo "node_id = $((j + 1))"
            echo "torque_limit = 18"
            echo "stale_after_us = 50000"
            case $1 in
            mit) echo "reply_id = 0"; echo "motor = ak80-9" ;;
            mit-damiao*) echo "reply_id = $((0x11 + j))"; echo "motor = ak80-9" ;;
            cia402) echo "rated_torque = 20"; echo "heartbeat_timeout_us = 500000" ;;
            robstride) echo "motor = rs03" ;;
            myactuator) echo "torque_constant = 2" ;;
            esac
        done
    } > "$2"
}

# run NAME PROTOCOL DURATION "ARM OPTIONS": the arm and the controller side by
# side (and candump), until the arm logs its end; files NAME-* in $out.
run() {
    name=$1
    proto=$2
    dur=$3
    echo "check_virtual_arm: $name ($(date +%s.%N | cut -c1-14))"
    bus "$proto" "$out/$name.conf"
    candump -L "$ifc" > "$out/$name.log" 2>/dev/null &
    dump=$!
    # MyActuator: the torque constant (Nm per A; 0.01 A steps) of the bus file
    rated=20
    [ "$proto" != myactuator ] || rated=2
    # shellcheck disable=SC2086
    $arm --iface "$ifc" $rt_arm --protocol "${proto%-fd}" --rated-torque $rated --duration "$dur" \
        --csv "$out/$name-arm.csv" --events "$out/$name-arm-events.csv" $4 > "$out/$name-arm.txt" 2>&1 &
    a=$!
    sleep 0.3
    # shellcheck disable=SC2086
    $ctl ${5:---auto-resume 50} $rt_ctl --config "$out/$name.conf" --duration 60 --events "$out/$name-ctl-events.csv" \
        > "$out/$name-ctl.txt" 2>&1 &
    c=$!
    wait_for $a "$out/$name-arm-events.csv" ',end,' 600 || true
    stop_pair $c $a
    echo $crc > "$out/$name-ctl.rc"
    kill $dump 2>/dev/null
    wait $dump 2>/dev/null
    if [ $arc -ne 0 ]; then
        echo "check_virtual_arm: $name: virtual_arm exit $arc:" >&2
        cat "$out/$name-arm.txt" >&2
        return 1
    fi
    return 0
}

s0=$(date +%s)
status=0
# cia402: the drives also send their TPDOs every 10 ms (event timer), not
# only on SYNC.
# robstride: three motors' 29-bit frames (960 bits a cycle) are 96 % of an
# assumed 1 Mbit/s at 1 kHz, which gravcomp refuses; vcan has no bit rate.
for p in mit mit-damiao cia402 odrive robstride myactuator; do
    extra=""
    ctlx="--auto-resume 50"
    [ "$p" != cia402 ] || extra="--tpdo-ms 10"
    [ "$p" != robstride ] || { extra="--motor rs03"; ctlx="$ctlx --allow-overload"; }
    run "hold-$p" "$p" 2.2 "$extra" "$ctlx" || status=1
done
# Damiao on CAN FD needs an FD-capable interface (MTU 72): vcan0 where it
# is one already (the vcan driver's default MTU is CANFD_MTU, and the other
# runs' classic sockets do not mind), else an FD-capable vcanfd0 made here
# (root); without either the run is a skip, counted as such.
fdifc=""
if [ "$(cat /sys/class/net/vcan0/mtu 2>/dev/null)" = 72 ]; then
    fdifc=vcan0
elif ip link add dev vcanfd0 type vcan 2>/dev/null && ip link set vcanfd0 mtu 72 && ip link set vcanfd0 up; then
    fdifc=vcanfd0
fi
if [ -n "$fdifc" ]; then
    ifc=$fdifc
    run hold-mit-damiao-fd mit-damiao-fd 2.2 "--fd" || status=1
    ifc=vcan0
    [ "$fdifc" = vcan0 ] || ip link del dev vcanfd0 2>/dev/null
else
    echo "check_virtual_arm: vcan0 is not FD-capable (MTU $(cat /sys/class/net/vcan0/mtu 2>/dev/null)) and" \
        "vcanfd0 cannot be made (root needed): Damiao FD run skipped" > "$out/hold-mit-damiao-fd.skip"
    cat "$out/hold-mit-damiao-fd.skip"
fi
# A Damiao drive configured with TMAX 30 on joint 1 while the bus file says
# ak80-9 (18 N m): gravcomp refuses to run (exit 2) and says so.
run range-mismatch mit-damiao 0.5 "--damiao-range 1:12.5:50:30 --wait 3" || status=1
# Faults, several per run on different joints and times (wall-clock seconds
# after the release; --power-on after the start).
run faults-damiao mit-damiao 1.6 \
    "--torque-scale 1:0.5 --encoder-jump 0:0.5:0.5 --temperature 2:0.4:90 --duplicate 2 --drive-fault 0:1.0" \
    "$no_recovery" || status=1
run faults-cia402 cia402 2.0 "--power-on 1.5 --estop 0.6:1.0" "$no_recovery" || status=1
# joint 2 answers as node 20, so gravcomp never compensates and sends the
# safe command meanwhile: a watchdog of 10 s here, so that the drive fault
# is the only error of node 1 (the watchdog is tested in test_vdrive).
run faults-odrive odrive 1.2 "--reply-id 2:20 --drive-fault 1:0.6 --watchdog-ms 10000" "$no_recovery" || status=1
# Drive faults that gravcomp must see and answer with the safe state: a
# Robstride fault report (type 21), and a MyActuator error that only its
# status reads (0x9A, every 100 ms) show, its torque replies being as before.
run faults-robstride robstride 1.2 "--motor rs03 --drive-fault 1:0.6" "$no_recovery --allow-overload" || status=1
run faults-myactuator myactuator 1.2 "--drive-fault 2:0.6" "$no_recovery" || status=1
echo "check_virtual_arm: runs took $(( $(date +%s) - s0 )) s"
python3 tests/vcan/check_virtual_arm.py "$out" || status=1
exit $status
