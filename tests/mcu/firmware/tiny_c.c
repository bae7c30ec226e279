/* A compiler-generated straight-line function bracketed by the markers; the
 * test counts the expected instructions in its disassembly (test fixture). */
#include "trackslip_mcu.h"

volatile int tiny_c_in[2] = {7, 5};
volatile int tiny_c_out;

__attribute__((noipa)) int tiny_c(int a, int b)
{
    return a * 3 + (b << 2) - (a ^ b);
}

__attribute__((noipa)) void tiny_c_region(void)
{
    int a = tiny_c_in[0];
    int b = tiny_c_in[1];
    trackslip_bench_begin();
    int r = tiny_c(a, b);
    trackslip_bench_end();
    tiny_c_out = r;
}
