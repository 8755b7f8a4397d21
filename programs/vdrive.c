/*
 * vdrive.c - the drive side of the joint-bus protocols (mdyn_vdrive.h).
 * Frame layouts come from the codecs of can/ (mdyn_can_mit.h,
 * mdyn_can_damiao.h, mdyn_can_cia402.h, mdyn_can_odrive.h,
 * mdyn_can_robstride.h, mdyn_can_myactuator.h); the drives' behaviour from
 * /work/shared/docs/can-facts.md and the protocols' public descriptions
 * (CiA 301/402 NMT and power state machine, ODrive CANSimple).
 */
#include <math.h>
#include <string.h>

#include "mdyn/mdyn_vdrive.h"

#define TWO_PI 6.283185307179586

static void vd_send(mdyn_vdrive *d, const mdyn_can_frame *f)
{
    if (d->send(d->send_ctx, f) == 0) {
        d->tx_frames++;
    } else {
        d->tx_failures++;
    }
}

/* A frame of drive j: the sink may read d->tx_joint (e.g. to pick the
 * interface of the drive's bus). */
static void vd_send_joint(mdyn_vdrive *d, int j, const mdyn_can_frame *f)
{
    d->tx_joint = j;
    vd_send(d, f);
    d->tx_joint = -1;
}

/* The state drive j reports: the arm's (copy 0) or the duplicate motor's
 * own (copy 1: standing at duplicate_q). */
static void reported(const mdyn_vdrive *d, int j, int copy, double *q, double *v, double *t)
{
    if (copy != 0) {
        *q = d->duplicate_q;
        *v = 0.0;
        *t = 0.0;
    } else {
        *q = mdyn_real_to_double(d->sim->q[j]) + d->joint[j].encoder_offset;
        *v = mdyn_real_to_double(d->sim->qd[j]);
        *t = mdyn_real_to_double(d->sim->tau[j]);
    }
}

/* How many motors answer on drive j's ID: 2 with --duplicate on it. */
static int copies(const mdyn_vdrive *d, int j) { return (d->duplicate == j) ? 2 : 1; }

/* One motor's reply: which copy (0 the arm's drive, 1 the duplicate) and
 * the state it reports (reported()). */
typedef struct reply_state {
    int copy;
    double q;
    double v;
    double t;
} reply_state;

/* Builds one motor's reply frame; MDYN_OK to send it. ctx: the caller's. */
typedef int (*reply_encoder)(const mdyn_vdrive *d, int j, const reply_state *s, const void *ctx, mdyn_can_frame *out);

/* The reply of every motor on drive j's ID (the per-copy loop of every
 * protocol's state reply): encodes each with enc and sends what encodes. */
static void reply_each_copy(mdyn_vdrive *d, int j, reply_encoder enc, const void *ctx)
{
    int copy;
    for (copy = 0; copy < copies(d, j); ++copy) {
        reply_state s;
        mdyn_can_frame out;
        s.copy = copy;
        reported(d, j, copy, &s.q, &s.v, &s.t);
        if (enc(d, j, &s, ctx, &out) == MDYN_OK) {
            vd_send_joint(d, j, &out);
        }
    }
}

/* The joint of a motor / node ID, -1 when none. */
static int joint_of(const mdyn_vdrive *d, uint32_t id)
{
    const int j = (int)id - (int)d->cfg.first_id;
    return ((j >= 0) && (j < d->n)) ? j : -1;
}

/* 1 when drive j neither hears nor answers (no power, or --silent). */
static int deaf(const mdyn_vdrive *d, int j)
{
    return ((d->joint[j].powered == 0U) || (d->sim->silent[j] != 0U)) ? 1 : 0;
}

static void set_enabled(mdyn_vdrive *d, int j, int on)
{
    d->joint[j].enabled = (on != 0) ? 1U : 0U;
    (void)mdyn_simarm_set_enabled(d->sim, j, on);
}

/* ---- MIT original and Damiao ---------------------------------------- */

/* What mit_reply's encoder needs besides the state. */
typedef struct mit_reply_ctx {
    int damiao;
    uint8_t kind;
} mit_reply_ctx;

static int mit_encode(const mdyn_vdrive *d, int j, const reply_state *s, const void *ctx, mdyn_can_frame *out)
{
    const mit_reply_ctx *c = (const mit_reply_ctx *)ctx;
    const mdyn_vdrive_joint *js = &d->joint[j];
    mdyn_mit_reply r;
    int rc;
    memset(&r, 0, sizeof r);
    r.motor_id = (uint8_t)((d->cfg.first_id + (uint32_t)j) & (c->damiao ? 0x0FU : 0xFFU));
    if (c->damiao != 0) {
        r.error = (uint8_t)((js->fault != 0U)     ? MDYN_VDRIVE_DAMIAO_OVERCURRENT
                            : (js->enabled != 0U) ? MDYN_VDRIVE_DAMIAO_ENABLED
                                                  : MDYN_VDRIVE_DAMIAO_DISABLED);
        r.temp_mos = js->temperature;
        r.temp_rotor = js->temperature;
    }
    r.p = mdyn_real_from_double(s->q);
    r.v = mdyn_real_from_double(s->v);
    r.t = mdyn_real_from_double(s->t);
    rc = mdyn_mit_encode_reply(&js->range, c->damiao ? MDYN_MIT_REPLY_DAMIAO : MDYN_MIT_REPLY_ORIGINAL, js->reply_id,
                               &r, out);
    out->flags = (uint8_t)(out->flags | c->kind);
    return rc;
}

/* kind: the received command's FD flags (0 classic), which the reply copies. */
static void mit_reply(mdyn_vdrive *d, int j, int damiao, uint8_t kind)
{
    mit_reply_ctx c;
    c.damiao = damiao;
    c.kind = kind;
    reply_each_copy(d, j, mit_encode, &c);
}

/* Damiao's clear-error frame: FF FF FF FF FF FF FF FB. */
static int damiao_clear_frame(const mdyn_can_frame *f)
{
    int k;
    int is = ((f->len == 8U) && (f->data[7] == 0xFBU)) ? 1 : 0;
    for (k = 0; (k < 7) && (is != 0); ++k) {
        if (f->data[k] != 0xFFU) {
            is = 0;
        }
    }
    return is;
}

/* A Damiao register request on 0x7FF: reads of the registers simulated
 * are answered on the master ID in the request's kind. */
static void damiao_register(mdyn_vdrive *d, const mdyn_can_frame *f)
{
    mdyn_damiao_reg reg;
    int j;
    int copy;
    if (mdyn_damiao_decode_reg_request(f, &reg) != MDYN_OK) {
        return;
    }
    j = joint_of(d, (uint32_t)reg.motor_id);
    if ((j < 0) || (deaf(d, j) != 0) || ((uint32_t)reg.command != MDYN_DAMIAO_CMD_READ)) {
        return; /* writes and saves: not simulated */
    }
    {
        const mdyn_vdrive_joint *js = &d->joint[j];
        uint8_t b[4] = {0U, 0U, 0U, 0U};
        int known = 1;
        switch ((uint32_t)reg.rid) {
        case MDYN_DAMIAO_RID_PMAX: (void)mdyn_can_put_f32le(js->range.p_max, b); break;
        case MDYN_DAMIAO_RID_VMAX: (void)mdyn_can_put_f32le(js->range.v_max, b); break;
        case MDYN_DAMIAO_RID_TMAX: (void)mdyn_can_put_f32le(js->range.t_max, b); break;
        case MDYN_DAMIAO_RID_MST_ID: reg.value = js->reply_id; break;
        case MDYN_DAMIAO_RID_ESC_ID: reg.value = d->cfg.first_id + (uint32_t)j; break;
        case MDYN_DAMIAO_RID_CTRL_MODE: reg.value = 1U; break; /* MIT */
        default: known = 0; break;
        }
        if (known == 0) {
            return;
        }
        if (mdyn_damiao_rid_is_uint((uint32_t)reg.rid) == 0) {
            reg.value = (uint32_t)b[0] | ((uint32_t)b[1] << 8U) | ((uint32_t)b[2] << 16U) | ((uint32_t)b[3] << 24U);
        }
        for (copy = 0; copy < copies(d, j); ++copy) {
            mdyn_can_frame out;
            if (mdyn_damiao_encode_reg_reply(js->reply_id, &reg, &out) == MDYN_OK) {
                out.flags = (uint8_t)(out.flags | (f->flags & (MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS)));
                vd_send_joint(d, j, &out);
            }
        }
    }
}

static void mit_common(mdyn_vdrive *d, const mdyn_can_frame *f, uint64_t now_us, int damiao)
{
    mdyn_vdrive_joint *js;
    mdyn_mit_command c;
    mdyn_can_frame cf = *f;
    int kind;
    int answer = 1;
    const uint8_t fd = (uint8_t)(f->flags & (MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS));
    int j;
    cf.flags = (uint8_t)(f->flags & ~(MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS)); /* the codec's classic view */
    if ((damiao != 0) && (cf.flags == 0U) && (f->id == MDYN_DAMIAO_REG_ID)) {
        damiao_register(d, f);
        return;
    }
    j = (cf.flags == 0U) ? joint_of(d, f->id) : -1;
    if ((j < 0) || (f->len != 8U) || (deaf(d, j) != 0)) {
        return;
    }
    js = &d->joint[j];
    kind = mdyn_mit_special_kind(&cf);
    if (kind == (int)MDYN_MIT_SPECIAL_ENTER) {
        /* the original firmware's FC also clears what stopped it; a
         * Damiao motor in error stays there until FB */
        if ((damiao == 0) || (js->fault == 0U)) {
            js->fault = 0U;
            set_enabled(d, j, 1);
        }
    } else if (kind == (int)MDYN_MIT_SPECIAL_EXIT) {
        set_enabled(d, j, 0);
    } else if (kind == (int)MDYN_MIT_SPECIAL_ZERO) {
        /* zeroing is not simulated: the encoder keeps its zero */
    } else if ((damiao != 0) && (damiao_clear_frame(&cf) != 0)) {
        js->fault = 0U;
        set_enabled(d, j, 0);
    } else if (mdyn_mit_decode_command(&js->range, &cf, &c) == MDYN_OK) {
        (void)mdyn_simarm_command(d->sim, j, &c, (js->enabled != 0U) && (js->fault == 0U), now_us);
    } else {
        answer = 0;
    }
    if (answer != 0) {
        mit_reply(d, j, damiao, fd);
    }
}

static void mit_frame(mdyn_vdrive *d, const mdyn_can_frame *f, uint64_t now_us) { mit_common(d, f, now_us, 0); }
static void damiao_frame(mdyn_vdrive *d, const mdyn_can_frame *f, uint64_t now_us) { mit_common(d, f, now_us, 1); }

/* MIT drives send nothing by themselves; the watchdog is the simarm's. */
static void mit_tick(mdyn_vdrive *d, uint64_t now_us)
{
    (void)d;
    (void)now_us;
}

/* ---- CiA 402 ----------------------------------------------------------- */

static void cia402_heartbeat(mdyn_vdrive *d, int j)
{
    mdyn_can_frame out;
    if (mdyn_canopen_encode_heartbeat(d->joint[j].reply_id, d->joint[j].nmt, &out) == MDYN_OK) {
        vd_send_joint(d, j, &out);
    }
}

static int32_t clamp_i32(double x)
{
    const double r = floor(x + 0.5);
    return (r > 2147483647.0) ? INT32_MAX : ((r < -2147483648.0) ? INT32_MIN : (int32_t)r);
}

static void cia402_tpdos(mdyn_vdrive *d, int j)
{
    const mdyn_cia402_mapping *m = mdyn_cia402_default_mapping();
    const double per_rad = d->cfg.counts_per_turn / TWO_PI;
    int copy;
    for (copy = 0; copy < copies(d, j); ++copy) {
        mdyn_cia402_feedback fb;
        mdyn_can_frame out;
        double q;
        double v;
        double t;
        uint32_t k;
        double pm;
        reported(d, j, copy, &q, &v, &t);
        memset(&fb, 0, sizeof fb);
        fb.statusword = (copy != 0) ? (uint16_t)0x0240U : d->joint[j].statusword;
        fb.position = clamp_i32(q * per_rad);
        fb.velocity = clamp_i32(v * per_rad);
        pm = floor((t * 1000.0 / d->cfg.rated_torque) + 0.5);
        fb.torque = (int16_t)((pm > 32767.0) ? 32767.0 : ((pm < -32768.0) ? -32768.0 : pm));
        for (k = 0U; k < MDYN_CIA402_N_TPDO; ++k) {
            if (mdyn_cia402_encode_tpdo(m, d->joint[j].reply_id, k, &fb, &out) == MDYN_OK) {
                vd_send_joint(d, j, &out);
            }
        }
    }
}

/* Boot: switch on disabled, boot-up heartbeat now, pre-operational after. */
static void cia402_boot(mdyn_vdrive *d, int j, uint64_t now_us)
{
    mdyn_vdrive_joint *js = &d->joint[j];
    js->statusword = 0x0240U;
    js->last_cw = 0U;
    js->rpdo_pending = 0U;
    js->fault = 0U;
    set_enabled(d, j, 0);
    js->nmt = (uint8_t)MDYN_CANOPEN_HB_BOOTUP;
    cia402_heartbeat(d, j);
    js->nmt = (uint8_t)MDYN_CANOPEN_HB_PREOP;
    js->next_heartbeat_us = now_us + d->cfg.heartbeat_us;
}

static void cia402_nmt(mdyn_vdrive *d, const mdyn_can_frame *f, uint64_t now_us)
{
    uint32_t cmd;
    uint32_t node;
    int j;
    if (mdyn_canopen_decode_nmt(f, &cmd, &node) != MDYN_OK) {
        return;
    }
    for (j = 0; j < d->n; ++j) {
        mdyn_vdrive_joint *js = &d->joint[j];
        if ((deaf(d, j) != 0) || ((node != 0U) && (node != js->reply_id))) {
            continue;
        }
        if (cmd == MDYN_CANOPEN_NMT_START) {
            js->nmt = (uint8_t)MDYN_CANOPEN_HB_OPERATIONAL;
        } else if (cmd == MDYN_CANOPEN_NMT_STOP) {
            js->nmt = (uint8_t)MDYN_CANOPEN_HB_STOPPED;
        } else if (cmd == MDYN_CANOPEN_NMT_PREOP) {
            js->nmt = (uint8_t)MDYN_CANOPEN_HB_PREOP;
        } else {
            cia402_boot(d, j, now_us);
        }
    }
}

/* SYNC: every operational drive acts on its last RPDO and sends its TPDOs. */
static void cia402_sync(mdyn_vdrive *d, uint64_t now_us)
{
    int j;
    for (j = 0; j < d->n; ++j) {
        mdyn_vdrive_joint *js = &d->joint[j];
        if ((deaf(d, j) != 0) || (js->nmt != (uint8_t)MDYN_CANOPEN_HB_OPERATIONAL)) {
            continue;
        }
        if (js->rpdo_pending != 0U) {
            const uint16_t cw = js->rpdo.controlword;
            const int torque_mode = ((js->rpdo.mode == MDYN_CIA402_MODE_CST) ||
                                     (js->rpdo.mode == MDYN_CIA402_MODE_PROFILE_TORQUE))
                                        ? 1
                                        : 0;
            mdyn_mit_command c;
            if (js->fault != 0U) {
                /* in fault until a fault reset (rising edge of bit 7) */
                if (((cw & 0x80U) != 0U) && ((js->last_cw & 0x80U) == 0U)) {
                    mdyn_can_frame out;
                    js->fault = 0U;
                    js->statusword = 0x0240U;
                    if (mdyn_canopen_encode_emcy(js->reply_id, 0U, 0U, &out) == MDYN_OK) {
                        vd_send_joint(d, j, &out);
                    }
                }
            } else {
                js->statusword = mdyn_cia402_simulate(js->statusword, cw, js->last_cw);
            }
            js->last_cw = cw;
            js->rpdo_pending = 0U;
            set_enabled(d, j,
                        (mdyn_cia402_state(js->statusword) == MDYN_CIA402_STATE_OPERATION_ENABLED) && torque_mode);
            c.p = MDYN_REAL_C(0.0);
            c.v = MDYN_REAL_C(0.0);
            c.kp = MDYN_REAL_C(0.0);
            c.kd = MDYN_REAL_C(0.0);
            c.t = mdyn_real_from_double((double)js->rpdo.target_torque * d->cfg.rated_torque / 1000.0);
            (void)mdyn_simarm_command(d->sim, j, &c, js->enabled, now_us);
        }
        cia402_tpdos(d, j);
    }
}

static void cia402_frame(mdyn_vdrive *d, const mdyn_can_frame *f, uint64_t now_us)
{
    int j;
    if (f->id == MDYN_CANOPEN_COB_NMT) {
        cia402_nmt(d, f, now_us);
        return;
    }
    if (mdyn_canopen_is_sync(f) == 1) {
        cia402_sync(d, now_us);
        return;
    }
    for (j = 0; j < d->n; ++j) {
        mdyn_vdrive_joint *js = &d->joint[j];
        if ((deaf(d, j) == 0) && (js->nmt == (uint8_t)MDYN_CANOPEN_HB_OPERATIONAL) &&
            (mdyn_cia402_decode_rpdo(mdyn_cia402_default_mapping(), js->reply_id, f, &js->rpdo) == MDYN_OK)) {
            js->rpdo_pending = 1U;
        }
    }
}

static void cia402_tick(mdyn_vdrive *d, uint64_t now_us)
{
    int j;
    for (j = 0; j < d->n; ++j) {
        mdyn_vdrive_joint *js = &d->joint[j];
        if ((deaf(d, j) == 0) && (now_us >= js->next_heartbeat_us)) {
            if (js->next_heartbeat_us == 0U) {
                cia402_boot(d, j, now_us); /* the first tick after power-on */
            } else {
                cia402_heartbeat(d, j);
                if (d->duplicate == j) {
                    cia402_heartbeat(d, j);
                }
                js->next_heartbeat_us = now_us + d->cfg.heartbeat_us;
            }
        }
        if ((d->cfg.tpdo_us != 0U) && (deaf(d, j) == 0) && (js->nmt == (uint8_t)MDYN_CANOPEN_HB_OPERATIONAL) &&
            (now_us >= js->next_feedback_us)) {
            cia402_tpdos(d, j);
            js->next_feedback_us = now_us + d->cfg.tpdo_us;
        }
    }
}

/* ---- ODrive CANSimple ----------------------------------------------- */

static void odrive_heartbeat(mdyn_vdrive *d, int j)
{
    const mdyn_vdrive_joint *js = &d->joint[j];
    mdyn_odrive_heartbeat hb;
    mdyn_can_frame out;
    int copy;
    for (copy = 0; copy < copies(d, j); ++copy) {
        hb.axis_error = (copy != 0) ? 0U : js->axis_error;
        hb.axis_state = (copy != 0) ? (uint8_t)MDYN_ODRIVE_STATE_IDLE : js->axis_state;
        if (mdyn_odrive_encode_heartbeat(js->reply_id, &hb, &out) == MDYN_OK) {
            vd_send_joint(d, j, &out);
        }
    }
}

static int odrive_encode_estimates(const mdyn_vdrive *d, int j, const reply_state *s, const void *ctx,
                                   mdyn_can_frame *out)
{
    (void)ctx;
    return mdyn_odrive_encode_encoder_estimates(d->joint[j].reply_id, mdyn_real_from_double(s->q / TWO_PI),
                                                mdyn_real_from_double(s->v / TWO_PI), out);
}

static void odrive_estimates(mdyn_vdrive *d, int j) { reply_each_copy(d, j, odrive_encode_estimates, NULL); }

static void odrive_idle(mdyn_vdrive *d, int j, uint32_t error)
{
    d->joint[j].axis_error |= error;
    d->joint[j].axis_state = (uint8_t)MDYN_ODRIVE_STATE_IDLE;
    set_enabled(d, j, 0);
}

static void odrive_frame(mdyn_vdrive *d, const mdyn_can_frame *f, uint64_t now_us)
{
    uint32_t node;
    uint32_t cmd;
    int j;
    mdyn_vdrive_joint *js;
    if (mdyn_odrive_split_id(f, &node, &cmd) != MDYN_OK) {
        return;
    }
    j = joint_of(d, node);
    if ((j < 0) || (deaf(d, j) != 0)) {
        return;
    }
    js = &d->joint[j];
    js->last_rx_us = now_us; /* every frame to the axis feeds its watchdog */
    if (cmd == MDYN_ODRIVE_CMD_SET_AXIS_STATE) {
        uint32_t state;
        if (mdyn_odrive_decode_set_axis_state(f, &state) == MDYN_OK) {
            if ((state == MDYN_ODRIVE_STATE_CLOSED_LOOP) && (js->axis_error == 0U)) {
                js->axis_state = (uint8_t)MDYN_ODRIVE_STATE_CLOSED_LOOP;
                set_enabled(d, j, js->torque_mode);
            } else if (state == MDYN_ODRIVE_STATE_IDLE) {
                odrive_idle(d, j, 0U);
            }
        }
    } else if (cmd == MDYN_ODRIVE_CMD_SET_CONTROLLER_MODE) {
        uint32_t cm;
        uint32_t im;
        if (mdyn_odrive_decode_set_controller_mode(f, &cm, &im) == MDYN_OK) {
            js->torque_mode = (cm == MDYN_ODRIVE_CONTROL_MODE_TORQUE) ? 1U : 0U;
            set_enabled(d, j, (js->axis_state == (uint8_t)MDYN_ODRIVE_STATE_CLOSED_LOOP) && js->torque_mode);
        }
    } else if (cmd == MDYN_ODRIVE_CMD_SET_INPUT_TORQUE) {
        mdyn_real t;
        if (mdyn_odrive_decode_set_input_torque(f, &t) == MDYN_OK) {
            mdyn_mit_command c;
            c.p = MDYN_REAL_C(0.0);
            c.v = MDYN_REAL_C(0.0);
            c.kp = MDYN_REAL_C(0.0);
            c.kd = MDYN_REAL_C(0.0);
            c.t = t;
            (void)mdyn_simarm_command(d->sim, j, &c, js->enabled, now_us);
        }
    } else if (mdyn_odrive_is_encoder_request(f) == 1) {
        odrive_estimates(d, j);
    } else if (mdyn_odrive_is_clear_errors(f) == 1) {
        js->axis_error = 0U;
        js->fault = 0U;
    } else {
        /* other CANSimple messages: not simulated */
    }
}

static void odrive_tick(mdyn_vdrive *d, uint64_t now_us)
{
    int j;
    for (j = 0; j < d->n; ++j) {
        mdyn_vdrive_joint *js = &d->joint[j];
        if (deaf(d, j) != 0) {
            continue;
        }
        if ((js->axis_state == (uint8_t)MDYN_ODRIVE_STATE_CLOSED_LOOP) && (now_us > js->last_rx_us) &&
            ((now_us - js->last_rx_us) > (uint64_t)d->cfg.watchdog_us)) {
            odrive_idle(d, j, MDYN_VDRIVE_ODRIVE_WATCHDOG);
        }
        if (now_us >= js->next_heartbeat_us) {
            odrive_heartbeat(d, j);
            js->next_heartbeat_us = now_us + d->cfg.heartbeat_us;
        }
        if (now_us >= js->next_feedback_us) {
            odrive_estimates(d, j);
            js->next_feedback_us = now_us + d->cfg.feedback_us;
        }
    }
}

/* ---- Robstride / CyberGear ------------------------------------------------ */

static int robstride_encode_feedback(const mdyn_vdrive *d, int j, const reply_state *s, const void *ctx,
                                     mdyn_can_frame *out)
{
    const mdyn_vdrive_joint *js = &d->joint[j];
    mdyn_rs_feedback fb;
    (void)ctx;
    memset(&fb, 0, sizeof fb);
    fb.motor_id = (uint8_t)(d->cfg.first_id + (uint32_t)j);
    fb.host_id = (uint8_t)js->reply_id;
    fb.faults = (uint8_t)((js->fault != 0U) ? MDYN_RS_FAULT_OVERTEMPERATURE : 0U);
    fb.mode = (uint8_t)(((js->enabled != 0U) && (s->copy == 0)) ? MDYN_RS_MODE_RUN : MDYN_RS_MODE_RESET);
    fb.temp_decidegc = (uint16_t)(10U * (uint32_t)js->temperature);
    fb.p = mdyn_real_from_double(s->q);
    fb.v = mdyn_real_from_double(s->v);
    fb.t = mdyn_real_from_double(s->t);
    return mdyn_robstride_encode_feedback(&js->range, &fb, out);
}

static void robstride_feedback(mdyn_vdrive *d, int j) { reply_each_copy(d, j, robstride_encode_feedback, NULL); }

static void robstride_frame(mdyn_vdrive *d, const mdyn_can_frame *f, uint64_t now_us)
{
    uint32_t type;
    uint32_t data;
    uint32_t target;
    uint32_t host;
    uint32_t motor;
    uint8_t byte0;
    mdyn_mit_command c;
    mdyn_vdrive_joint *js;
    int j;
    if ((mdyn_robstride_split_id(f, &type, &data, &target) != MDYN_OK) || (f->len != 8U)) {
        return;
    }
    j = joint_of(d, target);
    if ((j < 0) || (deaf(d, j) != 0)) {
        return;
    }
    js = &d->joint[j];
    if (type == MDYN_RS_TYPE_OPERATION) {
        if (mdyn_robstride_decode_operation(&js->range, f, &c, &motor) != MDYN_OK) {
            return;
        }
        (void)mdyn_simarm_command(d->sim, j, &c, (js->enabled != 0U) && (js->fault == 0U), now_us);
    } else if (mdyn_robstride_decode_request(f, &type, &host, &motor, &byte0) == MDYN_OK) {
        if (type == MDYN_RS_TYPE_ENABLE) {
            if (js->fault == 0U) {
                set_enabled(d, j, 1); /* refused while a fault stands */
            }
        } else if (type == MDYN_RS_TYPE_STOP) {
            if (byte0 == 1U) {
                js->fault = 0U;
            }
            set_enabled(d, j, 0);
        } else {
            /* set zero (not simulated: the encoder keeps its zero), get ID */
        }
    } else {
        return; /* parameter access and the rest: not simulated */
    }
    robstride_feedback(d, j);
}

/* ---- MyActuator RMD-X V3 ---------------------------------------------------- */

static int16_t clamp_i16(double x)
{
    const double r = floor(x + 0.5);
    return (int16_t)((r > 32767.0) ? 32767.0 : ((r < -32768.0) ? -32768.0 : r));
}

static int myact_encode_reply(const mdyn_vdrive *d, int j, const reply_state *s, const void *ctx, mdyn_can_frame *out)
{
    const mdyn_vdrive_joint *js = &d->joint[j];
    const double deg = 180.0 / 3.14159265358979323846;
    mdyn_myact_reply r;
    memset(&r, 0, sizeof r);
    r.cmd = (uint8_t)*(const uint32_t *)ctx;
    r.temperature = (int8_t)((js->temperature > 127U) ? 127U : js->temperature);
    r.iq = clamp_i16(s->t / d->cfg.rated_torque * 100.0);
    r.speed_dps = clamp_i16(s->v * deg);
    r.angle_deg = clamp_i16(s->q * deg);
    r.brake_released = 1U;
    r.voltage = 480U; /* 48 V */
    r.errors = (s->copy != 0) ? 0U : js->myact_errors;
    r.angle_cdeg = clamp_i32(s->q * deg * 100.0);
    return mdyn_myact_encode_reply(js->reply_id, &r, out);
}

static void myact_reply(mdyn_vdrive *d, int j, uint32_t cmd) { reply_each_copy(d, j, myact_encode_reply, &cmd); }

static void myact_frame(mdyn_vdrive *d, const mdyn_can_frame *f, uint64_t now_us)
{
    uint32_t motor;
    uint32_t cmd;
    int16_t iq;
    mdyn_vdrive_joint *js;
    int j;
    if (mdyn_myact_decode_request(f, &motor, &cmd, &iq) != MDYN_OK) {
        return;
    }
    j = joint_of(d, motor);
    if ((j < 0) || (deaf(d, j) != 0)) {
        return;
    }
    js = &d->joint[j];
    if (cmd == MDYN_MYACT_CMD_TORQUE) {
        mdyn_mit_command c;
        /* the closed loop runs while no error is set */
        set_enabled(d, j, (js->myact_errors == 0U) ? 1 : 0);
        c.p = MDYN_REAL_C(0.0);
        c.v = MDYN_REAL_C(0.0);
        c.kp = MDYN_REAL_C(0.0);
        c.kd = MDYN_REAL_C(0.0);
        c.t = mdyn_real_from_double((double)iq * 0.01 * d->cfg.rated_torque);
        (void)mdyn_simarm_command(d->sim, j, &c, js->enabled, now_us);
    } else if ((cmd == MDYN_MYACT_CMD_SHUTDOWN) || (cmd == MDYN_MYACT_CMD_STOP)) {
        if (cmd == MDYN_MYACT_CMD_SHUTDOWN) {
            js->myact_errors = 0U;
            js->fault = 0U;
        }
        set_enabled(d, j, 0);
    } else if ((cmd != MDYN_MYACT_CMD_STATUS1) && (cmd != MDYN_MYACT_CMD_STATUS2) &&
               (cmd != MDYN_MYACT_CMD_MULTI_TURN_ANGLE)) {
        return; /* speed and position loops: not simulated, no answer */
    } else {
        /* the read requests: answered below */
    }
    myact_reply(d, j, cmd);
}

/* ---- the table and the common part --------------------------------------- */

/* One entry per protocol: adding one is an entry and its two functions. */
static const mdyn_vdrive_protocol protocols[] = {
    {"mit", mit_frame, mit_tick},
    {"mit-damiao", damiao_frame, mit_tick},
    {"cia402", cia402_frame, cia402_tick},
    {"odrive", odrive_frame, odrive_tick},
    {"robstride", robstride_frame, mit_tick},
    {"myactuator", myact_frame, mit_tick},
};

size_t mdyn_vdrive_protocols(const mdyn_vdrive_protocol **table)
{
    if (table != NULL) {
        *table = protocols;
    }
    return sizeof protocols / sizeof protocols[0];
}

const mdyn_vdrive_protocol *mdyn_vdrive_find(const char *name)
{
    size_t k;
    if (name == NULL) {
        return NULL;
    }
    for (k = 0; k < sizeof protocols / sizeof protocols[0]; ++k) {
        if (strcmp(protocols[k].name, name) == 0) {
            return &protocols[k];
        }
    }
    return NULL;
}

void mdyn_vdrive_config_default(mdyn_vdrive_config *cfg)
{
    cfg->first_id = 1U;
    cfg->master_id = 0U;
    cfg->watchdog_us = 25000U;
    cfg->heartbeat_us = 100000U;
    cfg->feedback_us = 10000U;
    cfg->tpdo_us = 0U;
    cfg->counts_per_turn = 65536.0;
    cfg->rated_torque = 1.0;
    cfg->fd = 0U;
}

/* The reply / node ID joint j has by default. */
static uint32_t default_reply_id(const mdyn_vdrive *d, int j)
{
    uint32_t id = d->cfg.first_id + (uint32_t)j;
    if ((d->proto->frame == mit_frame) || (d->proto->frame == robstride_frame)) {
        id = d->cfg.master_id;
    } else if (d->proto->frame == damiao_frame) {
        id = d->cfg.master_id + (uint32_t)j;
    }
    return id;
}

int mdyn_vdrive_init(mdyn_vdrive *d, const mdyn_vdrive_protocol *proto, mdyn_simarm *sim,
                     const mdyn_vdrive_config *cfg, mdyn_vdrive_send_fn send, void *send_ctx)
{
    int j;
    uint32_t max_node = 0x7FFU;
    uint32_t min_node = 0U;
    if ((d == NULL) || (proto == NULL) || (sim == NULL) || (cfg == NULL) || (send == NULL)) {
        return MDYN_ERR_NULL;
    }
    if (proto->frame == cia402_frame) {
        min_node = 1U;
        max_node = MDYN_CANOPEN_NODE_MAX;
    } else if (proto->frame == odrive_frame) {
        max_node = MDYN_ODRIVE_NODE_MAX;
    } else if (proto->frame == damiao_frame) {
        max_node = 15U; /* the motor ID travels in a nibble of the reply */
    } else if (proto->frame == robstride_frame) {
        min_node = 1U;
        max_node = MDYN_RS_NODE_MAX;
        if ((cfg->master_id > MDYN_RS_NODE_MAX) ||
            ((cfg->master_id >= cfg->first_id) && (cfg->master_id < (cfg->first_id + (uint32_t)sim->model->n)))) {
            return MDYN_ERR_BAD_ARG; /* the host ID is no motor's */
        }
    } else if (proto->frame == myact_frame) {
        min_node = MDYN_MYACT_ID_MIN;
        max_node = MDYN_MYACT_ID_MAX;
    } else {
        /* MIT: any standard ID */
    }
    if ((cfg->first_id < min_node) || ((cfg->first_id + (uint32_t)sim->model->n - 1U) > max_node) ||
        ((cfg->master_id + (uint32_t)sim->model->n) > 0x800U) || (cfg->heartbeat_us == 0U) ||
        (cfg->feedback_us == 0U) || (cfg->watchdog_us == 0U) || !(cfg->counts_per_turn > 0.0) ||
        !(cfg->rated_torque > 0.0)) {
        return MDYN_ERR_BAD_ARG;
    }
    memset(d, 0, sizeof *d);
    d->proto = proto;
    d->sim = sim;
    d->cfg = *cfg;
    d->n = sim->model->n;
    d->duplicate = -1;
    d->send = send;
    d->send_ctx = send_ctx;
    d->tx_joint = -1;
    for (j = 0; j < d->n; ++j) {
        mdyn_vdrive_joint *js = &d->joint[j];
        js->powered = 1U;
        js->statusword = 0x0240U;
        js->nmt = (uint8_t)MDYN_CANOPEN_HB_BOOTUP;
        js->axis_state = (uint8_t)MDYN_ODRIVE_STATE_IDLE;
        js->temperature = 30U;
        js->reply_id = default_reply_id(d, j);
        js->range = sim->cfg.range;
        js->rpdo.mode = 0;
        set_enabled(d, j, 0);
    }
    return MDYN_OK;
}

void mdyn_vdrive_handle_frame(mdyn_vdrive *d, const mdyn_can_frame *f, uint64_t now_us)
{
    if ((d == NULL) || (f == NULL) || ((f->flags & MDYN_CAN_FLAG_ERR) != 0U)) {
        return;
    }
    /* CAN FD frames only for Damiao drives told to take them */
    if (((f->flags & MDYN_CAN_FLAG_FD) == 0U) || ((d->cfg.fd != 0U) && (d->proto->frame == damiao_frame))) {
        d->proto->frame(d, f, now_us);
    }
}

void mdyn_vdrive_tick(mdyn_vdrive *d, uint64_t now_us)
{
    if (d != NULL) {
        d->proto->tick(d, now_us);
    }
}

int mdyn_vdrive_set_power(mdyn_vdrive *d, int j, int on, uint64_t now_us)
{
    int k;
    if (d == NULL) {
        return MDYN_ERR_NULL;
    }
    if ((j < -1) || (j >= d->n)) {
        return MDYN_ERR_BAD_INDEX;
    }
    for (k = 0; k < d->n; ++k) {
        mdyn_vdrive_joint *js = &d->joint[k];
        if ((j >= 0) && (k != j)) {
            continue;
        }
        set_enabled(d, k, 0);
        js->fault = 0U;
        js->axis_error = 0U;
        js->axis_state = (uint8_t)MDYN_ODRIVE_STATE_IDLE;
        js->torque_mode = 0U;
        js->statusword = 0x0240U;
        js->rpdo_pending = 0U;
        js->nmt = (uint8_t)MDYN_CANOPEN_HB_BOOTUP;
        js->myact_errors = 0U;
        /* the first tick after power returns boots (CiA 402) or sends */
        js->next_heartbeat_us = 0U;
        js->next_feedback_us = 0U;
        js->last_rx_us = now_us;
        js->powered = (on != 0) ? 1U : 0U;
    }
    return MDYN_OK;
}

int mdyn_vdrive_drive_fault(mdyn_vdrive *d, int j, uint64_t now_us)
{
    mdyn_vdrive_joint *js;
    (void)now_us;
    if (d == NULL) {
        return MDYN_ERR_NULL;
    }
    if ((j < 0) || (j >= d->n)) {
        return MDYN_ERR_BAD_INDEX;
    }
    js = &d->joint[j];
    js->fault = 1U;
    set_enabled(d, j, 0);
    if (d->proto->frame == cia402_frame) {
        mdyn_can_frame out;
        js->statusword = 0x0208U;
        if ((deaf(d, j) == 0) && (mdyn_canopen_encode_emcy(js->reply_id, (uint16_t)MDYN_VDRIVE_CIA402_EMCY_FAULT, 0x03U,
                                                          &out) == MDYN_OK)) {
            vd_send_joint(d, j, &out);
        }
    } else if (d->proto->frame == odrive_frame) {
        odrive_idle(d, j, MDYN_VDRIVE_ODRIVE_MOTOR_FAILED);
    } else if (d->proto->frame == myact_frame) {
        js->myact_errors = (uint16_t)MDYN_VDRIVE_MYACT_OVERCURRENT;
    } else if ((d->proto->frame == robstride_frame) && (deaf(d, j) == 0)) {
        /* the fault report (type 21), at once; the feedback frames that
         * follow carry the fault bit */
        mdyn_rs_fault fl;
        mdyn_can_frame out;
        fl.motor_id = (uint8_t)(d->cfg.first_id + (uint32_t)j);
        fl.host_id = (uint8_t)js->reply_id;
        fl.fault = MDYN_VDRIVE_RS_FAULT_WORD;
        fl.warning = 0U;
        if (mdyn_robstride_encode_fault(&fl, &out) == MDYN_OK) {
            vd_send_joint(d, j, &out);
        }
    } else {
        /* MIT, Damiao: the replies show it (Damiao's state nibble) */
    }
    return MDYN_OK;
}

int mdyn_vdrive_set_damiao_range(mdyn_vdrive *d, int j, double pmax, double vmax, double tmax)
{
    mdyn_mit_range *r;
    if (d == NULL) {
        return MDYN_ERR_NULL;
    }
    if ((j < 0) || (j >= d->n)) {
        return MDYN_ERR_BAD_INDEX;
    }
    if (!(pmax > 0.0) || !(vmax > 0.0) || !(tmax > 0.0) || !(pmax < 1e30) || !(vmax < 1e30) || !(tmax < 1e30)) {
        return MDYN_ERR_BAD_ARG;
    }
    r = &d->joint[j].range;
    r->p_min = mdyn_real_from_double(-pmax);
    r->p_max = mdyn_real_from_double(pmax);
    r->v_min = mdyn_real_from_double(-vmax);
    r->v_max = mdyn_real_from_double(vmax);
    r->t_min = mdyn_real_from_double(-tmax);
    r->t_max = mdyn_real_from_double(tmax);
    return MDYN_OK;
}
