/* Frama-C Eva harness of one entry point of the controller or the estimator API: the entry
 * (HARNESS_STEP, _PREDICT, _GYRO, _POSE or _OUTPUT), its header, its precision's IN and
 * every input's range over the envelope of `make prove` are harness.h's, which
 * trackslip_gen.certify.prove renders for each entry from templates/certify/harness.h.j2. */
#include "__fc_builtin.h"
#include "harness.h"

int main(void)
{
  const trackslip_params p = HARNESS_PARAMS;
#if defined(HARNESS_STEP)
  const trackslip_gains g = HARNESS_GAINS;
  const trackslip_limits limits = HARNESS_LIMITS;
  trackslip_ctl ctl;
  trackslip_reference ref;
  trackslip_real q[3];
  trackslip_real xi[2];
  trackslip_real eta[2];
  trackslip_real tau[2];
  trackslip_real e[5];
  trackslip_real dt;
  int j;
  int rc = trackslip_ctl_init(&ctl, HARNESS_LAW, &p, &g, &limits, HARNESS_A_HAT0);
  /*@ assert rc == TRACKSLIP_OK; */
  /* any state init accepts: the estimates anywhere in their intervals (the skid law's lumped
   * parameters within the envelope's) */
  ctl.a_hat = IN(ctl.a_min, ctl.a_max);
  ctl.theta_hat = IN(ctl.theta_min, ctl.theta_max);
  for (j = 0; j < TRACKSLIP_N_A_HAT_LR; ++j) {
    ctl.a_hat_lr[j] = IN(ctl.a_min, ctl.a_max);
  }
  for (j = 0; j < TRACKSLIP_N_P_HAT; ++j) {
    ctl.p_hat[j] = IN(HARNESS_P_HAT_MIN, HARNESS_P_HAT_MAX);
  }
  HARNESS_INPUTS
  rc = trackslip_ctl_step(&ctl, q, xi, eta, &ref, dt, tau, e);
  /*@ assert rc == TRACKSLIP_OK || rc == TRACKSLIP_E_OUTPUT; */
  if (rc == TRACKSLIP_OK) {
    /*@ assert \is_finite(tau[0]) && \is_finite(tau[1]) && \is_finite(ctl.a_hat) && \is_finite(ctl.theta_hat); */
    /*@ assert -ctl.tau_max <= tau[0] <= ctl.tau_max && -ctl.tau_max <= tau[1] <= ctl.tau_max; */
    /*@ assert ctl.a_min <= ctl.a_hat <= ctl.a_max; */
    /*@ assert ctl.theta_min <= ctl.theta_hat <= ctl.theta_max; */
    for (j = 0; j < TRACKSLIP_N_A_HAT_LR; ++j) {
      /*@ assert ctl.a_min <= ctl.a_hat_lr[j] <= ctl.a_max; */
    }
    for (j = 0; j < TRACKSLIP_N_P_HAT; ++j) {
      /*@ assert \is_finite(ctl.p_hat[j]); */
    }
    Frama_C_show_each_ok(rc, tau[0], tau[1], ctl.a_hat, ctl.theta_hat);
  }
  Frama_C_show_each_rc(rc);
#else
  const trackslip_est_noise noise = HARNESS_NOISE;
  const trackslip_real s0[TRACKSLIP_EST_NS] = HARNESS_S0;
  const trackslip_real P0[TRACKSLIP_EST_NP] = HARNESS_P0;
  trackslip_est est;
  trackslip_real xi[2];
  trackslip_real q[3];
  trackslip_real eta[2];
  trackslip_real a_hat;
  trackslip_real z_gyro;
  trackslip_real z[3];
  trackslip_real dt;
  int j;
  int rc = trackslip_est_init(&est, &p, &noise, s0, P0);
  /*@ assert rc == TRACKSLIP_OK; */
  HARNESS_INPUTS
  for (j = 0; j < TRACKSLIP_EST_NP; ++j) {
    est.state.P[j] = IN(HARNESS_P_MIN, HARNESS_P_MAX);
  }
  HARNESS_CALL_INPUTS
#if defined(HARNESS_PREDICT)
  rc = trackslip_est_predict(&est, xi, dt);
#elif defined(HARNESS_GYRO)
  rc = trackslip_est_update_gyro(&est, xi, z_gyro);
#elif defined(HARNESS_POSE)
  rc = trackslip_est_update_pose(&est, z, 1u);
#else
  rc = trackslip_est_output(&est, xi, q, eta, &a_hat);
#endif
  /*@ assert rc == TRACKSLIP_OK || rc == TRACKSLIP_E_OUTPUT; */
  if (rc == TRACKSLIP_OK) {
#if defined(HARNESS_OUTPUT)
    /*@ assert \is_finite(q[0]) && \is_finite(q[1]) && \is_finite(q[2]) && \is_finite(eta[0]) && \is_finite(eta[1]) && \is_finite(a_hat); */
    Frama_C_show_each_ok(rc, a_hat);
#else
    /*@ assert HARNESS_STATE_FINITE; */
    Frama_C_show_each_ok(rc, est.state.s[3]);
#endif
  }
  Frama_C_show_each_rc(rc);
  (void)dt;
#endif
  return 0;
}
