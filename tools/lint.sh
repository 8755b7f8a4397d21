#!/bin/sh
# Static analysis of the portable C sources: cppcheck with the MISRA C:2012
# addon, clang-tidy (.clang-tidy) and gcc -fanalyzer, each in the double and
# the float build. Any finding fails. Deliberate deviations are listed in
# docs/MISRA.md; the project-wide ones are the --suppress options below, the
# local ones are `cppcheck-suppress` comments next to the code, each naming
# its deviation.
set -eu
cd "$(dirname "$0")/.."
# The portable layers, each analysed with its own include paths (the ones
# the build gives it): the core, the CAN layer, the controllers and the
# simulator.
layers="core:src,src/models:-Iinclude
can:can:-Iinclude,-Ican/include
control:control:-Iinclude,-Ican/include,-Icontrol/include
sim:sim:-Iinclude,-Ican/include,-Isim/include"
status=0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# cppcheck sees the portable layers together, so that a public macro of a
# lower layer that only a higher one uses is not reported as unused (2.5);
# clang-tidy and gcc -fanalyzer compile each layer with its own include paths.
all_dirs="src src/models can control sim"
all_incs="-Iinclude -Ican/include -Icontrol/include -Isim/include"
for scalar in double float; do
    echo "== cppcheck + MISRA C:2012 ($scalar): $all_dirs"
    mkdir -p "$work/cppcheck-$scalar"
    # Project-wide deviations (docs/MISRA.md):
    #   D1 misra-c2012-15.5: early returns on argument validation.
    #   D4 misra-c2012-15.7: no empty terminating else after else-if.
    # Not MISRA: unusedFunction (a library's API has no callers inside it),
    # missingIncludeSystem (the system headers are not analysed).
    # shellcheck disable=SC2086
    if ! cppcheck --quiet --std=c99 --enable=all --inconclusive --inline-suppr \
        --addon=misra --error-exitcode=1 --cppcheck-build-dir="$work/cppcheck-$scalar" \
        $all_incs -DMDYN_SCALAR=$scalar \
        --suppress=misra-c2012-15.5 --suppress=misra-c2012-15.7 --suppress=unusedFunction --suppress=missingIncludeSystem \
        --template='{file}:{line}: {severity}: {id}: {message}' $all_dirs; then
        status=1
    fi
    for entry in $layers; do
        layer=${entry%%:*}
        rest=${entry#*:}
        dirs=$(echo "${rest%%:*}" | tr , ' ')
        incs=$(echo "${rest#*:}" | tr , ' ')
        files=$(for d in $dirs; do ls "$d"/*.c; done)
        echo "== $layer: clang-tidy ($scalar)"
        # shellcheck disable=SC2086
        if ! clang-tidy --quiet $files -- -std=c99 $incs -DMDYN_SCALAR=$scalar > "$work/tidy.txt" 2>&1; then
            grep -E "warning:|error:" "$work/tidy.txt" || cat "$work/tidy.txt"
            status=1
        fi
        echo "== $layer: gcc -fanalyzer ($scalar)"
        for f in $files; do
            # shellcheck disable=SC2086
            if ! gcc -std=c99 -pedantic -O2 -fanalyzer -Wall -Wextra -Werror $incs -DMDYN_SCALAR=$scalar \
                -c "$f" -o "$work/a.o"; then
                status=1
            fi
        done
    done
done
if [ "$status" -eq 0 ]; then
    echo "lint: no findings (deviations: docs/MISRA.md)"
else
    echo "lint: FAILED" >&2
fi
exit "$status"
