/*
 * virtual_arm - a simulated robot arm on a CAN interface whose drives speak
 * one of the joint bus's protocols (--protocol: MIT original, Damiao (classic
 * or CAN FD, with its register protocol), CiA 402, ODrive CANSimple,
 * Robstride / CyberGear, MyActuator RMD-X V3; the drive side is
 * programs/vdrive.c, one table
 * entry per protocol): they answer as the drives do, apply their torque
 * only when enabled, stop (zero torque) when commands stop for the watchdog
 * time, saturate torque, quantise their encoders, and the arm's forward
 * dynamics is integrated with joint friction at a fixed physics rate. Faults
 * of real hardware are scripted by options (power, e-stop, reply IDs, a
 * duplicate motor, encoder jumps, temperatures, drive faults, a wrong torque
 * constant). It logs the joint trajectories to CSV and the events to
 * --events. See --help and README.md.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mdyn/mdyn.h"
#include "mdyn/mdyn_models.h"
#include "mdyn/mdyn_simarm.h"
#include "mdyn/mdyn_socketcan.h"
#include "mdyn/mdyn_options.h"
#include "mdyn/mdyn_truearm.h"
#include "mdyn/mdyn_vdrive.h"

#define PROG "virtual_arm"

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
            "Simulates an arm of CAN actuators (motor or node IDs FIRST_ID..) on a CAN interface.\n"
            "  --iface IFACE         CAN interface (e.g. vcan0, can0)             [required]\n"
            "  --iface IF:J0-J1,...  several interfaces: joints J0..J1 on IF, and so on (e.g.\n"
            "                        vcan0:0-3,vcan1:4-6: every joint once, in order); joint j keeps\n"
            "                        motor ID FIRST_ID + j; protocols mit and mit-damiao only\n"
            "  --protocol NAME       the drives' protocol: mit (original reply layout, on MASTER_ID),\n"
            "                        mit-damiao (replies on MASTER_ID + joint, default 0x11 + joint),\n"
            "                        cia402 (nodes FIRST_ID.., default PDO mapping), odrive (CANSimple\n"
            "                        nodes FIRST_ID..), robstride (29-bit IDs, motors FIRST_ID.., feedback\n"
            "                        to host ID MASTER_ID, default 0), myactuator (requests 0x140 + ID,\n"
            "                        replies 0x240 + ID) (default mit)\n"
            "  --fd                  mit-damiao: the drives take CAN FD frames too (with or without bit-rate\n"
            "                        switch) and answer each in its kind; the interface must be FD-capable\n"
            "                        (vcan: ip link set vcan0 mtu 72)\n"
            "  --robot NAME          bundled model (default mit_arm3); --list-robots lists them\n"
            "  --model FILE          a model written by tools/urdf2mdyn --format text\n"
            "  --gravity GX,GY,GZ    gravity in the base frame, each -1000..1000 m/s^2 (default the model's)\n"
            "  --q0 A,B,...          initial joint angles, each -1000..1000 rad (default: all 0)\n"
            "  --motor NAME          range table entry: MIT / Damiao (default ak80-9), robstride (cybergear,\n"
            "                        rs00..rs06; default cybergear)\n"
            "  --t-max NM            override the range's torque limit (+-NM), above 0 and at most 1000\n"
            "  --coulomb NM          Coulomb friction of every joint, 0..1000 (default 0.2)\n"
            "  --viscous NMS         viscous friction of every joint, 0..1000 (default 0.05)\n"
            "  --rate HZ             physics rate, 100..100000 (default 2000)\n");
    fprintf(out,
            "  --watchdog-ms MS      actuator watchdog, above 0 and at most 10000 (default 25): MIT, Damiao,\n"
            "                        CiA 402 zero torque, ODrive axis error WATCHDOG_TIMER_EXPIRED\n"
            "                        and idle\n"
            "  --first-id ID         motor / node ID of joint 0, 1..1792 (default 1)\n"
            "  --master-id ID        reply ID (mit, default 0), joint 0's (mit-damiao, default 0x11), host ID\n"
            "                        (robstride, 0..255, default 0)\n"
            "  --heartbeat-ms MS     cia402 and odrive heartbeat period, 1..10000 (default 100)\n"
            "  --feedback-ms MS      odrive encoder estimates period, 1..10000 (default 10)\n"
            "  --tpdo-ms MS          cia402: TPDOs also every MS ms (event timer), 1..10000 (default:\n"
            "                        after each SYNC only)\n"
            "  --encoder-counts N    cia402 increments per turn, 1..2^30 (default 65536)\n"
            "  --rated-torque NM     cia402 rated torque (1000 per mille); myactuator torque constant, Nm per A;\n"
            "                        0.001..1000 (default 1)\n"
            "  --payload L:M[:X,Y,Z] a point mass M kg at (X,Y,Z) in link L's frame\n"
            "  --payload-at S        ... attached S (0..1e6) seconds after the release (wall clock, default 0)\n"
            "  --silent J:T0:T1      joint J stops answering from T0 to T1 s after the release (wall clock)\n"
            "  --hold S              release the arm S s after the first command, 0..60 (default 0)\n"
            "  --push-force FX,FY,FZ a hand pushes with this force (base frame, N) ...\n"
            "  --push-window T0:T1   ... from T0 to T1 s after the release (wall clock) ...\n"
            "  --push-link L         ... on link L (default the last) ...\n"
            "  --push-point X,Y,Z    ... at this point of its frame, m (default 0,0,0)\n"
            "  --mass-scale S        the true arm's link masses and inertias are S times the model's,\n"
            "                        0.1..10 (a controller with the unscaled model is S-1 wrong)\n"
            "  --link-mass-scale L:S link L's mass and inertia are S (0.1..10) times the model's (times\n"
            "                        --mass-scale); L a link 0..n-1, a list (1,3) or 'all'; repeatable\n"
            "  --com-shift L:DX,DY,DZ  link L's centre of mass is moved by (DX,DY,DZ), each -1..1 m, in\n"
            "                        its frame (its inertia about the centre of mass kept); L as above;\n"
            "                        repeatable. The true arm's changes are printed at the start\n"
            "  --duration S          stop after S seconds of simulated time, above 0 (default: until SIGINT)\n"
            "  --linger S            after --duration, keep answering for S s (0..3600) or until SIGINT (no more\n"
            "                        CSV rows), so a controller can be stopped before the arm goes\n"
            "  --wait S              give up if no command arrives within S seconds, above 0 (default 30)\n");
    /* Two strings: C99 compilers need to support only 4095 characters in one. */
    fprintf(out,
            "Faults of real hardware (one of each; J a joint 0..n-1; T wall-clock seconds after the release;\n"
            "each logged to --events under the name in brackets):\n"
            "  --power-on S          every drive is unpowered (silent) until S s after the start, then\n"
            "                        answers not enabled, 0..3600 (event power_on)\n"
            "  --estop T0:T1         every drive loses power from T0 to T1 s after the release (silent,\n"
            "                        no torque: the arm falls), then answers not enabled, 0..1e6\n"
            "                        (estop_start, estop_end)\n"
            "  --reply-id J:ID       joint J answers on reply ID ID (mit, mit-damiao: 0..0x7FF), to host ID\n"
            "                        (robstride: 0..255) or as node ID (cia402: 1..127, odrive: 0..63,\n"
            "                        myactuator: 1..32) (reply_id)\n"
            "  --duplicate J         a second motor answers on joint J's ID with its own state (at rest\n"
            "                        at J's --q0): two replies per command (duplicate)\n"
            "  --encoder-jump J:T:RAD  joint J's reported position jumps by RAD (-100..100) at T s\n"
            "                        (encoder_jump)\n"
            "  --temperature J:T:C   joint J reports C degrees (0..255; myactuator 0..127) from T s on, where\n"
            "                        the protocol reports temperatures (mit-damiao, robstride, myactuator)\n"
            "                        (temperature)\n"
            "  --drive-fault J:T     joint J's drive faults at T s: no torque until the fault is cleared\n"
            "                        (mit: FC; mit-damiao: FB; cia402: fault reset; odrive: Clear_Errors;\n"
            "                        robstride: stop with clear; myactuator: shutdown 0x80) and the drive\n"
            "                        enabled again (drive_fault, drive_fault_cleared)\n"
            "  --damiao-range J:PMAX:VMAX:TMAX  mit-damiao: joint J's drive is configured with other\n"
            "                        ranges (registers PMAX, VMAX, TMAX, each above 0 and at most 1e4) and maps\n"
            "                        its frames over them (damiao_range)\n"
            "  --torque-scale J:S    joint J's real torque is S (0..100) times what it is commanded and\n"
            "                        reports (torque_scale)\n"
            "  --csv FILE            log t, q, qd, tau at --csv-rate (default 200 Hz)\n"
            "  --csv-rate HZ         above 0 and at most 100000\n"
            "  --events FILE         log the scripted events as they happen (release, payload,\n"
            "                        silence, push, the faults above), each drive's enable changes\n"
            "                        (drive_enabled, drive_disabled) and simulator stalls;\n"
            "                        CLOCK_MONOTONIC microseconds\n"
            "  --silent-bus B:T0:T1  every joint of interface B (0-based, in --iface order) stops\n"
            "                        answering from T0 to T1 s after the release (a bus gone quiet)\n"
            "  --quiet               no summary on exit\n"
            "  --rt-priority N       run SCHED_FIFO at priority N (1..99) with memory locked; fails\n"
            "                        if not permitted (root, CAP_SYS_NICE or an rtprio limit)\n"
            "  --help\n");
}

/* What the command line asked for. */
typedef struct options {
    const char *iface, *motor, *csv_path, *events_path, *robot, *model_file;
    double gravity[3], q0[MDYN_MAX_DOF], silent[3], push_force[3], push_window[2], push_point[3], silent_bus[3];
    int have_silent_bus;
    double coulomb, viscous, rate, watchdog_ms, t_max, duration, wait_s, csv_rate, payload_at, hold_s, mass_scale;
    double push_link, linger_s;
    int have_push_force, have_push_window, n_push_point, have_push_link;
    double first_id, master_id;
    mdyn_options_payload payload;
    int have_gravity, n_q0, have_silent, have_t_max, quiet, list_robots, have_robot;
    double rt_priority;
    int have_rt;
    const char *protocol;
    double heartbeat_ms, feedback_ms, tpdo_ms, encoder_counts, rated_torque, power_on;
    double estop[2], reply_id[2], duplicate, encoder_jump[3], temperature[3], drive_fault[2], torque_scale[2];
    int have_master_id, have_power_on, have_estop, have_reply_id, have_duplicate, have_encoder_jump;
    int have_temperature, have_drive_fault, have_torque_scale;
    const char *link_mass_scale[2 * MDYN_MAX_DOF], *com_shift[2 * MDYN_MAX_DOF];
    int n_link_mass_scale, n_com_shift;
    double damiao_range[4];
    int have_damiao_range, fd;
} options;

#define MAX_IFACES 4

/* Everything the run owns: static, as in firmware. */
typedef struct app {
    mdyn_model plant;
    mdyn_simarm sim;
    mdyn_simarm_config cfg;
    /* the interfaces: can[b] serves joints if_first[b] .. if_first[b] + if_count[b] - 1 */
    int n_if;
    int n_open;
    mdyn_socketcan can[MAX_IFACES];
    char ifname[MAX_IFACES][MDYN_SOCKETCAN_IFNAMSIZ];
    int if_first[MAX_IFACES];
    int if_count[MAX_IFACES];
    int if_of_joint[MDYN_MAX_DOF];
    int rx_if; /* the interface of the frame being handled */
    int silent_bus_now;
    FILE *csv;
    FILE *events;
    uint64_t release_wall_us; /* wall-clock time of the release, 0 before */
    uint64_t next_csv_us;
    uint32_t stalls_logged;
    uint64_t linger_until_us; /* after --duration: answer until then, 0 before */
    int payload_done;
    int silent_now, push_now, push_done;
    mdyn_vdrive drives;
    uint64_t start_wall_us; /* the program's start */
    int powered_on, estop_now, estop_done, jump_done, temp_done, fault_done, release_logged;
    uint8_t was_enabled[MDYN_MAX_DOF];
    uint8_t was_fault[MDYN_MAX_DOF];
} app;

static app the_app;

static int parse_options(int argc, char **argv, options *o)
{
    const mdyn_option table[] = {
        {"--iface", MDYN_OPTION_STRING, &o->iface, 0, 0, 0, 0, 0, NULL},
        {"--robot", MDYN_OPTION_STRING, &o->robot, 0, 0, 0, 0, 0, &o->have_robot},
        {"--model", MDYN_OPTION_STRING, &o->model_file, 0, 0, 0, 0, 0, NULL},
        {"--list-robots", MDYN_OPTION_FLAG, &o->list_robots, 0, 0, 0, 0, 0, NULL},
        {"--gravity", MDYN_OPTION_LIST, o->gravity, -1000.0, 1000.0, MDYN_OPTION_EXACT, 3, ',', &o->have_gravity},
        {"--q0", MDYN_OPTION_LIST, o->q0, -1000.0, 1000.0, 0, MDYN_MAX_DOF, ',', &o->n_q0},
        {"--motor", MDYN_OPTION_STRING, &o->motor, 0, 0, 0, 0, 0, NULL},
        {"--t-max", MDYN_OPTION_NUMBER, &o->t_max, 0.0, 1000.0, MDYN_OPTION_ABOVE_MIN, 0, 0, &o->have_t_max},
        {"--coulomb", MDYN_OPTION_NUMBER, &o->coulomb, 0.0, 1000.0, 0, 0, 0, NULL},
        {"--viscous", MDYN_OPTION_NUMBER, &o->viscous, 0.0, 1000.0, 0, 0, 0, NULL},
        {"--rate", MDYN_OPTION_NUMBER, &o->rate, 100.0, 100000.0, 0, 0, 0, NULL},
        {"--watchdog-ms", MDYN_OPTION_NUMBER, &o->watchdog_ms, 0.0, 10000.0, MDYN_OPTION_ABOVE_MIN, 0, 0, NULL},
        {"--first-id", MDYN_OPTION_NUMBER, &o->first_id, 1.0, 1792.0, MDYN_OPTION_INTEGER, 0, 0, NULL},
        {"--master-id", MDYN_OPTION_NUMBER, &o->master_id, 0.0, 2047.0, MDYN_OPTION_INTEGER, 0, 0, &o->have_master_id},
        {"--protocol", MDYN_OPTION_STRING, &o->protocol, 0, 0, 0, 0, 0, NULL},
        {"--heartbeat-ms", MDYN_OPTION_NUMBER, &o->heartbeat_ms, 1.0, 10000.0, 0, 0, 0, NULL},
        {"--feedback-ms", MDYN_OPTION_NUMBER, &o->feedback_ms, 1.0, 10000.0, 0, 0, 0, NULL},
        {"--tpdo-ms", MDYN_OPTION_NUMBER, &o->tpdo_ms, 1.0, 10000.0, 0, 0, 0, NULL},
        {"--encoder-counts", MDYN_OPTION_NUMBER, &o->encoder_counts, 1.0, 1073741824.0, MDYN_OPTION_INTEGER, 0, 0, NULL},
        {"--rated-torque", MDYN_OPTION_NUMBER, &o->rated_torque, 0.001, 1000.0, 0, 0, 0, NULL},
        {"--power-on", MDYN_OPTION_NUMBER, &o->power_on, 0.0, 3600.0, 0, 0, 0, &o->have_power_on},
        {"--estop", MDYN_OPTION_LIST, o->estop, 0.0, 1e6, MDYN_OPTION_EXACT, 2, ':', &o->have_estop},
        {"--reply-id", MDYN_OPTION_LIST, o->reply_id, 0.0, 2047.0, MDYN_OPTION_EXACT, 2, ':', &o->have_reply_id},
        {"--duplicate", MDYN_OPTION_NUMBER, &o->duplicate, 0.0, (double)(MDYN_MAX_DOF - 1), MDYN_OPTION_INTEGER, 0, 0,
         &o->have_duplicate},
        {"--encoder-jump", MDYN_OPTION_LIST, o->encoder_jump, -1e6, 1e6, MDYN_OPTION_EXACT, 3, ':', &o->have_encoder_jump},
        {"--temperature", MDYN_OPTION_LIST, o->temperature, 0.0, 1e6, MDYN_OPTION_EXACT, 3, ':', &o->have_temperature},
        {"--drive-fault", MDYN_OPTION_LIST, o->drive_fault, 0.0, 1e6, MDYN_OPTION_EXACT, 2, ':', &o->have_drive_fault},
        {"--torque-scale", MDYN_OPTION_LIST, o->torque_scale, 0.0, 1e6, MDYN_OPTION_EXACT, 2, ':', &o->have_torque_scale},
        {"--payload", MDYN_OPTION_PAYLOAD, &o->payload, 0, 0, 0, 0, 0, NULL},
        {"--payload-at", MDYN_OPTION_NUMBER, &o->payload_at, 0.0, 1e6, 0, 0, 0, NULL},
        {"--silent", MDYN_OPTION_LIST, o->silent, 0.0, 1e6, MDYN_OPTION_EXACT, 3, ':', &o->have_silent},
        {"--silent-bus", MDYN_OPTION_LIST, o->silent_bus, 0.0, 1e6, MDYN_OPTION_EXACT, 3, ':', &o->have_silent_bus},
        {"--hold", MDYN_OPTION_NUMBER, &o->hold_s, 0.0, 60.0, 0, 0, 0, NULL},
        {"--push-force", MDYN_OPTION_LIST, o->push_force, -1000.0, 1000.0, MDYN_OPTION_EXACT, 3, ',',
         &o->have_push_force},
        {"--push-window", MDYN_OPTION_LIST, o->push_window, 0.0, 1e6, MDYN_OPTION_EXACT, 2, ':', &o->have_push_window},
        {"--push-link", MDYN_OPTION_NUMBER, &o->push_link, 0.0, (double)(MDYN_MAX_DOF - 1), MDYN_OPTION_INTEGER, 0, 0,
         &o->have_push_link},
        {"--push-point", MDYN_OPTION_LIST, o->push_point, -10.0, 10.0, MDYN_OPTION_EXACT, 3, ',', &o->n_push_point},
        {"--mass-scale", MDYN_OPTION_NUMBER, &o->mass_scale, MDYN_TRUEARM_SCALE_MIN, MDYN_TRUEARM_SCALE_MAX, 0, 0, 0,
         NULL},
        {"--link-mass-scale", MDYN_OPTION_STRINGS, o->link_mass_scale, 0, 0, 0, 2 * MDYN_MAX_DOF, 0,
         &o->n_link_mass_scale},
        {"--com-shift", MDYN_OPTION_STRINGS, o->com_shift, 0, 0, 0, 2 * MDYN_MAX_DOF, 0, &o->n_com_shift},
        {"--duration", MDYN_OPTION_NUMBER, &o->duration, 0.0, 1e9, MDYN_OPTION_ABOVE_MIN, 0, 0, NULL},
        {"--linger", MDYN_OPTION_NUMBER, &o->linger_s, 0.0, 3600.0, 0, 0, 0, NULL},
        {"--wait", MDYN_OPTION_NUMBER, &o->wait_s, 0.0, 1e6, MDYN_OPTION_ABOVE_MIN, 0, 0, NULL},
        {"--csv", MDYN_OPTION_STRING, &o->csv_path, 0, 0, 0, 0, 0, NULL},
        {"--rt-priority", MDYN_OPTION_NUMBER, &o->rt_priority, 1.0, 99.0, MDYN_OPTION_INTEGER, 0, 0, &o->have_rt},
        {"--events", MDYN_OPTION_STRING, &o->events_path, 0, 0, 0, 0, 0, NULL},
        {"--csv-rate", MDYN_OPTION_NUMBER, &o->csv_rate, 0.0, 100000.0, MDYN_OPTION_ABOVE_MIN, 0, 0, NULL},
        {"--quiet", MDYN_OPTION_FLAG, &o->quiet, 0, 0, 0, 0, 0, NULL},
        {"--fd", MDYN_OPTION_FLAG, &o->fd, 0, 0, 0, 0, 0, NULL},
        {"--damiao-range", MDYN_OPTION_LIST, o->damiao_range, 0.0, 1e4, MDYN_OPTION_EXACT, 4, ':',
         &o->have_damiao_range},
    };
    memset(o, 0, sizeof *o);
    o->motor = NULL; /* the protocol's default */
    o->robot = "mit_arm3";
    o->coulomb = 0.2;
    o->viscous = 0.05;
    o->rate = 2000.0;
    o->watchdog_ms = 25.0;
    o->wait_s = 30.0;
    o->csv_rate = 200.0;
    o->mass_scale = 1.0;
    o->first_id = 1.0;
    o->payload.link = -1;
    o->protocol = "mit";
    o->heartbeat_ms = 100.0;
    o->feedback_ms = 10.0;
    o->encoder_counts = 65536.0;
    o->rated_torque = 1.0;
    return mdyn_options_parse(PROG, table, (int)(sizeof table / sizeof table[0]), argc, argv);
}

static uint64_t now_us(void) { return mdyn_socketcan_now_us(); }

/* The drives' frames go out on the interface of the drive's bus (or, for
 * a frame of no known drive, the one the frame being answered came on). */
static int send_frame(void *ctx, const mdyn_can_frame *f)
{
    app *a = (app *)ctx;
    const int j = a->drives.tx_joint;
    const int b = ((j >= 0) && (j < a->plant.n)) ? a->if_of_joint[j] : a->rx_if;
    return (mdyn_socketcan_send(&a->can[b], f) == MDYN_OK) ? 0 : -1;
}

/* One IF:J0-J1 of --iface at p (up to ',' or the end): interface b, which
 * must start at joint *next; -1 with a message when wrong. */
static int parse_iface_item(app *a, const char *spec, const char **p, int *next)
{
    const char *colon = strchr(*p, ':');
    const char *end = strchr(*p, ',');
    int j0 = 0;
    int j1 = -1;
    int used = 0;
    if (end == NULL) end = *p + strlen(*p);
    if ((colon == NULL) || (colon > end) || (colon == *p) || ((size_t)(colon - *p) >= MDYN_SOCKETCAN_IFNAMSIZ) ||
        (sscanf(colon + 1, "%d-%d%n", &j0, &j1, &used) != 2) || (colon + 1 + used != end)) {
        fprintf(stderr, PROG ": --iface %s: expected IF:J0-J1[,IF:J0-J1...] (e.g. vcan0:0-3,vcan1:4-6)\n", spec);
        return -1;
    }
    if (a->n_if >= MAX_IFACES) {
        fprintf(stderr, PROG ": --iface %s: at most %d interfaces\n", spec, MAX_IFACES);
        return -1;
    }
    if (j1 >= a->plant.n) {
        fprintf(stderr, PROG ": --iface %s: '%.*s': the arm has joints 0..%d\n", spec, (int)(end - *p), *p,
                a->plant.n - 1);
        return -1;
    }
    if ((j0 != *next) || (j1 < j0)) {
        fprintf(stderr, PROG ": --iface %s: '%.*s': the joints 0..%d go in order, each once (this one should start "
                        "at %d)\n", spec, (int)(end - *p), *p, a->plant.n - 1, *next);
        return -1;
    }
    snprintf(a->ifname[a->n_if], sizeof a->ifname[a->n_if], "%.*s", (int)(colon - *p), *p);
    a->if_first[a->n_if] = j0;
    a->if_count[a->n_if] = j1 - j0 + 1;
    a->n_if++;
    *next = j1 + 1;
    *p = (*end == ',') ? end + 1 : end;
    return 0;
}

/* --iface: one interface for every joint, or IF:J0-J1,... (each joint once,
 * in order). Fills the interface table; -1 with a message when wrong. */
static int parse_ifaces(app *a, const char *spec)
{
    int b;
    a->n_if = 0;
    if (strchr(spec, ':') == NULL) {
        if (strlen(spec) >= MDYN_SOCKETCAN_IFNAMSIZ) {
            fprintf(stderr, PROG ": --iface %s: an interface name has at most 15 characters\n", spec);
            return -1;
        }
        snprintf(a->ifname[0], sizeof a->ifname[0], "%s", spec);
        a->if_first[0] = 0;
        a->if_count[0] = a->plant.n;
        a->n_if = 1;
    } else {
        const char *p = spec;
        int next = 0;
        while (*p != '\0') {
            if (parse_iface_item(a, spec, &p, &next) != 0) return -1;
        }
        if (next != a->plant.n) {
            fprintf(stderr, PROG ": --iface %s: joints %d..%d are on no interface\n", spec, next, a->plant.n - 1);
            return -1;
        }
    }
    for (b = 0; b < a->n_if; ++b) {
        int k;
        for (k = 0; k < a->if_count[b]; ++k) a->if_of_joint[a->if_first[b] + k] = b;
        for (k = 0; k < b; ++k) {
            if (strcmp(a->ifname[k], a->ifname[b]) == 0) {
                fprintf(stderr, PROG ": --iface %s: interface %s given twice\n", spec, a->ifname[b]);
                return -1;
            }
        }
    }
    return 0;
}

/* 1 when x is a joint index of an n-joint arm; else says so for option opt. */
static int joint_ok(const char *opt, double x, int n)
{
    if ((x != floor(x)) || (x < 0.0) || ((int)x >= n)) {
        fprintf(stderr, PROG ": %s: joint %g: the arm has joints 0..%d\n", opt, x, n - 1);
        return 0;
    }
    return 1;
}

/* The fault options against the arm and the protocol; 0 when usable. */
static int check_faults(const options *o, int n)
{
    const char *p = o->protocol;
    if (o->have_estop && (o->estop[1] < o->estop[0])) {
        fprintf(stderr, PROG ": --estop %g:%g: wants T0 <= T1\n", o->estop[0], o->estop[1]);
        return -1;
    }
    if (o->have_reply_id) {
        const double id = o->reply_id[1];
        const int myact = (strcmp(p, "myactuator") == 0);
        const double max = (strcmp(p, "cia402") == 0)      ? 127.0
                           : (strcmp(p, "odrive") == 0)    ? 63.0
                           : (strcmp(p, "robstride") == 0) ? 255.0
                           : myact                         ? 32.0
                                                           : 2047.0;
        const double min = ((strcmp(p, "cia402") == 0) || myact) ? 1.0 : 0.0;
        if (!joint_ok("--reply-id", o->reply_id[0], n)) return -1;
        if ((id != floor(id)) || (id < min) || (id > max)) {
            fprintf(stderr, PROG ": --reply-id %g:%g: protocol %s wants an ID %g..%g\n", o->reply_id[0], id, p, min,
                    max);
            return -1;
        }
    }
    if (o->have_duplicate && !joint_ok("--duplicate", o->duplicate, n)) return -1;
    if (o->have_encoder_jump) {
        if (!joint_ok("--encoder-jump", o->encoder_jump[0], n)) return -1;
        if ((o->encoder_jump[1] < 0.0) || (fabs(o->encoder_jump[2]) > 100.0)) {
            fprintf(stderr, PROG ": --encoder-jump %g:%g:%g: wants T >= 0 and RAD within -100..100\n",
                    o->encoder_jump[0], o->encoder_jump[1], o->encoder_jump[2]);
            return -1;
        }
    }
    if (o->have_temperature) {
        if (!joint_ok("--temperature", o->temperature[0], n)) return -1;
        if ((o->temperature[2] != floor(o->temperature[2])) || (o->temperature[2] > 255.0)) {
            fprintf(stderr, PROG ": --temperature %g:%g:%g: wants whole degrees 0..255\n", o->temperature[0],
                    o->temperature[1], o->temperature[2]);
            return -1;
        }
        if ((strcmp(p, "mit-damiao") != 0) && (strcmp(p, "robstride") != 0) && (strcmp(p, "myactuator") != 0)) {
            fprintf(stderr, PROG ": --temperature: protocol %s reports no temperature (mit-damiao, robstride and "
                            "myactuator do)\n", p);
            return -1;
        }
        if ((strcmp(p, "myactuator") == 0) && (o->temperature[2] > 127.0)) {
            fprintf(stderr, PROG ": --temperature %g:%g:%g: myactuator reports -128..127 degrees (a signed byte)\n",
                    o->temperature[0], o->temperature[1], o->temperature[2]);
            return -1;
        }
    }
    if (o->have_drive_fault && !joint_ok("--drive-fault", o->drive_fault[0], n)) return -1;
    if (o->have_damiao_range) {
        if (!joint_ok("--damiao-range", o->damiao_range[0], n)) return -1;
        if (strcmp(p, "mit-damiao") != 0) {
            fprintf(stderr, PROG ": --damiao-range: protocol %s has no Damiao registers (mit-damiao has)\n", p);
            return -1;
        }
        if (!(o->damiao_range[1] > 0.0) || !(o->damiao_range[2] > 0.0) || !(o->damiao_range[3] > 0.0)) {
            fprintf(stderr, PROG ": --damiao-range %g:%g:%g:%g: wants PMAX, VMAX, TMAX above 0\n", o->damiao_range[0],
                    o->damiao_range[1], o->damiao_range[2], o->damiao_range[3]);
            return -1;
        }
    }
    if (o->fd && (strcmp(p, "mit-damiao") != 0)) {
        fprintf(stderr, PROG ": --fd: protocol %s is classic CAN only here (mit-damiao takes CAN FD)\n", p);
        return -1;
    }
    if (o->have_torque_scale) {
        if (!joint_ok("--torque-scale", o->torque_scale[0], n)) return -1;
        if (o->torque_scale[1] > 100.0) {
            fprintf(stderr, PROG ": --torque-scale %g:%g: wants S within 0..100\n", o->torque_scale[0],
                    o->torque_scale[1]);
            return -1;
        }
    }
    return 0;
}

/* --mass-scale, --link-mass-scale, --com-shift: the plant becomes the true
 * arm, and its changes are printed (stderr, before any traffic). */
static int true_arm(app *a, const options *o)
{
    static mdyn_model model; /* the model as loaded, for the printout */
    mdyn_truearm t;
    int k;
    mdyn_truearm_init(&t);
    t.all_scale = o->mass_scale;
    for (k = 0; k < o->n_link_mass_scale; ++k) {
        if (mdyn_truearm_parse_mass_scale(PROG, "--link-mass-scale", o->link_mass_scale[k], a->plant.n, &t) != 0)
            return -1;
    }
    for (k = 0; k < o->n_com_shift; ++k) {
        if (mdyn_truearm_parse_com_shift(PROG, "--com-shift", o->com_shift[k], a->plant.n, &t) != 0) return -1;
    }
    model = a->plant;
    if (mdyn_truearm_apply(PROG, &t, &a->plant) != 0) return -1;
    (void)mdyn_truearm_print(stderr, PROG, &t, &model, &a->plant);
    return 0;
}

/* The plant and the simulated actuators, checked against the options. */
static int build_arm(app *a, const options *o)
{
    const int robstride = (strcmp(o->protocol, "robstride") == 0);
    const char *motor = (o->motor != NULL) ? o->motor : (robstride ? "cybergear" : "ak80-9");
    const mdyn_mit_range *range = robstride ? mdyn_robstride_find_range(motor) : mdyn_mit_find_range(NULL, 0, motor);
    const mdyn_vdrive_protocol *proto;
    mdyn_vdrive_config vc;
    mdyn_mit_range custom;
    mdyn_real q0[MDYN_MAX_DOF];
    int rc;
    int j;
    if (o->iface == NULL) {
        fprintf(stderr, PROG ": --iface is required (see --help)\n");
        return -1;
    }
    if (o->have_robot && (o->model_file != NULL)) {
        fprintf(stderr, PROG ": --robot %s and --model %s: give one (the model file is the whole arm)\n", o->robot,
                o->model_file);
        return -1;
    }
    if (mdyn_options_load_model(PROG, o->robot, o->model_file, o->have_gravity ? o->gravity : NULL, o->payload.link,
                                &a->plant) != 0)
        return -1;
    if (parse_ifaces(a, o->iface) != 0) return -1;
    if ((a->n_if > 1) && (strcmp(o->protocol, "mit") != 0) && (strcmp(o->protocol, "mit-damiao") != 0)) {
        fprintf(stderr, PROG ": --iface %s: several interfaces take --protocol mit or mit-damiao only (the "
                        "others' broadcast frames, NMT and SYNC, would reach every simulated drive)\n", o->iface);
        return -1;
    }
    if (o->have_silent_bus && ((o->silent_bus[0] != floor(o->silent_bus[0])) || ((int)o->silent_bus[0] >= a->n_if) ||
                               (o->silent_bus[2] < o->silent_bus[1]))) {
        fprintf(stderr, PROG ": --silent-bus B:T0:T1 wants an interface 0..%d of --iface and T0 <= T1\n", a->n_if - 1);
        return -1;
    }
    if (o->have_silent && ((o->silent[0] != floor(o->silent[0])) || ((int)o->silent[0] >= a->plant.n) ||
                           (o->silent[2] < o->silent[1]))) {
        fprintf(stderr, PROG ": --silent J:T0:T1 wants a joint 0..%d and T0 <= T1\n", a->plant.n - 1);
        return -1;
    }
    if ((o->have_push_force != 0) != (o->have_push_window != 0)) {
        fprintf(stderr, PROG ": --push-force and --push-window go together\n");
        return -1;
    }
    if (o->have_push_window && (o->push_window[1] < o->push_window[0])) {
        fprintf(stderr, PROG ": --push-window T0:T1 wants T0 <= T1\n");
        return -1;
    }
    if (o->have_push_link && ((int)o->push_link >= a->plant.n)) {
        fprintf(stderr, PROG ": --push-link %d: the arm has links 0..%d\n", (int)o->push_link, a->plant.n - 1);
        return -1;
    }
    if ((o->have_push_link || o->n_push_point) && !o->have_push_force) {
        fprintf(stderr, PROG ": --push-link and --push-point need --push-force and --push-window\n");
        return -1;
    }
    if (true_arm(a, o) != 0) return -1;
    proto = mdyn_vdrive_find(o->protocol);
    if (proto == NULL) {
        const mdyn_vdrive_protocol *table;
        const size_t np = mdyn_vdrive_protocols(&table);
        size_t k;
        fprintf(stderr, PROG ": --protocol '%s': no such protocol (known:", o->protocol);
        for (k = 0; k < np; ++k) fprintf(stderr, " %s", table[k].name);
        fprintf(stderr, ")\n");
        return -1;
    }
    if (check_faults(o, a->plant.n) != 0) return -1;
    if ((o->n_q0 != 0) && (o->n_q0 != a->plant.n)) {
        fprintf(stderr, PROG ": --q0 has %d values, the arm has %d joints\n", o->n_q0, a->plant.n);
        return -1;
    }
    if (range == NULL) {
        fprintf(stderr, PROG ": --motor '%s': no such %s range\n", motor, robstride ? "robstride" : "MIT motor");
        return -1;
    }
    for (j = 0; j < a->plant.n; ++j) q0[j] = mdyn_real_from_double(o->q0[j]);
    custom = *range;
    if (o->have_t_max) {
        custom.t_min = mdyn_real_from_double(-o->t_max);
        custom.t_max = mdyn_real_from_double(o->t_max);
    }
    mdyn_simarm_config_default(&a->cfg, &custom);
    a->cfg.first_motor_id = (uint16_t)o->first_id;
    a->cfg.master_id = (uint16_t)o->master_id;
    a->cfg.watchdog_us = (uint32_t)(o->watchdog_ms * 1000.0);
    a->cfg.physics_dt_us = (uint32_t)(1e6 / o->rate + 0.5);
    a->cfg.coulomb = mdyn_real_from_double(o->coulomb);
    a->cfg.hold_us = (uint32_t)(o->hold_s * 1e6);
    a->cfg.viscous = mdyn_real_from_double(o->viscous);
    rc = mdyn_simarm_init(&a->sim, &a->plant, &a->cfg, q0);
    if (rc != MDYN_OK) {
        fprintf(stderr, PROG ": %s\n", mdyn_can_strerror(rc));
        return -1;
    }
    mdyn_vdrive_config_default(&vc);
    vc.first_id = (uint32_t)o->first_id;
    vc.master_id = (uint32_t)o->master_id;
    if (!o->have_master_id && (strcmp(o->protocol, "mit-damiao") == 0)) vc.master_id = 0x11U;
    vc.watchdog_us = a->cfg.watchdog_us;
    vc.heartbeat_us = (uint32_t)(o->heartbeat_ms * 1000.0);
    vc.feedback_us = (uint32_t)(o->feedback_ms * 1000.0);
    vc.tpdo_us = (uint32_t)(o->tpdo_ms * 1000.0);
    vc.counts_per_turn = o->encoder_counts;
    vc.rated_torque = o->rated_torque;
    vc.fd = o->fd ? 1U : 0U;
    rc = mdyn_vdrive_init(&a->drives, proto, &a->sim, &vc, send_frame, a);
    if (rc != MDYN_OK) {
        fprintf(stderr, PROG ": --protocol %s: IDs %u..%u (reply ID %u) out of the protocol's range: %s\n", o->protocol,
                vc.first_id, vc.first_id + (uint32_t)a->plant.n - 1U, vc.master_id, mdyn_can_strerror(rc));
        return -1;
    }
    if (o->have_reply_id) a->drives.joint[(int)o->reply_id[0]].reply_id = (uint32_t)o->reply_id[1];
    if (o->have_damiao_range &&
        (mdyn_vdrive_set_damiao_range(&a->drives, (int)o->damiao_range[0], o->damiao_range[1], o->damiao_range[2],
                                      o->damiao_range[3]) != MDYN_OK)) {
        fprintf(stderr, PROG ": --damiao-range: refused\n");
        return -1;
    }
    if (o->have_duplicate) {
        a->drives.duplicate = (int)o->duplicate;
        a->drives.duplicate_q = o->q0[(int)o->duplicate];
    }
    if (o->have_torque_scale &&
        (mdyn_simarm_set_torque_scale(&a->sim, (int)o->torque_scale[0], mdyn_real_from_double(o->torque_scale[1])) !=
         MDYN_OK)) {
        fprintf(stderr, PROG ": --torque-scale: refused\n");
        return -1;
    }
    if (o->have_torque_scale)
        fprintf(stderr, PROG ": true arm: joint %d: real torque %g x what it is commanded and reports\n",
                (int)o->torque_scale[0], o->torque_scale[1]);
    /* Warm-up: run the simulation's code paths once on a scratch copy, so
     * that an emulated machine (qemu tcg translates code on first use) does
     * not stall for hundreds of ms on the first real commands. */
    {
        static mdyn_simarm scratch;
        mdyn_can_frame fr;
        mdyn_can_frame rep;
        const mdyn_mit_command c = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0),
                                    MDYN_REAL_C(0.0)};
        uint64_t t = 1000000u;
        int k;
        if (mdyn_simarm_init(&scratch, &a->plant, &a->cfg, q0) == MDYN_OK) {
            for (k = 0; k < 400; ++k) {
                for (j = 0; j < a->plant.n; ++j) {
                    if (mdyn_mit_encode_command(&a->cfg.range, (uint32_t)o->first_id + (uint32_t)j, &c, &fr, NULL) ==
                        MDYN_OK)
                        (void)mdyn_simarm_handle_frame(&scratch, &fr, t, &rep);
                }
                t += a->cfg.physics_dt_us;
                (void)mdyn_simarm_advance(&scratch, t);
            }
        }
    }
    return 0;
}

static void close_ifaces(app *a)
{
    int b;
    for (b = 0; b < a->n_open; ++b) mdyn_socketcan_close(&a->can[b]);
    a->n_open = 0;
}

/* Opens interface b, taking the command IDs of its joints only. */
static int open_iface(app *a, const options *o, int b)
{
    mdyn_socketcan_options so;
    mdyn_socketcan_filter filters[MDYN_MAX_DOF + 1];
    int rc;
    int k;
    mdyn_socketcan_options_init(&so, a->ifname[b]);
    for (k = 0; k < a->if_count[b]; ++k) {
        filters[k].id = (uint32_t)o->first_id + (uint32_t)(a->if_first[b] + k);
        filters[k].mask = 0x7FFu;
        filters[k].flags = 0;
    }
    so.filters = filters;
    so.n_filters = (size_t)a->if_count[b];
    if (strcmp(o->protocol, "mit-damiao") == 0) {
        /* the register protocol's requests */
        filters[a->if_count[b]].id = MDYN_DAMIAO_REG_ID;
        filters[a->if_count[b]].mask = 0x7FFu;
        filters[a->if_count[b]].flags = 0;
        so.n_filters++;
    }
    so.want_fd = o->fd;
    so.require_fd = o->fd;
    if ((strcmp(o->protocol, "mit") != 0) && (strcmp(o->protocol, "mit-damiao") != 0)) {
        /* NMT, SYNC and PDOs, or the 32 IDs of each ODrive node: the
         * drives pick their frames by ID themselves */
        so.filters = NULL;
        so.n_filters = 0;
    }
    so.rcvbuf_bytes = 1 << 20;
    rc = mdyn_socketcan_open(&a->can[b], &so);
    if (rc != MDYN_OK) {
        fprintf(stderr, PROG ": cannot open %s: %s (%s)\n", a->ifname[b], mdyn_can_strerror(rc),
                strerror(mdyn_socketcan_errno(&a->can[b])));
        return -1;
    }
    a->n_open = b + 1;
    return 0;
}

static int open_bus(app *a, const options *o)
{
    int b;
    int j;
    for (b = 0; b < a->n_if; ++b) {
        if (open_iface(a, o, b) != 0) {
            close_ifaces(a);
            return -1;
        }
    }
    if (o->csv_path != NULL) {
        a->csv = fopen(o->csv_path, "w");
        if (a->csv == NULL) {
            fprintf(stderr, PROG ": --csv %s: %s\n", o->csv_path, strerror(errno));
            close_ifaces(a);
            return -1;
        }
        fprintf(a->csv, "t,tw");
        for (j = 0; j < a->plant.n; ++j) fprintf(a->csv, ",q%d", j);
        for (j = 0; j < a->plant.n; ++j) fprintf(a->csv, ",qd%d", j);
        for (j = 0; j < a->plant.n; ++j) fprintf(a->csv, ",tau%d", j);
        fprintf(a->csv, "\n");
    }
    if (o->events_path != NULL) {
        a->events = fopen(o->events_path, "w");
        if (a->events == NULL) {
            fprintf(stderr, PROG ": --events %s: %s\n", o->events_path, strerror(errno));
            close_ifaces(a);
            return -1;
        }
        fprintf(a->events, "t_us,event,joint,t_arm,value\n");
    }
    return 0;
}

/* Waits for traffic until the next physics step is due, then takes every
 * frame already queued (one frame per pass cannot keep up with a controller
 * commanding many joints at 1 kHz), answering as the actuators do. */
static void serve_frames(app *a, uint64_t now)
{
    mdyn_simarm *sim = &a->sim;
    const uint64_t due = sim->running ? sim->t_us + a->cfg.physics_dt_us : now + a->cfg.physics_dt_us;
    uint32_t wait = (due > now) ? (uint32_t)(due - now) : 0u;
    int budget = 256;
    int more = 1;
    mdyn_can_frame f;
    if (a->n_if > 1) {
        mdyn_socketcan *socks[MAX_IFACES];
        int b;
        for (b = 0; b < a->n_if; ++b) socks[b] = &a->can[b];
        (void)mdyn_socketcan_wait_any(socks, a->n_if, wait); /* then drain each, not waiting */
        wait = 0;
    }
    while ((budget > 0) && more) {
        int b;
        more = 0;
        for (b = 0; (b < a->n_if) && (budget > 0); ++b) {
            if (mdyn_socketcan_receive(&a->can[b], &f, wait) == 1) {
                uint64_t t_rx = f.timestamp_us ? f.timestamp_us : now_us();
                if (sim->running && (t_rx < sim->t_us)) t_rx = sim->t_us; /* queued during a stall */
                (void)mdyn_simarm_advance(sim, t_rx);
                a->rx_if = b;
                mdyn_vdrive_handle_frame(&a->drives, &f, t_rx);
                budget--;
                more = 1;
            }
        }
        wait = 0;
    }
}

/* One line of --events: what, which joint or link (-1: none), the arm's
 * simulated time since the release, and a value (kg, N, or a stall's us). */
static void log_event(app *a, uint64_t t_us, const char *event, int joint, double t_arm, double value)
{
    if (a->events == NULL) return;
    fprintf(a->events, "%llu,%s,%d,%.6f,%g\n", (unsigned long long)t_us, event, joint, t_arm, value);
}

/* Each drive's enable and fault changes, as events. */
static void log_drive_changes(app *a)
{
    const mdyn_simarm *sim = &a->sim;
    const double t = sim->running ? (double)(sim->t_us - sim->start_us) * 1e-6 : 0.0;
    int j;
    for (j = 0; j < a->plant.n; ++j) {
        const mdyn_vdrive_joint *js = &a->drives.joint[j];
        if (js->enabled != a->was_enabled[j]) {
            log_event(a, now_us(), js->enabled ? "drive_enabled" : "drive_disabled", j, t, 0.0);
            a->was_enabled[j] = js->enabled;
        }
        if (js->fault != a->was_fault[j]) {
            if (!js->fault) log_event(a, now_us(), "drive_fault_cleared", j, t, 0.0);
            a->was_fault[j] = js->fault;
        }
    }
}

/* The scripted faults of real hardware after the release, at tw (wall
 * clock since the release) and t (the arm's clock). */
static void scripted_faults(app *a, const options *o, double tw, double t)
{
    if (!a->release_logged) {
        /* the faults that hold from the start, logged once with the release */
        if (o->have_reply_id) log_event(a, now_us(), "reply_id", (int)o->reply_id[0], t, o->reply_id[1]);
        if (o->have_duplicate) log_event(a, now_us(), "duplicate", (int)o->duplicate, t, o->q0[(int)o->duplicate]);
        if (o->have_torque_scale) log_event(a, now_us(), "torque_scale", (int)o->torque_scale[0], t, o->torque_scale[1]);
        if (o->have_damiao_range) log_event(a, now_us(), "damiao_range", (int)o->damiao_range[0], t, o->damiao_range[3]);
        a->release_logged = 1;
    }
    if (o->have_estop && !a->estop_done) {
        const int on = (tw >= o->estop[0]) && (tw < o->estop[1]);
        if (on && !a->estop_now) {
            (void)mdyn_vdrive_set_power(&a->drives, -1, 0, now_us());
            log_event(a, now_us(), "estop_start", -1, t, 0.0);
        } else if (!on && a->estop_now) {
            (void)mdyn_vdrive_set_power(&a->drives, -1, 1, now_us());
            log_event(a, now_us(), "estop_end", -1, t, 0.0);
            a->estop_done = 1;
        }
        a->estop_now = on;
    }
    if (o->have_encoder_jump && !a->jump_done && (tw >= o->encoder_jump[1])) {
        a->drives.joint[(int)o->encoder_jump[0]].encoder_offset += o->encoder_jump[2];
        log_event(a, now_us(), "encoder_jump", (int)o->encoder_jump[0], t, o->encoder_jump[2]);
        a->jump_done = 1;
    }
    if (o->have_temperature && !a->temp_done && (tw >= o->temperature[1])) {
        a->drives.joint[(int)o->temperature[0]].temperature = (uint8_t)o->temperature[2];
        log_event(a, now_us(), "temperature", (int)o->temperature[0], t, o->temperature[2]);
        a->temp_done = 1;
    }
    if (o->have_drive_fault && !a->fault_done && (tw >= o->drive_fault[1])) {
        (void)mdyn_vdrive_drive_fault(&a->drives, (int)o->drive_fault[0], now_us());
        a->was_fault[(int)o->drive_fault[0]] = 1U;
        log_event(a, now_us(), "drive_fault", (int)o->drive_fault[0], t, 0.0);
        a->fault_done = 1;
    }
}

/* The scripted events (silence, payload) and the CSV row of this pass;
 * returns 1 when --duration of simulated time is over, -1 on an error. */
static int after_step(app *a, const options *o)
{
    mdyn_simarm *sim = &a->sim;
    const double t = (double)(sim->t_us - sim->start_us) * 1e-6;
    /* Events follow the wall clock (as the controller's do); the arm's own
     * clock t stands still while the simulator stalls. */
    const double tw = (double)(now_us() - a->release_wall_us) * 1e-6;
    int j;
    if (sim->stats.stalls != a->stalls_logged) {
        log_event(a, now_us(), "stall", -1, t, (double)sim->stats.stall_max_us);
        a->stalls_logged = sim->stats.stalls;
    }
    scripted_faults(a, o, tw, t);
    if (o->have_silent_bus) {
        const int b = (int)o->silent_bus[0];
        const int silent = (tw >= o->silent_bus[1]) && (tw < o->silent_bus[2]);
        int k;
        for (k = 0; k < a->if_count[b]; ++k) (void)mdyn_simarm_set_silent(sim, a->if_first[b] + k, silent);
        if (silent != a->silent_bus_now) {
            log_event(a, now_us(), silent ? "bus_silence_start" : "bus_silence_end", b, t, 0.0);
        }
        a->silent_bus_now = silent;
    }
    if (o->have_silent) {
        const int silent = (tw >= o->silent[1]) && (tw < o->silent[2]);
        (void)mdyn_simarm_set_silent(sim, (int)o->silent[0], silent);
        if (silent != a->silent_now) log_event(a, now_us(), silent ? "silence_start" : "silence_end", (int)o->silent[0], t, 0.0);
        a->silent_now = silent;
    }
    if (o->have_push_force && !a->push_done) {
        const int push = (tw >= o->push_window[0]) && (tw < o->push_window[1]);
        if (push && !a->push_now) {
            const int link = o->have_push_link ? (int)o->push_link : a->plant.n - 1;
            mdyn_real f[3];
            mdyn_real c[3];
            for (j = 0; j < 3; ++j) {
                f[j] = mdyn_real_from_double(o->push_force[j]);
                c[j] = mdyn_real_from_double(o->push_point[j]);
            }
            if (mdyn_simarm_set_external_force(sim, link, f, c) != MDYN_OK) {
                fprintf(stderr, PROG ": --push-force: refused\n");
                return -1;
            }
            log_event(a, now_us(), "push_start", link, t,
                      sqrt((o->push_force[0] * o->push_force[0]) + (o->push_force[1] * o->push_force[1]) +
                           (o->push_force[2] * o->push_force[2])));
        } else if (!push && a->push_now) {
            (void)mdyn_simarm_set_external_force(sim, -1, NULL, NULL);
            log_event(a, now_us(), "push_end", -1, t, 0.0);
            a->push_done = 1;
        }
        a->push_now = push;
    }
    if ((o->payload.link >= 0) && !a->payload_done && (tw >= o->payload_at)) {
        const mdyn_real com[3] = {mdyn_real_from_double(o->payload.com[0]), mdyn_real_from_double(o->payload.com[1]),
                                  mdyn_real_from_double(o->payload.com[2])};
        const mdyn_real no_inertia[6] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0),
                                             MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
        const int rc = mdyn_model_set_payload(&a->plant, o->payload.link, mdyn_real_from_double(o->payload.mass), com,
                                              no_inertia);
        if (rc != MDYN_OK) {
            fprintf(stderr, PROG ": --payload: %s\n", mdyn_strerror(rc));
            return -1;
        }
        a->payload_done = 1;
        log_event(a, now_us(), "payload_attached", o->payload.link, t, o->payload.mass);
    }
    if ((a->csv != NULL) && (sim->t_us >= a->next_csv_us)) {
        fprintf(a->csv, "%.6f,%.6f", t, tw);
        for (j = 0; j < a->plant.n; ++j) fprintf(a->csv, ",%.6f", mdyn_real_to_double(sim->q[j]));
        for (j = 0; j < a->plant.n; ++j) fprintf(a->csv, ",%.6f", mdyn_real_to_double(sim->qd[j]));
        for (j = 0; j < a->plant.n; ++j) fprintf(a->csv, ",%.4f", mdyn_real_to_double(sim->tau[j]));
        fprintf(a->csv, "\n");
        a->next_csv_us = sim->t_us + (uint64_t)(1e6 / o->csv_rate);
    }
    return ((o->duration > 0) && (t >= o->duration)) ? 1 : 0;
}

/* The simulation loop, until SIGINT, --duration or --wait without commands. */
static int run(app *a, const options *o)
{
    mdyn_simarm *sim = &a->sim;
    const uint64_t start_us = now_us();
    /* A lag beyond this is a stall of the simulator, not physics. */
    const uint64_t max_lag_us = 20000u;
    a->start_wall_us = start_us;
    if (o->have_power_on) (void)mdyn_vdrive_set_power(&a->drives, -1, 0, start_us);
    while (!stop_requested) {
        const uint64_t now = now_us();
        int rc;
        if (o->have_power_on && !a->powered_on && (now - start_us) >= (uint64_t)(o->power_on * 1e6)) {
            (void)mdyn_vdrive_set_power(&a->drives, -1, 1, now);
            log_event(a, now, "power_on", -1, 0.0, o->power_on);
            a->powered_on = 1;
        }
        if (!sim->running && (now - start_us) > (uint64_t)(o->wait_s * 1e6)) {
            fprintf(stderr, PROG ": no command within %.1f s; stopping\n", o->wait_s);
            return 0;
        }
        if (sim->running && (now > sim->t_us + max_lag_us)) {
            (void)mdyn_simarm_pause(sim, now - sim->t_us - a->cfg.physics_dt_us);
        }
        serve_frames(a, now);
        rc = mdyn_simarm_advance(sim, now_us());
        if (rc != MDYN_OK) {
            fprintf(stderr, PROG ": simulation failed: %s\n", mdyn_strerror(rc));
            return -1;
        }
        mdyn_vdrive_tick(&a->drives, now_us());
        log_drive_changes(a);
        if (!sim->running) continue;
        if (a->release_wall_us == 0) {
            a->release_wall_us = sim->start_us; /* before any stall shifts it */
            log_event(a, a->release_wall_us, "release", -1, 0.0, 0.0);
        }
        if (now_us() < a->release_wall_us) continue;                       /* not released yet */
        if (a->linger_until_us != 0) {
            if (now_us() >= a->linger_until_us) return 0;
            continue;
        }
        rc = after_step(a, o);
        if (rc < 0) return -1;
        if (rc > 0) {
            /* --duration is over: the run's record ends here. With --linger
             * the actuators keep answering, so that the controller can be
             * stopped first and does not see the arm vanish. */
            log_event(a, now_us(), "end", -1, (double)(sim->t_us - sim->start_us) * 1e-6, 0.0);
            if (a->csv != NULL) (void)fflush(a->csv);
            if (a->events != NULL) (void)fflush(a->events);
            if (o->linger_s <= 0.0) return 0;
            a->linger_until_us = now_us() + (uint64_t)(o->linger_s * 1e6);
        }
    }
    return 0;
}

static void print_summary(const app *a)
{
    mdyn_socketcan_stats total;
    const mdyn_socketcan_stats *st = &total;
    const mdyn_simarm_stats *s = &a->sim.stats;
    int b;
    memset(&total, 0, sizeof total);
    for (b = 0; b < a->n_open; ++b) { /* every interface's, added up */
        const mdyn_socketcan_stats *one = mdyn_socketcan_get_stats(&a->can[b]);
        total.rx_frames += one->rx_frames;
        total.tx_frames += one->tx_frames;
        total.tx_full += one->tx_full;
        total.rx_dropped += one->rx_dropped;
    }
    printf("virtual_arm: %u commands, %u frames sent (%u refused), %u ignored, %u watchdog trips, %u steps, "
           "%u simulator stalls (longest %.1f ms); rx %llu, tx %llu, tx full %llu, dropped %llu\n",
           s->commands, a->drives.tx_frames, a->drives.tx_failures, s->ignored, s->watchdog_trips, s->steps, s->stalls,
           (double)s->stall_max_us * 1e-3, (unsigned long long)st->rx_frames, (unsigned long long)st->tx_frames,
           (unsigned long long)st->tx_full, (unsigned long long)st->rx_dropped);
}

int main(int argc, char **argv)
{
    options o;
    app *a = &the_app;
    int rc;
    const int parsed = parse_options(argc, argv, &o);
    if (parsed != 0) {
        if (parsed > 0) usage(stdout);
        return (parsed > 0) ? 0 : 2;
    }
    if (o.list_robots) return mdyn_options_list_robots(stdout);
    if ((build_arm(a, &o) != 0) || (open_bus(a, &o) != 0)) return 2;
    if (o.have_rt && (mdyn_options_realtime(PROG, (int)o.rt_priority) != 0)) {
        close_ifaces(a);
        return 2;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    rc = run(a, &o);
    if (a->csv != NULL) fclose(a->csv);
    if (a->events != NULL) fclose(a->events);
    if (!o.quiet) print_summary(a);
    close_ifaces(a);
    return (rc == 0) ? 0 : 1;
}
