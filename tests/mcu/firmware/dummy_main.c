/* Test firmware: brackets the hand-counted regions, then runs the dummy
 * kernel N_CALLS times between the markers, prints its stack high-water mark
 * and result and returns 3.  Instead, with
 *   -DTRACKSLIP_TEST_FAULT=1  it reads unmapped memory (BusFault -> HardFault),
 *   -DTRACKSLIP_TEST_FAULT=2  it executes an undefined instruction,
 *   -DTRACKSLIP_TEST_HANG     it loops forever. */
#include <stdio.h>

#include "trackslip_mcu.h"

int dummy_kernel(const float **arg, float **res, long long int *iw, float *w, int mem);
void tiny_region_5(void);
void tiny_region_loop(void);
void tiny_region_empty(void);
void tiny_c_region(void);

#define N_CALLS 5

static volatile float inputs[2] = {0.5f, -1.25f};

int main(void)
{
#if defined(TRACKSLIP_TEST_FAULT) && TRACKSLIP_TEST_FAULT == 1
    printf("about to fault\n");
    return (int)*(volatile uint32_t *)0x30000000u;
#elif defined(TRACKSLIP_TEST_FAULT) && TRACKSLIP_TEST_FAULT == 2
    printf("about to fault\n");
    __asm volatile("udf #0");
#elif defined(TRACKSLIP_TEST_HANG)
    printf("about to hang\n");
    for (;;) {
        __asm volatile("" ::: "memory");
    }
#endif
    float x[2] = {inputs[0], inputs[1]};
    float out[2];
    float w[2];
    const float *arg[1] = {x};
    float *res[1] = {out};

    tiny_region_5();
    tiny_region_loop();
    tiny_region_empty();
    tiny_c_region();

    uintptr_t top = trackslip_stack_paint();
    for (int i = 0; i < N_CALLS; ++i) {
        x[0] = inputs[0] + 0.125f * (float)i;
        trackslip_bench_begin();
        dummy_kernel(arg, res, 0, w, 0);
        trackslip_bench_end();
    }
    trackslip_metric("stack_dummy_kernel", (long)trackslip_stack_used(top));
    printf("result %.6f %.6f\n", (double)out[0], (double)out[1]);
    return 3;
}
