#!/bin/sh
# check_examples.sh - the samples in examples/ build (make test-build) and do
# what their comments say: lecture_2link prints the lecture's worked example
# torques, and gravcomp_loop holds the simulated arm with compensation (moves
# less than 0.01 rad in 2 s) and lets it fall without (more than 0.5 rad).
# Usage: sh tests/integration/check_examples.sh BUILD_DIR SCALAR
build=${1:-build}
fail=0
for p in lecture_2link gravcomp_loop; do
    [ -x "$build/examples/$p" ] || { echo "check_examples: FAIL: $build/examples/$p is missing (make test-build)"; exit 1; }
done
# lecture_2link prints each computed figure next to the lecture's; the
# computed ones must be the lecture's worked example values.
if ! out=$("$build/examples/lecture_2link" 2>&1); then
    echo "check_examples: FAIL: lecture_2link exited non-zero:"; echo "$out"; fail=1
else
    # A float build may print a tiny negative value as -0.000.
    out=$(printf '%s\n' "$out" | sed 's/-0\.000/ 0.000/g')
    for want in "(  29.400,    9.800)" "( -19.600,   49.000)" "(  79.400,   34.800)" "(  19.600,    0.000)" \
        "(  15.600,    0.000)" "[[5.000, 2.000], [2.000, 1.000]]"; do
        case $out in
        *"$want"*) ;;
        *) echo "check_examples: FAIL: lecture_2link does not print $want:"; echo "$out"; fail=1 ;;
        esac
    done
    [ "$fail" -ne 0 ] || echo "check_examples: lecture_2link prints the lecture's M, G, qdd and tau"
fi
# moved OUTPUT: the "moved at most X rad" figure of gravcomp_loop.
moved() { echo "$1" | sed -n 's/.*moved at most \([^ ]*\) rad.*/\1/p'; }
held=$("$build/examples/gravcomp_loop" 2>&1) || { echo "check_examples: FAIL: gravcomp_loop: $held"; fail=1; }
fell=$("$build/examples/gravcomp_loop" --no-comp 2>&1) || { echo "check_examples: FAIL: gravcomp_loop --no-comp: $fell"; fail=1; }
echo "$held"
echo "$fell"
if [ "$fail" -eq 0 ]; then
    if ! awk -v a="$(moved "$held")" -v b="$(moved "$fell")" 'BEGIN { exit !(a != "" && b != "" && a + 0 < 0.01 && b + 0 > 0.5) }'; then
        echo "check_examples: FAIL: want compensated < 0.01 rad and uncompensated > 0.5 rad"
        fail=1
    fi
fi
[ "$fail" -eq 0 ] && echo "check_examples: the samples work"
exit "$fail"
