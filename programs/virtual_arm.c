/*
 * virtual_arm - a simulated robot arm on a CAN interface that behaves like
 * MIT-mode actuators: it answers every command frame as the firmware does,
 * applies kp/kd/feed-forward torque in motor mode, stops (zero torque) when
 * commands stop for the watchdog time, saturates torque, quantises its
 * encoders (the reply's 16/12-bit fields), and integrates the arm's forward
 * dynamics with joint friction at a fixed physics rate. It logs the joint
 * trajectories to CSV. See --help and README.md.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mdyn/mdyn.h"
#include "mdyn/mdyn_models.h"
#include "mdyn/mdyn_simarm.h"
#include "mdyn/mdyn_socketcan.h"
#include "mdyn/mdyn_host.h"

static volatile sig_atomic_t stop_requested = 0;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: virtual_arm --iface IFACE [options]\n"
            "Simulates an arm of MIT-mode actuators on a CAN interface (motor IDs\n"
            "FIRST_ID.., replies on MASTER_ID, original reply layout).\n"
            "  --iface IFACE         CAN interface (e.g. vcan0, can0)             [required]\n"
            "  --robot NAME          bundled model (default mit_arm3); --list-robots lists them\n"
            "  --model FILE          a model written by tools/urdf2mdyn --format text\n"
            "  --gravity GX,GY,GZ    gravity in the base frame (default the model's; a tilted mount)\n"
            "  --q0 A,B,...          initial joint angles, rad (default: all 0)\n"
            "  --motor NAME          MIT range table entry (default ak80-9)\n"
            "  --t-max NM            override the range's torque limit (+-NM)\n"
            "  --coulomb NM          Coulomb friction of every joint (default 0.2)\n"
            "  --viscous NMS         viscous friction of every joint (default 0.05)\n"
            "  --rate HZ             physics rate (default 2000)\n"

            "  --watchdog-ms MS      actuator watchdog (default 25)\n"
            "  --first-id ID         motor ID of joint 0 (default 1)\n"
            "  --master-id ID        reply ID (default 0)\n"
            "  --payload L:M[:X,Y,Z] a point mass M kg at (X,Y,Z) in link L's frame\n"
            "  --payload-at S        ... attached S seconds after the release (wall clock, default 0)\n"
            "  --silent J:T0:T1      joint J stops answering from T0 to T1 s after the release (wall clock)\n"
            "  --hold S              release the arm S s after the first command (default 0)\n"
            "  --duration S          stop after S seconds of simulated time (default: until SIGINT)\n"
            "  --wait S              give up if no command arrives within S seconds (default 30)\n"
            "  --csv FILE            log t, q, qd, tau at --csv-rate (default 200 Hz)\n"
            "  --csv-rate HZ\n"
            "  --quiet               no summary on exit\n"
            "  --help\n");
}

int main(int argc, char **argv)
{
    static mdyn_model plant;
    static mdyn_simarm sim;
    mdyn_simarm_config cfg;
    mdyn_socketcan can;
    mdyn_socketcan_options opt;
    mdyn_socketcan_filter filters[MDYN_MAX_DOF];
    mdyn_host_model_args margs;
    double gravity[3];
    int have_gravity = 0;
    const char *iface = NULL, *motor = "ak80-9", *csv_path = NULL;
    double q0[MDYN_MAX_DOF] = {0}, coulomb = 0.2, viscous = 0.05, rate = 2000.0, watchdog_ms = 25.0;
    double t_max = 0.0, duration = 0.0, wait_s = 30.0, csv_rate = 200.0, payload_at = 0.0;
    double silent_t0 = 0.0, silent_t1 = 0.0, hold_s = 0.0;
    int silent_joint = -1, nq0 = 0, quiet = 0, first_id = 1, master_id = 0, j, rc;
    mdyn_host_payload payload = {-1, 0.0, {0, 0, 0}};
    int payload_done = 0;
    uint64_t max_lag_us = 20000u, max_stall_us = 0, release_wall_us = 0;
    unsigned stalls = 0;
    FILE *csv = NULL;
    uint64_t start_us, next_csv_us = 0, csv_period_us;
    mdyn_real q0r[MDYN_MAX_DOF];
    const mdyn_mit_range *range;
    mdyn_mit_range custom;

    mdyn_host_model_args_init(&margs, "mit_arm3");
    for (j = 1; j < argc; ++j) {
        const char *a = argv[j];
        const char *v = (j + 1 < argc) ? argv[j + 1] : NULL;
        int used = mdyn_host_model_arg(&margs, a, v);
        if (used < 0) return 2;
        if (used > 0) { j += used - 1; continue; }
        if (!strcmp(a, "--help")) { usage(stdout); return 0; }
        if (!strcmp(a, "--quiet")) { quiet = 1; continue; }
        if (v == NULL) { fprintf(stderr, "virtual_arm: %s needs a value (see --help)\n", a); return 2; }
        ++j;
        if (!strcmp(a, "--iface")) iface = v;
        else if (!strcmp(a, "--gravity")) { if (mdyn_host_parse_list(v, gravity, 3, ',', a) != 3) { fprintf(stderr, "%s: --gravity wants GX,GY,GZ\n", "virtual_arm"); return 2; } have_gravity = 1; }
        else if (!strcmp(a, "--q0")) { nq0 = mdyn_host_parse_list(v, q0, MDYN_MAX_DOF, ',', "--q0"); if (nq0 < 0) return 2; }
        else if (!strcmp(a, "--motor")) motor = v;
        else if (!strcmp(a, "--t-max")) { if (mdyn_host_parse_double(v, &t_max, "--t-max") || t_max <= 0) return 2; }
        else if (!strcmp(a, "--coulomb")) { if (mdyn_host_parse_double(v, &coulomb, "--coulomb") || coulomb < 0) return 2; }
        else if (!strcmp(a, "--viscous")) { if (mdyn_host_parse_double(v, &viscous, "--viscous") || viscous < 0) return 2; }
        else if (!strcmp(a, "--rate")) { if (mdyn_host_parse_double(v, &rate, "--rate") || rate < 100 || rate > 100000) return 2; }
        else if (!strcmp(a, "--watchdog-ms")) { if (mdyn_host_parse_double(v, &watchdog_ms, "--watchdog-ms") || watchdog_ms <= 0) return 2; }
        else if (!strcmp(a, "--first-id")) { double d; if (mdyn_host_parse_double(v, &d, "--first-id") || d < 1 || d > 0x700) return 2; first_id = (int)d; }
        else if (!strcmp(a, "--master-id")) { double d; if (mdyn_host_parse_double(v, &d, "--master-id") || d < 0 || d > 0x7FF) return 2; master_id = (int)d; }
        else if (!strcmp(a, "--payload")) { if (mdyn_host_parse_payload(v, &payload, "--payload")) return 2; }
        else if (!strcmp(a, "--payload-at")) { if (mdyn_host_parse_double(v, &payload_at, "--payload-at") || payload_at < 0) return 2; }
        else if (!strcmp(a, "--silent")) {
            double t[3];
            if (mdyn_host_parse_list(v, t, 3, ':', "--silent") != 3 || t[0] < 0 || t[1] < 0 || t[2] < t[1]) {
                fprintf(stderr, "virtual_arm: --silent wants J:T0:T1 with T0 <= T1\n");
                return 2;
            }
            silent_joint = (int)t[0]; silent_t0 = t[1]; silent_t1 = t[2];
        }
        else if (!strcmp(a, "--duration")) { if (mdyn_host_parse_double(v, &duration, "--duration") || duration <= 0) return 2; }
        else if (!strcmp(a, "--wait")) { if (mdyn_host_parse_double(v, &wait_s, "--wait") || wait_s <= 0) return 2; }
        else if (!strcmp(a, "--csv")) csv_path = v;
        else if (!strcmp(a, "--hold")) { if (mdyn_host_parse_double(v, &hold_s, "--hold") || hold_s < 0 || hold_s > 60) return 2; }

        else if (!strcmp(a, "--csv-rate")) { if (mdyn_host_parse_double(v, &csv_rate, "--csv-rate") || csv_rate <= 0) return 2; }
        else { fprintf(stderr, "virtual_arm: unknown option %s (see --help)\n", a); return 2; }
    }
    if (margs.list_only) return mdyn_host_list_robots(stdout);
    if (iface == NULL) { fprintf(stderr, "virtual_arm: --iface is required (see --help)\n"); return 2; }
    if (mdyn_host_load_model(&margs, &plant, "virtual_arm") != 0) return 2;
    if (have_gravity) {
        const mdyn_real g[3] = {(mdyn_real)gravity[0], (mdyn_real)gravity[1], (mdyn_real)gravity[2]};
        (void)mdyn_model_set_gravity(&plant, g);
    }
    if (silent_joint >= plant.n) { fprintf(stderr, "virtual_arm: --silent joint %d: the arm has %d joints\n", silent_joint, plant.n); return 2; }
    if (payload.link >= plant.n) { fprintf(stderr, "virtual_arm: --payload link %d: the arm has %d joints\n", payload.link, plant.n); return 2; }
    if (nq0 != 0 && nq0 != plant.n) { fprintf(stderr, "virtual_arm: --q0 has %d values, the arm has %d joints\n", nq0, plant.n); return 2; }
    for (j = 0; j < plant.n; ++j) q0r[j] = (mdyn_real)q0[j];
    range = mdyn_mit_find_range(NULL, 0, motor);
    if (range == NULL) { fprintf(stderr, "virtual_arm: unknown motor '%s'\n", motor); return 2; }
    custom = *range;
    if (t_max > 0) { custom.t_min = (mdyn_real)-t_max; custom.t_max = (mdyn_real)t_max; }
    mdyn_simarm_config_default(&cfg, &custom);
    cfg.first_motor_id = (uint16_t)first_id;
    cfg.master_id = (uint16_t)master_id;
    cfg.watchdog_us = (uint32_t)(watchdog_ms * 1000.0);
    cfg.physics_dt_us = (uint32_t)(1e6 / rate + 0.5);
    cfg.coulomb = (mdyn_real)coulomb;
    cfg.hold_us = (uint32_t)(hold_s * 1e6);
    cfg.viscous = (mdyn_real)viscous;
    rc = mdyn_simarm_init(&sim, &plant, &cfg, q0r);
    if (rc != MDYN_OK) { fprintf(stderr, "virtual_arm: %s\n", mdyn_can_strerror(rc)); return 2; }

    /* Warm-up: run the simulation's code paths once on a scratch copy, so
     * that an emulated machine (qemu tcg translates code on first use) does
     * not stall for hundreds of ms on the first real commands. */
    {
        static mdyn_simarm scratch;
        mdyn_can_frame fr, rep;
        mdyn_mit_command c = {0, 0, 0, 0, 0};
        uint64_t t = 1000000u;
        int k;
        if (mdyn_simarm_init(&scratch, &plant, &cfg, q0r) == MDYN_OK) {
            for (k = 0; k < 400; ++k) {
                for (j = 0; j < plant.n; ++j) {
                    if (mdyn_mit_encode_command(&cfg.range, (uint32_t)(first_id + j), &c, &fr, NULL) == MDYN_OK)
                        (void)mdyn_simarm_handle_frame(&scratch, &fr, t, &rep);
                }
                t += cfg.physics_dt_us;
                (void)mdyn_simarm_advance(&scratch, t);
            }
        }
    }
    mdyn_socketcan_options_init(&opt, iface);
    for (j = 0; j < plant.n; ++j) {
        filters[j].id = (uint32_t)(first_id + j);
        filters[j].mask = 0x7FFu;
        filters[j].flags = 0;
    }
    opt.filters = filters;
    opt.n_filters = (size_t)plant.n;
    opt.rcvbuf_bytes = 1 << 20;
    rc = mdyn_socketcan_open(&can, &opt);
    if (rc != MDYN_OK) {
        fprintf(stderr, "virtual_arm: cannot open %s: %s (%s)\n", iface, mdyn_can_strerror(rc),
                strerror(mdyn_socketcan_errno(&can)));
        return 1;
    }
    if (csv_path != NULL) {
        csv = fopen(csv_path, "w");
        if (csv == NULL) { fprintf(stderr, "virtual_arm: %s: %s\n", csv_path, strerror(errno)); mdyn_socketcan_close(&can); return 1; }
        fprintf(csv, "t");
        for (j = 0; j < plant.n; ++j) fprintf(csv, ",q%d", j);
        for (j = 0; j < plant.n; ++j) fprintf(csv, ",qd%d", j);
        for (j = 0; j < plant.n; ++j) fprintf(csv, ",tau%d", j);
        fprintf(csv, "\n");
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    csv_period_us = (uint64_t)(1e6 / csv_rate);
    start_us = mdyn_socketcan_now_us();

    while (!stop_requested) {
        mdyn_can_frame f, reply;
        const uint64_t now = mdyn_socketcan_now_us();
        if (!sim.running && (now - start_us) > (uint64_t)(wait_s * 1e6)) {
            fprintf(stderr, "virtual_arm: no command within %.1f s; stopping\n", wait_s);
            break;
        }
        /* Wait for traffic until the next physics step is due, then take
         * every frame already queued: one frame per loop pass cannot keep
         * up with a controller commanding many joints at 1 kHz. */
        /* A simulator that was not scheduled for a while (a loaded host, an
         * emulated machine) must not integrate that gap with stale commands,
         * which real actuators would never see: time stands still for the
         * arm instead, and the stall is counted. */
        if (sim.running && now > sim.t_us + max_lag_us) {
            const uint64_t lag = now - sim.t_us - cfg.physics_dt_us;
            sim.t_us += lag;
            sim.start_us += lag;
            for (j = 0; j < plant.n; ++j) sim.cmd_us[j] += lag;
            stalls++;
            if (lag > max_stall_us) max_stall_us = lag;
        }
        {
            const uint64_t due = sim.running ? sim.t_us + cfg.physics_dt_us : now + cfg.physics_dt_us;
            uint32_t wait = (due > now) ? (uint32_t)(due - now) : 0u;
            int budget = 256;
            while (budget-- > 0 && (rc = mdyn_socketcan_receive(&can, &f, wait)) == 1) {
                uint64_t t_rx = f.timestamp_us ? f.timestamp_us : mdyn_socketcan_now_us();
                if (sim.running && t_rx < sim.t_us) t_rx = sim.t_us; /* queued during a stall */
                (void)mdyn_simarm_advance(&sim, t_rx);
                if (mdyn_simarm_handle_frame(&sim, &f, t_rx, &reply) == 1) (void)mdyn_socketcan_send(&can, &reply);
                wait = 0;
            }
        }
        rc = mdyn_simarm_advance(&sim, mdyn_socketcan_now_us());
        if (rc != MDYN_OK) { fprintf(stderr, "virtual_arm: simulation failed: %s\n", mdyn_strerror(rc)); break; }
        if (!sim.running) continue;
        if (release_wall_us == 0) release_wall_us = sim.start_us; /* before any stall shifts it */
        if (mdyn_socketcan_now_us() < release_wall_us) continue; /* not released yet */
        {
            const double t = (double)(sim.t_us - sim.start_us) * 1e-6;
            /* Events follow the wall clock (as the controller's do); the
             * arm's own clock t stands still while the simulator stalls. */
            const double tw = (double)(mdyn_socketcan_now_us() - release_wall_us) * 1e-6;
            if (silent_joint >= 0) sim.silent[silent_joint] = (uint8_t)(tw >= silent_t0 && tw < silent_t1);
            if (payload.link >= 0 && !payload_done && tw >= payload_at) {
                const mdyn_real com[3] = {(mdyn_real)payload.com[0], (mdyn_real)payload.com[1], (mdyn_real)payload.com[2]};
                const mdyn_real I0[6] = {0, 0, 0, 0, 0, 0};
                rc = mdyn_model_set_payload(&plant, payload.link, (mdyn_real)payload.mass, com, I0);
                if (rc != MDYN_OK) { fprintf(stderr, "virtual_arm: payload: %s\n", mdyn_strerror(rc)); break; }
                payload_done = 1;
            }
            if (csv != NULL && sim.t_us >= next_csv_us) {
                fprintf(csv, "%.6f", t);
                for (j = 0; j < plant.n; ++j) fprintf(csv, ",%.6f", (double)sim.q[j]);
                for (j = 0; j < plant.n; ++j) fprintf(csv, ",%.6f", (double)sim.qd[j]);
                for (j = 0; j < plant.n; ++j) fprintf(csv, ",%.4f", (double)sim.tau[j]);
                fprintf(csv, "\n");
                next_csv_us = sim.t_us + csv_period_us;
            }
            if (duration > 0 && t >= duration) break;
        }
    }
    if (csv != NULL) fclose(csv);
    if (!quiet) {
        const mdyn_socketcan_stats *st = mdyn_socketcan_get_stats(&can);
        printf("virtual_arm: %u commands, %u replies, %u special, %u ignored, %u watchdog trips, %u steps, "
               "%u simulator stalls (longest %.1f ms); rx %llu, tx %llu, tx full %llu, dropped %llu\n",
               sim.stats.commands, sim.stats.replies, sim.stats.specials, sim.stats.ignored, sim.stats.watchdog_trips,
               sim.stats.steps, stalls, (double)max_stall_us * 1e-3, (unsigned long long)st->rx_frames, (unsigned long long)st->tx_frames,
               (unsigned long long)st->tx_full, (unsigned long long)st->rx_dropped);
    }
    mdyn_socketcan_close(&can);
    return 0;
}
