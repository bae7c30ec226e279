/* Fuzzer of the estimator API (generated/c or generated/c_f32, trackslip_est; the slip
 * filter's, or with -I<C folder>/skid_est first the skid filter's), for sanitizer builds.
 *
 *   fuzz_est ITERATIONS SEED
 *
 * Each iteration initialises an estimator with random and adversarial values (NaN, +-Inf,
 * the largest finite value, denormals, zeros, negatives, NULL pointers) and, when that
 * succeeds, makes a random sequence of predict, gyro, pose-fix and output calls with such
 * values and random stamps.  Checked: a call that fails leaves the estimator's bytes as they
 * were (its status aside) and writes no output; a call that succeeds leaves a finite state
 * with a non-negative diagonal of P; init fails exactly when an input is invalid (P0 not
 * positive definite among them, decided by a Cholesky factorisation in long double).  (That a
 * success is the kernel's result is tests/api/test_est_api.py's.)  Prints one line
 *   fuzz iterations=N mismatches=M ok=<successful calls> <code>=<count> ...
 * and exits 0 when M is 0. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_rng.h"

#include "trackslip_est.h"

#define N_CODES (1 - TRACKSLIP_E_FIX_STAMP) /* every code */
#define NS TRACKSLIP_EST_NS
#define NP (NS * (NS + 1) / 2)
/* The slip factors, which must be > 0, typed here for each filter (not the API's macros):
 * theta of the slip filter's (X, Y, psi, theta, b_g), theta_L and theta_R of the skid
 * filter's (X, Y, psi, theta_L, theta_R, x_0, b_g). */
#if NS == 5
static const int positive[] = {3};
#elif NS == 7
static const int positive[] = {3, 4};
#else
#error "fuzz_est.c knows the filters of 5 and 7 states"
#endif
#define N_POSITIVE ((int)(sizeof positive / sizeof positive[0]))
typedef char np_is_the_upper_triangle[(NP == TRACKSLIP_EST_NP) ? 1 : -1];
#define REAL_MAX (sizeof(trackslip_real) == sizeof(float) ? (trackslip_real)FLT_MAX : (trackslip_real)DBL_MAX)

static long mismatches, successes, counts[N_CODES];


static trackslip_real value(double lo, double hi, unsigned percent_special)
{
    if (!chance(percent_special)) return (trackslip_real)(lo + (hi - lo) * (rnd() / 4294967296.0));
    switch (rnd() % 9u) {
    case 0: return (trackslip_real)NAN;
    case 1: return (trackslip_real)INFINITY;
    case 2: return -(trackslip_real)INFINITY;
    case 3: return REAL_MAX;
    case 4: return -REAL_MAX;
    case 5: return (trackslip_real)1e-40f;
    case 6: return (trackslip_real)0;
    case 7: return (trackslip_real)-1;
    default: return (trackslip_real)1e30f;
    }
}

static void fill(trackslip_real* x, int n, double lo, double hi, unsigned percent_special)
{
    int j;
    for (j = 0; j < n; ++j) x[j] = value(lo, hi, percent_special);
}

static int finite_all(const trackslip_real* x, int n)
{
    int j;
    for (j = 0; j < n; ++j) {
        if (!isfinite(x[j])) return 0;
    }
    return 1;
}

static void mismatch(const char* what, long it, int rc)
{
    if (mismatches++ < 10) printf("mismatch at iteration %ld: %s (rc %d)\n", it, what, rc);
}

static void tally(int rc)
{
    if (rc <= 0 && -rc < N_CODES) ++counts[-rc];
}

/* The smallest pivot of P's Cholesky factorisation in long double, relative to P's largest
 * diagonal entry (P0: NP upper entries, row by row); negative when it breaks down. */
static long double least_pivot(const trackslip_real* P0)
{
    long double A[NS][NS], scale = 0, least = 1;
    int r, c, k, n = 0;
    for (r = 0; r < NS; ++r) {
        for (c = r; c < NS; ++c) A[r][c] = A[c][r] = P0[n++];
        if (fabsl(A[r][r]) > scale) scale = fabsl(A[r][r]);
    }
    for (c = 0; c < NS; ++c) {
        long double d = A[c][c];
        for (k = 0; k < c; ++k) d -= A[c][k] * A[c][k];
        if (!(d > 0)) return -1;
        if (d / scale < least) least = d / scale;
        A[c][c] = sqrtl(d);
        for (r = c + 1; r < NS; ++r) {
            long double x = A[r][c];
            for (k = 0; k < c; ++k) x -= A[r][k] * A[c][k];
            A[r][c] = x / A[c][c];
        }
    }
    return least;
}

/* Whether init should succeed (the validation of trackslip_est_init, independently): 1, 0,
 * or -1 when P0 is too near singular for the verdict to be the precision's alone. */
static int valid_init(const trackslip_params* p, const trackslip_est_noise* n, const trackslip_real* s0,
                      const trackslip_real* P0)
{
    const trackslip_real pv[4] = {p->b, p->r, p->m, p->I};
    long double pivot;
    int j;
    for (j = 0; j < 4; ++j) {
        if (!(isfinite(pv[j]) && pv[j] > 0)) return 0;
    }
    for (j = 0; j < NS; ++j) {
        if (!(isfinite(n->q[j]) && n->q[j] >= 0)) return 0;
    }
    if (!(isfinite(n->sigma_gyro) && n->sigma_gyro > 0)) return 0;
    for (j = 0; j < 3; ++j) {
        if (!(isfinite(n->sigma_pose[j]) && n->sigma_pose[j] > 0)) return 0;
    }
#if TRACKSLIP_EST_SPEED_NOISE
    if (!(isfinite(n->sigma_xi) && n->sigma_xi > 0)) return 0;
#endif
    if (!(finite_all(s0, NS) && finite_all(P0, NP))) return 0;
    for (j = 0; j < N_POSITIVE; ++j) {
        if (!(s0[positive[j]] > 0)) return 0;
    }
    pivot = least_pivot(P0);
    return fabsl(pivot) < 1e-4L ? -1 : pivot > 0;
}

int main(int argc, char** argv)
{
    const long iterations = argc > 1 ? atol(argv[1]) : 1000;
    long it, code;
    rng_state = 0x9E3779B97F4A7C15ULL ^ (unsigned long long)(argc > 2 ? atol(argv[2]) : 1);
    for (it = 0; it < iterations; ++it) {
        trackslip_est est, before;
        trackslip_params p = {0.65f, 0.35f, 0.8f, 0.0608f, 0.0f};
        trackslip_est_noise noise;
        trackslip_real s0[NS], P0[NP];
        int rc, k, j, verdict;
        /* no slip, no bias, the pose known to 1 cm; each slip factor to 0.2 */
        memset(&noise, 0, sizeof noise);
        memset(P0, 0, sizeof P0);
        noise.sigma_gyro = 0.005f;
        for (j = 0; j < 3; ++j) noise.sigma_pose[j] = 0.01f;
#if TRACKSLIP_EST_SPEED_NOISE
        noise.sigma_xi = 1.0f;
#endif
        for (j = 0, k = 0; j < NS; k += NS - j, ++j) {
            noise.q[j] = 1e-6f;
            s0[j] = 0;
            P0[k] = 1e-4f;
        }
        for (j = 0; j < N_POSITIVE; ++j) {
            const int at = positive[j];
            noise.q[at] = 1e-4f;
            s0[at] = 1;
            P0[at * NS - at * (at - 1) / 2] = 0.04f;
        }
        if (chance(30)) {
            switch (rnd() % 5u) {
            case 0: p.m = value(0, 1, 60); break;
            case 1: fill(noise.q, NS, 0, 1e-3, 20); break;
            case 2: noise.sigma_pose[rnd() % 3u] = value(-0.1, 0.1, 50); break;
#if TRACKSLIP_EST_SPEED_NOISE
            case 3: noise.sigma_xi = value(-1, 2, 50); break;
#endif
            default: fill(s0, NS, -1, 2, 10); P0[rnd() % (unsigned)NP] = value(-1, 1, 50); break;
            }
        }
        rc = trackslip_est_init(&est, &p, &noise, s0, P0);
        tally(rc);
        verdict = valid_init(&p, &noise, s0, P0);
        if (verdict >= 0 && (rc == TRACKSLIP_OK) != verdict) mismatch("init verdict", it, rc);
        if (chance(2)) {
            rc = trackslip_est_init(0, &p, &noise, s0, P0);
            if (rc != TRACKSLIP_E_NULL) mismatch("init of NULL", it, rc);
        }
        if (rc != TRACKSLIP_OK) continue;
        for (k = 0; k < 20; ++k) {
            trackslip_real xi[2], z[3], q[3] = {7, 7, 7}, eta[2] = {7, 7}, a[TRACKSLIP_EST_NA];
            int written = 0, negative = 0, d;
            for (j = 0; j < TRACKSLIP_EST_NA; ++j) a[j] = 7;
            const unsigned call = rnd() % 4u;
            fill(xi, 2, -10, 10, 5);
            fill(z, 3, -5, 5, 5);
            memcpy(&before, &est, sizeof est);
            switch (call) {
            case 0: rc = trackslip_est_predict(&est, chance(2) ? 0 : xi, value(1e-4, 0.1, 5)); break;
            case 1: rc = trackslip_est_update_gyro(&est, xi, value(-1, 1, 5)); break;
            case 2: rc = trackslip_est_update_pose(&est, chance(2) ? 0 : z, (uint32_t)(k + (int)(rnd() % 5u) - 2)); break;
            default: rc = trackslip_est_output(&est, xi, q, eta, chance(50) ? a : 0); break;
            }
            tally(rc);
            if (rc != TRACKSLIP_OK) {
                before.status = est.status;
                if (memcmp(&before, &est, sizeof est) != 0) mismatch("a failed call changed the estimator", it, rc);
                for (j = 0; j < TRACKSLIP_EST_NA; ++j) written |= a[j] != 7;
                if (q[0] != 7 || eta[0] != 7 || written) mismatch("a failed output wrote", it, rc);
                if (call != 3 && est.status != rc) mismatch("status", it, rc);
                break;
            }
            ++successes;
            for (j = 0, d = 0; j < NS; d += NS - j, ++j) negative |= est.state.P[d] < 0;
            if (!(finite_all(est.state.s, NS) && finite_all(est.state.P, NP)) || negative) {
                mismatch("a successful call left a state not finite or a negative variance", it, rc);
            }
        }
    }
    printf("fuzz iterations=%ld mismatches=%ld ok=%ld", iterations, mismatches, successes);
    for (code = 0; code < N_CODES; ++code) {
        if (counts[code]) printf(" %ld=%ld", -code, counts[code]);
    }
    printf("\n");
    return mismatches != 0;
}
