#!/bin/sh
# check_install.sh - installs the build into a temporary prefix and uses the
# installed tree as a user would, from a directory outside the checkout:
#   (a) the README's way: cc app.c $(pkg-config --cflags --libs mdyn) -o app,
#       a bundled model and mdyn_gravity, run;
#   (b) a joint-bus program through pkg-config mdyn-can, run;
#   (c) a CMake project: find_package(mdyn 0.2 REQUIRED), executables on
#       mdyn::mdyn and mdyn::control, run; other series are refused; the
#       package still works after the prefix is moved (relocatable);
#   (d) every installed header compiles alone (C99, pedantic, -Werror);
# plus: the installed files are all there and equal to the checkout's,
# DESTDIR staging, and `make uninstall` leaves no file behind.
#
# make install runs with the settings BUILD_DIR was built with, read from
# BUILD_DIR/config.mk (mk/install.mk): any make run with other settings
# would rewrite BUILD_DIR/flags.stamp and rebuild the directory as another
# variant. Programs are compiled with the build's compiler; for sanitizer,
# coverage and 32-bit builds also with -fsanitize / --coverage / -m32
# (except (a), which must link exactly as written: the .pc files carry what
# the archives need).
# Exit 0 passed, 1 failed (the failing command and its output are shown),
# 77 skipped (pkg-config or cmake missing).
# Usage (from the repository root): sh tests/build/check_install.sh BUILD_DIR SCALAR
build=${1:-build}
scalar=${2:-double}

fail() {
    echo "check_install: FAIL: $*"
    exit 1
}

missing=""
for tool in pkg-config cmake; do
    command -v "$tool" >/dev/null 2>&1 || missing="$missing $tool"
done
if [ -n "$missing" ]; then
    echo "check_install: SKIPPED: not installed:$missing"
    exit 77
fi

[ -f Makefile ] && [ -f mk/install.mk ] || fail "run from the repository root"
root=$(pwd)
cfg=$build/config.mk
[ -f "$cfg" ] || fail "$cfg not found: build $build first (make ... all)"
[ -f "$build/flags.stamp" ] || fail "$build/flags.stamp not found: build $build first"

built() { sed -n "s/^MDYN_BUILT_$1 := //p" "$cfg"; }
[ "$(built SCALAR)" = "$scalar" ] || fail "$build was built with SCALAR=$(built SCALAR), not $scalar"
cc=$(built CC)
[ -n "$cc" ] || fail "no MDYN_BUILT_CC in $cfg"
vflags=""
[ "$(built SANITIZE)" != 1 ] || vflags="$vflags -fsanitize=address,undefined -fno-sanitize-recover=all"
[ "$(built COVERAGE)" != 1 ] || vflags="$vflags --coverage"
[ "$(built M32)" != 1 ] || vflags="$vflags -m32"
warn="-std=c99 -pedantic -Wall -Wextra -Werror"

# The positional parameters become the build's settings as make arguments.
set --
while IFS= read -r line; do
    case $line in
    MDYN_BUILT_*' := '*)
        v=${line#MDYN_BUILT_}
        set -- "$@" "${v%% := *}=${v#* := }"
        ;;
    esac
done < "$cfg"

tmp=$(mktemp -d) || fail "mktemp -d"
trap 'rm -rf "$tmp"' EXIT
trap 'exit 1' INT TERM
case $tmp in "$root" | "$root"/*) fail "the temporary directory $tmp is inside the checkout" ;; esac
prefix=$tmp/prefix
work=$tmp/work
mkdir "$work" || fail "mkdir $work"

# Nothing of the caller's environment may find the checkout for us, and a
# parent make (make test) must not pass its settings or jobserver down, nor
# may flags of the environment that config.mk does not record.
unset MAKEFLAGS MFLAGS MAKELEVEL CPPFLAGS CFLAGS LDFLAGS LDLIBS CPATH C_INCLUDE_PATH LIBRARY_PATH PKG_CONFIG_SYSROOT_DIR CMAKE_PREFIX_PATH
PKG_CONFIG_PATH=$prefix/lib/pkgconfig
export PKG_CONFIG_PATH
# Coverage builds: the library's counters go to the temporary directory,
# not into the build directory's coverage data.
GCOV_PREFIX=$tmp/gcov
export GCOV_PREFIX

# run CMD...: runs a command; on failure shows it and its output and fails.
run() {
    if ! out=$("$@" 2>&1); then
        echo "check_install: FAIL: $*"
        printf '%s\n' "$out"
        exit 1
    fi
}
# run_sh 'SHELL COMMAND': the same, in $work, for commands as a user types them.
run_sh() {
    if ! out=$(cd "$work" && eval "$1" 2>&1); then
        echo "check_install: FAIL (in $work): $1"
        printf '%s\n' "$out"
        exit 1
    fi
}

# ---- install ---------------------------------------------------------------
stamp=$(cat "$build/flags.stamp")
run make --no-print-directory -s install "PREFIX=$prefix" "BUILD=$build" DESTDIR= "$@"
[ "$(cat "$build/flags.stamp")" = "$stamp" ] ||
    fail "make install changed $build/flags.stamp (it ran with other settings than the build's): $*"

for d in include can/include control/include sim/include drivers/socketcan/include programs/include; do
    for h in "$d"/mdyn/*.h; do
        [ -f "$h" ] || continue
        cmp -s "$h" "$prefix/include/mdyn/${h##*/}" || fail "$h is not installed as $prefix/include/mdyn/${h##*/}"
    done
done
for f in libmdyn.a libmdyn_can.a libmdyn_control.a libmdyn_sim.a libmdyn_socketcan.a libmdyn_programs.a; do
    cmp -s "$build/lib/$f" "$prefix/lib/$f" || fail "$prefix/lib/$f missing or not $build/lib/$f"
done
for f in gravcomp virtual_arm urdf2mdyn; do
    [ -x "$prefix/bin/$f" ] || fail "$prefix/bin/$f missing or not executable"
done
run "$prefix/bin/urdf2mdyn" --help
for p in mdyn mdyn-can mdyn-control mdyn-sim mdyn-socketcan mdyn-programs; do
    [ -f "$prefix/lib/pkgconfig/$p.pc" ] || fail "$prefix/lib/pkgconfig/$p.pc missing"
done
for f in mdynConfig.cmake mdynConfigVersion.cmake; do
    [ -f "$prefix/lib/cmake/mdyn/$f" ] || fail "$prefix/lib/cmake/mdyn/$f missing"
done
if grep -rn -F "$root" "$prefix/lib/pkgconfig" "$prefix/lib/cmake"; then
    fail "the installed package files above refer to the checkout"
fi
run pkg-config --exists --print-errors mdyn-programs
[ "$(pkg-config --variable=prefix mdyn)" = "$prefix" ] || fail "pkg-config finds another mdyn: $(pkg-config --path mdyn 2>&1)"
version=$(pkg-config --modversion mdyn)

# ---- (a) the README's sample through pkg-config mdyn -----------------------
# The sample is the README's own: the code block after its "sample: app.c"
# marker, so that the README cannot drift from what links.
awk '/<!-- sample: app.c/ { found = 1; next }
     found && /^```c/ { inside = 1; next }
     inside && /^```/ { exit }
     inside { print }' README.md > "$work/app.c"
[ -s "$work/app.c" ] || fail "README.md has no code block after a '<!-- sample: app.c' marker"
run_sh "$cc app.c \$(pkg-config --cflags --libs mdyn) -o app"
run_sh ./app
# The README gives the double and float output, and the fixed-point one
# (inputs rounded to 2^-16).
want="tau = (-9.3195, -1.4715) N m"
[ "$scalar" != fixed ] || want="tau = (-9.3193, -1.4714) N m"
[ "$out" = "$want" ] ||
    fail "./app (the README's sample): expected '$want' as the README says, got: $out"

# ---- (b) the joint bus through pkg-config mdyn-can -------------------------
cat > "$work/bus.c" <<'EOF'
/* One MIT joint on a bus without transport: a reply frame updates its state. */
#include <stdio.h>
#include <string.h>

#include <mdyn/mdyn_jointbus.h>

static mdyn_jointbus bus;

int bus_check(void);

int bus_check(void)
{
    mdyn_can_joint_config joint;
    mdyn_mit_reply reply;
    mdyn_can_frame frame;
    mdyn_real q;
    int rc;

    if (mdyn_can_joint_config_default(&joint, MDYN_CAN_PROTO_MIT, 1) != MDYN_OK) {
        return 1;
    }
    rc = mdyn_jointbus_init(&bus, &joint, 1, NULL);
    if (rc != MDYN_OK) {
        fprintf(stderr, "mdyn_jointbus_init: %d\n", rc);
        return 1;
    }
    memset(&reply, 0, sizeof reply);
    reply.motor_id = 1;
    reply.p = MDYN_REAL_C(0.5);
    reply.t = MDYN_REAL_C(0.25);
    rc = mdyn_mit_encode_reply(&joint.mit_range, MDYN_MIT_REPLY_ORIGINAL, joint.reply_id, &reply, &frame);
    if (rc != MDYN_OK) {
        fprintf(stderr, "mdyn_mit_encode_reply: %d\n", rc);
        return 1;
    }
    rc = mdyn_jointbus_handle_frame(&bus, &frame, 1000u);
    if (rc != 0) {
        fprintf(stderr, "mdyn_jointbus_handle_frame: %d, expected joint 0\n", rc);
        return 1;
    }
    q = bus.joint[0].position;
    printf("joint 0: q = %.4f rad, fresh %d, frames decoded %u\n", mdyn_real_to_double(q),
           mdyn_jointbus_is_fresh(&bus, 0, 1000u), (unsigned)bus.counters.rx_decoded);
    return (mdyn_gt(q, MDYN_REAL_C(0.49)) && mdyn_lt(q, MDYN_REAL_C(0.51)) && mdyn_jointbus_is_fresh(&bus, 0, 1000u) == 1)
               ? 0
               : 1;
}

#ifndef BUS_NO_MAIN
int main(void)
{
    return bus_check();
}
#endif
EOF
run_sh "$cc $warn $vflags bus.c \$(pkg-config --cflags --libs mdyn-can) $vflags -o bus"
run_sh ./bus

# ---- (c) CMake: find_package(mdyn 0.2 REQUIRED) ----------------------------
cat > "$work/ctl.c" <<'EOF'
/* The controller's defaults and the joint bus, through mdyn::control. */
#include <stdio.h>

#define BUS_NO_MAIN
#include "bus.c"

#include <mdyn/mdyn_gravcomp.h>

int main(void)
{
    mdyn_gravcomp_config cfg;
    mdyn_gravcomp_config_default(&cfg);
    printf("gravcomp period %u us\n", (unsigned)cfg.period_us);
    return cfg.period_us > 0u ? bus_check() : 1;
}
EOF
mkdir "$work/cmake" || fail "mkdir $work/cmake"
cat > "$work/cmake/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.13)
project(mdyn_user C)
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_EXTENSIONS OFF)
# Not in CMAKE_C_FLAGS: CMake's own compiler checks are not -pedantic clean.
add_compile_options(-pedantic -Wall -Wextra -Werror)
# Other series must be refused: 0.x minors may break the API.
foreach(v 0.1 0.3 1.0 0.2.1)
  find_package(mdyn ${v} QUIET)
  if(mdyn_FOUND)
    message(FATAL_ERROR "find_package(mdyn ${v}) accepted mdyn ${mdyn_VERSION}")
  endif()
endforeach()
find_package(mdyn 0.2 REQUIRED)
message(STATUS "mdyn ${mdyn_VERSION} from ${mdyn_DIR}")
add_executable(app ../app.c)
target_link_libraries(app PRIVATE mdyn::mdyn)
add_executable(ctl ../ctl.c)
target_link_libraries(ctl PRIVATE mdyn::control)
EOF
cmake_build() { # SOURCE_DIR BUILD_DIR PREFIX [TARGET]
    run_sh "CC='$cc' CFLAGS='$vflags' LDFLAGS='$vflags' cmake -S '$1' -B '$2' -DCMAKE_PREFIX_PATH='$3'"
    case $out in
    *"mdyn $version from $3/lib/cmake/mdyn"*) ;;
    *) fail "cmake did not find mdyn $version in $3: $out" ;;
    esac
    run_sh "cmake --build '$2' ${4:+--target $4}"
}
cmake_build cmake cmake-build "$prefix"
run_sh ./cmake-build/app
run_sh ./cmake-build/ctl

# ---- (d) every installed header compiles on its own ------------------------
cflags=$(pkg-config --cflags mdyn-programs)
for h in "$prefix"/include/mdyn/*.h; do
    n=${h##*/}
    # Twice: the include guard must hold. The typedef keeps the TU non-empty.
    printf '#include <mdyn/%s>\n#include <mdyn/%s>\ntypedef int check_install_tu;\n' "$n" "$n" > "$work/tu.c"
    run_sh "$cc $warn $vflags $cflags -fsyntax-only tu.c"
done

# ---- DESTDIR staging and uninstall -------------------------------------------
stage=$tmp/stage
run make --no-print-directory -s install "DESTDIR=$stage" PREFIX=/opt/mdyn-check "BUILD=$build" "$@"
grep -qx 'prefix=/opt/mdyn-check' "$stage/opt/mdyn-check/lib/pkgconfig/mdyn.pc" ||
    fail "DESTDIR install: $stage/opt/mdyn-check/lib/pkgconfig/mdyn.pc does not say prefix=/opt/mdyn-check"
run make --no-print-directory -s uninstall "DESTDIR=$stage" PREFIX=/opt/mdyn-check "BUILD=$build" "$@"
left=$(find "$stage" -type f)
[ -z "$left" ] || fail "make uninstall left files behind: $left"

# ---- the CMake package is relocatable ----------------------------------------
mv "$prefix" "$tmp/moved" || fail "mv $prefix $tmp/moved"
cmake_build cmake cmake-moved "$tmp/moved" app
run_sh ./cmake-moved/app

echo "check_install: OK: $build installed as mdyn $version; pkg-config (mdyn, mdyn-can), CMake (mdyn::mdyn, mdyn::control, relocated), headers alone, DESTDIR, uninstall"
