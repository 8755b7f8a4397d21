#!/bin/sh
# The README's copies of `gravcomp --help` and `virtual_arm --help` are the
# programs' own output (a README that documents options a program does not
# have, or misses ones it has, is a README that lies).
# Usage: tests/integration/check_readme_help.sh BUILD_DIR SCALAR
build=${1:-build}
status=0
for p in gravcomp virtual_arm; do
    [ -x "$build/bin/$p" ] || { echo "check_readme_help: $build/bin/$p is missing (make test-build)" >&2; exit 1; }
    want=$(mktemp)
    have=$(mktemp)
    "$build/bin/$p" --help > "$want"
    awk -v p="usage: $p " 'index($0, p) == 1 { on = 1 } on && /^```/ { exit } on { print }' README.md > "$have"
    if ! [ -s "$have" ]; then
        echo "check_readme_help: README.md has no block starting 'usage: $p'" >&2
        status=1
    elif ! diff -u "$have" "$want" > "$want.diff"; then
        echo "check_readme_help: README.md's copy of '$p --help' differs from the program's (- README, + program):" >&2
        cat "$want.diff" >&2
        status=1
    else
        echo "check_readme_help: $p --help matches README.md ($(wc -l < "$want") lines)"
    fi
    rm -f "$want" "$have" "$want.diff"
done
exit $status
