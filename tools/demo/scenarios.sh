#!/bin/sh
# Runs the gravity-compensation scenarios against vcan0 (which must exist and
# be up): for each, the simulated arm (virtual_arm) and the controller
# (gravcomp) run side by side on the bus and log CSV files into OUTDIR.
# tools/demo/report.py turns them into the summary table and the plot.
# Usage: tools/demo/scenarios.sh BUILD_DIR OUTDIR [short]
#   short: shortened scenarios (the integration test of `make test`).
set -u
build=$1
out=$2
short=${3:-}
mkdir -p "$out"
ip link show vcan0 >/dev/null 2>&1 || { echo "scenarios: vcan0 does not exist" >&2; exit 1; }

# A Franka Panda (7 DOF, Gaz et al. 2019 parameters, bundled as "panda")
# mounted on a surface tilted by 30 degrees about x, so that gravity loads
# every joint including the base; MIT-mode actuators with a +-60 N m range.
robot=panda
gravity=0,-4.905,-8.496
q0=0.3,-0.4,0.2,-2.0,0.3,1.6,0.5
# Inside the emulated VM every system call is slow: 500 Hz there (3500 frames/s
# each way, as measured to keep up), 1 kHz on real kernels. The emulated
# machine also stalls for tens of ms now and then, so there the stale
# deadline is 60 ms and the actuators' watchdog 100 ms (20 and 25 ms, the
# firmware's, on real kernels). The arm is released 0.5 s after the first
# command (as by a hand), so that the start-up of both programs, slow under
# emulation, is not part of the run.
rate=1000
stale=20
watchdog=25
if [ "${MDYN_VCAN_IN_VM:-0}" = 1 ]; then
    rate=500
    stale=60
    watchdog=100
fi
hold=0.5
common_arm="--iface vcan0 --robot $robot --gravity $gravity --q0 $q0 --t-max 60 --coulomb 0.2 --viscous 0.05"
common_arm="$common_arm --hold $hold --watchdog-ms $watchdog"
common_ctl="--iface vcan0 --robot $robot --gravity $gravity --t-max 60 --rate $rate --stale-ms $stale"
common_ctl="$common_ctl --auto-resume 50 --summary-kv"

if [ "$short" = short ]; then
    d1=1.2; d2=2.5; d3=5.0; p_at=0.6; p_tell=1.2; d4=2.5; s0=1.0; s1=1.4
else
    d1=1.5; d2=5.5; d3=7.0; p_at=1.0; p_tell=1.6; d4=4.0; s0=1.5; s1=2.0
fi

# run NAME ARM_DURATION "ARM OPTIONS" "CONTROLLER OPTIONS"
run() {
    name=$1
    dur=$2
    echo "== scenario $name"
    # shellcheck disable=SC2086
    "$build/bin/virtual_arm" $common_arm --duration "$dur" --csv "$out/$name-arm.csv" $3 > "$out/$name-arm.txt" &
    arm=$!
    sleep 0.3
    # The controller runs until the arm's simulated run is over (the arm's
    # clock stands still while the simulator is stalled), then gets SIGINT.
    # shellcheck disable=SC2086
    "$build/bin/gravcomp" $common_ctl --duration "$(awk "BEGIN { print $dur + 30 }")" --csv "$out/$name-ctl.csv" $4 \
        > "$out/$name-summary.txt" 2> "$out/$name-ctl.err" &
    ctl=$!
    wait $arm
    arc=$?
    kill -INT $ctl 2>/dev/null
    wait $ctl
    crc=$?
    cat "$out/$name-summary.txt"
    [ -s "$out/$name-ctl.err" ] && cat "$out/$name-ctl.err" >&2
    if [ $arc -ne 0 ] || [ $crc -ne 0 ]; then
        echo "scenarios: $name: virtual_arm exit $arc, gravcomp exit $crc" >&2
        return 1
    fi
    return 0
}

status=0
run 1-no-compensation "$d1" "" "--no-comp" || status=1
run 2-compensation "$d2" "" "" || status=1
run 3-payload "$d3" "--payload 6:0.3:0,0,0.05 --payload-at $p_at" "--payload 6:0.3:0,0,0.05 --payload-at $(awk "BEGIN { print $p_tell + $hold }")" || status=1
run 4-silent-actuator "$d4" "--silent 3:$s0:$s1" "--safe-damping 1.0" || status=1
cat > "$out/scenarios.env" <<ENV
robot=$robot
gravity=$gravity
q0=$q0
short=$short
payload_at=$p_at
payload_told=$p_tell
silent_from=$s0
silent_to=$s1
stale_ms=$stale
watchdog_ms=$watchdog
rate_hz=$rate
hold_s=$hold
ENV
exit $status
