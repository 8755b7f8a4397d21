/*
 * jointbus.c - the joint bus: ID ownership and checks, reception and
 * decoding into SI joint state, freshness, torque commands, the enable and
 * disable sequences, anomaly counters.
 */
#include <stddef.h>
#include <stdint.h>

#include "mdyn/mdyn_jointbus.h"
#include "can_internal.h"

/* ---------------------------------------------------------------- IDs -- */

/* How a joint uses a range of IDs. */
#define USE_RX 1U
#define USE_TX 2U
#define USE_BROADCAST 3U /* CiA 402 NMT / SYNC, shared by every CiA 402 joint */
/* Discriminators of MIT reply IDs: family in bits 8.., value in bits 0..7. */
#define DISC_NONE 0U
#define DISC_MIT_ORIGINAL 0x100U
#define DISC_MIT_DAMIAO 0x200U
#define MAX_USES 8U

typedef struct id_use {
    uint32_t lo;
    uint32_t hi;
    uint32_t kind;
    uint32_t disc;
} id_use;

static int is_mit(const mdyn_can_joint_config *c)
{
    return (((uint32_t)c->protocol == MDYN_CAN_PROTO_MIT) ||
            ((uint32_t)c->protocol == MDYN_CAN_PROTO_MIT_DAMIAO))
               ? 1
               : 0;
}

/* The other protocols, 0 when compiled out (MDYN_CAN_WITH_*): every branch
 * behind them is then dead code, which the compiler drops with the calls
 * into the codec. */
static int is_odrive(const mdyn_can_joint_config *c)
{
#if MDYN_CAN_WITH_ODRIVE
    return ((uint32_t)c->protocol == MDYN_CAN_PROTO_ODRIVE) ? 1 : 0;
#else
    (void)c;
    return 0;
#endif
}

static int is_cia402(const mdyn_can_joint_config *c)
{
#if MDYN_CAN_WITH_CIA402
    return ((uint32_t)c->protocol == MDYN_CAN_PROTO_CIA402) ? 1 : 0;
#else
    (void)c;
    return 0;
#endif
}

static int is_robstride(const mdyn_can_joint_config *c)
{
#if MDYN_CAN_WITH_ROBSTRIDE
    return ((uint32_t)c->protocol == MDYN_CAN_PROTO_ROBSTRIDE) ? 1 : 0;
#else
    (void)c;
    return 0;
#endif
}

static int is_myact(const mdyn_can_joint_config *c)
{
#if MDYN_CAN_WITH_MYACTUATOR
    return ((uint32_t)c->protocol == MDYN_CAN_PROTO_MYACTUATOR) ? 1 : 0;
#else
    (void)c;
    return 0;
#endif
}

/* 1 when joint c's torques (and feedback) are integer counts converted
 * through the joint's units (CiA 402 per mille, MyActuator 0.01 A). */
static int counts_torque(const mdyn_can_joint_config *c)
{
    return ((is_cia402(c) != 0) || (is_myact(c) != 0)) ? 1 : 0;
}

static const mdyn_cia402_mapping *mapping_of(const mdyn_can_joint_config *c)
{
    return (c->cia402_mapping != NULL) ? c->cia402_mapping : mdyn_cia402_default_mapping();
}

static void add_use(id_use *u, uint32_t *n, uint32_t lo, uint32_t hi, uint32_t kind, uint32_t disc)
{
    if (*n < MAX_USES) {
        u[*n].lo = lo;
        u[*n].hi = hi;
        u[*n].kind = kind;
        u[*n].disc = disc;
        ++*n;
    }
}

/* The IDs joint c sends and receives on. */
static uint32_t joint_uses(const mdyn_can_joint_config *c, id_use *u)
{
    uint32_t n = 0U;
    const uint32_t node = (uint32_t)c->node_id;
    switch ((uint32_t)c->protocol) {
    case MDYN_CAN_PROTO_MIT:
        add_use(u, &n, c->reply_id, c->reply_id, USE_RX, DISC_MIT_ORIGINAL | (node & 0xFFU));
        add_use(u, &n, node, node, USE_TX, DISC_NONE);
        break;
    case MDYN_CAN_PROTO_MIT_DAMIAO:
        add_use(u, &n, c->reply_id, c->reply_id, USE_RX, DISC_MIT_DAMIAO | (node & 0x0FU));
        add_use(u, &n, node, node, USE_TX, DISC_NONE);
        break;
    case MDYN_CAN_PROTO_ODRIVE:
        /* The node's whole block: commands out, feedback in. */
        add_use(u, &n, node << 5U, (node << 5U) | 0x1FU, USE_RX, DISC_NONE);
        break;
#if MDYN_CAN_WITH_MYACTUATOR
    case MDYN_CAN_PROTO_MYACTUATOR:
        add_use(u, &n, MDYN_MYACT_REPLY_BASE + node, MDYN_MYACT_REPLY_BASE + node, USE_RX, DISC_NONE);
        add_use(u, &n, MDYN_MYACT_REQUEST_BASE + node, MDYN_MYACT_REQUEST_BASE + node, USE_TX, DISC_NONE);
        break;
#endif
    default: {
        /* CiA 402 (Robstride joints use extended IDs only: none of the
         * standard ones, see check_ids) */
        const mdyn_cia402_mapping *m = (is_cia402(c) != 0) ? mapping_of(c) : NULL;
        if (m != NULL) {
            uint32_t k;
            for (k = 0U; k < MDYN_CIA402_N_TPDO; ++k) {
                if (m->tpdo[k].n_entries != 0U) {
                    const uint32_t id = (uint32_t)m->tpdo[k].cob_base + node;
                    add_use(u, &n, id, id, USE_RX, DISC_NONE);
                }
            }
            add_use(u, &n, MDYN_CANOPEN_COB_HEARTBEAT + node, MDYN_CANOPEN_COB_HEARTBEAT + node, USE_RX,
                    DISC_NONE);
            add_use(u, &n, MDYN_CANOPEN_COB_EMCY + node, MDYN_CANOPEN_COB_EMCY + node, USE_RX, DISC_NONE);
            add_use(u, &n, (uint32_t)m->rpdo.cob_base + node, (uint32_t)m->rpdo.cob_base + node, USE_TX,
                    DISC_NONE);
            add_use(u, &n, MDYN_CANOPEN_COB_NMT, MDYN_CANOPEN_COB_NMT, USE_BROADCAST, DISC_NONE);
            add_use(u, &n, MDYN_CANOPEN_COB_SYNC, MDYN_CANOPEN_COB_SYNC, USE_BROADCAST, DISC_NONE);
        }
        break;
    }
    }
    return n;
}

/* 1 when two uses of different joints conflict. */
static int uses_conflict(const id_use *a, const id_use *b)
{
    int conflict = 0;
    if ((a->lo <= b->hi) && (b->lo <= a->hi)) {
        conflict = 1;
        if ((a->kind == USE_BROADCAST) && (b->kind == USE_BROADCAST)) {
            conflict = 0;
        }
        if ((a->kind == USE_RX) && (b->kind == USE_RX) && (a->disc != DISC_NONE) &&
            ((a->disc >> 8U) == (b->disc >> 8U)) && (a->disc != b->disc)) {
            conflict = 0; /* same MIT layout, distinct motor IDs */
        }
    }
    return conflict;
}

static int check_ids(const mdyn_can_joint_config *joints, int n)
{
    int ok = 1;
    int i;
    int any_cia = 0;
    for (i = 0; i < n; ++i) {
        if (is_cia402(&joints[i]) != 0) {
            any_cia = 1;
        }
    }
    for (i = 0; (i < n) && (ok != 0); ++i) {
        id_use ua[MAX_USES];
        const uint32_t na = joint_uses(&joints[i], ua);
        int j;
        if ((any_cia != 0) && (is_mit(&joints[i]) != 0) &&
            (((uint32_t)joints[i].reply_id == MDYN_CANOPEN_COB_NMT) ||
             ((uint32_t)joints[i].reply_id == MDYN_CANOPEN_COB_SYNC))) {
            ok = 0;
        }
        for (j = i + 1; (j < n) && (ok != 0); ++j) {
            id_use ub[MAX_USES];
            /* Robstride feedback names the motor in ID bits 15..8: one motor
             * ID per bus (whatever the host IDs) */
            if ((is_robstride(&joints[i]) != 0) && (is_robstride(&joints[j]) != 0) &&
                (joints[i].node_id == joints[j].node_id)) {
                ok = 0;
            }
            const uint32_t nb = joint_uses(&joints[j], ub);
            uint32_t a;
            uint32_t b;
            for (a = 0U; a < na; ++a) {
                for (b = 0U; b < nb; ++b) {
                    if (uses_conflict(&ua[a], &ub[b]) != 0) {
                        ok = 0;
                    }
                }
            }
        }
    }
    return ok;
}

int mdyn_jointbus_init(mdyn_jointbus *bus, const mdyn_can_joint_config *joints, int n,
                       const mdyn_can_transport *transport)
{
    static const mdyn_jointbus zero = {0};
    int i;
    int rc = MDYN_OK;
    if ((bus == NULL) || (joints == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((n < 1) || (n > MDYN_JOINTBUS_MAX_JOINTS)) {
        return MDYN_ERR_TOO_MANY_JOINTS;
    }
    *bus = zero;
    for (i = 0; (i < n) && (rc == MDYN_OK); ++i) {
        /* checks the joint; its factors, once: the torque of every
         * protocol (with the torque scale and offset, no division per
         * cycle), the counts of CiA 402 and MyActuator */
        rc = mdyn_can_joint_units_init(&joints[i], &bus->units[i]);
    }
    if ((rc == MDYN_OK) && (check_ids(joints, n) == 0)) {
        rc = MDYN_ERR_CAN_BAD_CONFIG;
    }
    if (rc != MDYN_OK) {
        *bus = zero;
    } else {
        bus->config = joints;
        bus->transport = transport;
        bus->n = n;
        bus->retry_us = 20000U;
        bus->sequence_timeout_us = 1000000U;
        bus->use_sync = 1U;
        bus->status_interval_us = 100000U;
        for (i = 0; i < n; ++i) {
            bus->joint[i].mode = (uint8_t)MDYN_JOINT_DISABLED;
            bus->joint[i].nmt_state = (uint8_t)MDYN_CANOPEN_HB_BOOTUP;
            if (is_mit(&joints[i]) != 0) {
                mdyni_mit_torque_head(&joints[i].mit_range, bus->mit_head[i]);
            }
            if (is_cia402(&joints[i]) != 0) {
                bus->any_cia402 = 1U;
            }
            if (is_myact(&joints[i]) != 0) {
                ++bus->n_myact;
            }
        }
    }
    return rc;
}

/* MIT joints listening on f's ID: the one named by byte 0, or a code. */
/* 1 when byte 0 of reply f names MIT joint c's motor. */
static int mit_motor_matches(const mdyn_can_joint_config *c, const mdyn_can_frame *f)
{
    int match = 0;
    const uint32_t node = (uint32_t)c->node_id;
    const uint32_t b0 = (uint32_t)f->data[0];
    if ((uint32_t)c->protocol == MDYN_CAN_PROTO_MIT) {
        if (b0 == node) {
            match = 1;
        }
    } else if ((b0 & 0x0FU) == (node & 0x0FU)) {
        match = 1;
    }
    return match;
}

/* 1 for a CAN FD data frame with a standard ID (Damiao replies on FD joints). */
static int mit_fd_readable(const mdyn_can_frame *f)
{
    return ((((uint32_t)f->flags & CAN_KIND_FLAGS) == MDYN_CAN_FLAG_FD) && (f->id <= MDYN_CAN_STD_ID_MAX)) ? 1 : 0;
}

static int find_mit(const mdyn_jointbus *bus, const mdyn_can_frame *f, int *candidates)
{
    int i;
    int found = MDYN_ERR_CAN_UNKNOWN_ID;
    int readable = 0;
    *candidates = 0;
    if (((can_is_std_data(f) != 0) || (mit_fd_readable(f) != 0)) && (f->len >= 1U)) {
        readable = 1;
    }
    for (i = 0; i < bus->n; ++i) {
        const mdyn_can_joint_config *c = &bus->config[i];
        if ((is_mit(c) != 0) && ((uint32_t)c->reply_id == f->id)) {
            ++*candidates;
            if ((readable != 0) && (mit_motor_matches(c, f) != 0)) {
                found = i;
            }
        }
    }
    if ((found < 0) && (*candidates > 0)) {
        if (readable == 0) {
            found = MDYN_ERR_CAN_BAD_FRAME;
        } else if (*candidates == 1) {
            found = MDYN_ERR_CAN_BAD_VALUE; /* a dedicated reply ID naming another motor */
        } else {
            found = MDYN_ERR_CAN_UNKNOWN_ID;
        }
    }
    return found;
}

/* 1 when the standard ID id belongs to CiA 402 / ODrive joint c. */
static int owns_id(const mdyn_can_joint_config *c, uint32_t id)
{
    int owns = 0;
    const uint32_t node = (uint32_t)c->node_id;
    if (is_odrive(c) != 0) {
        if ((id >> 5U) == node) {
            owns = 1;
        }
    } else if (is_myact(c) != 0) {
        if (id == (MDYN_MYACT_REPLY_BASE + node)) {
            owns = 1;
        }
    } else if (is_cia402(c) != 0) {
        const mdyn_cia402_mapping *m = mapping_of(c);
        uint32_t k;
        if ((id == (MDYN_CANOPEN_COB_HEARTBEAT + node)) || (id == (MDYN_CANOPEN_COB_EMCY + node))) {
            owns = 1;
        }
        for (k = 0U; k < MDYN_CIA402_N_TPDO; ++k) {
            if ((m->tpdo[k].n_entries != 0U) && (id == ((uint32_t)m->tpdo[k].cob_base + node))) {
                owns = 1;
            }
        }
    }
    return owns;
}

/* 1 when the extended ID id comes from Robstride joint c to its host: the
 * motor -> host types with the motor ID in bits 15..8 and the host ID as
 * target (feedback 2, parameter reply 17, fault report 21), a fault report
 * in the manual's layout (host ID in bits 15..8, the motor as target), a
 * get-ID reply (data = the motor ID, target 0xFE). Host -> motor types
 * (1, 3, 4, 6, 18) never belong to a joint. */
static int robstride_owns(const mdyn_can_joint_config *c, uint32_t id)
{
    const uint32_t type = id >> 24U;
    const uint32_t data = (id >> 8U) & 0xFFFFU;
    const uint32_t hi = data & 0xFFU;
    const uint32_t lo = id & 0xFFU;
    const uint32_t node = (uint32_t)c->node_id;
    const uint32_t host = (uint32_t)c->reply_id;
    int owns = 0;
    if ((type == MDYN_RS_TYPE_FEEDBACK) || (type == MDYN_RS_TYPE_PARAM_READ) || (type == MDYN_RS_TYPE_FAULT)) {
        if ((hi == node) && (lo == host)) {
            owns = 1;
        }
    }
    if ((type == MDYN_RS_TYPE_FAULT) && (hi == host) && (lo == node)) {
        owns = 1;
    }
    if ((type == MDYN_RS_TYPE_GET_ID) && (data == node) && (lo == MDYN_RS_GET_ID_REPLY_TARGET)) {
        owns = 1;
    }
    return owns;
}

/* mdyn_jointbus_find for non-NULL arguments. */
static int find_joint(const mdyn_jointbus *bus, const mdyn_can_frame *f)
{
    int found = MDYN_ERR_CAN_UNKNOWN_ID;
    int candidates = 0;
    if ((((uint32_t)f->flags & (MDYN_CAN_FLAG_ERR | MDYN_CAN_FLAG_EXT)) == MDYN_CAN_FLAG_EXT) &&
        (f->id <= MDYN_CAN_EXT_ID_MAX)) {
        int i;
        for (i = 0; (i < bus->n) && (found < 0); ++i) {
            if ((is_robstride(&bus->config[i]) != 0) && (robstride_owns(&bus->config[i], f->id) != 0)) {
                found = i;
            }
        }
    }
    if ((((uint32_t)f->flags & (MDYN_CAN_FLAG_ERR | MDYN_CAN_FLAG_EXT)) == 0U) &&
        (f->id <= MDYN_CAN_STD_ID_MAX)) {
        int i;
        found = find_mit(bus, f, &candidates);
        for (i = 0; (i < bus->n) && (candidates == 0) && (found < 0); ++i) {
            if (owns_id(&bus->config[i], f->id) != 0) {
                found = i;
            }
        }
    }
    return found;
}

int mdyn_jointbus_find(const mdyn_jointbus *bus, const mdyn_can_frame *f)
{
    if ((bus == NULL) || (f == NULL) || (bus->config == NULL)) {
        return MDYN_ERR_NULL;
    }
    return find_joint(bus, f);
}

/* ---------------------------------------------------------- reception -- */

static void set_fault(mdyn_jointbus *bus, int j)
{
    if (bus->joint[j].mode != (uint8_t)MDYN_JOINT_FAULT) {
        bus->joint[j].mode = (uint8_t)MDYN_JOINT_FAULT;
        ++bus->counters.drive_faults;
    }
}

/* Stores the position / velocity / torque converted into p, v, tq (those
 * whose raw pointer is not NULL) when rc is MDYN_OK; MDYN_OK or a code. */
/* A refused frame: counted by reason, and with MDYN_PLAUSIBILITY_FAULT the
 * joint is faulted. Returns MDYN_ERR_CAN_BAD_VALUE (the frame is dropped). */
static int refuse_implausible(mdyn_jointbus *bus, int j, uint32_t why)
{
    mdyn_jointbus_counters *c = &bus->counters;
    if ((why & MDYN_JOINT_IMPLAUSIBLE_JUMP) != 0U) {
        ++c->implausible_jump;
    }
    if ((why & MDYN_JOINT_IMPLAUSIBLE_RANGE) != 0U) {
        ++c->implausible_range;
    }
    if ((why & MDYN_JOINT_IMPLAUSIBLE_HOT) != 0U) {
        ++c->implausible_hot;
    }
    if ((why & MDYN_JOINT_IMPLAUSIBLE_DUPLICATE) != 0U) {
        ++c->implausible_duplicate;
    }
    bus->joint[j].implausible = (uint8_t)why;
    if ((uint32_t)bus->plausibility[j].action == MDYN_PLAUSIBILITY_FAULT) {
        set_fault(bus, j);
    }
    return MDYN_ERR_CAN_BAD_VALUE;
}

/* The position checks of a new position p at time t: MDYN_JOINT_IMPLAUSIBLE_* bits. */
static uint32_t position_implausible(const mdyn_jointbus *bus, int j, mdyn_real p, uint64_t t)
{
    const mdyn_joint_plausibility *k = &bus->plausibility[j];
    const mdyn_joint_state *s = &bus->joint[j];
    uint32_t why = 0U;
    if (mdyn_lt(k->position_min, k->position_max) &&
        (mdyn_lt(p, mdyn_sub(k->position_min, k->position_margin)) ||
         mdyn_gt(p, mdyn_add(k->position_max, k->position_margin)))) {
        why |= MDYN_JOINT_IMPLAUSIBLE_RANGE;
    }
    if (mdyn_gt(k->max_velocity, MDYN_REAL_C(0.0)) && (((uint32_t)s->have & MDYN_JOINT_HAVE_POSITION) != 0U) &&
        (t >= s->last_feedback_us)) {
        const mdyn_real dt = mdyn_real_from_us(t - s->last_feedback_us);
        const mdyn_real allowed = mdyn_madd(k->position_margin, k->max_velocity, dt);
        if (mdyn_gt(mdyn_abs(mdyn_sub(p, s->position)), allowed)) {
            why |= MDYN_JOINT_IMPLAUSIBLE_JUMP;
        }
    }
    return why;
}

/* MIT joints: a frame went to joint j's motor (duplicate window). */
static void note_sent(mdyn_jointbus *bus, int j)
{
    mdyn_jointbus_seq *q = &bus->seq[j];
    if (q->sent_window < 255U) {
        ++q->sent_window;
    }
}

/* MIT joints: a reply of joint j; 1 when its window shows more replies
 * than one per frame sent (40 for 32), which closes the window. */
static int duplicate_reply(mdyn_jointbus *bus, int j)
{
    mdyn_jointbus_seq *q = &bus->seq[j];
    int dup = 0;
    if (q->replies_window < 255U) {
        ++q->replies_window;
    }
    if (q->replies_window > 40U) {
        if (q->sent_window <= 32U) {
            dup = 1;
        }
        q->sent_window = 0U;
        q->replies_window = 0U;
    } else if (q->sent_window >= 32U) {
        q->sent_window = 0U; /* a window of 32 frames without excess */
        q->replies_window = 0U;
    } else {
        /* the window goes on */
    }
    return dup;
}

static int commit_feedback(mdyn_jointbus *bus, int j, int rc, const void *raw_p, const void *raw_v,
                           const void *raw_t, mdyn_real p, mdyn_real v, mdyn_real tq, uint64_t t)
{
    mdyn_joint_state *s = &bus->joint[j];
    int r = rc;
    uint32_t why = 0U;
    if ((r == MDYN_OK) && (bus->plausibility != NULL)) {
        if ((is_mit(&bus->config[j]) != 0) && (duplicate_reply(bus, j) != 0)) {
            why |= MDYN_JOINT_IMPLAUSIBLE_DUPLICATE;
        }
        if (raw_p != NULL) {
            why |= position_implausible(bus, j, p, t);
        }
    }
    if (r != MDYN_OK) {
        r = MDYN_ERR_CAN_BAD_VALUE;
    } else if (why != 0U) {
        r = refuse_implausible(bus, j, why);
    } else {
        if (raw_p != NULL) {
            s->position = p;
            s->have |= (uint8_t)MDYN_JOINT_HAVE_POSITION;
        }
        if (raw_v != NULL) {
            s->velocity = v;
            s->have |= (uint8_t)MDYN_JOINT_HAVE_VELOCITY;
        }
        if (raw_t != NULL) {
            s->torque = tq;
            s->have |= (uint8_t)MDYN_JOINT_HAVE_TORQUE;
        }
        if ((raw_p != NULL) || (raw_v != NULL)) {
            s->last_feedback_us = t;
            ++s->feedback_count;
        }
    }
    return r;
}

/* *si = k raw - offset for a real protocol value raw: MDYN_OK, or
 * MDYN_ERR_NONFINITE_ARG (raw not finite) / MDYN_ERR_NONFINITE_RESULT
 * (overflow, a fixed-point saturation), *si unchanged. */
static int real_to_si(mdyn_scale k, mdyn_real raw, mdyn_real offset, mdyn_real *si)
{
    const uint32_t mark = mdyn_overflow_mark();
    int rc = MDYN_ERR_NONFINITE_ARG;
    if (mdyn_isfinite(raw) != 0) {
        const mdyn_real y = mdyn_sub(mdyn_scale_apply(k, raw), offset);
        rc = MDYN_ERR_NONFINITE_RESULT;
        if ((mdyn_isfinite(y) != 0) && (mdyn_overflow_since(mark) == 0)) {
            *si = y;
            rc = MDYN_OK;
        }
    }
    return rc;
}

/* Stores converted position / velocity / torque; MDYN_OK or a code. */
static int store_feedback(mdyn_jointbus *bus, int j, const mdyn_real *raw_p, const mdyn_real *raw_v,
                          const mdyn_real *raw_t, uint64_t t)
{
    const mdyn_can_joint_units *u = &bus->units[j];
    const mdyn_joint_state *s = &bus->joint[j];
    mdyn_real p = s->position;
    mdyn_real v = s->velocity;
    mdyn_real tq = s->torque;
    int rc = MDYN_OK;
    /* the factors of mdyn_can_joint_units_init: a product each, no division */
    if (raw_p != NULL) {
        rc = real_to_si(u->position_to_si, *raw_p, u->zero_offset, &p);
    }
    if ((rc == MDYN_OK) && (raw_v != NULL)) {
        rc = real_to_si(u->velocity_to_si, *raw_v, MDYN_REAL_C(0.0), &v);
    }
    if ((rc == MDYN_OK) && (raw_t != NULL)) {
        rc = can_torque_from_raw(&bus->units[j], *raw_t, &tq);
    }
    return commit_feedback(bus, j, rc, raw_p, raw_v, raw_t, p, v, tq, t);
}

/* The same for integer counts (CiA 402), through the joint's units: int32
 * positions of any multi-turn count convert, exactly in every build. */
static int store_counts(mdyn_jointbus *bus, int j, const int32_t *raw_p, const int32_t *raw_v,
                        const int32_t *raw_t, uint64_t t)
{
    const mdyn_can_joint_units *u = &bus->units[j];
    const mdyn_joint_state *s = &bus->joint[j];
    mdyn_real p = s->position;
    mdyn_real v = s->velocity;
    mdyn_real tq = s->torque;
    int rc = MDYN_OK;
    if (raw_p != NULL) {
        rc = mdyn_can_joint_position_from_counts(u, *raw_p, &p);
    }
    if ((rc == MDYN_OK) && (raw_v != NULL)) {
        rc = mdyn_can_joint_velocity_from_counts(u, *raw_v, &v);
    }
    if ((rc == MDYN_OK) && (raw_t != NULL)) {
        rc = mdyn_can_joint_torque_from_counts(u, *raw_t, &tq);
    }
    return commit_feedback(bus, j, rc, raw_p, raw_v, raw_t, p, v, tq, t);
}

/* A reported temperature against the joint's limit: MDYN_OK, or the
 * refusal's code (the position of the same frame is kept: it is plausible). */
static int check_temperature(mdyn_jointbus *bus, int j, uint32_t celsius)
{
    int rc = MDYN_OK;
    if (bus->plausibility != NULL) {
        const uint32_t limit = (uint32_t)bus->plausibility[j].temperature_max;
        if ((limit > 0U) && (celsius > limit)) {
            rc = refuse_implausible(bus, j, MDYN_JOINT_IMPLAUSIBLE_HOT);
        }
    }
    return rc;
}

/* 1 when a sequence frame went out no later than t. */
static int answered(const mdyn_jointbus *bus, int j, uint64_t t)
{
    return ((bus->seq[j].sent != 0U) && (t >= bus->seq[j].sent_us)) ? 1 : 0;
}

/* 1 for a Damiao error code, or a Damiao motor that left its enabled state. */
static int mit_fault(int damiao, uint32_t error, uint32_t mode)
{
    return ((damiao != 0) && ((error >= 2U) || ((mode == MDYN_JOINT_ENABLED) && (error != 1U)))) ? 1 : 0;
}

/* The mode change a MIT reply causes. error: Damiao state nibble. */
static void mit_transition(mdyn_jointbus *bus, int j, int damiao, uint32_t error, uint64_t t)
{
    mdyn_joint_state *s = &bus->joint[j];
    const uint32_t mode = (uint32_t)s->mode;
    if (mit_fault(damiao, error, mode) != 0) {
        set_fault(bus, j);
    } else if ((mode == MDYN_JOINT_ENABLING) && (answered(bus, j, t) != 0)) {
        if ((damiao == 0) || (error == 1U)) {
            s->mode = (uint8_t)MDYN_JOINT_ENABLED;
        }
    } else if ((mode == MDYN_JOINT_DISABLING) && (answered(bus, j, t) != 0)) {
        if ((damiao == 0) || (error == 0U)) {
            s->mode = (uint8_t)MDYN_JOINT_DISABLED;
        }
    }
}

/* A Damiao FD joint takes its replies as FD or classic frames: an FD one
 * is decoded as the classic frame it carries (*g), a classic one counted.
 * Returns the frame to decode. */
static const mdyn_can_frame *fd_reply(mdyn_jointbus *bus, int j, const mdyn_can_frame *f, mdyn_can_frame *g)
{
    const mdyn_can_frame *d = f;
    if (bus->config[j].fd_flags != 0U) {
        if (((uint32_t)f->flags & MDYN_CAN_FLAG_FD) != 0U) {
            *g = *f;
            g->flags = (uint8_t)((uint32_t)f->flags & ~(MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS));
            d = g;
        } else {
            ++bus->counters.fd_classic_replies;
        }
    }
    return d;
}

static int rx_mit(mdyn_jointbus *bus, int j, const mdyn_can_frame *f, uint64_t t)
{
    const mdyn_can_joint_config *c = &bus->config[j];
    mdyn_joint_state *s = &bus->joint[j];
    int damiao = 0;
    uint32_t layout = MDYN_MIT_REPLY_ORIGINAL;
    mdyn_mit_reply r;
    mdyn_can_frame g;
    const mdyn_can_frame *d = f;
    int rc;
    if ((uint32_t)c->protocol == MDYN_CAN_PROTO_MIT_DAMIAO) {
        damiao = 1;
        layout = MDYN_MIT_REPLY_DAMIAO;
        d = fd_reply(bus, j, f, &g);
        if ((bus->verify != NULL) && (bus->verify_ops != NULL) &&
            (bus->verify[j].state == (uint8_t)MDYN_JOINT_VERIFY_RUNNING)) {
            /* a register reply of the range check, or not (1) */
            rc = bus->verify_ops->rx(bus, j, d);
            if (rc != 1) {
                return rc;
            }
        }
    }
    rc = mdyni_mit_decode_reply_checked(&c->mit_range, layout, d, &r); /* range checked at init */
    if (rc == MDYN_OK) {
        rc = store_feedback(bus, j, &r.p, &r.v, &r.t, t);
    }
    if (rc == MDYN_OK) {
        if (damiao != 0) {
            s->drive_state = r.error;
            s->drive_error = (r.error >= 2U) ? (uint32_t)r.error : 0U;
            s->temperature[0] = r.temp_mos;
            s->temperature[1] = r.temp_rotor;
            s->have |= (uint8_t)MDYN_JOINT_HAVE_STATUS;
            rc = check_temperature(bus, j, (r.temp_mos > r.temp_rotor) ? r.temp_mos : r.temp_rotor);
        } else if (r.has_voltage != 0U) {
            s->voltage_raw = r.voltage_raw;
        }
        if (rc == MDYN_OK) {
            mit_transition(bus, j, damiao, (uint32_t)r.error, t);
        }
    }
    return rc;
}

/* 1 for an axis error while enabling or enabled, or an axis that left
 * closed loop while enabled. */
static int odrive_fault(const mdyn_odrive_heartbeat *hb, uint32_t mode)
{
    return ((((hb->axis_error != 0U) && ((mode == MDYN_JOINT_ENABLING) || (mode == MDYN_JOINT_ENABLED)))) ||
            ((mode == MDYN_JOINT_ENABLED) && ((uint32_t)hb->axis_state != MDYN_ODRIVE_STATE_CLOSED_LOOP)))
               ? 1
               : 0;
}

/* The mode change an ODrive heartbeat causes. */
static void odrive_transition(mdyn_jointbus *bus, int j, const mdyn_odrive_heartbeat *hb, uint64_t t)
{
    mdyn_joint_state *s = &bus->joint[j];
    const uint32_t mode = (uint32_t)s->mode;
    const uint32_t state = (uint32_t)hb->axis_state;
    if (odrive_fault(hb, mode) != 0) {
        set_fault(bus, j);
    } else if ((mode == MDYN_JOINT_ENABLING) && (answered(bus, j, t) != 0) &&
               (state == MDYN_ODRIVE_STATE_CLOSED_LOOP)) {
        s->mode = (uint8_t)MDYN_JOINT_ENABLED;
    } else if ((mode == MDYN_JOINT_DISABLING) && (answered(bus, j, t) != 0) &&
               (state == MDYN_ODRIVE_STATE_IDLE)) {
        s->mode = (uint8_t)MDYN_JOINT_DISABLED;
    }
}

static int rx_odrive(mdyn_jointbus *bus, int j, const mdyn_can_frame *f, uint64_t t)
{
    mdyn_joint_state *s = &bus->joint[j];
    const uint32_t cmd = f->id & 0x1FU;
    int rc;
    if (cmd == MDYN_ODRIVE_CMD_HEARTBEAT) {
        mdyn_odrive_heartbeat hb;
        rc = mdyn_odrive_decode_heartbeat(f, &hb);
        if (rc == MDYN_OK) {
            s->drive_error = hb.axis_error;
            s->drive_state = hb.axis_state;
            s->last_heartbeat_us = t;
            s->have |= (uint8_t)(MDYN_JOINT_HAVE_STATUS | MDYN_JOINT_HAVE_HEARTBEAT);
            odrive_transition(bus, j, &hb, t);
        }
    } else if ((cmd == MDYN_ODRIVE_CMD_GET_ENCODER_ESTIMATES) && (mdyn_odrive_is_encoder_request(f) == 0)) {
        mdyn_real p = MDYN_REAL_C(0.0);
        mdyn_real v = MDYN_REAL_C(0.0);
        rc = mdyn_odrive_decode_encoder_estimates(f, &p, &v);
        if (rc == MDYN_OK) {
            rc = store_feedback(bus, j, &p, &v, NULL, t);
        }
    } else {
        /* another message of this node (a command, a request, a reply not
         * used here) */
        rc = MDYN_ERR_CAN_WRONG_MESSAGE;
    }
    return rc;
}

/* The mode change a CiA 402 statusword causes. */
static void cia402_transition(mdyn_jointbus *bus, int j, uint32_t state, uint64_t t)
{
    mdyn_joint_state *s = &bus->joint[j];
    const uint32_t mode = (uint32_t)s->mode;
    int off = 0;
    if ((state == MDYN_CIA402_STATE_READY_TO_SWITCH_ON) || (state == MDYN_CIA402_STATE_SWITCH_ON_DISABLED) ||
        (state == MDYN_CIA402_STATE_NOT_READY)) {
        off = 1;
    }
    if (mode == MDYN_JOINT_ENABLING) {
        /* a fault on the way is reset by the sequence */
        if (state == MDYN_CIA402_STATE_OPERATION_ENABLED) {
            s->mode = (uint8_t)MDYN_JOINT_ENABLED;
        }
    } else if (mode == MDYN_JOINT_DISABLING) {
        if ((off != 0) && (answered(bus, j, t) != 0)) {
            s->mode = (uint8_t)MDYN_JOINT_DISABLED;
        }
    } else if (mode == MDYN_JOINT_ENABLED) {
        if (state != MDYN_CIA402_STATE_OPERATION_ENABLED) {
            set_fault(bus, j);
        }
    }
}

static int rx_cia402_pdo(mdyn_jointbus *bus, int j, const mdyn_can_frame *f, uint64_t t)
{
    const mdyn_can_joint_config *c = &bus->config[j];
    mdyn_joint_state *s = &bus->joint[j];
    mdyn_cia402_feedback fb = bus->seq[j].fb;
    int rc = mdyn_cia402_decode_tpdo(mapping_of(c), (uint32_t)c->node_id, f, &fb);
    if (rc >= 0) {
        const int32_t p = fb.position;
        const int32_t v = fb.velocity;
        const int32_t tq = (int32_t)fb.torque;
        const uint32_t have = (uint32_t)fb.have;
        rc = store_counts(bus, j, ((have & MDYN_CIA402_HAVE_POSITION) != 0U) ? &p : NULL,
                          ((have & MDYN_CIA402_HAVE_VELOCITY) != 0U) ? &v : NULL,
                          ((have & MDYN_CIA402_HAVE_TORQUE) != 0U) ? &tq : NULL, t);
        if (rc == MDYN_OK) {
            bus->seq[j].fb = fb;
            if ((have & MDYN_CIA402_HAVE_STATUSWORD) != 0U) {
                const uint32_t state = mdyn_cia402_state(fb.statusword);
                s->statusword = fb.statusword;
                s->drive_state = (uint8_t)state;
                s->have |= (uint8_t)MDYN_JOINT_HAVE_STATUS;
                bus->seq[j].new_status = 1U;
                cia402_transition(bus, j, state, t);
            }
        }
    }
    return rc;
}

static int rx_cia402(mdyn_jointbus *bus, int j, const mdyn_can_frame *f, uint64_t t)
{
    const uint32_t node = (uint32_t)bus->config[j].node_id;
    mdyn_joint_state *s = &bus->joint[j];
    int rc;
    if (f->id == (MDYN_CANOPEN_COB_HEARTBEAT + node)) {
        uint32_t hb_node = 0U;
        uint32_t state = 0U;
        rc = mdyn_canopen_decode_heartbeat(f, &hb_node, &state);
        if (rc == MDYN_OK) {
            s->nmt_state = (uint8_t)state;
            s->last_heartbeat_us = t;
            s->have |= (uint8_t)MDYN_JOINT_HAVE_HEARTBEAT;
        }
    } else if (f->id == (MDYN_CANOPEN_COB_EMCY + node)) {
        uint32_t e_node = 0U;
        uint16_t code = 0U;
        uint8_t reg = 0U;
        rc = mdyn_canopen_decode_emcy(f, &e_node, &code, &reg);
        if (rc == MDYN_OK) {
            s->emcy_code = code;
            ++bus->counters.emcy;
        }
    } else {
        rc = rx_cia402_pdo(bus, j, f, t);
    }
    return rc;
}

/* A temperature in 0.1 deg C as whole degrees, 0..255. */
static uint8_t rs_degrees(uint16_t decidegc)
{
    const uint32_t d = (uint32_t)decidegc / 10U;
    return (uint8_t)((d > 255U) ? 255U : d);
}

/* The mode change a Robstride feedback causes: enabled on motor mode
 * without faults, disabled on reset mode; a fault bit or an undefined mode
 * while enabled, or leaving motor mode while enabled, is a fault (while
 * enabling, the sequence clears faults and times out if they stay). */
static void robstride_transition(mdyn_jointbus *bus, int j, const mdyn_rs_feedback *fb, uint64_t t)
{
    mdyn_joint_state *s = &bus->joint[j];
    const uint32_t mode = (uint32_t)s->mode;
    const uint32_t m = (uint32_t)fb->mode;
    if ((mode == MDYN_JOINT_ENABLED) && ((fb->faults != 0U) || (m != MDYN_RS_MODE_RUN))) {
        set_fault(bus, j);
    } else if ((mode == MDYN_JOINT_ENABLING) && (answered(bus, j, t) != 0) && (m == MDYN_RS_MODE_RUN) &&
               (fb->faults == 0U)) {
        s->mode = (uint8_t)MDYN_JOINT_ENABLED;
    } else if ((mode == MDYN_JOINT_DISABLING) && (answered(bus, j, t) != 0) && (m == MDYN_RS_MODE_RESET)) {
        s->mode = (uint8_t)MDYN_JOINT_DISABLED;
    } else {
        /* no change */
    }
}

static int rx_robstride(mdyn_jointbus *bus, int j, const mdyn_can_frame *f, uint64_t t)
{
    const mdyn_can_joint_config *c = &bus->config[j];
    mdyn_joint_state *s = &bus->joint[j];
    const uint32_t type = f->id >> 24U;
    int rc;
    if (type == MDYN_RS_TYPE_FEEDBACK) {
        mdyn_rs_feedback fb;
        rc = mdyn_robstride_decode_feedback(&c->mit_range, f, &fb);
        if (rc == MDYN_OK) {
            rc = store_feedback(bus, j, &fb.p, &fb.v, &fb.t, t);
        }
        if (rc == MDYN_OK) {
            s->drive_state = fb.mode;
            s->drive_error = (uint32_t)fb.faults;
            s->temperature[0] = rs_degrees(fb.temp_decidegc);
            s->have |= (uint8_t)MDYN_JOINT_HAVE_STATUS;
            robstride_transition(bus, j, &fb, t);
        }
    } else if (type == MDYN_RS_TYPE_FAULT) {
        mdyn_rs_fault fl;
        uint32_t layout = 1U; /* the manual's: host ID in bits 15..8 */
        if (((f->id >> 8U) & 0xFFU) == (uint32_t)c->node_id) {
            layout = 0U; /* the feedback's: motor ID there */
        }
        rc = mdyn_robstride_decode_fault(f, layout, &fl);
        if (rc == MDYN_OK) {
            s->drive_error = fl.fault;
            if ((fl.fault != 0U) && (s->mode == (uint8_t)MDYN_JOINT_ENABLED)) {
                set_fault(bus, j);
            }
        }
    } else {
        /* a get-ID or parameter reply: the joint's, not feedback */
        rc = MDYN_ERR_CAN_WRONG_MESSAGE;
    }
    return rc;
}

/* The mode change a MyActuator reply causes: status 1 reports the errors
 * (any error while enabling or enabled is a fault); a torque reply after
 * an error-free status completes the enable; the shutdown echo the
 * disable. */
static void myact_transition(mdyn_jointbus *bus, int j, const mdyn_myact_reply *r, uint64_t t)
{
    mdyn_joint_state *s = &bus->joint[j];
    const uint32_t mode = (uint32_t)s->mode;
    const uint32_t cmd = (uint32_t)r->cmd;
    if ((cmd == MDYN_MYACT_CMD_STATUS1) && (r->errors != 0U) &&
        ((mode == MDYN_JOINT_ENABLING) || (mode == MDYN_JOINT_ENABLED))) {
        set_fault(bus, j);
    } else if ((cmd == MDYN_MYACT_CMD_TORQUE) && (mode == MDYN_JOINT_ENABLING) && (answered(bus, j, t) != 0) &&
               (((uint32_t)s->have & MDYN_JOINT_HAVE_STATUS) != 0U) && (s->drive_error == 0U)) {
        s->mode = (uint8_t)MDYN_JOINT_ENABLED;
    } else if ((cmd == MDYN_MYACT_CMD_SHUTDOWN) && (mode == MDYN_JOINT_DISABLING) && (answered(bus, j, t) != 0)) {
        s->mode = (uint8_t)MDYN_JOINT_DISABLED;
    } else {
        /* no change */
    }
}

/* A temperature in deg C as 0..255 (below zero: 0). */
static uint8_t myact_degrees(int8_t c)
{
    return (c < 0) ? 0U : (uint8_t)c;
}

static int rx_myact(mdyn_jointbus *bus, int j, const mdyn_can_frame *f, uint64_t t)
{
    mdyn_joint_state *s = &bus->joint[j];
    mdyn_myact_reply r;
    uint32_t motor = 0U;
    int rc = mdyn_myact_decode_reply(f, &motor, &r);
    if (rc == MDYN_OK) {
        const uint32_t cmd = (uint32_t)r.cmd;
        if ((cmd == MDYN_MYACT_CMD_TORQUE) || (cmd == MDYN_MYACT_CMD_SPEED) || (cmd == MDYN_MYACT_CMD_POSITION) ||
            (cmd == MDYN_MYACT_CMD_STATUS2)) {
            /* whole degrees as the position unit, 0.01 degree */
            const int32_t p = (int32_t)r.angle_deg * 100;
            const int32_t v = (int32_t)r.speed_dps;
            const int32_t tq = (int32_t)r.iq;
            rc = store_counts(bus, j, &p, &v, &tq, t);
            if (rc == MDYN_OK) {
                s->temperature[0] = myact_degrees(r.temperature);
            }
        } else if (cmd == MDYN_MYACT_CMD_MULTI_TURN_ANGLE) {
            const int32_t p = r.angle_cdeg;
            rc = store_counts(bus, j, &p, NULL, NULL, t);
        } else if (cmd == MDYN_MYACT_CMD_STATUS1) {
            s->drive_error = (uint32_t)r.errors;
            s->temperature[0] = myact_degrees(r.temperature);
            s->have |= (uint8_t)MDYN_JOINT_HAVE_STATUS;
        } else {
            /* the shutdown and stop echoes */
        }
    }
    if (rc == MDYN_OK) {
        myact_transition(bus, j, &r, t);
    }
    return rc;
}

/* Counts a decode failure of a frame of a known joint. */
static void count_failure(mdyn_jointbus *bus, const mdyn_can_frame *f, int rc)
{
    if (rc == MDYN_ERR_CAN_BAD_FRAME) {
        if (((uint32_t)f->flags & (MDYN_CAN_FLAG_RTR | MDYN_CAN_FLAG_FD)) != 0U) {
            ++bus->counters.bad_flags;
        } else {
            ++bus->counters.bad_length;
        }
    } else if (rc == MDYN_ERR_CAN_WRONG_MESSAGE) {
        ++bus->counters.ignored;
    } else if (rc == MDYN_ERR_CAN_UNKNOWN_ID) {
        ++bus->counters.unknown_id;
    } else {
        ++bus->counters.bad_value;
    }
}

static int error_frame(mdyn_jointbus *bus, const mdyn_can_frame *f)
{
    int rc = MDYN_ERR_CAN_ERROR_FRAME;
    ++bus->counters.error_frames;
    if ((f->id & MDYN_CAN_ERR_BUSOFF) != 0U) {
        ++bus->counters.bus_off;
        rc = MDYN_ERR_CAN_BUS_OFF;
    }
    if (((f->id & MDYN_CAN_ERR_CRTL) != 0U) && (f->len >= 2U) &&
        (((uint32_t)f->data[1] & MDYN_CAN_ERR_CRTL_RX_OVERFLOW) != 0U)) {
        ++bus->counters.rx_overruns;
        if (rc == MDYN_ERR_CAN_ERROR_FRAME) {
            rc = MDYN_ERR_CAN_RX_OVERRUN;
        }
    }
    return rc;
}

/* mit_head's rows hold the MIT codec's head. */
#if MDYN_JOINTBUS_MIT_HEAD_LEN != MDYNI_MIT_HEAD_LEN
#error "mdyn_jointbus.mit_head does not fit the MIT codec's head"
#endif

/* The joint find_joint gives f when it is the MIT joint the hint names
 * (its reply ID, a readable frame, the motor named by byte 0), else -1.
 * find_joint would find that joint and no other: check_ids lets the MIT
 * joints sharing a reply ID be of one layout and distinct motor IDs only. */
static int hinted_mit(const mdyn_jointbus *bus, const mdyn_can_frame *f)
{
    const int j = (int)bus->rx_hint;
    int found = -1;
    if (j < bus->n) {
        const mdyn_can_joint_config *c = &bus->config[j];
        if ((is_mit(c) != 0) && ((uint32_t)c->reply_id == f->id) && (f->len >= 1U) &&
            ((can_is_std_data(f) != 0) || (mit_fd_readable(f) != 0)) && (mit_motor_matches(c, f) != 0)) {
            found = j;
        }
    }
    return found;
}

/* mdyn_jointbus_handle_frame for non-NULL arguments. */
static int handle_frame(mdyn_jointbus *bus, const mdyn_can_frame *f, uint64_t now_us)
{
    int rc;
    int j;
    uint64_t t;
    ++bus->counters.rx_frames;
    if (((uint32_t)f->flags & MDYN_CAN_FLAG_ERR) != 0U) {
        return error_frame(bus, f);
    }
    t = (f->timestamp_us != 0U) ? f->timestamp_us : now_us;
    j = hinted_mit(bus, f);
    if (j < 0) {
        j = find_joint(bus, f);
    }
    if (j >= 0) {
        /* the next joint's reply is expected next */
        const int next = j + 1;
        bus->rx_hint = 0U;
        if (next < bus->n) {
            bus->rx_hint = (uint8_t)next;
        }
    }
    if (j < 0) {
        rc = j;
    } else {
        if (is_mit(&bus->config[j]) != 0) {
            rc = rx_mit(bus, j, f, t);
        } else if (is_odrive(&bus->config[j]) != 0) {
            rc = rx_odrive(bus, j, f, t);
        } else if (is_cia402(&bus->config[j]) != 0) {
            rc = rx_cia402(bus, j, f, t);
        } else if (is_robstride(&bus->config[j]) != 0) {
            rc = rx_robstride(bus, j, f, t);
        } else if (is_myact(&bus->config[j]) != 0) {
            rc = rx_myact(bus, j, f, t);
        } else {
            rc = MDYN_ERR_CAN_BAD_CONFIG; /* a protocol compiled out */
        }
        if (rc >= 0) {
            mdyn_joint_state *s = &bus->joint[j];
            s->last_rx_us = t;
            ++s->rx_count;
            ++bus->counters.rx_decoded;
            rc = j;
        }
    }
    if (rc < 0) {
        count_failure(bus, f, rc);
    }
    return rc;
}

int mdyn_jointbus_handle_frame(mdyn_jointbus *bus, const mdyn_can_frame *f, uint64_t now_us)
{
    if ((bus == NULL) || (f == NULL) || (bus->config == NULL)) {
        return MDYN_ERR_NULL;
    }
    return handle_frame(bus, f, now_us);
}

int mdyn_jointbus_poll(mdyn_jointbus *bus, uint32_t timeout_us, uint32_t max_frames)
{
    const mdyn_can_transport *tr;
    uint32_t k;
    int handled = 0;
    int rc = MDYN_OK;
    int done = 0;
    if ((bus == NULL) || (bus->transport == NULL) || (bus->config == NULL)) {
        return MDYN_ERR_NULL;
    }
    tr = bus->transport;
    if ((tr->receive == NULL) || (tr->now_us == NULL)) {
        return MDYN_ERR_NULL;
    }
    for (k = 0U; (k < max_frames) && (done == 0); ++k) {
        mdyn_can_frame f;
        const int got = tr->receive(tr->ctx, &f, (k == 0U) ? timeout_us : 0U);
        if (got == 1) {
            /* the clock stands in for a missing timestamp only (handle_frame) */
            (void)handle_frame(bus, &f, (f.timestamp_us != 0U) ? f.timestamp_us : tr->now_us(tr->ctx));
            ++handled;
        } else if (got == 0) {
            done = 1;
        } else if (got == MDYN_ERR_CAN_RX_OVERRUN) {
            ++bus->counters.rx_overruns;
        } else {
            ++bus->counters.rx_errors;
            rc = (got < 0) ? got : MDYN_ERR_CAN_BAD_FRAME;
            done = 1;
        }
    }
    return (rc == MDYN_OK) ? handled : rc;
}

/* ---------------------------------------------------------- freshness -- */

static uint64_t age(uint64_t now, uint64_t then)
{
    uint64_t a = 0U;
    if (now >= then) {
        a = now - then;
    }
    return a;
}

/* Freshness of a valid joint index. */
static int fresh(const mdyn_jointbus *bus, int j, uint64_t now_us)
{
    const mdyn_joint_state *s = &bus->joint[j];
    const mdyn_can_joint_config *c = &bus->config[j];
    int is = 0;
    if ((s->feedback_count != 0U) && (age(now_us, s->last_feedback_us) <= (uint64_t)c->stale_after_us)) {
        is = 1;
    }
    if ((is != 0) && (is_cia402(c) != 0) && (c->heartbeat_timeout_us != 0U)) {
        if ((((uint32_t)s->have & MDYN_JOINT_HAVE_HEARTBEAT) == 0U) ||
            (age(now_us, s->last_heartbeat_us) > (uint64_t)c->heartbeat_timeout_us) ||
            ((uint32_t)s->nmt_state != MDYN_CANOPEN_HB_OPERATIONAL)) {
            is = 0;
        }
    }
    return is;
}

int mdyn_jointbus_is_fresh(const mdyn_jointbus *bus, int j, uint64_t now_us)
{
    if ((bus == NULL) || (bus->config == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((j < 0) || (j >= bus->n)) {
        return MDYN_ERR_BAD_INDEX;
    }
    return fresh(bus, j, now_us);
}

uint32_t mdyn_jointbus_stale_mask(const mdyn_jointbus *bus, uint64_t now_us)
{
    uint32_t mask = 0U;
    if ((bus != NULL) && (bus->config != NULL)) {
        int j;
        for (j = 0; j < bus->n; ++j) {
            if (fresh(bus, j, now_us) == 0) {
                mask |= ((uint32_t)1U << (uint32_t)j);
            }
        }
    }
    return mask;
}

int mdyn_jointbus_read(const mdyn_jointbus *bus, mdyn_real *q, mdyn_real *qd, mdyn_real *tau)
{
    int j;
    if (bus == NULL) {
        return MDYN_ERR_NULL;
    }
    for (j = 0; j < bus->n; ++j) {
        if (q != NULL) {
            q[j] = bus->joint[j].position;
        }
        if (qd != NULL) {
            qd[j] = bus->joint[j].velocity;
        }
        if (tau != NULL) {
            tau[j] = bus->joint[j].torque;
        }
    }
    return MDYN_OK;
}

/* ----------------------------------------------------------- commands -- */

/* The frame kind of a Damiao FD joint (fd_flags; 0 on every other joint). */
static void mit_kind(const mdyn_can_joint_config *c, mdyn_can_frame *f)
{
    f->flags = (uint8_t)((uint32_t)f->flags | (uint32_t)c->fd_flags);
}

static int tx(mdyn_jointbus *bus, const mdyn_can_frame *f)
{
    const mdyn_can_transport *tr = bus->transport;
    int rc = MDYN_ERR_NULL;
    if ((tr != NULL) && (tr->send != NULL)) {
        rc = tr->send(tr->ctx, f);
        if (rc == MDYN_OK) {
            ++bus->counters.tx_frames;
        } else {
            ++bus->counters.tx_failures;
            if (rc > 0) {
                rc = MDYN_ERR_CAN_OS;
            }
        }
    }
    return rc;
}

/* Keeps the first failure. */
static int first_error(int acc, int rc)
{
    return ((acc == MDYN_OK) && (rc != MDYN_OK)) ? rc : acc;
}

static int rpdo(mdyn_jointbus *bus, int j, uint16_t cw, int16_t torque)
{
    const mdyn_can_joint_config *c = &bus->config[j];
    mdyn_cia402_command cmd;
    mdyn_can_frame f;
    int rc;
    cmd.controlword = cw;
    cmd.target_torque = torque;
    cmd.mode = c->cia402_mode;
    rc = mdyn_cia402_encode_rpdo(mapping_of(c), (uint32_t)c->node_id, &cmd, &f);
    if (rc == MDYN_OK) {
        rc = tx(bus, &f);
    }
    return rc;
}

/* Encodes joint j's torque command (protocol units, within the joint's
 * limit: raw, or counts: CiA 402 per mille, MyActuator 0.01 A) into *f;
 * sets *clamped when a protocol range clamped it. */
static int encode_torque(mdyn_jointbus *bus, int j, mdyn_real raw, int16_t permille, mdyn_can_frame *f,
                         int *clamped)
{
    const mdyn_can_joint_config *c = &bus->config[j];
    const uint32_t node = (uint32_t)c->node_id;
    int rc;
    if (is_mit(c) != 0) {
        /* the safe command's zero here (torque commands take
         * send_mit_torque); range and motor ID checked at init */
        mdyni_mit_encode_torque(&c->mit_range, node, bus->mit_head[j], raw, f, clamped);
        mit_kind(c, f);
        rc = MDYN_OK;
    } else if (is_odrive(c) != 0) {
        rc = mdyn_odrive_encode_set_input_torque(node, raw, f);
    } else if (is_robstride(c) != 0) {
        mdyn_mit_command cmd;
        uint32_t mask = 0U;
        cmd.p = MDYN_REAL_C(0.0);
        cmd.v = MDYN_REAL_C(0.0);
        cmd.kp = MDYN_REAL_C(0.0);
        cmd.kd = MDYN_REAL_C(0.0);
        cmd.t = raw;
        rc = mdyn_robstride_encode_operation(&c->mit_range, node, &cmd, f, &mask);
        if ((mask & MDYN_MIT_CLAMP_T) != 0U) {
            *clamped = 1;
        }
    } else if (is_myact(c) != 0) {
        rc = mdyn_myact_encode_torque(node, permille, f);
    } else if (is_cia402(c) == 0) {
        rc = MDYN_ERR_CAN_BAD_CONFIG; /* a protocol compiled out */
    } else {
        mdyn_cia402_command cmd;
        cmd.controlword = bus->seq[j].controlword;
        if (bus->joint[j].mode == (uint8_t)MDYN_JOINT_ENABLED) {
            cmd.controlword = (uint16_t)MDYN_CIA402_CW_ENABLE_OPERATION;
        }
        cmd.target_torque = permille;
        cmd.mode = c->cia402_mode;
        rc = mdyn_cia402_encode_rpdo(mapping_of(c), node, &cmd, f);
    }
    return rc;
}

/* mdyn_jointbus_send_torque for a valid bus and index. */
/* 1 for an MIT joint whose enable sequence runs. Such a motor gets
 * enter-motor-mode frames only: the original firmware reports no mode and
 * answers every frame, so its next reply must be the answer to FC (a motor
 * powered on during the sequence would otherwise answer a torque frame out
 * of motor mode and look enabled). */
static int mit_enabling(const mdyn_jointbus *bus, int j)
{
    return ((is_mit(&bus->config[j]) != 0) && ((uint32_t)bus->joint[j].mode == MDYN_JOINT_ENABLING)) ? 1 : 0;
}

/* Joint j's torque command tau (Nm at the joint), or, with motor_zero,
 * zero in the motor's own units (the safe command: no torque asked of the
 * motor, whatever its torque offset says). */
/* send_torque's steps for a torque command to MIT joint j, not enabling:
 * the limit, the conversion (both refuse a non-finite result), the frame
 * from the bytes computed at init, the send. */
static int send_mit_torque(mdyn_jointbus *bus, int j, mdyn_real tau)
{
    const mdyn_can_joint_config *c = &bus->config[j];
    mdyn_real raw = MDYN_REAL_C(0.0);
    int clamped = 0;
    mdyn_can_frame f;
    int rc;
    note_sent(bus, j);
    rc = can_torque_command_raw(&bus->units[j], tau, &raw, &clamped);
    if (rc == MDYN_ERR_NONFINITE_TAU) {
        ++bus->counters.nonfinite_commands;
    } else {
        if (rc == MDYN_OK) {
            mdyni_mit_encode_torque(&c->mit_range, (uint32_t)c->node_id, bus->mit_head[j], raw, &f, &clamped);
            mit_kind(c, &f);
            rc = tx(bus, &f);
        }
        if (clamped != 0) {
            ++bus->counters.clamped_commands;
        }
    }
    return rc;
}

static int send_torque(mdyn_jointbus *bus, int j, mdyn_real tau, int motor_zero)
{
    mdyn_real raw = MDYN_REAL_C(0.0);
    int16_t permille = 0;
    int clamped = 0;
    mdyn_can_frame f;
    int rc;
    if ((motor_zero == 0) && (is_mit(&bus->config[j]) != 0)) {
        return ((uint32_t)bus->joint[j].mode == MDYN_JOINT_ENABLING) ? MDYN_OK : send_mit_torque(bus, j, tau);
    }
    if (mit_enabling(bus, j) != 0) {
        return MDYN_OK;
    }
    if (is_mit(&bus->config[j]) != 0) {
        note_sent(bus, j);
    }
    if (motor_zero != 0) {
        rc = MDYN_OK; /* raw and permille stay 0 */
    } else if (counts_torque(&bus->config[j]) != 0) {
        /* per mille (0.01 A) straight from Nm, rounded once (int16, no real
         * between) */
        rc = mdyn_can_joint_torque_command_i16(&bus->units[j], tau, &permille, &clamped);
    } else {
        rc = can_torque_command_raw(&bus->units[j], tau, &raw, &clamped);
    }
    if (rc == MDYN_ERR_NONFINITE_TAU) {
        ++bus->counters.nonfinite_commands;
    } else {
        if (rc == MDYN_OK) {
            rc = encode_torque(bus, j, raw, permille, &f, &clamped);
        }
        if (rc == MDYN_OK) {
            rc = tx(bus, &f);
        }
        if (clamped != 0) {
            ++bus->counters.clamped_commands;
        }
    }
    return rc;
}

int mdyn_jointbus_send_torque(mdyn_jointbus *bus, int j, mdyn_real tau)
{
    if ((bus == NULL) || (bus->config == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((j < 0) || (j >= bus->n)) {
        return MDYN_ERR_BAD_INDEX;
    }
    return send_torque(bus, j, tau, 0);
}

int mdyn_jointbus_has_hold(const mdyn_jointbus *bus, int j)
{
    const mdyn_can_joint_config *c;
    if ((bus == NULL) || (bus->config == NULL) || (j < 0) || (j >= bus->n)) {
        return 0;
    }
    c = &bus->config[j];
    return (((is_mit(c) != 0) || (is_robstride(c) != 0)) && (c->position_per_turn == 0U) &&
            (c->velocity_per_turn == 0U))
               ? 1
               : 0;
}

/* The hold command in the motor's units; MDYN_OK or the refusal. */
static int hold_command(const mdyn_can_joint_config *c, const mdyn_joint_hold *h, mdyn_mit_command *m,
                        int *clamped)
{
    /* ks g^2: the joint's torque per motor torque times the motor's
     * angle per joint angle (d^2 = 1) */
    const mdyn_real g2 = mdyn_mul(mdyn_mul(c->gear_ratio, c->gear_ratio), c->torque_scale);
    const mdyn_real inv = mdyn_recip(g2);
    int rc = mdyn_can_joint_position_from_si(c, h->q, &m->p);
    if (rc == MDYN_OK) {
        rc = mdyn_can_joint_velocity_from_si(c, h->qd, &m->v);
    }
    if (rc == MDYN_OK) {
        rc = mdyn_can_joint_torque_command(c, h->tau, &m->t, clamped);
    }
    if (rc == MDYN_OK) {
        m->kp = mdyn_mul(mdyn_mul(h->kp, c->position_scale), inv);
        m->kd = mdyn_mul(mdyn_mul(h->kd, c->velocity_scale), inv);
        if ((mdyn_isfinite(m->kp) == 0) || (mdyn_isfinite(m->kd) == 0)) {
            rc = MDYN_ERR_NONFINITE_TAU;
        }
    } else {
        rc = MDYN_ERR_NONFINITE_TAU; /* a finite field that does not convert: no frame */
    }
    return rc;
}

/* 0 when a hold command has a number that is not finite or a negative gain
 * (*bad_arg set for the gain). */
static int hold_ok(const mdyn_joint_hold *h, int *bad_arg)
{
    if ((mdyn_isfinite(h->q) == 0) || (mdyn_isfinite(h->qd) == 0) || (mdyn_isfinite(h->kp) == 0) ||
        (mdyn_isfinite(h->kd) == 0) || (mdyn_isfinite(h->tau) == 0)) {
        return 0;
    }
    if (mdyn_lt(h->kp, MDYN_REAL_C(0.0)) || mdyn_lt(h->kd, MDYN_REAL_C(0.0))) {
        *bad_arg = 1;
        return 0;
    }
    return 1;
}

/* The hold of joint j (which has a drive-side PD), its numbers checked. */
static int send_checked_hold(mdyn_jointbus *bus, int j, const mdyn_joint_hold *h)
{
    const mdyn_can_joint_config *c = &bus->config[j];
    mdyn_mit_command m;
    mdyn_can_frame f;
    uint32_t mask = 0U;
    int clamped = 0;
    int rc;
    if (mit_enabling(bus, j) != 0) {
        return MDYN_OK;
    }
    rc = hold_command(c, h, &m, &clamped);
    if (rc != MDYN_OK) {
        ++bus->counters.nonfinite_commands;
        return rc;
    }
    if (is_robstride(c) != 0) {
        rc = mdyn_robstride_encode_operation(&c->mit_range, (uint32_t)c->node_id, &m, &f, &mask);
    } else {
        note_sent(bus, j);
        rc = mdyn_mit_encode_command(&c->mit_range, (uint32_t)c->node_id, &m, &f, &mask);
    }
    if ((mask != 0U) || (clamped != 0)) {
        ++bus->counters.clamped_commands;
    }
    if (rc == MDYN_OK) {
        mit_kind(c, &f);
        rc = tx(bus, &f);
    }
    return rc;
}

int mdyn_jointbus_send_hold(mdyn_jointbus *bus, int j, const mdyn_joint_hold *h)
{
    int bad_arg = 0;
    if ((bus == NULL) || (bus->config == NULL) || (h == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((j < 0) || (j >= bus->n)) {
        return MDYN_ERR_BAD_INDEX;
    }
    if (mdyn_jointbus_has_hold(bus, j) == 0) {
        return MDYN_ERR_UNSUPPORTED;
    }
    if (hold_ok(h, &bad_arg) == 0) {
        if (bad_arg != 0) {
            return MDYN_ERR_BAD_ARG;
        }
        ++bus->counters.nonfinite_commands;
        return MDYN_ERR_NONFINITE_TAU;
    }
    return send_checked_hold(bus, j, h);
}

/* 1 when a joint is CiA 402: found by init (the configuration does not
 * change afterwards). 0 when CiA 402 is compiled out, so that an MIT-only
 * image links no SYNC encoder (tests/firmware/check-mit-only.sh). */
static int any_cia402(const mdyn_jointbus *bus)
{
#if MDYN_CAN_WITH_CIA402
    return (bus->any_cia402 != 0U) ? 1 : 0;
#else
    (void)bus;
    return 0;
#endif
}

static int send_sync(mdyn_jointbus *bus)
{
    mdyn_can_frame f;
    int rc = mdyn_canopen_encode_sync(&f);
    if (rc == MDYN_OK) {
        rc = tx(bus, &f);
    }
    return rc;
}

int mdyn_jointbus_send_torques(mdyn_jointbus *bus, const mdyn_real *tau)
{
    int j;
    int rc = MDYN_OK;
    int bad = 0;
    if ((bus == NULL) || (tau == NULL) || (bus->config == NULL)) {
        return MDYN_ERR_NULL;
    }
    for (j = 0; j < bus->n; ++j) {
        if (mdyn_isfinite(tau[j]) == 0) {
            ++bus->counters.nonfinite_commands;
            bad = 1;
        }
    }
    if (bad != 0) {
        return MDYN_ERR_NONFINITE_TAU;
    }
    for (j = 0; j < bus->n; ++j) {
        rc = first_error(rc, send_torque(bus, j, tau[j], 0));
    }
    if ((bus->use_sync != 0U) && (any_cia402(bus) != 0)) {
        rc = first_error(rc, send_sync(bus));
    }
    return rc;
}

/* 1 when joint j of a send_holds cycle gets its hold command. */
static int holds_joint(const mdyn_jointbus *bus, int j, uint32_t hold_mask)
{
    return ((j < 32) && (((hold_mask >> (uint32_t)j) & 1U) != 0U) && (mdyn_jointbus_has_hold(bus, j) != 0)) ? 1 : 0;
}

int mdyn_jointbus_send_holds(mdyn_jointbus *bus, const mdyn_real *tau, const mdyn_joint_hold *hold,
                             uint32_t hold_mask)
{
    int j;
    int rc = MDYN_OK;
    int bad = 0;
    int bad_arg = 0;
    if ((bus == NULL) || (tau == NULL) || (bus->config == NULL) || ((hold == NULL) && (hold_mask != 0U))) {
        return MDYN_ERR_NULL;
    }
    for (j = 0; j < bus->n; ++j) {
        if (holds_joint(bus, j, hold_mask) != 0) {
            if (hold_ok(&hold[j], &bad_arg) == 0) {
                bad = 1;
            }
        } else if (mdyn_isfinite(tau[j]) == 0) {
            bad = 1;
        } else {
            /* a torque, finite */
        }
    }
    if (bad_arg != 0) {
        return MDYN_ERR_BAD_ARG;
    }
    if (bad != 0) {
        ++bus->counters.nonfinite_commands;
        return MDYN_ERR_NONFINITE_TAU;
    }
    for (j = 0; j < bus->n; ++j) {
        if (holds_joint(bus, j, hold_mask) != 0) {
            rc = first_error(rc, send_checked_hold(bus, j, &hold[j]));
        } else {
            rc = first_error(rc, send_torque(bus, j, tau[j], 0));
        }
    }
    if ((bus->use_sync != 0U) && (any_cia402(bus) != 0)) {
        rc = first_error(rc, send_sync(bus));
    }
    return rc;
}

/* Pure damping on an MIT or Robstride joint: p = v = kp = t = 0 and kd at the motor side
 * (tau_joint = ks g tau_motor and v_motor = g v_joint, so kd_motor = kd / (ks g^2)):
 * the motor's own loop brakes the joint without any fresh state from here. */
static int send_damping(mdyn_jointbus *bus, int j, mdyn_real kd_joint)
{
    const mdyn_can_joint_config *c = &bus->config[j];
    const mdyn_real g2 = mdyn_mul(mdyn_mul(c->gear_ratio, c->gear_ratio), c->torque_scale);
    mdyn_mit_command cmd;
    mdyn_can_frame f;
    uint32_t mask = 0U;
    int rc;
    cmd.p = MDYN_REAL_C(0.0);
    cmd.v = MDYN_REAL_C(0.0);
    cmd.kp = MDYN_REAL_C(0.0);
    cmd.kd = mdyn_mul(kd_joint, mdyn_recip(g2));
    cmd.t = MDYN_REAL_C(0.0);
    if (is_mit(c) != 0) {
        note_sent(bus, j);
    }
    if (is_robstride(c) != 0) {
        rc = mdyn_robstride_encode_operation(&c->mit_range, (uint32_t)c->node_id, &cmd, &f, &mask);
    } else {
        rc = mdyn_mit_encode_command(&c->mit_range, (uint32_t)c->node_id, &cmd, &f, &mask);
    }
    if (rc == MDYN_OK) {
        mit_kind(c, &f);
        if (mask != 0U) {
            ++bus->counters.clamped_commands;
        }
        rc = tx(bus, &f);
    }
    return rc;
}

int mdyn_jointbus_send_safe(mdyn_jointbus *bus, mdyn_real damping)
{
    int j;
    int rc = MDYN_OK;
    if ((bus == NULL) || (bus->config == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((mdyn_isfinite(damping) == 0) || mdyn_lt(damping, MDYN_REAL_C(0.0))) {
        return MDYN_ERR_BAD_ARG;
    }
    for (j = 0; j < bus->n; ++j) {
        if (mit_enabling(bus, j) != 0) {
            /* nothing but FC while it enables (mit_enabling) */
        } else if (mdyn_gt(damping, MDYN_REAL_C(0.0)) &&
                   ((is_mit(&bus->config[j]) != 0) || (is_robstride(&bus->config[j]) != 0))) {
            rc = first_error(rc, send_damping(bus, j, damping));
        } else {
            rc = first_error(rc, send_torque(bus, j, MDYN_REAL_C(0.0), 1));
        }
    }
    if ((bus->use_sync != 0U) && (any_cia402(bus) != 0)) {
        rc = first_error(rc, send_sync(bus));
    }
    return rc;
}

uint64_t mdyn_jointbus_now_us(const mdyn_jointbus *bus, uint64_t fallback_us)
{
    uint64_t t = fallback_us;
    if ((bus != NULL) && (bus->transport != NULL) && (bus->transport->now_us != NULL)) {
        t = bus->transport->now_us(bus->transport->ctx);
    }
    return t;
}

/* ---------------------------------------------------------- sequences -- */

static void start_sequence(mdyn_jointbus *bus, int j, uint32_t target, uint64_t now_us)
{
    const uint32_t mode = (uint32_t)bus->joint[j].mode;
    uint32_t done_mode = MDYN_JOINT_DISABLED;
    if (target == MDYN_JOINT_ENABLING) {
        done_mode = MDYN_JOINT_ENABLED;
    }
    if ((mode != done_mode) && (mode != target)) {
        mdyn_jointbus_seq *q = &bus->seq[j];
        bus->joint[j].mode = (uint8_t)target;
        q->start_us = now_us;
        q->sent_us = now_us;
        q->rx_at_send = bus->joint[j].rx_count;
        q->sent = 0U;
        q->new_status = 0U;
        q->clear_fault = ((target == MDYN_JOINT_ENABLING) && (mode == MDYN_JOINT_FAULT)) ? 1U : 0U;
    }
}

/* 1 when joint k may not be enabled: its range check was asked for and has
 * not ended OK. */
static int enable_held_back(mdyn_jointbus *bus, int k)
{
    const uint32_t v = (bus->verify != NULL) ? (uint32_t)bus->verify[k].state : MDYN_JOINT_VERIFY_NONE;
    int held = 0;
    if ((v != MDYN_JOINT_VERIFY_NONE) && (v != MDYN_JOINT_VERIFY_OK) && (v != MDYN_JOINT_VERIFY_SKIPPED) &&
        (bus->joint[k].mode != (uint8_t)MDYN_JOINT_ENABLED)) {
        held = 1;
    }
    return held;
}

static int start_all(mdyn_jointbus *bus, int j, uint32_t target, uint64_t now_us)
{
    int k;
    int rc = MDYN_OK;
    if ((bus == NULL) || (bus->config == NULL)) {
        return MDYN_ERR_NULL;
    }
    if ((j < -1) || (j >= bus->n)) {
        return MDYN_ERR_BAD_INDEX;
    }
    for (k = 0; k < bus->n; ++k) {
        if ((j == -1) || (j == k)) {
            if ((target == MDYN_JOINT_ENABLING) && (enable_held_back(bus, k) != 0)) {
                rc = MDYN_ERR_CAN_RANGE_MISMATCH;
            } else {
                start_sequence(bus, k, target, now_us);
            }
        }
    }
    return rc;
}

int mdyn_jointbus_enable(mdyn_jointbus *bus, int j, uint64_t now_us)
{
    return start_all(bus, j, MDYN_JOINT_ENABLING, now_us);
}

int mdyn_jointbus_disable(mdyn_jointbus *bus, int j, uint64_t now_us)
{
    return start_all(bus, j, MDYN_JOINT_DISABLING, now_us);
}

/* The frames of one sequence step of joint j. A Damiao motor in an error
 * state ignores enable until its error is cleared (FF..FB). */
static int mit_step(mdyn_jointbus *bus, int j, int enabling)
{
    const mdyn_can_joint_config *c = &bus->config[j];
    const uint32_t node = (uint32_t)c->node_id;
    mdyn_can_frame f;
    int rc = MDYN_OK;
    if ((enabling != 0) && (bus->seq[j].clear_fault != 0U) &&
        ((uint32_t)c->protocol == MDYN_CAN_PROTO_MIT_DAMIAO)) {
        rc = mdyn_mit_encode_special(node, MDYN_MIT_SPECIAL_CLEAR_ERROR, &f);
        if (rc == MDYN_OK) {
            mit_kind(c, &f);
            rc = tx(bus, &f);
        }
    }
    if (mdyn_mit_encode_special(node, (enabling != 0) ? MDYN_MIT_SPECIAL_ENTER : MDYN_MIT_SPECIAL_EXIT, &f) ==
        MDYN_OK) {
        mit_kind(c, &f);
        note_sent(bus, j);
        rc = first_error(rc, tx(bus, &f));
    }
    return rc;
}

static int odrive_step(mdyn_jointbus *bus, int j, int enabling)
{
    const uint32_t node = (uint32_t)bus->config[j].node_id;
    mdyn_can_frame f;
    int rc = MDYN_OK;
    uint32_t state = MDYN_ODRIVE_STATE_IDLE;
    if (enabling != 0) {
        state = MDYN_ODRIVE_STATE_CLOSED_LOOP;
        /* an axis with an error refuses closed loop until it is cleared */
        if ((bus->seq[j].clear_fault != 0U) && (mdyn_odrive_encode_clear_errors(node, &f) == MDYN_OK)) {
            rc = tx(bus, &f);
        }
        if (mdyn_odrive_encode_set_controller_mode(node, MDYN_ODRIVE_CONTROL_MODE_TORQUE,
                                                   MDYN_ODRIVE_INPUT_MODE_PASSTHROUGH, &f) == MDYN_OK) {
            rc = first_error(rc, tx(bus, &f));
        }
        if (mdyn_odrive_encode_set_input_torque(node, MDYN_REAL_C(0.0), &f) == MDYN_OK) {
            rc = first_error(rc, tx(bus, &f));
        }
    }
    if (mdyn_odrive_encode_set_axis_state(node, state, &f) == MDYN_OK) {
        rc = first_error(rc, tx(bus, &f));
    }
    return rc;
}

/* Robstride: enable (type 3), after a stop that clears the faults when the
 * joint was in fault or the last feedback reported any; disable: stop
 * (type 4). */
static int robstride_step(mdyn_jointbus *bus, int j, int enabling)
{
    const mdyn_can_joint_config *c = &bus->config[j];
    const mdyn_joint_state *s = &bus->joint[j];
    const uint32_t node = (uint32_t)c->node_id;
    const uint32_t host = (uint32_t)c->reply_id;
    mdyn_can_frame f;
    int rc = MDYN_OK;
    if (enabling != 0) {
        int faulted = 0;
        if ((bus->seq[j].clear_fault != 0U) ||
            ((((uint32_t)s->have & MDYN_JOINT_HAVE_STATUS) != 0U) && (s->drive_error != 0U))) {
            faulted = 1;
        }
        if ((faulted != 0) && (mdyn_robstride_encode_request(MDYN_RS_TYPE_STOP, host, node, 1U, &f) == MDYN_OK)) {
            rc = tx(bus, &f);
        }
        if (mdyn_robstride_encode_request(MDYN_RS_TYPE_ENABLE, host, node, 0U, &f) == MDYN_OK) {
            rc = first_error(rc, tx(bus, &f));
        }
    } else if (mdyn_robstride_encode_request(MDYN_RS_TYPE_STOP, host, node, 0U, &f) == MDYN_OK) {
        rc = tx(bus, &f);
    } else {
        rc = MDYN_ERR_CAN_BAD_CONFIG;
    }
    return rc;
}

/* MyActuator: read status 1 (errors) and a torque command of 0 A, whose
 * reply completes the enable; disable: motor shutdown (0x80). */
static int myact_step(mdyn_jointbus *bus, uint32_t node, int enabling)
{
    mdyn_can_frame f;
    int rc = MDYN_OK;
    if (enabling != 0) {
        if (mdyn_myact_encode_command(node, MDYN_MYACT_CMD_STATUS1, &f) == MDYN_OK) {
            rc = tx(bus, &f);
        }
        if (mdyn_myact_encode_torque(node, 0, &f) == MDYN_OK) {
            rc = first_error(rc, tx(bus, &f));
        }
    } else if (mdyn_myact_encode_command(node, MDYN_MYACT_CMD_SHUTDOWN, &f) == MDYN_OK) {
        rc = tx(bus, &f);
    } else {
        rc = MDYN_ERR_CAN_BAD_CONFIG;
    }
    return rc;
}

static int cia402_step(mdyn_jointbus *bus, int j, int enabling)
{
    const uint32_t node = (uint32_t)bus->config[j].node_id;
    const mdyn_joint_state *s = &bus->joint[j];
    mdyn_jointbus_seq *q = &bus->seq[j];
    const uint32_t have = (uint32_t)s->have;
    mdyn_can_frame f;
    int rc = MDYN_OK;
    uint16_t cw = (uint16_t)MDYN_CIA402_CW_SHUTDOWN;
    if (enabling != 0) {
        /* NMT start first, and again whenever the heartbeat says the node
         * is not operational (it rebooted or was stopped). */
        int need_start = 0;
        if ((q->sent == 0U) || (((have & MDYN_JOINT_HAVE_HEARTBEAT) != 0U) &&
                                ((uint32_t)s->nmt_state != MDYN_CANOPEN_HB_OPERATIONAL))) {
            need_start = 1;
        }
        if ((need_start != 0) && (mdyn_canopen_encode_nmt(MDYN_CANOPEN_NMT_START, node, &f) == MDYN_OK)) {
            rc = tx(bus, &f);
        }
        cw = (uint16_t)MDYN_CIA402_CW_DISABLE_VOLTAGE;
        if ((have & MDYN_JOINT_HAVE_STATUS) != 0U) {
            cw = mdyn_cia402_next_controlword((uint32_t)s->drive_state, q->controlword);
        }
    }
    q->controlword = cw;
    return first_error(rc, rpdo(bus, j, cw, 0));
}

/* The frames of one sequence step of joint j. */
static int sequence_step(mdyn_jointbus *bus, int j, int enabling)
{
    const mdyn_can_joint_config *c = &bus->config[j];
    int rc;
    if (is_mit(c) != 0) {
        rc = mit_step(bus, j, enabling);
    } else if (is_odrive(c) != 0) {
        rc = odrive_step(bus, j, enabling);
    } else if (is_cia402(c) != 0) {
        rc = cia402_step(bus, j, enabling);
    } else if (is_robstride(c) != 0) {
        rc = robstride_step(bus, j, enabling);
    } else if (is_myact(c) != 0) {
        rc = myact_step(bus, (uint32_t)c->node_id, enabling);
    } else {
        rc = MDYN_ERR_CAN_BAD_CONFIG; /* a protocol compiled out */
    }
    return rc;
}

static void set_lost(mdyn_jointbus *bus, int j)
{
    if (bus->joint[j].mode != (uint8_t)MDYN_JOINT_LOST) {
        bus->joint[j].mode = (uint8_t)MDYN_JOINT_LOST;
        ++bus->counters.lost;
    }
}

/* An enabled joint whose feedback stopped: stale since its last feedback,
 * or since the end of its enable sequence when none came after it (the
 * feedback of some drives starts only once they are enabled). */
static void check_lost(mdyn_jointbus *bus, int j, uint64_t now_us)
{
    const mdyn_joint_state *s = &bus->joint[j];
    uint64_t since = bus->seq[j].sent_us;
    if (s->last_feedback_us > since) {
        since = s->last_feedback_us;
    }
    if (age(now_us, since) > (uint64_t)bus->config[j].stale_after_us) {
        set_lost(bus, j);
    }
}

/* Serves joint j's sequence: MDYN_OK or a send failure; *pending and
 * *sent_cia count what is still running and what CiA 402 frames went out. */
static int service_joint(mdyn_jointbus *bus, int j, uint64_t now_us, int *pending, int *sent_cia)
{
    const uint32_t mode = (uint32_t)bus->joint[j].mode;
    mdyn_jointbus_seq *q = &bus->seq[j];
    int rc = MDYN_OK;
    if (mode == MDYN_JOINT_ENABLED) {
        check_lost(bus, j, now_us);
        return MDYN_OK;
    }
    if ((mode != MDYN_JOINT_ENABLING) && (mode != MDYN_JOINT_DISABLING)) {
        return MDYN_OK;
    }
    if (age(now_us, q->start_us) > (uint64_t)bus->sequence_timeout_us) {
        ++bus->counters.sequence_timeouts;
        if ((bus->joint[j].rx_count == 0U) || (bus->joint[j].last_rx_us < q->start_us)) {
            set_lost(bus, j); /* not a frame: no power, or another ID */
        } else {
            set_fault(bus, j); /* it answered and did not get there */
        }
    } else {
        int cia = 0;
        int due = 0;
        if (is_cia402(&bus->config[j]) != 0) {
            cia = 1;
        }
        if ((q->sent == 0U) || (age(now_us, q->sent_us) >= (uint64_t)bus->retry_us)) {
            due = 1;
        }
        if ((cia != 0) && (q->new_status != 0U)) {
            due = 1;
        }
        if (due != 0) {
            rc = sequence_step(bus, j, (mode == MDYN_JOINT_ENABLING) ? 1 : 0);
            q->sent = 1U;
            q->sent_us = now_us;
            q->rx_at_send = bus->joint[j].rx_count;
            q->new_status = 0U;
            if (cia != 0) {
                *sent_cia = 1;
            }
        }
        ++*pending;
    }
    return rc;
}

/* MyActuator: reads the error status of the next enabled joint when one is
 * due (one joint per status_interval_us / n_myact, round robin); the reply
 * faults the joint when it reports an error (myact_transition). */
static int read_myact_status(mdyn_jointbus *bus, uint64_t now_us)
{
    mdyn_can_frame f;
    int k;
    int rc = MDYN_OK;
    if ((bus->n_myact == 0U) || (bus->status_interval_us == 0U) || (now_us < bus->status_due_us)) {
        return MDYN_OK;
    }
    bus->status_due_us = now_us + ((uint64_t)bus->status_interval_us / (uint64_t)bus->n_myact);
    for (k = 0; k < bus->n; ++k) {
        const int j = ((int)bus->status_next + k) % bus->n;
        if ((is_myact(&bus->config[j]) != 0) && (bus->joint[j].mode == (uint8_t)MDYN_JOINT_ENABLED)) {
            const int next = (j + 1) % bus->n;
            bus->status_next = (uint8_t)next;
            if (mdyn_myact_encode_command((uint32_t)bus->config[j].node_id, MDYN_MYACT_CMD_STATUS1, &f) == MDYN_OK) {
                rc = tx(bus, &f);
            }
            break;
        }
    }
    return rc;
}

int mdyn_jointbus_service(mdyn_jointbus *bus, uint64_t now_us)
{
    int j;
    int rc = MDYN_OK;
    int pending = 0;
    int sent_cia = 0;
    if ((bus == NULL) || (bus->config == NULL)) {
        return MDYN_ERR_NULL;
    }
    for (j = 0; j < bus->n; ++j) {
        rc = first_error(rc, service_joint(bus, j, now_us, &pending, &sent_cia));
    }
    rc = first_error(rc, read_myact_status(bus, now_us));
    if (bus->verify_ops != NULL) {
        rc = first_error(rc, bus->verify_ops->service(bus, now_us, &pending));
    }
    if ((sent_cia != 0) && (bus->use_sync != 0U)) {
        rc = first_error(rc, send_sync(bus));
    }
    return (rc == MDYN_OK) ? pending : rc;
}

/* The checks shared by set_zero and request_feedback. */
static int joint_arg_check(const mdyn_jointbus *bus, int j)
{
    int rc = MDYN_OK;
    if ((bus == NULL) || (bus->config == NULL)) {
        rc = MDYN_ERR_NULL;
    } else if ((j < 0) || (j >= bus->n)) {
        rc = MDYN_ERR_BAD_INDEX;
    }
    return rc;
}

int mdyn_jointbus_set_zero(mdyn_jointbus *bus, int j)
{
    mdyn_can_frame f;
    int rc = joint_arg_check(bus, j);
    if (rc != MDYN_OK) {
        return rc;
    }
    if (is_robstride(&bus->config[j]) != 0) {
        rc = mdyn_robstride_encode_request(MDYN_RS_TYPE_SET_ZERO, (uint32_t)bus->config[j].reply_id,
                                           (uint32_t)bus->config[j].node_id, 1U, &f);
    } else if (is_mit(&bus->config[j]) == 0) {
        return MDYN_ERR_BAD_ARG;
    } else {
        rc = mdyn_mit_encode_special((uint32_t)bus->config[j].node_id, MDYN_MIT_SPECIAL_ZERO, &f);
    }
    if (rc == MDYN_OK) {
        mit_kind(&bus->config[j], &f);
        rc = tx(bus, &f);
    }
    return rc;
}

int mdyn_jointbus_request_feedback(mdyn_jointbus *bus, int j)
{
    mdyn_can_frame f;
    int rc = joint_arg_check(bus, j);
    if (rc != MDYN_OK) {
        return rc;
    }
    if (is_myact(&bus->config[j]) != 0) {
        rc = mdyn_myact_encode_command((uint32_t)bus->config[j].node_id, MDYN_MYACT_CMD_MULTI_TURN_ANGLE, &f);
    } else if (is_odrive(&bus->config[j]) == 0) {
        return MDYN_ERR_BAD_ARG;
    } else {
        rc = mdyn_odrive_encode_encoder_request((uint32_t)bus->config[j].node_id, &f);
    }
    if (rc == MDYN_OK) {
        rc = tx(bus, &f);
    }
    return rc;
}

int mdyn_jointbus_set_plausibility(mdyn_jointbus *bus, const mdyn_joint_plausibility *checks)
{
    int j;
    if ((bus == NULL) || (bus->config == NULL)) {
        return MDYN_ERR_NULL;
    }
    for (j = 0; (checks != NULL) && (j < bus->n); ++j) {
        const mdyn_joint_plausibility *k = &checks[j];
        const mdyn_real v[4] = {k->position_min, k->position_max, k->position_margin, k->max_velocity};
        int i;
        for (i = 0; i < 4; ++i) {
            if (mdyn_isfinite(v[i]) == 0) {
                return MDYN_ERR_BAD_ARG;
            }
        }
        if (mdyn_lt(k->position_margin, MDYN_REAL_C(0.0)) || mdyn_lt(k->max_velocity, MDYN_REAL_C(0.0)) ||
            ((uint32_t)k->action > MDYN_PLAUSIBILITY_FAULT)) {
            return MDYN_ERR_BAD_ARG;
        }
    }
    bus->plausibility = checks;
    return MDYN_OK;
}
