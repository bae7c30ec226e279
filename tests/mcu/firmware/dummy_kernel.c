/* Dummy float32 kernel with the CasADi calling convention (test fixture).
 * res[0][0] = sin(x) * cos(y) + sqrt(x^2 + y^2), res[0][1] = cos(x) - sin(y) */
#include <math.h>

int dummy_kernel(const float **arg, float **res, long long int *iw, float *w, int mem)
{
    (void)iw;
    (void)mem;
    const float x = arg[0][0];
    const float y = arg[0][1];
    w[0] = sinf(x);
    w[1] = cosf(y);
    res[0][0] = w[0] * w[1] + sqrtf(x * x + y * y);
    res[0][1] = cosf(x) - sinf(y);
    return 0;
}
