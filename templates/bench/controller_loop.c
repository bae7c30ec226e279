/* Benchmark: ns per call of one generated function in a tight C loop; the function, its
 * header and its inputs are those of controller_loop.h (rendered by
 * trackslip_gen.bench.controller_calls from templates/bench/controller_loop.h.j2). */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "controller_loop.h"

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return 1e9 * (double)ts.tv_sec + (double)ts.tv_nsec;
}

int main(int argc, char** argv) {
    long calls = argc > 1 ? atol(argv[1]) : 100000;
    int repeats = argc > 2 ? atoi(argv[2]) : 7;
    casadi_real in[BENCH_N_IN][BENCH_WIDTH] = BENCH_INPUTS;
    casadi_real out[BENCH_N_OUT][BENCH_WIDTH];
    const casadi_real* arg[BENCH_N_IN];
    casadi_real* res[BENCH_N_OUT];
    volatile casadi_real sink = 0;
    int k, r;
    long c;
    for (k = 0; k < BENCH_N_IN; ++k) arg[k] = in[k];
    for (k = 0; k < BENCH_N_OUT; ++k) res[k] = out[k];
    for (r = 0; r < repeats; ++r) {
        double start = now_ns();
        for (c = 0; c < calls; ++c) {
            in[0][0] = (casadi_real)(1e-9 * (double)c);  /* defeat hoisting out of the loop */
            BENCH_FUNCTION(arg, res, 0, 0, 0);
            sink += out[0][0];
        }
        printf("%.3f\n", (now_ns() - start) / (double)calls);
    }
    return sink != sink;  /* NaN check keeps the sink alive */
}
