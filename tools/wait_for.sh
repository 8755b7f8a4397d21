# Sourced by the demo's and the vcan tests' scripts: the one wait they all
# do on a program's log (tools/demo/scenarios.sh, tests/vcan/*.sh), and the
# end of a controller and arm pair (the vcan tests).

# wait_for PID FILE ERE N: until PID has exited, FILE has a line matching
# the extended regular expression ERE, or N times 0.1 s have passed (N 0:
# no limit). Status 0 when FILE matched.
wait_for() {
    _wait_n=0
    while kill -0 "$1" 2>/dev/null && ! grep -Eq "$3" "$2" 2>/dev/null; do
        if [ "$4" -gt 0 ] && [ "$_wait_n" -ge "$4" ]; then
            return 1
        fi
        sleep 0.1
        _wait_n=$((_wait_n + 1))
    done
    grep -Eq "$3" "$2" 2>/dev/null
}

# stop_pair CTL ARM: SIGINT to the controller CTL and its exit status in
# crc, then SIGINT to the arm ARM and its exit status in arc. The
# controller first, so that it never sees its arm vanish.
stop_pair() {
    kill -INT "$1" 2>/dev/null
    wait "$1"
    crc=$?
    kill -INT "$2" 2>/dev/null
    wait "$2"
    arc=$?
}
