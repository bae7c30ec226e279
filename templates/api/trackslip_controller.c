#include <stdbool.h>
#include <stddef.h>
#include "trackslip_controller.h"
#include "trackslip_controller_wiring.h"

#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "trackslip_controller.c needs IEEE NaN and Inf: compile it without -ffast-math and -ffinite-math-only"
#endif

/* The controller API around the laws' kernels: each call checks its inputs, runs its kernel
 * through trackslip_controller_wiring.h (generated: the laws compiled in, their kernels'
 * arguments and work arrays, the update of their estimates) and takes the result only when
 * it is finite. */

/* The tests of finiteness (their own names: MISRA C:2012 rule 5.9).  x * 0 is +-0 for
 * finite x and NaN for NaN and +-Inf. */
static bool trackslip_finite(trackslip_real x) { return (x * TRACKSLIP_ZERO) == TRACKSLIP_ZERO; }

static bool trackslip_positive(trackslip_real x) { return (x > TRACKSLIP_ZERO) && trackslip_finite(x); }

/* The sum of x[j] * 0 is +-0 when every x[j] is finite, else NaN (no branch a value). */
static bool trackslip_all_finite(const trackslip_real* x, int n)
{
  trackslip_real sum = TRACKSLIP_ZERO;
  int j;
  for (j = 0; j < n; ++j) {
    sum += x[j] * TRACKSLIP_ZERO;
  }
  return sum == TRACKSLIP_ZERO;
}

/* The first invalid argument of trackslip_ctl_init (ctl and the pointers not NULL). */
static int trackslip_init_error(int32_t law, const trackslip_params* p,
                                const trackslip_gains* gains, const trackslip_limits* limits,
                                trackslip_real a_hat0)
{
  int rc;
  if (!trackslip_law_known(law)) {
    rc = TRACKSLIP_E_LAW;
  } else {
    rc = trackslip_config_error(law, p, gains);
  }
  if (rc != TRACKSLIP_OK) {
    /* the law, a parameter or a gain */
  } else if (!(trackslip_finite(limits->a_min) && (limits->a_min >= trackslip_a_min_floor(law)))) {
    rc = TRACKSLIP_E_A_MIN;
  } else if (!(trackslip_finite(limits->a_max) && (limits->a_max > limits->a_min))) {
    rc = TRACKSLIP_E_A_MAX;
  } else if (!(trackslip_finite(limits->tau_max) && (limits->tau_max >= TRACKSLIP_ZERO))) {
    rc = TRACKSLIP_E_TAU_MAX;
  } else if (!(trackslip_finite(a_hat0) && (a_hat0 >= limits->a_min) && (a_hat0 <= limits->a_max))) {
    rc = TRACKSLIP_E_A_HAT;
  } else {
    /* every argument is valid */
  }
  return rc;
}

int trackslip_ctl_init(trackslip_ctl* ctl, int32_t law, const trackslip_params* p,
                       const trackslip_gains* gains, const trackslip_limits* limits,
                       trackslip_real a_hat0)
{
  int rc = TRACKSLIP_E_NULL;
#if TRACKSLIP_HAS_LAW_SKID
  int j;
#endif
  if (ctl != NULL) {
    ctl->magic = 0u;
    if ((p != NULL) && (gains != NULL) && (limits != NULL)) {
      rc = trackslip_init_error(law, p, gains, limits, a_hat0);
    }
    if (rc == TRACKSLIP_OK) {
      trackslip_config_store(ctl, law, p, gains);
      ctl->a_min = limits->a_min;
      ctl->a_max = limits->a_max;
      ctl->tau_max = limits->tau_max;
      ctl->theta_min = TRACKSLIP_ONE / limits->a_max;
      ctl->theta_max = TRACKSLIP_ONE / limits->a_min;
      ctl->a_hat = a_hat0;
      ctl->a_hat_dot = TRACKSLIP_ZERO;
      ctl->theta_hat = TRACKSLIP_ONE / a_hat0;
      ctl->theta_hat_dot = TRACKSLIP_ZERO;
#if TRACKSLIP_HAS_LAW_SKID /* its estimates: set only in a build that has the law */
      for (j = 0; j < TRACKSLIP_N_A_HAT_LR; ++j) {
        ctl->a_hat_lr[j] = a_hat0;
        ctl->a_hat_lr_dot[j] = TRACKSLIP_ZERO;
      }
      for (j = 0; j < TRACKSLIP_N_P_HAT; ++j) {
        ctl->p_hat[j] = TRACKSLIP_ZERO;
        ctl->p_hat_dot[j] = TRACKSLIP_ZERO;
      }
#endif
      ctl->law = law;
      ctl->magic = TRACKSLIP_CTL_MAGIC;
    }
    ctl->status = rc;
  }
  return rc;
}

int trackslip_ctl_set_slip(trackslip_ctl* ctl, trackslip_real a_hat)
{
  int rc;
#if TRACKSLIP_HAS_LAW_SKID
  int j;
#endif
  if (ctl == NULL) {
    rc = TRACKSLIP_E_NULL;
  } else if (ctl->magic != TRACKSLIP_CTL_MAGIC) {
    rc = TRACKSLIP_E_NOT_INIT;
  } else {
    if (!(trackslip_finite(a_hat) && (a_hat >= ctl->a_min) && (a_hat <= ctl->a_max))) {
      rc = TRACKSLIP_E_A_HAT;
    } else {
      ctl->a_hat = a_hat;
      ctl->theta_hat = TRACKSLIP_ONE / a_hat;
#if TRACKSLIP_HAS_LAW_SKID
      for (j = 0; j < TRACKSLIP_N_A_HAT_LR; ++j) {
        ctl->a_hat_lr[j] = a_hat;
      }
#endif
      rc = TRACKSLIP_OK;
    }
    ctl->status = rc;
  }
  return rc;
}

/* Why a step's result is not finite: the first invalid input, else the result itself. */
static int trackslip_step_error(const trackslip_real q[3], const trackslip_real xi[2],
                                const trackslip_real eta[2], const trackslip_reference* ref,
                                trackslip_real dt)
{
  int rc;
  if (!trackslip_positive(dt)) {
    rc = TRACKSLIP_E_DT;
  } else if (!trackslip_all_finite(q, 3)) {
    rc = TRACKSLIP_E_Q;
  } else if (!trackslip_all_finite(xi, 2)) {
    rc = TRACKSLIP_E_XI;
  } else if (!trackslip_all_finite(eta, 2)) {
    rc = TRACKSLIP_E_ETA;
  } else if (!(trackslip_all_finite(ref->qr, 3) && trackslip_all_finite(ref->eta_r, 2) &&
               trackslip_all_finite(ref->deta_r, 2))) {
    rc = TRACKSLIP_E_REF;
  } else {
    rc = TRACKSLIP_E_OUTPUT;
  }
  return rc;
}

/* trackslip_ctl_step once ctl, the pointers and dt are checked: the law's torque, saturated,
 * and the tracking error. */
static int trackslip_step(trackslip_ctl* ctl, const trackslip_real q[3], const trackslip_real xi[2],
                          const trackslip_real eta[2], const trackslip_reference* ref,
                          trackslip_real dt, trackslip_real tau[2], trackslip_real e[5])
{
  trackslip_real torque[2];
  trackslip_real error_values[5];
  trackslip_real tau_l;
  trackslip_real tau_r;
  int rc = trackslip_law_step(ctl, q, xi, eta, ref, dt, torque, (e != NULL) ? error_values : NULL);
  if (rc == TRACKSLIP_OK) {
    tau_l = torque[0];
    tau_r = torque[1];
    if (ctl->tau_max > TRACKSLIP_ZERO) {
      const trackslip_real limit = ctl->tau_max;
      tau_l = (tau_l > limit) ? limit : ((tau_l < -limit) ? -limit : tau_l);
      tau_r = (tau_r > limit) ? limit : ((tau_r < -limit) ? -limit : tau_r);
    }
    tau[0] = tau_l;
    tau[1] = tau_r;
    if (e != NULL) {
      e[0] = error_values[0];
      e[1] = error_values[1];
      e[2] = error_values[2];
      e[3] = error_values[3];
      e[4] = error_values[4];
    }
  } else if (rc == TRACKSLIP_E_OUTPUT) {
    rc = trackslip_step_error(q, xi, eta, ref, dt);
  } else {
    /* an input's error, or TRACKSLIP_E_LAW: ctl was overwritten since its init */
  }
  ctl->status = rc;
  return rc;
}

int trackslip_ctl_step(trackslip_ctl* ctl, const trackslip_real q[3], const trackslip_real xi[2],
                       const trackslip_real eta[2], const trackslip_reference* ref,
                       trackslip_real dt, trackslip_real tau[2], trackslip_real e[5])
{
  int rc;
  if ((ctl == NULL) || (q == NULL) || (xi == NULL) || (eta == NULL) || (ref == NULL) || (tau == NULL)) {
    rc = TRACKSLIP_E_NULL;
    if (ctl != NULL) {
      ctl->status = rc;
    }
  } else if (ctl->magic != TRACKSLIP_CTL_MAGIC) {
    rc = TRACKSLIP_E_NOT_INIT;
  } else if (!(dt > TRACKSLIP_ZERO)) {
    rc = TRACKSLIP_E_DT;
    ctl->status = rc;
  } else {
    rc = trackslip_step(ctl, q, xi, eta, ref, dt, tau, e);
  }
  return rc;
}

/* The reference's values are all finite. */
static bool trackslip_ref_finite(const trackslip_reference* ref)
{
  return trackslip_all_finite(ref->qr, 3) && trackslip_all_finite(ref->eta_r, 2) &&
         trackslip_all_finite(ref->deta_r, 2) && trackslip_all_finite(ref->qr_carry, 3);
}

int trackslip_ref_step(trackslip_reference* ref, trackslip_real dt)
{
  static const trackslip_real stage[TRACKSLIP_RK_STAGES] = TRACKSLIP_RK_STEPS;
  const casadi_real* arg[TRACKSLIP_REF_SZ_ARG];
  casadi_real* res[TRACKSLIP_REF_SZ_RES];
  casadi_int iw[TRACKSLIP_REF_SZ_IW];
  casadi_real w[TRACKSLIP_REF_SZ_W];
  trackslip_real k[TRACKSLIP_RK_STAGES][3];
  trackslip_real qr[3];
  trackslip_real eta_r[2];
  trackslip_real carry[3];
  int s;
  int j;
  int rc = TRACKSLIP_OK;
  if (ref == NULL) {
    rc = TRACKSLIP_E_NULL;
  } else if (!trackslip_positive(dt)) {
    rc = TRACKSLIP_E_DT;
  } else if (!trackslip_ref_finite(ref)) {
    rc = TRACKSLIP_E_REF;
  } else {
    trackslip_ref_args(arg, qr, eta_r);
    for (s = 0; (s < TRACKSLIP_RK_STAGES) && (rc == TRACKSLIP_OK); ++s) {
      const trackslip_real h = stage[s] * dt;
      for (j = 0; j < 3; ++j) {
        qr[j] = (s == 0) ? ref->qr[j] : (ref->qr[j] + (h * k[s - 1][j]));
      }
      for (j = 0; j < 2; ++j) {
        eta_r[j] = ref->eta_r[j] + (h * ref->deta_r[j]);
      }
      res[0] = k[s];
      if (TRACKSLIP_REF_KERNEL(arg, res, iw, w, 0) != 0) {
        rc = TRACKSLIP_E_OUTPUT;
      }
    }
  }
  if (rc == TRACKSLIP_OK) {
    for (j = 0; j < 3; ++j) {
      /* Kahan: add the increment less the last rounding error, keep this one's. */
      const trackslip_real increment = trackslip_rk_increment(k, j, dt) - ref->qr_carry[j];
      qr[j] = ref->qr[j] + increment;
      carry[j] = (qr[j] - ref->qr[j]) - increment;
    }
    for (j = 0; j < 2; ++j) {
      eta_r[j] = ref->eta_r[j] + (dt * ref->deta_r[j]);
    }
    if (!(trackslip_all_finite(qr, 3) && trackslip_all_finite(eta_r, 2) && trackslip_all_finite(carry, 3))) {
      rc = TRACKSLIP_E_OUTPUT;
    } else {
      for (j = 0; j < 3; ++j) {
        ref->qr[j] = qr[j];
        ref->qr_carry[j] = carry[j];
      }
      for (j = 0; j < 2; ++j) {
        ref->eta_r[j] = eta_r[j];
      }
    }
  }
  return rc;
}

const char* trackslip_strerror(int code)
{
  return trackslip_error_text(code);
}
