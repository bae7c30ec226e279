/* Hand-counted regions for validating the instruction counter (test fixture). */
    .syntax unified
    .thumb
    .text

/* Bracket of exactly 5 straight-line instructions. */
    .global tiny_region_5
    .type tiny_region_5, %function
    .thumb_func
tiny_region_5:
    push  {r4, lr}
    bl    trackslip_bench_begin
    movs  r0, #1
    movs  r1, #2
    adds  r0, r0, r1
    lsls  r0, r0, #2
    nop
    bl    trackslip_bench_end
    pop   {r4, pc}
    .size tiny_region_5, . - tiny_region_5

/* Bracket of a loop: 1 + 2 * 10 = 21 instructions. */
    .global tiny_region_loop
    .type tiny_region_loop, %function
    .thumb_func
tiny_region_loop:
    push  {r4, lr}
    bl    trackslip_bench_begin
    movs  r3, #10
1:  subs  r3, r3, #1
    bne   1b
    bl    trackslip_bench_end
    pop   {r4, pc}
    .size tiny_region_loop, . - tiny_region_loop

/* Empty bracket: 0 instructions. */
    .global tiny_region_empty
    .type tiny_region_empty, %function
    .thumb_func
tiny_region_empty:
    push  {r4, lr}
    bl    trackslip_bench_begin
    bl    trackslip_bench_end
    pop   {r4, pc}
    .size tiny_region_empty, . - tiny_region_empty
