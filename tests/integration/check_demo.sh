#!/bin/sh
# `make test` part: the gravity-compensation scenarios of `make demo`,
# shortened, end to end on vcan0 (natively or in the VM, as tools/demo.sh
# decides), with their numeric pass criteria (tools/demo/report.py).
# Sanitizer, coverage and 32-bit builds skip it: the scenarios are real-time
# runs, those builds are several times slower (and qemu emulates the i386
# build's x87 arithmetic in software, far too slowly for real time); their
# code is tested by the in-memory closed loop of test_simarm and test_gravcomp.
# MDYN_DEMO=skip skips it deliberately.
# Usage: tests/integration/check_demo.sh BUILD_DIR SCALAR
build=${1:-build}
scalar=${2:-double}
case "$build" in
*-san*|*-cov*|*-m32*) echo "check_demo: SKIPPED: real-time scenarios, too slow in the sanitizer/coverage/32-bit build $build"; exit 77 ;;
esac
[ "${MDYN_DEMO:-}" != skip ] || { echo "check_demo: SKIPPED: MDYN_DEMO=skip"; exit 77; }
# The float build under software emulation: qemu runs its single-precision
# arithmetic about 1.5 times slower than double (test_simarm under
# qemu-x86_64: 8.0 s against 5.4 s), and at the VM's 500 Hz the simulator
# then stalls (4 to 35 stalls of up to 80 ms per run, none in double) and
# spoils the real-time criteria. Natively on vcan the float build runs them.
PATH=$PATH:/sbin:/usr/sbin
if [ "$scalar" = float ] && ! ip link show vcan0 >/dev/null 2>&1 &&
    ! { [ "$(id -u)" = 0 ] && modprobe -n vcan 2>/dev/null; }; then
    echo "check_demo: SKIPPED: the float build's real-time scenarios need a kernel with vcan; in the emulated VM its simulator stalls"
    exit 77
fi
for p in virtual_arm gravcomp; do
    [ -x "$build/bin/$p" ] || { echo "check_demo: $build/bin/$p is missing (make test-build)" >&2; exit 1; }
done
# Under emulation one stall of the VM of a few tens of ms can trip the safe
# state and spoil a run; such a run is repeated once. Criteria are unchanged:
# a failure that repeats fails.
if sh tools/demo.sh "$build" "$build/demo-short" short; then
    exit 0
fi
echo "check_demo: a scenario failed; running them once more (real-time runs in an emulated VM)"
sh tools/demo.sh "$build" "$build/demo-short" short
