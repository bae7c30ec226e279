/* Fuzzer of the controller API (generated/c or generated/c_f32), for sanitizer builds.
 *
 *   fuzz_api ITERATIONS SEED
 *
 * Each iteration calls trackslip_ctl_init, trackslip_ctl_step or trackslip_ref_step (or a
 * step on a controller that was never initialised) with random and adversarial values:
 * NaN, +-Inf, the largest finite value, huge, denormal, +-0, NULL pointers, unknown laws,
 * the estimates at their bounds, for every law.  The documented outcome is computed
 * independently (the validation order of the header; for valid inputs, the law's kernel
 * called directly with the arguments of trackslip_kernel_calls.h, which
 * trackslip_gen.api renders from the table the step is rendered from), and checked: the
 * return value, that an error leaves the controller (but its status), tau and e untouched,
 * and that a success writes what the kernel, Euler and the projection of each estimate
 * give.  Prints one line
 *   fuzz iterations=N mismatches=M law<n>=<steps> ... <code>=<count> ...
 * and exits 0 when M is 0. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_rng.h"

#include "trackslip_controller.h"
#include "trackslip_model.h"
#include "trackslip_kernel_calls.h"

#define N_CODES (1 - TRACKSLIP_E_OUTPUT) /* the controller's codes */
#define MAX(a, b) ((a) > (b) ? (a) : (b))
#define SZ_ARG MAX(MAX(trackslip_controller_SZ_ARG, trackslip_controller_corrected_SZ_ARG), \
                   trackslip_controller_skid_SZ_ARG)
#define SZ_RES MAX(MAX(trackslip_controller_SZ_RES, trackslip_controller_corrected_SZ_RES), \
                   trackslip_controller_skid_SZ_RES)
#define REAL_MAX (sizeof(trackslip_real) == sizeof(float) ? (trackslip_real)FLT_MAX : (trackslip_real)DBL_MAX)
#define REAL_TINY (sizeof(trackslip_real) == sizeof(float) ? (trackslip_real)1e-40f : (trackslip_real)4e-320)

static long mismatches;
static long counts[N_CODES];
static long law_steps[TRACKSLIP_N_LAWS]; /* valid steps per law */


static trackslip_real uniform(double lo, double hi)
{
    return (trackslip_real)(lo + (hi - lo) * (rnd() / 4294967296.0));
}

/* An adversarial value: NaN, infinities, extremes, denormals, zeros. */
static trackslip_real special(void)
{
    switch (rnd() % 12u) {
    case 0: return (trackslip_real)NAN;
    case 1: return -(trackslip_real)NAN;
    case 2: return (trackslip_real)INFINITY;
    case 3: return -(trackslip_real)INFINITY;
    case 4: return REAL_MAX;
    case 5: return -REAL_MAX;
    case 6: return (trackslip_real)1e30f;
    case 7: return REAL_TINY;
    case 8: return -REAL_TINY;
    case 9: return (trackslip_real)0;
    case 10: return -(trackslip_real)0;
    default: return (trackslip_real)-1;
    }
}

static trackslip_real maybe(double lo, double hi, unsigned percent_special)
{
    return chance(percent_special) ? special() : uniform(lo, hi);
}

static int finite_all(const trackslip_real* x, int n)
{
    int j;
    for (j = 0; j < n; ++j) {
        if (!isfinite(x[j])) return 0;
    }
    return 1;
}

static void mismatch(const char* what, long iteration, int rc, int expected)
{
    if (mismatches < 20) {
        fprintf(stderr, "mismatch at iteration %ld: %s: returned %d, expected %d\n", iteration,
                what, rc, expected);
    }
    ++mismatches;
}

static void tally(int code)
{
    if (code <= 0 && code > -N_CODES) ++counts[-code];
}

static trackslip_params random_params(unsigned percent_special)
{
    trackslip_params p;
    p.b = maybe(0.2, 1.5, percent_special);
    p.r = maybe(0.05, 0.6, percent_special);
    p.m = maybe(0.2, 50, percent_special);
    p.I = maybe(0.01, 5, percent_special);
    p.d = chance(10) ? 0 : maybe(0, 0.5, percent_special);
    return p;
}

static trackslip_gains random_gains(unsigned percent_special)
{
    trackslip_gains g;
    g.k1 = maybe(0.5, 20, percent_special);
    g.k2 = maybe(0.5, 20, percent_special);
    g.k3 = maybe(0.5, 20, percent_special);
    g.k4 = maybe(0.5, 20, percent_special);
    g.gamma = maybe(0.5, 20, percent_special);
    g.gamma2 = maybe(0.01, 20, percent_special);
    g.gamma_p = maybe(0.01, 20, percent_special);
    g.kappa = chance(10) ? 0 : maybe(0.01, 20, percent_special);
    return g;
}

static int positive(trackslip_real x) { return isfinite(x) && x > 0; }

/* The code trackslip_ctl_init must return: the first failing check in the header's order. */
static int expected_init(int32_t law, const trackslip_params* p, const trackslip_gains* g,
                         const trackslip_limits* l, trackslip_real a0)
{
    if (!p || !g || !l) return TRACKSLIP_E_NULL;
    if (law != TRACKSLIP_LAW_DERIVED && law != TRACKSLIP_LAW_CORRECTED && law != TRACKSLIP_LAW_SKID) {
        return TRACKSLIP_E_LAW;
    }
    if (!positive(p->b)) return TRACKSLIP_E_B;
    if (!positive(p->r)) return TRACKSLIP_E_R;
    if (!positive(p->m)) return TRACKSLIP_E_M;
    if (!positive(p->I)) return TRACKSLIP_E_I;
    if (law == TRACKSLIP_LAW_SKID && !(isfinite(p->d) && p->d >= 0)) return TRACKSLIP_E_D; /* 0: the origin */
    if (!positive(g->k1)) return TRACKSLIP_E_K1;
    if (!positive(g->k2)) return TRACKSLIP_E_K2;
    if (!positive(g->k3)) return TRACKSLIP_E_K3;
    if (!positive(g->k4)) return TRACKSLIP_E_K4;
    if (!(isfinite(g->gamma) && g->gamma >= 0)) return TRACKSLIP_E_GAMMA; /* 0: no adaptation */
    if (law == TRACKSLIP_LAW_CORRECTED && !(isfinite(g->gamma2) && g->gamma2 >= 0)) return TRACKSLIP_E_GAMMA2;
    if (law == TRACKSLIP_LAW_SKID && !(isfinite(g->gamma_p) && g->gamma_p >= 0)) return TRACKSLIP_E_GAMMA_P;
    if (law == TRACKSLIP_LAW_SKID && !(isfinite(g->kappa) && g->kappa >= 0)) return TRACKSLIP_E_KAPPA;
    /* the skid law's inner track brakes in a turn: a >= 0.5, the others' a >= 1 */
    if (!(isfinite(l->a_min) && l->a_min >= (law == TRACKSLIP_LAW_SKID ? 0.5 : 1))) return TRACKSLIP_E_A_MIN;
    if (!(isfinite(l->a_max) && l->a_max > l->a_min)) return TRACKSLIP_E_A_MAX;
    if (!(isfinite(l->tau_max) && l->tau_max >= 0)) return TRACKSLIP_E_TAU_MAX;
    if (!(isfinite(a0) && a0 >= l->a_min && a0 <= l->a_max)) return TRACKSLIP_E_A_HAT;
    return TRACKSLIP_OK;
}

/* A law: mostly one of the three, sometimes an unknown value. */
static int32_t random_law(void)
{
    static const int32_t unknown[] = {-1, 3, 4, 0x7FFFFFFF, -0x7FFFFFFF - 1};
    if (chance(95)) return (int32_t)(rnd() % (unsigned)TRACKSLIP_N_LAWS);
    return unknown[rnd() % 5u];
}

static int all_equal(const trackslip_real* x, int n, trackslip_real value)
{
    int j;
    for (j = 0; j < n; ++j) {
        if (x[j] != value) return 0;
    }
    return 1;
}

/* Whether init filled ctl with exactly the validated values: the parameters and gains the
 * law reads, in the order of their structs, then zeros (the header's layout). */
static int init_copied(const trackslip_ctl* c, int32_t law, const trackslip_params* p,
                       const trackslip_gains* g, const trackslip_limits* l, trackslip_real a0)
{
    const int skid = law == TRACKSLIP_LAW_SKID;
    const trackslip_real sixth = law == TRACKSLIP_LAW_CORRECTED ? g->gamma2 : skid ? g->gamma_p : 0;
    const trackslip_real want_p[] = {p->b, p->r, p->m, p->I, skid ? p->d : 0};
    const trackslip_real want_gains[] = {g->k1, g->k2, g->k3, g->k4, g->gamma, sixth, skid ? g->kappa : 0, 0};
    const trackslip_real one = 1;
    return sizeof want_p == sizeof c->p && sizeof want_gains == sizeof c->gains &&
           memcmp(want_p, c->p, sizeof c->p) == 0 && memcmp(want_gains, c->gains, sizeof c->gains) == 0 &&
           all_equal(c->a_hat_lr, TRACKSLIP_N_A_HAT_LR, a0) &&
           all_equal(c->a_hat_lr_dot, TRACKSLIP_N_A_HAT_LR, 0) &&
           all_equal(c->p_hat, TRACKSLIP_N_P_HAT, 0) && all_equal(c->p_hat_dot, TRACKSLIP_N_P_HAT, 0) &&
           c->a_min == l->a_min && c->a_max == l->a_max && c->tau_max == l->tau_max &&
           c->theta_min == one / l->a_max && c->theta_max == one / l->a_min && c->a_hat == a0 &&
           c->a_hat_dot == 0 && c->theta_hat == one / a0 && c->theta_hat_dot == 0 &&
           c->law == law && c->magic == TRACKSLIP_CTL_MAGIC && c->theta_hat >= c->theta_min &&
           c->theta_hat <= c->theta_max;
}

static void fuzz_init(long it)
{
    const unsigned bad = chance(50) ? 0u : 8u;
    const int32_t law = random_law();
    trackslip_params p = random_params(bad);
    trackslip_gains g = random_gains(bad);
    trackslip_limits l;
    trackslip_real a0;
    trackslip_ctl ctl;
    int rc, expected;
    switch (rnd() % 4u) {
    case 0: l.a_min = special(); break;
    case 1: l.a_min = uniform(0.3, 1.0); break; /* the skid law takes a_min >= 0.5 */
    default: l.a_min = uniform(1.0, 3.0);
    }
    switch (rnd() % 4u) {
    case 0: l.a_max = special(); break;
    case 1: l.a_max = chance(50) ? l.a_min : l.a_min - (trackslip_real)0.1; break;
    default: l.a_max = l.a_min + uniform(0.01, 5.0);
    }
    l.tau_max = chance(80) ? (chance(50) ? 0 : uniform(0.1, 10)) : special();
    switch (rnd() % 6u) {
    case 0: a0 = l.a_min; break;
    case 1: a0 = l.a_max; break;
    case 2: a0 = special(); break;
    case 3: a0 = l.a_max + (trackslip_real)0.5; break;
    default: a0 = uniform(l.a_min, l.a_max);
    }
    memset(&ctl, 0xA5, sizeof ctl);
    if (chance(2)) {
        if (trackslip_ctl_init(0, law, &p, &g, &l, a0) != TRACKSLIP_E_NULL) mismatch("init NULL ctl", it, 0, -1);
        tally(TRACKSLIP_E_NULL);
        return;
    }
    {
        const trackslip_params* pp = chance(2) ? 0 : &p;
        const trackslip_gains* gp = chance(2) ? 0 : &g;
        const trackslip_limits* lp = chance(2) ? 0 : &l;
        expected = expected_init(law, pp, gp, lp, a0);
        rc = trackslip_ctl_init(&ctl, law, pp, gp, lp, a0);
    }
    tally(expected);
    if (rc != expected || ctl.status != expected) mismatch("init", it, rc, expected);
    if (expected == TRACKSLIP_OK) {
        if (!init_copied(&ctl, law, &p, &g, &l, a0)) mismatch("init copy", it, rc, expected);
    } else {
        const trackslip_real q[3] = {0, 0, 0}, xi[2] = {0, 0}, eta[2] = {0, 0};
        trackslip_reference ref;
        trackslip_real tau[2];
        memset(&ref, 0, sizeof ref);
        if (trackslip_ctl_step(&ctl, q, xi, eta, &ref, (trackslip_real)0.001, tau, 0) !=
            TRACKSLIP_E_NOT_INIT) {
            mismatch("step after a failed init", it, rc, TRACKSLIP_E_NOT_INIT);
        }
    }
}

/* A valid controller of the law with a_hat anywhere in its bounds, often on them, and
 * theta_hat (corrected law) too. */
static void valid_controller(trackslip_ctl* ctl, int32_t law)
{
    const trackslip_params p = random_params(0);
    const trackslip_gains g = random_gains(0);
    trackslip_limits l;
    trackslip_real a0;
    l.a_min = chance(50) ? 1 : uniform(1, 2);
    l.a_max = l.a_min + uniform(0.01, 5);
    l.tau_max = chance(50) ? 0 : uniform(0.01, 5);
    switch (rnd() % 3u) {
    case 0: a0 = l.a_min; break;
    case 1: a0 = l.a_max; break;
    default: a0 = uniform(l.a_min, l.a_max);
    }
    if (trackslip_ctl_init(ctl, law, &p, &g, &l, a0) != TRACKSLIP_OK) {
        fprintf(stderr, "valid init failed\n");
        exit(2);
    }
    if (law == TRACKSLIP_LAW_CORRECTED) { /* theta_hat = 1/a_hat0 by init; move it (as steps would) */
        switch (rnd() % 4u) {
        case 0: ctl->theta_hat = ctl->theta_min; break;
        case 1: ctl->theta_hat = ctl->theta_max; break;
        case 2: ctl->theta_hat = uniform(ctl->theta_min, ctl->theta_max); break;
        default: break;
        }
        if (ctl->theta_hat < ctl->theta_min) ctl->theta_hat = ctl->theta_min;
        if (ctl->theta_hat > ctl->theta_max) ctl->theta_hat = ctl->theta_max;
    }
    if (law == TRACKSLIP_LAW_SKID) { /* both tracks' a_hat_lr = a_hat0, p_hat = 0 by init: move them */
        int j;
        for (j = 0; j < TRACKSLIP_N_A_HAT_LR; ++j) {
            switch (rnd() % 4u) {
            case 0: ctl->a_hat_lr[j] = ctl->a_min; break;
            case 1: ctl->a_hat_lr[j] = ctl->a_max; break;
            case 2: ctl->a_hat_lr[j] = uniform(ctl->a_min, ctl->a_max); break;
            default: break;
            }
            if (ctl->a_hat_lr[j] > ctl->a_max) ctl->a_hat_lr[j] = ctl->a_max;
        }
        for (j = 0; j < TRACKSLIP_N_P_HAT; ++j) {
            if (chance(70)) ctl->p_hat[j] = uniform(-5, 5);
        }
    }
}

/* How many rates the law's kernel returns. */
static int n_rates(int32_t law)
{
    return law == TRACKSLIP_LAW_SKID ? TRACKSLIP_N_RATES_SKID
         : law == TRACKSLIP_LAW_CORRECTED ? TRACKSLIP_N_RATES_CORRECTED : TRACKSLIP_N_RATES_DERIVED;
}

/* The law's kernel on the step's inputs (the arguments of trackslip_kernel_calls.h). */
static void law_kernel(const trackslip_ctl* ctl, const trackslip_real q[3],
                       const trackslip_real xi[2], const trackslip_real eta[2],
                       const trackslip_reference* ref, trackslip_real tau[2],
                       trackslip_real rate[TRACKSLIP_N_RATES_MAX], trackslip_real e[5])
{
    const trackslip_real* arg[SZ_ARG];
    trackslip_real* res[SZ_RES];
    memset(rate, 0, TRACKSLIP_N_RATES_MAX * sizeof rate[0]);
    if (ctl->law == TRACKSLIP_LAW_SKID) {
        trackslip_kernel_args_skid(ctl, q, xi, eta, ref, arg, res, tau, rate, e);
        TRACKSLIP_KERNEL_SKID(arg, res, 0, 0, 0);
    } else if (ctl->law == TRACKSLIP_LAW_CORRECTED) {
        trackslip_kernel_args_corrected(ctl, q, xi, eta, ref, arg, res, tau, rate, e);
        TRACKSLIP_KERNEL_CORRECTED(arg, res, 0, 0, 0);
    } else {
        trackslip_kernel_args_derived(ctl, q, xi, eta, ref, arg, res, tau, rate, e);
        TRACKSLIP_KERNEL_DERIVED(arg, res, 0, 0, 0);
    }
}

static trackslip_real clamp(trackslip_real x, trackslip_real lo, trackslip_real hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

static void fuzz_step(long it)
{
    const double angle = chance(10) ? 1e4 : 30;
    const unsigned bad = chance(50) ? 0u : 4u;
    trackslip_ctl ctl, before;
    trackslip_reference ref;
    trackslip_real q[3], xi[2], eta[2], dt, tau[2], e[5], tau0[2], e0[5];
    trackslip_real k_tau[2], k_rate[TRACKSLIP_N_RATES_MAX], k_e[5];
    int j, rc, expected;
    const int32_t law = (int32_t)(rnd() % (unsigned)TRACKSLIP_N_LAWS);
    const trackslip_real *qp, *xip, *etap;
    const trackslip_reference* refp;
    trackslip_real *taup, *ep;
    valid_controller(&ctl, law);
    q[0] = maybe(-50, 50, bad); q[1] = maybe(-50, 50, bad); q[2] = maybe(-angle, angle, bad);
    xi[0] = maybe(-20, 20, bad); xi[1] = maybe(-20, 20, bad);
    eta[0] = maybe(-3, 3, bad); eta[1] = maybe(-3, 3, bad);
    ref.qr[0] = maybe(-50, 50, bad); ref.qr[1] = maybe(-50, 50, bad);
    ref.qr[2] = maybe(-angle, angle, bad);
    for (j = 0; j < 2; ++j) ref.eta_r[j] = maybe(-2, 2, bad);
    for (j = 0; j < 2; ++j) ref.deta_r[j] = maybe(-2, 2, bad);
    for (j = 0; j < 3; ++j) ref.qr_carry[j] = maybe(-1e-6, 1e-6, bad); /* not read by a step */
    dt = chance(80) ? uniform(1e-4, 1e-2) : special();
    for (j = 0; j < 2; ++j) tau0[j] = tau[j] = (trackslip_real)12345;
    for (j = 0; j < 5; ++j) e0[j] = e[j] = (trackslip_real)-777;
    qp = chance(1) ? 0 : q;
    xip = chance(1) ? 0 : xi;
    etap = chance(1) ? 0 : eta;
    refp = chance(1) ? 0 : &ref;
    taup = chance(1) ? 0 : tau;
    ep = chance(50) ? 0 : e;
    if (!qp || !xip || !etap || !refp || !taup) {
        expected = TRACKSLIP_E_NULL;
    } else if (!positive(dt)) {
        expected = TRACKSLIP_E_DT;
    } else if (!finite_all(q, 3)) {
        expected = TRACKSLIP_E_Q;
    } else if (!finite_all(xi, 2)) {
        expected = TRACKSLIP_E_XI;
    } else if (!finite_all(eta, 2)) {
        expected = TRACKSLIP_E_ETA;
    } else if (!(finite_all(ref.qr, 3) && finite_all(ref.eta_r, 2) && finite_all(ref.deta_r, 2))) {
        expected = TRACKSLIP_E_REF;
    } else {
        law_kernel(&ctl, q, xi, eta, &ref, k_tau, k_rate, k_e);
        expected = finite_all(k_tau, 2) && finite_all(k_rate, n_rates(law)) ? TRACKSLIP_OK
                                                                            : TRACKSLIP_E_OUTPUT;
    }
    memcpy(&before, &ctl, sizeof ctl);
    rc = trackslip_ctl_step(&ctl, qp, xip, etap, refp, dt, taup, ep);
    tally(expected);
    if (rc != expected) mismatch("step", it, rc, expected);
    if (expected != TRACKSLIP_OK) {
        before.status = expected;
        if (memcmp(&before, &ctl, sizeof ctl) != 0) mismatch("step error changed the state", it, rc, expected);
        if (memcmp(tau, tau0, sizeof tau) != 0 || memcmp(e, e0, sizeof e) != 0) {
            mismatch("step error wrote tau or e", it, rc, expected);
        }
        return;
    }
    ++law_steps[law];
    {
        const int skid = law == TRACKSLIP_LAW_SKID;
        const trackslip_real a = skid ? before.a_hat
                                      : clamp(before.a_hat + dt * k_rate[0], before.a_min, before.a_max);
        const trackslip_real a_dot = skid ? before.a_hat_dot : k_rate[0];
        const trackslip_real theta = law == TRACKSLIP_LAW_CORRECTED
            ? clamp(before.theta_hat + dt * k_rate[1], before.theta_min, before.theta_max)
            : before.theta_hat;
        for (j = 0; j < 2; ++j) {
            trackslip_real t = k_tau[j];
            if (before.tau_max > 0) t = t > before.tau_max ? before.tau_max : (t < -before.tau_max ? -before.tau_max : t);
            if (tau[j] != t) mismatch("step torque", it, rc, expected);
        }
        if (ctl.a_hat != a || ctl.a_hat_dot != a_dot || ctl.status != TRACKSLIP_OK ||
            !(ctl.a_hat >= ctl.a_min && ctl.a_hat <= ctl.a_max)) {
            mismatch("step a_hat", it, rc, expected);
        }
        if (ctl.theta_hat != theta ||
            ctl.theta_hat_dot != (law == TRACKSLIP_LAW_CORRECTED ? k_rate[1] : before.theta_hat_dot) ||
            !(ctl.theta_hat >= ctl.theta_min && ctl.theta_hat <= ctl.theta_max)) {
            mismatch("step theta_hat", it, rc, expected);
        }
        for (j = 0; skid && j < TRACKSLIP_N_A_HAT_LR; ++j) {
            const trackslip_real a_k = clamp(before.a_hat_lr[j] + dt * k_rate[j], before.a_min, before.a_max);
            if (ctl.a_hat_lr[j] != a_k || ctl.a_hat_lr_dot[j] != k_rate[j]) mismatch("step a_hat_lr", it, rc, expected);
            before.a_hat_lr[j] = ctl.a_hat_lr[j]; before.a_hat_lr_dot[j] = ctl.a_hat_lr_dot[j];
        }
        for (j = 0; skid && j < TRACKSLIP_N_P_HAT; ++j) {
            const trackslip_real rate = k_rate[TRACKSLIP_N_A_HAT_LR + j];
            if (ctl.p_hat[j] != before.p_hat[j] + dt * rate || ctl.p_hat_dot[j] != rate) {
                mismatch("step p_hat", it, rc, expected);
            }
            before.p_hat[j] = ctl.p_hat[j]; before.p_hat_dot[j] = ctl.p_hat_dot[j];
        }
        /* nothing else changed: the configuration, the law, the magic */
        before.a_hat = ctl.a_hat; before.a_hat_dot = ctl.a_hat_dot;
        before.theta_hat = ctl.theta_hat; before.theta_hat_dot = ctl.theta_hat_dot;
        before.status = ctl.status;
        if (memcmp(&before, &ctl, sizeof ctl) != 0) mismatch("step changed the configuration", it, rc, expected);
        if (ep && memcmp(e, k_e, sizeof e) != 0) mismatch("step e", it, rc, expected);
        if (!ep && memcmp(e, e0, sizeof e) != 0) mismatch("step wrote e without being asked", it, rc, expected);
    }
}

static void fuzz_ref(long it)
{
    const unsigned bad = chance(50) ? 0u : 6u;
    trackslip_reference ref, before;
    trackslip_real dt;
    int j, rc, expected;
    for (j = 0; j < 3; ++j) ref.qr[j] = maybe(-1e3, 1e3, bad);
    for (j = 0; j < 2; ++j) ref.eta_r[j] = maybe(-2, 2, bad);
    for (j = 0; j < 2; ++j) ref.deta_r[j] = maybe(-2, 2, bad);
    for (j = 0; j < 3; ++j) ref.qr_carry[j] = maybe(-1e-6, 1e-6, bad);
    dt = chance(80) ? uniform(1e-4, 1e-2) : special();
    before = ref;
    if (chance(2)) {
        if (trackslip_ref_step(0, dt) != TRACKSLIP_E_NULL) mismatch("ref NULL", it, 0, -1);
        tally(TRACKSLIP_E_NULL);
        return;
    }
    if (!positive(dt)) {
        expected = TRACKSLIP_E_DT;
    } else if (!(finite_all(ref.qr, 3) && finite_all(ref.eta_r, 2) && finite_all(ref.deta_r, 2) &&
                 finite_all(ref.qr_carry, 3))) {
        expected = TRACKSLIP_E_REF;
    } else {
        expected = TRACKSLIP_OK; /* or TRACKSLIP_E_OUTPUT, checked below */
    }
    rc = trackslip_ref_step(&ref, dt);
    if (expected == TRACKSLIP_OK && rc == TRACKSLIP_E_OUTPUT) expected = rc;
    tally(expected);
    if (rc != expected) mismatch("ref step", it, rc, expected);
    if (rc != TRACKSLIP_OK && memcmp(&ref, &before, sizeof ref) != 0) mismatch("ref error changed ref", it, rc, expected);
    if (rc == TRACKSLIP_OK && !(finite_all(ref.qr, 3) && finite_all(ref.eta_r, 2) && finite_all(ref.qr_carry, 3))) {
        mismatch("ref step wrote a non-finite value", it, rc, expected);
    }
}

static void fuzz_uninitialised(long it)
{
    trackslip_ctl ctl, before;
    const trackslip_real q[3] = {0, 0, 0}, xi[2] = {1, 1}, eta[2] = {0, 0};
    trackslip_reference ref;
    trackslip_real tau[2] = {5, 5};
    int rc;
    memset(&ref, 0, sizeof ref);
    memset(&ctl, (int)(rnd() & 0xFFu), sizeof ctl);
    if (ctl.magic == TRACKSLIP_CTL_MAGIC) ctl.magic = 0;
    memcpy(&before, &ctl, sizeof ctl);
    rc = trackslip_ctl_step(&ctl, q, xi, eta, &ref, (trackslip_real)0.001, tau, 0);
    tally(TRACKSLIP_E_NOT_INIT);
    if (rc != TRACKSLIP_E_NOT_INIT || memcmp(&ctl, &before, sizeof ctl) != 0 || tau[0] != 5) {
        mismatch("uninitialised step", it, rc, TRACKSLIP_E_NOT_INIT);
    }
    if (trackslip_ctl_step(0, q, xi, eta, &ref, (trackslip_real)0.001, tau, 0) != TRACKSLIP_E_NULL) {
        mismatch("step NULL ctl", it, rc, TRACKSLIP_E_NULL);
    }
}

int main(int argc, char** argv)
{
    long n, it;
    int c;
    if (argc != 3) {
        fprintf(stderr, "usage: %s ITERATIONS SEED\n", argv[0]);
        return 2;
    }
    n = atol(argv[1]);
    rng_state = 0x9E3779B97F4A7C15ull ^ (unsigned long long)atol(argv[2]);
    for (it = 0; it < n; ++it) {
        const unsigned kind = rnd() % 100u;
        if (kind < 20) fuzz_init(it);
        else if (kind < 80) fuzz_step(it);
        else if (kind < 97) fuzz_ref(it);
        else fuzz_uninitialised(it);
    }
    printf("fuzz iterations=%ld mismatches=%ld", n, mismatches);
    for (c = 0; c < TRACKSLIP_N_LAWS; ++c) printf(" law%d=%ld", c, law_steps[c]);
    for (c = 0; c < N_CODES; ++c) printf(" %d=%ld", -c, counts[c]);
    printf("\n");
    return mismatches == 0 ? 0 : 1;
}
