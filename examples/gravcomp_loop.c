/*
 * gravcomp_loop.c - the smallest gravity-compensation loop over the joint-bus
 * API, as firmware or a host program writes it: a joint table, a transport,
 * mdyn_jointbus_init, mdyn_gravcomp_init, then per cycle poll - service -
 * step. Copy it and replace the three transport functions with your CAN
 * driver's (an MCU peripheral, or mdyn_socketcan_transport on Linux).
 *
 * So that it runs anywhere, the "bus" here is in memory and the motors are
 * the simulated arm of sim/ (three MIT-mode AK80-9 joints of the bundled
 * mit_arm3), on a simulated 1 kHz clock. It prints how far the arm moved in
 * 2 s: with compensation the arm holds, with --no-comp it falls.
 *
 *   cc gravcomp_loop.c $(pkg-config --cflags --libs mdyn-sim mdyn-control)
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mdyn/mdyn.h"
#include "mdyn/mdyn_gravcomp.h"
#include "mdyn/mdyn_jointbus.h"
#include "mdyn/mdyn_simarm.h"

/* ---- the transport: replace these three with your driver ---------------- */
#define QUEUE 64
typedef struct loopback {
    mdyn_simarm *arm;           /* the simulated motors at the other end */
    mdyn_can_frame rx[QUEUE];   /* their replies, waiting for receive() */
    unsigned head, tail;
    uint64_t now_us;            /* the clock */
} loopback;

static int bus_send(void *ctx, const mdyn_can_frame *f)
{
    loopback *b = (loopback *)ctx;
    mdyn_can_frame reply;
    (void)mdyn_simarm_advance(b->arm, b->now_us);
    if ((mdyn_simarm_handle_frame(b->arm, f, b->now_us, &reply) == 1) && (b->tail - b->head < QUEUE)) {
        reply.timestamp_us = b->now_us;
        b->rx[b->tail++ % QUEUE] = reply;
    }
    return MDYN_OK;
}

static int bus_receive(void *ctx, mdyn_can_frame *f, uint32_t timeout_us)
{
    loopback *b = (loopback *)ctx;
    (void)timeout_us; /* a real driver waits up to timeout_us */
    if (b->head == b->tail) return 0;
    *f = b->rx[b->head++ % QUEUE];
    return 1;
}

static uint64_t bus_now_us(void *ctx) { return ((loopback *)ctx)->now_us; }

/* ---- the application ---------------------------------------------------- */
static mdyn_model model;      /* what the controller believes */
static mdyn_model plant;      /* what the simulated arm is */
static mdyn_simarm arm;
static mdyn_jointbus bus;
static mdyn_gravcomp gc;
static loopback link_;

static int fail(const char *what, int rc)
{
    fprintf(stderr, "gravcomp_loop: %s: %s\n", what, mdyn_can_strerror(rc));
    return 1;
}

int main(int argc, char **argv)
{
    const int compensate = !((argc > 1) && (strcmp(argv[1], "--no-comp") == 0));
    const mdyn_real q0[3] = {MDYN_REAL_C(0.4), MDYN_REAL_C(-0.8), MDYN_REAL_C(0.3)};
    const mdyn_mit_range *ak80 = mdyn_mit_find_range(NULL, 0, "ak80-9");
    mdyn_can_joint_config joints[3];
    mdyn_simarm_config arm_cfg;
    mdyn_gravcomp_config cfg;
    const mdyn_can_transport transport = {&link_, bus_send, bus_receive, bus_now_us};
    double moved = 0.0;
    int rc;
    int j;

    /* The model and the joint table: motor IDs 1..3, replies on master ID 0. */
    if (((rc = mdyn_model_by_name("mit_arm3", &model)) != MDYN_OK) ||
        ((rc = mdyn_model_by_name("mit_arm3", &plant)) != MDYN_OK)) return fail("model", rc);
    for (j = 0; j < 3; ++j) {
        if ((rc = mdyn_can_joint_config_default(&joints[j], MDYN_CAN_PROTO_MIT, 1U + (uint32_t)j)) != MDYN_OK)
            return fail("joint", rc);
        joints[j].mit_range = *ak80;
        joints[j].torque_limit = ak80->t_max;
    }
    /* The other end of the bus (only because this sample has no motors). */
    mdyn_simarm_config_default(&arm_cfg, ak80);
    if ((rc = mdyn_simarm_init(&arm, &plant, &arm_cfg, q0)) != MDYN_OK) return fail("simulated arm", rc);
    link_.arm = &arm;

    /* The bus and the controller. */
    if ((rc = mdyn_jointbus_init(&bus, joints, 3, &transport)) != MDYN_OK) return fail("joint bus", rc);
    mdyn_gravcomp_config_default(&cfg);
    cfg.safe_damping = MDYN_REAL_C(1.0); /* brake, rather than let go, in the safe state */
    if ((rc = mdyn_gravcomp_init(&gc, &model, &bus, &cfg)) != MDYN_OK) return fail("controller", rc);

    /* Switch on: enable the drives, and wait until every joint has answered
     * before the first torque (the controller starts in the safe state). */
    (void)mdyn_jointbus_enable(&bus, -1, link_.now_us);
    for (j = 0; (j < 100) && (mdyn_gravcomp_clear_fault(&gc, link_.now_us) != MDYN_OK); ++j) {
        link_.now_us += 1000U;
        (void)mdyn_jointbus_service(&bus, link_.now_us);
        (void)mdyn_jointbus_poll(&bus, 0, 32);
    }
    if (gc.fault != 0U) {
        fprintf(stderr, "gravcomp_loop: the motors did not answer\n");
        return 1;
    }

    /* The 1 kHz loop: a timer interrupt in firmware. */
    for (long cycle = 0; cycle < 2000; ++cycle) {
        link_.now_us += 1000U;
        (void)mdyn_jointbus_poll(&bus, 0, 32);             /* feedback in */
        (void)mdyn_jointbus_service(&bus, link_.now_us);    /* enable sequences */
        if (compensate) {
            (void)mdyn_gravcomp_step(&gc, link_.now_us);    /* tau = G(q) out, or the safe command */
        } else {
            const mdyn_real zeros[3] = {MDYN_REAL_C(0.0), MDYN_REAL_C(0.0), MDYN_REAL_C(0.0)};
            (void)mdyn_jointbus_send_torques(&bus, zeros);
        }
        for (j = 0; j < 3; ++j) {
            const double d = fabs(mdyn_real_to_double(arm.q[j]) - mdyn_real_to_double(q0[j]));
            if (d > moved) moved = d;
        }
    }
    printf("gravcomp_loop: %s, 2 s at 1 kHz: the arm moved at most %.2g rad; %u safe cycles, %u frames in\n",
           compensate ? "compensated" : "no compensation", moved, gc.stats.safe_cycles, bus.counters.rx_decoded);
    return 0;
}
