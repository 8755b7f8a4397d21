#!/usr/bin/env python3
"""Criteria of tests/vcan/check_virtual_arm.sh, from the files it wrote.

Each criterion names the events it is measured between (virtual_arm's
--events: release, drive_enabled, power_on, estop_start, ...; gravcomp's:
fault) and reads the arm's CSV (true joint angles, the arm's own clock t
since the release) or the candump capture of the bus (what the drives sent,
decoded here by the protocols' documented layouts, independently of the
C codecs). Prints one line per criterion; exit status 1 when one fails.

Usage: check_virtual_arm.py OUTDIR
"""
import csv
import os
import sys

HOLD = 0.01        # rad: the compensated arm's largest excursion ...
HOLD_S = 2.0       # ... over this long after the release
MOVE = 0.02        # rad: a fault that removes torque must make the arm move this much
Q0 = (0.3, -0.6, 0.9)

failures = []
skips = []


def check(name, ok, detail):
    print("check_virtual_arm: %-4s %s: %s" % ("ok" if ok else "FAIL", name, detail))
    if not ok:
        failures.append(name)


def events(path):
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


def first(evs, name, joint=None):
    for e in evs:
        if e["event"] == name and (joint is None or int(e["joint"]) == joint):
            return e
    return None


def arm_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    out = []
    for r in rows[1:]:
        if len(r) == len(head):
            out.append({h: float(v) for h, v in zip(head, r)})
    return out


def candump(path, fd_flags=None):
    """(time, id, data bytes, rtr) of each frame of a candump -L log; CAN FD
    frames (ID##F<data>, F the FD flags nibble: 1 = bit-rate switch) append
    their flags to fd_flags (a list), classic ones None."""
    frames = []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) < 3 or "#" not in parts[2]:
                continue
            ident, data = parts[2].split("#", 1)
            flags = None
            if data.startswith("#"):
                flags = int(data[1], 16)
                data = data[2:]
            rtr = data.startswith("R")
            payload = b"" if rtr else bytes.fromhex(data)
            frames.append((float(parts[0].strip("()")), int(ident, 16), payload, rtr))
            if fd_flags is not None:
                fd_flags.append(flags)
    return frames


def excursion(rows, j, t0, t1):
    sel = [r["q%d" % j] for r in rows if t0 <= r["t"] <= t1]
    return (max(sel) - min(sel)) if sel else float("nan"), len(sel)


def mit_p(payload):
    """Position of an MIT/Damiao reply: 16 bits over +-12.5 rad (ak80-9)."""
    u = (payload[1] << 8) | payload[2]
    return u * 25.0 / 65535.0 - 12.5


def hold_run(out, proto):
    name = "hold-" + proto
    evs = events(os.path.join(out, name + "-arm-events.csv"))
    ctl = events(os.path.join(out, name + "-ctl-events.csv"))
    rel = first(evs, "release")
    if rel is None:
        check(name, False, "no release event")
        return
    t_rel = int(rel["t_us"])
    end = first(evs, "end")
    t_end = int(end["t_us"]) if end else 1 << 62
    late = [j for j in range(3) if first(evs, "drive_enabled", j) is None or
            int(first(evs, "drive_enabled", j)["t_us"]) > t_rel]
    check(name + ": every drive enabled before the release", not late,
          "joints not enabled by the release: %s" % (late or "none"))
    bad = [e["event"] + " " + e["joint"] for e in evs if e["event"] in ("drive_disabled", "drive_fault", "stall")
           and t_rel <= int(e["t_us"]) <= t_end]
    check(name + ": no drive disabled, faulted or simulator stall between release and end", not bad,
          ", ".join(bad) or "none")
    faults = [e for e in ctl if e["event"] == "fault" and t_rel < int(e["t_us"]) <= t_end]
    check(name + ": gravcomp reports no fault between release and end", not faults,
          "%d fault events" % len(faults))
    rows = arm_csv(os.path.join(out, name + "-arm.csv"))
    worst = max(excursion(rows, j, 0.0, HOLD_S)[0] for j in range(3))
    n = excursion(rows, 0, 0.0, HOLD_S)[1]
    check(name + ": holds within %.2f rad for %.0f s after the release" % (HOLD, HOLD_S),
          n >= int(HOLD_S * 150) and worst < HOLD, "largest excursion %.5f rad over %d rows" % (worst, n))


def hold_fd(out):
    """Damiao over CAN FD: held as on classic CAN, and every frame on the bus
    (commands, register requests, replies) an FD frame with bit-rate switch."""
    name = "hold-mit-damiao-fd"
    skip = os.path.join(out, name + ".skip")
    if os.path.exists(skip):
        print("check_virtual_arm: SKIP %s: %s" % (name, open(skip).read().strip()))
        skips.append(name)
        return
    hold_run(out, "mit-damiao-fd")
    flags = []
    frames = candump(os.path.join(out, name + ".log"), flags)
    fd = [fl for fl in flags if fl is not None and fl & 1]
    check(name + ": every frame on the bus is CAN FD with bit-rate switch", bool(frames) and len(fd) == len(frames),
          "%d of %d frames FD + BRS" % (len(fd), len(frames)))
    replies = [f for f in frames if f[1] in (0x11, 0x12, 0x13)]
    check(name + ": the drives answered (MIT feedback and register replies on 0x11..0x13)", len(replies) > 1000,
          "%d replies" % len(replies))


def range_mismatch(out):
    """A Damiao drive whose TMAX is 30 while the bus file's table (ak80-9)
    says 18: gravcomp exits 2, naming the joint and both ranges, and never
    enables that drive."""
    name = "range-mismatch"
    try:
        rc = int(open(os.path.join(out, name + "-ctl.rc")).read())
        text = open(os.path.join(out, name + "-ctl.txt")).read()
    except (OSError, ValueError):
        check(name, False, "no gravcomp output")
        return
    want = ("joint 'j1' (motor 0x02): drive reports TMAX 30, table ak80-9 says 18",
            "the drive's ranges are P +-12.5 rad, V +-50 rad/s, T +-30 Nm, table ak80-9's P +-12.5 rad, "
            "V +-50 rad/s, T +-18 Nm; refusing to run")
    missing = [w for w in want if w not in text]
    check(name + ": gravcomp exits 2 with the joint and both ranges", rc == 2 and not missing,
          "exit %d; %s" % (rc, ("missing: %s" % missing) if missing else "message found"))
    evs = events(os.path.join(out, name + "-arm-events.csv"))
    check(name + ": the mismatched drive is never enabled", first(evs, "drive_enabled", 1) is None,
          "drive_enabled of joint 1: %s" % ("logged" if first(evs, "drive_enabled", 1) else "none"))
    frames = candump(os.path.join(out, name + ".log"))
    reads = [f for f in frames if f[1] == 0x7FF and len(f[2]) == 8 and f[2][2] == 0x33 and f[2][0] == 2]
    rids = sorted(set(f[2][3] for f in reads))
    check(name + ": gravcomp read drive 2's registers PMAX, VMAX, TMAX (21, 22, 23) on 0x7FF", rids == [21, 22, 23],
          "registers read: %s" % rids)


def faults_damiao(out):
    name = "faults-damiao"
    evs = events(os.path.join(out, name + "-arm-events.csv"))
    for ev, j in (("torque_scale", 1), ("encoder_jump", 0), ("temperature", 2), ("duplicate", 2),
                  ("drive_fault", 0)):
        check("%s: event %s of joint %d" % (name, ev, j), first(evs, ev, j) is not None, "logged" if first(evs, ev, j)
              else "missing")
    rows = arm_csv(os.path.join(out, name + "-arm.csv"))
    fault = first(evs, "drive_fault", 0)
    t_fault = float(fault["t_arm"]) if fault else 1.0
    moved, _ = excursion(rows, 1, 0.0, t_fault)
    check(name + ": --torque-scale 1:0.5: joint 1 sags between the release and drive_fault "
          "(compensated at full scale it holds within %.2f)" % HOLD, moved > MOVE, "moved %.4f rad" % moved)
    # gravcomp's range check reads registers at the start: their replies
    # share the master IDs (bytes 0-1 the motor ID, byte 2 0x33); an MIT
    # feedback frame looks so only with state 0 and a position near -12.5
    # rad, which this arm never has
    frames = [f for f in candump(os.path.join(out, name + ".log"))
              if not (len(f[2]) == 8 and f[2][2] == 0x33 and f[2][1] == 0 and f[1] in (0x11, 0x12, 0x13)
                      and f[2][0] == f[1] - 0x10)]
    cmd3 = [f for f in frames if f[1] == 0x003 and len(f[2]) == 8]
    rep3 = [f for f in frames if f[1] == 0x13]
    ratio = len(rep3) / max(1, len(cmd3))
    check(name + ": --duplicate 2: two replies on 0x13 per command to motor 3", 1.9 <= ratio <= 2.1,
          "%d replies, %d frames to motor 3 (ratio %.2f)" % (len(rep3), len(cmd3), ratio))
    temps = [(f[2][6], f[2][7]) for f in rep3 if len(f[2]) == 8]
    check(name + ": --temperature 2:0.4:90: joint 2 reports 30 C, then 90 C (MOSFET and rotor bytes)",
          bool(temps) and temps[0] == (30, 30) and temps[-1] == (90, 90),
          "first %s, last %s" % (temps[:1], temps[-1:]))
    rep1 = [f for f in frames if f[1] == 0x11 and len(f[2]) == 8]
    ps = [mit_p(f[2]) for f in rep1]
    steps = [b - a for a, b in zip(ps, ps[1:])]
    jump = max(steps) if steps else 0.0
    true_step = max(abs(b["q0"] - a["q0"]) for a, b in zip(rows, rows[1:]))
    check(name + ": --encoder-jump 0:0.5:0.5: joint 0's reported position jumps by 0.5 rad, the arm's does not",
          0.45 <= jump <= 0.55 and true_step < 0.05,
          "largest step between replies %.4f rad, of the true angle between CSV rows %.4f" % (jump, true_step))
    states = [f[2][0] >> 4 for f in rep1]
    check(name + ": --drive-fault 0:1.0: joint 0's state nibble goes from 1 (enabled) to 0xA and stays",
          1 in states and bool(states) and states[-1] == 0xA and states.index(0xA) > states.index(1),
          "states seen %s, last 0x%X" % (sorted(set(states)), states[-1] if states else -1))


def faults_cia402(out):
    name = "faults-cia402"
    evs = events(os.path.join(out, name + "-arm-events.csv"))
    for ev in ("power_on", "estop_start", "estop_end"):
        check("%s: event %s" % (name, ev), first(evs, ev) is not None, "logged" if first(evs, ev) else "missing")
    frames = candump(os.path.join(out, name + ".log"))
    drive_ids = set(b + n for b in (0x180, 0x280, 0x700) for n in (1, 2, 3))
    drive = [f for f in frames if f[1] in drive_ids]
    if not frames or not drive:
        check(name, False, "no frames captured")
        return
    k0 = frames.index(drive[0])
    host_before = [f for f in frames[:k0] if f[1] not in drive_ids]
    check(name + ": --power-on 1.5: the drives are silent until power_on, then boot (heartbeat 0x00)",
          drive[0][1] in (0x701, 0x702, 0x703) and drive[0][2] == b"\x00" and len(host_before) >= 10,
          "first drive frame 0x%03X %s after %d frames of the host" % (drive[0][1], drive[0][2].hex(),
                                                                        len(host_before)))
    gaps = [(b[0] - a[0], i + 1) for i, (a, b) in enumerate(zip(drive, drive[1:]))]
    gap, k = max(gaps)
    after = drive[k:]
    boots = sorted(f[1] for f in after[:6] if f[1] >= 0x700 and f[2] == b"\x00")
    check(name + ": --estop 0.6:1.0: the drives are silent between estop_start and estop_end, then boot again",
          0.3 <= gap <= 0.6 and boots == [0x701, 0x702, 0x703],
          "longest silence %.3f s, then boot-up heartbeats of %s" % (gap, [hex(b) for b in boots]))
    hb = [f[2][0] for f in after if f[1] >= 0x700 and len(f[2]) == 1]
    sw = [f[2][0] | (f[2][1] << 8) for f in after if f[1] in (0x181, 0x182, 0x183) and len(f[2]) == 6]
    enabled = [w for w in sw if (w & 0x6F) == 0x27]
    check(name + ": after estop_end the drives answer not enabled (boot-up, then pre-operational heartbeats; "
          "no statusword operation enabled)",
          set(hb) <= {0x00, 0x7F} and 0x7F in hb and not enabled,
          "heartbeat states %s, %d TPDO1 of which %d operation enabled" % (sorted(set(hb)), len(sw), len(enabled)))
    rows = arm_csv(os.path.join(out, name + "-arm.csv"))
    s = first(evs, "estop_start")
    e = first(evs, "estop_end")
    if s and e:
        moved, _ = excursion(rows, 1, float(s["t_arm"]), float(e["t_arm"]))
        check(name + ": the arm falls between estop_start and estop_end", moved > MOVE, "joint 1 moved %.4f rad" % moved)
    dis = [ev for ev in evs if ev["event"] == "drive_disabled" and s and int(ev["t_us"]) >= int(s["t_us"])]
    check(name + ": every drive disabled at estop_start", len(dis) >= 3, "%d drive_disabled events" % len(dis))


def faults_odrive(out):
    name = "faults-odrive"
    evs = events(os.path.join(out, name + "-arm-events.csv"))
    rid = first(evs, "reply_id", 2)
    check(name + ": event reply_id of joint 2 (node 20)", rid is not None and float(rid["value"]) == 20,
          "value %s" % (rid["value"] if rid else None))
    check(name + ": event drive_fault of joint 1", first(evs, "drive_fault", 1) is not None, "")
    frames = candump(os.path.join(out, name + ".log"))
    hb20 = [f for f in frames if f[1] == (20 << 5 | 1)]
    hb3 = [f for f in frames if f[1] == (3 << 5 | 1)]
    check(name + ": --reply-id 2:20: joint 2's heartbeats come from node 20 (0x281), none from node 3 (0x061)",
          len(hb20) >= 3 and not hb3, "%d on 0x281, %d on 0x061" % (len(hb20), len(hb3)))
    hb2 = [(int.from_bytes(f[2][0:4], "little"), f[2][4]) for f in frames if f[1] == (2 << 5 | 1) and len(f[2]) >= 5]
    check(name + ": --drive-fault 1:0.6: node 2 goes from closed loop (8) to error 0x40 (MOTOR_FAILED) and idle (1)",
          (0, 8) in hb2 and bool(hb2) and hb2[-1] == (0x40, 1),
          "heartbeats (error, state) seen %s, last %s" % (sorted(set(hb2)), hb2[-1:]))


# A drive fault reaches gravcomp's safe state within: Robstride (a fault
# report at once) one cycle, MyActuator one status interval (100 ms); plus,
# for both, 50 ms for the VM's scheduling of two processes (stated here, not
# hidden: the latency measured is printed).
RS_LATENCY = 0.050
MYACT_LATENCY = 0.100 + 0.050
FAULT_DRIVE = 0x08   # MDYN_GRAVCOMP_FAULT_DRIVE


def fault_reaches_gravcomp(name, evs, ctl, joint, limit):
    """gravcomp logs a drive fault of `joint` after the arm's drive_fault,
    within `limit` s, and none before it (both logs CLOCK_MONOTONIC)."""
    fault = first(evs, "drive_fault", joint)
    rel = first(evs, "release")
    if fault is None or rel is None:
        check(name + ": gravcomp sees the drive fault", False, "no drive_fault or release event of the arm")
        return None
    t_f = int(fault["t_us"])
    early = [e for e in ctl if e["event"] == "fault" and int(rel["t_us"]) < int(e["t_us"]) < t_f]
    check(name + ": gravcomp reports no fault between the release and drive_fault", not early,
          "%d fault events" % len(early))
    seen = [e for e in ctl if e["event"] == "fault" and int(e["t_us"]) >= t_f and int(e["reason"], 16) & FAULT_DRIVE
            and (int(e["joints"], 16) >> joint) & 1]
    lat = (int(seen[0]["t_us"]) - t_f) / 1e6 if seen else float("nan")
    check(name + ": gravcomp enters the safe state for a drive fault of joint %d within %.0f ms of drive_fault"
          % (joint, limit * 1e3), bool(seen) and lat <= limit,
          ("after %.1f ms (reason %s, joints %s)" % (lat * 1e3, seen[0]["reason"], seen[0]["joints"])) if seen
          else "no such fault event")
    return t_f


def faults_robstride(out):
    name = "faults-robstride"
    evs = events(os.path.join(out, name + "-arm-events.csv"))
    ctl = events(os.path.join(out, name + "-ctl-events.csv"))
    check(name + ": event drive_fault of joint 1", first(evs, "drive_fault", 1) is not None, "")
    # type 21 << 24 | motor 2 << 8 | host 0; fault word bytes 0-3 LE
    frames = candump(os.path.join(out, name + ".log"))
    reports = [f for f in frames if f[1] == (21 << 24 | 2 << 8) and len(f[2]) == 8]
    words = [int.from_bytes(f[2][0:4], "little") for f in reports]
    check(name + ": --drive-fault 1:0.6: motor 2 sends a fault report (type 21, ID 0x15000200), fault word 1",
          words == [1], "%d reports, fault words %s" % (len(reports), words))
    fb = [(f[1] >> 16) & 0x3F for f in frames if (f[1] >> 24) == 2 and ((f[1] >> 8) & 0xFF) == 2]
    check(name + ": motor 2's feedback then carries fault bit over-temperature (0x04)",
          bool(fb) and fb[-1] == 0x04 and 0 in fb, "fault bits seen %s, last %s" % (sorted(set(fb)), fb[-1:]))
    fault_reaches_gravcomp(name, evs, ctl, 1, RS_LATENCY)


def faults_myactuator(out):
    name = "faults-myactuator"
    evs = events(os.path.join(out, name + "-arm-events.csv"))
    ctl = events(os.path.join(out, name + "-ctl-events.csv"))
    check(name + ": event drive_fault of joint 2", first(evs, "drive_fault", 2) is not None, "")
    t_f = fault_reaches_gravcomp(name, evs, ctl, 2, MYACT_LATENCY)
    rel = first(evs, "release")
    if t_f is None or rel is None:
        return
    # candump's times are the host's wall clock, the events' CLOCK_MONOTONIC:
    # the status reads are counted by their spacing, not against the events
    frames = candump(os.path.join(out, name + ".log"))
    reads = [f[0] for f in frames if f[1] == 0x143 and len(f[2]) == 8 and f[2][0] == 0x9A]
    gaps = sorted(b - a for a, b in zip(reads, reads[1:]))
    med = gaps[len(gaps) // 2] if gaps else float("nan")
    check(name + ": gravcomp reads motor 3's status 1 (0x9A on 0x143) about every 100 ms while enabled",
          len(reads) >= 5 and 0.08 <= med <= 0.12, "%d reads, median spacing %.1f ms" % (len(reads), med * 1e3))
    errs = [int.from_bytes(f[2][6:8], "little") for f in frames if f[1] == 0x243 and len(f[2]) == 8 and f[2][0] == 0x9A]
    check(name + ": --drive-fault 2:0.6: motor 3's status 1 replies go from no error to error flags 0x0010",
          bool(errs) and errs[0] == 0 and 0x0010 in errs, "error flags seen %s" % sorted(set(errs)))


def main():
    out = sys.argv[1]
    for p in ("mit", "mit-damiao", "cia402", "odrive", "robstride", "myactuator"):
        hold_run(out, p)
    hold_fd(out)
    range_mismatch(out)
    faults_damiao(out)
    faults_cia402(out)
    faults_odrive(out)
    faults_robstride(out)
    faults_myactuator(out)
    print("check_virtual_arm: %s%s" % ("all criteria met" if not failures else "FAILED: " + ", ".join(failures),
                                       ("; %d skipped: %s" % (len(skips), ", ".join(skips))) if skips else ""))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
