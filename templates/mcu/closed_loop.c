/* Closed-loop test firmware: a scenario of the paper run on the MCU in float32.
 *
 * Every control period (closed_loop_config.h) the sampled loop of trackslip_sil.h, the same
 * text the host simulation runs with controller.period (trackslip_gen.sim.sil), samples
 * the plant (sil_measure: pose, wheel speeds and the body velocity, CL_DELAY periods late);
 * under SIL_ESTIMATED sil_estimate runs the slip estimator (trackslip_est) on the sensors
 * sampled from it and gives the controller its pose and velocity instead; then
 * trackslip_ctl_step with the law CL_LAW computes the torque (held over the period) and
 * advances the estimates, and sil_advance steps the reference (trackslip_ref_step) and
 * integrates the plant over the period. Every kernel, the controller and the estimator run
 * in float32; the plant's state and the sensors' noise are kept in double.
 *
 * Output lines (parsed by trackslip_gen.mcu.closed_loop), float values as the hex of
 * their IEEE bits:
 *   @sample <k> <a_hat> <theta_hat> <e1> ... <e5> <tau_L> <tau_R> <X> <Y> <psi> <a_hat_L>
 *           <a_hat_R>   at each CL_SAMPLES step k, before the step updates the estimates and
 *             the plant moves (e1..e3 of the true pose under SIL_ESTIMATED, as the host
 *             records them; a_hat_L, a_hat_R: ctl.a_hat_lr, the skid law's)
 *   @final <k> <X> <Y> <psi> <omega_L> <omega_R> <a_hat> <theta_hat>
 *   @trackslip stack_step <bytes>                        painted stack of one API step
 * Instruction-count regions (one marker pair each): every API step; every
 * CL_COUNT_EVERY-th step, the same kernel call the step makes (its arguments from
 * trackslip_kernel_calls.h, rendered from the API's own table), and, when CL_CASADI, CasADi's
 * own generated controller on the same inputs; under SIL_ESTIMATED each of sil_estimate's
 * estimator calls (SIL_ESTIMATOR_BEGIN/END: predict, update_gyro, update_pose, and output
 * with the certainty-equivalence trackslip_ctl_set_slip), the sensors' noise outside them.
 * Exit status 0, or 1 when a call fails.
 */
#include <math.h> /* trackslip_sil.h: the slip profile, the sensors' noise */
#include <stdio.h>
#include <string.h>

#include "closed_loop_config.h"
#include "trackslip_controller.h"
#include "trackslip_est.h"
#include "trackslip_mcu.h"
#include "trackslip_model.h"
#include "trackslip_kernel_calls.h"

/* The estimator's calls in sil_estimate, counted: cl_estimator_<call>_begin/_end. */
#define SIL_ESTIMATOR_BEGIN(call) cl_estimator_##call##_begin()
#define SIL_ESTIMATOR_END(call) cl_estimator_##call##_end()
TRACKSLIP_DEFINE_MARKER(cl_estimator_predict_begin)
TRACKSLIP_DEFINE_MARKER(cl_estimator_predict_end)
TRACKSLIP_DEFINE_MARKER(cl_estimator_update_gyro_begin)
TRACKSLIP_DEFINE_MARKER(cl_estimator_update_gyro_end)
TRACKSLIP_DEFINE_MARKER(cl_estimator_update_pose_begin)
TRACKSLIP_DEFINE_MARKER(cl_estimator_update_pose_end)
TRACKSLIP_DEFINE_MARKER(cl_estimator_output_begin)
TRACKSLIP_DEFINE_MARKER(cl_estimator_output_end)
#include "trackslip_sil.h"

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

static void count_kernels(const trackslip_ctl* ctl, const float x[SIL_SAMPLE_ETA], const float eta[SIL_NETA],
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
    float tau[SIL_NTAU], rate[TRACKSLIP_N_RATES_MAX], e[SIL_NE];
    CL_KERNEL_ARGS(ctl, x, x + SIL_SAMPLE_XI, eta, ref, arg, res, tau, rate, e);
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
    static const double segments[CL_N_SEGMENTS][SIL_NSEGMENT] = CL_SEGMENTS;
    static trackslip_real history[(CL_DELAY + 1) * SIL_NMEAS];
    static const double est_q[SIL_NEST] = CL_EST_Q, est_sigma0[SIL_NEST] = CL_EST_SIGMA0;
    const sil_plant plant = {.segments = &segments[0][0], .n_segments = CL_N_SEGMENTS,
                             .p = CL_PLANT_P, .period = CL_PERIOD, .substeps = CL_SUBSTEPS,
                             .delay = CL_DELAY, .velocity = CL_VELOCITY, .sensors = CL_SENSORS};
    sil_state state = {.x = CL_X0, .history = history}; /* the filter: sil_filter_init */
    trackslip_reference ref = CL_REFERENCE;
    trackslip_ctl ctl;
    float tau[SIL_NTAU], e[SIL_NE];
    int sample = 0;
    long k;
    int rc = trackslip_ctl_init(&ctl, CL_LAW, &params, &gains, &limits, CL_A_HAT0);
    if (rc != TRACKSLIP_OK) return failed("trackslip_ctl_init", 0, rc);
    if (plant.velocity == SIL_ESTIMATED) {
        rc = sil_filter_init(&plant, &state, &params, est_q, est_sigma0, CL_EST_SIGMA_XI, CL_EST_A_HAT0, CL_SEED);
        if (rc != TRACKSLIP_OK) return failed("trackslip_est_init", 0, rc);
    }
    for (k = 0; k < CL_STEPS; ++k) {
        const int sampled = sample < CL_N_SAMPLES && k == cl_samples[sample];
        const float* m = sil_measure(&plant, &state, &ctl, 0);
        float input[SIL_NMEAS], a_hat, theta_hat, a_hat_lr[2];
        uintptr_t top = 0;
        if (plant.velocity == SIL_ESTIMATED) {
            rc = sil_estimate(&plant, &state, &ctl, m, input);
            if (rc != TRACKSLIP_OK) return failed("the estimator", k, rc);
            m = input;
        }
        a_hat = ctl.a_hat; /* after certainty equivalence's set_slip, as the host records it */
        theta_hat = ctl.theta_hat;
        a_hat_lr[0] = ctl.a_hat_lr[0];
        a_hat_lr[1] = ctl.a_hat_lr[1];
        if (k % CL_COUNT_EVERY == 0) count_kernels(&ctl, m, m + SIL_SAMPLE_ETA, &ref);
        if (k == 0) top = trackslip_stack_paint();
        trackslip_bench_begin();
        rc = trackslip_ctl_step(&ctl, m, m + SIL_SAMPLE_XI, m + SIL_SAMPLE_ETA, &ref, CL_DT, tau, sampled ? e : 0);
        trackslip_bench_end();
        if (k == 0) trackslip_metric("stack_step", (long)trackslip_stack_used(top));
        if (rc != TRACKSLIP_OK) return failed("trackslip_ctl_step", k, rc);
        if (sampled && plant.velocity == SIL_ESTIMATED) sil_true_error(&state, &ref, e);
        if (sampled) {
            printf("@sample %ld %08lx %08lx %08lx %08lx %08lx %08lx %08lx %08lx %08lx %08lx %08lx "
                   "%08lx %08lx %08lx\n", k, bits(a_hat), bits(theta_hat), bits(e[0]), bits(e[1]),
                   bits(e[2]), bits(e[3]), bits(e[4]), bits(tau[0]), bits(tau[1]), bits((float)state.x[0]),
                   bits((float)state.x[1]), bits((float)state.x[2]), bits(a_hat_lr[0]), bits(a_hat_lr[1]));
            ++sample;
        }
        rc = sil_advance(&plant, &state, &ref, tau);
        if (rc != TRACKSLIP_OK) return failed("trackslip_ref_step", k, rc);
    }
    printf("@final %ld %08lx %08lx %08lx %08lx %08lx %08lx %08lx\n", k, bits((float)state.x[0]),
           bits((float)state.x[1]), bits((float)state.x[2]), bits((float)state.x[3]),
           bits((float)state.x[4]), bits(ctl.a_hat), bits(ctl.theta_hat));
    return 0;
}
