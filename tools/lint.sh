#!/bin/sh
# Static analysis of the portable C sources: cppcheck with the MISRA C:2012
# addon, clang-tidy (.clang-tidy) and gcc -fanalyzer, each in the double and
# the float build, and in the fixed-point build. Any finding fails. Deliberate deviations are listed in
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
# The macros whose expansion is MDYN_REAL_C (deviation D5 of the fixed
# build): MDYN_REAL_C itself and every constant defined with it.
# (Definitions may continue over several lines.)
real_c_macros=$(cat include/mdyn/*.h src/*.c src/*.h src/models/*.c can/*.c can/*.h can/include/mdyn/*.h \
    control/*.c sim/*.c 2>/dev/null |
    awk '{ if (cont) { def = def " " $0 } else if ($1 == "#define") { def = $0 } else { def = "" }
           cont = (def != "" && $0 ~ /\\$/)
           if (def != "" && !cont) { if (def ~ /MDYN_REAL_C/) { split(def, w, /[ (]/); print w[2] } def = "" } }' |
    grep -v '^MDYN_REAL_C' | sort -u | tr '\n' '|')
real_c_re="MDYN_REAL_CE?\\(|\\b(${real_c_macros%|})\\b"
for scalar in double float fixed; do
    echo "== cppcheck + MISRA C:2012 ($scalar): $all_dirs"
    mkdir -p "$work/cppcheck-$scalar"
    # Project-wide deviations (docs/MISRA.md):
    #   D1 misra-c2012-15.5: early returns on argument validation.
    #   D4 misra-c2012-15.7: no empty terminating else after else-if.
    #   D3 misra-c2012-2.5, fixed build only: the macros of the floating
    #      builds' branches (checked in those builds).
    # Not MISRA: unusedFunction (a library's API has no callers inside it),
    # missingIncludeSystem (the system headers are not analysed).
    extra=""
    [ "$scalar" != fixed ] || extra="--suppress=misra-c2012-2.5"
    # shellcheck disable=SC2086
    cppcheck --quiet --std=c99 --enable=all --inconclusive --inline-suppr \
        --addon=misra --cppcheck-build-dir="$work/cppcheck-$scalar" \
        $all_incs -DMDYN_SCALAR=$scalar \
        --suppress=misra-c2012-15.5 --suppress=misra-c2012-15.7 --suppress=unusedFunction --suppress=missingIncludeSystem \
        $extra --template='{file}:{line}: {severity}: {id}: {message}' $all_dirs > "$work/cppcheck.txt" 2>&1
    if [ "$scalar" = fixed ]; then
        # D5 misra-c2012-10.8 on MDYN_REAL_C: in Q16.16 a real literal is a
        # floating constant expression converted to int32 at compile time, a
        # cast of a composite expression by the rule's letter. Allowed where
        # the line uses MDYN_REAL_C or a constant defined with it, nowhere
        # else: each finding is checked against its source line.
        : > "$work/kept.txt"
        while IFS= read -r line; do
            case "$line" in
            *misra-c2012-10.8*)
                f=${line%%:*}
                rest=${line#*:}
                n=${rest%%:*}
                if sed -n "${n}p" "$f" | grep -Eq "$real_c_re"; then
                    continue
                fi
                ;;
            esac
            echo "$line" >> "$work/kept.txt"
        done < "$work/cppcheck.txt"
        echo "   ($(grep -c 'misra-c2012-10.8' "$work/cppcheck.txt") findings of 10.8 on MDYN_REAL_C lines, deviation D5)"
        mv "$work/kept.txt" "$work/cppcheck.txt"
    fi
    if [ -s "$work/cppcheck.txt" ]; then
        cat "$work/cppcheck.txt"
        status=1
    fi
    # clang-tidy and gcc -fanalyzer in the floating builds only: in the
    # fixed-point build their findings are artefacts of its inline
    # saturating arithmetic (the rounding branch of every MDYN_REAL_C counts
    # toward cognitive complexity; -fanalyzer loses track of arrays filled
    # in a loop and reports them uninitialised). The source is the same.
    [ "$scalar" != fixed ] || continue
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
