/*
 * test_bxcan.c - the STM32 bxCAN transport (drivers/stm32-bxcan/) against a
 * register model in RAM.
 *
 * The driver is pointed at an mdyn_bxcan_regs block in RAM. A RAM block
 * only stores what is written, so the model plays the hardware in steps:
 * hw_step() reads what the driver wrote since the last step and answers as
 * the reference manuals describe - acknowledges mode requests (MCR INRQ /
 * SLEEP -> MSR INAK / SLAK, leaving for normal mode only while the bus is
 * idle), takes a mailbox whose TIxR has TXRQ (TME cleared, the frame logged,
 * then RQCP / TXOK set and TME back a step later), applies rc_w1 writes
 * (TSR RQCPx, RF0R FOVR0), releases the FIFO output mailbox on RFOM0 and
 * recomputes FMP0 / FULL0 / FOVR0. The caller's clock (hw_clock) advances
 * time and runs a step on every call, so the driver's bounded waits see the
 * hardware change; the test runs a step after each send. The FIFO 0
 * interrupt is modelled as "pending while FMPIE0 and FMP0 > 0, or FOVIE0
 * and FOVR0": hw_irq() calls mdyn_bxcan_rx_isr() until it is no longer
 * pending, from the test or, to preempt receive(), from inside the clock.
 *
 * What this cannot show: timing on a wire, the exact hardware order of
 * flag updates within a step, and preemption at any instruction (the
 * interrupt here preempts the consumer only at its clock calls). A RAM
 * register reads back the RFOM0 the driver wrote until the next step, so
 * the interrupt's loop over up to three FIFO frames runs one frame per
 * interrupt run here (the model re-runs the interrupt while FMP0 > 0, as
 * the NVIC would); its three-frame bound is not exercised. Not yet run on
 * silicon.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <string.h>
#include <cmocka.h>

#include "mdyn/mdyn_bxcan.h"

/* Register bits the model needs (RM0008 / RM0090). */
#define MCR_INRQ 0x00000001u
#define MCR_SLEEP 0x00000002u
#define MCR_TXFP 0x00000004u
#define MCR_NART 0x00000010u
#define MCR_ABOM 0x00000040u
#define MCR_DBF 0x00010000u
#define MSR_INAK 0x00000001u
#define MSR_SLAK 0x00000002u
#define TSR_RQCP_ALL 0x00010101u
#define RF0R_FMP0 0x00000003u
#define RF0R_FULL0 0x00000008u
#define RF0R_FOVR0 0x00000010u
#define RF0R_RFOM0 0x00000020u
#define IER_FMPIE0 0x00000002u
#define IER_FOVIE0 0x00000008u
#define ESR_EWGF 0x00000001u
#define ESR_EPVF 0x00000002u
#define ESR_BOFF 0x00000004u
#define IR_TXRQ 0x00000001u
#define IR_RTR 0x00000002u
#define IR_IDE 0x00000004u
#define FMR_FINIT 0x00000001u

/* Reset values (RM0090; FMR with CAN2SB = 14 as on F105/F107 and F4). */
#define RESET_MCR 0x00010002u
#define RESET_MSR 0x00000C02u
#define RESET_TSR 0x1C000000u
#define RESET_BTR 0x01230000u
#define RESET_FMR 0x2A1C0E01u

typedef struct hw_frame {
    uint32_t ir, dtr, dlr, dhr;
} hw_frame;

#define HW_LOG 64
#define HW_ARRIVALS 64

/* The RAM the driver sees, and a second block (CAN1's filters for CAN2). */
static mdyn_bxcan_regs regs;
static mdyn_bxcan_regs can1;
static const mdyn_bxcan_regs regs_zero;

/* The model's own state. */
static struct {
    uint64_t now;
    uint32_t step_us;
    int frozen;
    unsigned long clock_calls;
    /* modes */
    int ack_delay;    /* steps before a mode request is acknowledged */
    int ack_wait;
    int mode_stuck;   /* no acknowledgement at all (peripheral clock off) */
    int bus_dominant; /* CAN_RX never recessive: normal mode is never reached */
    uint32_t modes[16];
    int n_modes;
    /* FIFO 0 */
    hw_frame fifo[3];
    uint32_t fifo_n;
    int fovr;
    uint32_t rf0r_pub;
    unsigned releases;
    /* transmit */
    int busy[3];
    int hold[3];       /* a busy mailbox stays busy (bus loaded) */
    uint32_t done_bits; /* RQCPx / TXOKx / TERRx of TSR */
    uint32_t tsr_pub;
    int complete_ok;    /* 1: TXOK, 0: TERR (NART) */
    hw_frame sent[HW_LOG];
    int sent_box[HW_LOG];
    int n_sent;
    /* error status */
    uint32_t esr;
    /* interrupts and scheduled arrivals */
    int irq_in_clock;
    int in_isr;
    unsigned isr_calls;
    hw_frame arrival[HW_ARRIVALS];
    uint64_t arrive_at[HW_ARRIVALS];
    int n_arrivals;
    int next_arrival;
} hw;

static mdyn_bxcan dev;

/* ------------------------------------------------------------- model -- */

static void hw_publish_fifo(void)
{
    uint32_t rf = hw.fifo_n;
    if (hw.fifo_n > 0U) {
        regs.rx[0].ir = hw.fifo[0].ir;
        regs.rx[0].dtr = hw.fifo[0].dtr;
        regs.rx[0].dlr = hw.fifo[0].dlr;
        regs.rx[0].dhr = hw.fifo[0].dhr;
    }
    if (hw.fifo_n == 3U) {
        rf |= RF0R_FULL0;
    }
    if (hw.fovr != 0) {
        rf |= RF0R_FOVR0;
    }
    regs.rf0r = rf;
    hw.rf0r_pub = rf;
}

static void hw_publish_tsr(void)
{
    uint32_t tsr = hw.done_bits;
    int k;
    for (k = 0; k < 3; ++k) {
        if (hw.busy[k] == 0) {
            tsr |= 1u << (26 + k);
        }
    }
    regs.tsr = tsr;
    hw.tsr_pub = tsr;
}

static void hw_step(void)
{
    const uint32_t mcr = regs.mcr;
    const uint32_t want = ((mcr & MCR_INRQ) != 0U) ? MSR_INAK : (((mcr & MCR_SLEEP) != 0U) ? MSR_SLAK : 0U);
    const uint32_t rf = regs.rf0r;
    const uint32_t tsr = regs.tsr;
    int k;
    /* Modes: normal mode needs 11 recessive bits on CAN_RX. */
    if ((regs.msr & (MSR_INAK | MSR_SLAK)) != want) {
        if ((hw.mode_stuck == 0) && !((want == 0U) && (hw.bus_dominant != 0))) {
            if (hw.ack_wait > 0) {
                --hw.ack_wait;
            } else {
                regs.msr = (regs.msr & ~(MSR_INAK | MSR_SLAK)) | want;
                if (hw.n_modes < 16) {
                    hw.modes[hw.n_modes++] = want;
                }
                hw.ack_wait = hw.ack_delay;
            }
        }
    } else {
        hw.ack_wait = hw.ack_delay;
    }
    /* RF0R: a value other than the published one was written. */
    if (rf != hw.rf0r_pub) {
        if (((rf & RF0R_RFOM0) != 0U) && (hw.fifo_n > 0U)) {
            hw.fifo[0] = hw.fifo[1];
            hw.fifo[1] = hw.fifo[2];
            --hw.fifo_n;
            ++hw.releases;
        }
        if ((rf & RF0R_FOVR0) != 0U) {
            hw.fovr = 0;
        }
    }
    hw_publish_fifo();
    /* TSR: rc_w1 writes clear the completion bits of their mailbox. */
    if (tsr != hw.tsr_pub) {
        for (k = 0; k < 3; ++k) {
            if ((tsr & (1u << (8 * k))) != 0U) {
                hw.done_bits &= ~(0xFu << (8 * k));
            }
        }
    }
    /* Mailboxes taken at the last step complete now; new requests are taken. */
    for (k = 0; k < 3; ++k) {
        if ((hw.busy[k] != 0) && (hw.hold[k] == 0)) {
            hw.busy[k] = 0;
            regs.tx[k].ir = regs.tx[k].ir & ~IR_TXRQ;
            hw.done_bits |= (hw.complete_ok != 0) ? (0x3u << (8 * k)) : (0x9u << (8 * k));
        }
    }
    for (k = 0; k < 3; ++k) {
        if ((hw.busy[k] == 0) && ((regs.tx[k].ir & IR_TXRQ) != 0U)) {
            hw.busy[k] = 1;
            if (hw.n_sent < HW_LOG) {
                hw.sent[hw.n_sent].ir = regs.tx[k].ir;
                hw.sent[hw.n_sent].dtr = regs.tx[k].dtr;
                hw.sent[hw.n_sent].dlr = regs.tx[k].dlr;
                hw.sent[hw.n_sent].dhr = regs.tx[k].dhr;
                hw.sent_box[hw.n_sent] = k;
                ++hw.n_sent;
            }
        }
    }
    hw_publish_tsr();
    regs.esr = hw.esr;
}

/* A frame arrives from the bus into FIFO 0. A full FIFO (RFLM = 0)
 * overwrites its last message and sets FOVR0. */
static void hw_arrive(hw_frame f)
{
    if (hw.fifo_n == 3U) {
        hw.fifo[2] = f;
        hw.fovr = 1;
    } else {
        hw.fifo[hw.fifo_n++] = f;
    }
    hw_publish_fifo();
}

static int hw_irq_pending(void)
{
    return (((regs.ier & IER_FMPIE0) != 0U) && (hw.fifo_n > 0U)) ||
           (((regs.ier & IER_FOVIE0) != 0U) && (hw.fovr != 0));
}

/* Runs the FIFO 0 interrupt while it is pending (never nested). */
static void hw_irq(void)
{
    int n;
    if (hw.in_isr != 0) {
        return;
    }
    for (n = 0; (n < 16) && (hw_irq_pending() != 0); ++n) {
        hw.in_isr = 1;
        mdyn_bxcan_rx_isr(&dev);
        hw.in_isr = 0;
        ++hw.isr_calls;
        hw_step();
    }
}

static uint64_t hw_clock(void *user)
{
    (void)user;
    ++hw.clock_calls;
    if (hw.frozen == 0) {
        hw.now += hw.step_us;
    }
    hw_step();
    while ((hw.next_arrival < hw.n_arrivals) && (hw.arrive_at[hw.next_arrival] <= hw.now)) {
        hw_arrive(hw.arrival[hw.next_arrival]);
        ++hw.next_arrival;
    }
    if (hw.irq_in_clock != 0) {
        hw_irq();
    }
    return hw.now;
}

static hw_frame hw_std(uint32_t id, uint32_t dlc, uint32_t dlr, uint32_t dhr)
{
    hw_frame f;
    f.ir = id << 21;
    f.dtr = dlc | (7u << 8) | (0xBEEFu << 16); /* FMI 7 and a TIME the driver ignores */
    f.dlr = dlr;
    f.dhr = dhr;
    return f;
}

static void hw_reset(void)
{
    memset(&hw, 0, sizeof hw);
    regs = regs_zero;
    can1 = regs_zero;
    regs.mcr = RESET_MCR;
    regs.msr = RESET_MSR;
    regs.tsr = RESET_TSR;
    regs.btr = RESET_BTR;
    regs.fmr = RESET_FMR;
    can1.fmr = RESET_FMR;
    hw.tsr_pub = RESET_TSR;
    hw.step_us = 1;
    hw.ack_delay = 2;
    hw.ack_wait = 2;
    hw.complete_ok = 1;
    hw.now = 1000;
}

/* -------------------------------------------------------------- rig -- */

static mdyn_bxcan_config rig_config(void)
{
    mdyn_bxcan_config cfg;
    const mdyn_bxcan_timing t36 = MDYN_BXCAN_TIMING_1M_36MHZ;
    mdyn_bxcan_config_init(&cfg, (uintptr_t)&regs, hw_clock, NULL);
    cfg.timing = t36;
    return cfg;
}

static void rig_start(void)
{
    const mdyn_bxcan_config cfg = rig_config();
    hw_reset();
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_OK);
}

static mdyn_can_frame frame(uint32_t id, uint8_t flags, uint8_t len)
{
    mdyn_can_frame f;
    uint32_t i;
    memset(&f, 0, sizeof f);
    f.id = id;
    f.flags = flags;
    f.len = len;
    for (i = 0; i < MDYN_CAN_MAX_DLEN; ++i) {
        f.data[i] = (uint8_t)(0x11u * (i + 1u));
    }
    return f;
}

/* send() then one hardware step (the hardware takes the mailbox). */
static int send_step(const mdyn_can_frame *f)
{
    const int rc = mdyn_bxcan_send(&dev, f);
    hw_step();
    return rc;
}

/* ----------------------------------------------------------- timing -- */

static void test_timing(void **state)
{
    const mdyn_bxcan_timing t36 = MDYN_BXCAN_TIMING_1M_36MHZ;
    const mdyn_bxcan_timing t42 = MDYN_BXCAN_TIMING_1M_42MHZ;
    mdyn_bxcan_timing t = {4u, 6u, 2u, 1u};
    (void)state;
    assert_int_equal(mdyn_bxcan_timing_bitrate(36000000u, &t36), 1000000u);
    assert_int_equal(mdyn_bxcan_timing_sample_permille(&t36), 888u);
    assert_int_equal(mdyn_bxcan_timing_bitrate(42000000u, &t42), 1000000u);
    assert_int_equal(mdyn_bxcan_timing_sample_permille(&t42), 857u);
    assert_int_equal(mdyn_bxcan_timing_bitrate(36000000u, &t), 1000000u);
    assert_int_equal(mdyn_bxcan_timing_sample_permille(&t), 777u);
    /* 500 kbit/s at 42 MHz: prescaler 6. */
    t.prescaler = 6u;
    t.ts1 = 11u;
    t.ts2 = 2u;
    assert_int_equal(mdyn_bxcan_timing_bitrate(42000000u, &t), 500000u);
    /* Out of range: each field's bounds, sjw above a segment, NULL. */
    t = t36;
    t.prescaler = 0u;
    assert_int_equal(mdyn_bxcan_timing_bitrate(36000000u, &t), 0u);
    t.prescaler = 1025u;
    assert_int_equal(mdyn_bxcan_timing_bitrate(36000000u, &t), 0u);
    t = t36;
    t.ts1 = 17u;
    assert_int_equal(mdyn_bxcan_timing_sample_permille(&t), 0u);
    t = t36;
    t.ts2 = 9u;
    assert_int_equal(mdyn_bxcan_timing_bitrate(36000000u, &t), 0u);
    t = t36;
    t.sjw = 5u;
    assert_int_equal(mdyn_bxcan_timing_bitrate(36000000u, &t), 0u);
    t = t36;
    t.sjw = 3u; /* > ts2 = 2 */
    assert_int_equal(mdyn_bxcan_timing_bitrate(36000000u, &t), 0u);
    t.ts1 = 1u;
    t.ts2 = 4u;
    t.sjw = 2u; /* > ts1 = 1 */
    assert_int_equal(mdyn_bxcan_timing_bitrate(36000000u, &t), 0u);
    t.sjw = 1u;
    assert_int_equal(mdyn_bxcan_timing_bitrate(36000000u, &t), 3000000u);
    assert_int_equal(mdyn_bxcan_timing_bitrate(36000000u, NULL), 0u);
    assert_int_equal(mdyn_bxcan_timing_sample_permille(NULL), 0u);
}

/* ------------------------------------------------------------- init -- */

static void test_init_registers(void **state)
{
    mdyn_bxcan_config cfg;
    const mdyn_can_transport *tr;
    (void)state;
    hw_reset();
    regs.filter[0].fr1 = 0xDEADBEEFu;
    regs.filter[0].fr2 = 0xDEADBEEFu;
    cfg = rig_config();
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_OK);
    /* The handshakes: initialisation mode, then normal mode. */
    assert_int_equal(hw.n_modes, 2);
    assert_int_equal(hw.modes[0], MSR_INAK);
    assert_int_equal(hw.modes[1], 0u);
    assert_int_equal(regs.msr & (MSR_INAK | MSR_SLAK), 0u);
    /* BRP 1, TS1 14, TS2 1, SJW 0; no loopback, not silent. */
    assert_int_equal(regs.btr, 0x001E0001u);
    /* DBF kept, ABOM, TXFP; SLEEP and INRQ clear. */
    assert_int_equal(regs.mcr, MCR_DBF | MCR_ABOM | MCR_TXFP);
    assert_int_equal(regs.ier, IER_FMPIE0 | IER_FOVIE0);
    /* Accept all: bank 0, 32-bit mask mode, id 0 / mask 0, FIFO 0, active;
     * FINIT cleared, CAN2SB kept. */
    assert_int_equal(regs.fmr, RESET_FMR & ~FMR_FINIT);
    assert_int_equal(regs.fm1r & 1u, 0u);
    assert_int_equal(regs.fs1r & 1u, 1u);
    assert_int_equal(regs.ffa1r & 1u, 0u);
    assert_int_equal(regs.fa1r, 1u);
    assert_int_equal(regs.filter[0].fr1, 0u);
    assert_int_equal(regs.filter[0].fr2, 0u);
    tr = mdyn_bxcan_transport(&dev);
    assert_non_null(tr);
    assert_ptr_equal(tr->ctx, &dev);
    assert_ptr_equal(tr->send, mdyn_bxcan_send);
    assert_ptr_equal(tr->receive, mdyn_bxcan_receive);
    assert_ptr_equal(tr->now_us, mdyn_bxcan_now_us);
    assert_null(mdyn_bxcan_transport(NULL));
    assert_true(tr->now_us(tr->ctx) == hw.now);
    assert_true(mdyn_bxcan_now_us(NULL) == 0u);

    /* Options: loopback + silent (self-test), one attempt, identifier order,
     * polled receive (no interrupt enabled). */
    hw_reset();
    cfg = rig_config();
    cfg.loopback = 1;
    cfg.silent = 1;
    cfg.no_retransmit = 1;
    cfg.tx_fifo_order = 0;
    cfg.auto_bus_off = 0;
    cfg.rx_irq = 0;
    {
        const mdyn_bxcan_timing t42 = MDYN_BXCAN_TIMING_1M_42MHZ;
        cfg.timing = t42;
    }
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_OK);
    assert_int_equal(regs.btr, 0xC01A0002u); /* SILM LBKM, TS2 1, TS1 10, BRP 2 */
    assert_int_equal(regs.mcr, MCR_DBF | MCR_NART);
    assert_int_equal(regs.ier, 0u);
}

static void test_init_list_filters(void **state)
{
    static const uint16_t ids[6] = {0x001u, 0x7FFu, 0x141u, 0x142u, 0x700u, 0x581u};
    mdyn_bxcan_config cfg;
    (void)state;
    hw_reset();
    /* CAN2 style: the filters live in another block (CAN1's), banks 14..27;
     * CAN1's own active bank 0 must be left alone. */
    can1.fa1r = 1u;
    can1.fs1r = 1u;
    can1.filter[0].fr1 = 0x12345678u;
    cfg = rig_config();
    cfg.filter_base = (uintptr_t)&can1;
    cfg.filter_bank_first = 14u;
    cfg.filter_banks = 14u;
    cfg.std_ids = ids;
    cfg.n_std_ids = 6u;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_OK);
    assert_int_equal(can1.filter[14].fr1, (0x001u << 5) | (0x7FFu << 21));
    assert_int_equal(can1.filter[14].fr2, (0x141u << 5) | (0x142u << 21));
    assert_int_equal(can1.filter[15].fr1, (0x700u << 5) | (0x581u << 21));
    assert_int_equal(can1.filter[15].fr2, (0x581u << 5) | (0x581u << 21)); /* last repeated */
    assert_int_equal(can1.fm1r, 3u << 14);        /* list mode */
    assert_int_equal(can1.fs1r, 1u);              /* banks 14, 15 dual 16-bit */
    assert_int_equal(can1.ffa1r, 0u);             /* FIFO 0 */
    assert_int_equal(can1.fa1r, 1u | (3u << 14)); /* CAN1's bank 0 still active */
    assert_int_equal(can1.filter[0].fr1, 0x12345678u);
    assert_int_equal(can1.fmr, RESET_FMR & ~FMR_FINIT);
    /* The device's own block's filter registers untouched. */
    assert_int_equal(regs.fa1r, 0u);
    assert_int_equal(regs.fmr, RESET_FMR);

    /* Exactly four IDs per bank: 8 IDs in 2 banks; 4 * banks is the limit. */
    hw_reset();
    {
        static const uint16_t eight[8] = {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u};
        cfg = rig_config();
        cfg.std_ids = eight;
        cfg.n_std_ids = 8u;
        cfg.filter_banks = 2u;
        assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_OK);
        assert_int_equal(regs.fa1r, 3u);
        assert_int_equal(regs.filter[1].fr2, (7u << 5) | (8u << 21));
    }
}

static void test_init_bad_config(void **state)
{
    static const uint16_t ids[5] = {1u, 2u, 3u, 4u, 0x800u};
    mdyn_bxcan_config cfg;
    mdyn_can_frame f = frame(0x10u, 0u, 1u);
    (void)state;
    hw_reset();
    memset(&dev, 0, sizeof dev);
    /* Not initialised: every call refuses. */
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(mdyn_bxcan_sleep(&dev), MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(mdyn_bxcan_wakeup(&dev), MDYN_ERR_CAN_IFACE_DOWN);
    mdyn_bxcan_rx_isr(&dev); /* ignored */
    mdyn_bxcan_rx_isr(NULL);
    assert_int_equal(mdyn_bxcan_rx_pending(NULL), 0u);

    cfg = rig_config();
    assert_int_equal(mdyn_bxcan_init(NULL, &cfg), MDYN_ERR_NULL);
    assert_int_equal(mdyn_bxcan_init(&dev, NULL), MDYN_ERR_NULL);
    cfg.clock = NULL;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_NULL);
    cfg = rig_config();
    cfg.n_std_ids = 1u; /* std_ids NULL */
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_NULL);
    cfg = rig_config();
    cfg.base = 0u;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_CAN_BAD_CONFIG);
    cfg = rig_config();
    cfg.timing.prescaler = 0u; /* the default: timing must be chosen */
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_CAN_BAD_CONFIG);
    cfg = rig_config();
    cfg.std_ids = ids;
    cfg.n_std_ids = 5u; /* 0x800 is not a standard ID */
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_CAN_BAD_CONFIG);
    cfg.n_std_ids = 4u;
    cfg.filter_banks = 0u;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_CAN_BAD_CONFIG);
    cfg.filter_banks = 1u;
    cfg.n_std_ids = 4u;
    cfg.filter_bank_first = 28u;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_CAN_BAD_CONFIG);
    cfg.filter_bank_first = 20u;
    cfg.filter_banks = 9u; /* 20 + 9 > 28 */
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_CAN_BAD_CONFIG);
    cfg = rig_config();
    cfg.std_ids = ids;
    cfg.n_std_ids = 5u;
    cfg.filter_banks = 1u; /* five IDs need two banks; 0x800 is rejected anyway */
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_CAN_BAD_CONFIG);
    cfg = rig_config();
    cfg.spin_limit = 0u;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_CAN_BAD_CONFIG);
    /* Nothing was written to the registers by a refused init. */
    assert_int_equal(regs.mcr, RESET_MCR);
    assert_int_equal(regs.btr, RESET_BTR);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_IFACE_DOWN);
    mdyn_bxcan_config_init(NULL, 0u, NULL, NULL); /* ignored */
}

static void test_init_timeouts(void **state)
{
    mdyn_bxcan_config cfg;
    mdyn_can_frame f = frame(0x10u, 0u, 1u);
    uint64_t t0;
    (void)state;
    /* No acknowledgement of INRQ (peripheral clock off): the clock bound. */
    hw_reset();
    hw.mode_stuck = 1;
    hw.step_us = 7;
    cfg = rig_config();
    t0 = hw.now;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_CAN_TIMEOUT);
    assert_true(hw.now - t0 >= 10000u);
    assert_true(hw.now - t0 <= 10000u + 2u * 7u);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_IFACE_DOWN);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), MDYN_ERR_CAN_IFACE_DOWN);

    /* Initialisation acknowledged, but CAN_RX held dominant: normal mode is
     * never reached. */
    hw_reset();
    hw.bus_dominant = 1;
    cfg = rig_config();
    cfg.init_timeout_us = 300u;
    t0 = hw.now;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_CAN_TIMEOUT);
    assert_int_equal(hw.n_modes, 1);
    assert_int_equal(regs.msr & MSR_INAK, MSR_INAK);
    /* Left in initialisation mode, interrupts off: joining the bus later
     * cannot raise an interrupt nobody serves. */
    assert_int_equal(regs.mcr & MCR_INRQ, MCR_INRQ);
    assert_int_equal(regs.ier, 0u);
    assert_true(hw.now - t0 >= 300u);
    assert_true(hw.now - t0 < 700u);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_IFACE_DOWN);
    /* Once the bus is idle, a second init succeeds. */
    hw.bus_dominant = 0;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_OK);

    /* A clock that does not advance: the poll bound ends the wait. */
    hw_reset();
    hw.mode_stuck = 1;
    hw.frozen = 1;
    cfg = rig_config();
    cfg.spin_limit = 50u;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_ERR_CAN_TIMEOUT);
    assert_true(hw.clock_calls <= 52u);

    /* A slow acknowledgement (30 polls) within the bound. */
    hw_reset();
    hw.ack_delay = 30;
    hw.ack_wait = 30;
    cfg = rig_config();
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_OK);
    assert_int_equal(hw.n_modes, 2);
}

static void test_sleep_wakeup(void **state)
{
    (void)state;
    rig_start();
    assert_int_equal(mdyn_bxcan_sleep(&dev), MDYN_OK);
    assert_int_equal(regs.mcr & (MCR_SLEEP | MCR_INRQ), MCR_SLEEP);
    assert_int_equal(regs.msr & (MSR_SLAK | MSR_INAK), MSR_SLAK);
    /* Wake-up needs an idle bus. */
    hw.bus_dominant = 1;
    assert_int_equal(mdyn_bxcan_wakeup(&dev), MDYN_ERR_CAN_TIMEOUT);
    assert_int_equal(regs.mcr & MCR_SLEEP, 0u);
    hw.bus_dominant = 0;
    assert_int_equal(mdyn_bxcan_wakeup(&dev), MDYN_OK);
    assert_int_equal(regs.msr & (MSR_SLAK | MSR_INAK), 0u);
    hw.mode_stuck = 1;
    assert_int_equal(mdyn_bxcan_sleep(&dev), MDYN_ERR_CAN_TIMEOUT);
    assert_int_equal(mdyn_bxcan_sleep(NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_bxcan_wakeup(NULL), MDYN_ERR_NULL);
}

/* ------------------------------------------------------------- send -- */

static void test_send_mailboxes(void **state)
{
    mdyn_can_frame f;
    mdyn_bxcan_stats st;
    (void)state;
    rig_start();
    hw.hold[0] = hw.hold[1] = hw.hold[2] = 1; /* keep them busy to see them all */
    /* Standard data frame, 3 bytes. */
    f = frame(0x123u, 0u, 3u);
    assert_int_equal(send_step(&f), MDYN_OK);
    assert_int_equal(hw.n_sent, 1);
    assert_int_equal(hw.sent_box[0], 0);
    assert_int_equal(hw.sent[0].ir, (0x123u << 21) | IR_TXRQ);
    assert_int_equal(hw.sent[0].dtr, 3u);
    assert_int_equal(hw.sent[0].dlr, 0x00332211u); /* bytes beyond len are 0 */
    assert_int_equal(hw.sent[0].dhr, 0u);
    /* Extended data frame, 8 bytes, into the next empty mailbox. */
    f = frame(0x12345678u, MDYN_CAN_FLAG_EXT, 8u);
    assert_int_equal(send_step(&f), MDYN_OK);
    assert_int_equal(hw.sent_box[1], 1);
    assert_int_equal(hw.sent[1].ir, (0x12345678u << 3) | IR_IDE | IR_TXRQ);
    assert_int_equal(hw.sent[1].dtr, 8u);
    assert_int_equal(hw.sent[1].dlr, 0x44332211u);
    assert_int_equal(hw.sent[1].dhr, 0x88776655u);
    /* Standard remote frame: DLC 4, no data. */
    f = frame(0x7FFu, MDYN_CAN_FLAG_RTR, 4u);
    assert_int_equal(send_step(&f), MDYN_OK);
    assert_int_equal(hw.sent_box[2], 2);
    assert_int_equal(hw.sent[2].ir, (0x7FFu << 21) | IR_RTR | IR_TXRQ);
    assert_int_equal(hw.sent[2].dtr, 4u);
    assert_int_equal(hw.sent[2].dlr, 0u);
    assert_int_equal(hw.sent[2].dhr, 0u);
    /* All three busy: full at once (tx_wait_us 0: no clock call, no wait). */
    {
        const unsigned long calls = hw.clock_calls;
        f = frame(0x100u, 0u, 0u);
        assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_TX_FULL);
        assert_int_equal(hw.clock_calls, calls);
    }
    /* Mailbox 1 completes: the next frame goes there; the completion is
     * counted and its RQCP cleared (rc_w1). Extended remote frame, id max. */
    hw.hold[1] = 0;
    hw_step();
    assert_int_equal(regs.tsr & TSR_RQCP_ALL, 1u << 8);
    f = frame(MDYN_CAN_EXT_ID_MAX, MDYN_CAN_FLAG_EXT | MDYN_CAN_FLAG_RTR, 0u);
    assert_int_equal(send_step(&f), MDYN_OK);
    assert_int_equal(hw.sent_box[3], 1);
    assert_int_equal(hw.sent[3].ir, (MDYN_CAN_EXT_ID_MAX << 3) | IR_IDE | IR_RTR | IR_TXRQ);
    assert_int_equal(hw.sent[3].dtr, 0u);
    assert_int_equal(hw.done_bits, 0u);
    mdyn_bxcan_get_stats(&dev, &st);
    assert_int_equal(st.tx_frames, 4u);
    assert_int_equal(st.tx_full, 1u);
    assert_int_equal(st.tx_done, 1u);
    assert_int_equal(st.tx_failed, 0u);
    mdyn_bxcan_get_stats(NULL, &st);
    mdyn_bxcan_get_stats(&dev, NULL);
}

static void test_send_retry(void **state)
{
    mdyn_bxcan_config cfg;
    mdyn_can_frame f = frame(0x321u, 0u, 2u);
    mdyn_bxcan_stats st;
    uint64_t t0;
    (void)state;
    hw_reset();
    cfg = rig_config();
    cfg.tx_wait_us = 100u;
    cfg.no_retransmit = 1;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_OK);
    hw.hold[0] = hw.hold[1] = hw.hold[2] = 1;
    hw.step_us = 10;
    assert_int_equal(send_step(&f), MDYN_OK);
    assert_int_equal(send_step(&f), MDYN_OK);
    assert_int_equal(send_step(&f), MDYN_OK);
    /* Still busy after 100 us: full, after waiting the bound on the clock. */
    t0 = hw.now;
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_TX_FULL);
    assert_true(hw.now - t0 >= 100u);
    assert_true(hw.now - t0 <= 120u);
    /* A mailbox that frees up during the wait (the clock steps the model)
     * takes the frame; with NART the completion is a failure (TERR). */
    hw.complete_ok = 0;
    hw.hold[2] = 0;
    assert_int_equal(send_step(&f), MDYN_OK);
    assert_int_equal(hw.sent_box[3], 2);
    mdyn_bxcan_get_stats(&dev, &st);
    assert_int_equal(st.tx_frames, 4u);
    assert_int_equal(st.tx_full, 1u);
    assert_int_equal(st.tx_failed, 1u);
    /* A frozen clock: the poll bound ends the wait. */
    hw.frozen = 1;
    hw.hold[2] = 1;
    hw_step();
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_TX_FULL);
    assert_true(hw.clock_calls > 0u);
}

static void test_send_bad_frames(void **state)
{
    mdyn_can_frame f;
    mdyn_bxcan_stats st;
    (void)state;
    rig_start();
    f = frame(0x10u, MDYN_CAN_FLAG_FD, 8u);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_BAD_FRAME);
    f = frame(0x10u, MDYN_CAN_FLAG_FD | MDYN_CAN_FLAG_BRS, 12u);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_BAD_FRAME);
    f = frame(0x10u, MDYN_CAN_FLAG_BRS, 8u);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_BAD_FRAME);
    f = frame(MDYN_CAN_ERR_BUSOFF, MDYN_CAN_FLAG_ERR, 8u);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_BAD_FRAME);
    f = frame(0x10u, 0x80u, 1u);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_BAD_FRAME);
    f = frame(0x10u, 0u, 9u);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_BAD_FRAME);
    f = frame(0x10u, MDYN_CAN_FLAG_RTR, 9u);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_BAD_FRAME);
    f = frame(0x800u, 0u, 1u);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_BAD_FRAME);
    f = frame(0x20000000u, MDYN_CAN_FLAG_EXT, 1u);
    assert_int_equal(mdyn_bxcan_send(&dev, &f), MDYN_ERR_CAN_BAD_FRAME);
    assert_int_equal(mdyn_bxcan_send(&dev, NULL), MDYN_ERR_NULL);
    assert_int_equal(mdyn_bxcan_send(NULL, &f), MDYN_ERR_NULL);
    hw_step();
    assert_int_equal(hw.n_sent, 0);
    /* Bus-off: refused, nothing queued. */
    hw.esr = ESR_BOFF | (255u << 16);
    hw_step();
    f = frame(0x10u, 0u, 1u);
    assert_int_equal(send_step(&f), MDYN_ERR_CAN_BUS_OFF);
    assert_int_equal(hw.n_sent, 0);
    mdyn_bxcan_get_stats(&dev, &st);
    assert_int_equal(st.tx_bus_off, 1u);
    assert_int_equal(st.tx_frames, 0u);
    /* Limits that are valid. */
    hw.esr = 0u;
    hw_step();
    f = frame(MDYN_CAN_STD_ID_MAX, 0u, 0u);
    assert_int_equal(send_step(&f), MDYN_OK);
    assert_int_equal(hw.sent[0].ir, (0x7FFu << 21) | IR_TXRQ);
    assert_int_equal(hw.sent[0].dtr, 0u);
}

/* ---------------------------------------------------------- receive -- */

static void test_receive_decode(void **state)
{
    mdyn_can_frame f;
    mdyn_bxcan_stats st;
    hw_frame h;
    uint64_t t_first;
    uint32_t i;
    (void)state;
    rig_start();
    /* Standard, 3 bytes. */
    hw_arrive(hw_std(0x181u, 3u, 0xFFCCBBAAu, 0xFFFFFFFFu));
    /* Extended, 8 bytes. */
    h.ir = (0x1ABCDEF0u << 3) | IR_IDE;
    h.dtr = 8u;
    h.dlr = 0x03020100u;
    h.dhr = 0x07060504u;
    hw_arrive(h);
    /* Standard remote frame with DLC 5; then DLC 12 (reads as 8). */
    h = hw_std(0x601u, 5u, 0xFFFFFFFFu, 0xFFFFFFFFu);
    h.ir |= IR_RTR;
    hw_arrive(h);
    assert_int_equal(regs.rf0r, 3u | RF0R_FULL0);
    hw_irq();
    /* Each interrupt run moves what the FIFO shows (in RAM, FMP0 reads 0
     * after the release until the next step) and is run again while FMP0
     * stays above 0, as the NVIC would. */
    assert_int_equal(hw.releases, 3u);
    assert_int_equal(hw.fifo_n, 0u);
    assert_int_equal(regs.rf0r & RF0R_FMP0, 0u);
    assert_int_equal(mdyn_bxcan_rx_pending(&dev), 3u);
    hw_arrive(hw_std(0x7FFu, 12u, 0x44332211u, 0x88776655u));
    hw_irq();
    assert_int_equal(mdyn_bxcan_rx_pending(&dev), 4u);

    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.id, 0x181u);
    assert_int_equal(f.flags, 0u);
    assert_int_equal(f.len, 3u);
    assert_int_equal(f.data[0], 0xAAu);
    assert_int_equal(f.data[1], 0xBBu);
    assert_int_equal(f.data[2], 0xCCu);
    for (i = 3u; i < MDYN_CAN_MAX_DLEN; ++i) {
        assert_int_equal(f.data[i], 0u);
    }
    assert_true(f.timestamp_us > 1000u);
    t_first = f.timestamp_us;
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.id, 0x1ABCDEF0u);
    assert_int_equal(f.flags, MDYN_CAN_FLAG_EXT);
    assert_int_equal(f.len, 8u);
    for (i = 0u; i < 8u; ++i) {
        assert_int_equal(f.data[i], i);
    }
    assert_true(f.timestamp_us > t_first); /* stamped per frame in the ISR */
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.id, 0x601u);
    assert_int_equal(f.flags, MDYN_CAN_FLAG_RTR);
    assert_int_equal(f.len, 5u);
    for (i = 0u; i < 8u; ++i) {
        assert_int_equal(f.data[i], 0u);
    }
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.id, 0x7FFu);
    assert_int_equal(f.len, 8u);
    assert_int_equal(f.data[7], 0x88u);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 0);
    assert_int_equal(mdyn_bxcan_receive(&dev, NULL, 0u), MDYN_ERR_NULL);
    assert_int_equal(mdyn_bxcan_receive(NULL, &f, 0u), MDYN_ERR_NULL);
    mdyn_bxcan_get_stats(&dev, &st);
    assert_int_equal(st.rx_frames, 4u);
    assert_int_equal(st.rx_delivered, 4u);
    assert_int_equal(st.rx_error_frames, 0u);
    assert_int_equal(st.rx_fifo_overruns, 0u);
    assert_int_equal(st.rx_ring_overflows, 0u);
}

static void test_receive_timeout(void **state)
{
    mdyn_can_frame f;
    uint64_t t0;
    unsigned long calls;
    (void)state;
    rig_start();
    /* Poll: one look, no waiting. */
    calls = hw.clock_calls;
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 0);
    assert_true(hw.clock_calls - calls <= 1u);
    /* 500 us on a clock of 10 us steps. */
    hw.step_us = 10;
    t0 = hw.now;
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 500u), 0);
    assert_true(hw.now - t0 >= 500u);
    assert_true(hw.now - t0 <= 520u);
    /* A frame that arrives 200 us into the wait: the interrupt (run from
     * the clock, preempting receive) puts it into the ring, receive returns
     * it with the arrival stamp. */
    hw.irq_in_clock = 1;
    hw.arrival[0] = hw_std(0x0AAu, 1u, 0x5Au, 0u);
    hw.arrive_at[0] = hw.now + 200u;
    hw.n_arrivals = 1;
    t0 = hw.now;
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 1000u), 1);
    assert_int_equal(f.id, 0x0AAu);
    assert_int_equal(f.data[0], 0x5Au);
    assert_true(f.timestamp_us >= t0 + 200u);
    assert_true(f.timestamp_us <= t0 + 220u);
    assert_true(hw.now - t0 < 300u);
    /* A frozen clock: the poll bound (spin_limit) ends the wait. */
    hw.frozen = 1;
    calls = hw.clock_calls;
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 1000u), 0);
    assert_true(hw.clock_calls - calls <= 100001u);
}

static void test_ring_overflow(void **state)
{
    mdyn_can_frame f;
    mdyn_bxcan_stats st;
    uint32_t i;
    (void)state;
    rig_start();
    /* 20 frames, nobody receiving: 16 fit, 4 are counted and dropped. */
    for (i = 0u; i < 20u; ++i) {
        hw_arrive(hw_std(0x100u + i, 1u, i, 0u));
        hw_irq();
    }
    assert_int_equal(mdyn_bxcan_rx_pending(&dev), (uint32_t)MDYN_BXCAN_RING_SIZE);
    mdyn_bxcan_get_stats(&dev, &st);
    assert_int_equal(st.rx_frames, 16u);
    assert_int_equal(st.rx_ring_overflows, 4u);
    assert_int_equal(hw.releases, 20u); /* the dropped ones were released too */
    /* First the loss report, then the 16 frames in order. */
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.flags, MDYN_CAN_FLAG_ERR);
    assert_int_equal(f.id, MDYN_CAN_ERR_CRTL | MDYN_BXCAN_ERR_CNT);
    assert_int_equal(f.len, 8u);
    assert_int_equal(f.data[1], MDYN_CAN_ERR_CRTL_RX_OVERFLOW);
    for (i = 0u; i < 16u; ++i) {
        assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
        assert_int_equal(f.flags, 0u);
        assert_int_equal(f.id, 0x100u + i);
    }
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 0);
    /* Space again; a later loss gets a report of its own. */
    for (i = 0u; i < 17u; ++i) {
        hw_arrive(hw_std(0x200u + i, 0u, 0u, 0u));
        hw_irq();
    }
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.flags, MDYN_CAN_FLAG_ERR);
    assert_int_equal(f.data[1], MDYN_CAN_ERR_CRTL_RX_OVERFLOW);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.id, 0x200u);
    mdyn_bxcan_get_stats(&dev, &st);
    assert_int_equal(st.rx_ring_overflows, 5u);
    assert_int_equal(st.rx_error_frames, 2u);
}

static void test_fifo_overrun(void **state)
{
    mdyn_can_frame f;
    mdyn_bxcan_stats st;
    (void)state;
    rig_start();
    /* Four frames while the interrupt is held off: the fourth overwrites the
     * third (RFLM = 0) and sets FOVR0. */
    hw_arrive(hw_std(0x1u, 0u, 0u, 0u));
    hw_arrive(hw_std(0x2u, 0u, 0u, 0u));
    hw_arrive(hw_std(0x3u, 0u, 0u, 0u));
    hw_arrive(hw_std(0x4u, 0u, 0u, 0u));
    assert_int_equal(regs.rf0r, 3u | RF0R_FULL0 | RF0R_FOVR0);
    hw_irq();
    assert_int_equal(hw.fovr, 0); /* cleared by the ISR's rc_w1 write */
    assert_int_equal(hw.fifo_n, 0u);
    mdyn_bxcan_get_stats(&dev, &st);
    assert_int_equal(st.rx_fifo_overruns, 1u);
    assert_int_equal(st.rx_frames, 3u);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.flags, MDYN_CAN_FLAG_ERR);
    assert_int_equal(f.id & MDYN_CAN_ERR_CRTL, MDYN_CAN_ERR_CRTL);
    assert_int_equal(f.data[1], MDYN_CAN_ERR_CRTL_RX_OVERFLOW);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.id, 0x1u);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.id, 0x2u);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.id, 0x4u);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 0);
}

static void expect_error_frame(uint32_t cls, uint8_t status, uint8_t tec, uint8_t rec)
{
    mdyn_can_frame f;
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.flags, MDYN_CAN_FLAG_ERR);
    assert_int_equal(f.id, cls | MDYN_BXCAN_ERR_CNT);
    assert_int_equal(f.len, 8u);
    assert_int_equal(f.data[1], status);
    assert_int_equal(f.data[6], tec);
    assert_int_equal(f.data[7], rec);
    assert_true(f.timestamp_us != 0u);
}

static void test_error_states(void **state)
{
    mdyn_can_frame f;
    mdyn_bxcan_stats st;
    (void)state;
    rig_start();
    /* Error warning from the transmit side (TEC 100). */
    hw.esr = ESR_EWGF | (100u << 16);
    hw_step();
    expect_error_frame(MDYN_CAN_ERR_CRTL, MDYN_CAN_ERR_CRTL_TX_WARNING, 100u, 0u);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 0); /* reported once */
    /* Error passive from the receive side (REC 130). */
    hw.esr = ESR_EWGF | ESR_EPVF | (100u << 16) | (130u << 24);
    hw_step();
    expect_error_frame(MDYN_CAN_ERR_CRTL, MDYN_CAN_ERR_CRTL_RX_PASSIVE, 100u, 130u);
    /* Bus-off, with a frame and a loss pending: the state comes first, then
     * the loss, then the frame. */
    hw.esr = ESR_BOFF | ESR_EPVF | ESR_EWGF | (248u << 16);
    hw_step();
    hw_arrive(hw_std(0x55u, 0u, 0u, 0u));
    hw_arrive(hw_std(0x56u, 0u, 0u, 0u));
    hw_arrive(hw_std(0x57u, 0u, 0u, 0u));
    hw_arrive(hw_std(0x58u, 0u, 0u, 0u));
    hw_irq();
    expect_error_frame(MDYN_CAN_ERR_BUSOFF, 0u, 248u, 0u);
    expect_error_frame(MDYN_CAN_ERR_CRTL, MDYN_CAN_ERR_CRTL_RX_OVERFLOW, 248u, 0u);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.id, 0x55u);
    /* Recovery (ABOM) straight to error active: restarted + active. */
    hw.esr = 0u;
    hw_step();
    expect_error_frame(MDYN_CAN_ERR_CRTL | MDYN_CAN_ERR_RESTARTED, MDYN_CAN_ERR_CRTL_ACTIVE, 0u, 0u);
    /* Back down from warning to active. */
    hw.esr = ESR_EWGF | (96u << 24);
    hw_step();
    expect_error_frame(MDYN_CAN_ERR_CRTL, MDYN_CAN_ERR_CRTL_RX_WARNING, 0u, 96u);
    hw.esr = 0u;
    hw_step();
    expect_error_frame(MDYN_CAN_ERR_CRTL, MDYN_CAN_ERR_CRTL_ACTIVE, 0u, 0u);
    mdyn_bxcan_get_stats(&dev, &st);
    assert_int_equal(st.bus_off, 1u);
    assert_int_equal(st.error_passive, 1u);
    assert_int_equal(st.error_warning, 2u);
    assert_int_equal(st.rx_error_frames, 7u);
}

static void test_polled_mode(void **state)
{
    mdyn_bxcan_config cfg;
    mdyn_can_frame f;
    (void)state;
    hw_reset();
    cfg = rig_config();
    cfg.rx_irq = 0;
    assert_int_equal(mdyn_bxcan_init(&dev, &cfg), MDYN_OK);
    assert_int_equal(regs.ier, 0u);
    hw_arrive(hw_std(0x321u, 2u, 0xBEEFu, 0u));
    hw_arrive(hw_std(0x322u, 0u, 0u, 0u));
    assert_false(hw_irq_pending());
    /* receive() drains FIFO 0 itself. */
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 1);
    assert_int_equal(f.id, 0x321u);
    assert_int_equal(f.data[0], 0xEFu);
    assert_int_equal(f.data[1], 0xBEu);
    /* In RAM the second frame shows after the next step; a wait gives it. */
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 10u), 1);
    assert_int_equal(f.id, 0x322u);
    assert_int_equal(mdyn_bxcan_receive(&dev, &f, 0u), 0);
}

/* The interrupt preempting receive() at its clock calls, against a
 * consumer that polls with short timeouts: every frame once, in order. */
static void test_concurrent_stream(void **state)
{
    mdyn_can_frame f;
    mdyn_bxcan_stats st;
    uint32_t expect = 0u;
    uint32_t rounds = 0u;
    int k;
    (void)state;
    rig_start();
    hw.irq_in_clock = 1;
    hw.step_us = 3;
    for (k = 0; k < HW_ARRIVALS; ++k) {
        hw.arrival[k] = hw_std((uint32_t)k, 1u, (uint32_t)k, 0u);
        /* bursts of three (the FIFO's depth) within one clock step, 97 us
         * apart: the interrupt, run at the next clock call, takes them all */
        hw.arrive_at[k] = hw.now + 50u + (uint64_t)(k / 3) * 97u + (uint64_t)(k % 3);
    }
    hw.n_arrivals = HW_ARRIVALS;
    while ((expect < (uint32_t)HW_ARRIVALS) && (rounds < 100000u)) {
        const int got = mdyn_bxcan_receive(&dev, &f, (rounds % 3u) * 7u);
        if (got == 1) {
            assert_int_equal(f.flags, 0u);
            assert_int_equal(f.id, expect);
            ++expect;
        } else {
            assert_int_equal(got, 0);
        }
        ++rounds;
    }
    assert_int_equal(expect, (uint32_t)HW_ARRIVALS);
    mdyn_bxcan_get_stats(&dev, &st);
    assert_int_equal(st.rx_frames, (uint32_t)HW_ARRIVALS);
    assert_int_equal(st.rx_fifo_overruns, 0u);
    assert_int_equal(st.rx_ring_overflows, 0u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_timing),          cmocka_unit_test(test_init_registers),
        cmocka_unit_test(test_init_list_filters), cmocka_unit_test(test_init_bad_config),
        cmocka_unit_test(test_init_timeouts),   cmocka_unit_test(test_sleep_wakeup),
        cmocka_unit_test(test_send_mailboxes),  cmocka_unit_test(test_send_retry),
        cmocka_unit_test(test_send_bad_frames), cmocka_unit_test(test_receive_decode),
        cmocka_unit_test(test_receive_timeout), cmocka_unit_test(test_ring_overflow),
        cmocka_unit_test(test_fifo_overrun),    cmocka_unit_test(test_error_states),
        cmocka_unit_test(test_polled_mode),     cmocka_unit_test(test_concurrent_stream),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
