/*
 * fw_dynamics.c - the dynamics core on a Cortex-M core (under qemu-system-arm
 * with -icount shift=0, or on a board with semihosting). For every bundled
 * robot it takes the model's const table (written on the host from the
 * double model, so no model is built on the target), computes gravity and
 * RNEA at the stored states and compares them with the host's double results
 * (fw_reference.h, written by gen_fw_reference.c), then measures the
 * instructions per call (SysTick, calibrated) and the stack each call uses
 * (stack painting). Prints one line per robot and "RESULT PASS" or
 * "RESULT FAIL"; the exit status follows.
 *
 * Tolerances, relative to the robot's largest |torque| over the states:
 * double 1e-12; float 1e-5; fixed point (Q16.16) 1e-4 for gravity and 1e-3
 * for RNEA (the firmware issue's targets; tests/accuracy measures the same
 * bounds over 10,000 states on the host).
 */
#include <stddef.h>
#include <stdint.h>

#include "mdyn/mdyn.h"
#include "mdyn/mdyn_cortexm.h"

typedef struct fw_robot {
    const char *name;
    const mdyn_model *model;
    const mdyn_real *q;
    const mdyn_real *qd;
    const mdyn_real *qdd;
    const double *gravity;
    const double *rnea;
} fw_robot;

#include "fw_reference.h"

#ifndef FW_CPU
#define FW_CPU "cortex-m"
#endif
/* Timing repeats every state this often. */
#define FW_REPEAT 4

#if MDYN_SCALAR_IS_DOUBLE
#define FW_TOL_G 1e-12
#define FW_TOL_R 1e-12
#define FW_SCALAR "double"
#elif MDYN_SCALAR_IS_FLOAT
#define FW_TOL_G 1e-5
#define FW_TOL_R 1e-5
#define FW_SCALAR "float"
#else
#define FW_TOL_G 1e-4
#define FW_TOL_R 1e-3
#define FW_SCALAR "fixed Q16.16"
#endif

static mdyn_model model;
static mdyn_data work;
static uint32_t per_tick_x1000; /* instructions per SysTick tick, x 1000 */

/* Instructions per call of f over every state (FW_REPEAT rounds). */
static uint32_t instructions(const fw_robot *r, int n, int rnea)
{
    mdyn_real out[MDYN_MAX_DOF];
    uint32_t t0;
    uint32_t t1;
    uint64_t ticks;
    int k;
    int s;
    mdyn_cm_ticks_start();
    t0 = mdyn_cm_ticks();
    for (k = 0; k < FW_REPEAT; ++k) {
        for (s = 0; s < FW_STATES; ++s) {
            if (rnea) {
                (void)mdyn_rnea(&model, &work, &r->q[s * n], &r->qd[s * n], &r->qdd[s * n], NULL, out);
            } else {
                (void)mdyn_gravity(&model, &work, &r->q[s * n], out);
            }
        }
    }
    t1 = mdyn_cm_ticks();
    ticks = (uint64_t)((t0 - t1) & 0xFFFFFFu);
    return (uint32_t)((ticks * per_tick_x1000 / 1000u) / (uint64_t)(FW_REPEAT * FW_STATES));
}

/* Stack bytes one call uses (painted below the caller's frame). */
static uint32_t stack_of(const fw_robot *r, int rnea)
{
    mdyn_real out[MDYN_MAX_DOF];
    uintptr_t mark;
    mdyn_cm_stack_paint();
    mark = mdyn_cm_sp();
    if (rnea) {
        (void)mdyn_rnea(&model, &work, r->q, r->qd, r->qdd, NULL, out);
    } else {
        (void)mdyn_gravity(&model, &work, r->q, out);
    }
    return mdyn_cm_stack_used_since(mark);
}

/* Largest error relative to the largest |reference| over all states. */
static double worst_error(const fw_robot *r, int n, int rnea, int *rc_out)
{
    double largest = 0.0;
    double worst = 0.0;
    int s;
    int j;
    *rc_out = MDYN_OK;
    for (s = 0; s < FW_STATES * n; ++s) {
        const double v = rnea ? r->rnea[s] : r->gravity[s];
        if (v > largest) largest = v;
        if (-v > largest) largest = -v;
    }
    for (s = 0; s < FW_STATES; ++s) {
        mdyn_real out[MDYN_MAX_DOF];
        const int rc = rnea ? mdyn_rnea(&model, &work, &r->q[s * n], &r->qd[s * n], &r->qdd[s * n], NULL, out)
                            : mdyn_gravity(&model, &work, &r->q[s * n], out);
        if (rc != MDYN_OK) *rc_out = rc;
        for (j = 0; j < n; ++j) {
            const double want = rnea ? r->rnea[s * n + j] : r->gravity[s * n + j];
            double e = mdyn_real_to_double(out[j]) - want;
            if (e < 0.0) e = -e;
            if (e > worst) worst = e;
        }
    }
    return (largest > 0.0) ? worst / largest : worst;
}

static void put_ppb(double rel)
{
    mdyn_cm_put_fixed(rel * 1e9, 3);
    mdyn_cm_puts(" ppb");
}

int main(void)
{
    int failed = 0;
    int i;
    per_tick_x1000 = mdyn_cm_calibrate();
    mdyn_cm_puts("fw_dynamics: " FW_CPU ", " FW_SCALAR ", SysTick ");
    mdyn_cm_put_fixed((double)per_tick_x1000 / 1000.0, 2);
    mdyn_cm_puts(" instructions per tick\n");
    if (per_tick_x1000 == 0u) {
        mdyn_cm_puts("fw_dynamics: SysTick does not count (run qemu with -icount shift=0)\nRESULT FAIL\n");
        return 1;
    }
    for (i = 0; i < FW_N_ROBOTS; ++i) {
        const fw_robot *r = &fw_robots[i];
        int rc_build;
        model = *r->model;
        rc_build = mdyn_model_check(&model);
        int rc_g = MDYN_OK;
        int rc_t = MDYN_OK;
        double eg;
        double et;
        int ok;
        if (rc_build != MDYN_OK) {
            mdyn_cm_puts(r->name);
            mdyn_cm_puts(": the model table is rejected: ");
            mdyn_cm_puts(mdyn_strerror(rc_build));
            mdyn_cm_puts("\n");
            failed = 1;
            continue;
        }
        eg = worst_error(r, model.n, 0, &rc_g);
        et = worst_error(r, model.n, 1, &rc_t);
        ok = (rc_g == MDYN_OK) && (rc_t == MDYN_OK) && (eg <= FW_TOL_G) && (et <= FW_TOL_R);
        if (!ok) failed = 1;
        mdyn_cm_puts(r->name);
        mdyn_cm_puts(": n ");
        mdyn_cm_put_u32((uint32_t)model.n);
        mdyn_cm_puts(", gravity error ");
        put_ppb(eg);
        mdyn_cm_puts(", rnea error ");
        put_ppb(et);
        mdyn_cm_puts(" (tolerances ");
        put_ppb(FW_TOL_G);
        mdyn_cm_puts(", ");
        put_ppb(FW_TOL_R);
        mdyn_cm_puts("); instructions per call: gravity ");
        mdyn_cm_put_u32(instructions(r, model.n, 0));
        mdyn_cm_puts(", rnea ");
        mdyn_cm_put_u32(instructions(r, model.n, 1));
        mdyn_cm_puts("; stack: gravity ");
        mdyn_cm_put_u32(stack_of(r, 0));
        mdyn_cm_puts(" B, rnea ");
        mdyn_cm_put_u32(stack_of(r, 1));
        mdyn_cm_puts(ok ? " B; PASS\n" : " B; FAIL\n");
    }
    mdyn_cm_puts("fw_dynamics: image text ");
    mdyn_cm_put_u32(mdyn_cm_text_bytes());
    mdyn_cm_puts(" B, data ");
    mdyn_cm_put_u32(mdyn_cm_data_bytes());
    mdyn_cm_puts(" B, bss ");
    mdyn_cm_put_u32(mdyn_cm_bss_bytes());
    mdyn_cm_puts(" B, stack ");
    mdyn_cm_put_u32(mdyn_cm_stack_size());
    mdyn_cm_puts(" B\n");
    mdyn_cm_puts(failed ? "RESULT FAIL\n" : "RESULT PASS\n");
    return failed;
}
