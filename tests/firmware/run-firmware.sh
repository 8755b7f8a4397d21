#!/bin/sh
# run-firmware.sh - runs the firmware images under qemu-system-arm with
# semihosting and -icount shift=0 (one instruction per nanosecond of virtual
# time, so that SysTick counts instructions; see drivers/cortex-m/). Each
# image must print "RESULT PASS" and exit 0 within TIMEOUT seconds; a fault
# handler, a FAIL, a timeout or a missing image fails.
# Usage: tests/firmware/run-firmware.sh FW_DIR QEMU TIMEOUT TARGET:MACHINE...
dir=$1
qemu=$2
timeout_s=$3
shift 3
passed=0
failed=0
names=""
for entry in "$@"; do
    target=${entry%%:*}
    machine=${entry#*:}
    for elf in "$dir/$target"/*.elf; do
        [ -f "$elf" ] || { echo "run-firmware: $dir/$target has no image (make firmware)"; failed=$((failed + 1)); continue; }
        log="${elf%.elf}.log"
        echo "== $target ($machine): $(basename "$elf")"
        timeout "$timeout_s" "$qemu" -M "$machine" -nographic -monitor none -serial none \
            -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" > "$log" 2>&1
        rc=$?
        cat "$log"
        if [ "$rc" -eq 0 ] && grep -q "^RESULT PASS" "$log"; then
            passed=$((passed + 1))
        else
            [ "$rc" -ne 124 ] || echo "run-firmware: $target: timed out after $timeout_s s"
            echo "run-firmware: $target: FAILED (exit $rc)"
            failed=$((failed + 1))
            names="$names $target/$(basename "$elf")"
        fi
    done
done
[ -z "$names" ] || echo "firmware images failed:$names"
echo "firmware: $passed passed, $failed failed"
[ "$failed" -eq 0 ] && [ "$passed" -gt 0 ]
