#!/bin/sh
# check_layering.sh - the build rejects upward and sideways includes between
# the layers (Makefile: include/+src/ <- can/ <- control/, sim/ <-
# drivers/socketcan/ <- programs/; each layer compiled with the include
# paths of itself and the layers below only).
#
# 1. For each forbidden pair, a scratch source that includes the other
#    layer's public header is compiled with exactly that layer's flags, as
#    the Makefile gives them (make print-INC_<LAYER>, print-CPPFLAGS_ALL,
#    ...), and must fail with "No such file" (gcc; clang: "file not found")
#    for that header. Controls: the same header compiles with every public
#    include path (so it exists and the failure is the layer's doing), and
#    each layer's scratch source compiles with an allowed, downward include.
# 2. End to end: a copy of the checkout with src/zz_upward.c including
#    "mdyn/mdyn_jointbus.h" must fail to build the core library, naming the
#    header; without that file the copy must build.
# 3. By grep: no #include path under the layer folders contains ".." (it
#    would bypass the include paths), and no file outside a layer includes
#    that layer's internal headers (src/mdyn_internal.h, can/can_internal.h,
#    src/models/dh_util.h).
# One line per check, then "check_layering: N checks passed" (exit 0), or
# the failures and exit 1. Run from the repository root.
# Usage: sh tests/build/check_layering.sh [BUILD_DIR] [SCALAR]
build=${1:-build}
scalar=${2:-double}
make_cmd=${MAKE:-make}
# Under `make test` MAKEFLAGS carries the settings (CC=..., SANITIZE=1) and
# the parent's jobserver, whose descriptors this script does not get (it is
# not a $(MAKE) rule): keep the settings, drop -jN and the jobserver, or
# every nested make warns "jobserver unavailable".
if [ -n "${MAKEFLAGS:-}" ]; then
    MAKEFLAGS=$(printf ' %s ' "$MAKEFLAGS" | sed -e 's/ --jobserver-[a-z]*=[^ ]* / /g' \
        -e 's/ -j[0-9]* / /g' -e 's/ -j[0-9]* / /g' -e 's/^ *//' -e 's/ *$//')
    export MAKEFLAGS
fi

if [ ! -f Makefile ] || [ ! -d src ] || [ ! -d include/mdyn ]; then
    echo "check_layering: FAIL: run from the repository root (no Makefile, src/, include/mdyn/ here)"
    exit 1
fi
# mktemp -d is not POSIX but nearly universal; else a PID-named directory.
tmp=$(mktemp -d "${TMPDIR:-/tmp}/check_layering.XXXXXX" 2>/dev/null) ||
    { tmp="${TMPDIR:-/tmp}/check_layering.$$" && mkdir "$tmp"; } || {
    echo "check_layering: FAIL: cannot create a temporary directory"
    exit 1
}
trap 'rm -rf "$tmp"' EXIT
trap 'exit 1' HUP INT PIPE TERM

passed=0
failed=0
pass() {
    passed=$((passed + 1))
    echo "check_layering: ok: $*"
}
fail() {
    failed=$((failed + 1))
    echo "check_layering: FAIL: $*"
}

# A Makefile variable as this variant defines it. BUILD points into the
# scratch directory: evaluating the Makefile writes $(BUILD)/flags.stamp,
# which must not touch a real build directory (a changed stamp rebuilds it).
# Other settings (CC, SANITIZE, ...) come as `make test` passed them, through
# MAKEFLAGS.
mkvar() {
    "$make_cmd" --no-print-directory -s BUILD="$tmp/mkvars" SCALAR="$scalar" "print-$1"
}

cc=$(mkvar CC) && cppflags=$(mkvar CPPFLAGS_ALL) && cflags=$(mkvar CFLAGS_ALL) &&
    inc_public=$(mkvar INC_PUBLIC) || {
    echo "check_layering: FAIL: '$make_cmd print-...' failed"
    exit 1
}
if [ -z "$cc" ] || [ -z "$inc_public" ]; then
    echo "check_layering: FAIL: the Makefile gave no CC or INC_PUBLIC"
    exit 1
fi
echo "check_layering: $cc, scalar $scalar (build dir $build not touched)"

# compile LAYER_INC LAYER_DEFS HEADER: compiles a scratch source including
# HEADER as the Makefile compiles a source of that layer; the diagnostics
# land in $tmp/cc.log.
compile() {
    printf '#include "%s"\nint zz_scratch(void);\nint zz_scratch(void) { return 0; }\n' "$3" \
        >"$tmp/scratch.c"
    # shellcheck disable=SC2086
    $cc $1 $2 $cppflags $cflags -c "$tmp/scratch.c" -o "$tmp/scratch.o" >"$tmp/cc.log" 2>&1
}

# The header is named in a missing-file diagnostic: gcc says
# "HEADER: No such file or directory", clang "'HEADER' file not found".
names_missing() {
    grep -F "$1" "$2" | grep -q -e "No such file" -e "file not found"
}
# The first such diagnostic, without its file and line prefix.
missing_msg() {
    grep -F "$1" "$2" | grep -e "No such file" -e "file not found" | head -n 1 |
        sed 's/^.*error: //'
}

# ---- 1. forbidden includes, layer by layer ------------------------------------
# LAYER VARIABLE DEFS ALLOWED FORBIDDEN...: the layer's make variable, its
# extra defines (LAYER_DEFS in the Makefile), a header it may include, and
# the headers it must not reach.
layer() {
    name=$1 var=$2 defs=$3 allowed=$4
    shift 4
    if ! inc=$(mkvar "$var") || [ -z "$inc" ]; then
        fail "$name: make print-$var gave nothing"
        return
    fi
    if compile "$inc" "$defs" "$allowed"; then
        pass "$name ($inc): allowed include $allowed compiles (control)"
    else
        fail "$name ($inc): allowed include $allowed does not compile:"
        sed 's/^/    /' "$tmp/cc.log"
    fi
    for h in "$@"; do
        if compile "$inc" "$defs" "$h"; then
            fail "$name ($inc): upward/sideways include $h COMPILES"
        elif names_missing "$h" "$tmp/cc.log"; then
            pass "$name: include $h rejected: $(missing_msg "$h" "$tmp/cc.log")"
        else
            fail "$name: include $h failed to compile, but not for a missing $h:"
            sed 's/^/    /' "$tmp/cc.log"
        fi
    done
}

layer core INC_CORE "" mdyn/mdyn.h mdyn/mdyn_can.h
layer can INC_CAN "" mdyn/mdyn.h \
    mdyn/mdyn_gravcomp.h mdyn/mdyn_simarm.h mdyn/mdyn_socketcan.h
layer control INC_CONTROL "" mdyn/mdyn_jointbus.h mdyn/mdyn_simarm.h mdyn/mdyn_socketcan.h
layer sim INC_SIM "" mdyn/mdyn_jointbus.h mdyn/mdyn_gravcomp.h
layer drivers INC_DRIVERS -D_DEFAULT_SOURCE mdyn/mdyn_can.h \
    mdyn/mdyn_gravcomp.h mdyn/mdyn_busconfig.h
# The bxCAN transport (mk/bxcan.mk): the CAN layer and its own header only,
# not the host's SocketCAN transport or anything above the CAN layer.
layer stm32-bxcan INC_BXCAN "" mdyn/mdyn_can.h \
    mdyn/mdyn_socketcan.h mdyn/mdyn_gravcomp.h mdyn/mdyn_simarm.h mdyn/mdyn_busconfig.h

# Each forbidden header exists and compiles with every public include path
# (as the tests compile), so the rejections above are the layers' doing.
for h in mdyn/mdyn_can.h mdyn/mdyn_gravcomp.h mdyn/mdyn_simarm.h mdyn/mdyn_socketcan.h \
    mdyn/mdyn_busconfig.h; do
    if compile "$inc_public" -D_DEFAULT_SOURCE "$h"; then
        pass "$h compiles with INC_PUBLIC (control: it exists)"
    else
        fail "$h does not compile with INC_PUBLIC ($inc_public):"
        sed 's/^/    /' "$tmp/cc.log"
    fi
done

# ---- 2. end to end: an upward include fails the build -------------------------
# The core library only (the layer under attack; ~3 s). The copy holds the
# Makefile, its fragments, include/, src/ and can/: the header must be
# there, so that only the core's include paths keep it out. git lists the
# checkout's files (tracked, and new ones not yet added, without ignored
# build products); without git, a plain copy of those folders.
tree="$tmp/tree"
mkdir -p "$tree"
copied=0
if command -v git >/dev/null 2>&1 && git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    how="git ls-files"
    if git ls-files --cached --others --exclude-standard -- Makefile mk include src can \
        >"$tmp/files"; then
        copied=1
        while IFS= read -r f; do
            [ -f "$f" ] || continue # deleted in the working tree
            mkdir -p "$tree/$(dirname "$f")" && cp -p "$f" "$tree/$f" || {
                copied=0
                break
            }
        done <"$tmp/files"
    fi
else
    how="cp -R"
    cp -R Makefile include src can "$tree"/ && { [ ! -d mk ] || cp -R mk "$tree"/; } && copied=1
fi
if [ "$copied" != 1 ] || [ ! -f "$tree/Makefile" ] ||
    [ ! -f "$tree/can/include/mdyn/mdyn_jointbus.h" ]; then
    fail "end to end: could not copy the checkout ($how) to $tree (Makefile, can/include/mdyn/mdyn_jointbus.h)"
else
    printf '/* Deliberately upward: the core including the CAN layer. */\n#include "mdyn/mdyn_jointbus.h"\nint zz_upward(void);\nint zz_upward(void) { return 0; }\n' \
        >"$tree/src/zz_upward.c"
    ebuild="$tmp/ebuild"
    lib=$(cd "$tree" && "$make_cmd" --no-print-directory -s BUILD="$ebuild" SCALAR="$scalar" print-LIB)
    if (cd "$tree" && "$make_cmd" --no-print-directory -s BUILD="$ebuild" SCALAR="$scalar" "$lib") \
        >"$tmp/make.log" 2>&1; then
        fail "end to end: the core library built with src/zz_upward.c including mdyn/mdyn_jointbus.h"
    elif grep -F "src/zz_upward.c" "$tmp/make.log" | grep -F "mdyn/mdyn_jointbus.h" |
        grep -q -e "No such file" -e "file not found"; then
        pass "end to end: make $lib fails: $(grep -F 'src/zz_upward.c' "$tmp/make.log" |
            grep -F 'mdyn/mdyn_jointbus.h' | head -n 1)"
    else
        fail "end to end: make failed, but not on src/zz_upward.c's include of mdyn/mdyn_jointbus.h:"
        tail -n 20 "$tmp/make.log" | sed 's/^/    /'
    fi
    # Control: the same copy without the scratch file builds (only the
    # archive is left to make), so the failure above was that include alone.
    rm -f "$tree/src/zz_upward.c"
    if (cd "$tree" && "$make_cmd" --no-print-directory -s BUILD="$ebuild" SCALAR="$scalar" "$lib") \
        >"$tmp/make.log" 2>&1 && [ -f "$lib" ]; then
        pass "end to end: the copy ($how) builds the core library without src/zz_upward.c (control)"
    else
        fail "end to end: the copy ($how) does not build the core library even without src/zz_upward.c:"
        tail -n 20 "$tmp/make.log" | sed 's/^/    /'
    fi
fi

# ---- 3. by grep: no "..", no foreign internal headers --------------------------
inc_re='^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]'
# All C sources and headers of the layer folders (/dev/null keeps grep
# printing file names when find hands it a single file).
find src include can control sim drivers programs -type f \( -name '*.c' -o -name '*.h' \) \
    -exec grep -nE "${inc_re}[^>\"]*\\.\\." /dev/null {} + >"$tmp/dotdot" 2>/dev/null
if [ -s "$tmp/dotdot" ]; then
    fail "#include paths with '..' (they bypass the layers' include paths):"
    sed 's/^/    /' "$tmp/dotdot"
else
    pass "no #include path with '..' under src/ include/ can/ control/ sim/ drivers/ programs/"
fi

# Every C file and header of the checkout outside build output; an include is
# matched on the header's file name, however it is reached (-I or a path).
find . \( -path ./build -o -path ./.git -o -path "./$build" \) -prune -o \
    -type f \( -name '*.c' -o -name '*.h' \) -print >"$tmp/all" 2>/dev/null
# internal HEADER_PATH LAYER_DIR: only files under LAYER_DIR may include it.
internal() {
    base=$(basename "$1" | sed 's/\./\\./g') # dots literal in the pattern
    : >"$tmp/bad"
    while IFS= read -r f; do
        case "$f" in "./$2"/*) continue ;; esac
        grep -nE "${inc_re}([^>\"]*/)?${base}[>\"]" "$f" /dev/null >>"$tmp/bad"
    done <"$tmp/all"
    if [ -s "$tmp/bad" ]; then
        fail "$1 (internal to $2/) included from outside $2/:"
        sed 's/^/    /' "$tmp/bad"
    else
        pass "$1 included only within $2/"
    fi
}
internal src/mdyn_internal.h src
internal can/can_internal.h can
internal src/models/dh_util.h src

total=$((passed + failed))
if [ "$failed" -gt 0 ]; then
    echo "check_layering: FAIL: $failed of $total checks failed"
    exit 1
fi
echo "check_layering: $passed checks passed"
exit 0
