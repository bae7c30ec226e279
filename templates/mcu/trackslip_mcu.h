/* trackslip-gen bare-metal runtime for the QEMU MPS2 Cortex-M boards.
 *
 * Firmware built by trackslip_gen.mcu links startup.c and bench.c, which
 * provide the vector table, the reset and fault handlers, semihosting exit,
 * benchmark markers and stack painting declared here.
 */
#ifndef TRACKSLIP_MCU_H
#define TRACKSLIP_MCU_H

#include <stddef.h>
#include <stdint.h>

/* Emulator exit status after a fault (HardFault, NMI, unexpected IRQ). */
#define TRACKSLIP_FAULT_EXIT 99

/* Flush stdio and stop the emulator with `code` as its exit status. */
void trackslip_exit(int code) __attribute__((noreturn));

/* Define an empty, never inlined or merged marker function `name`.
 * The instruction-count plugin starts counting when the begin marker is
 * entered and stops when the end marker is entered. */
#define TRACKSLIP_DEFINE_MARKER(name)                                        \
    __attribute__((noipa, used)) void name(void)                             \
    {                                                                        \
        __asm volatile("@ marker " #name ::: "memory");                      \
    }

/* Default marker pair bracketing one measured region. */
void trackslip_bench_begin(void);
void trackslip_bench_end(void);

/* Paint the unused stack below the caller's stack pointer with a pattern and
 * return that stack pointer; uses no stack itself. */
uintptr_t trackslip_stack_paint(void);

/* Bytes of stack used below `top` (a value from trackslip_stack_paint) since
 * the paint: the high-water mark of every call made in between. */
size_t trackslip_stack_used(uintptr_t top);

/* Print a machine-readable line "@trackslip <name> <value>" on stdout. */
void trackslip_metric(const char *name, long value);

#endif /* TRACKSLIP_MCU_H */
