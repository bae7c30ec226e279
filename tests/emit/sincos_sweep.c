/* Accuracy sweep of trackslip_sincosf, through float kernels that use it (test fixture).
 *
 *   cc -DKERNELS='"toys.c"' -DSINCOS=trackslip_sincosf -DSINCOS_TYPE=trackslip_sincos \
 *      sincos_sweep.c -lm; ./a.out N SEED
 *
 * Against sin and cos in double: the largest error in units in the last place of the
 * float nearest the exact value, over N arguments each of: uniform on [-4200, 4200],
 * next to multiples of pi/2, any float bit pattern (huge, tiny, denormal); then the
 * special values.  Prints "sin_ulp=<e> cos_ulp=<e> worst_sin=<x> worst_cos=<x>
 * nonfinite_ok=<0|1> n=<count>". */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include KERNELS

static unsigned long long state;

static unsigned rnd(void)
{
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return (unsigned)(state >> 32);
}

static double ulp_of(double exact)
{
    const float f = fabsf((float)exact);
    int e;
    if (f < 1.17549435e-38f) return ldexp(1.0, -149);
    frexpf(f, &e);
    return ldexp(1.0, e - 24);
}

int main(int argc, char** argv)
{
    const long n = atol(argv[1]);
    const float specials[] = {0.0f, -0.0f, 1e-45f, -1e-45f, 1.17549435e-38f, 4096.0f,
                              4096.0005f, -4096.0005f, 3.40282347e38f, -3.40282347e38f,
                              1.5707964f, 3.1415927f, 1e22f, 6.2831855f};
    double worst[2] = {0, 0};
    float where[2] = {0, 0};
    int nonfinite_ok, j;
    long i, count = 0;
    state = 0x2545F4914F6CDD1Dull ^ (unsigned long long)atol(argv[2]);
    for (i = 0; i < 3 * n + (long)(sizeof specials / sizeof *specials); ++i) {
        float x;
        if (i >= 3 * n) {
            x = specials[i - 3 * n];
        } else if (i % 3 == 0) {
            x = (float)((rnd() / 4294967296.0 * 2.0 - 1.0) * 4200.0);
        } else if (i % 3 == 1) {
            x = (float)((double)(rnd() % 2800u) * 1.5707963267948966);
            for (j = (int)(rnd() % 5u); j > 0; --j) x = nextafterf(x, (rnd() & 1u) ? INFINITY : -INFINITY);
            if (rnd() & 1u) x = -x;
        } else {
            const unsigned u = rnd();
            memcpy(&x, &u, sizeof x);
            if (!isfinite(x)) continue;
        }
        {
            const double exact[2] = {sin((double)x), cos((double)x)};
            const SINCOS_TYPE got = SINCOS(x);
            const float value[2] = {got.s, got.c};
            for (j = 0; j < 2; ++j) {
                const double error = fabs((double)value[j] - exact[j]) / ulp_of(exact[j]);
                if (!(error <= worst[j])) {
                    worst[j] = error;
                    where[j] = x;
                }
            }
            ++count;
        }
    }
    {
        const float bad[] = {NAN, -NAN, INFINITY, -INFINITY};
        nonfinite_ok = 1;
        for (j = 0; j < 4; ++j) {
            const SINCOS_TYPE got = SINCOS(bad[j]);
            nonfinite_ok &= isnan(got.s) && isnan(got.c);
        }
    }
    printf("sin_ulp=%.4f cos_ulp=%.4f worst_sin=%.9g worst_cos=%.9g nonfinite_ok=%d n=%ld\n",
           worst[0], worst[1], (double)where[0], (double)where[1], nonfinite_ok, count);
    return 0;
}
