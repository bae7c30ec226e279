/* Benchmark markers, stack painting and metric lines (trackslip-gen). */
#include <stdio.h>

#include "trackslip_mcu.h"

#define TRACKSLIP_STACK_PATTERN 0x5EED5EEDu

extern uint32_t __stack_limit[];

TRACKSLIP_DEFINE_MARKER(trackslip_bench_begin)
TRACKSLIP_DEFINE_MARKER(trackslip_bench_end)

/* r0 = caller's sp; fill [__stack_limit, sp) with the pattern using only
 * r0-r3, so the caller's frame and this function leave no trace. */
__attribute__((naked, noinline, used)) uintptr_t trackslip_stack_paint(void)
{
    __asm volatile(
        "    mov   r0, sp\n"
        "    ldr   r1, =__stack_limit\n"
        "    ldr   r2, =0x5EED5EED\n"
        "    mov   r3, r0\n"
        "1:  subs  r3, r3, #4\n"
        "    cmp   r3, r1\n"
        "    blo   2f\n"
        "    str   r2, [r3]\n"
        "    b     1b\n"
        "2:  bx    lr\n"
        "    .ltorg\n");
}

size_t trackslip_stack_used(uintptr_t top)
{
    const uint32_t *p = __stack_limit;
    while ((uintptr_t)p < top && *p == TRACKSLIP_STACK_PATTERN) {
        ++p;
    }
    return (size_t)(top - (uintptr_t)p);
}

void trackslip_metric(const char *name, long value)
{
    printf("@trackslip %s %ld\n", name, value);
}
