/*
 * mdyn_cortexm.h - bare-metal support for running mdyn on Cortex-M cores
 * (M0, M3, M4F, M7) under qemu-system-arm or on a board: the startup code
 * (vector table, .data/.bss set-up, FPU enable, stack painting), text output
 * and exit through Arm semihosting, and cost measurement with SysTick.
 *
 * Not a HAL: only the core's own peripherals (SysTick, CPACR) are touched,
 * so the same code runs on every part of a core. Semihosting needs a
 * debugger or qemu (-semihosting-config enable=on,target=native); on a board
 * without one, a semihosting call stops at a breakpoint.
 *
 * Instruction counts. qemu counts instructions, not cycles: with
 * `-icount shift=0` virtual time advances 1 ns per instruction and SysTick
 * (processor clock) ticks once per 40 instructions on the mps2 boards
 * (25 MHz) and once per 62.5 on the micro:bit (16 MHz). mdyn_cm_calibrate()
 * measures that ratio with a loop of known length, so the figures are
 * instructions per call, an estimate of cost (a real core adds wait states,
 * pipeline refills and, on M0, 32-cycle multiplies on some parts).
 * DWT_CYCCNT is not modelled by qemu (reads 0).
 */
#ifndef MDYN_CORTEXM_H
#define MDYN_CORTEXM_H

#include <stdint.h>

/* Writes a NUL-terminated string to the host (semihosting SYS_WRITE0). */
void mdyn_cm_puts(const char *s);
/* Writes an unsigned / signed decimal number. */
void mdyn_cm_put_u32(uint32_t v);
void mdyn_cm_put_i32(int32_t v);
/* Writes x with `decimals` digits after the point (|x| < 2^31). */
void mdyn_cm_put_fixed(double x, int decimals);
/* Ends the program: status 0 makes qemu exit 0, anything else exit 1.
 * Never returns. */
void mdyn_cm_exit(int status);

/* Starts SysTick free-running over its 24 bits (no interrupt). */
void mdyn_cm_ticks_start(void);
/* The SysTick counter, counting down (mask differences with 0xFFFFFF). */
uint32_t mdyn_cm_ticks(void);
/*
 * Instructions per SysTick tick, times 1000, measured with a loop of
 * 2,000,000 instructions (qemu -icount shift=0; on silicon: cycles per
 * tick, about 1000 for the processor clock).
 */
uint32_t mdyn_cm_calibrate(void);

/*
 * SysTick as a periodic interrupt every `period_ticks` ticks (1..2^24),
 * calling handler(ctx) from the exception. mdyn_cm_periodic_stop() stops it.
 */
void mdyn_cm_periodic_start(uint32_t period_ticks, void (*handler)(void *ctx), void *ctx);
void mdyn_cm_periodic_stop(void);
/* Waits for an interrupt (wfi). */
void mdyn_cm_wait(void);

/*
 * Stack painting: mdyn_cm_stack_paint() fills the unused stack below the
 * caller's frame (down to the stack limit) with a pattern;
 * mdyn_cm_stack_used_since() returns how many bytes below `sp_mark`
 * (an address taken before the measured call, mdyn_cm_sp()) were written
 * since. The stack is mdyn_cm_stack_size() bytes.
 */
void mdyn_cm_stack_paint(void);
uint32_t mdyn_cm_stack_used_since(uintptr_t sp_mark);
uintptr_t mdyn_cm_sp(void);
uint32_t mdyn_cm_stack_size(void);

/* The image's text, data and bss sizes in bytes (from the linker script). */
uint32_t mdyn_cm_text_bytes(void);
uint32_t mdyn_cm_data_bytes(void);
uint32_t mdyn_cm_bss_bytes(void);

#endif /* MDYN_CORTEXM_H */
