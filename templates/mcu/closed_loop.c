/* Closed-loop test firmware: a scenario of the paper run on the MCU in float32.
 *
 * Every period dt (closed_loop_config.h): the wheel-speed sensor reads the plant's body
 * velocity at the true slip (trackslip_body_velocity), trackslip_ctl_step with the law
 * CL_LAW computes the torque (held over the period) and advances the estimates (a_hat,
 * and theta_hat under the corrected law), the plant (trackslip_plant_ode) is
 * integrated over the period by RK4, and trackslip_ref_step advances the reference.
 * Every kernel and the whole controller run in float32; only the plant's state is kept
 * in double (plant_step).
 *
 * Output lines (parsed by trackslip_gen.mcu.closed_loop), float values as the hex of
 * their IEEE bits:
 *   @sample <k> <a_hat> <theta_hat> <e1> ... <e5> <tau_L> <tau_R>   at each CL_SAMPLES
 *                                          step k, before the step updates the estimates
 *   @final <k> <X> <Y> <psi> <omega_L> <omega_R> <a_hat> <theta_hat>
 *   @trackslip stack_step <bytes>                        painted stack of one API step
 * Instruction-count regions (one marker pair each): every API step; every
 * CL_COUNT_EVERY-th step, the same kernel call the step makes (its arguments from
 * trackslip_kernel_calls.h, rendered from the API's own table), and, when CL_CASADI, CasADi's
 * own generated controller on the same inputs.  Exit status 0, or 1 when a call fails.
 */
#include <stdio.h>
#include <string.h>

#include "closed_loop_config.h"
#include "trackslip_controller.h"
#include "trackslip_mcu.h"
#include "trackslip_model.h"
#include "trackslip_kernel_calls.h"

#if CL_CASADI
int casadi_trackslip_controller(const float** arg, float** res, long long int* iw, float* w, int mem);
#endif

TRACKSLIP_DEFINE_MARKER(trackslip_kernel_begin)
TRACKSLIP_DEFINE_MARKER(trackslip_kernel_end)
TRACKSLIP_DEFINE_MARKER(trackslip_casadi_begin)
TRACKSLIP_DEFINE_MARKER(trackslip_casadi_end)

static unsigned long bits(float x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return (unsigned long)u;
}

/* eta = T(i) xi, the velocity sensor. */
static void body_velocity(const float xi[2], float slip, const float p[4], float eta[2])
{
    const float* arg[trackslip_body_velocity_SZ_ARG] = {xi, &slip, p};
    float* res[trackslip_body_velocity_SZ_RES] = {eta};
    trackslip_body_velocity(arg, res, 0, 0, 0);
}

static void plant_ode(const float x[5], const float tau[2], float slip, const float p[4],
                      float xdot[5])
{
    const float* arg[trackslip_plant_ode_SZ_ARG] = {x, tau, &slip, p};
    float* res[trackslip_plant_ode_SZ_RES] = {xdot};
    trackslip_plant_ode(arg, res, 0, 0, 0);
}

/* One RK4 step of the plant under the held torque (the host simulation's tableau, rendered
 * into closed_loop_config.h) and, like its c_f32 backend, the state and the RK4 arithmetic
 * in double around the float32 kernel: the plant is the test rig, the controller under
 * test is float32. */
static void plant_step(double x[5], const float tau[2], float slip, const float p[4], double h)
{
    static const double step[CL_RK_STAGES] = CL_RK_STAGE_STEPS;
    float k[CL_RK_STAGES][5], stage[5];
    int s, j;
    for (s = 0; s < CL_RK_STAGES; ++s) {
        for (j = 0; j < 5; ++j) {
            stage[j] = (float)(s == 0 ? x[j] : x[j] + step[s] * h * (double)k[s - 1][j]);
        }
        plant_ode(stage, tau, slip, p, k[s]);
    }
    for (j = 0; j < 5; ++j) x[j] = x[j] + CL_RK_INCREMENT(h, k, j);
}

static void count_kernels(const trackslip_ctl* ctl, const float x[5], const float eta[2],
                          const trackslip_reference* ref)
{
#if CL_CASADI
    float casadi_w[CL_CASADI_SZ_W];
#define CL_SZ_ARG (CL_CASADI_SZ_ARG > CL_KERNEL_SZ_ARG ? CL_CASADI_SZ_ARG : CL_KERNEL_SZ_ARG)
#else
#define CL_SZ_ARG CL_KERNEL_SZ_ARG
#endif
    const float* arg[CL_SZ_ARG];
    float* res[CL_KERNEL_SZ_RES];
    float tau[2], rate[2], e[5];
    CL_KERNEL_ARGS(ctl, x, x + 3, eta, ref, arg, res, tau, rate, e);
    trackslip_kernel_begin();
    CL_KERNEL(arg, res, 0, 0, 0);
    trackslip_kernel_end();
#if CL_CASADI
    trackslip_casadi_begin();
    casadi_trackslip_controller(arg, res, 0, casadi_w, 0);
    trackslip_casadi_end();
#endif
}

static int failed(const char* what, long k, int rc)
{
    printf("closed loop: %s failed at step %ld: %s (%d)\n", what, k, trackslip_strerror(rc), rc);
    return 1;
}

int main(void)
{
    const trackslip_params params = CL_PARAMS;
    const trackslip_gains gains = CL_GAINS;
    const trackslip_limits limits = CL_LIMITS;
    trackslip_reference ref = CL_REFERENCE;
    double x[5] = CL_X0;
    trackslip_ctl ctl;
    float pose[5], eta[2], tau[2], e[5];
    int segment = 0, sample = 0;
    long k;
    int rc = trackslip_ctl_init(&ctl, CL_LAW, &params, &gains, &limits, CL_A_HAT0);
    if (rc != TRACKSLIP_OK) return failed("trackslip_ctl_init", 0, rc);
    for (k = 0; k < CL_STEPS; ++k) {
        const float a_hat = ctl.a_hat, theta_hat = ctl.theta_hat;
        const int sampled = sample < CL_N_SAMPLES && k == cl_samples[sample];
        uintptr_t top = 0;
        int j;
        for (j = 0; j < 5; ++j) pose[j] = (float)x[j];
        while (segment + 1 < CL_N_SEGMENTS && k >= cl_segment_start[segment + 1]) ++segment;
        body_velocity(pose + 3, cl_segment_slip[segment], ctl.p, eta);
        if (k % CL_COUNT_EVERY == 0) count_kernels(&ctl, pose, eta, &ref);
        if (k == 0) top = trackslip_stack_paint();
        trackslip_bench_begin();
        rc = trackslip_ctl_step(&ctl, pose, pose + 3, eta, &ref, CL_DT, tau, sampled ? e : 0);
        trackslip_bench_end();
        if (k == 0) trackslip_metric("stack_step", (long)trackslip_stack_used(top));
        if (rc != TRACKSLIP_OK) return failed("trackslip_ctl_step", k, rc);
        if (sampled) {
            printf("@sample %ld %08lx %08lx %08lx %08lx %08lx %08lx %08lx %08lx %08lx\n", k,
                   bits(a_hat), bits(theta_hat), bits(e[0]), bits(e[1]), bits(e[2]), bits(e[3]),
                   bits(e[4]), bits(tau[0]), bits(tau[1]));
            ++sample;
        }
        plant_step(x, tau, cl_segment_slip[segment], ctl.p, CL_DT_DOUBLE);
        rc = trackslip_ref_step(&ref, CL_DT);
        if (rc != TRACKSLIP_OK) return failed("trackslip_ref_step", k, rc);
    }
    printf("@final %ld %08lx %08lx %08lx %08lx %08lx %08lx %08lx\n", k, bits((float)x[0]),
           bits((float)x[1]), bits((float)x[2]), bits((float)x[3]), bits((float)x[4]),
           bits(ctl.a_hat), bits(ctl.theta_hat));
    return 0;
}
