#!/bin/sh
# Runs the coverage build's tests and reports line and branch coverage of
# src/ per file; fails below 95 % lines or 90 % branches.
# Usage: tools/coverage.sh BUILD_DIR SCALAR
set -eu
build=$1
scalar=$2
find "$build" -name '*.gcda' -delete
sh tests/run_tests.sh "$build" "$scalar" > "$build/test-output.txt" 2>&1 || {
    cat "$build/test-output.txt"
    echo "coverage: the tests failed" >&2
    exit 1
}
tail -n 2 "$build/test-output.txt"
# Unreachable branches (e.g. a compiler's own checks) are excluded; the
# objects of src/ are the only ones reported.
opts="--root . --filter src/ --object-directory $build/obj --exclude-unreachable-branches"
echo "== line coverage of src/"
gcovr $opts "$build/obj"
echo "== branch coverage of src/"
gcovr $opts --branches "$build/obj"
for layer in can control sim; do
    echo "== the portable layer $layer/ (reported, not gated)"
    gcovr --root . --filter "$layer/" --object-directory "$build/obj" --exclude-unreachable-branches \
        --branches --print-summary "$build/obj" | tail -n 15
done
echo "== totals of src/ (thresholds: 95 % lines, 90 % branches)"
gcovr $opts --print-summary --fail-under-line 95 --fail-under-branch 90 \
    --txt "$build/coverage.txt" "$build/obj" | tail -n 3
