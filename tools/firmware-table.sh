#!/bin/sh
# firmware-table.sh - the README's footprint and cost table, from the logs of
# the last `make test-firmware` (build/firmware/TARGET/*.log): per target and
# number type, the Panda's instructions per call of gravity and RNEA, one
# 7-joint control cycle, the stack of each call (painted), the largest error
# over all bundled robots (ppb of the robot's largest torque), and the
# control-loop image's text and bss.
# Usage: sh tools/firmware-table.sh [FW_DIR]
dir=${1:-build/firmware}
machine() {
    case $1 in
    m0-*) echo "Cortex-M0 (\`microbit\`)" ;;
    m3-*) echo "Cortex-M3 (\`mps2-an385\`)" ;;
    m4f-*) echo "Cortex-M4F (\`mps2-an386\`)" ;;
    m7-*) echo "Cortex-M7 (\`mps2-an500\`)" ;;
    esac
}
kind() {
    case $1 in
    m0-float|m3-float) echo "float (soft)" ;;
    *-fixed) echo "fixed Q16.16" ;;
    *-float) echo "float" ;;
    *-double) echo "double" ;;
    esac
}
echo "| target | number type | gravity | RNEA | control cycle | stack gravity / RNEA | largest error gravity / RNEA | control image |"
echo "|---|---|---|---|---|---|---|---|"
for t in m0-fixed m0-float m3-fixed m3-float m4f-float m7-float m7-double; do
    fw="$dir/$t/fw_dynamics.log"
    gc="$dir/$t/gravcomp_mcu.log"
    [ -f "$fw" ] && [ -f "$gc" ] || { echo "firmware-table: $t: no logs in $dir (make test-firmware)" >&2; exit 1; }
    panda=$(grep '^panda:' "$fw")
    g=$(echo "$panda" | sed -n 's/.*instructions per call: gravity \([0-9]*\),.*/\1/p')
    r=$(echo "$panda" | sed -n 's/.*instructions per call: gravity [0-9]*, rnea \([0-9]*\);.*/\1/p')
    sg=$(echo "$panda" | sed -n 's/.*stack: gravity \([0-9]*\) B.*/\1/p')
    sr=$(echo "$panda" | sed -n 's/.*stack: gravity [0-9]* B, rnea \([0-9]*\) B.*/\1/p')
    eg=$(sed -n 's/.*gravity error \([0-9.]*\) ppb.*/\1/p' "$fw" | sort -g | tail -1)
    er=$(sed -n 's/.*rnea error \([0-9.]*\) ppb.*/\1/p' "$fw" | sort -g | tail -1)
    cyc=$(sed -n 's/.*instructions per control cycle: mean \([0-9]*\),.*/\1/p' "$gc")
    img=$(sed -n 's/.*image text \([0-9]*\) B, data \([0-9]*\) B, bss \([0-9]*\) B.*/\1 B text, \3 B bss/p' "$gc")
    printf '| %s | %s | %s | %s | %s | %s / %s B | %.0f / %.0f ppb | %s |\n' "$(machine $t)" "$(kind $t)" \
        "$g" "$r" "$cyc" "$sg" "$sr" "$eg" "$er" "$img"
done
