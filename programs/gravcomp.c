/*
 * gravcomp - gravity compensation of a robot arm over a CAN bus (SocketCAN).
 * Runs the portable controller (control/include/mdyn/mdyn_gravcomp.h) at a
 * fixed rate: drains the bus, computes tau = G(q) with the model, sends one
 * torque command per joint, and goes to the safe state (zero torque, or
 * damping on MIT joints) on a stale joint, a non-finite value or bus-off.
 * Prints a live status line and a summary; SIGINT (or SIGTERM) sends the
 * safe command and disables the drives before closing, except that a SIGINT
 * during a calibration's moves stops them and leaves the arm held. The joints may be spread over several
 * interfaces (a bus file with [bus NAME] sections): one controller cycle
 * serves them all, and each bus's load is checked on its own. See --help
 * and README.md.
 */
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "mdyn/mdyn.h"
#include "mdyn/mdyn_busconfig.h"
#include "mdyn/mdyn_can_damiao.h"
#include "mdyn/mdyn_calibrate.h"
#include "mdyn/mdyn_gravcomp.h"
#include "mdyn/mdyn_model_text.h"
#include "mdyn/mdyn_options.h"
#include "mdyn/mdyn_poses.h"
#include "mdyn/mdyn_socketcan.h"

#define PROG "gravcomp"

static volatile sig_atomic_t stop_requested = 0;      /* SIGTERM: stop now */
static volatile sig_atomic_t interrupt_requested = 0; /* SIGINT: stop, or end a calibration's moves */
static volatile sig_atomic_t resume_requested = 0;

static void on_signal(int sig)
{
    if (sig == SIGUSR1) {
        resume_requested = 1;
    } else if (sig == SIGINT) {
        interrupt_requested = 1;
    } else {
        stop_requested = 1;
    }
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: gravcomp --iface IFACE [options]    or    gravcomp --config FILE [options]\n"
            "Gravity compensation over CAN. Without --config every joint is an MIT-mode\n"
            "motor: joint i (0-based) is motor ID FIRST_ID + i (default 1 + i), replies on\n"
            "master ID 0, with the --motor range (docs/can.md describes --config files).\n"
            "  --iface IFACE         CAN interface (e.g. can0, vcan0)\n"
            "  --config FILE         bus configuration file (interface, joints, protocols); several\n"
            "                        interfaces with [bus NAME] sections, one controller cycle over all\n"
            "  --robot NAME          bundled model (default mit_arm3); --list-robots lists them\n"
            "  --model FILE          a model written by tools/urdf2mdyn --format text\n"
            "  --gravity GX,GY,GZ    gravity in the base frame, each -1000..1000 m/s^2 (default the model's)\n"
            "  --motor NAME          MIT range of every joint without --config (default ak80-9)\n"
            "  --t-max NM            override the range's torque limit (+-NM), above 0 and at most 1000\n"
            "  --first-id ID         motor ID of joint 0 without --config, 1..1792 (default 1)\n"
            "  --rate HZ             control rate, 10..20000 (default 1000)\n"
            "  --stale-ms MS         a joint whose feedback is older is stale, above 0 and at most 10000\n"
            "                        (default 20, or the bus file's stale_after_us)\n"
            "  --slew NMS            torque slew limit, 0..1e6 N m/s (0: none; default 200)\n"
            "  --friction-gain G     add G times the model's friction, 0..1 (default 0)\n"
            "  --safe-damping KD     safe command on MIT joints: damping KD, 0..1000 N m s/rad (default 0:\n"
            "                        zero torque)\n"
            "  --auto-resume MS      leave the safe state after MS ms of fresh states, 0..3.6e6 (default:\n"
            "                        only on the operator's request: SIGUSR1, or r + Enter on a terminal)\n"
            "  --reenable-ms MS      enable a lost or disabled drive again every MS ms at most, 0..60000\n"
            "                        (0: only once, at the start; default 500); a faulted drive only\n"
            "                        when resuming\n"
            "  --payload L:M[:X,Y,Z] tell the controller about a payload of M kg on link L (at X,Y,Z m)\n"
            "  --payload-at S        ... S seconds after the start, 0..1e6 (default 0)\n"
            "  --no-comp             send zero torque instead (the arm falls; for comparison)\n"
            "  --duration S          stop after S seconds, above 0 (default: until SIGINT)\n"
            "  --check               load the model and the bus, print the resolved joints, IDs, ranges,\n"
            "                        limits, each bus's load and which Damiao drives' ranges are checked\n"
            "                        at the start (verify_ranges), and exit (0: fine, 2: refused); no bus access\n"
            "  --allow-overload      start even when a bus's load at --rate is above 90 %%\n"
            "  --csv FILE            log t, q, tau, fault, oldest feedback age per cycle (every 5th at 1 kHz+)\n"
            "  --events FILE         log every event as it happens: start, fault (reason, joints, and the\n"
            "                        age of their last frame when the safe command went out), resume,\n"
            "                        payload told, missed deadline, calibration start, pose (joints =\n"
            "                        its number), done, failed, held (SIGINT); CLOCK_MONOTONIC microseconds\n"
            "  --status              print a status line twice a second\n"
            "  --rt-priority N       run SCHED_FIFO at priority N (1..99) with memory locked; fails\n"
            "                        if not permitted (root, CAP_SYS_NICE or an rtprio limit)\n"
            "  --summary-kv          print the summary as key=value (for scripts)\n");
    /* two strings: C99 compilers need only take 4095 characters in one */
    fprintf(out,
            "  --calibrate OUT       gravity calibration (double and float builds; every bus): once every\n"
            "                        joint is held, move through static poses, hold, settle and average\n"
            "                        each from both sides, fit masses, centres of mass and torque scales,\n"
            "                        write the corrected text model to OUT and the report to stdout; then\n"
            "                        hold the last pose until SIGINT or --duration; a SIGINT during the\n"
            "                        moves stops them and holds the arm there (a second one: safe, exit)\n"
            "  --poses FILE          ... the poses of FILE (one per line, rad; docs in mdyn_poses.h)\n"
            "  --calibrate-poses N   ... else N generated poses within the limits, 2..32 (default 12)\n"
            "  --calibrate-speed V   ... the moves' peak joint speed, 0.05..3 rad/s (default 0.8)\n"
            "  --calibrate-kp KP,... ... the hold's stiffness per joint (one value: every joint),\n"
            "                        0..10000 N m/rad (default 200)\n"
            "  --calibrate-kd KD,... ... its damping, 0..1000 N m s/rad (default 4)\n"
            "  --calibrate-hold WHERE ... where the hold's PD runs: software (default: in the torque\n"
            "                        command, every protocol) or drive (in the drives' own loop where\n"
            "                        they have one: mit, mit-damiao, robstride; software elsewhere)\n"
            "  --help\n");
}

/* What the command line asked for. */
typedef struct options {
    const char *iface, *config_path, *motor, *csv_path, *events_path, *robot, *model_file;
    double gravity[3];
    double rate, stale_ms, slew, friction_gain, damping, resume_ms, duration, payload_at, t_max, first_id;
    mdyn_options_payload payload;
    int have_gravity, have_stale, have_resume, have_t_max, have_robot;
    int no_comp, status, summary_kv, list_robots, check, allow_overload;
    double reenable_ms;
    double rt_priority;
    int have_rt;
    /* --calibrate */
    const char *calibrate_out, *poses_path, *calib_hold;
    double calib_poses, calib_speed;
    double calib_kp[MDYN_MAX_DOF], calib_kd[MDYN_MAX_DOF];
    int have_calib_poses, have_calib_speed, n_calib_kp, n_calib_kd;
} options;

/* A frame on an ID the joint bus does not know, heard by the start's
 * unfiltered listener (the bus's own socket filters by ID in the kernel). */
typedef struct seen_id {
    uint32_t id;
    uint32_t count;
    uint8_t byte0; /* of the last one: an MIT reply's motor ID */
    uint8_t ext;
} seen_id;
#define SEEN_MAX 32

#define MAX_BUSES MDYN_BUSCONFIG_MAX_BUSES
#if MAX_BUSES > MDYN_GRAVCOMP_MAX_BUSES
#error "the bus file allows more buses than the controller drives"
#endif

/* Everything the run owns: static, as in firmware. */
typedef struct app {
    mdyn_model model;
    /* bus[0 .. n_buses): their joints, bus after bus, are the model's */
    int n_buses;
    mdyn_jointbus bus[MAX_BUSES];
    mdyn_gravcomp gc;
    mdyn_busconfig busconfig;
    char busconfig_text[MDYN_BUSCONFIG_FILE_MAX];
    mdyn_can_joint_config joints[MDYN_MAX_DOF];
    /* the text model's torque lines, and the bus file's values they may
     * override (for --check) */
    mdyn_model_text_torque model_torque;
    mdyn_model_text_names model_names; /* the model's own (text model), written back by --calibrate */
    double file_scale[MDYN_JOINTBUS_MAX_JOINTS];
    double file_offset[MDYN_JOINTBUS_MAX_JOINTS];
    mdyn_joint_plausibility plausibility[MDYN_JOINTBUS_MAX_JOINTS];
    mdyn_socketcan can[MAX_BUSES];
    mdyn_can_transport transport[MAX_BUSES];
    int n_open; /* can[0 .. n_open) are open */
    mdyn_socketcan listener[MAX_BUSES]; /* every frame of each bus, during the start only */
    int listening[MAX_BUSES];
    seen_id seen[SEEN_MAX];
    int n_seen;
    int started;             /* compensation ran at least once */
    char ifname[MAX_BUSES][32];
    int fd_bus[MAX_BUSES];
    uint32_t start_safe_cycles; /* safe cycles while starting (waiting for the drives) */
    uint64_t next_wait_report_us;
    FILE *csv;
    FILE *events;
    uint64_t period_us;
    uint64_t t0;
    uint64_t t_end; /* the end of the control loop (not of the shutdown) */
    uint32_t cycles;
    uint32_t max_fault;
    mdyn_jointbus_verify verify[MDYN_JOINTBUS_MAX_JOINTS]; /* the Damiao range checks */
    int range_refused; /* a drive's ranges differ from its table: the run is refused */
    uint8_t range_ok[MDYN_JOINTBUS_MAX_JOINTS]; /* the check passed and the held-back enable went out */
    const char *config_path;
    /* --calibrate: the sequence, its fit and its poses (static, as the rest) */
    int cal_state;          /* CAL_* */
    uint64_t cal_start_us;  /* when the sequence takes over (0: not yet due) */
    int cal_samples_seen;   /* for the progress lines */
    int cal_generated;      /* the poses were generated (else from --poses) */
    mdyn_real cal_cond;     /* the generated design's condition number */
    int cal_n_poses;
    mdyn_real cal_poses[MDYN_CALIB_MAX_POSES * MDYN_MAX_DOF];
    mdyn_calib cal;
    mdyn_ident ident;
    mdyn_calib_result cal_res;
    mdyn_model corrected;
    mdyn_data cal_data;
    mdyn_poses pose_file;
} app;

/* --calibrate's progress */
#define CAL_OFF 0      /* no calibration asked for */
#define CAL_WAITING 1  /* compensating until the arm is held */
#define CAL_RUNNING 2  /* the sequence drives the bus */
#define CAL_DONE 3     /* written; holding the last pose */
#define CAL_FAILED 4   /* stopped: the reason was printed */
#define CAL_HELD 5     /* interrupted by SIGINT: holding where the moves stopped */
/* compensation must hold this long, fault-free, before the sequence starts */
#define CAL_HOLD_FIRST_US 500000u

static app the_app;

static const char *joint_name(const app *a, int j, char *buf, size_t size);

/* The bus of model joint j (its index) and j's index on it (*k). */
static int bus_index(const app *a, int j, int *k)
{
    int b = 0;
    *k = j;
    while ((b + 1 < a->n_buses) && (*k >= a->bus[b].n)) {
        *k -= a->bus[b].n;
        b++;
    }
    return b;
}

/* The same, as the bus itself. */
static const mdyn_jointbus *bus_of(const app *a, int j, int *k)
{
    return &a->bus[bus_index(a, j, k)];
}

static const mdyn_can_joint_config *joint_config(const app *a, int j)
{
    int k;
    const mdyn_jointbus *bus = bus_of(a, j, &k);
    return &bus->config[k];
}

static const mdyn_joint_state *joint_state(const app *a, int j)
{
    int k;
    const mdyn_jointbus *bus = bus_of(a, j, &k);
    return &bus->joint[k];
}

/* The model index of bus b's first joint. */
static int first_joint(const app *a, int b)
{
    int first = 0;
    int k;
    for (k = 0; k < b; ++k) first += a->bus[k].n;
    return first;
}

/* The counters of every bus, added up (all fields are uint32_t). */
static mdyn_jointbus_counters total_counters(const app *a)
{
    enum { N = sizeof(mdyn_jointbus_counters) / sizeof(uint32_t) };
    uint32_t sum[N];
    mdyn_jointbus_counters out;
    int b;
    size_t i;
    memset(sum, 0, sizeof sum);
    for (b = 0; b < a->n_buses; ++b) {
        uint32_t one[N];
        memcpy(one, &a->bus[b].counters, sizeof one);
        for (i = 0; i < N; ++i) sum[i] += one[i];
    }
    memcpy(&out, sum, sizeof out);
    return out;
}

/* "can0" for one bus, "shoulder (can0)" for one of several. */
static const char *bus_label(const app *a, int b, char *buf, size_t size)
{
    if ((a->n_buses > 1) && (a->busconfig.bus[b].name[0] != '\0')) {
        snprintf(buf, size, "%s (%s)", a->busconfig.bus[b].name, a->ifname[b]);
    } else {
        snprintf(buf, size, "%s", a->ifname[b]);
    }
    return buf;
}

static int parse_options(int argc, char **argv, options *o)
{
    const mdyn_option table[] = {
        {"--iface", MDYN_OPTION_STRING, &o->iface, 0, 0, 0, 0, 0, NULL},
        {"--config", MDYN_OPTION_STRING, &o->config_path, 0, 0, 0, 0, 0, NULL},
        {"--robot", MDYN_OPTION_STRING, &o->robot, 0, 0, 0, 0, 0, &o->have_robot},
        {"--model", MDYN_OPTION_STRING, &o->model_file, 0, 0, 0, 0, 0, NULL},
        {"--list-robots", MDYN_OPTION_FLAG, &o->list_robots, 0, 0, 0, 0, 0, NULL},
        {"--gravity", MDYN_OPTION_LIST, o->gravity, -1000.0, 1000.0, MDYN_OPTION_EXACT, 3, ',', &o->have_gravity},
        {"--motor", MDYN_OPTION_STRING, &o->motor, 0, 0, 0, 0, 0, NULL},
        {"--t-max", MDYN_OPTION_NUMBER, &o->t_max, 0.0, 1000.0, MDYN_OPTION_ABOVE_MIN, 0, 0, &o->have_t_max},
        {"--first-id", MDYN_OPTION_NUMBER, &o->first_id, 1.0, 1792.0, MDYN_OPTION_INTEGER, 0, 0, NULL},
        {"--rate", MDYN_OPTION_NUMBER, &o->rate, 10.0, 20000.0, 0, 0, 0, NULL},
        {"--stale-ms", MDYN_OPTION_NUMBER, &o->stale_ms, 0.0, 10000.0, MDYN_OPTION_ABOVE_MIN, 0, 0, &o->have_stale},
        {"--slew", MDYN_OPTION_NUMBER, &o->slew, 0.0, 1e6, 0, 0, 0, NULL},
        {"--friction-gain", MDYN_OPTION_NUMBER, &o->friction_gain, 0.0, 1.0, 0, 0, 0, NULL},
        {"--safe-damping", MDYN_OPTION_NUMBER, &o->damping, 0.0, 1000.0, 0, 0, 0, NULL},
        {"--auto-resume", MDYN_OPTION_NUMBER, &o->resume_ms, 0.0, 3.6e6, 0, 0, 0, &o->have_resume},
        {"--payload", MDYN_OPTION_PAYLOAD, &o->payload, 0, 0, 0, 0, 0, NULL},
        {"--payload-at", MDYN_OPTION_NUMBER, &o->payload_at, 0.0, 1e6, 0, 0, 0, NULL},
        {"--no-comp", MDYN_OPTION_FLAG, &o->no_comp, 0, 0, 0, 0, 0, NULL},
        {"--duration", MDYN_OPTION_NUMBER, &o->duration, 0.0, 1e9, MDYN_OPTION_ABOVE_MIN, 0, 0, NULL},
        {"--csv", MDYN_OPTION_STRING, &o->csv_path, 0, 0, 0, 0, 0, NULL},
        {"--rt-priority", MDYN_OPTION_NUMBER, &o->rt_priority, 1.0, 99.0, MDYN_OPTION_INTEGER, 0, 0, &o->have_rt},
        {"--events", MDYN_OPTION_STRING, &o->events_path, 0, 0, 0, 0, 0, NULL},
        {"--status", MDYN_OPTION_FLAG, &o->status, 0, 0, 0, 0, 0, NULL},
        {"--check", MDYN_OPTION_FLAG, &o->check, 0, 0, 0, 0, 0, NULL},
        {"--allow-overload", MDYN_OPTION_FLAG, &o->allow_overload, 0, 0, 0, 0, 0, NULL},
        {"--reenable-ms", MDYN_OPTION_NUMBER, &o->reenable_ms, 0.0, 60000.0, 0, 0, 0, NULL},
        {"--summary-kv", MDYN_OPTION_FLAG, &o->summary_kv, 0, 0, 0, 0, 0, NULL},
        {"--calibrate", MDYN_OPTION_STRING, &o->calibrate_out, 0, 0, 0, 0, 0, NULL},
        {"--poses", MDYN_OPTION_STRING, &o->poses_path, 0, 0, 0, 0, 0, NULL},
        {"--calibrate-poses", MDYN_OPTION_NUMBER, &o->calib_poses, 2.0, (double)MDYN_CALIB_MAX_POSES, MDYN_OPTION_INTEGER, 0,
         0, &o->have_calib_poses},
        {"--calibrate-speed", MDYN_OPTION_NUMBER, &o->calib_speed, 0.05, 3.0, 0, 0, 0, &o->have_calib_speed},
        {"--calibrate-kp", MDYN_OPTION_LIST, o->calib_kp, 0.0, 10000.0, 0, MDYN_MAX_DOF, ',', &o->n_calib_kp},
        {"--calibrate-kd", MDYN_OPTION_LIST, o->calib_kd, 0.0, 1000.0, 0, MDYN_MAX_DOF, ',', &o->n_calib_kd},
        {"--calibrate-hold", MDYN_OPTION_STRING, &o->calib_hold, 0, 0, 0, 0, 0, NULL},
    };
    memset(o, 0, sizeof *o);
    o->motor = "ak80-9";
    o->robot = "mit_arm3";
    o->rate = 1000.0;
    o->stale_ms = 20.0;
    o->slew = 200.0;
    o->first_id = 1.0;
    o->reenable_ms = 500.0;
    o->payload.link = -1;
    return mdyn_options_parse(PROG, table, (int)(sizeof table / sizeof table[0]), argc, argv);
}

static uint64_t now_us(void) { return mdyn_socketcan_now_us(); }

static void sleep_until(uint64_t t_us)
{
    const uint64_t now = now_us();
    if (t_us > now) {
        struct timespec ts;
        const uint64_t d = t_us - now;
        ts.tv_sec = (time_t)(d / 1000000u);
        ts.tv_nsec = (long)((d % 1000000u) * 1000u);
        nanosleep(&ts, NULL);
    }
}

/* The model, with the command line's gravity and checks against it. */
static int load_model(app *a, const options *o)
{
    if (o->have_robot && (o->model_file != NULL)) {
        fprintf(stderr, PROG ": --robot %s and --model %s: give one (the model file is the whole arm)\n", o->robot,
                o->model_file);
        return -1;
    }
    return mdyn_options_load_model_named(PROG, o->robot, o->model_file, o->have_gravity ? o->gravity : NULL,
                                         o->payload.link, &a->model, &a->model_torque, &a->model_names);
}

/* Joint configurations without a file: MIT motors on consecutive IDs. */
static int default_joints(app *a, const options *o, mdyn_socketcan_options *so, mdyn_socketcan_filter *filters)
{
    const mdyn_mit_range *range = mdyn_mit_find_range(NULL, 0, o->motor);
    int j;
    if (o->iface == NULL) {
        fprintf(stderr, PROG ": --iface or --config is required (see --help)\n");
        return -1;
    }
    if (range == NULL) {
        fprintf(stderr, PROG ": --motor '%s': no such motor range\n", o->motor);
        return -1;
    }
    for (j = 0; j < a->model.n; ++j) {
        mdyn_can_joint_config *c = &a->joints[j];
        const int rc = mdyn_can_joint_config_default(c, MDYN_CAN_PROTO_MIT, (uint32_t)o->first_id + (uint32_t)j);
        if (rc != MDYN_OK) {
            fprintf(stderr, PROG ": joint %d (motor ID %u): %s\n", j, (unsigned)o->first_id + (unsigned)j,
                    mdyn_can_strerror(rc));
            return -1;
        }
        c->mit_range = *range;
        if (o->have_t_max) {
            c->mit_range.t_min = mdyn_real_from_double(-o->t_max);
            c->mit_range.t_max = mdyn_real_from_double(o->t_max);
        }
        c->stale_after_us = (uint32_t)(o->stale_ms * 1000.0);
        /* the model's torque lines (nothing else gives one here), and the
         * limit: what the motor's T range delivers at the joint */
        c->torque_scale = mdyn_real_from_double(a->model_torque.scale[j]);
        c->torque_offset = mdyn_real_from_double(a->model_torque.offset[j]);
        c->torque_limit = mdyn_real_from_double(
            fmin(fabs(mdyn_real_to_double(c->mit_range.t_min)), fabs(mdyn_real_to_double(c->mit_range.t_max))) *
                a->model_torque.scale[j] -
            fabs(a->model_torque.offset[j]));
        if (!(mdyn_real_to_double(c->torque_limit) > 0.0)) {
            fprintf(stderr, PROG ": joint %d: torque_offset %g N m of the model leaves no torque within --motor %s's "
                            "T range x torque_scale %g\n", j, a->model_torque.offset[j], o->motor, a->model_torque.scale[j]);
            return -1;
        }
    }
    mdyn_socketcan_options_init(so, o->iface);
    filters[0].id = 0; /* every MIT reply arrives on master ID 0 */
    filters[0].mask = 0x7FFu;
    filters[0].flags = 0;
    so->filters = filters;
    so->n_filters = 1;
    return 0;
}

/* The plausibility checks of each joint: the bus file's values, else
 * gravcomp's defaults: the model's position limits with a margin of
 * 0.1 rad, for MIT joints the velocity the motor's range can report (at
 * the joint), 80 degrees C, and the safe state on an implausible frame. */
static int set_plausibility(app *a)
{
    int j;
    int rc;
    int b;
    for (j = 0; j < a->model.n; ++j) {
        const mdyn_can_joint_config *c = joint_config(a, j);
        const mdyn_joint *mj = &a->model.joint[j];
        const uint8_t given = (a->busconfig.n_joints > j) ? a->busconfig.plausibility_set[j] : 0u;
        const mdyn_joint_plausibility *f = &a->busconfig.plausibility[j];
        mdyn_joint_plausibility *p = &a->plausibility[j];
        memset(p, 0, sizeof *p);
        if (given & MDYN_BUSCONFIG_SET_RANGE) {
            p->position_min = f->position_min;
            p->position_max = f->position_max;
        } else if (mdyn_gt(mj->q_min, MDYN_NO_LOWER_LIMIT) && mdyn_lt(mj->q_max, MDYN_NO_LIMIT)) {
            p->position_min = mj->q_min;
            p->position_max = mj->q_max;
        }
        p->position_margin = (given & MDYN_BUSCONFIG_SET_MARGIN) ? f->position_margin : MDYN_REAL_C(0.1);
        if (given & MDYN_BUSCONFIG_SET_VMAX) {
            p->max_velocity = f->max_velocity;
        } else if ((c->protocol == MDYN_CAN_PROTO_MIT) || (c->protocol == MDYN_CAN_PROTO_MIT_DAMIAO)) {
            const double v = fmax(fabs(mdyn_real_to_double(c->mit_range.v_min)), fabs(mdyn_real_to_double(c->mit_range.v_max)));
            p->max_velocity = mdyn_real_from_double(v / mdyn_real_to_double(c->gear_ratio));
        }
        p->temperature_max = (given & MDYN_BUSCONFIG_SET_TEMP) ? f->temperature_max : (uint16_t)80u;
        p->action = (given & MDYN_BUSCONFIG_SET_ACTION) ? f->action : (uint8_t)MDYN_PLAUSIBILITY_FAULT;
    }
    rc = MDYN_OK;
    for (b = 0; (b < a->n_buses) && (rc == MDYN_OK); ++b) {
        rc = mdyn_jointbus_set_plausibility(&a->bus[b], &a->plausibility[first_joint(a, b)]);
    }
    if (rc != MDYN_OK) fprintf(stderr, PROG ": plausibility checks refused: %s\n", mdyn_can_strerror(rc));
    return (rc == MDYN_OK) ? 0 : -1;
}

/* Opens bus b's interface (not with --check) and binds its joint bus over
 * it: bus b of the configuration, or the MIT defaults (one bus). */
static int bind_bus(app *a, const options *o, int b, mdyn_socketcan_options *so)
{
    mdyn_busconfig_error err;
    const mdyn_can_transport *transport = NULL;
    int rc;
    snprintf(a->ifname[b], sizeof a->ifname[b], "%s", so->ifname);
    a->fd_bus[b] = so->want_fd;
    if (!o->check) { /* --check: the joint bus without a transport, nothing touches the interface */
        rc = mdyn_socketcan_open(&a->can[b], so);
        if (rc != MDYN_OK) {
            fprintf(stderr, PROG ": cannot open %s: %s (%s)\n", so->ifname, mdyn_can_strerror(rc),
                    strerror(mdyn_socketcan_errno(&a->can[b])));
            return -1;
        }
        a->n_open = b + 1;
        (void)mdyn_socketcan_transport(&a->can[b], &a->transport[b]);
        transport = &a->transport[b];
    }
    if (o->config_path != NULL) {
        rc = mdyn_busconfig_jointbus_bus(&a->busconfig, b, &a->bus[b], transport, &err);
        if (rc != MDYN_OK) fprintf(stderr, PROG ": %s: %s\n", o->config_path, err.message);
    } else {
        rc = mdyn_jointbus_init(&a->bus[b], a->joints, a->model.n, transport);
        if (rc != MDYN_OK) fprintf(stderr, PROG ": joint bus: %s\n", mdyn_can_strerror(rc));
    }
    if ((rc == MDYN_OK) && !o->check) {
        /* The start's listener: unfiltered, so that a motor answering on an
         * ID nobody configured is seen and named. Not essential: without it
         * the start reports only the missing joints. */
        mdyn_socketcan_options lo;
        mdyn_socketcan_options_init(&lo, so->ifname);
        lo.err_mask = 0u;
        lo.want_fd = so->want_fd;
        a->listening[b] = (mdyn_socketcan_open(&a->listener[b], &lo) == MDYN_OK) ? 1 : 0;
    }
    return (rc == MDYN_OK) ? 0 : -1;
}

static void close_buses(app *a)
{
    int b;
    for (b = 0; b < MAX_BUSES; ++b) {
        if (a->listening[b]) mdyn_socketcan_close(&a->listener[b]);
        a->listening[b] = 0;
    }
    for (b = 0; b < a->n_open; ++b) mdyn_socketcan_close(&a->can[b]);
    a->n_open = 0;
}

/* The torque scale and offset of each joint: the text model's lines win
 * over the bus file's keys (a calibration writes the model, measured on
 * this arm; the bus file holds the nominal or data-sheet value), the bus
 * file's over the default 1 and 0. Then every joint's limits against its
 * motor (mdyn_busconfig_check_joint): refused with the joint's name. */
static int resolve_joints(app *a, const options *o)
{
    int j;
    for (j = 0; j < a->model.n; ++j) {
        mdyn_can_joint_config *c = (o->config_path != NULL) ? &a->busconfig.joint[j] : &a->joints[j];
        char buf[32];
        char msg[256];
        const char *name = joint_name(a, j, buf, sizeof buf);
        a->file_scale[j] = mdyn_real_to_double(c->torque_scale);
        a->file_offset[j] = mdyn_real_to_double(c->torque_offset);
        if (a->model_torque.scale_line[j] > 0) c->torque_scale = mdyn_real_from_double(a->model_torque.scale[j]);
        if (a->model_torque.offset_line[j] > 0) c->torque_offset = mdyn_real_from_double(a->model_torque.offset[j]);
        if (!(fabs(mdyn_real_to_double(c->torque_offset)) < mdyn_real_to_double(c->torque_limit))) {
            fprintf(stderr, PROG ": joint '%s': |torque_offset| %g N m must be below its torque_limit %g N m\n", name,
                    mdyn_real_to_double(c->torque_offset), mdyn_real_to_double(c->torque_limit));
            return -1;
        }
        if (mdyn_busconfig_check_joint(c, &a->model.joint[j], name, msg, sizeof msg) != MDYN_OK) {
            if (a->model_torque.scale_line[j] > 0) {
                fprintf(stderr, PROG ": %s; torque_scale from %s:%d\n", msg, o->model_file, a->model_torque.scale_line[j]);
            } else if (a->model_torque.offset_line[j] > 0) {
                fprintf(stderr, PROG ": %s; torque_offset from %s:%d\n", msg, o->model_file,
                        a->model_torque.offset_line[j]);
            } else {
                fprintf(stderr, PROG ": %s\n", msg);
            }
            return -1;
        }
    }
    return 0;
}

/* Opens the interfaces and binds the joint buses: from the bus
 * configuration file, or MIT defaults on one interface. */
static int open_bus(app *a, const options *o)
{
    mdyn_socketcan_options so;
    static mdyn_socketcan_filter filters[MAX_BUSES][MDYN_SOCKETCAN_MAX_FILTERS];
    mdyn_busconfig_error err;
    int rc;
    int j;
    int b;
    if (o->config_path != NULL) {
        rc = mdyn_busconfig_load(o->config_path, a->busconfig_text, sizeof a->busconfig_text, &a->busconfig, &err);
        if (rc != MDYN_OK) {
            fprintf(stderr, PROG ": %s\n", err.message);
            return -1;
        }
        if (a->busconfig.n_joints != a->model.n) {
            fprintf(stderr, PROG ": %s has %d joints, the model %d\n", o->config_path, a->busconfig.n_joints,
                    a->model.n);
            return -1;
        }
        if ((o->iface != NULL) && (a->busconfig.n_buses > 1)) {
            fprintf(stderr, PROG ": --iface %s: %s describes %d buses; their interfaces are set in the file\n",
                    o->iface, o->config_path, a->busconfig.n_buses);
            return -1;
        }
        /* The file's stale_after_us stands unless --stale-ms overrides it. */
        for (j = 0; o->have_stale && (j < a->model.n); ++j) {
            a->busconfig.joint[j].stale_after_us = (uint32_t)(o->stale_ms * 1000.0);
        }
        if (resolve_joints(a, o) != 0) return -1;
        a->n_buses = a->busconfig.n_buses;
        for (b = 0; b < a->n_buses; ++b) {
            rc = mdyn_busconfig_socketcan_options_bus(&a->busconfig, b, &so, filters[b], MDYN_SOCKETCAN_MAX_FILTERS);
            if (rc != MDYN_OK) {
                fprintf(stderr, PROG ": %s: bus %s: %s\n", o->config_path, a->busconfig.bus[b].interface,
                        mdyn_can_strerror(rc));
                close_buses(a);
                return -1;
            }
            if (o->iface != NULL) so.ifname = o->iface;
            so.rcvbuf_bytes = 1 << 20;
            if (bind_bus(a, o, b, &so) != 0) {
                close_buses(a);
                return -1;
            }
        }
    } else {
        if (default_joints(a, o, &so, filters[0]) != 0) return -1;
        if (resolve_joints(a, o) != 0) return -1;
        so.rcvbuf_bytes = 1 << 20;
        a->n_buses = 1;
        if (bind_bus(a, o, 0, &so) != 0) {
            close_buses(a);
            return -1;
        }
    }
    if (set_plausibility(a) != 0) {
        close_buses(a);
        return -1;
    }
    return 0;
}

/* The bus time of one control cycle, worst case, as bits at the nominal
 * rate and (CAN FD with bit-rate switch) at the data rate
 * (mdyn_busconfig_frame_bits): each joint's command and the feedback that
 * answers it. MIT: 8 bytes and a reply of at most 7; Damiao: 8 and 8, FD
 * frames when the joint sends them (its drive answers in kind); CiA 402:
 * RPDO and TPDO of the mapping, at most 8 bytes each, and one SYNC per
 * cycle; ODrive: Set_Input_Torque (4) and the encoder estimates (8),
 * assumed once per cycle; Robstride: 8 and 8 with 29-bit IDs; MyActuator:
 * 8 and 8 (its status reads are not per cycle: status_load_s). */
typedef struct bus_cost {
    unsigned frames;
    unsigned nominal_bits;
    unsigned data_bits;
} bus_cost;

static void add_frame(bus_cost *c, unsigned len, unsigned flags)
{
    uint32_t nominal = 0;
    uint32_t data = 0;
    (void)mdyn_busconfig_frame_bits(len, flags, &nominal, &data);
    c->nominal_bits += nominal;
    c->data_bits += data;
    c->frames++;
}

static void bus_cycle_cost(const mdyn_jointbus *bus, bus_cost *c)
{
    int j;
    int cia = 0;
    memset(c, 0, sizeof *c);
    for (j = 0; j < bus->n; ++j) {
        const mdyn_can_joint_config *jc = &bus->config[j];
        switch (jc->protocol) {
        case MDYN_CAN_PROTO_MIT: add_frame(c, 8, 0); add_frame(c, 7, 0); break;
        case MDYN_CAN_PROTO_MIT_DAMIAO: add_frame(c, 8, jc->fd_flags); add_frame(c, 8, jc->fd_flags); break;
        case MDYN_CAN_PROTO_CIA402: add_frame(c, 8, 0); add_frame(c, 8, 0); cia = 1; break;
        case MDYN_CAN_PROTO_ODRIVE: add_frame(c, 4, 0); add_frame(c, 8, 0); break;
        case MDYN_CAN_PROTO_ROBSTRIDE: add_frame(c, 8, MDYN_CAN_FLAG_EXT); add_frame(c, 8, MDYN_CAN_FLAG_EXT); break;
        default: add_frame(c, 8, 0); add_frame(c, 8, 0); break;
        }
    }
    if (cia && bus->use_sync) add_frame(c, 0, 0);
}

/* The bus time per second of the MyActuator status reads
 * (mdyn_jointbus.status_interval_us: one request of 8 bytes and its reply
 * per interval / (MyActuator joints), whatever the control rate), in
 * seconds per second at bitrate_bps; *per_s the frames per second. */
static double status_load_s(const mdyn_jointbus *bus, double bitrate_bps, double *per_s)
{
    bus_cost c;
    *per_s = 0.0;
    if ((bus->n_myact == 0u) || (bus->status_interval_us == 0u)) return 0.0;
    memset(&c, 0, sizeof c);
    add_frame(&c, 8, 0);
    add_frame(&c, 8, 0);
    *per_s = 2.0 * 1e6 / ((double)bus->status_interval_us / (double)bus->n_myact);
    return 0.5 * *per_s * (double)c.nominal_bits / bitrate_bps;
}

/* Bus b's FD data phase rate: the bus file's data_bitrate, else the
 * nominal rate (an upper bound of the time). */
static double bus_data_bitrate(const app *a, int b, double nominal, int *stated)
{
    const uint32_t rate = (b < a->busconfig.n_buses) ? a->busconfig.bus[b].data_bitrate : 0u;
    *stated = (rate > 0u);
    return *stated ? (double)rate : nominal;
}

/* The time of one cycle on bus b in seconds. */
static double bus_cycle_s(const app *a, int b, double bitrate_bps)
{
    bus_cost c;
    int stated;
    bus_cycle_cost(&a->bus[b], &c);
    return (double)c.nominal_bits / bitrate_bps + (double)c.data_bits / bus_data_bitrate(a, b, bitrate_bps, &stated);
}

/* The load of a bus at rate_hz in percent of bitrate_bps. */
static double bus_load_percent(const app *a, int b, double rate_hz, double bitrate_bps)
{
    double per_s;
    return 100.0 * (bus_cycle_s(a, b, bitrate_bps) * rate_hz + status_load_s(&a->bus[b], bitrate_bps, &per_s));
}

/* Bus b's bit rate: the file's, else 1 Mbit/s assumed (*stated 0). */
static double bus_bitrate(const app *a, int b, int *stated)
{
    const uint32_t bitrate = (b < a->busconfig.n_buses) ? a->busconfig.bus[b].bitrate : 0u;
    *stated = (bitrate > 0u);
    return *stated ? (double)bitrate : 1e6;
}

/* The buses whose load at rate_hz is above 90 % (bit b). */
static unsigned overloaded_buses(const app *a, double rate_hz)
{
    unsigned mask = 0;
    int b;
    for (b = 0; b < a->n_buses; ++b) {
        int stated;
        const double bitrate = bus_bitrate(a, b, &stated);
        if (bus_load_percent(a, b, rate_hz, bitrate) > 90.0) mask |= 1u << b;
    }
    return mask;
}

/* The highest rate within 90 % of bus b. */
static double bus_highest_rate(const app *a, int b)
{
    int stated;
    double per_s;
    const double bitrate = bus_bitrate(a, b, &stated);
    return (0.9 - status_load_s(&a->bus[b], bitrate, &per_s)) / bus_cycle_s(a, b, bitrate);
}

/* One line per bus: its load at rate_hz and its highest rate within 90 %;
 * with several buses, the arm's highest rate (the lowest of theirs). */
static void print_bus_loads(const app *a, double rate_hz)
{
    char label[64];
    double highest = 0.0;
    int b;
    for (b = 0; b < a->n_buses; ++b) {
        int stated;
        int dstated;
        bus_cost cost;
        const double bitrate = bus_bitrate(a, b, &stated);
        const double dbitrate = bus_data_bitrate(a, b, bitrate, &dstated);
        const double load = bus_load_percent(a, b, rate_hz, bitrate);
        bus_cycle_cost(&a->bus[b], &cost);
        if (a->n_buses > 1) {
            printf("bus load %s, joints %d-%d: ", bus_label(a, b, label, sizeof label), first_joint(a, b),
                   first_joint(a, b) + a->bus[b].n - 1);
        } else {
            printf("bus load: ");
        }
        if (cost.data_bits == 0u) {
            printf("%u frames, %u bits (worst-case stuffing) per cycle; at %.0f Hz and %.0f kbit/s%s: %.1f %% "
                   "(limit 90 %%); the highest rate within 90 %%: %.0f Hz\n",
                   cost.frames, cost.nominal_bits, rate_hz, bitrate * 1e-3,
                   stated ? "" : " (assumed: the file states no bitrate)", load, bus_highest_rate(a, b));
        } else {
            printf("%u frames, %u bits at the nominal rate and %u in CAN FD data phases (worst-case stuffing) per "
                   "cycle; at %.0f Hz, %.0f kbit/s%s and data %.0f kbit/s%s: %.1f %% (limit 90 %%); the highest rate "
                   "within 90 %%: %.0f Hz\n",
                   cost.frames, cost.nominal_bits, cost.data_bits, rate_hz, bitrate * 1e-3,
                   stated ? "" : " (assumed: the file states no bitrate)", dbitrate * 1e-3,
                   dstated ? "" : " (assumed: the file states no data_bitrate)", load, bus_highest_rate(a, b));
        }
        {
            double per_s;
            const double st = status_load_s(&a->bus[b], bitrate, &per_s);
            if (per_s > 0.0)
                printf("  with the MyActuator status reads: %.0f frames/s, %.2f %% of the bus, in the load above\n",
                       per_s, 100.0 * st);
        }
        if ((b == 0) || (bus_highest_rate(a, b) < highest)) highest = bus_highest_rate(a, b);
    }
    if (a->n_buses > 1) {
        printf("bus load: one cycle serves every bus, so the arm's highest rate within 90 %% is the lowest of "
               "theirs: %.0f Hz\n", highest);
    }
}

/* --check: which joints' drive ranges are read at the start. */
static void print_range_checks(app *a)
{
    char buf[32];
    int j;
    int n_verify = 0;
    for (j = 0; j < a->model.n; ++j) {
        if ((a->busconfig.n_joints > j) && a->busconfig.joint_verify[j]) n_verify++;
    }
    if (n_verify > 0) {
        printf("range check: at the start, PMAX, VMAX, TMAX of the Damiao drives of");
        for (j = 0; j < a->model.n; ++j) {
            if ((a->busconfig.n_joints > j) && a->busconfig.joint_verify[j]) printf(" %s", joint_name(a, j, buf, sizeof buf));
        }
        printf(" are read (register protocol) and compared with their tables; a difference refuses the run "
               "(verify_ranges)\n");
    } else {
        printf("range check: none (no mit-damiao joint, or verify_ranges = no)\n");
    }
}

/* --check: the resolved configuration, as the run would use it. */
static int print_check(app *a, const options *o)
{
    char buf[32];
    char label[64];
    const unsigned over = overloaded_buses(a, o->rate);
    int j;
    int b;
    printf("model: %s, %d joints; rate %.0f Hz; ", o->model_file ? o->model_file : o->robot, a->model.n, o->rate);
    if (a->n_buses == 1) {
        printf("interface %s%s\n", a->ifname[0], a->fd_bus[0] ? " (CAN FD)" : "");
    } else {
        printf("%d buses:", a->n_buses);
        for (b = 0; b < a->n_buses; ++b) {
            printf("%s %s%s joints %d-%d", (b > 0) ? ";" : "", bus_label(a, b, label, sizeof label),
                   a->fd_bus[b] ? " (CAN FD)" : "", first_joint(a, b), first_joint(a, b) + a->bus[b].n - 1);
        }
        printf("\n");
    }
    printf("%-3s %-14s %-10s %-6s %-6s %5s %4s %9s %8s  %s\n", "j", "name", "protocol", "id", "reply", "gear", "dir",
           "limit Nm", "stale ms", "ranges");
    for (j = 0; j < a->model.n; ++j) {
        const mdyn_can_joint_config *c = joint_config(a, j);
        const mdyn_joint *mj = &a->model.joint[j];
        printf("%-3d %-14s %-10s 0x%03x  ", j, joint_name(a, j, buf, sizeof buf), mdyn_busconfig_protocol_name(c->protocol),
               (unsigned)c->node_id);
        if ((c->protocol == MDYN_CAN_PROTO_MIT) || (c->protocol == MDYN_CAN_PROTO_MIT_DAMIAO)) {
            printf("0x%03x ", (unsigned)c->reply_id);
        } else {
            printf("%-6s", "-");
        }
        printf("%5g %+4d %9g %8.1f  ", mdyn_real_to_double(c->gear_ratio), (int)c->direction,
               mdyn_real_to_double(c->torque_limit), (double)c->stale_after_us * 1e-3);
        if ((c->protocol == MDYN_CAN_PROTO_MIT) || (c->protocol == MDYN_CAN_PROTO_MIT_DAMIAO) ||
            (c->protocol == MDYN_CAN_PROTO_ROBSTRIDE)) {
            printf("P %g..%g rad, V %g..%g rad/s, T %g..%g Nm", mdyn_real_to_double(c->mit_range.p_min),
                   mdyn_real_to_double(c->mit_range.p_max), mdyn_real_to_double(c->mit_range.v_min),
                   mdyn_real_to_double(c->mit_range.v_max), mdyn_real_to_double(c->mit_range.t_min),
                   mdyn_real_to_double(c->mit_range.t_max));
        }
        printf("; model limits q %g..%g, tau %g\n", mdyn_real_to_double(mj->q_min), mdyn_real_to_double(mj->q_max),
               mdyn_real_to_double(mj->tau_max));
    }
    printf("plausibility (a frame that fails is dropped; 'safe' also faults the joint):\n");
    for (j = 0; j < a->model.n; ++j) {
        const mdyn_joint_plausibility *p = &a->plausibility[j];
        const uint8_t given = (a->busconfig.n_joints > j) ? a->busconfig.plausibility_set[j] : 0u;
        printf("%-3d %-14s position ", j, joint_name(a, j, buf, sizeof buf));
        if (mdyn_lt(p->position_min, p->position_max)) {
            printf("%g..%g", mdyn_real_to_double(p->position_min), mdyn_real_to_double(p->position_max));
        } else {
            printf("unchecked");
        }
        printf(" (%s) +- %g rad (%s); jump above ", (given & MDYN_BUSCONFIG_SET_RANGE) ? "file" : "model",
               mdyn_real_to_double(p->position_margin), (given & MDYN_BUSCONFIG_SET_MARGIN) ? "file" : "default");
        if (mdyn_gt(p->max_velocity, MDYN_REAL_C(0.0))) {
            printf("%g rad/s", mdyn_real_to_double(p->max_velocity));
        } else {
            printf("unchecked");
        }
        printf(" (%s); temperature above %u C (%s); on implausible: %s (%s)\n",
               (given & MDYN_BUSCONFIG_SET_VMAX) ? "file" : "default: the motor's V range", (unsigned)p->temperature_max,
               (given & MDYN_BUSCONFIG_SET_TEMP) ? "file" : "default", p->action ? "safe" : "ignore",
               (given & MDYN_BUSCONFIG_SET_ACTION) ? "file" : "default");
    }
    printf("torque (joint torque = scale x the motor's torque + offset; the model's lines win over the bus file's):\n");
    for (j = 0; j < a->model.n; ++j) {
        const mdyn_can_joint_config *c = (o->config_path != NULL) ? &a->busconfig.joint[j] : &a->joints[j];
        const uint8_t given = (a->busconfig.n_joints > j) ? a->busconfig.torque_set[j] : 0u;
        char src[2][96];
        int k;
        for (k = 0; k < 2; ++k) {
            const int mline = k ? a->model_torque.offset_line[j] : a->model_torque.scale_line[j];
            const int fgiven = (given & (k ? MDYN_BUSCONFIG_SET_TOFFSET : MDYN_BUSCONFIG_SET_TSCALE)) != 0;
            const unsigned long fline = (a->busconfig.n_joints > j) ? a->busconfig.torque_line[j][k] : 0u;
            if ((mline > 0) && fgiven) {
                snprintf(src[k], sizeof src[k], "model line %d; the bus file's %g on line %lu overridden", mline,
                         k ? a->file_offset[j] : a->file_scale[j], fline);
            } else if (mline > 0) {
                snprintf(src[k], sizeof src[k], "model line %d", mline);
            } else if (fgiven) {
                snprintf(src[k], sizeof src[k], "bus file line %lu", fline);
            } else {
                snprintf(src[k], sizeof src[k], "default");
            }
        }
        printf("%-3d %-14s scale %g (%s), offset %g N m (%s)\n", j, joint_name(a, j, buf, sizeof buf),
               mdyn_real_to_double(c->torque_scale), src[0], mdyn_real_to_double(c->torque_offset), src[1]);
    }
    print_bus_loads(a, o->rate);
    print_range_checks(a);
    printf("start: enable every drive until it answers; re-enable lost drives every %.0f ms%s; sequence resend %u ms, "
           "timeout %u ms\n",
           o->reenable_ms, (o->reenable_ms <= 0.0) ? " (0: only once, at the start)" : "",
           (unsigned)(a->bus[0].retry_us / 1000u), (unsigned)(a->bus[0].sequence_timeout_us / 1000u));
    if (o->have_resume) {
        printf("resume: automatic after %.0f ms of fresh, enabled joints (--auto-resume)\n", o->resume_ms);
    } else {
        printf("resume: on the operator's request (SIGUSR1, or r + Enter), after 100 ms of fresh, enabled joints\n");
    }
    if ((over != 0u) && !o->allow_overload) {
        for (b = 0; b < a->n_buses; ++b) {
            int stated;
            if (!((over >> b) & 1u)) continue;
            fprintf(stderr, PROG ": --check: the bus load%s%s %.1f %% is above 90 %% at %.0f Hz (lower --rate, split "
                            "the joints over more buses, or --allow-overload)\n",
                    (a->n_buses > 1) ? " of " : "", (a->n_buses > 1) ? bus_label(a, b, label, sizeof label) : "",
                    bus_load_percent(a, b, o->rate, bus_bitrate(a, b, &stated)), o->rate);
        }
        return 2;
    }
    printf("check: fine\n");
    return 0;
}

/* A joint as a person names it: its bus-file name, else "joint J". */
static const char *joint_name(const app *a, int j, char *buf, size_t size)
{
    if ((a->busconfig.n_joints > j) && (a->busconfig.joint_name[j][0] != '\0')) {
        return a->busconfig.joint_name[j];
    }
    snprintf(buf, size, "joint %d", j);
    return buf;
}

/* Drains bus b's listener: frames the bus would not take are tallied by ID. */
static void listen_unknown(app *a, int b)
{
    const mdyn_jointbus *bus = &a->bus[b];
    mdyn_can_frame f;
    int k;
    if (!a->listening[b]) return;
    while (mdyn_socketcan_receive(&a->listener[b], &f, 0) == 1) {
        int own = 0;
        if ((f.flags & MDYN_CAN_FLAG_ERR) != 0u) continue;
        if (mdyn_jointbus_find(bus, &f) >= 0) continue;
        for (k = 0; k < bus->n; ++k) { /* our own commands to MIT motors */
            const mdyn_can_joint_config *c = &bus->config[k];
            if (((c->protocol == MDYN_CAN_PROTO_MIT) || (c->protocol == MDYN_CAN_PROTO_MIT_DAMIAO)) &&
                ((f.flags & MDYN_CAN_FLAG_EXT) == 0u) && (f.id == c->node_id)) own = 1;
            if ((c->protocol == MDYN_CAN_PROTO_MIT_DAMIAO) && ((f.flags & MDYN_CAN_FLAG_EXT) == 0u) &&
                (f.id == MDYN_DAMIAO_REG_ID)) own = 1; /* the range check's register requests */
        }
        if (own) continue;
        /* one entry per ID and first byte: motors sharing a reply ID differ there */
        for (k = 0; k < a->n_seen; ++k) {
            if ((a->seen[k].id == f.id) && (a->seen[k].ext == ((f.flags & MDYN_CAN_FLAG_EXT) != 0u)) &&
                (a->seen[k].byte0 == ((f.len > 0u) ? f.data[0] : 0u))) break;
        }
        if ((k == a->n_seen) && (a->n_seen < SEEN_MAX)) {
            a->seen[k].id = f.id;
            a->seen[k].ext = (uint8_t)((f.flags & MDYN_CAN_FLAG_EXT) != 0u);
            a->seen[k].byte0 = (f.len > 0u) ? f.data[0] : 0u;
            a->seen[k].count = 0;
            a->n_seen++;
        }
        if (k < a->n_seen) a->seen[k].count++;
    }
}

/* The reasons of a joint's last refused frame, each with a leading space. */
static const char *implausible_words(const mdyn_joint_state *st, char *buf, size_t size)
{
    snprintf(buf, size, "%s%s%s%s", (st->implausible & MDYN_JOINT_IMPLAUSIBLE_JUMP) ? " a position jump" : "",
             (st->implausible & MDYN_JOINT_IMPLAUSIBLE_RANGE) ? " outside the position range" : "",
             (st->implausible & MDYN_JOINT_IMPLAUSIBLE_HOT) ? " over temperature" : "",
             (st->implausible & MDYN_JOINT_IMPLAUSIBLE_DUPLICATE) ? " two motors on one ID" : "");
    return buf;
}

/* Once a second during the start: which joints are missing, and for an
 * MIT joint, replies with its motor ID on another ID. */
static void report_waiting(app *a, uint64_t now)
{
    char buf[32];
    char ids[256];
    int j;
    int k;
    size_t used = 0;
    fprintf(stderr, PROG ": %.1f s: waiting for", (double)(now - a->t0) * 1e-6);
    for (j = 0; j < a->model.n; ++j) {
        int on_bus;
        const mdyn_jointbus *bus = bus_of(a, j, &on_bus);
        const mdyn_joint_state *st = &bus->joint[on_bus];
        if ((mdyn_jointbus_is_fresh(bus, on_bus, now) != 1) || (st->mode != MDYN_JOINT_ENABLED)) {
            char reason[96];
            fprintf(stderr, " %s (%s 0x%03x: %s%s%s)", joint_name(a, j, buf, sizeof buf),
                    mdyn_busconfig_protocol_name(bus->config[on_bus].protocol), (unsigned)bus->config[on_bus].node_id,
                    (st->rx_count == 0u) ? "no reply" : (st->mode == MDYN_JOINT_FAULT) ? "drive fault" : "not enabled",
                    (st->implausible != 0u) ? ", implausible feedback:" : "",
                    (st->implausible != 0u) ? implausible_words(st, reason, sizeof reason) : "");
        }
    }
    fprintf(stderr, "\n");
    for (j = 0; j < a->model.n; ++j) {
        int on_bus;
        const int b = bus_index(a, j, &on_bus);
        char line[256];
        if ((a->busconfig.n_joints > j) && a->busconfig.joint_verify[j] && (a->bus[b].verify != NULL) &&
            (mdyn_busconfig_describe_verify(&a->busconfig, &a->bus[b], on_bus, line, sizeof line) == 1)) {
            fprintf(stderr, PROG ": %s\n", line);
        }
    }
    for (j = 0; j < a->model.n; ++j) {
        const mdyn_can_joint_config *c = joint_config(a, j);
        const int damiao = (c->protocol == MDYN_CAN_PROTO_MIT_DAMIAO);
        if ((joint_state(a, j)->rx_count != 0u) || ((c->protocol != MDYN_CAN_PROTO_MIT) && !damiao)) continue;
        used = 0;
        ids[0] = '\0';
        for (k = 0; k < a->n_seen; ++k) {
            const seen_id *e = &a->seen[k];
            const int match = damiao ? ((e->byte0 & 0x0Fu) == (c->node_id & 0x0Fu)) : (e->byte0 == (c->node_id & 0xFFu));
            if (match && !e->ext && (used + 8 < sizeof ids)) {
                used += (size_t)snprintf(ids + used, sizeof ids - used, "%s0x%03x", used ? ", " : "", (unsigned)e->id);
            }
        }
        if (used > 0) {
            fprintf(stderr, PROG ": %s (motor 0x%03x): replies seen on %s, configured master 0x%03x\n",
                    joint_name(a, j, buf, sizeof buf), (unsigned)c->node_id, ids, (unsigned)c->reply_id);
        }
    }
    if (a->n_seen > 0) {
        fprintf(stderr, PROG ": frames on IDs no joint is configured for:");
        for (k = 0; k < a->n_seen; ++k) {
            unsigned count = 0;
            int m;
            int first = 1;
            for (m = 0; m < a->n_seen; ++m) {
                if ((a->seen[m].id == a->seen[k].id) && (a->seen[m].ext == a->seen[k].ext)) {
                    count += a->seen[m].count;
                    if (m < k) first = 0;
                }
            }
            if (first) fprintf(stderr, " 0x%0*x (%u frames)", a->seen[k].ext ? 8 : 3, (unsigned)a->seen[k].id, count);
        }
        fprintf(stderr, "\n");
    }
}

/* Why the arm is in the safe state, in words: "joint 2 (motor 0x003)
 * stale, no frame for 20.9 ms; ..." into buf, for the MDYN_GRAVCOMP_FAULT_*
 * bits fault and the joints of the mask fault_joints. */
static const char *fault_words_of(const app *a, uint32_t fault, uint32_t fault_joints, uint64_t now, char *buf,
                                  size_t size)
{
    char name[32];
    size_t used = 0;
    int j;
    buf[0] = '\0';
    if (fault & MDYN_GRAVCOMP_FAULT_NONFINITE) used += (size_t)snprintf(buf + used, size - used, "non-finite state or torque; ");
    if ((fault & MDYN_GRAVCOMP_FAULT_BUS_OFF) && (used < size)) {
        /* the bus or buses that went bus-off, by name (one of several buses
         * is what a person has to find) */
        int b, named = 0;
        char label[96];
        used += (size_t)snprintf(buf + used, size - used, "bus-off");
        for (b = 0; (b < a->n_buses) && (used < size); ++b) {
            const uint32_t n = a->bus[b].counters.bus_off;
            if (n == 0u) continue;
            used += (size_t)snprintf(buf + used, size - used, "%s %s (%u time%s)", named ? "," : " on",
                                     bus_label(a, b, label, sizeof label), (unsigned)n, (n == 1u) ? "" : "s");
            named = 1;
        }
        if (used < size) used += (size_t)snprintf(buf + used, size - used, "; ");
    }
    for (j = 0; (j < a->model.n) && (used < size); ++j) {
        const mdyn_joint_state *st = joint_state(a, j);
        const char *what;
        if (!((fault_joints >> j) & 1u)) continue;
        what = (st->mode == MDYN_JOINT_FAULT) ? "drive fault" : (st->mode == MDYN_JOINT_LOST) ? "lost (not heard)"
             : (st->mode != MDYN_JOINT_ENABLED) ? "not enabled" : "stale";
        used += (size_t)snprintf(buf + used, size - used, "%s (motor 0x%03x) %s", joint_name(a, j, name, sizeof name),
                                 (unsigned)joint_config(a, j)->node_id, what);
        if ((used < size) && (st->feedback_count > 0u) && (now > st->last_feedback_us)) {
            used += (size_t)snprintf(buf + used, size - used, ", last frame %.1f ms ago",
                                     (double)(now - st->last_feedback_us) * 1e-3);
        } else if (used < size) {
            used += (size_t)snprintf(buf + used, size - used, ", never heard");
        }
        if ((used < size) && (st->mode != MDYN_JOINT_ENABLED) && (st->implausible != 0u)) {
            /* a joint faulted for it, or one that never got enabled because
             * every enable ended in that fault (two motors on its ID at the
             * start): the reason in words, not just "not enabled" */
            char reason[96];
            used += (size_t)snprintf(buf + used, size - used, ", %simplausible feedback:%s",
                                     (st->mode == MDYN_JOINT_FAULT) ? "" : "last ", implausible_words(st, reason, sizeof reason));
        }
        if ((used < size) && (st->drive_error != 0u)) {
            used += (size_t)snprintf(buf + used, size - used, ", drive error 0x%x", (unsigned)st->drive_error);
        }
        if (used < size) used += (size_t)snprintf(buf + used, size - used, "; ");
    }
    if ((used >= 2) && (used < size)) buf[used - 2] = '\0';
    return buf;
}

/* Why the controller is in the safe state, in words (fault_words_of). */
static const char *fault_words(const app *a, uint64_t now, char *buf, size_t size)
{
    return fault_words_of(a, a->gc.fault, a->gc.fault_joints, now, buf, size);
}


static int start_controller(app *a, const options *o)
{
    mdyn_gravcomp_config cfg;
    int rc;
    int j;
    mdyn_gravcomp_config_default(&cfg);
    a->period_us = (uint64_t)(1e6 / o->rate + 0.5);
    cfg.period_us = (uint32_t)a->period_us;
    cfg.torque_slew = mdyn_real_from_double(o->slew);
    cfg.friction_gain = mdyn_real_from_double(o->friction_gain);
    cfg.safe_damping = mdyn_real_from_double(o->damping);
    if (o->have_resume) {
        cfg.auto_resume = 1;
        cfg.resume_after_us = (uint32_t)(o->resume_ms * 1000.0);
    }
    cfg.reenable_interval_us = (uint32_t)(o->reenable_ms * 1000.0);
    rc = mdyn_gravcomp_init_buses(&a->gc, &a->model, a->bus, a->n_buses, &cfg);
    if (rc != MDYN_OK) {
        fprintf(stderr, PROG ": controller: %s\n", mdyn_can_strerror(rc));
        return -1;
    }
    if (o->csv_path != NULL) {
        a->csv = fopen(o->csv_path, "w");
        if (a->csv == NULL) {
            fprintf(stderr, PROG ": --csv %s: %s\n", o->csv_path, strerror(errno));
            return -1;
        }
        fprintf(a->csv, "t");
        for (j = 0; j < a->model.n; ++j) fprintf(a->csv, ",q%d", j);
        for (j = 0; j < a->model.n; ++j) fprintf(a->csv, ",tau%d", j);
        fprintf(a->csv, ",fault,age_max_us\n");
    }
    if (o->events_path != NULL) {
        a->events = fopen(o->events_path, "w");
        if (a->events == NULL) {
            fprintf(stderr, PROG ": --events %s: %s\n", o->events_path, strerror(errno));
            return -1;
        }
        fprintf(a->events, "t_us,event,reason,joints,age_us\n");
    }
    /* Warm-up of the compute path: emulated machines translate code on
     * first use, which would otherwise stall the first cycles. */
    {
        static mdyn_data scratch;
        mdyn_real q[MDYN_MAX_DOF] = {0};
        mdyn_real g[MDYN_MAX_DOF];
        int k;
        for (k = 0; k < 2000; ++k) {
            q[k % a->model.n] = mdyn_real_from_double((0.001 * k));
            (void)mdyn_gravity(&a->model, &scratch, q, g);
        }
    }
    return 0;
}

static void log_cycle(app *a, const options *o, uint64_t now)
{
    mdyn_real q[MDYN_MAX_DOF];
    uint64_t age = 0;
    int j;
    if ((a->csv == NULL) || ((a->cycles % (o->rate > 999 ? 5u : 1u)) != 0u)) return;
    for (j = 0; j < a->n_buses; ++j) (void)mdyn_jointbus_read(&a->bus[j], &q[first_joint(a, j)], NULL, NULL);
    fprintf(a->csv, "%.6f", (double)(now - a->t0) * 1e-6);
    for (j = 0; j < a->model.n; ++j) fprintf(a->csv, ",%.6f", mdyn_real_to_double(q[j]));
    for (j = 0; j < a->model.n; ++j) fprintf(a->csv, ",%.4f", mdyn_real_to_double(a->gc.tau_last[j]));
    for (j = 0; j < a->model.n; ++j) {
        const uint64_t last = joint_state(a, j)->last_feedback_us;
        const uint64_t joint_age = ((last > 0) && (now > last)) ? now - last : 0;
        if (joint_age > age) age = joint_age;
    }
    fprintf(a->csv, ",%u,%llu\n", a->gc.fault, (unsigned long long)age);
}

static void print_status(const app *a, uint64_t now, uint32_t cycles_since)
{
    const mdyn_jointbus_counters total = total_counters(a);
    const mdyn_jointbus_counters *c = &total;
    printf("\rt %6.2f s  rate %6.0f Hz  latency %5u us  fault %-5s tau0 %7.3f  rx %u unknown %u bad %u",
           (double)(now - a->t0) * 1e-6, (double)cycles_since * 2.0, a->gc.stats.latency_us,
           a->gc.fault ? "SAFE" : "ok", mdyn_real_to_double(a->gc.tau_last[0]), c->rx_decoded, c->unknown_id,
           c->bad_length + c->bad_value + c->bad_flags);
    fflush(stdout);
}

/* One line of --events: reason and joints are bit masks
 * (MDYN_GRAVCOMP_FAULT_*, bit j = joint j), age_us a time span; but
 * calibration_pose gives the number of poses measured as joints, and
 * calibration_failed its MDYN_CALIB_FAULT_* bits as reason. */
static void log_event(app *a, uint64_t t_us, const char *event, uint32_t reason, uint32_t joints, uint64_t age_us)
{
    if (a->events == NULL) return;
    fprintf(a->events, "%llu,%s,0x%x,0x%x,%llu\n", (unsigned long long)t_us, event, (unsigned)reason, (unsigned)joints,
            (unsigned long long)age_us);
    /* as it happens: a script waiting for an event (the demo, for
     * calibration_done) sees it now; events are rare, one write each */
    fflush(a->events);
}

/* After a step: a latched fault is logged with the age, at the moment the
 * safe command went out, of the last frame of the joints that caused it
 * (the oldest one); the fault's end is logged as a resume. */
static void log_fault_edges(app *a, uint32_t *fault_prev, uint32_t *faults_prev, uint32_t *missed_prev)
{
    const mdyn_gravcomp *gc = &a->gc;
    uint64_t t_sent;
    if (a->events == NULL) return; /* no clock read in the loop when nothing is logged */
    t_sent = now_us();
    if ((gc->stats.faults != *faults_prev) || ((gc->fault & ~*fault_prev) != 0u)) {
        uint64_t age = 0;
        int j;
        for (j = 0; j < a->model.n; ++j) {
            const uint64_t last = joint_state(a, j)->last_feedback_us;
            if (((gc->fault_joints >> j) & 1u) && (last > 0) && (t_sent > last) && (t_sent - last > age)) {
                age = t_sent - last;
            }
        }
        log_event(a, t_sent, "fault", gc->fault, gc->fault_joints, age);
    }
    if ((*fault_prev != 0u) && (gc->fault == 0u)) log_event(a, t_sent, "resume", 0u, 0u, 0u);
    if (gc->stats.missed_deadlines != *missed_prev) log_event(a, t_sent, "missed_deadline", 0u, 0u, 0u);
    *fault_prev = gc->fault;
    *faults_prev = gc->stats.faults;
    *missed_prev = gc->stats.missed_deadlines;
}

/* r + Enter on a terminal asks for a resume (checked only while the arm is
 * held safe without --auto-resume: no system call per cycle otherwise). */
static int operator_typed_resume(app *a)
{
    struct pollfd p;
    char line[64];
    if ((a->gc.fault == 0u) || a->gc.config.auto_resume || !a->started || !isatty(0)) return 0;
    p.fd = 0;
    p.events = POLLIN;
    p.revents = 0;
    if ((poll(&p, 1, 0) != 1) || (fgets(line, sizeof line, stdin) == NULL)) return 0;
    return (line[0] == 'r') ? 1 : 0;
}

/* The safe state's edges, in words, on stderr: a person at the arm needs
 * to know that it is not held, why, and how it comes back. */
static void report_edge(app *a, const options *o, uint32_t fault_before, uint64_t now)
{
    char why[512];
    const double t = (double)(now - a->t0) * 1e-6;
    if ((fault_before != 0u) && (a->gc.fault == 0u)) {
        if (!a->started) {
            fprintf(stderr, PROG ": %.2f s: every joint enabled and fresh: compensating\n", t);
            a->started = 1;
            a->start_safe_cycles = a->gc.stats.safe_cycles;
            int b;
            for (b = 0; b < a->n_buses; ++b) {
                if (a->listening[b]) mdyn_socketcan_close(&a->listener[b]);
                a->listening[b] = 0;
            }
        } else {
            fprintf(stderr, PROG ": %.2f s: resumed compensating\n", t);
        }
    } else if (a->started && ((a->gc.fault & ~fault_before) != 0u)) {
        fprintf(stderr, PROG ": %.2f s: SAFE STATE: %s; %s\n", t, fault_words(a, now, why, sizeof why),
                o->have_resume ? "resumes by itself once every joint is enabled and fresh (--auto-resume)"
                               : "resume with r + Enter, or kill -USR1 <pid>, once every joint is back");
    }
}

/* Starts the range check of every joint the bus file asks it for
 * (verify_ranges; mit-damiao joints by default). */
static int start_range_checks(app *a, uint64_t now)
{
    int j;
    for (j = 0; j < a->busconfig.n_joints; ++j) {
        if (a->busconfig.joint_verify[j]) {
            int k;
            const int b = bus_index(a, j, &k);
            /* each bus's checks in its part of a->verify (the bus keeps the array) */
            const int rc = mdyn_jointbus_verify_start(&a->bus[b], &a->verify[first_joint(a, b)], k, now);
            if (rc != MDYN_OK) {
                fprintf(stderr, PROG ": range check of joint %d: %s\n", j, mdyn_can_strerror(rc));
                return -1;
            }
        }
    }
    return 0;
}

/* One range as a person reads it: "P +-12.5 rad, V +-50 rad/s, T +-18 Nm". */
static void put_range(char *buf, size_t size, const mdyn_real v[3])
{
    snprintf(buf, size, "P +-%g rad, V +-%g rad/s, T +-%g Nm", mdyn_real_to_double(v[0]), mdyn_real_to_double(v[1]),
             mdyn_real_to_double(v[2]));
}

/* During the start: a drive whose ranges differ from its table refuses the
 * run (1), said with both ranges; a check without an answer starts again
 * (a drive powered later answers it then). */
static int range_checks(app *a, uint64_t now)
{
    int j;
    for (j = 0; j < a->busconfig.n_joints; ++j) {
        mdyn_jointbus_verify v;
        mdyn_real table[3];
        int k;
        const int b = bus_index(a, j, &k);
        if (!a->busconfig.joint_verify[j] || (a->bus[b].verify == NULL) ||
            (mdyn_jointbus_verify_status(&a->bus[b], k, &v, table) != MDYN_OK)) continue;
        if (v.state == MDYN_JOINT_VERIFY_MISMATCH) {
            char line[256];
            char drive[96];
            char tab[96];
            (void)mdyn_busconfig_describe_verify(&a->busconfig, &a->bus[b], k, line, sizeof line);
            put_range(drive, sizeof drive, v.drive);
            put_range(tab, sizeof tab, table);
            fprintf(stderr, PROG ": %s: %s: the drive's ranges are %s, table %s's %s; refusing to run (give the "
                            "joint the motor its drive is configured as, or set the drive's registers; verify_ranges "
                            "= no skips the check)\n",
                    a->config_path, line, drive, a->busconfig.joint_motor[j], tab);
            a->range_refused = 1;
        } else if (v.state == MDYN_JOINT_VERIFY_TIMEOUT) {
            (void)mdyn_jointbus_verify_start(&a->bus[b], NULL, k, now);
        } else if ((v.state == MDYN_JOINT_VERIFY_OK) && !a->range_ok[j]) {
            /* the enable the check held back (the controller's first one may
             * have come while it ran, and with --reenable-ms 0 it is the only one) */
            a->range_ok[j] = 1u;
            (void)mdyn_jointbus_enable(&a->bus[b], k, now);
        }
    }
    return a->range_refused;
}

/* The control loop at the fixed rate, until SIGINT or --duration. */
/* ---- --calibrate ---------------------------------------------------------- */

/* Why mdyn_calib_init refused, in words. */
static void print_calib_refusal(const app *a, const options *o, int rc)
{
    const mdyn_calib *c = &a->cal;
    char name[32];
    const int p = c->bad_pose;
    const int line = (!a->cal_generated && (p >= 0) && (p < a->pose_file.count)) ? a->pose_file.line[p] : 0;
    char where[320];
    if (line > 0) {
        snprintf(where, sizeof where, "%s:%d", o->poses_path, line);
    } else {
        snprintf(where, sizeof where, "pose %d", p);
    }
    switch (c->refusal) {
    case MDYN_CALIB_BAD_LIMITS:
        fprintf(stderr, PROG ": --calibrate: %s: %s: the pose -+ the approach of %.3f rad is beyond the joint's limits\n",
                where, joint_name(a, c->bad_joint, name, sizeof name), mdyn_real_to_double(c->cfg.approach));
        break;
    case MDYN_CALIB_BAD_NONFINITE:
        fprintf(stderr, PROG ": --calibrate: %s: not finite\n", where);
        break;
    case MDYN_CALIB_BAD_TORQUE:
        fprintf(stderr, PROG ": --calibrate: %s: %s: the model's holding torque there is above its torque limit\n", where,
                joint_name(a, c->bad_joint, name, sizeof name));
        break;
    case MDYN_CALIB_BAD_TOO_FEW:
        fprintf(stderr, PROG ": --calibrate: %d poses give fewer equations than the fit has unknowns: give more poses\n",
                a->cal_n_poses);
        break;
    case MDYN_CALIB_BAD_TOO_MANY:
        fprintf(stderr, PROG ": --calibrate: %d poses, at most %d\n", a->cal_n_poses, MDYN_CALIB_MAX_POSES);
        break;
    default:
        fprintf(stderr, PROG ": --calibrate: %s\n", mdyn_strerror(rc));
        break;
    }
}

/* Sets the sequence up before the bus runs: its settings, the poses (from
 * --poses, or generated), and mdyn_calib_init's checks; 0 or -1 (said). */
static int prepare_calibration(app *a, const options *o)
{
    mdyn_calib_config cfg;
    int rc, j, k;
    char err[512];
    /* the counts first: the loop below reads one value per joint */
    if (((o->n_calib_kp > 1) && (o->n_calib_kp != a->model.n)) || ((o->n_calib_kd > 1) && (o->n_calib_kd != a->model.n))) {
        fprintf(stderr, PROG ": --calibrate-%s has %d values: give one (every joint) or %d\n",
                ((o->n_calib_kp > 1) && (o->n_calib_kp != a->model.n)) ? "kp" : "kd",
                ((o->n_calib_kp > 1) && (o->n_calib_kp != a->model.n)) ? o->n_calib_kp : o->n_calib_kd, a->model.n);
        return -1;
    }
    rc = mdyn_calib_config_default(&cfg, &a->model);
    if (rc != MDYN_OK) {
        fprintf(stderr, PROG ": --calibrate: the calibration's defaults for %s: %s\n",
                (o->model_file != NULL) ? o->model_file : o->robot, mdyn_strerror(rc));
        return -1;
    }
    for (j = 0; j < a->model.n; ++j) {
        const mdyn_can_joint_config *jc = joint_config(a, j);
        const double limit = mdyn_real_to_double(jc->torque_limit);
        if ((limit > 0.0) && (limit < mdyn_real_to_double(cfg.torque_limit[j]))) cfg.torque_limit[j] = jc->torque_limit;
        if (o->n_calib_kp > 0) cfg.kp[j] = mdyn_real_from_double(o->calib_kp[(o->n_calib_kp == 1) ? 0 : j]);
        if (o->n_calib_kd > 0) cfg.kd[j] = mdyn_real_from_double(o->calib_kd[(o->n_calib_kd == 1) ? 0 : j]);
    }
    cfg.max_velocity = mdyn_real_from_double(o->have_calib_speed ? o->calib_speed : 0.8);
    cfg.max_accel = mdyn_real_from_double(2.5 * mdyn_real_to_double(cfg.max_velocity));
    cfg.drive_pd = ((o->calib_hold != NULL) && (strcmp(o->calib_hold, "drive") == 0)) ? 1u : 0u;
    cfg.safe_damping = mdyn_real_from_double(o->damping);
    cfg.drive_pd = ((o->calib_hold != NULL) && (strcmp(o->calib_hold, "drive") == 0)) ? 1u : 0u;
    if (o->poses_path != NULL) {
        rc = mdyn_poses_load(o->poses_path, &a->model, NULL, &a->pose_file, err, sizeof err);
        if (rc != MDYN_OK) {
            fprintf(stderr, PROG ": --poses %s\n", err);
            return -1;
        }
        if (a->pose_file.count > MDYN_CALIB_MAX_POSES) {
            fprintf(stderr, PROG ": --poses %s: %d poses, a calibration holds at most %d\n", o->poses_path,
                    a->pose_file.count, MDYN_CALIB_MAX_POSES);
            return -1;
        }
        a->cal_n_poses = a->pose_file.count;
        for (k = 0; k < a->cal_n_poses; ++k) {
            for (j = 0; j < a->model.n; ++j) a->cal_poses[k * a->model.n + j] = a->pose_file.q[k][j];
        }
    } else {
        a->cal_generated = 1;
        a->cal_n_poses = o->have_calib_poses ? (int)o->calib_poses : 12;
        rc = mdyn_calib_generate_poses(&a->model, &a->ident, &a->cal_data, &cfg, a->cal_n_poses, 12, 1u, a->cal_poses,
                                       &a->cal_cond);
        if (rc != MDYN_OK) {
            fprintf(stderr, PROG ": --calibrate: generating %d poses: %s%s\n", a->cal_n_poses, mdyn_strerror(rc),
                    (rc == MDYN_ERR_UNSUPPORTED) ? " (the fixed-point build does not fit: use a double or float build)" : "");
            return -1;
        }
    }
    rc = mdyn_calib_init(&a->cal, &a->model, &a->ident, &cfg, a->cal_poses, a->cal_n_poses);
    if (rc != MDYN_OK) {
        if (rc == MDYN_ERR_UNSUPPORTED) {
            fprintf(stderr, PROG ": --calibrate: %s (the fixed-point build does not fit: use a double or float build)\n",
                    mdyn_strerror(rc));
        } else {
            print_calib_refusal(a, o, rc);
        }
        return -1;
    }
    printf("calibration: %d poses %s", a->cal_n_poses, a->cal_generated ? "generated" : "from");
    if (a->cal_generated) {
        printf(" (design condition number %.1f)", mdyn_real_to_double(a->cal_cond));
    } else {
        printf(" %s", o->poses_path);
    }
    printf(", %d base parameters; torque scales fitted on joints", a->ident.nb);
    for (j = 0, k = 0; j < a->model.n; ++j) {
        if ((j == a->cal.reference) || a->cal.scale_unseen[j] || a->cal.scale_weak[j]) continue;
        printf("%s%d", k ? "," : " ", j);
        k = 1;
    }
    if (!k) printf(" none");
    printf(" (reference joint %d", a->cal.reference);
    for (j = 0; j < a->model.n; ++j) {
        if (a->cal.scale_unseen[j]) printf("; %d sees no gravity", j);
        if (a->cal.scale_weak[j]) printf("; %d too little torque", j);
    }
    printf("); the hold's PD ");
    if (cfg.drive_pd) {
        int in_drive = 0, in_software = 0;
        printf("in the drives of joints");
        for (j = 0; j < a->model.n; ++j) {
            int kb;
            const mdyn_jointbus *bus = bus_of(a, j, &kb);
            if (mdyn_jointbus_has_hold(bus, kb)) printf("%s%d", in_drive++ ? "," : " ", j);
        }
        if (!in_drive) printf(" none");
        for (j = 0; j < a->model.n; ++j) {
            int kb;
            const mdyn_jointbus *bus = bus_of(a, j, &kb);
            if (!mdyn_jointbus_has_hold(bus, kb)) printf("%s%d", in_software++ ? "," : ", in software on joints ", j);
        }
        printf("\n");
    } else {
        printf("in software\n");
    }
    fflush(stdout);
    a->cal_state = CAL_WAITING;
    return 0;
}

/* The report of a finished fit, on stdout. */
static void print_calib_report(const app *a, const double *scale_before)
{
    const mdyn_calib_result *r = &a->cal_res;
    char name[32];
    int j, k;
    printf("calibration: fitted %d poses (%d arrivals), condition number %.2f, residual rms %.4f N m, largest %.4f N m\n",
           r->n_poses, r->n_samples, mdyn_real_to_double(r->cond),
           sqrt(mdyn_real_to_double(r->rss) / (double)(r->n_poses * a->model.n)), mdyn_real_to_double(r->residual_max));
    printf("calibration: base parameters (combinations of link masses and first moments, kg and kg m):\n");
    for (k = 0; k < r->nb; ++k) {
        const double b0 = mdyn_real_to_double(r->beta_nominal[k]), b1 = mdyn_real_to_double(r->beta[k]);
        printf("  beta[%2d] nominal %10.5f identified %10.5f", k, b0, b1);
        if (fabs(b0) > 1e-9) printf("  change %+7.2f %%", 100.0 * (b1 - b0) / fabs(b0));
        printf("\n");
    }
    printf("calibration: torque scales (joint torque = scale x what the motor reports):\n");
    for (j = 0; j < a->model.n; ++j) {
        const double s = mdyn_real_to_double(r->scale[j]);
        printf("  %-12s %.4f x %.4f = %.4f  %s\n", joint_name(a, j, name, sizeof name), scale_before[j], s,
               scale_before[j] * s,
               r->scale_identified[j] ? "fitted"
               : r->scale_unseen[j]   ? "kept: sees no gravity"
               : r->scale_weak[j]     ? "kept: too little torque to fit"
                                      : "kept: the reference");
    }
    printf("calibration: residuals per pose, N m (joint 0 ..):\n");
    for (k = 0; k < r->n_poses; ++k) {
        printf("  pose %2d:", k);
        for (j = 0; j < a->model.n; ++j) printf(" %+.4f", mdyn_real_to_double(r->residual[k][j]));
        printf("\n");
    }
    printf("calibration: masses and centres of mass per link (kg; m in the link frame), nominal -> corrected:\n");
    for (j = 0; j < a->model.n; ++j) {
        const mdyn_inertia *l0 = &a->model.joint[j].link, *l1 = &a->corrected.joint[j].link;
        printf("  link %d: %.4f -> %.4f kg, c (%.4f %.4f %.4f) -> (%.4f %.4f %.4f)\n", j, mdyn_real_to_double(l0->mass),
               mdyn_real_to_double(l1->mass), mdyn_real_to_double(l0->com[0]), mdyn_real_to_double(l0->com[1]),
               mdyn_real_to_double(l0->com[2]), mdyn_real_to_double(l1->com[0]), mdyn_real_to_double(l1->com[1]),
               mdyn_real_to_double(l1->com[2]));
    }
}

/* After the last pose: the fit, the corrected model written to OUT with
 * the new torque scales, the report; 0, or -1 when the fit or the file
 * failed (said). */
/* The names of the calibrated model: the model's own, else the bus file's
 * joint names where the format takes them as one token, else none
 * (joint<i>). */
static void calibrated_names(const app *a, mdyn_model_text_names *names)
{
    int j;
    *names = a->model_names;
    for (j = 0; j < a->model.n; ++j) {
        const char *bus_name = (a->busconfig.n_joints > j) ? a->busconfig.joint_name[j] : "";
        if ((names->joint[j][0] == '\0') && mdyn_model_text_name_ok(bus_name)) {
            memcpy(names->joint[j], bus_name, strlen(bus_name) + 1);
        }
    }
}

static int finish_calibration(app *a, const options *o)
{
    static mdyn_model_text_names names;
    static mdyn_model_text_torque t;
    double scale_before[MDYN_MAX_DOF];
    char comment[512];
    FILE *f;
    int rc, j;
    rc = mdyn_calib_solve(&a->cal, &a->cal_res, &a->corrected);
    if (rc != MDYN_OK) {
        fprintf(stderr, PROG ": --calibrate: the fit failed: %s (condition number %.3g)\n", mdyn_strerror(rc),
                mdyn_real_to_double(a->cal_res.cond));
        return -1;
    }
    /* the new torque lines: the scale the bus applied times the fitted
     * factor (mdyn_calibrate.h); offsets as they were */
    t = a->model_torque;
    for (j = 0; j < a->model.n; ++j) {
        scale_before[j] = mdyn_real_to_double(joint_config(a, j)->torque_scale);
        t.scale[j] = scale_before[j] * mdyn_real_to_double(a->cal_res.scale[j]);
        t.offset[j] = mdyn_real_to_double(joint_config(a, j)->torque_offset);
        t.scale_line[j] = 1;
        t.offset_line[j] = (t.offset[j] != 0.0) ? 1 : 0;
    }
    t.any = 1;
    print_calib_report(a, scale_before);
    snprintf(comment, sizeof comment,
             "calibrated by gravcomp --calibrate from %s: %d poses, condition number %.2f, largest residual %.4f N m\n"
             "masses and centres of mass fitted (inertias kept); torque_scale = the bus's x the fitted factor",
             (o->model_file != NULL) ? o->model_file : o->robot, a->cal_res.n_poses,
             mdyn_real_to_double(a->cal_res.cond), mdyn_real_to_double(a->cal_res.residual_max));
    f = fopen(o->calibrate_out, "w");
    if (f == NULL) {
        fprintf(stderr, PROG ": --calibrate %s: %s (the report above has the figures)\n", o->calibrate_out, strerror(errno));
        return -1;
    }
    calibrated_names(a, &names);
    rc = mdyn_model_text_write_named(f, &a->corrected, &t, &names, comment);
    if ((fclose(f) != 0) || (rc != MDYN_OK)) {
        fprintf(stderr, PROG ": --calibrate %s: writing the model failed: %s\n", o->calibrate_out,
                (rc != MDYN_OK) ? mdyn_strerror(rc) : strerror(errno));
        return -1;
    }
    printf("calibration: corrected model written to %s (gravcomp --model %s)\n", o->calibrate_out, o->calibrate_out);
    fflush(stdout);
    return 0;
}

/* One cycle of the sequence; 1 when the run must end (failed, said). */
static int calibration_cycle(app *a, const options *o, uint64_t now)
{
    const double t = (double)(now - a->t0) * 1e-6;
    const int rc = mdyn_calib_step_buses(&a->cal, a->bus, a->n_buses, now);
    if ((rc < 0) && (a->cal.error != 0)) {
        char why[512];
        a->cal_state = CAL_FAILED;
        log_event(a, now, "calibration_failed", a->cal.fault, a->cal.fault_joints, 0u);
        if (rc == MDYN_CALIB_ERR_FAULT) {
            /* the bus's fault, in the words of the controller's checks:
             * the joints by name and what each one did */
            uint32_t fault = 0u;
            if (a->cal.fault & MDYN_CALIB_FAULT_STALE) fault |= MDYN_GRAVCOMP_FAULT_STALE;
            if (a->cal.fault & MDYN_CALIB_FAULT_NONFINITE) fault |= MDYN_GRAVCOMP_FAULT_NONFINITE;
            if (a->cal.fault & MDYN_CALIB_FAULT_BUS_OFF) fault |= MDYN_GRAVCOMP_FAULT_BUS_OFF;
            if (a->cal.fault & MDYN_CALIB_FAULT_DRIVE) fault |= MDYN_GRAVCOMP_FAULT_DRIVE;
            fprintf(stderr, PROG ": %.2f s: calibration stopped at pose %d of %d, SAFE STATE: %s\n", t,
                    a->cal.pose + 1, a->cal_n_poses, fault_words_of(a, fault, a->cal.fault_joints, now, why, sizeof why));
        } else {
            fprintf(stderr, PROG ": %.2f s: calibration stopped at pose %d of %d: %s\n", t, a->cal.pose + 1,
                    a->cal_n_poses,
                    (rc == MDYN_CALIB_ERR_NOT_SETTLED) ? "the pose did not settle in time"
                    : (rc == MDYN_CALIB_ERR_SATURATED) ? "a command hit its torque limit while averaging"
                                                       : mdyn_strerror(rc));
        }
        return 1;
    }
    if (a->cal.n_samples != a->cal_samples_seen) {
        a->cal_samples_seen = a->cal.n_samples;
        if ((a->cal.n_samples % 2) == 0) {
            log_event(a, now, "calibration_pose", 0u, (uint32_t)(a->cal.n_samples / 2), 0u);
            fprintf(stderr, PROG ": %.2f s: calibration: pose %d of %d measured\n", t, a->cal.n_samples / 2,
                    a->cal_n_poses);
        }
    }
    if ((rc == MDYN_CALIB_MEASURED) && (a->cal_state == CAL_RUNNING)) {
        if (finish_calibration(a, o) != 0) {
            a->cal_state = CAL_FAILED;
            log_event(a, now, "calibration_failed", 0u, 0u, 0u);
            return 1;
        }
        a->cal_state = CAL_DONE;
        log_event(a, now, "calibration_done", 0u, 0u, 0u);
        fprintf(stderr, PROG ": %.2f s: calibration done; holding the last pose until SIGINT%s\n", t,
                (o->duration > 0) ? " or the end of --duration" : "");
    }
    return 0;
}

static void run(app *a, const options *o)
{
    uint64_t next_us;
    uint64_t next_status_us;
    uint32_t cycles_at_status = 0;
    uint32_t fault_prev = a->gc.fault;
    uint32_t faults_prev = a->gc.stats.faults;
    uint32_t missed_prev = a->gc.stats.missed_deadlines;
    int payload_done = 0;
    int b;
    a->t0 = now_us();
    log_event(a, a->t0, "start", a->gc.fault, a->gc.fault_joints, 0u);
    if (start_range_checks(a, a->t0) != 0) {
        a->range_refused = 1;
        a->t_end = a->t0;
        return;
    }
    a->next_wait_report_us = a->t0 + 1000000u;
    for (b = 0; o->no_comp && (b < a->n_buses); ++b) {
        (void)mdyn_jointbus_enable(&a->bus[b], -1, a->t0); /* the controller enables otherwise */
    }
    next_us = a->t0;
    next_status_us = a->t0 + 500000u;
    while (!stop_requested && ((o->duration <= 0) || ((double)(now_us() - a->t0) * 1e-6 < o->duration))) {
        uint64_t now;
        sleep_until(next_us);
        for (b = 0; b < a->n_buses; ++b) (void)mdyn_jointbus_poll(&a->bus[b], 0, 256);
        now = now_us();
        if (interrupt_requested) {
            /* SIGINT during the calibration's moves stops them and leaves
             * the arm held where it is; otherwise (and a second time) it
             * ends the run */
            interrupt_requested = 0;
            if ((a->cal_state != CAL_RUNNING) || (mdyn_calib_hold(&a->cal) != MDYN_OK)) break;
            a->cal_state = CAL_HELD;
            log_event(a, now, "calibration_held", 0u, 0u, 0u);
            fprintf(stderr, PROG ": %.2f s: SIGINT: calibration stopped after %d of %d poses; holding the arm where it "
                    "is (SIGINT again: safe command and exit)\n", (double)(now - a->t0) * 1e-6, a->cal.n_samples / 2,
                    a->cal_n_poses);
        }
        if (resume_requested || operator_typed_resume(a)) {
            resume_requested = 0;
            (void)mdyn_gravcomp_request_resume(&a->gc);
            fprintf(stderr, PROG ": %.2f s: resume requested\n", (double)(now - a->t0) * 1e-6);
        }
        if ((o->payload.link >= 0) && !payload_done && ((double)(now - a->t0) * 1e-6 >= o->payload_at)) {
            const mdyn_real com[3] = {mdyn_real_from_double(o->payload.com[0]), mdyn_real_from_double(o->payload.com[1]),
                                      mdyn_real_from_double(o->payload.com[2])};
            const mdyn_real no_inertia[6] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0),
                                             MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
            const int rc = mdyn_gravcomp_set_payload(&a->gc, o->payload.link, mdyn_real_from_double(o->payload.mass), com,
                                                     no_inertia);
            if (rc != MDYN_OK) fprintf(stderr, PROG ": --payload: %s\n", mdyn_strerror(rc));
            log_event(a, now, "payload_told", 0u, 0u, 0u);
            payload_done = 1;
        }
        if (o->no_comp) {
            const mdyn_real zeros[MDYN_MAX_DOF] = {0};
            for (b = 0; b < a->n_buses; ++b) {
                (void)mdyn_jointbus_service(&a->bus[b], now); /* resends and timeouts of the drives' sequences */
                (void)mdyn_jointbus_send_torques(&a->bus[b], zeros);
            }
        } else if (a->cal_state >= CAL_RUNNING) {
            for (b = 0; b < a->n_buses; ++b) (void)mdyn_jointbus_service(&a->bus[b], now);
            if ((a->cal_state != CAL_FAILED) && (calibration_cycle(a, o, now) != 0)) break;
        } else {
            const uint32_t fault_before = a->gc.fault;
            const int rc = mdyn_gravcomp_step(&a->gc, now);
            if ((rc > 0) && ((uint32_t)rc > a->max_fault)) a->max_fault = (uint32_t)rc;
            log_fault_edges(a, &fault_prev, &faults_prev, &missed_prev);
            if (a->gc.fault != fault_before) report_edge(a, o, fault_before, now);
            if (!a->started && range_checks(a, now)) break;
            if (a->cal_state == CAL_WAITING) {
                /* the sequence starts from an arm that has been held, fault-free, for a moment */
                if (!a->started || (a->gc.fault != 0u)) {
                    a->cal_start_us = 0;
                } else if (a->cal_start_us == 0u) {
                    a->cal_start_us = now + CAL_HOLD_FIRST_US;
                } else if (now >= a->cal_start_us) {
                    a->cal_state = CAL_RUNNING;
                    log_event(a, now, "calibration_start", 0u, 0u, 0u);
                    fprintf(stderr, PROG ": %.2f s: calibration: moving through %d poses\n", (double)(now - a->t0) * 1e-6,
                            a->cal_n_poses);
                }
            }
            if (!a->started) {
                for (b = 0; b < a->n_buses; ++b) listen_unknown(a, b);
                if (now >= a->next_wait_report_us) {
                    report_waiting(a, now);
                    a->next_wait_report_us += 1000000u;
                }
            }
        }
        a->cycles++;
        log_cycle(a, o, now);
        if (o->status && (now >= next_status_us)) {
            print_status(a, now, a->cycles - cycles_at_status);
            cycles_at_status = a->cycles;
            next_status_us += 500000u;
        }
        next_us += a->period_us;
        if (next_us + 10u * a->period_us < now_us()) next_us = now_us(); /* far behind: resync */
    }
    a->t_end = now_us();
}

/* The safe command, then the drives' disable sequences (a few rounds). */
static void shut_down(app *a, const options *o)
{
    const uint64_t t_end = now_us() + 100000u;
    int pending = 1;
    int b;
    for (b = 0; b < a->n_buses; ++b) {
        (void)mdyn_jointbus_send_safe(&a->bus[b], mdyn_real_from_double(o->damping));
        (void)mdyn_jointbus_disable(&a->bus[b], -1, now_us());
    }
    while ((now_us() < t_end) && pending) {
        pending = 0;
        for (b = 0; b < a->n_buses; ++b) {
            if (mdyn_jointbus_service(&a->bus[b], now_us()) > 0) pending = 1;
            (void)mdyn_jointbus_poll(&a->bus[b], (a->n_buses > 1) ? 500u : 2000u, 64);
        }
    }
    if (o->status) printf("\n");
    if (a->csv != NULL) fclose(a->csv);
    if (a->events != NULL) {
        log_event(a, now_us(), "stop", a->gc.fault, a->gc.fault_joints, 0u);
        fclose(a->events);
    }
}

static void print_summary(const app *a, const options *o)
{
    const double elapsed = (double)(a->t_end - a->t0) * 1e-6;
    const mdyn_gravcomp_stats *s = &a->gc.stats;
    const mdyn_jointbus_counters total = total_counters(a);
    const mdyn_jointbus_counters *c = &total;
    const unsigned malformed = c->bad_length + c->bad_flags + c->bad_value;
    const unsigned implausible = c->implausible_jump + c->implausible_range + c->implausible_hot + c->implausible_duplicate;
    const unsigned anomalies = malformed + c->unknown_id + c->error_frames + c->rx_overruns + c->tx_failures;
    const uint32_t p50 = mdyn_gravcomp_latency_percentile(s, 500);
    const uint32_t p99 = mdyn_gravcomp_latency_percentile(s, 990);
    /* the safe cycles of the run proper: while waiting for the drives at
     * the start (a->start_safe_cycles) the arm was never held */
    const uint32_t start_safe = a->started ? a->start_safe_cycles : s->safe_cycles;
    if (o->summary_kv) {
        printf("cycles=%u rate_hz=%.1f compute_max_us=%u latency_p50_us=%u latency_p99_us=%u latency_max_us=%u "
               "safe_cycles=%u faults=%u resumes=%u missed_deadlines=%u rx=%u unknown_id=%u bad=%u "
               "error_frames=%u tx_failures=%u anomalies=%u implausible=%u\n",
               a->cycles, (double)a->cycles / elapsed, s->compute_max_us, p50, p99, s->latency_max_us,
               s->safe_cycles - start_safe, s->faults, s->resumes, s->missed_deadlines, c->rx_decoded, c->unknown_id,
               malformed, c->error_frames, c->tx_failures, anomalies, implausible);
    } else {
        printf("gravcomp: %u cycles in %.2f s (%.0f Hz), compute max %u us, latency p50 %u us p99 %u us max %u us\n"
               "          safe cycles %u, faults %u, resumes %u, missed deadlines %u; frames decoded %u,\n"
               "          unknown ID %u, malformed %u, error frames %u, tx failures %u; implausible frames:\n"
               "          %u jumps, %u out of range, %u over temperature, %u duplicate-reply windows\n",
               a->cycles, elapsed, (double)a->cycles / elapsed, s->compute_max_us, p50, p99, s->latency_max_us,
               s->safe_cycles - start_safe, s->faults, s->resumes, s->missed_deadlines, c->rx_decoded, c->unknown_id,
               malformed, c->error_frames, c->tx_failures, c->implausible_jump, c->implausible_range,
               c->implausible_hot, c->implausible_duplicate);
    }
}

int main(int argc, char **argv)
{
    options o;
    app *a = &the_app;
    const int parsed = parse_options(argc, argv, &o);
    if (parsed != 0) {
        if (parsed > 0) usage(stdout);
        return (parsed > 0) ? 0 : 2;
    }
    if (o.list_robots) return mdyn_options_list_robots(stdout);
    if ((o.calibrate_out == NULL) && ((o.poses_path != NULL) || o.have_calib_poses || o.have_calib_speed ||
                                      (o.n_calib_kp > 0) || (o.n_calib_kd > 0) || (o.calib_hold != NULL))) {
        fprintf(stderr, PROG ": --poses and --calibrate-* go with --calibrate OUT\n");
        return 2;
    }
    if ((o.calib_hold != NULL) && (strcmp(o.calib_hold, "software") != 0) && (strcmp(o.calib_hold, "drive") != 0)) {
        fprintf(stderr, PROG ": --calibrate-hold '%s': software or drive\n", o.calib_hold);
        return 2;
    }
    if ((o.calibrate_out != NULL) && (o.no_comp || (o.payload.link >= 0) || ((o.poses_path != NULL) && o.have_calib_poses))) {
        fprintf(stderr, PROG ": --calibrate: not with %s\n",
                o.no_comp ? "--no-comp" : (o.payload.link >= 0) ? "--payload (calibrate the arm alone)" : "both --poses and --calibrate-poses");
        return 2;
    }
    a->config_path = o.config_path;
    if ((load_model(a, &o) != 0) || (open_bus(a, &o) != 0)) return 2;
    if ((o.calibrate_out != NULL) && (prepare_calibration(a, &o) != 0)) {
        close_buses(a);
        return 2;
    }
    if (o.check) return print_check(a, &o);
    {
        const unsigned over = overloaded_buses(a, o.rate);
        int b;
        for (b = 0; (b < a->n_buses) && !o.allow_overload; ++b) {
            char label[64];
            int stated;
            const double bitrate = bus_bitrate(a, b, &stated);
            if (!((over >> b) & 1u)) continue;
            fprintf(stderr, PROG ": the bus load%s%s would be %.1f %% at %.0f Hz and %.0f kbit/s%s, above 90 %%: lower "
                            "--rate, split the joints over more buses, or --allow-overload (see --check)\n",
                    (a->n_buses > 1) ? " of " : "", (a->n_buses > 1) ? bus_label(a, b, label, sizeof label) : "",
                    bus_load_percent(a, b, o.rate, bitrate), o.rate, bitrate * 1e-3,
                    stated ? "" : " (assumed: the file states no bitrate)");
        }
        if ((over != 0u) && !o.allow_overload) {
            close_buses(a);
            return 2;
        }
    }
    if (start_controller(a, &o) != 0) {
        close_buses(a);
        return 2;
    }
    if (o.have_rt && (mdyn_options_realtime(PROG, (int)o.rt_priority) != 0)) {
        close_buses(a);
        return 2;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    signal(SIGUSR1, on_signal);
    run(a, &o);
    {
        /* How the run ended decides the exit status: a run that ends with
         * the arm not held is a failed run, said in words. */
        char why[512];
        const uint64_t t = now_us();
        int status = 0;
        if (a->range_refused) {
            status = 2;
        } else if (!o.no_comp && !a->started) {
            fprintf(stderr, PROG ": the run ended before compensation started: %s\n", fault_words(a, t, why, sizeof why));
            status = 1;
        } else if (!o.no_comp && (a->gc.fault != 0u)) {
            fprintf(stderr, PROG ": the run ended in the safe state: %s\n", fault_words(a, t, why, sizeof why));
            status = 1;
        } else if ((a->cal_state != CAL_OFF) && (a->cal_state != CAL_DONE)) {
            fprintf(stderr, PROG ": the run ended before the calibration was written (%d of %d poses measured)%s\n",
                    a->cal.n_samples / 2, a->cal_n_poses,
                    (a->cal_state == CAL_FAILED) ? ": it stopped (above)"
                    : (a->cal_state == CAL_HELD) ? ": interrupted (SIGINT)" : "");
            status = 1;
        }
        shut_down(a, &o);
        print_summary(a, &o);
        close_buses(a);
        return status;
    }
}
