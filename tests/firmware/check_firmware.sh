#!/bin/sh
# `make test` part: the bare-metal Cortex-M images (mk/firmware.mk) under
# qemu-system-arm - the dynamics core against host references on M0, M3,
# M4F and M7, and the gravity-compensation loop from SysTick - through
# `make test-firmware`. The images are built for the Arm cores and do not
# depend on the host build variant, so they run once, in the default build
# (build/); other variants report SKIPPED (tests/run_tests.sh allows that).
# Usage: tests/firmware/check_firmware.sh BUILD_DIR SCALAR
build=${1:-build}
if [ "$build" != build ]; then
    echo "check_firmware: SKIPPED: the firmware images do not depend on the host variant $build; they run in the default build"
    exit 77
fi
if ! command -v qemu-system-arm >/dev/null 2>&1 && [ "$(id -u)" != 0 ]; then
    echo "check_firmware: SKIPPED: qemu-system-arm is not installed (sudo apt-get install qemu-system-arm)"
    exit 77
fi
# A make of its own (not the caller's jobserver).
exec env -u MAKEFLAGS -u MFLAGS make --no-print-directory -j"$(nproc 2>/dev/null || echo 2)" test-firmware
