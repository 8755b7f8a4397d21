/*
 * bxcan.c - the STM32 bxCAN transport (mdyn_bxcan.h).
 *
 * Written from the register descriptions of RM0008 (STM32F1) and RM0090
 * (STM32F4), chapter "Controller area network (bxCAN)". Not yet run on
 * silicon; tested against a RAM register model (tests/unit/test_bxcan.c).
 *
 * Register access rules this file keeps:
 * - rc_w1 flags (TSR RQCPx, RF0R FULL0 / FOVR0) are cleared by writing 1 to
 *   them alone: never by a read-modify-write, which would clear every flag
 *   that happened to be set;
 * - RF0R RFOM0 is written alone (the other bits written 0 have no effect);
 * - the mailbox identifier register TIxR is written last, with TXRQ, after
 *   DLC and data;
 * - BTR and the MCR options are written in initialisation mode only, the
 *   filter banks with FMR FINIT set and the banks inactive (FA1R).
 */
#include <stddef.h>
#include <stdint.h>

#include "mdyn/mdyn_bxcan.h"

/* ---------------------------------------------------- register facts -- */

#define MCR_INRQ 0x00000001U
#define MCR_SLEEP 0x00000002U
#define MCR_TXFP 0x00000004U
#define MCR_NART 0x00000010U
#define MCR_ABOM 0x00000040U
#define MCR_DBF 0x00010000U /* debug freeze: kept as the reset value sets it */

#define MSR_INAK 0x00000001U
#define MSR_SLAK 0x00000002U

/* TSR: per mailbox k, the RQCPk / TXOKk byte at bit 8k; TMEk at bit 26 + k. */
#define TSR_RQCP0 0x00000001U
#define TSR_TXOK0 0x00000002U
#define TSR_RQCP_ALL 0x00010101U
#define TSR_TME0 0x04000000U

#define RF0R_FMP0 0x00000003U
#define RF0R_FULL0 0x00000008U
#define RF0R_FOVR0 0x00000010U
#define RF0R_RFOM0 0x00000020U

#define IER_FMPIE0 0x00000002U
#define IER_FOVIE0 0x00000008U

#define ESR_EWGF 0x00000001U
#define ESR_EPVF 0x00000002U
#define ESR_BOFF 0x00000004U

#define BTR_TS1_SHIFT 16U
#define BTR_TS2_SHIFT 20U
#define BTR_SJW_SHIFT 24U
#define BTR_LBKM 0x40000000U
#define BTR_SILM 0x80000000U

/* TIxR / RIxR. */
#define IR_TXRQ 0x00000001U
#define IR_RTR 0x00000002U
#define IR_IDE 0x00000004U
#define IR_EXID_SHIFT 3U
#define IR_STID_SHIFT 21U

#define FMR_FINIT 0x00000001U
/* A standard ID in a 16-bit filter: STID[10:0] in bits 15:5, RTR bit 4,
 * IDE bit 3 (both 0: a standard data frame). */
#define FILTER16_STID_SHIFT 5U

#define RING_MASK ((uint32_t)MDYN_BXCAN_RING_SIZE - 1U)

/* Error states, ordered: the level of ESR's flags. */
#define LEVEL_ACTIVE 0U
#define LEVEL_WARNING 1U
#define LEVEL_PASSIVE 2U
#define LEVEL_BUS_OFF 3U

/* The register block's layout against the manuals' offsets. */
#define BX_CHECK(name, cond) typedef char bx_check_##name[(cond) ? 1 : -1]
BX_CHECK(mcr, offsetof(mdyn_bxcan_regs, mcr) == 0x000U);
BX_CHECK(tsr, offsetof(mdyn_bxcan_regs, tsr) == 0x008U);
BX_CHECK(rf0r, offsetof(mdyn_bxcan_regs, rf0r) == 0x00CU);
BX_CHECK(ier, offsetof(mdyn_bxcan_regs, ier) == 0x014U);
BX_CHECK(esr, offsetof(mdyn_bxcan_regs, esr) == 0x018U);
BX_CHECK(btr, offsetof(mdyn_bxcan_regs, btr) == 0x01CU);
BX_CHECK(tx0, offsetof(mdyn_bxcan_regs, tx) == 0x180U);
BX_CHECK(tx2, offsetof(mdyn_bxcan_regs, tx) + 2U * sizeof(mdyn_bxcan_mailbox) == 0x1A0U);
BX_CHECK(rx0, offsetof(mdyn_bxcan_regs, rx) == 0x1B0U);
BX_CHECK(fmr, offsetof(mdyn_bxcan_regs, fmr) == 0x200U);
BX_CHECK(fm1r, offsetof(mdyn_bxcan_regs, fm1r) == 0x204U);
BX_CHECK(fs1r, offsetof(mdyn_bxcan_regs, fs1r) == 0x20CU);
BX_CHECK(ffa1r, offsetof(mdyn_bxcan_regs, ffa1r) == 0x214U);
BX_CHECK(fa1r, offsetof(mdyn_bxcan_regs, fa1r) == 0x21CU);
BX_CHECK(filter0, offsetof(mdyn_bxcan_regs, filter) == 0x240U);
BX_CHECK(size, sizeof(mdyn_bxcan_regs) == 0x320U);

/* ------------------------------------------------------------ helpers -- */

static uint64_t clock_now(const mdyn_bxcan *dev)
{
    return dev->clock(dev->clock_user);
}

/* Polls MSR until (MSR & mask) == want, at most init_timeout_us on the
 * clock and spin_limit polls. */
static int wait_msr(const mdyn_bxcan *dev, uint32_t mask, uint32_t want)
{
    const uint64_t t0 = clock_now(dev);
    uint32_t n;
    int rc = MDYN_ERR_CAN_TIMEOUT;
    for (n = 0U; (n < dev->spin_limit) && (rc != MDYN_OK); ++n) {
        if ((dev->regs->msr & mask) == want) {
            rc = MDYN_OK;
        } else if ((clock_now(dev) - t0) >= (uint64_t)dev->init_timeout_us) {
            break;
        } else {
            /* poll again */
        }
    }
    if ((rc != MDYN_OK) && ((dev->regs->msr & mask) == want)) {
        rc = MDYN_OK; /* acknowledged during the last clock read */
    }
    return rc;
}

static void clear_frame(mdyn_can_frame *f)
{
    uint32_t i;
    f->id = 0U;
    f->len = 0U;
    f->flags = 0U;
    f->timestamp_us = 0U;
    for (i = 0U; i < MDYN_CAN_MAX_DLEN; ++i) {
        f->data[i] = 0U;
    }
}

static int timing_valid(const mdyn_bxcan_timing *t)
{
    return (t != NULL) && (t->prescaler >= 1U) && (t->prescaler <= 1024U) && (t->ts1 >= 1U) &&
           (t->ts1 <= 16U) && (t->ts2 >= 1U) && (t->ts2 <= 8U) && (t->sjw >= 1U) && (t->sjw <= 4U) &&
           (t->sjw <= t->ts1) && (t->sjw <= t->ts2);
}

/* ----------------------------------------------------- configuration -- */

void mdyn_bxcan_config_init(mdyn_bxcan_config *cfg, uintptr_t base, mdyn_bxcan_clock_fn clock,
                            void *clock_user)
{
    if (cfg == NULL) {
        return;
    }
    cfg->base = base;
    cfg->filter_base = 0U;
    cfg->timing.prescaler = 0U;
    cfg->timing.ts1 = 0U;
    cfg->timing.ts2 = 0U;
    cfg->timing.sjw = 0U;
    cfg->loopback = 0;
    cfg->silent = 0;
    cfg->auto_bus_off = 1;
    cfg->no_retransmit = 0;
    cfg->tx_fifo_order = 1;
    cfg->rx_irq = 1;
    cfg->std_ids = NULL;
    cfg->n_std_ids = 0U;
    cfg->filter_bank_first = 0U;
    cfg->filter_banks = 14U;
    cfg->init_timeout_us = 10000U;
    cfg->tx_wait_us = 0U;
    cfg->spin_limit = 100000U;
    cfg->clock = clock;
    cfg->clock_user = clock_user;
}

uint32_t mdyn_bxcan_timing_bitrate(uint32_t pclk_hz, const mdyn_bxcan_timing *t)
{
    uint32_t r = 0U;
    if (timing_valid(t) != 0) {
        r = pclk_hz / (t->prescaler * (1U + t->ts1 + t->ts2));
    }
    return r;
}

uint32_t mdyn_bxcan_timing_sample_permille(const mdyn_bxcan_timing *t)
{
    uint32_t r = 0U;
    if (timing_valid(t) != 0) {
        r = ((1U + t->ts1) * 1000U) / (1U + t->ts1 + t->ts2);
    }
    return r;
}

static int check_config(const mdyn_bxcan_config *cfg)
{
    size_t i;
    if ((cfg == NULL) || (cfg->clock == NULL) || ((cfg->std_ids == NULL) && (cfg->n_std_ids > 0U))) {
        return MDYN_ERR_NULL;
    }
    if ((cfg->base == 0U) || (timing_valid(&cfg->timing) == 0) || (cfg->spin_limit == 0U) ||
        (cfg->filter_banks == 0U) || (cfg->filter_bank_first >= MDYN_BXCAN_MAX_FILTER_BANKS) ||
        (cfg->filter_banks > (MDYN_BXCAN_MAX_FILTER_BANKS - cfg->filter_bank_first)) ||
        (cfg->n_std_ids > ((size_t)cfg->filter_banks * 4U))) {
        return MDYN_ERR_CAN_BAD_CONFIG;
    }
    for (i = 0U; i < cfg->n_std_ids; ++i) {
        if ((uint32_t)cfg->std_ids[i] > MDYN_CAN_STD_ID_MAX) {
            return MDYN_ERR_CAN_BAD_CONFIG;
        }
    }
    return MDYN_OK;
}

/* Programs this device's banks: FIFO 0, accept all or the ID list. */
static void setup_filters(const mdyn_bxcan *dev, const mdyn_bxcan_config *cfg)
{
    mdyn_bxcan_regs *const f = dev->fregs;
    const uint32_t first = cfg->filter_bank_first;
    const uint32_t range = ((1U << cfg->filter_banks) - 1U) << first;
    uint32_t used = 0U;
    f->fmr = f->fmr | FMR_FINIT; /* RMW: keeps CAN2SB (F105/F107, F4) */
    f->fa1r = f->fa1r & ~range;
    if (cfg->n_std_ids == 0U) {
        /* One 32-bit bank in mask mode with mask 0: no bit must match. */
        used = 1U << first;
        f->fm1r = f->fm1r & ~used;
        f->fs1r = f->fs1r | used;
        f->filter[first].fr1 = 0U;
        f->filter[first].fr2 = 0U;
    } else {
        /* 16-bit list mode: four identifiers per bank, FR1[15:0], FR1[31:16],
         * FR2[15:0], FR2[31:16]; a bank's unused places repeat the last ID. */
        const uint32_t n = (uint32_t)cfg->n_std_ids;
        const uint32_t banks = (n + 3U) / 4U;
        uint32_t b;
        for (b = 0U; b < banks; ++b) {
            uint32_t v[4];
            uint32_t k;
            for (k = 0U; k < 4U; ++k) {
                uint32_t idx = (b * 4U) + k;
                if (idx >= n) {
                    idx = n - 1U;
                }
                v[k] = (uint32_t)cfg->std_ids[idx] << FILTER16_STID_SHIFT;
            }
            f->filter[first + b].fr1 = v[0] | (v[1] << 16U);
            f->filter[first + b].fr2 = v[2] | (v[3] << 16U);
            used |= 1U << (first + b);
        }
        f->fm1r = f->fm1r | used;
        f->fs1r = f->fs1r & ~used;
    }
    f->ffa1r = f->ffa1r & ~used; /* FIFO 0 */
    f->fa1r = f->fa1r | used;
    f->fmr = f->fmr & ~FMR_FINIT;
}

int mdyn_bxcan_init(mdyn_bxcan *dev, const mdyn_bxcan_config *cfg)
{
    mdyn_bxcan_regs *r;
    uint32_t mcr;
    uint32_t k;
    int rc;
    const mdyn_bxcan_stats zero = {0U, 0U, 0U, 0U, 0U, 0U, 0U, 0U, 0U, 0U, 0U, 0U, 0U};
    if (dev == NULL) {
        return MDYN_ERR_NULL;
    }
    dev->ready = 0;
    rc = check_config(cfg);
    if (rc != MDYN_OK) {
        return rc;
    }
    /* The register block is memory-mapped at a fixed address: the one
     * integer-to-pointer conversion a register-level driver needs. */
    r = (mdyn_bxcan_regs *)cfg->base; /* NOLINT(performance-no-int-to-ptr) */
    dev->regs = r;
    dev->fregs = (cfg->filter_base != 0U) ? (mdyn_bxcan_regs *)cfg->filter_base /* NOLINT(performance-no-int-to-ptr) */
                                          : r;
    dev->clock = cfg->clock;
    dev->clock_user = cfg->clock_user;
    dev->init_timeout_us = cfg->init_timeout_us;
    dev->tx_wait_us = cfg->tx_wait_us;
    dev->spin_limit = cfg->spin_limit;
    dev->rx_irq = (cfg->rx_irq != 0) ? 1 : 0;
    dev->head = 0U;
    dev->tail = 0U;
    dev->rx_frames = 0U;
    dev->rx_fifo_overruns = 0U;
    dev->rx_ring_overflows = 0U;
    dev->lost_reported = 0U;
    dev->err_level = LEVEL_ACTIVE;
    dev->stats = zero;
    dev->transport.ctx = dev;
    dev->transport.send = mdyn_bxcan_send;
    dev->transport.receive = mdyn_bxcan_receive;
    dev->transport.now_us = mdyn_bxcan_now_us;

    /* Sleep (the reset state) or normal -> initialisation mode. */
    r->ier = 0U;
    r->mcr = (r->mcr & MCR_DBF) | MCR_INRQ;
    rc = wait_msr(dev, MSR_INAK | MSR_SLAK, MSR_INAK);
    if (rc != MDYN_OK) {
        return rc;
    }
    r->btr = (cfg->timing.prescaler - 1U) | ((cfg->timing.ts1 - 1U) << BTR_TS1_SHIFT) |
             ((cfg->timing.ts2 - 1U) << BTR_TS2_SHIFT) | ((cfg->timing.sjw - 1U) << BTR_SJW_SHIFT) |
             ((cfg->loopback != 0) ? BTR_LBKM : 0U) | ((cfg->silent != 0) ? BTR_SILM : 0U);
    mcr = (r->mcr & MCR_DBF) | MCR_INRQ | ((cfg->auto_bus_off != 0) ? MCR_ABOM : 0U) |
          ((cfg->no_retransmit != 0) ? MCR_NART : 0U) | ((cfg->tx_fifo_order != 0) ? MCR_TXFP : 0U);
    r->mcr = mcr;
    setup_filters(dev, cfg);
    /* Frames left from before (a re-init), and their overrun flag. */
    for (k = 0U; (k < 3U) && ((r->rf0r & RF0R_FMP0) != 0U); ++k) {
        r->rf0r = RF0R_RFOM0;
    }
    r->rf0r = RF0R_FOVR0 | RF0R_FULL0;
    r->ier = (dev->rx_irq != 0) ? (IER_FMPIE0 | IER_FOVIE0) : 0U;
    /* Normal mode: INAK clears after 11 recessive bits on CAN_RX. */
    r->mcr = mcr & ~MCR_INRQ;
    rc = wait_msr(dev, MSR_INAK | MSR_SLAK, 0U);
    if (rc == MDYN_OK) {
        dev->ready = 1;
    } else {
        /* Stay off the bus with the interrupt disabled: joining later, with
         * FMPIE0 set and an ISR that ignores a device that is not ready,
         * would leave the interrupt pending for ever. */
        r->ier = 0U;
        r->mcr = mcr;
    }
    return rc;
}

const mdyn_can_transport *mdyn_bxcan_transport(mdyn_bxcan *dev)
{
    return (dev != NULL) ? &dev->transport : NULL;
}

uint64_t mdyn_bxcan_now_us(void *ctx)
{
    const mdyn_bxcan *dev = (const mdyn_bxcan *)ctx;
    return ((dev != NULL) && (dev->clock != NULL)) ? clock_now(dev) : 0U;
}

/* ------------------------------------------------------ receive ring -- */

/*
 * The ring without a lock, producer (the interrupt) and consumer
 * (receive()) on one core:
 * - head and tail are free-running 32-bit counters; head - tail (modulo
 *   2^32) is the fill level, never above the size. An aligned 32-bit load
 *   or store is a single access on Cortex-M, so each side reads the other's
 *   index whole, never torn, and each index has one writer.
 * - Producer: it writes the slot, then stores head + 1. The slot fields and
 *   head are all volatile, so the compiler emits the accesses in program
 *   order (C99 5.1.2.3: volatile accesses are not reordered with each
 *   other); and a core observes its own memory accesses in program order,
 *   so when the consumer, resumed after the interrupt, sees the new head,
 *   the slot is complete.
 * - Consumer: it loads head, then the slot, then stores tail + 1; the slot
 *   is released only after it has been read. If the interrupt preempts the
 *   consumer anywhere in between, it sees the old tail and leaves that slot
 *   alone (it counts an overflow instead of overwriting).
 * - The interrupt runs to completion: it is never preempted by the
 *   consumer, so its read of tail is stable for its whole run.
 * This holds for one core. With the consumer on another core, or the ring
 * filled by DMA, a barrier (DMB) is needed between the slot and the index
 * stores and loads; volatile alone orders the compiler, not the hardware.
 */

/* The producer: drains FIFO 0 into the ring (see mdyn_bxcan_rx_isr). */
static void drain_fifo0(mdyn_bxcan *dev)
{
    mdyn_bxcan_regs *const r = dev->regs;
    uint32_t rf = r->rf0r;
    uint32_t k;
    if ((rf & RF0R_FOVR0) != 0U) {
        r->rf0r = RF0R_FOVR0 | RF0R_FULL0; /* rc_w1: clears these two only */
        dev->rx_fifo_overruns = dev->rx_fifo_overruns + 1U;
    }
    for (k = 0U; (k < 3U) && ((rf & RF0R_FMP0) != 0U) && ((rf & RF0R_RFOM0) == 0U); ++k) {
        const uint64_t t = clock_now(dev);
        const uint32_t head = dev->head;
        const uint32_t tail = dev->tail;
        if ((head - tail) < (uint32_t)MDYN_BXCAN_RING_SIZE) {
            mdyn_bxcan_rx_slot *const s = &dev->ring[head & RING_MASK];
            s->rir = r->rx[0].ir;
            s->rdtr = r->rx[0].dtr;
            s->rdlr = r->rx[0].dlr;
            s->rdhr = r->rx[0].dhr;
            s->t_us = t;
            dev->head = head + 1U; /* publishes the slot: after its stores */
            dev->rx_frames = dev->rx_frames + 1U;
        } else {
            dev->rx_ring_overflows = dev->rx_ring_overflows + 1U;
        }
        r->rf0r = RF0R_RFOM0; /* release the output mailbox */
        rf = r->rf0r;         /* RFOM0 reads 1 until the release is done */
    }
}

void mdyn_bxcan_rx_isr(mdyn_bxcan *dev)
{
    if ((dev != NULL) && (dev->ready != 0)) {
        drain_fifo0(dev);
    }
}

uint32_t mdyn_bxcan_rx_pending(const mdyn_bxcan *dev)
{
    return (dev != NULL) ? (dev->head - dev->tail) : 0U;
}

/* The consumer: takes the oldest slot and decodes it. 1 = a frame. */
static int pop_frame(mdyn_bxcan *dev, mdyn_can_frame *f)
{
    const uint32_t tail = dev->tail;
    uint32_t rir;
    uint32_t rdtr;
    uint32_t rdlr;
    uint32_t rdhr;
    uint64_t t;
    uint32_t len;
    uint32_t i;
    if (dev->head == tail) {
        return 0;
    }
    {
        const mdyn_bxcan_rx_slot *const s = &dev->ring[tail & RING_MASK];
        rir = s->rir;
        rdtr = s->rdtr;
        rdlr = s->rdlr;
        rdhr = s->rdhr;
        t = s->t_us;
    }
    dev->tail = tail + 1U; /* frees the slot: after its loads */
    clear_frame(f);
    if ((rir & IR_IDE) != 0U) {
        f->id = rir >> IR_EXID_SHIFT;
        f->flags = (uint8_t)MDYN_CAN_FLAG_EXT;
    } else {
        f->id = rir >> IR_STID_SHIFT;
    }
    len = rdtr & 0x0FU;
    if (len > MDYN_CAN_CLASSIC_DLEN) {
        len = MDYN_CAN_CLASSIC_DLEN; /* DLC 9..15: 8 bytes in classic CAN */
    }
    f->len = (uint8_t)len;
    if ((rir & IR_RTR) != 0U) {
        f->flags = (uint8_t)(f->flags | MDYN_CAN_FLAG_RTR);
    } else {
        for (i = 0U; i < len; ++i) {
            const uint32_t word = (i < 4U) ? rdlr : rdhr;
            f->data[i] = (uint8_t)((word >> ((i & 3U) * 8U)) & 0xFFU);
        }
    }
    f->timestamp_us = t;
    ++dev->stats.rx_delivered;
    return 1;
}

/* ------------------------------------------------------------ errors -- */

static uint32_t esr_level(uint32_t esr)
{
    uint32_t level = LEVEL_ACTIVE;
    if ((esr & ESR_BOFF) != 0U) {
        level = LEVEL_BUS_OFF;
    } else if ((esr & ESR_EPVF) != 0U) {
        level = LEVEL_PASSIVE;
    } else if ((esr & ESR_EWGF) != 0U) {
        level = LEVEL_WARNING;
    } else {
        /* error active */
    }
    return level;
}

/* An error frame with the counters of esr (class bits added by the caller). */
static void error_frame(const mdyn_bxcan *dev, mdyn_can_frame *f, uint32_t esr)
{
    clear_frame(f);
    f->id = MDYN_BXCAN_ERR_CNT;
    f->flags = (uint8_t)MDYN_CAN_FLAG_ERR;
    f->len = (uint8_t)MDYN_CAN_CLASSIC_DLEN;
    f->data[6] = (uint8_t)((esr >> 16U) & 0xFFU); /* TEC */
    f->data[7] = (uint8_t)((esr >> 24U) & 0xFFU); /* REC */
    f->timestamp_us = clock_now(dev);
}

/* A change of the error state since the last report: 1 = *f is its report. */
static int state_report(mdyn_bxcan *dev, mdyn_can_frame *f, uint32_t esr)
{
    const uint32_t level = esr_level(esr);
    const uint32_t before = dev->err_level;
    const uint32_t tec = (esr >> 16U) & 0xFFU;
    const uint32_t rec = (esr >> 24U) & 0xFFU;
    uint32_t status = 0U;
    if (level == before) {
        return 0;
    }
    error_frame(dev, f, esr);
    if (level == LEVEL_BUS_OFF) {
        f->id |= MDYN_CAN_ERR_BUSOFF;
        ++dev->stats.bus_off;
    } else {
        f->id |= MDYN_CAN_ERR_CRTL;
        if (before == LEVEL_BUS_OFF) {
            f->id |= MDYN_CAN_ERR_RESTARTED;
        }
        if (level == LEVEL_PASSIVE) {
            status = ((rec > 127U) ? MDYN_CAN_ERR_CRTL_RX_PASSIVE : 0U) |
                     ((tec > 127U) ? MDYN_CAN_ERR_CRTL_TX_PASSIVE : 0U);
            if (level > before) {
                ++dev->stats.error_passive;
            }
        } else if (level == LEVEL_WARNING) {
            status = ((rec >= 96U) ? MDYN_CAN_ERR_CRTL_RX_WARNING : 0U) |
                     ((tec >= 96U) ? MDYN_CAN_ERR_CRTL_TX_WARNING : 0U);
            if (level > before) {
                ++dev->stats.error_warning;
            }
        } else {
            status = MDYN_CAN_ERR_CRTL_ACTIVE;
        }
        f->data[1] = (uint8_t)status;
    }
    dev->err_level = level;
    ++dev->stats.rx_error_frames;
    return 1;
}

/* Frames lost since the last report: 1 = *f is the report. */
static int loss_report(mdyn_bxcan *dev, mdyn_can_frame *f, uint32_t esr)
{
    const uint32_t lost = dev->rx_fifo_overruns + dev->rx_ring_overflows;
    if (lost == dev->lost_reported) {
        return 0;
    }
    error_frame(dev, f, esr);
    f->id |= MDYN_CAN_ERR_CRTL;
    f->data[1] = (uint8_t)MDYN_CAN_ERR_CRTL_RX_OVERFLOW;
    dev->lost_reported = lost;
    ++dev->stats.rx_error_frames;
    return 1;
}

int mdyn_bxcan_receive(void *ctx, mdyn_can_frame *frame, uint32_t timeout_us)
{
    mdyn_bxcan *const dev = (mdyn_bxcan *)ctx;
    uint64_t t0;
    uint32_t n;
    int got = 0;
    if ((dev == NULL) || (frame == NULL)) {
        return MDYN_ERR_NULL;
    }
    if (dev->ready == 0) {
        return MDYN_ERR_CAN_IFACE_DOWN;
    }
    t0 = clock_now(dev);
    for (n = 0U; got == 0; ++n) {
        uint32_t esr;
        if (dev->rx_irq == 0) {
            drain_fifo0(dev);
        }
        esr = dev->regs->esr;
        got = state_report(dev, frame, esr);
        if (got == 0) {
            got = loss_report(dev, frame, esr);
        }
        if (got == 0) {
            got = pop_frame(dev, frame);
        }
        if ((got == 0) && ((timeout_us == 0U) || ((n + 1U) >= dev->spin_limit) ||
                           ((clock_now(dev) - t0) >= (uint64_t)timeout_us))) {
            break;
        }
    }
    return got;
}

/* -------------------------------------------------------------- send -- */

static int check_frame(const mdyn_can_frame *f)
{
    const uint32_t flags = (uint32_t)f->flags;
    const uint32_t id_max = ((flags & MDYN_CAN_FLAG_EXT) != 0U) ? MDYN_CAN_EXT_ID_MAX : MDYN_CAN_STD_ID_MAX;
    /* FD, BRS, ERR or unknown flags, a classic length, the ID's width. */
    const int ok = ((flags & ~(MDYN_CAN_FLAG_EXT | MDYN_CAN_FLAG_RTR)) == 0U) &&
                   ((uint32_t)f->len <= MDYN_CAN_CLASSIC_DLEN) && (f->id <= id_max);
    return (ok != 0) ? MDYN_OK : MDYN_ERR_CAN_BAD_FRAME;
}

/* Counts and clears the finished mailboxes of tsr (RQCPx, rc_w1). */
static void collect_tx(mdyn_bxcan *dev, uint32_t tsr)
{
    const uint32_t done = tsr & TSR_RQCP_ALL;
    uint32_t k;
    if (done == 0U) {
        return;
    }
    for (k = 0U; k < 3U; ++k) {
        if ((done & (TSR_RQCP0 << (8U * k))) != 0U) {
            if ((tsr & (TSR_TXOK0 << (8U * k))) != 0U) {
                ++dev->stats.tx_done;
            } else {
                ++dev->stats.tx_failed;
            }
        }
    }
    dev->regs->tsr = done; /* clears RQCPx with TXOKx, ALSTx, TERRx */
}

/* A checked frame as the mailbox registers take it. */
typedef struct tx_words {
    uint32_t tir; /* without TXRQ */
    uint32_t tdtr;
    uint32_t tdlr;
    uint32_t tdhr;
} tx_words;

static tx_words pack_frame(const mdyn_can_frame *frame)
{
    tx_words w;
    uint32_t i;
    w.tdtr = (uint32_t)frame->len;
    w.tdlr = 0U;
    w.tdhr = 0U;
    if (((uint32_t)frame->flags & MDYN_CAN_FLAG_EXT) != 0U) {
        w.tir = (frame->id << IR_EXID_SHIFT) | IR_IDE;
    } else {
        w.tir = frame->id << IR_STID_SHIFT;
    }
    if (((uint32_t)frame->flags & MDYN_CAN_FLAG_RTR) != 0U) {
        w.tir |= IR_RTR; /* no data; len is the requested DLC */
    } else {
        for (i = 0U; i < (uint32_t)frame->len; ++i) {
            const uint32_t b = (uint32_t)frame->data[i] << ((i & 3U) * 8U);
            if (i < 4U) {
                w.tdlr |= b;
            } else {
                w.tdhr |= b;
            }
        }
    }
    return w;
}

/* One look at TSR: collects finished mailboxes, then fills the lowest empty
 * one. 1 = queued. */
static int try_mailbox(mdyn_bxcan *dev, const tx_words *w)
{
    mdyn_bxcan_regs *const r = dev->regs;
    const uint32_t tsr = r->tsr;
    uint32_t k;
    collect_tx(dev, tsr);
    for (k = 0U; k < 3U; ++k) {
        if ((tsr & (TSR_TME0 << k)) != 0U) {
            r->tx[k].dtr = w->tdtr;
            r->tx[k].dlr = w->tdlr;
            r->tx[k].dhr = w->tdhr;
            r->tx[k].ir = w->tir | IR_TXRQ; /* last: requests the transmission */
            ++dev->stats.tx_frames;
            return 1;
        }
    }
    return 0;
}

int mdyn_bxcan_send(void *ctx, const mdyn_can_frame *frame)
{
    mdyn_bxcan *const dev = (mdyn_bxcan *)ctx;
    tx_words w;
    int rc;
    if ((dev == NULL) || (frame == NULL)) {
        return MDYN_ERR_NULL;
    }
    if (dev->ready == 0) {
        return MDYN_ERR_CAN_IFACE_DOWN;
    }
    rc = check_frame(frame);
    if (rc != MDYN_OK) {
        return rc;
    }
    if ((dev->regs->esr & ESR_BOFF) != 0U) {
        ++dev->stats.tx_bus_off;
        return MDYN_ERR_CAN_BUS_OFF;
    }
    w = pack_frame(frame);
    rc = (try_mailbox(dev, &w) != 0) ? MDYN_OK : MDYN_ERR_CAN_TX_FULL;
    if ((rc != MDYN_OK) && (dev->tx_wait_us > 0U)) {
        /* The bounded retry: until tx_wait_us has passed or spin_limit polls. */
        const uint64_t t0 = clock_now(dev);
        uint32_t n;
        for (n = 1U; (rc != MDYN_OK) && (n < dev->spin_limit) &&
                     ((clock_now(dev) - t0) < (uint64_t)dev->tx_wait_us);
             ++n) {
            if (try_mailbox(dev, &w) != 0) {
                rc = MDYN_OK;
            }
        }
    }
    if (rc != MDYN_OK) {
        ++dev->stats.tx_full;
    }
    return rc;
}

/* ------------------------------------------------------------- sleep -- */

int mdyn_bxcan_sleep(mdyn_bxcan *dev)
{
    if (dev == NULL) {
        return MDYN_ERR_NULL;
    }
    if (dev->ready == 0) {
        return MDYN_ERR_CAN_IFACE_DOWN;
    }
    dev->regs->mcr = (dev->regs->mcr & ~MCR_INRQ) | MCR_SLEEP;
    return wait_msr(dev, MSR_INAK | MSR_SLAK, MSR_SLAK);
}

int mdyn_bxcan_wakeup(mdyn_bxcan *dev)
{
    if (dev == NULL) {
        return MDYN_ERR_NULL;
    }
    if (dev->ready == 0) {
        return MDYN_ERR_CAN_IFACE_DOWN;
    }
    dev->regs->mcr = dev->regs->mcr & ~(MCR_SLEEP | MCR_INRQ);
    return wait_msr(dev, MSR_INAK | MSR_SLAK, 0U);
}

/* -------------------------------------------------------------- stats -- */

void mdyn_bxcan_get_stats(const mdyn_bxcan *dev, mdyn_bxcan_stats *out)
{
    if ((dev == NULL) || (out == NULL)) {
        return;
    }
    *out = dev->stats;
    out->rx_frames = dev->rx_frames;
    out->rx_fifo_overruns = dev->rx_fifo_overruns;
    out->rx_ring_overflows = dev->rx_ring_overflows;
}
