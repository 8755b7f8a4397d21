/*
 * calibrate.c - the gravity calibration sequence (mdyn_calibrate.h).
 */
#include "mdyn/mdyn_calibrate.h"

#define ZERO MDYN_REAL_C(0.0)
#define ONE MDYN_REAL_C(1.0)

/* Phases of a run (mdyn_calib.phase). */
#define PH_START 0
#define PH_MOVE 1
#define PH_SETTLE 2
#define PH_AVERAGE 3
#define PH_DONE 4
#define PH_HOLD 5 /* interrupted (mdyn_calib_hold): holds cal->to */

/* Newton square root for x >= 0 (used once per move, not per cycle):
 * start above the root, 40 steps reach the rounding from any start below
 * 1e12 (each step at least halves the excess while it is large). */
static mdyn_real calib_sqrt(mdyn_real x)
{
    mdyn_real y = mdyn_max(x, ONE);
    int i;
    if (!mdyn_gt(x, ZERO)) {
        return ZERO;
    }
    for (i = 0; i < 40; ++i) {
        y = mdyn_half(mdyn_add(y, mdyn_div(x, y)));
    }
    return y;
}

/* x[0..MDYN_MAX_DOF-1] = 0: arrays that callees fill for n joints */
static void zero_dof(mdyn_real *x)
{
    int j;
    for (j = 0; j < MDYN_MAX_DOF; ++j) {
        x[j] = ZERO;
    }
}

static int all_finite(const mdyn_real *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (mdyn_isfinite(x[i]) == 0) {
            return 0;
        }
    }
    return 1;
}

int mdyn_calib_config_default(mdyn_calib_config *cfg, const mdyn_model *model)
{
    int j;
    if ((cfg == NULL) || (model == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((model->n < 0) || (model->n > MDYN_MAX_DOF)) {
        return MDYN_ERR_TOO_MANY_JOINTS;
    }
    for (j = 0; j < MDYN_MAX_DOF; ++j) {
        const _Bool has_limit = (j < model->n) && mdyn_lt(model->joint[j].tau_max, MDYN_NO_LIMIT) &&
                                mdyn_gt(model->joint[j].tau_max, ZERO);
        cfg->kp[j] = MDYN_REAL_C(200.0);
        cfg->kd[j] = MDYN_REAL_C(4.0);
        cfg->torque_limit[j] = has_limit ? model->joint[j].tau_max : MDYN_REAL_C(50.0);
        cfg->scale_free[j] = 0U;
        cfg->scale_fixed[j] = ONE;
    }
    cfg->max_velocity = MDYN_REAL_C(0.4);
    cfg->max_accel = MDYN_REAL_C(1.0);
    cfg->approach = MDYN_REAL_C(0.05);
    cfg->settle_band = MDYN_REAL_C(0.002);
    cfg->settle_us = 300000U;
    cfg->average_us = 400000U;
    cfg->settle_timeout_us = 5000000U;
    cfg->scale_auto = 1U;
    cfg->reference = -1;
    cfg->safe_damping = ZERO;
    cfg->scale_min_torque = MDYN_REAL_C(3.0);
    cfg->drive_pd = 0U;
    return MDYN_OK;
}

static int check_config(const mdyn_calib_config *cfg, int n)
{
    int j;
    for (j = 0; j < n; ++j) {
        const mdyn_real v[3] = {cfg->kp[j], cfg->kd[j], cfg->torque_limit[j]};
        if (all_finite(v, 3) == 0) {
            return MDYN_ERR_NONFINITE_ARG;
        }
        if (mdyn_lt(v[0], ZERO) || mdyn_lt(v[1], ZERO) || !mdyn_gt(v[2], ZERO)) {
            return MDYN_ERR_BAD_ARG;
        }
    }
    {
        const mdyn_real v[6] = {cfg->max_velocity, cfg->max_accel, cfg->approach, cfg->settle_band,
                                cfg->safe_damping, cfg->scale_min_torque};
        if (all_finite(v, 6) == 0) {
            return MDYN_ERR_NONFINITE_ARG;
        }
        if (!mdyn_gt(v[0], ZERO) || !mdyn_gt(v[1], ZERO) || mdyn_lt(v[2], ZERO) || !mdyn_gt(v[3], ZERO) ||
            mdyn_lt(v[4], ZERO) || mdyn_lt(v[5], ZERO)) {
            return MDYN_ERR_BAD_ARG;
        }
    }
    if ((cfg->average_us == 0U) || (cfg->settle_timeout_us <= cfg->settle_us) || (cfg->reference < -1) ||
        (cfg->reference >= n) || (cfg->drive_pd > 1U)) {
        return MDYN_ERR_BAD_ARG;
    }
    return MDYN_OK;
}

/* What the fit's set-up needs (a run's, or pose generation's). */
typedef struct fit_setup {
    const mdyn_model *model;
    mdyn_ident *id;
    mdyn_data *data;
    const mdyn_calib_config *cfg;
    int n;
    uint8_t *unseen; /* n: scales asked for and not identifiable */
    uint8_t *weak;   /* n, or NULL: joints to leave out (too little torque); cleared where not applied */
    int reference;   /* the reference used, -1 none */
} fit_setup;

/* Of the free scales, those of weak joints (too little torque) are fixed
 * again; the weak flags stay only on those. */
static int drop_weak(fit_setup *fs, uint8_t *free_scale)
{
    int j;
    int dropped = 0;
    for (j = 0; j < fs->n; ++j) {
        if ((fs->weak != NULL) && (fs->weak[j] != 0U) && (free_scale[j] != 0U)) {
            free_scale[j] = 0U;
            dropped = 1;
        } else if (fs->weak != NULL) {
            fs->weak[j] = 0U;
        } else {
            /* nothing to drop */
        }
    }
    if (dropped == 0) {
        return MDYN_OK;
    }
    return mdyn_ident_set_scales(fs->id, fs->model, fs->data, free_scale, fs->cfg->scale_fixed);
}

/* With scale_auto: every joint but the reference free, the unseen ones
 * dropped (recorded in fs->unseen); the reference is the first that sees
 * gravity (set_scales says MDYN_ERR_BAD_ARG when the candidate does not)
 * unless the config names one. */
static int choose_scales_auto(fit_setup *fs)
{
    uint8_t free_scale[MDYN_MAX_DOF];
    const int first = (fs->cfg->reference >= 0) ? fs->cfg->reference : 0;
    const int last = (fs->cfg->reference >= 0) ? fs->cfg->reference : (fs->n - 1);
    int ref;
    int rc = MDYN_ERR_BAD_ARG;
    for (ref = first; (ref <= last) && (rc == MDYN_ERR_BAD_ARG); ++ref) {
        int j;
        int tries;
        for (j = 0; j < fs->n; ++j) {
            free_scale[j] = (uint8_t)((j == ref) ? 0U : 1U);
            fs->unseen[j] = 0U;
        }
        rc = mdyn_ident_set_scales(fs->id, fs->model, fs->data, free_scale, fs->cfg->scale_fixed);
        for (tries = 0; (tries < fs->n) && (rc == MDYN_ERR_RANK_DEFICIENT); ++tries) {
            for (j = 0; j < fs->n; ++j) {
                if (fs->id->scale_unseen[j] != 0U) {
                    fs->unseen[j] = 1U;
                    free_scale[j] = 0U;
                }
            }
            rc = mdyn_ident_set_scales(fs->id, fs->model, fs->data, free_scale, fs->cfg->scale_fixed);
        }
        fs->reference = (rc == MDYN_OK) ? ref : -1;
    }
    return (rc == MDYN_OK) ? drop_weak(fs, free_scale) : rc;
}

/* Sets up the fit: base parameters, scales. */
static int setup_fit(fit_setup *fs)
{
    int rc = mdyn_ident_init(fs->id, fs->model, fs->data);
    int j;
    for (j = 0; j < fs->n; ++j) {
        fs->unseen[j] = 0U;
    }
    fs->reference = -1;
    if (rc != MDYN_OK) {
        return rc;
    }
    if (fs->cfg->scale_auto != 0U) {
        return choose_scales_auto(fs);
    }
    return mdyn_ident_set_scales(fs->id, fs->model, fs->data, fs->cfg->scale_free, fs->cfg->scale_fixed);
}

static int refuse(mdyn_calib *cal, int why, int pose, int joint, int code)
{
    cal->refusal = why;
    cal->bad_pose = pose;
    cal->bad_joint = joint;
    return code;
}

/* Every pose within the limits (with the approach offset) and the torque
 * limits (nominal gravity). */
static int check_poses(mdyn_calib *cal)
{
    const mdyn_real d = cal->cfg.approach;
    mdyn_real g[MDYN_MAX_DOF];
    mdyn_real g_max[MDYN_MAX_DOF];
    int p;
    int j;
    zero_dof(g);
    zero_dof(g_max);
    for (p = 0; p < cal->n_poses; ++p) {
        const mdyn_real *q = &cal->poses[p * cal->n];
        for (j = 0; j < cal->n; ++j) {
            if (mdyn_isfinite(q[j]) == 0) {
                return refuse(cal, MDYN_CALIB_BAD_NONFINITE, p, j, MDYN_ERR_NONFINITE_Q);
            }
            if (mdyn_lt(mdyn_sub(q[j], d), cal->model->joint[j].q_min) ||
                mdyn_gt(mdyn_add(q[j], d), cal->model->joint[j].q_max)) {
                return refuse(cal, MDYN_CALIB_BAD_LIMITS, p, j, MDYN_ERR_BAD_ARG);
            }
        }
        if (mdyn_gravity(cal->model, &cal->data, q, g) != MDYN_OK) {
            return refuse(cal, MDYN_CALIB_BAD_NONFINITE, p, 0, MDYN_ERR_NONFINITE_RESULT);
        }
        for (j = 0; j < cal->n; ++j) {
            if (mdyn_gt(mdyn_abs(g[j]), cal->cfg.torque_limit[j])) {
                return refuse(cal, MDYN_CALIB_BAD_TORQUE, p, j, MDYN_ERR_BAD_ARG);
            }
            g_max[j] = mdyn_max(g_max[j], mdyn_abs(g[j]));
        }
    }
    for (j = 0; j < cal->n; ++j) {
        cal->scale_weak[j] = (uint8_t)(mdyn_lt(g_max[j], cal->cfg.scale_min_torque) ? 1U : 0U);
    }
    return MDYN_OK;
}

int mdyn_calib_init(mdyn_calib *cal, const mdyn_model *model, mdyn_ident *id, const mdyn_calib_config *cfg,
                    const mdyn_real *poses, int n_poses)
{
    int rc;
    if ((cal == NULL) || (model == NULL) || (id == NULL) || (cfg == NULL) || (poses == NULL)) {
        return MDYN_ERR_NULL;
    }
    cal->model = model;
    cal->id = id;
    cal->cfg = *cfg;
    cal->poses = poses;
    cal->n = model->n;
    cal->n_poses = n_poses;
    cal->refusal = MDYN_CALIB_BAD_NONE;
    cal->bad_pose = -1;
    cal->bad_joint = -1;
    cal->phase = PH_START;
    cal->pose = 0;
    cal->leg = 0;
    cal->error = MDYN_CALIB_ERR_FAULT; /* not runnable until init succeeds */
    cal->fault = 0U;
    cal->fault_joints = 0U;
    cal->clamped = 0U;
    cal->clamped_last = 0U;
    cal->hold_requested = 0U;
    cal->bus_off_seen = 0U;
    cal->n_samples = 0;
    cal->reference = -1;
    for (rc = 0; rc < MDYN_MAX_DOF; ++rc) {
        cal->scale_unseen[rc] = 0U;
        cal->scale_weak[rc] = 0U;
        cal->tau_cmd[rc] = ZERO;
    }
    rc = mdyn_model_check(model);
    if ((rc == MDYN_OK) && ((model->n < 1) || (model->n > MDYN_MAX_DOF) || (model->n > MDYN_JOINTBUS_MAX_JOINTS))) {
        rc = MDYN_ERR_TOO_MANY_JOINTS;
    }
    if (rc == MDYN_OK) {
        rc = check_config(cfg, model->n);
    }
    if (rc != MDYN_OK) {
        return rc;
    }
    if (n_poses > MDYN_CALIB_MAX_POSES) {
        return refuse(cal, MDYN_CALIB_BAD_TOO_MANY, n_poses, -1, MDYN_ERR_BAD_ARG);
    }
    if (n_poses < 1) {
        return refuse(cal, MDYN_CALIB_BAD_TOO_FEW, n_poses, -1, MDYN_ERR_TOO_FEW_POSES);
    }
    rc = check_poses(cal);
    if (rc == MDYN_OK) {
        fit_setup fs = {model, id, NULL, NULL, 0, NULL, NULL, -1};
        fs.data = &cal->data;
        fs.cfg = &cal->cfg;
        fs.n = cal->n;
        fs.unseen = cal->scale_unseen;
        fs.weak = cal->scale_weak;
        rc = setup_fit(&fs);
        cal->reference = fs.reference;
    }
    if ((rc == MDYN_OK) && ((n_poses * cal->n) < id->nu)) {
        rc = refuse(cal, MDYN_CALIB_BAD_TOO_FEW, n_poses, -1, MDYN_ERR_TOO_FEW_POSES);
    }
    if (rc == MDYN_OK) {
        cal->error = 0;
    }
    return rc;
}

/* The target of the current leg: p - d, p, p + d, p. */
static void leg_target(const mdyn_calib *cal, mdyn_real *to)
{
    const mdyn_real *p = &cal->poses[cal->pose * cal->n];
    const mdyn_real d = cal->cfg.approach;
    int j;
    for (j = 0; j < cal->n; ++j) {
        to[j] = p[j];
        if (cal->leg == 0) {
            to[j] = mdyn_sub(p[j], d);
        } else if (cal->leg == 2) {
            to[j] = mdyn_add(p[j], d);
        } else {
            /* an arrival at the pose itself */
        }
    }
}

/* A move from cal->to (or q at the start) to the current leg's target. */
static void start_move(mdyn_calib *cal, const mdyn_real *from, uint64_t now_us)
{
    mdyn_real t = MDYN_REAL_C(0.1);
    int j;
    for (j = 0; j < cal->n; ++j) {
        cal->from[j] = from[j];
    }
    leg_target(cal, cal->to);
    for (j = 0; j < cal->n; ++j) {
        const mdyn_real dq = mdyn_abs(mdyn_sub(cal->to[j], cal->from[j]));
        t = mdyn_max(t, mdyn_div(mdyn_mul(MDYN_REAL_C(1.875), dq), cal->cfg.max_velocity));
        t = mdyn_max(t, calib_sqrt(mdyn_div(mdyn_mul(MDYN_REAL_C(5.774), dq), cal->cfg.max_accel)));
    }
    t = mdyn_min(t, MDYN_REAL_C(600.0));
    cal->move_us = (uint32_t)mdyn_real_round_long(mdyn_mul(t, MDYN_REAL_C(1000.0)));
    cal->move_us *= 1000U;
    cal->t0_us = now_us;
    cal->phase = PH_MOVE;
}

/* The profile's reference at now_us (the move's end once it is over). */
static void reference_at(const mdyn_calib *cal, uint64_t now_us, mdyn_real *q_ref, mdyn_real *qd_ref)
{
    const uint64_t dt = now_us - cal->t0_us;
    int j;
    if ((cal->phase != PH_MOVE) || (dt >= (uint64_t)cal->move_us)) {
        for (j = 0; j < cal->n; ++j) {
            q_ref[j] = cal->to[j];
            qd_ref[j] = ZERO;
        }
        return;
    }
    {
        const mdyn_real inv_t = mdyn_recip(mdyn_real_from_us((uint64_t)cal->move_us));
        const mdyn_real tau = mdyn_mul(mdyn_real_from_us(dt), inv_t);
        const mdyn_real tau2 = mdyn_mul(tau, tau);
        const mdyn_real rest = mdyn_sub(ONE, tau);
        /* s = tau^3 (10 - 15 tau + 6 tau^2), ds/dtau = 30 tau^2 (1 - tau)^2 */
        const mdyn_real s = mdyn_mul(mdyn_mul(tau2, tau),
                                     mdyn_madd(mdyn_msub(MDYN_REAL_C(10.0), MDYN_REAL_C(15.0), tau),
                                               MDYN_REAL_C(6.0), tau2));
        const mdyn_real ds = mdyn_mul(mdyn_mul(MDYN_REAL_C(30.0), tau2), mdyn_mul(rest, rest));
        for (j = 0; j < cal->n; ++j) {
            const mdyn_real dq = mdyn_sub(cal->to[j], cal->from[j]);
            q_ref[j] = mdyn_madd(cal->from[j], dq, s);
            qd_ref[j] = mdyn_mul(mdyn_mul(dq, ds), inv_t);
        }
    }
}

/* Every joint still within settle_band of where the window began. */
static int all_still(const mdyn_calib *cal, const mdyn_real *q)
{
    int j;
    for (j = 0; j < cal->n; ++j) {
        if (mdyn_gt(mdyn_abs(mdyn_sub(q[j], cal->win_q[j])), cal->cfg.settle_band)) {
            return 0;
        }
    }
    return 1;
}

static void restart_window(mdyn_calib *cal, const mdyn_real *q, uint64_t now_us)
{
    int j;
    for (j = 0; j < cal->n; ++j) {
        cal->win_q[j] = q[j];
    }
    cal->still_since_us = now_us;
}

/* The next leg after a move or a sample: another move, or the next pose,
 * or the end. */
static void next_leg(mdyn_calib *cal, uint64_t now_us)
{
    const int single = mdyn_gt(cal->cfg.approach, ZERO) ? 0 : 1;
    mdyn_real here[MDYN_MAX_DOF];
    int j;
    for (j = 0; j < cal->n; ++j) {
        here[j] = cal->to[j];
    }
    ++cal->leg;
    if ((cal->leg > 3) || ((single != 0) && (cal->leg > 1))) {
        ++cal->pose;
        cal->leg = single;
    }
    if (cal->pose >= cal->n_poses) {
        cal->pose = cal->n_poses - 1;
        cal->phase = PH_DONE;
        return;
    }
    start_move(cal, here, now_us);
}

static void store_sample(mdyn_calib *cal)
{
    const mdyn_real inv = mdyn_recip(mdyn_real_from_long((long)cal->n_avg));
    mdyn_calib_sample *smp = &cal->sample[cal->n_samples];
    int j;
    for (j = 0; j < cal->n; ++j) {
        smp->q[j] = mdyn_mul(cal->sum_q[j], inv);
        smp->tau[j] = mdyn_mul(cal->sum_tau[j], inv);
    }
    /* two per pose: at most 2 MDYN_CALIB_MAX_POSES (mdyn_calib_init) */
    ++cal->n_samples;
}

/* Settling: a new window whenever a joint leaves the band; averaging
 * once one lasted settle_us; MDYN_CALIB_ERR_NOT_SETTLED after the
 * timeout. */
static int settle_phase(mdyn_calib *cal, uint64_t now_us, const mdyn_real *q)
{
    int j;
    if (all_still(cal, q) == 0) {
        restart_window(cal, q, now_us);
    } else if ((now_us - cal->still_since_us) >= (uint64_t)cal->cfg.settle_us) {
        cal->phase = PH_AVERAGE;
        cal->t0_us = now_us;
        cal->n_avg = 0U;
        for (j = 0; j < cal->n; ++j) {
            cal->sum_q[j] = ZERO;
            cal->sum_tau[j] = ZERO;
        }
    } else {
        /* settling */
    }
    if ((cal->phase == PH_SETTLE) && ((now_us - cal->t0_us) > (uint64_t)cal->cfg.settle_timeout_us)) {
        return MDYN_CALIB_ERR_NOT_SETTLED;
    }
    return 0;
}

/* An interruption asked for (mdyn_calib_hold): from this cycle on, hold
 * where the reference is now (mid-move: where the profile has got to, so
 * that the command does not jump), or where the arm is at the start. */
static void enter_hold(mdyn_calib *cal, uint64_t now_us, const mdyn_real *q)
{
    mdyn_real q_ref[MDYN_MAX_DOF];
    int j;
    cal->hold_requested = 0U; /* asked for outside PH_DONE and PH_HOLD only (mdyn_calib_hold) */
    if (cal->phase == PH_START) {
        for (j = 0; j < cal->n; ++j) {
            q_ref[j] = q[j];
        }
    } else {
        mdyn_real qd_ref[MDYN_MAX_DOF];
        reference_at(cal, now_us, q_ref, qd_ref);
    }
    for (j = 0; j < cal->n; ++j) {
        cal->to[j] = q_ref[j];
    }
    cal->phase = PH_HOLD;
}

/* The phase logic of one cycle; returns 0 or a reason to stop. */
static int advance_phase(mdyn_calib *cal, uint64_t now_us, const mdyn_real *q,
                         const mdyn_real *tau_meas)
{
    int j;
    if (cal->hold_requested != 0U) {
        enter_hold(cal, now_us, q);
    }
    if (cal->phase == PH_START) {
        cal->leg = mdyn_gt(cal->cfg.approach, ZERO) ? 0 : 1;
        start_move(cal, q, now_us);
    } else if (cal->phase == PH_MOVE) {
        if ((now_us - cal->t0_us) >= (uint64_t)cal->move_us) {
            if ((cal->leg % 2) != 0) {
                cal->phase = PH_SETTLE;
                cal->t0_us = now_us;
                restart_window(cal, q, now_us);
            } else {
                next_leg(cal, now_us);
            }
        }
    } else if (cal->phase == PH_SETTLE) {
        return settle_phase(cal, now_us, q);
    } else if (cal->phase == PH_AVERAGE) {
        if (cal->clamped_last != 0U) {
            return MDYN_CALIB_ERR_SATURATED; /* the torque measured is the limit, not gravity */
        }
        for (j = 0; j < cal->n; ++j) {
            cal->sum_q[j] = mdyn_add(cal->sum_q[j], q[j]);
            cal->sum_tau[j] = mdyn_add(cal->sum_tau[j], (tau_meas != NULL) ? tau_meas[j] : cal->tau_cmd[j]);
        }
        ++cal->n_avg;
        if ((now_us - cal->t0_us) >= (uint64_t)cal->cfg.average_us) {
            store_sample(cal);
            next_leg(cal, now_us);
        }
    } else {
        /* PH_DONE, PH_HOLD: hold cal->to */
    }
    return 0;
}

/* tau_cmd = G(q) + kp (q_ref - q) + kd (qd_ref - qd), clamped. */
static int command(mdyn_calib *cal, uint64_t now_us, const mdyn_real *q, const mdyn_real *qd, mdyn_real *tau_cmd)
{
    mdyn_real q_ref[MDYN_MAX_DOF];
    mdyn_real qd_ref[MDYN_MAX_DOF];
    int j;
    int rc = mdyn_gravity(cal->model, &cal->data, q, tau_cmd);
    if (rc != MDYN_OK) {
        return MDYN_ERR_NONFINITE_RESULT;
    }
    reference_at(cal, now_us, q_ref, qd_ref);
    cal->clamped_last = 0U;
    cal->clamped_mask = 0U;
    for (j = 0; j < cal->n; ++j) {
        const mdyn_real lim = cal->cfg.torque_limit[j];
        mdyn_real t;
        cal->hold[j].q = q_ref[j];
        cal->hold[j].qd = qd_ref[j];
        cal->hold[j].kp = cal->cfg.kp[j];
        cal->hold[j].kd = cal->cfg.kd[j];
        cal->hold[j].tau = tau_cmd[j];
        t = mdyn_madd(tau_cmd[j], cal->cfg.kp[j], mdyn_sub(q_ref[j], q[j]));
        t = mdyn_madd(t, cal->cfg.kd[j], mdyn_sub(qd_ref[j], qd[j]));
        if (mdyn_isfinite(t) == 0) {
            return MDYN_ERR_NONFINITE_RESULT;
        }
        if (mdyn_gt(mdyn_abs(t), lim)) {
            t = mdyn_gt(t, ZERO) ? lim : mdyn_neg(lim);
            ++cal->clamped;
            cal->clamped_last = 1U;
            if (j < 32) {
                cal->clamped_mask |= (uint32_t)1U << (uint32_t)j;
            }
        }
        tau_cmd[j] = t;
    }
    return MDYN_OK;
}

static int stop(mdyn_calib *cal, int reason, mdyn_real *tau_cmd)
{
    int j;
    if (cal->error == 0) {
        cal->error = reason;
    }
    for (j = 0; j < cal->n; ++j) {
        tau_cmd[j] = ZERO;
        cal->tau_cmd[j] = ZERO;
    }
    return cal->error;
}

/* mdyn_calib_step after the NULL checks (shared with the bus step). */
static int calib_step(mdyn_calib *cal, uint64_t now_us, const mdyn_real *q, const mdyn_real *qd,
                      const mdyn_real *tau_meas, mdyn_real *tau_cmd)
{
    int rc;
    int j;
    if (cal->error != 0) {
        return stop(cal, cal->error, tau_cmd);
    }
    if (all_finite(q, cal->n) == 0) {
        return stop(cal, MDYN_ERR_NONFINITE_Q, tau_cmd);
    }
    if (all_finite(qd, cal->n) == 0) {
        return stop(cal, MDYN_ERR_NONFINITE_QD, tau_cmd);
    }
    if ((tau_meas != NULL) && (all_finite(tau_meas, cal->n) == 0)) {
        return stop(cal, MDYN_ERR_NONFINITE_TAU, tau_cmd);
    }
    rc = advance_phase(cal, now_us, q, tau_meas);
    if (rc == 0) {
        rc = command(cal, now_us, q, qd, tau_cmd);
    }
    if (rc != 0) {
        return stop(cal, rc, tau_cmd);
    }
    for (j = 0; j < cal->n; ++j) {
        cal->tau_cmd[j] = tau_cmd[j];
    }
    if (cal->phase == PH_DONE) {
        return MDYN_CALIB_MEASURED;
    }
    return (cal->phase == PH_HOLD) ? MDYN_CALIB_HELD : MDYN_CALIB_RUNNING;
}

int mdyn_calib_hold(mdyn_calib *cal)
{
    if (cal == NULL) {
        return MDYN_ERR_NULL;
    }
    if (cal->error != 0) {
        return cal->error;
    }
    if ((cal->phase != PH_DONE) && (cal->phase != PH_HOLD)) {
        cal->hold_requested = 1U;
    }
    return MDYN_OK;
}

int mdyn_calib_step(mdyn_calib *cal, uint64_t now_us, const mdyn_real *q, const mdyn_real *qd,
                    const mdyn_real *tau_meas, mdyn_real *tau_cmd)
{
    if ((cal == NULL) || (q == NULL) || (qd == NULL) || (tau_cmd == NULL)) {
        return MDYN_ERR_NULL;
    }
    return calib_step(cal, now_us, q, qd, tau_meas, tau_cmd);
}

/* The buses' bus-off counters, summed (bus_faults' reference and test). */
static uint32_t calib_bus_off_sum(const mdyn_jointbus *buses, int n_buses)
{
    uint32_t sum = 0U;
    int b;
    for (b = 0; b < n_buses; ++b) {
        sum += buses[b].counters.bus_off;
    }
    return sum;
}

/* The faults mdyn_gravcomp checks, as MDYN_CALIB_FAULT_* bits, over every
 * bus (their joints, bus after bus, are the model's). */
static uint32_t bus_faults(mdyn_calib *cal, const mdyn_jointbus *buses, int n_buses, uint64_t now_us)
{
    uint32_t fault = 0U;
    uint32_t joints = 0U;
    int first = 0;
    int b;
    for (b = 0; b < n_buses; ++b) {
        const mdyn_jointbus *bus = &buses[b];
        const uint32_t stale = mdyn_jointbus_stale_mask(bus, now_us);
        int k;
        for (k = 0; k < bus->n; ++k) {
            const int j = first + k;
            const uint8_t mode = bus->joint[k].mode;
            const uint32_t bit = (j < 32) ? ((uint32_t)1U << (uint32_t)j) : 0U;
            const uint32_t own = (k < 32) ? ((uint32_t)1U << (uint32_t)k) : 0U;
            if (mode == MDYN_JOINT_FAULT) {
                fault |= MDYN_CALIB_FAULT_DRIVE;
                joints |= bit;
            } else if (((stale & own) != 0U) || (mode != MDYN_JOINT_ENABLED)) {
                fault |= MDYN_CALIB_FAULT_STALE;
                joints |= bit;
            } else {
                /* fresh and enabled */
            }
        }
        first += bus->n;
    }
    /* the counters only grow: their sum moves when any one does */
    if (calib_bus_off_sum(buses, n_buses) != cal->bus_off_seen) {
        fault |= MDYN_CALIB_FAULT_BUS_OFF;
    }
    cal->fault_joints = joints;
    return fault;
}

/* Reads every bus into q, qd, tau (model order); the reported torque where
 * the protocol has one, else the last command. MDYN_OK or the first
 * failure (nothing then is sent). */
static int read_buses(const mdyn_calib *cal, const mdyn_jointbus *buses, int n_buses, mdyn_real *q, mdyn_real *qd,
                      mdyn_real *tau)
{
    int first = 0;
    int b;
    for (b = 0; b < n_buses; ++b) {
        const mdyn_jointbus *bus = &buses[b];
        int k;
        const int rc = mdyn_jointbus_read(bus, &q[first], &qd[first], &tau[first]);
        if (rc != MDYN_OK) {
            return rc;
        }
        for (k = 0; k < bus->n; ++k) {
            if ((bus->joint[k].have & MDYN_JOINT_HAVE_TORQUE) == 0U) {
                tau[first + k] = cal->tau_cmd[first + k];
            }
        }
        first += bus->n;
    }
    return MDYN_OK;
}

/* The commands of bus `bus`, whose joint 0 is the model's joint `first`:
 * torques, or with cfg.drive_pd the hold commands of the drives that take
 * them, except for a joint whose command was clamped this cycle. */
static int send_commands(const mdyn_calib *cal, mdyn_jointbus *bus, int first, const mdyn_real *cmd)
{
    uint32_t mask = 0U;
    int k;
    if (cal->cfg.drive_pd == 0U) {
        return mdyn_jointbus_send_torques(bus, &cmd[first]);
    }
    for (k = 0; (k < bus->n) && (k < 32); ++k) {
        const int j = first + k;
        const uint32_t clamped = (j < 32) ? ((cal->clamped_mask >> (uint32_t)j) & 1U) : 1U;
        if ((clamped == 0U) && (mdyn_jointbus_has_hold(bus, k) != 0)) {
            mask |= (uint32_t)1U << (uint32_t)k;
        }
    }
    /* the bus's joints are the model's first .. first + n - 1 (sizes
     * checked by the caller): their holds, in place */
    return mdyn_jointbus_send_holds(bus, &cmd[first], &cal->hold[first], mask);
}

static int step_buses(mdyn_calib *cal, mdyn_jointbus *buses, int n_buses, uint64_t now_us)
{
    mdyn_real q[MDYN_MAX_DOF];
    mdyn_real qd[MDYN_MAX_DOF];
    mdyn_real tau[MDYN_MAX_DOF];
    mdyn_real cmd[MDYN_MAX_DOF];
    uint32_t fault;
    int total = 0;
    int rc;
    int b;
    if ((cal == NULL) || (buses == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((n_buses < 1) || (n_buses > MDYN_CALIB_MAX_BUSES)) {
        return MDYN_ERR_BAD_ARG;
    }
    for (b = 0; b < n_buses; ++b) {
        total += buses[b].n;
    }
    if (total != cal->n) {
        return MDYN_ERR_BAD_ARG;
    }
    if ((cal->phase == PH_START) && (cal->error == 0)) {
        cal->bus_off_seen = calib_bus_off_sum(buses, n_buses);
    }
    for (b = 0; b < n_buses; ++b) {
        (void)mdyn_jointbus_service(&buses[b], now_us);
    }
    fault = (cal->error == 0) ? bus_faults(cal, buses, n_buses, now_us) : 0U;
    rc = read_buses(cal, buses, n_buses, q, qd, tau);
    if (rc != MDYN_OK) {
        return rc; /* nothing read: nothing sent */
    }
    if (fault == 0U) {
        rc = calib_step(cal, now_us, q, qd, tau, cmd);
        if ((rc == MDYN_ERR_NONFINITE_Q) || (rc == MDYN_ERR_NONFINITE_QD) || (rc == MDYN_ERR_NONFINITE_TAU) ||
            (rc == MDYN_ERR_NONFINITE_RESULT)) {
            fault = MDYN_CALIB_FAULT_NONFINITE;
        }
    }
    if ((fault != 0U) || (cal->error != 0)) {
        if (fault != 0U) {
            cal->fault |= fault;
            cal->error = MDYN_CALIB_ERR_FAULT;
        }
        (void)stop(cal, cal->error, cmd);
        for (b = 0; b < n_buses; ++b) {
            (void)mdyn_jointbus_send_safe(&buses[b], cal->cfg.safe_damping);
        }
        return cal->error;
    }
    {
        int first = 0;
        int sent = MDYN_OK;
        for (b = 0; b < n_buses; ++b) {
            const int s = send_commands(cal, &buses[b], first, cmd);
            if (sent == MDYN_OK) {
                sent = s;
            }
            first += buses[b].n;
        }
        return (sent != MDYN_OK) ? sent : rc;
    }
}

int mdyn_calib_step_buses(mdyn_calib *cal, mdyn_jointbus *buses, int n_buses, uint64_t now_us)
{
    return step_buses(cal, buses, n_buses, now_us);
}

int mdyn_calib_step_bus(mdyn_calib *cal, mdyn_jointbus *bus, uint64_t now_us)
{
    return step_buses(cal, bus, 1, now_us);
}

/* The measurement of pose p: the mean of its two arrivals (from below and
 * from above: the stuck Coulomb friction cancels here, before it enters
 * the scale columns, where noise would bias the scales towards zero), or
 * its one arrival without an approach offset. */
static int pose_measurement(const mdyn_calib *cal, int p, mdyn_real *q, mdyn_real *tau)
{
    const int per_pose = mdyn_gt(cal->cfg.approach, ZERO) ? 2 : 1;
    const mdyn_calib_sample *a = &cal->sample[p * per_pose];
    const mdyn_calib_sample *b = &cal->sample[(p * per_pose) + per_pose - 1];
    int j;
    if (((p * per_pose) + per_pose) > cal->n_samples) {
        return 0;
    }
    for (j = 0; j < cal->n; ++j) {
        q[j] = mdyn_half(mdyn_add(a->q[j], b->q[j]));
        tau[j] = mdyn_half(mdyn_add(a->tau[j], b->tau[j]));
    }
    return 1;
}

static void fill_residuals(mdyn_calib *cal, mdyn_calib_result *res)
{
    mdyn_real g[MDYN_MAX_DOF];
    mdyn_real q[MDYN_MAX_DOF];
    mdyn_real tau[MDYN_MAX_DOF];
    int k;
    int j;
    zero_dof(g);
    zero_dof(q);
    zero_dof(tau);
    res->residual_max = ZERO;
    for (k = 0; (k < res->n_poses) && (pose_measurement(cal, k, q, tau) != 0); ++k) {
        const int rc = mdyn_ident_predict(cal->id, cal->model, &cal->data, q, res->beta, g);
        for (j = 0; j < cal->n; ++j) {
            const mdyn_real e = (rc == MDYN_OK) ? mdyn_msub(g[j], res->scale[j], tau[j]) : ZERO;
            res->residual[k][j] = e;
            res->residual_max = mdyn_max(res->residual_max, mdyn_abs(e));
        }
    }
}

int mdyn_calib_solve(mdyn_calib *cal, mdyn_calib_result *res, mdyn_model *corrected)
{
    mdyn_real pi[MDYN_IDENT_MAX_PARAMS];
    mdyn_real q[MDYN_MAX_DOF];
    mdyn_real tau[MDYN_MAX_DOF];
    mdyn_ident_info info = {0, 0, ZERO, ZERO};
    int rc;
    int k;
    int j;
    if ((cal == NULL) || (res == NULL) || (cal->id == NULL) || (cal->model == NULL)) {
        return MDYN_ERR_NULL;
    }
    res->nb = cal->id->nb;
    res->n_samples = cal->n_samples;
    res->n_poses = cal->n_samples / (mdyn_gt(cal->cfg.approach, ZERO) ? 2 : 1);
    res->cond = ZERO;
    res->rss = ZERO;
    res->residual_max = ZERO;
    for (j = 0; j < MDYN_MAX_DOF; ++j) {
        res->scale[j] = ZERO;
        res->scale_identified[j] = (j < cal->n) ? cal->id->scale_free[j] : 0U;
        res->scale_unseen[j] = cal->scale_unseen[j];
        res->scale_weak[j] = cal->scale_weak[j];
    }
    rc = mdyn_gravity_params(cal->model, pi);
    if (rc == MDYN_OK) {
        rc = mdyn_ident_base_params(cal->id, pi, res->beta_nominal);
    }
    if (rc == MDYN_OK) {
        rc = mdyn_ident_clear_fit(cal->id);
    }
    for (k = 0; (k < res->n_poses) && (rc == MDYN_OK) && (pose_measurement(cal, k, q, tau) != 0); ++k) {
        rc = mdyn_ident_add_pose(cal->id, cal->model, &cal->data, q, tau, NULL);
    }
    if ((rc == MDYN_OK) && ((res->n_poses * cal->n) < cal->id->nu)) {
        rc = MDYN_ERR_TOO_FEW_POSES;
    }
    if (rc == MDYN_OK) {
        rc = mdyn_ident_solve_scales(cal->id, res->beta, res->scale, &info);
        res->cond = info.cond;
        res->rss = info.rss;
    }
    if (rc == MDYN_OK) {
        fill_residuals(cal, res);
    }
    if ((rc == MDYN_OK) && (corrected != NULL)) {
        rc = mdyn_ident_write_back(cal->id, cal->model, res->beta, corrected);
    }
    return rc;
}

/* One candidate pose: uniform within the limits less the margin. */
static int candidate(const mdyn_model *model, mdyn_real margin, uint32_t *state, mdyn_real *q)
{
    int j;
    for (j = 0; j < model->n; ++j) {
        const mdyn_joint *jt = &model->joint[j];
        const mdyn_real pi = MDYN_REAL_C(3.141592653589793);
        mdyn_real lo = mdyn_max(mdyn_add(jt->q_min, margin), mdyn_neg(pi));
        mdyn_real hi = mdyn_min(mdyn_sub(jt->q_max, margin), pi);
        uint32_t bits;
        if (jt->type != MDYN_JOINT_REVOLUTE) {
            lo = mdyn_max(mdyn_add(jt->q_min, margin), MDYN_REAL_C(-0.5));
            hi = mdyn_min(mdyn_sub(jt->q_max, margin), MDYN_REAL_C(0.5));
        }
        if (!mdyn_lt(lo, hi)) {
            return MDYN_ERR_BAD_ARG;
        }
        *state = (*state * 1664525U) + 1013904223U;
        bits = *state >> 8;
        q[j] = mdyn_madd(lo, mdyn_sub(hi, lo),
                         mdyn_mul(mdyn_real_from_long((long)bits), MDYN_REAL_C(5.9604644775390625e-08)));
    }
    return MDYN_OK;
}

static int within_torque(const mdyn_calib_config *cfg, const mdyn_real *g, int n)
{
    int j;
    for (j = 0; j < n; ++j) {
        if (mdyn_gt(mdyn_abs(g[j]), mdyn_mul(MDYN_REAL_C(0.6), cfg->torque_limit[j]))) {
            return 0;
        }
    }
    return 1;
}

/* The straight joint-space path from prev to q (8 steps, q itself
 * checked by the caller) within the torque margin; 1 when prev is NULL. */
static int path_within_torque(fit_setup *fs, const mdyn_real *prev, const mdyn_real *q)
{
    mdyn_real x[MDYN_MAX_DOF];
    mdyn_real g[MDYN_MAX_DOF];
    int k;
    int j;
    if (prev == NULL) {
        return 1;
    }
    for (k = 1; k < 8; ++k) {
        const mdyn_real f = mdyn_mul(mdyn_real_from_long((long)k), MDYN_REAL_C(0.125));
        for (j = 0; j < fs->n; ++j) {
            x[j] = mdyn_madd(prev[j], f, mdyn_sub(q[j], prev[j]));
        }
        if ((mdyn_gravity(fs->model, fs->data, x, g) != MDYN_OK) || (within_torque(fs->cfg, g, fs->n) == 0)) {
            return 0;
        }
    }
    return 1;
}

/* The best of `candidates` random poses into best[] (its nominal torques
 * into g_best[]), on a path from prev (NULL: the first) within the torque
 * margin; MDYN_ERR_BAD_ARG when none is within the torque limits. */
static int best_candidate(fit_setup *fs, int candidates, uint32_t *state, const mdyn_real *prev,
                          mdyn_real *best, mdyn_real *g_best)
{
    const mdyn_real margin = mdyn_add(fs->cfg->approach, MDYN_REAL_C(0.1));
    mdyn_real q[MDYN_MAX_DOF];
    mdyn_real g[MDYN_MAX_DOF];
    mdyn_real best_cond = MDYN_REAL_MAX;
    int found = 0;
    int c;
    int j;
    zero_dof(q);
    zero_dof(g);
    for (c = 0; c < candidates; ++c) {
        mdyn_real cond = MDYN_REAL_MAX;
        int rc = candidate(fs->model, margin, state, q);
        if (rc == MDYN_OK) {
            rc = mdyn_gravity(fs->model, fs->data, q, g);
        }
        if (rc != MDYN_OK) {
            return rc;
        }
        if ((within_torque(fs->cfg, g, fs->n) == 0) || (path_within_torque(fs, prev, q) == 0)) {
            continue;
        }
        rc = mdyn_ident_trial_cond(fs->id, fs->model, fs->data, q, g, MDYN_REAL_C(1.0e-3), &cond);
        if (rc != MDYN_OK) {
            return rc;
        }
        if ((found == 0) || mdyn_lt(cond, best_cond)) {
            found = 1;
            best_cond = cond;
            for (j = 0; j < fs->n; ++j) {
                best[j] = q[j];
                g_best[j] = g[j];
            }
        }
    }
    return (found != 0) ? MDYN_OK : MDYN_ERR_BAD_ARG;
}

int mdyn_calib_generate_poses(const mdyn_model *model, mdyn_ident *id, mdyn_data *data, const mdyn_calib_config *cfg,
                              int n_poses, int candidates, uint32_t seed, mdyn_real *poses, mdyn_real *cond)
{
    uint8_t unseen[MDYN_MAX_DOF];
    mdyn_real g[MDYN_MAX_DOF];
    mdyn_ident_info info = {0, 0, ZERO, ZERO};
    fit_setup fs = {NULL, NULL, NULL, NULL, 0, NULL, NULL, -1};
    uint32_t state = seed;
    int rc;
    int p;
    if ((model == NULL) || (id == NULL) || (data == NULL) || (cfg == NULL) || (poses == NULL) || (cond == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((n_poses < 1) || (n_poses > MDYN_CALIB_MAX_POSES) || (candidates < 1)) {
        return MDYN_ERR_BAD_ARG;
    }
    *cond = MDYN_REAL_MAX;
    rc = mdyn_model_check(model);
    if ((rc == MDYN_OK) && ((model->n < 1) || (model->n > MDYN_MAX_DOF))) {
        rc = MDYN_ERR_TOO_MANY_JOINTS;
    }
    if (rc == MDYN_OK) {
        rc = check_config(cfg, model->n);
    }
    fs.model = model;
    fs.id = id;
    fs.data = data;
    fs.cfg = cfg;
    fs.n = model->n;
    fs.unseen = unseen;
    if (rc == MDYN_OK) {
        rc = setup_fit(&fs);
    }
    for (p = 0; (p < n_poses) && (rc == MDYN_OK); ++p) {
        rc = best_candidate(&fs, candidates, &state, (p > 0) ? &poses[(p - 1) * model->n] : NULL,
                            &poses[p * model->n], g);
        if (rc == MDYN_OK) {
            rc = mdyn_ident_add_pose(id, model, data, &poses[p * model->n], g, NULL);
        }
    }
    if (rc == MDYN_OK) {
        mdyn_real beta[MDYN_IDENT_MAX_PARAMS];
        rc = mdyn_ident_solve_scales(id, beta, NULL, &info);
        *cond = info.cond;
    }
    (void)mdyn_ident_clear_fit(id);
    return rc;
}
