/*
 * mdyn_bxcan.h - reference CAN transport for the STM32 bxCAN peripheral
 * ("basic extended CAN" of the STM32F1 and STM32F4 families: RM0008 chapter
 * "Controller area network (bxCAN)", RM0090 the same chapter), at register
 * level.
 *
 * NOT YET RUN ON SILICON. It is written from the register descriptions of
 * the reference manuals and tested on a host against a register model in RAM
 * (tests/unit/test_bxcan.c): handshakes, mailbox and FIFO register contents,
 * the ring, the error reporting. Timing on the wire, the real order of
 * hardware flag updates and the interrupt wiring are unverified until it has
 * run on a board.
 *
 * It implements the transport contract of mdyn_can.h (send, receive,
 * now_us) for classic CAN only: bxCAN has no CAN FD, so an FD frame is
 * refused with MDYN_ERR_CAN_BAD_FRAME. No vendor headers, no heap, no stdio,
 * no OS: the peripheral is a struct of volatile 32-bit registers at the base
 * address given to mdyn_bxcan_init() (a RAM block on a host).
 *
 * What the caller does, not this driver: enable the peripheral clock (RCC
 * APB1ENR bit 25 CAN1EN on F1 and F4), configure the CAN_RX / CAN_TX pins
 * (alternate function), enable the FIFO 0 receive interrupt in the NVIC
 * (CAN1_RX0, position 20 on F103/F105/F107/F405/F407: check your part's
 * vector table) and call mdyn_bxcan_rx_isr() from its handler, and supply a
 * 64-bit microsecond clock.
 *
 * Contexts. One device has one producer and one consumer of received
 * frames:
 * - producer: mdyn_bxcan_rx_isr(), from the FIFO 0 interrupt (or, with
 *   rx_irq = 0, receive() drains the FIFO itself and nothing else may);
 * - consumer: receive(), from one context (the control interrupt or the main
 *   loop); send() from that same context (it is not reentrant).
 * The two run concurrently on one core without a lock (see the ring below).
 * Calling receive() or send() from two contexts at once is not supported.
 *
 * Bit timing. One bit is 1 + ts1 + ts2 time quanta (the synchronisation
 * segment, BS1, BS2) of prescaler / f_APB1 each, sampled after 1 + ts1:
 *     bit rate     = f_APB1 / (prescaler * (1 + ts1 + ts2))
 *     sample point = (1 + ts1) / (1 + ts1 + ts2)
 * with prescaler 1..1024, ts1 1..16, ts2 1..8, sjw 1..4 (sjw <= ts2 and
 * sjw <= ts1 are enforced). For 1 Mbit/s (CiA recommends a sample point
 * near 87.5 % at that rate):
 *     APB1 36 MHz (STM32F1 at 72 MHz): prescaler 2, ts1 15, ts2 2, sjw 1
 *         -> 36e6 / (2 * 18) = 1 Mbit/s, sample point 16/18 = 88.9 %
 *         (or prescaler 4, ts1 6, ts2 2: 9 quanta, 77.8 %)
 *     APB1 42 MHz (STM32F4 at 168 MHz): prescaler 3, ts1 11, ts2 2, sjw 1
 *         -> 42e6 / (3 * 14) = 1 Mbit/s, sample point 12/14 = 85.7 %
 * mdyn_bxcan_timing_bitrate() and mdyn_bxcan_timing_sample_permille() check
 * a choice. MDYN_BXCAN_TIMING_1M_36MHZ / _42MHZ below are these values.
 *
 * Receive ring. The interrupt copies each frame's four mailbox registers
 * and an arrival time (24 bytes, not the 80 of an mdyn_can_frame) into a
 * ring of MDYN_BXCAN_RING_SIZE slots in the device struct; receive() decodes
 * them. Size it for the frames of the longest gap between two receive()
 * calls (seven joints answering at 1 kHz: 7 per cycle; the default 16
 * leaves room for a late cycle). The size is part of the struct layout:
 * compile the driver and its users with the same value (a mismatch does not
 * link: mdyn_bxcan_init's symbol carries it).
 *
 * Lost frames and controller state are reported as error frames
 * (MDYN_CAN_FLAG_ERR, the SocketCAN layout of mdyn_can.h), never as the
 * return code MDYN_ERR_CAN_RX_OVERRUN, so that receive() keeps returning
 * frames and the joint bus counts each report:
 * - a hardware FIFO overrun (FOVR0: a frame arrived while the three-stage
 *   FIFO was full) or a full ring (the interrupt found no free slot):
 *   class MDYN_CAN_ERR_CRTL with MDYN_CAN_ERR_CRTL_RX_OVERFLOW in data[1];
 *   one report covers every loss since the previous one (the stats keep
 *   the totals);
 * - a change of the error state in ESR (error warning EWGF, error passive
 *   EPVF, bus-off BOFF), polled by receive() (an excursion shorter than the
 *   interval between two calls is not seen; a bus-off recovery takes at
 *   least 128 x 11 bit times, 1.4 ms at 1 Mbit/s): class MDYN_CAN_ERR_BUSOFF on entering bus-off,
 *   MDYN_CAN_ERR_CRTL with the RX/TX warning or passive bits of data[1] on
 *   entering warning or passive, MDYN_CAN_ERR_CRTL_ACTIVE on returning to
 *   error active, and MDYN_CAN_ERR_RESTARTED added when leaving bus-off.
 * Every error frame has len 8, MDYN_BXCAN_ERR_CNT in its class and the
 * transmit / receive error counters (ESR TEC, REC) in data[6] / data[7], as
 * Linux does. receive() returns the state change first, then the loss
 * report, then data frames.
 *
 * Time. The clock is the caller's: a monotonic 64-bit microsecond count,
 * called from the interrupt (arrival stamps) and from send/receive
 * (timeouts). On a 32-bit core a 64-bit counter is two words: if it is
 * advanced by an interrupt that can preempt the caller (a timer overflow
 * handler extending a 32-bit hardware counter), a plain read can pair the
 * old high word with the new low word and jump by 2^32 us. Read it
 * high - low - high and retry while the two highs differ, or update it only
 * from a context that cannot preempt its readers. The driver compares
 * times by unsigned subtraction (now - start), so a clock that wraps is
 * harmless, and one that goes backwards ends a wait at once.
 */
#ifndef MDYN_BXCAN_H
#define MDYN_BXCAN_H

#include <stddef.h>
#include <stdint.h>

#include "mdyn/mdyn_can.h"

/* Slots of the receive ring: a power of two, 2..1024. */
#ifndef MDYN_BXCAN_RING_SIZE
#define MDYN_BXCAN_RING_SIZE 16
#endif
#if (MDYN_BXCAN_RING_SIZE < 2) || (MDYN_BXCAN_RING_SIZE > 1024) || \
    ((MDYN_BXCAN_RING_SIZE & (MDYN_BXCAN_RING_SIZE - 1)) != 0)
#error "MDYN_BXCAN_RING_SIZE must be a power of two between 2 and 1024"
#endif

/* Link-time guard: the ring size is in the struct, so it is in the name. */
#define mdyn_bxcan_init MDYN_PASTE(mdyn_bxcan_init_RING_, MDYN_BXCAN_RING_SIZE)

/* Register blocks (RM0008, RM0090 memory maps). CAN2 exists on the F105/F107
 * and F4; it has no filter registers of its own (see filter_base). */
#define MDYN_BXCAN_CAN1_BASE 0x40006400U
#define MDYN_BXCAN_CAN2_BASE 0x40006800U
/* Filter banks: 14 on single-CAN parts, 28 shared by CAN1 and CAN2. */
#define MDYN_BXCAN_MAX_FILTER_BANKS 28U
/* The error-counter class of Linux (CAN_ERR_CNT): TEC in data[6], REC in
 * data[7]. */
#define MDYN_BXCAN_ERR_CNT 0x200U

/* Timing for 1 Mbit/s as initialisers of mdyn_bxcan_timing (see above). */
#define MDYN_BXCAN_TIMING_1M_36MHZ {2U, 15U, 2U, 1U}
#define MDYN_BXCAN_TIMING_1M_42MHZ {3U, 11U, 2U, 1U}

/*
 * The register block, offsets from RM0008 / RM0090 ("bxCAN register map").
 * bxcan.c checks every offset at compile time.
 */
typedef struct mdyn_bxcan_mailbox {
    volatile uint32_t ir;  /* TIxR / RIxR: identifier, IDE, RTR, (TX) TXRQ */
    volatile uint32_t dtr; /* TDTxR / RDTxR: DLC, (RX) filter match index, time */
    volatile uint32_t dlr; /* data bytes 0..3, byte 0 in bits 7:0 */
    volatile uint32_t dhr; /* data bytes 4..7 */
} mdyn_bxcan_mailbox;

typedef struct mdyn_bxcan_filter_bank {
    volatile uint32_t fr1;
    volatile uint32_t fr2;
} mdyn_bxcan_filter_bank;

typedef struct mdyn_bxcan_regs {
    volatile uint32_t mcr;  /* 0x000 master control */
    volatile uint32_t msr;  /* 0x004 master status */
    volatile uint32_t tsr;  /* 0x008 transmit status */
    volatile uint32_t rf0r; /* 0x00C receive FIFO 0 */
    volatile uint32_t rf1r; /* 0x010 receive FIFO 1 */
    volatile uint32_t ier;  /* 0x014 interrupt enable */
    volatile uint32_t esr;  /* 0x018 error status */
    volatile uint32_t btr;  /* 0x01C bit timing */
    volatile uint32_t reserved0[88];
    mdyn_bxcan_mailbox tx[3]; /* 0x180 transmit mailboxes */
    mdyn_bxcan_mailbox rx[2]; /* 0x1B0 FIFO 0 and FIFO 1 output mailboxes */
    volatile uint32_t reserved1[12];
    volatile uint32_t fmr;   /* 0x200 filter master */
    volatile uint32_t fm1r;  /* 0x204 filter mode (1 = identifier list) */
    volatile uint32_t reserved2;
    volatile uint32_t fs1r;  /* 0x20C filter scale (1 = single 32-bit) */
    volatile uint32_t reserved3;
    volatile uint32_t ffa1r; /* 0x214 filter FIFO assignment (0 = FIFO 0) */
    volatile uint32_t reserved4;
    volatile uint32_t fa1r;  /* 0x21C filter activation */
    volatile uint32_t reserved5[8];
    mdyn_bxcan_filter_bank filter[MDYN_BXCAN_MAX_FILTER_BANKS]; /* 0x240 */
} mdyn_bxcan_regs;

/* Bit timing in time quanta (see the top of this file). */
typedef struct mdyn_bxcan_timing {
    uint32_t prescaler; /* 1..1024: APB1 clocks per time quantum */
    uint32_t ts1;       /* 1..16: quanta of bit segment 1 (before the sample point) */
    uint32_t ts2;       /* 1..8: quanta of bit segment 2 (after it) */
    uint32_t sjw;       /* 1..4: resynchronisation jump width, <= ts1 and ts2 */
} mdyn_bxcan_timing;

/* The caller's clock: monotonic microseconds (see "Time" above). */
typedef uint64_t (*mdyn_bxcan_clock_fn)(void *user);

/* How to start a device; mdyn_bxcan_config_init() sets the defaults. */
typedef struct mdyn_bxcan_config {
    uintptr_t base;            /* register block (MDYN_BXCAN_CAN1_BASE, or a RAM block) */
    uintptr_t filter_base;     /* block whose filter banks are set; 0 = base. CAN2: CAN1's
                                  base, with filter_bank_first at or above CAN1's CAN2SB */
    mdyn_bxcan_timing timing;  /* no default: {0} fails the init */
    int loopback;              /* BTR LBKM: transmit into own receiver (default 0) */
    int silent;                /* BTR SILM: never drive the bus (default 0); with loopback:
                                  a self-test that needs no bus */
    int auto_bus_off;          /* MCR ABOM: recover from bus-off by itself after 128 x 11
                                  recessive bits (default 1) */
    int no_retransmit;         /* MCR NART: one attempt per frame (default 0) */
    int tx_fifo_order;         /* MCR TXFP: mailboxes leave in request order, not by
                                  identifier (default 1: the order send() was called in) */
    int rx_irq;                /* 1: mdyn_bxcan_rx_isr() drains FIFO 0 and init enables its
                                  interrupt (FMPIE0, FOVIE0); 0: receive() drains it
                                  (polled, no interrupt) (default 1) */
    const uint16_t *std_ids;   /* accepted standard IDs (data frames), read at init only;
                                  NULL with n_std_ids 0 = accept every frame (default) */
    size_t n_std_ids;          /* 0..4 * filter_banks (four per bank) */
    uint32_t filter_bank_first; /* first bank this device may use (default 0) */
    uint32_t filter_banks;     /* banks it may use from there (default 14) */
    uint32_t init_timeout_us;  /* bound of each mode handshake (default 10000) */
    uint32_t tx_wait_us;       /* send(): how long to wait for a free mailbox (default 0:
                                  look once, for callers in an interrupt) */
    uint32_t spin_limit;       /* every wait also ends after this many polls, in case the
                                  clock does not advance (default 100000) */
    mdyn_bxcan_clock_fn clock; /* required */
    void *clock_user;          /* passed to clock */
} mdyn_bxcan_config;

/* Counters since init. 32-bit: each is one single-copy-atomic word. */
typedef struct mdyn_bxcan_stats {
    uint32_t rx_frames;         /* frames the producer put into the ring */
    uint32_t rx_fifo_overruns;  /* FOVR0 events: at least one frame lost in the FIFO each */
    uint32_t rx_ring_overflows; /* frames dropped because the ring was full */
    uint32_t rx_delivered;      /* data/remote frames receive() returned */
    uint32_t rx_error_frames;   /* error frames receive() returned */
    uint32_t tx_frames;         /* frames handed to a mailbox */
    uint32_t tx_full;           /* sends refused with MDYN_ERR_CAN_TX_FULL */
    uint32_t tx_bus_off;        /* sends refused with MDYN_ERR_CAN_BUS_OFF */
    uint32_t tx_done;           /* completions seen with TXOK (counted at the next send) */
    uint32_t tx_failed;         /* completions without TXOK: lost arbitration or error
                                  (only with no_retransmit, or after an abort) */
    uint32_t bus_off;           /* entries into bus-off seen by receive() */
    uint32_t error_passive;     /* entries into error passive */
    uint32_t error_warning;     /* entries into error warning */
} mdyn_bxcan_stats;

/* One received frame as the mailbox held it, plus its arrival time. */
typedef struct mdyn_bxcan_rx_slot {
    volatile uint32_t rir;
    volatile uint32_t rdtr;
    volatile uint32_t rdlr;
    volatile uint32_t rdhr;
    volatile uint64_t t_us;
} mdyn_bxcan_rx_slot;

/* A device; treat as opaque, use the functions below. Static storage:
 * 136 + 24 * MDYN_BXCAN_RING_SIZE bytes on a 32-bit core (520 with the
 * default ring; arm-none-eabi-gcc). */
typedef struct mdyn_bxcan {
    mdyn_bxcan_regs *regs;
    mdyn_bxcan_regs *fregs;
    mdyn_bxcan_clock_fn clock;
    void *clock_user;
    uint32_t init_timeout_us;
    uint32_t tx_wait_us;
    uint32_t spin_limit;
    int rx_irq;
    int ready; /* 1 between a successful init and a failed handshake */
    /* The ring: free-running counters, slot = counter & (size - 1).
     * head: written by the producer only; tail: by the consumer only. */
    volatile uint32_t head;
    volatile uint32_t tail;
    /* Written by the producer only. */
    volatile uint32_t rx_frames;
    volatile uint32_t rx_fifo_overruns;
    volatile uint32_t rx_ring_overflows;
    /* Consumer only: losses already reported, the error state last reported. */
    uint32_t lost_reported;
    uint32_t err_level;
    mdyn_bxcan_stats stats; /* the consumer's counters (the producer's are above) */
    mdyn_can_transport transport;
    mdyn_bxcan_rx_slot ring[MDYN_BXCAN_RING_SIZE];
} mdyn_bxcan;

/*
 * Defaults for a device at `base` with `clock` (see mdyn_bxcan_config);
 * timing is left {0}, to be chosen for the APB1 clock. O(1); never fails
 * (a NULL cfg is ignored).
 */
void mdyn_bxcan_config_init(mdyn_bxcan_config *cfg, uintptr_t base, mdyn_bxcan_clock_fn clock,
                            void *clock_user);

/*
 * Bit rate in bit/s of `t` at an APB1 clock of pclk_hz (rounded down), or 0
 * when t is NULL or out of range. Pure; O(1); any context.
 */
uint32_t mdyn_bxcan_timing_bitrate(uint32_t pclk_hz, const mdyn_bxcan_timing *t);
/* Sample point of `t` in per mille (rounded down), 0 when invalid. Pure. */
uint32_t mdyn_bxcan_timing_sample_permille(const mdyn_bxcan_timing *t);

/*
 * Starts the controller: leaves sleep mode for initialisation mode (MCR
 * INRQ, waits for MSR INAK = 1 and SLAK = 0), sets bit timing, modes and
 * interrupt enables, programs the acceptance filter (FIFO 0: accept all,
 * one 32-bit mask bank; or the std_ids list, four 16-bit identifiers per
 * bank in list mode, unused places repeating the last ID), releases any
 * stale FIFO 0 frames, then requests normal mode and waits for INAK = 0,
 * which the hardware gives after 11 recessive bits on CAN_RX (bus idle).
 * Resets the ring and the counters; fills the transport (mdyn_bxcan_transport).
 * Returns MDYN_OK; MDYN_ERR_NULL (dev, cfg or clock NULL, or std_ids NULL
 * with n_std_ids > 0); MDYN_ERR_CAN_BAD_CONFIG (timing out of range, base 0,
 * an ID above 0x7FF, too many IDs or banks); MDYN_ERR_CAN_TIMEOUT when a
 * handshake did not complete within init_timeout_us (or spin_limit polls):
 * peripheral clock off, no transceiver or CAN_RX held dominant; the device
 * is then not ready (send/receive return MDYN_ERR_CAN_IFACE_DOWN), its
 * interrupts are disabled and initialisation mode is requested again.
 * Must not run concurrently with the receive interrupt of the same device
 * (mask it, or init before enabling it in the NVIC). Cost: a few dozen
 * register accesses plus the waits (bounded by 2 x init_timeout_us).
 */
int mdyn_bxcan_init(mdyn_bxcan *dev, const mdyn_bxcan_config *cfg);

/*
 * The transport for the joint bus (ctx = dev): mdyn_bxcan_send,
 * mdyn_bxcan_receive, mdyn_bxcan_now_us. NULL when dev is NULL. Valid after
 * mdyn_bxcan_init; lives as long as dev.
 */
const mdyn_can_transport *mdyn_bxcan_transport(mdyn_bxcan *dev);

/*
 * The FIFO 0 receive interrupt's work: clears and counts a FIFO overrun
 * (FOVR0), then, while FMP0 > 0 (at most 3 frames), stamps the frame with
 * the clock, copies its mailbox into the ring (or counts a ring overflow
 * when the ring is full) and releases the mailbox (RFOM0). It stops early
 * when RFOM0 still reads 1 after the release (the hardware has not
 * released yet): the interrupt stays pending while FMP0 > 0 and runs again.
 * ISR-safe by design: the only producer of the ring; never blocks, never
 * fails (a NULL or not-ready device is ignored). Cost per frame: one clock
 * call, 6 register accesses, 6 ring stores; no division, no loop beyond 3.
 */
void mdyn_bxcan_rx_isr(mdyn_bxcan *dev);

/*
 * Transport send (ctx = the mdyn_bxcan): puts one classic frame into an
 * empty transmit mailbox (TSR TME0..2, the lowest free one) and requests
 * its transmission; with tx_fifo_order they leave in call order. First it
 * collects finished mailboxes (TSR RQCPx: counted as tx_done or tx_failed,
 * then cleared). When no mailbox is empty it polls TSR until tx_wait_us
 * has passed (or spin_limit polls), then returns MDYN_ERR_CAN_TX_FULL.
 * Returns MDYN_OK when queued (not yet on the wire); MDYN_ERR_NULL;
 * MDYN_ERR_CAN_IFACE_DOWN (not initialised); MDYN_ERR_CAN_BAD_FRAME (FD,
 * BRS or ERR flag, len > 8, an ID beyond 11 / 29 bits, unknown flags);
 * MDYN_ERR_CAN_BUS_OFF when ESR BOFF is set (nothing is queued: stale
 * commands must not leave after the recovery); MDYN_ERR_CAN_TX_FULL.
 * A remote frame (MDYN_CAN_FLAG_RTR) sends len as its DLC and no data.
 * Not ISR-safe against itself: one context. Cost: about 8 register accesses
 * when a mailbox is free.
 */
int mdyn_bxcan_send(void *ctx, const mdyn_can_frame *frame);

/*
 * Transport receive (ctx = the mdyn_bxcan): returns 1 with *frame filled
 * (an error frame first when the error state changed or frames were lost,
 * see the top of this file; then the oldest frame of the ring), or 0 when
 * nothing came within timeout_us (0: look once). It polls the ring against
 * the clock (and, with rx_irq = 0, drains FIFO 0 itself on every poll).
 * Data frames: id, len (DLC 9..15 reads as 8), flags EXT / RTR,
 * timestamp_us = arrival time taken in the interrupt, data[len..63] zero.
 * Returns MDYN_ERR_NULL or MDYN_ERR_CAN_IFACE_DOWN (not initialised).
 * The only consumer of the ring: one context. Cost per call with a frame:
 * one ESR read, a clock call, 4 ring loads and the decode.
 */
int mdyn_bxcan_receive(void *ctx, mdyn_can_frame *frame, uint32_t timeout_us);

/* Transport clock (ctx = the mdyn_bxcan): the caller's clock; 0 for NULL. */
uint64_t mdyn_bxcan_now_us(void *ctx);

/*
 * Sleep mode (MCR SLEEP, waits for MSR SLAK = 1 and INAK = 0): the
 * controller finishes a transmission in progress, then stops. Wake-up
 * (clears SLEEP, waits for SLAK = 0, i.e. 11 recessive bits) returns to
 * normal mode. Each returns MDYN_OK, MDYN_ERR_NULL,
 * MDYN_ERR_CAN_IFACE_DOWN (not initialised) or MDYN_ERR_CAN_TIMEOUT
 * (bounded by init_timeout_us and spin_limit; the device stays usable and
 * the call may be repeated). Not from the receive interrupt.
 */
int mdyn_bxcan_sleep(mdyn_bxcan *dev);
int mdyn_bxcan_wakeup(mdyn_bxcan *dev);

/*
 * A copy of the counters (the producer's are read word by word, each
 * consistent, not all at one instant). O(1); a NULL argument is ignored.
 */
void mdyn_bxcan_get_stats(const mdyn_bxcan *dev, mdyn_bxcan_stats *out);

/* Frames waiting in the ring (0 for NULL). Any context; O(1). */
uint32_t mdyn_bxcan_rx_pending(const mdyn_bxcan *dev);

#endif /* MDYN_BXCAN_H */
