/* One generated kernel on its own, for trackslip_gen.bench.estimator_cost: TRACKSLIP_COST_KERNEL
 * called TRACKSLIP_COST_REPEATS times between the benchmark markers, its inputs at the
 * offsets TRACKSLIP_COST_INPUTS of one buffer and its outputs at TRACKSLIP_COST_OUTPUTS of
 * another (the study passes them from the kernel's ports).  The inputs are small positive
 * numbers written through a volatile pointer, so that nothing is folded at compile time and
 * every angle is on sincos's short path; the count does not depend on the values otherwise
 * (the kernels have no branch but sincos's range reduction). */
#include <stddef.h>

#include "trackslip_estimator.h"
#include "trackslip_mcu.h"

#if !defined(TRACKSLIP_COST_KERNEL) || !defined(TRACKSLIP_COST_REPEATS) || \
    !defined(TRACKSLIP_COST_INPUTS) || !defined(TRACKSLIP_COST_OUTPUTS) || \
    !defined(TRACKSLIP_COST_N_IN) || !defined(TRACKSLIP_COST_N_OUT)
#error "build kernel_cost.c with the TRACKSLIP_COST_* definitions of trackslip_gen.bench.estimator_cost"
#endif

static float inputs[TRACKSLIP_COST_N_IN];
static float outputs[TRACKSLIP_COST_N_OUT];

int main(void)
{
    static const int input_at[] = TRACKSLIP_COST_INPUTS;
    static const int output_at[] = TRACKSLIP_COST_OUTPUTS;
    const casadi_real* arg[sizeof input_at / sizeof input_at[0]];
    casadi_real* res[sizeof output_at / sizeof output_at[0]];
    volatile float* in = inputs;
    int rc = 0;
    size_t j;
    for (j = 0; j < (size_t)TRACKSLIP_COST_N_IN; ++j) {
        in[j] = 0.1f + 0.01f * (float)(j % 16u);
    }
    for (j = 0; j < sizeof input_at / sizeof input_at[0]; ++j) {
        arg[j] = &inputs[input_at[j]];
    }
    for (j = 0; j < sizeof output_at / sizeof output_at[0]; ++j) {
        res[j] = &outputs[output_at[j]];
    }
    for (j = 0; j < (size_t)TRACKSLIP_COST_REPEATS; ++j) {
        trackslip_bench_begin();
        rc |= TRACKSLIP_COST_KERNEL(arg, res, NULL, NULL, 0);
        trackslip_bench_end();
    }
    return rc;
}
