#!/bin/sh
# check_accuracy.sh - the float and fixed-point builds against the double
# build (make accuracy, tests/accuracy/accuracy.c): every bundled robot,
# 10,000 random states within limits; fixed point within 0.01 % of the
# robot's largest gravity torque and 0.1 % of its largest RNEA torque, float
# within 0.001 %. Runs with this build's compiler, sanitizers and word size,
# so that the san build also runs the fixed-point arithmetic under UBSan.
# Usage: sh tests/build/check_accuracy.sh BUILD_DIR SCALAR   (from the repository root)
build=${1:-build}
stamp="$build/flags.stamp"
[ -f "$stamp" ] || { echo "check_accuracy: FAIL: $stamp not found (build first)"; exit 1; }
cc=$(sed 's/ .*//' "$stamp")
opts="CC=$cc"
case "$build" in *-san*) opts="$opts SANITIZE=1" ;; esac
case "$build" in *-m32*) opts="$opts M32=1" ;; esac
# shellcheck disable=SC2086
out=$(make --no-print-directory -s $opts accuracy 2>&1)
rc=$?
printf '%s\n' "$out" | grep -v '^  \(CC\|AR\|CCLD\) '
if [ "$rc" -ne 0 ]; then
    echo "check_accuracy: FAIL (make $opts accuracy exited $rc)"
    exit 1
fi
case $out in
*"accuracy: PASS"*) echo "check_accuracy: PASS" ;;
*) echo "check_accuracy: FAIL: no PASS line"; exit 1 ;;
esac
