/*
 * cortexm.c - startup code, semihosting output and SysTick measurement for
 * bare-metal Cortex-M images (mdyn_cortexm.h). GNU C: inline assembly and
 * section attributes, as every Cortex-M startup file needs.
 */
#include <stddef.h>
#include <stdint.h>

#include "mdyn/mdyn_cortexm.h"

/* Symbols of the linker scripts in drivers/cortex-m/boards/. */
extern uint32_t __data_load__;
extern uint32_t __data_start__;
extern uint32_t __data_end__;
extern uint32_t __bss_start__;
extern uint32_t __bss_end__;
extern uint32_t __stack_limit__;
extern uint32_t __stack_top__;
extern uint32_t __text_start__;
extern uint32_t __text_end__;

int main(void);

/* ---- semihosting ----------------------------------------------------- */
#define SYS_WRITE0 0x04
#define SYS_EXIT 0x18
#define ADP_STOPPED_APPLICATION_EXIT 0x20026
#define ADP_STOPPED_RUNTIME_ERROR 0x20023

static int semihost(int op, const void *arg)
{
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void mdyn_cm_puts(const char *s) { (void)semihost(SYS_WRITE0, s); }

void mdyn_cm_put_u32(uint32_t v)
{
    char buf[12];
    int k = 11;
    buf[k] = '\0';
    do {
        buf[--k] = (char)('0' + (int)(v % 10U));
        v /= 10U;
    } while (v != 0U);
    mdyn_cm_puts(&buf[k]);
}

void mdyn_cm_put_i32(int32_t v)
{
    if (v < 0) {
        mdyn_cm_puts("-");
        mdyn_cm_put_u32((uint32_t)(-(v + 1)) + 1U);
    } else {
        mdyn_cm_put_u32((uint32_t)v);
    }
}

void mdyn_cm_put_fixed(double x, int decimals)
{
    uint32_t scale = 1U;
    uint32_t whole;
    uint32_t frac;
    int k;
    for (k = 0; k < decimals; ++k) scale *= 10U;
    if (x < 0.0) {
        mdyn_cm_puts("-");
        x = -x;
    }
    x += 0.5 / (double)scale;
    whole = (uint32_t)x;
    frac = (uint32_t)((x - (double)whole) * (double)scale);
    mdyn_cm_put_u32(whole);
    if (decimals > 0) {
        char buf[12];
        mdyn_cm_puts(".");
        for (k = decimals - 1; k >= 0; --k) {
            buf[k] = (char)('0' + (int)(frac % 10U));
            frac /= 10U;
        }
        buf[decimals] = '\0';
        mdyn_cm_puts(buf);
    }
}

void mdyn_cm_exit(int status)
{
    (void)semihost(SYS_EXIT, (const void *)(uintptr_t)(status == 0 ? ADP_STOPPED_APPLICATION_EXIT
                                                                    : ADP_STOPPED_RUNTIME_ERROR));
    for (;;) {
    }
}

/* ---- SysTick ------------------------------------------------------------ */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_ENABLE 0x1u
#define SYST_TICKINT 0x2u
#define SYST_CLKSOURCE 0x4u /* the processor clock */

static void (*periodic_handler)(void *ctx);
static void *periodic_ctx;

void mdyn_cm_ticks_start(void)
{
    SYST_CSR = 0u;
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0u;
    SYST_CSR = SYST_ENABLE | SYST_CLKSOURCE;
}

uint32_t mdyn_cm_ticks(void) { return SYST_CVR; }

/* n iterations of two instructions (subs, bne). GCC reads inline assembly
 * in divided syntax unless told; the unified form is valid on every core. */
static void spin(uint32_t n)
{
    __asm__ volatile(".syntax unified\n1:\tsubs %0, %0, #1\n\tbne 1b\n\t.syntax divided" : "+l"(n) : : "cc");
}

uint32_t mdyn_cm_calibrate(void)
{
    uint32_t t0;
    uint32_t t1;
    uint32_t ticks;
    mdyn_cm_ticks_start();
    t0 = mdyn_cm_ticks();
    spin(1000000u);
    t1 = mdyn_cm_ticks();
    ticks = (t0 - t1) & 0xFFFFFFu;
    return (ticks == 0u) ? 0u : (uint32_t)((2000000ull * 1000ull + ticks / 2u) / ticks);
}

void mdyn_cm_periodic_start(uint32_t period_ticks, void (*handler)(void *ctx), void *ctx)
{
    periodic_handler = handler;
    periodic_ctx = ctx;
    SYST_CSR = 0u;
    SYST_RVR = (period_ticks - 1u) & 0xFFFFFFu;
    SYST_CVR = 0u;
    SYST_CSR = SYST_ENABLE | SYST_TICKINT | SYST_CLKSOURCE;
}

void mdyn_cm_periodic_stop(void)
{
    SYST_CSR = 0u;
    periodic_handler = NULL;
}

void mdyn_cm_wait(void) { __asm__ volatile("wfi" ::: "memory"); }

/* ---- stack painting ------------------------------------------------------ */
#define STACK_PATTERN 0xC5AC5AC5u

uintptr_t mdyn_cm_sp(void)
{
    uintptr_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    return sp;
}

void mdyn_cm_stack_paint(void)
{
    /* Below this function's own frame, with a margin for the calls it makes. */
    uint32_t *p = &__stack_limit__;
    uint32_t *end = (uint32_t *)(mdyn_cm_sp() - 64u);
    while (p < end) *p++ = STACK_PATTERN;
}

uint32_t mdyn_cm_stack_used_since(uintptr_t sp_mark)
{
    const uint32_t *p = &__stack_limit__;
    while ((p < (const uint32_t *)sp_mark) && (*p == STACK_PATTERN)) ++p;
    return (uint32_t)(sp_mark - (uintptr_t)p);
}

uint32_t mdyn_cm_stack_size(void) { return (uint32_t)((uintptr_t)&__stack_top__ - (uintptr_t)&__stack_limit__); }

uint32_t mdyn_cm_text_bytes(void) { return (uint32_t)((uintptr_t)&__text_end__ - (uintptr_t)&__text_start__); }
uint32_t mdyn_cm_data_bytes(void) { return (uint32_t)((uintptr_t)&__data_end__ - (uintptr_t)&__data_start__); }
uint32_t mdyn_cm_bss_bytes(void) { return (uint32_t)((uintptr_t)&__bss_end__ - (uintptr_t)&__bss_start__); }

/* ---- exceptions and reset ------------------------------------------------ */
static void on_fault(const char *what)
{
    mdyn_cm_puts("FAULT: ");
    mdyn_cm_puts(what);
    mdyn_cm_puts("\n");
    mdyn_cm_exit(1);
}

static void hard_fault_handler(void) { on_fault("hard fault"); }
static void nmi_handler(void) { on_fault("NMI"); }
static void other_handler(void) { on_fault("unexpected exception"); }

static void systick_handler(void)
{
    if (periodic_handler != NULL) periodic_handler(periodic_ctx);
}

static void reset_handler(void)
{
    uint32_t *src = &__data_load__;
    uint32_t *dst = &__data_start__;
    int rc;
    while (dst < &__data_end__) *dst++ = *src++;
    for (dst = &__bss_start__; dst < &__bss_end__; ++dst) *dst = 0u;
#if defined(__ARM_FP)
    /* CPACR: full access to CP10 and CP11 (the FPU). */
    (*(volatile uint32_t *)0xE000ED88u) |= (0xFu << 20);
    __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
    rc = main();
    mdyn_cm_exit(rc);
}

typedef void (*vector)(void);

/* The vector table: initial stack pointer, then the exception handlers
 * (ARMv6-M and ARMv7-M layouts agree on the entries used here). */
__attribute__((section(".vectors"), used)) const vector mdyn_cm_vectors[16] = {
    (vector)(uintptr_t)&__stack_top__,
    reset_handler,
    nmi_handler,
    hard_fault_handler,
    other_handler, /* MemManage (ARMv7-M) */
    other_handler, /* BusFault */
    other_handler, /* UsageFault */
    NULL,
    NULL,
    NULL,
    NULL,
    other_handler, /* SVCall */
    other_handler, /* DebugMonitor */
    NULL,
    other_handler, /* PendSV */
    systick_handler,
};
