/*
 * gravcomp - gravity compensation of a robot arm over a CAN bus (SocketCAN).
 * Runs the portable controller (drivers/can/mdyn_gravcomp.h) at a fixed
 * rate: drains the bus, computes tau = G(q) with the model, sends one torque
 * command per joint, and goes to the safe state (zero torque, or damping on
 * MIT joints) on a stale joint, a non-finite value or bus-off. Prints a live
 * status line and a summary; SIGINT sends the safe command and disables the
 * drives before closing. See --help and README.md.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "mdyn/mdyn.h"
#include "mdyn/mdyn_busconfig.h"
#include "mdyn/mdyn_gravcomp.h"
#include "mdyn/mdyn_host.h"
#include "mdyn/mdyn_socketcan.h"

static volatile sig_atomic_t stop_requested = 0;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: gravcomp --iface IFACE [options]    or    gravcomp --config FILE [options]\n"
            "Gravity compensation over CAN. Without --config every joint is an MIT-mode\n"
            "motor: joint i (0-based) is motor ID FIRST_ID + i (default 1 + i), replies on\n"
            "master ID 0, with the --motor range (docs/can.md describes --config files).\n"
            "  --iface IFACE         CAN interface (e.g. can0, vcan0)\n"
            "  --config FILE         bus configuration file (interface, joints, protocols)\n"
            "  --robot NAME          bundled model (default mit_arm3); --list-robots lists them\n"
            "  --model FILE          a model written by tools/urdf2mdyn --format text\n"
            "  --gravity GX,GY,GZ    gravity in the base frame (default the model's; a tilted mount)\n"
            "  --motor NAME          MIT range of every joint without --config (default ak80-9)\n"
            "  --t-max NM            override the range's torque limit (+-NM)\n"
            "  --first-id ID         motor ID of joint 0 without --config (default 1)\n"
            "  --rate HZ             control rate (default 1000)\n"
            "  --stale-ms MS         a joint whose feedback is older is stale (default 20)\n"
            "  --slew NMS            torque slew limit, N m/s (default 200)\n"
            "  --friction-gain G     add G times the model's friction, 0..1 (default 0)\n"
            "  --safe-damping KD     safe command on MIT joints: damping KD N m s/rad (default 0: zero torque)\n"
            "  --auto-resume MS      leave the safe state after MS ms of fresh states (default: never)\n"
            "  --payload L:M[:X,Y,Z] tell the controller about a payload on link L\n"
            "  --payload-at S        ... S seconds after the start (default 0)\n"
            "  --no-comp             send zero torque instead (the arm falls; for comparison)\n"
            "  --duration S          stop after S seconds (default: until SIGINT)\n"
            "  --csv FILE            log t, q, tau, fault, oldest feedback age per cycle (every 5th at 1 kHz+)\n"
            "  --status              print a status line twice a second\n"
            "  --summary-kv          print the summary as key=value (for scripts)\n"
            "  --help\n");
}

static double now_s(uint64_t t0) { return (double)(mdyn_socketcan_now_us() - t0) * 1e-6; }

static void sleep_until(uint64_t t_us)
{
    const uint64_t now = mdyn_socketcan_now_us();
    if (t_us > now) {
        struct timespec ts;
        const uint64_t d = t_us - now;
        ts.tv_sec = (time_t)(d / 1000000u);
        ts.tv_nsec = (long)((d % 1000000u) * 1000u);
        nanosleep(&ts, NULL);
    }
}

int main(int argc, char **argv)
{
    static mdyn_model model;
    static mdyn_jointbus bus;
    static mdyn_gravcomp gc;
    static mdyn_busconfig bcfg;
    static char cfgbuf[MDYN_BUSCONFIG_FILE_MAX];
    static mdyn_can_joint_config joints[MDYN_MAX_DOF];
    mdyn_socketcan can;
    mdyn_socketcan_options opt;
    mdyn_socketcan_filter filters[MDYN_SOCKETCAN_MAX_FILTERS];
    mdyn_can_transport tr;
    mdyn_gravcomp_config gcfg;
    mdyn_host_model_args margs;
    double gravity[3];
    int have_gravity = 0;
    mdyn_host_payload payload = {-1, 0.0, {0, 0, 0}};
    const char *iface = NULL, *config_path = NULL, *motor = "ak80-9", *csv_path = NULL;
    double rate = 1000.0, stale_ms = 20.0, slew = 200.0, fgain = 0.0, damping = 0.0, resume_ms = -1.0;
    double duration = 0.0, payload_at = 0.0, t_max = 0.0, first_id = 1.0;
    int no_comp = 0, status = 0, summary_kv = 0, payload_done = 0, j, rc, n;
    FILE *csv = NULL;
    uint64_t t0, next_us, period_us, next_status_us, cycles_at_status = 0;
    uint32_t max_fault = 0;

    mdyn_host_model_args_init(&margs, "mit_arm3");
    mdyn_gravcomp_config_default(&gcfg);
    for (j = 1; j < argc; ++j) {
        const char *a = argv[j];
        const char *v = (j + 1 < argc) ? argv[j + 1] : NULL;
        int used = mdyn_host_model_arg(&margs, a, v);
        if (used < 0) return 2;
        if (used > 0) { j += used - 1; continue; }
        if (!strcmp(a, "--help")) { usage(stdout); return 0; }
        if (!strcmp(a, "--no-comp")) { no_comp = 1; continue; }
        if (!strcmp(a, "--status")) { status = 1; continue; }
        if (!strcmp(a, "--summary-kv")) { summary_kv = 1; continue; }
        if (v == NULL) { fprintf(stderr, "gravcomp: %s needs a value (see --help)\n", a); return 2; }
        ++j;
        if (!strcmp(a, "--iface")) iface = v;
        else if (!strcmp(a, "--gravity")) { if (mdyn_host_parse_list(v, gravity, 3, ',', a) != 3) { fprintf(stderr, "%s: --gravity wants GX,GY,GZ\n", "gravcomp"); return 2; } have_gravity = 1; }
        else if (!strcmp(a, "--config")) config_path = v;
        else if (!strcmp(a, "--motor")) motor = v;
        else if (!strcmp(a, "--t-max")) { if (mdyn_host_parse_double(v, &t_max, a) || t_max <= 0) return 2; }
        else if (!strcmp(a, "--first-id")) { if (mdyn_host_parse_double(v, &first_id, a) || first_id < 1 || first_id > 0x700) return 2; }
        else if (!strcmp(a, "--rate")) { if (mdyn_host_parse_double(v, &rate, a) || rate < 10 || rate > 20000) return 2; }
        else if (!strcmp(a, "--stale-ms")) { if (mdyn_host_parse_double(v, &stale_ms, a) || stale_ms <= 0) return 2; }
        else if (!strcmp(a, "--slew")) { if (mdyn_host_parse_double(v, &slew, a) || slew < 0) return 2; }
        else if (!strcmp(a, "--friction-gain")) { if (mdyn_host_parse_double(v, &fgain, a) || fgain < 0 || fgain > 1) return 2; }
        else if (!strcmp(a, "--safe-damping")) { if (mdyn_host_parse_double(v, &damping, a) || damping < 0) return 2; }
        else if (!strcmp(a, "--auto-resume")) { if (mdyn_host_parse_double(v, &resume_ms, a) || resume_ms < 0) return 2; }
        else if (!strcmp(a, "--payload")) { if (mdyn_host_parse_payload(v, &payload, a)) return 2; }
        else if (!strcmp(a, "--payload-at")) { if (mdyn_host_parse_double(v, &payload_at, a) || payload_at < 0) return 2; }
        else if (!strcmp(a, "--duration")) { if (mdyn_host_parse_double(v, &duration, a) || duration <= 0) return 2; }
        else if (!strcmp(a, "--csv")) csv_path = v;
        else { fprintf(stderr, "gravcomp: unknown option %s (see --help)\n", a); return 2; }
    }
    if (margs.list_only) return mdyn_host_list_robots(stdout);
    if (mdyn_host_load_model(&margs, &model, "gravcomp") != 0) return 2;
    if (have_gravity) {
        const mdyn_real g[3] = {(mdyn_real)gravity[0], (mdyn_real)gravity[1], (mdyn_real)gravity[2]};
        (void)mdyn_model_set_gravity(&model, g);
    }
    n = model.n;
    if (payload.link >= n) { fprintf(stderr, "gravcomp: --payload link %d: the arm has %d joints\n", payload.link, n); return 2; }
    period_us = (uint64_t)(1e6 / rate + 0.5);

    /* The bus: from the configuration file, or MIT defaults. */
    if (config_path != NULL) {
        mdyn_busconfig_error err;
        rc = mdyn_busconfig_load(config_path, cfgbuf, sizeof cfgbuf, &bcfg, &err);
        if (rc != MDYN_OK) { fprintf(stderr, "gravcomp: %s\n", err.message); return 2; }
        if (bcfg.n_joints != n) {
            fprintf(stderr, "gravcomp: %s has %d joints, the model %d\n", config_path, bcfg.n_joints, n);
            return 2;
        }
        rc = mdyn_busconfig_socketcan_options(&bcfg, &opt, filters, MDYN_SOCKETCAN_MAX_FILTERS);
        if (rc != MDYN_OK) { fprintf(stderr, "gravcomp: %s: %s\n", config_path, mdyn_can_strerror(rc)); return 2; }
        if (iface != NULL) opt.ifname = iface;
    } else {
        const mdyn_mit_range *range = mdyn_mit_find_range(NULL, 0, motor);
        if (iface == NULL) { fprintf(stderr, "gravcomp: --iface or --config is required (see --help)\n"); return 2; }
        if (range == NULL) { fprintf(stderr, "gravcomp: unknown motor '%s'\n", motor); return 2; }
        for (j = 0; j < n; ++j) {
            rc = mdyn_can_joint_config_default(&joints[j], MDYN_CAN_PROTO_MIT, (uint32_t)first_id + (uint32_t)j);
            if (rc != MDYN_OK) { fprintf(stderr, "gravcomp: joint %d: %s\n", j, mdyn_can_strerror(rc)); return 2; }
            joints[j].mit_range = *range;
            if (t_max > 0) {
                joints[j].mit_range.t_min = (mdyn_real)-t_max;
                joints[j].mit_range.t_max = (mdyn_real)t_max;
            }
            joints[j].torque_limit = joints[j].mit_range.t_max;
            joints[j].stale_after_us = (uint32_t)(stale_ms * 1000.0);
        }
        mdyn_socketcan_options_init(&opt, iface);
        filters[0].id = 0; /* every MIT reply arrives on master ID 0 */
        filters[0].mask = 0x7FFu;
        filters[0].flags = 0;
        opt.filters = filters;
        opt.n_filters = 1;
    }
    opt.rcvbuf_bytes = 1 << 20;
    rc = mdyn_socketcan_open(&can, &opt);
    if (rc != MDYN_OK) {
        fprintf(stderr, "gravcomp: cannot open %s: %s (%s)\n", opt.ifname, mdyn_can_strerror(rc),
                strerror(mdyn_socketcan_errno(&can)));
        return 1;
    }
    (void)mdyn_socketcan_transport(&can, &tr);
    if (config_path != NULL) {
        mdyn_busconfig_error err;
        for (j = 0; j < n; ++j) bcfg.joint[j].stale_after_us = (uint32_t)(stale_ms * 1000.0);
        rc = mdyn_busconfig_jointbus(&bcfg, &bus, &tr, &err);
        if (rc != MDYN_OK) fprintf(stderr, "gravcomp: %s\n", err.message);
    } else {
        rc = mdyn_jointbus_init(&bus, joints, n, &tr);
        if (rc != MDYN_OK) fprintf(stderr, "gravcomp: joint bus: %s\n", mdyn_can_strerror(rc));
    }
    if (rc != MDYN_OK) { mdyn_socketcan_close(&can); return 2; }
    gcfg.period_us = (uint32_t)period_us;
    gcfg.torque_slew = (mdyn_real)slew;
    gcfg.friction_gain = (mdyn_real)fgain;
    gcfg.safe_damping = (mdyn_real)damping;
    if (resume_ms >= 0) {
        gcfg.auto_resume = 1;
        gcfg.resume_after_us = (uint32_t)(resume_ms * 1000.0);
    }
    rc = mdyn_gravcomp_init(&gc, &model, &bus, &gcfg);
    if (rc != MDYN_OK) { fprintf(stderr, "gravcomp: controller: %s\n", mdyn_can_strerror(rc)); mdyn_socketcan_close(&can); return 2; }
    if (csv_path != NULL) {
        csv = fopen(csv_path, "w");
        if (csv == NULL) { fprintf(stderr, "gravcomp: %s: %s\n", csv_path, strerror(errno)); mdyn_socketcan_close(&can); return 1; }
        fprintf(csv, "t");
        for (j = 0; j < n; ++j) fprintf(csv, ",q%d", j);
        for (j = 0; j < n; ++j) fprintf(csv, ",tau%d", j);
        fprintf(csv, ",fault,age_max_us\n");
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    /* Warm-up of the compute path (see virtual_arm.c: emulated machines
     * translate code on first use). */
    {
        static mdyn_data scratch;
        mdyn_real q[MDYN_MAX_DOF] = {0}, g[MDYN_MAX_DOF];
        int k;
        for (k = 0; k < 2000; ++k) {
            q[k % n] = (mdyn_real)(0.001 * k);
            (void)mdyn_gravity(&model, &scratch, q, g);
        }
    }

    /* Switch on: enable the drives and wait for every joint's state before
     * the first torque command, so that compensation starts with G(q). */
    t0 = mdyn_socketcan_now_us();
    (void)mdyn_jointbus_enable(&bus, -1, t0);
    while (!stop_requested && mdyn_gravcomp_clear_fault(&gc, mdyn_socketcan_now_us()) != MDYN_OK) {
        (void)mdyn_jointbus_service(&bus, mdyn_socketcan_now_us());
        (void)mdyn_jointbus_poll(&bus, 2000, 256);
        if (mdyn_socketcan_now_us() - t0 > 5000000u) {
            fprintf(stderr, "gravcomp: the drives did not all answer within 5 s (stale joints 0x%x); "
                            "running in the safe state\n", (unsigned)mdyn_jointbus_stale_mask(&bus, mdyn_socketcan_now_us()));
            break;
        }
    }
    t0 = mdyn_socketcan_now_us();
    next_us = t0;
    next_status_us = t0 + 500000u;
    while (!stop_requested && (duration <= 0 || now_s(t0) < duration)) {
        uint64_t now;
        sleep_until(next_us);
        (void)mdyn_jointbus_poll(&bus, 0, 256);
        now = mdyn_socketcan_now_us();
        (void)mdyn_jointbus_service(&bus, now); /* resends and timeouts of the drives' sequences */
        if (payload.link >= 0 && !payload_done && now_s(t0) >= payload_at) {
            const mdyn_real com[3] = {(mdyn_real)payload.com[0], (mdyn_real)payload.com[1], (mdyn_real)payload.com[2]};
            const mdyn_real I0[6] = {0, 0, 0, 0, 0, 0};
            rc = mdyn_gravcomp_set_payload(&gc, payload.link, (mdyn_real)payload.mass, com, I0);
            if (rc != MDYN_OK) fprintf(stderr, "gravcomp: payload: %s\n", mdyn_strerror(rc));
            payload_done = 1;
        }
        if (no_comp) {
            mdyn_real zeros[MDYN_MAX_DOF] = {0};
            (void)mdyn_jointbus_send_torques(&bus, zeros);
            gc.stats.cycles++;
        } else {
            rc = mdyn_gravcomp_step(&gc, now);
            if (rc > 0 && (uint32_t)rc > max_fault) max_fault = (uint32_t)rc;
        }
        if (csv != NULL && (gc.stats.cycles % (rate > 999 ? 5u : 1u)) == 0u) {
            mdyn_real q[MDYN_MAX_DOF];
            (void)mdyn_jointbus_read(&bus, q, NULL, NULL);
            fprintf(csv, "%.6f", (double)(now - t0) * 1e-6);
            for (j = 0; j < n; ++j) fprintf(csv, ",%.6f", (double)q[j]);
            for (j = 0; j < n; ++j) fprintf(csv, ",%.4f", (double)gc.tau_last[j]);
            {
                uint64_t age = 0;
                for (j = 0; j < n; ++j) {
                    const uint64_t a = (bus.joint[j].last_feedback_us > 0 && now > bus.joint[j].last_feedback_us)
                                           ? now - bus.joint[j].last_feedback_us : 0;
                    if (a > age) age = a;
                }
                fprintf(csv, ",%u,%llu\n", gc.fault, (unsigned long long)age);
            }
        }
        if (status && now >= next_status_us) {
            printf("\rt %6.2f s  rate %6.0f Hz  latency %5u us  fault %-5s tau0 %7.3f  rx %u unknown %u bad %u",
                   (double)(now - t0) * 1e-6, (double)(gc.stats.cycles - cycles_at_status) * 2.0, gc.stats.latency_us,
                   gc.fault ? "SAFE" : "ok", (double)gc.tau_last[0], bus.counters.rx_decoded, bus.counters.unknown_id,
                   bus.counters.bad_length + bus.counters.bad_value + bus.counters.bad_flags);
            fflush(stdout);
            cycles_at_status = gc.stats.cycles;
            next_status_us += 500000u;
        }
        next_us += period_us;
        if (next_us + 10u * period_us < mdyn_socketcan_now_us()) next_us = mdyn_socketcan_now_us(); /* far behind: resync */
    }
    /* Safe command, then disable the drives (a few service rounds). */
    {
        mdyn_real zeros[MDYN_MAX_DOF] = {0};
        uint64_t t_end;
        (void)mdyn_jointbus_send_torques(&bus, zeros);
        (void)mdyn_jointbus_disable(&bus, -1, mdyn_socketcan_now_us());
        t_end = mdyn_socketcan_now_us() + 100000u;
        while (mdyn_socketcan_now_us() < t_end && mdyn_jointbus_service(&bus, mdyn_socketcan_now_us()) > 0)
            (void)mdyn_jointbus_poll(&bus, 2000, 64);
    }
    if (status) printf("\n");
    if (csv != NULL) fclose(csv);
    {
        const double elapsed = now_s(t0);
        const mdyn_jointbus_counters *c = &bus.counters;
        const unsigned anomalies = c->bad_length + c->bad_flags + c->bad_value + c->unknown_id + c->error_frames +
                                   c->rx_overruns + c->tx_failures;
        if (summary_kv) {
            printf("cycles=%u rate_hz=%.1f compute_max_us=%u latency_p50_us=%u latency_p99_us=%u latency_max_us=%u "
                   "safe_cycles=%u faults=%u resumes=%u missed_deadlines=%u rx=%u unknown_id=%u bad=%u "
                   "error_frames=%u tx_failures=%u anomalies=%u\n",
                   gc.stats.cycles, (double)gc.stats.cycles / elapsed, gc.stats.compute_max_us,
                   mdyn_gravcomp_latency_percentile(&gc.stats, 500), mdyn_gravcomp_latency_percentile(&gc.stats, 990),
                   gc.stats.latency_max_us, gc.stats.safe_cycles, gc.stats.faults, gc.stats.resumes,
                   gc.stats.missed_deadlines, c->rx_decoded, c->unknown_id, c->bad_length + c->bad_flags + c->bad_value,
                   c->error_frames, c->tx_failures, anomalies);
        } else {
            printf("gravcomp: %u cycles in %.2f s (%.0f Hz), compute max %u us, latency p50 %u us p99 %u us max %u us\n"
                   "          safe cycles %u, faults %u, resumes %u, missed deadlines %u; frames decoded %u,\n"
                   "          unknown ID %u, malformed %u, error frames %u, tx failures %u\n",
                   gc.stats.cycles, elapsed, (double)gc.stats.cycles / elapsed, gc.stats.compute_max_us,
                   mdyn_gravcomp_latency_percentile(&gc.stats, 500), mdyn_gravcomp_latency_percentile(&gc.stats, 990),
                   gc.stats.latency_max_us, gc.stats.safe_cycles, gc.stats.faults, gc.stats.resumes,
                   gc.stats.missed_deadlines, c->rx_decoded, c->unknown_id, c->bad_length + c->bad_flags + c->bad_value,
                   c->error_frames, c->tx_failures);
        }
    }
    mdyn_socketcan_close(&can);
    return 0;
}
