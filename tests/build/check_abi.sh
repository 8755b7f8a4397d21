#!/bin/sh
# check_abi.sh - the link-time configuration guard (include/mdyn/mdyn_config.h).
#  1. Every public function a guarded library exports carries its layer's
#     settings in its symbol (so none was left out of the guard): the core,
#     the CAN layer, the controllers, the simulator and the programs'
#     helpers. Internal functions (mdyni_) and the SocketCAN transport, whose
#     structs depend on no setting, are exempt.
#  2. A program compiled with the library's own settings links and runs.
#  3. The same program compiled with another MDYN_MAX_DOF fails to link, and
#     the linker's message names the setting (MAX_DOF_<n>); likewise a
#     joint-bus program with another MDYN_JOINTBUS_MAX_JOINTS (MAX_JOINTS_<n>)
#     and a controller program with another MDYN_GRAVCOMP_HIST_BINS.
# Usage: sh tests/build/check_abi.sh BUILD_DIR SCALAR   (from the repository root)
build=${1:-build}
scalar=${2:-double}
NM=${NM:-nm}
fail=0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT INT TERM

# The compiler and flags the variant was built with (Makefile: flags.stamp
# is "CC CPPFLAGS CFLAGS | LDFLAGS | LDLIBS").
stamp="$build/flags.stamp"
[ -f "$stamp" ] || { echo "check_abi: FAIL: $stamp not found (build first)"; exit 1; }
compile=$(sed 's/ | .*//' "$stamp")
ldflags=$(sed 's/^[^|]*| \([^|]*\)|.*/\1/' "$stamp")
ldlibs=$(sed 's/.*| //' "$stamp")
# The library's own settings, as its flags name them.
setting() { sed -n "s/.*-D$1=\([^ ]*\).*/\1/p" "$stamp"; }
dof=$(setting MDYN_MAX_DOF)
joints=$(setting MDYN_JOINTBUS_MAX_JOINTS)
bins=$(setting MDYN_GRAVCOMP_HIST_BINS)
[ -n "$dof" ] && [ -n "$joints" ] && [ -n "$bins" ] || { echo "check_abi: FAIL: settings not found in $stamp"; exit 1; }
# A value the library was not built with.
other() { if [ "$1" = 6 ]; then echo 5; else echo 6; fi; }
inc="-Iinclude -Ican/include -Icontrol/include -Isim/include -Idrivers/socketcan/include -Iprograms/include"
libs="$build/lib/libmdyn_programs.a $build/lib/libmdyn_socketcan.a $build/lib/libmdyn_control.a $build/lib/libmdyn_sim.a $build/lib/libmdyn_can.a $build/lib/libmdyn.a"

# ---- 1. every exported function carries the tag -----------------------------
for lib in libmdyn libmdyn_can libmdyn_control libmdyn_sim libmdyn_programs; do
    f="$build/lib/$lib.a"
    [ -f "$f" ] || { echo "check_abi: FAIL: $f not found"; fail=1; continue; }
    bare=$("$NM" -g --defined-only "$f" 2>/dev/null | awk 'NF == 3 { print $3 }' | grep '^mdyn_' | grep -v '_SCALAR_' | sort -u)
    if [ -n "$bare" ]; then
        echo "check_abi: FAIL: $lib exports functions outside the configuration guard:"
        echo "$bare" | sed 's/^/    /'
        fail=1
    else
        n=$("$NM" -g --defined-only "$f" | awk 'NF == 3 { print $3 }' | grep -c '_SCALAR_')
        echo "check_abi: $lib: all $n exported functions carry the settings"
    fi
done

# ---- 2. and 3. programs with matching and mismatched settings ----------------
cat > "$work/core.c" <<'EOF'
#include <stdio.h>
#include "mdyn/mdyn.h"
int main(void)
{
    static mdyn_model m;
    static mdyn_data d;
    mdyn_real q[MDYN_MAX_DOF] = {0};
    mdyn_real g[MDYN_MAX_DOF];
    if ((mdyn_model_lecture_point_mass(&m) != MDYN_OK) || (mdyn_gravity(&m, &d, q, g) != MDYN_OK)) {
        return 1;
    }
    printf("gravity %g %g\n", mdyn_real_to_double(g[0]), mdyn_real_to_double(g[1]));
    return 0;
}
EOF
cat > "$work/bus.c" <<'EOF'
#include "mdyn/mdyn_jointbus.h"
int main(void)
{
    static mdyn_jointbus bus;
    mdyn_can_joint_config j;
    if (mdyn_can_joint_config_default(&j, MDYN_CAN_PROTO_MIT, 1U) != MDYN_OK) {
        return 1;
    }
    return (mdyn_jointbus_init(&bus, &j, 1, NULL) == MDYN_OK) ? 0 : 1;
}
EOF
cat > "$work/control.c" <<'EOF'
#include "mdyn/mdyn_gravcomp.h"
int main(void)
{
    mdyn_gravcomp_config c;
    mdyn_gravcomp_config_default(&c);
    return (c.period_us > 0U) ? 0 : 1;
}
EOF

# try NAME SOURCE EXTRA_DEFS: compiles and links; the linker's output in $work/NAME.txt.
try() {
    # shellcheck disable=SC2086
    $compile $inc $3 "$work/$2" $libs $ldflags $ldlibs -o "$work/$1" > "$work/$1.txt" 2>&1
}

for prog in core bus control; do
    if try "$prog-same" "$prog.c" "" && "$work/$prog-same" > /dev/null; then
        echo "check_abi: $prog program with the library's settings links and runs"
    else
        echo "check_abi: FAIL: $prog program with the library's own settings:"
        cat "$work/$prog-same.txt"
        fail=1
    fi
done

# mismatch NAME SOURCE MACRO VALUE SYMBOL_PART
mismatch() {
    if try "$1" "$2" "-U$3 -D$3=$4"; then
        echo "check_abi: FAIL: $2 compiled with $3=$4 linked against a library built otherwise"
        fail=1
    elif grep -q "undefined reference to .*$5$4[_']" "$work/$1.txt"; then
        echo "check_abi: $2 with $3=$4 fails to link, naming it: $(grep -m 1 -o "undefined reference to .*" "$work/$1.txt")"
    else
        echo "check_abi: FAIL: $2 with $3=$4 did not fail with a message naming $5$4:"
        cat "$work/$1.txt"
        fail=1
    fi
}
mismatch core-dof core.c MDYN_MAX_DOF "$(other "$dof")" _MAX_DOF_
mismatch bus-joints bus.c MDYN_JOINTBUS_MAX_JOINTS "$(other "$joints")" _MAX_JOINTS_
mismatch control-bins control.c MDYN_GRAVCOMP_HIST_BINS "$(other "$bins")" _HIST_BINS_
other_scalar=float
[ "$scalar" != float ] || other_scalar=double
mismatch core-scalar core.c MDYN_SCALAR "$other_scalar" _SCALAR_

if [ "$fail" -ne 0 ]; then
    echo "check_abi: FAIL"
    exit 1
fi
echo "check_abi: the configuration guard holds"
