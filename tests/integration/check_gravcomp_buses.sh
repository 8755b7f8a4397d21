#!/bin/sh
# Several buses without a CAN interface: gravcomp --check on the Panda split
# over two and three buses (examples/conf/): each bus's load and highest
# rate, and the refusal (exit 2) when one bus is above 90 %; the refusals of
# wrong several-bus files, naming the file and line; virtual_arm's
# --iface IF:J0-J1,... refusals. Expected loads from the worst-case frame
# lengths of Davis, Burns, Bril and Lukkien, Real-Time Systems 35 (2007),
# eq. (1), 11-bit IDs: 135 bits for the 8-byte MIT command, 125 for the
# 7-byte reply: 260 bits per MIT joint and cycle.
# Usage: tests/integration/check_gravcomp_buses.sh BUILD_DIR SCALAR
build=${1:-build}
gc=$build/bin/gravcomp
va=$build/bin/virtual_arm
for p in "$gc" "$va"; do
    [ -x "$p" ] || { echo "check_gravcomp_buses: $p is missing (make test-build)" >&2; exit 1; }
done
script=check_gravcomp_buses
. "$(dirname "$0")/lib_check.sh"
ok() { say "ok: $*"; }

# load_line OUT NAME IFACE J0 J1 RATE: the bus line, with the figures computed here.
load_line() {
    n=$(($5 - $4 + 1))
    bits=$((260 * n))
    want=$(awk -v b="$bits" -v r="$6" -v name="$2" -v ifc="$3" -v j0="$4" -v j1="$5" -v n="$n" 'BEGIN {
        printf "bus load %s (%s), joints %d-%d: %d frames, %d bits (worst-case stuffing) per cycle; at %d Hz and 1000 kbit/s: %.1f %% (limit 90 %%); the highest rate within 90 %%: %.0f Hz",
            name, ifc, j0, j1, 2 * n, b, r, b * r / 1e4, 0.9e6 / b }')
    if grep -qxF "$want" "$1"; then ok "$want"; else bad "missing line: $want"; fi
}

# 1. Two buses, 4 + 3 joints: the shoulder bus is above 90 % at 1 kHz.
"$gc" --check --config examples/conf/panda-two-buses.conf --robot panda > "$tmp/two.out" 2> "$tmp/two.err"
rc=$?
[ $rc -eq 2 ] && grep -q "the bus load of shoulder (can0) 104.0 % is above 90 %" "$tmp/two.err" &&
    ! grep -q "wrist" "$tmp/two.err" && ok "two buses at 1 kHz: refused (exit 2) for the shoulder bus only" ||
    bad "two buses at 1 kHz: exit $rc, $(cat "$tmp/two.err")"
load_line "$tmp/two.out" shoulder can0 0 3 1000
load_line "$tmp/two.out" wrist can1 4 6 1000
grep -qxF "bus load: one cycle serves every bus, so the arm's highest rate within 90 % is the lowest of theirs: 865 Hz" \
    "$tmp/two.out" && ok "two buses: the arm's highest rate 865 Hz" || bad "two buses: no arm rate line of 865 Hz"
"$gc" --check --config examples/conf/panda-two-buses.conf --robot panda --rate 850 > "$tmp/two850.out" 2>&1
rc=$?
[ $rc -eq 0 ] && ok "two buses at 850 Hz: fine" || bad "two buses at 850 Hz: exit $rc"
load_line "$tmp/two850.out" shoulder can0 0 3 850

# 2. Three buses, 3 + 2 + 2: 1 kHz fits.
"$gc" --check --config examples/conf/panda-three-buses.conf --robot panda > "$tmp/three.out" 2>&1
rc=$?
[ $rc -eq 0 ] && ok "three buses at 1 kHz: fine" || bad "three buses at 1 kHz: exit $rc"
load_line "$tmp/three.out" shoulder can0 0 2 1000
load_line "$tmp/three.out" elbow can1 3 4 1000
load_line "$tmp/three.out" wrist can2 5 6 1000
grep -q "^model: panda, 7 joints; rate 1000 Hz; 3 buses: shoulder (can0) joints 0-2; elbow (can1) joints 3-4; wrist (can2) joints 5-6$" \
    "$tmp/three.out" && ok "three buses: the header names each bus and its joints" || bad "three buses: header"

# 3. Refusals, each naming what is wrong.
refused() { expect_refusal "$@"; } # WHAT EXPECTED COMMAND...
refused "--iface with several buses" "--iface vcan0: examples/conf/panda-two-buses.conf describes 2 buses" \
    "$gc" --check --config examples/conf/panda-two-buses.conf --robot panda --iface vcan0
sed 's/^bus = shoulder$/bus = wrist/' examples/conf/panda-two-buses.conf > "$tmp/order.conf"
refused "all joints on one named bus" "$tmp/order.conf:9: bus 'shoulder' has no joint" \
    "$gc" --check --config "$tmp/order.conf" --robot panda
awk '/^\[joint j2\]/ { print; getline; print "bus = wrist"; next } { print }' examples/conf/panda-two-buses.conf \
    > "$tmp/interleaved.conf"
refused "joints out of bus order" "joint 'j3' of bus 'shoulder' follows joint 'j2' of bus 'wrist': list the joints bus by bus, in section order" \
    "$gc" --check --config "$tmp/interleaved.conf" --robot panda
refused "--robot with --model" "--robot panda and --model tests/data/model_mit_arm3_urdf.txt: give one" \
    "$gc" --check --iface vcan0 --robot panda --model tests/data/model_mit_arm3_urdf.txt
refused "virtual_arm: --robot with --model" "--robot panda and --model tests/data/model_mit_arm3_urdf.txt: give one" \
    "$va" --iface vcan0 --robot panda --model tests/data/model_mit_arm3_urdf.txt
refused "virtual_arm: a joint on no interface" "--iface vcan0:0-3,vcan1:4-5: joints 6..6 are on no interface" \
    "$va" --robot panda --iface vcan0:0-3,vcan1:4-5
refused "virtual_arm: a gap" "'vcan1:5-6': the joints 0..6 go in order, each once (this one should start at 4)" \
    "$va" --robot panda --iface vcan0:0-3,vcan1:5-6
refused "virtual_arm: another protocol" "several interfaces take --protocol mit or mit-damiao only" \
    "$va" --robot panda --iface vcan0:0-3,vcan1:4-6 --protocol cia402
refused "virtual_arm: --silent-bus beyond the interfaces" "--silent-bus B:T0:T1 wants an interface 0..1" \
    "$va" --robot panda --iface vcan0:0-3,vcan1:4-6 --silent-bus 2:1:2
exit $status
