#include <stdbool.h>
#include <stddef.h>
#include "trackslip_est.h"
#include "trackslip_est_wiring.h"

#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "trackslip_est.c needs IEEE NaN and Inf: compile it without -ffast-math and -ffinite-math-only"
#endif

/* The estimator API around the EKF's kernels: each call checks its inputs, runs its kernel
 * through trackslip_est_wiring.h (generated: the kernels' arguments, work arrays and the
 * state's commits) and takes the result only when it is finite. */

/* The tests of finiteness (their own names: MISRA C:2012 rule 5.9).  x * 0 is +-0 for
 * finite x and NaN for NaN and +-Inf. */
static bool trackslip_est_finite(trackslip_real x) { return (x * TRACKSLIP_EST_ZERO) == TRACKSLIP_EST_ZERO; }

static bool trackslip_est_positive(trackslip_real x) { return (x > TRACKSLIP_EST_ZERO) && trackslip_est_finite(x); }

/* The sum of x[j] * 0 is +-0 when every x[j] is finite, else NaN (no branch a value). */
static bool trackslip_est_all_finite(const trackslip_real* x, int n)
{
  trackslip_real sum = TRACKSLIP_EST_ZERO;
  int j;
  for (j = 0; j < n; ++j) {
    sum += x[j] * TRACKSLIP_EST_ZERO;
  }
  return sum == TRACKSLIP_EST_ZERO;
}

/* TRACKSLIP_OK when est can be used, else its error. */
static int trackslip_est_ready(const trackslip_est* est)
{
  int rc;
  if (est == NULL) {
    rc = TRACKSLIP_E_NULL;
  } else if (est->magic != TRACKSLIP_EST_MAGIC) {
    rc = TRACKSLIP_E_NOT_INIT;
  } else {
    rc = TRACKSLIP_OK;
  }
  return rc;
}

/* Whether the symmetric matrix of P's upper entries is positive definite: its LDL^T
 * factorisation (no square roots) has a positive D; P[upper[r][c]] is entry (r, c). */
static bool trackslip_est_positive_definite(const trackslip_real P[TRACKSLIP_EST_NP])
{
  static const signed char upper[TRACKSLIP_EST_NS][TRACKSLIP_EST_NS] = TRACKSLIP_EST_UPPER;
  trackslip_real L[TRACKSLIP_EST_NS][TRACKSLIP_EST_NS];
  trackslip_real D[TRACKSLIP_EST_NS];
  bool definite = true;
  int r;
  int c;
  int k;
  for (r = 0; (r < TRACKSLIP_EST_NS) && definite; ++r) {
    for (c = 0; (c <= r) && definite; ++c) {
      trackslip_real sum = P[upper[c][r]];
      for (k = 0; k < c; ++k) {
        sum -= (L[r][k] * L[c][k]) * D[k];
      }
      if (c < r) {
        L[r][c] = sum / D[c];
      } else if ((sum > TRACKSLIP_EST_ZERO) && trackslip_est_finite(sum)) {
        D[r] = sum;
      } else {
        definite = false;
      }
    }
  }
  return definite;
}

/* The first invalid argument of trackslip_est_init (the pointers not NULL). */
static int trackslip_est_init_error(const trackslip_params* p, const trackslip_est_noise* noise,
                                    const trackslip_real s0[TRACKSLIP_EST_NS],
                                    const trackslip_real P0[TRACKSLIP_EST_NP])
{
  static const int positive[TRACKSLIP_EST_N_POSITIVE] = TRACKSLIP_EST_POSITIVE;
  int rc = trackslip_est_params_error(p);
  int j;
  for (j = 0; (j < TRACKSLIP_EST_NS) && (rc == TRACKSLIP_OK); ++j) {
    if (!(trackslip_est_finite(noise->q[j]) && (noise->q[j] >= TRACKSLIP_EST_ZERO))) {
      rc = TRACKSLIP_E_EST_Q;
    }
  }
  if ((rc == TRACKSLIP_OK) && !trackslip_est_positive(noise->sigma_gyro)) {
    rc = TRACKSLIP_E_SIGMA;
  }
#if TRACKSLIP_EST_SPEED_NOISE
  if ((rc == TRACKSLIP_OK) && !trackslip_est_positive(noise->sigma_xi)) {
    rc = TRACKSLIP_E_SIGMA;
  }
#endif
  for (j = 0; (j < 3) && (rc == TRACKSLIP_OK); ++j) {
    if (!trackslip_est_positive(noise->sigma_pose[j])) {
      rc = TRACKSLIP_E_SIGMA;
    }
  }
  if ((rc == TRACKSLIP_OK) && !trackslip_est_all_finite(s0, TRACKSLIP_EST_NS)) {
    rc = TRACKSLIP_E_EST_STATE;
  }
  for (j = 0; (j < TRACKSLIP_EST_N_POSITIVE) && (rc == TRACKSLIP_OK); ++j) {
    if (!(s0[positive[j]] > TRACKSLIP_EST_ZERO)) {
      rc = TRACKSLIP_E_EST_STATE;
    }
  }
  if ((rc == TRACKSLIP_OK) &&
      !(trackslip_est_all_finite(P0, TRACKSLIP_EST_NP) && trackslip_est_positive_definite(P0))) {
    rc = TRACKSLIP_E_EST_P;
  }
  return rc;
}

int trackslip_est_init(trackslip_est* est, const trackslip_params* p,
                       const trackslip_est_noise* noise, const trackslip_real s0[TRACKSLIP_EST_NS],
                       const trackslip_real P0[TRACKSLIP_EST_NP])
{
  int rc = TRACKSLIP_E_NULL;
  int j;
  if (est != NULL) {
    est->magic = 0u;
    if ((p != NULL) && (noise != NULL) && (s0 != NULL) && (P0 != NULL)) {
      rc = trackslip_est_init_error(p, noise, s0, P0);
    }
    if (rc == TRACKSLIP_OK) {
      for (j = 0; j < TRACKSLIP_EST_NS; ++j) {
        est->state.s[j] = s0[j];
        est->q[j] = noise->q[j];
      }
      for (j = 0; j < TRACKSLIP_EST_NP; ++j) {
        est->state.P[j] = P0[j];
      }
      trackslip_est_params_store(est, p);
      est->sigma_gyro = noise->sigma_gyro;
#if TRACKSLIP_EST_SPEED_NOISE
      est->sigma_xi = noise->sigma_xi;
#endif
      for (j = 0; j < 3; ++j) {
        est->sigma_pose[j] = noise->sigma_pose[j];
      }
      est->stamp = 0u;
      est->has_fix = 0;
      est->magic = TRACKSLIP_EST_MAGIC;
    }
    est->status = rc;
  }
  return rc;
}

int trackslip_est_predict(trackslip_est* est, const trackslip_real xi[2], trackslip_real dt)
{
  trackslip_est_state next;
  int rc = trackslip_est_ready(est);
  if (rc == TRACKSLIP_OK) {
    if (xi == NULL) {
      rc = TRACKSLIP_E_NULL;
    } else if (!trackslip_est_positive(dt)) {
      rc = TRACKSLIP_E_DT;
    } else if (!(((xi[0] * TRACKSLIP_EST_ZERO) + (xi[1] * TRACKSLIP_EST_ZERO)) == TRACKSLIP_EST_ZERO)) {
      rc = TRACKSLIP_E_XI;
    } else if (trackslip_est_kernel_predict(est, xi, dt, &next) != 0) {
      rc = TRACKSLIP_E_OUTPUT;
    } else {
      rc = trackslip_est_commit(est, &next);
    }
  }
  if (est != NULL) {
    est->status = rc;
  }
  return rc;
}

int trackslip_est_update_gyro(trackslip_est* est, const trackslip_real xi[2],
                              trackslip_real z_gyro)
{
  trackslip_est_state next;
  int rc = trackslip_est_ready(est);
  if (rc == TRACKSLIP_OK) {
    if (xi == NULL) {
      rc = TRACKSLIP_E_NULL;
    } else if (!(((xi[0] * TRACKSLIP_EST_ZERO) + (xi[1] * TRACKSLIP_EST_ZERO)) == TRACKSLIP_EST_ZERO)) {
      rc = TRACKSLIP_E_XI;
    } else if (!trackslip_est_finite(z_gyro)) {
      rc = TRACKSLIP_E_GYRO;
    } else if (trackslip_est_kernel_gyro(est, xi, z_gyro, &next) != 0) {
      rc = TRACKSLIP_E_OUTPUT;
    } else {
      rc = trackslip_est_commit(est, &next);
    }
  }
  if (est != NULL) {
    est->status = rc;
  }
  return rc;
}

int trackslip_est_update_pose(trackslip_est* est, const trackslip_real z[3], uint32_t stamp)
{
  trackslip_est_state next;
  int rc = trackslip_est_ready(est);
  if (rc == TRACKSLIP_OK) {
    if (z == NULL) {
      rc = TRACKSLIP_E_NULL;
    } else if (!(((z[0] * TRACKSLIP_EST_ZERO) + (z[1] * TRACKSLIP_EST_ZERO) + (z[2] * TRACKSLIP_EST_ZERO)) ==
                 TRACKSLIP_EST_ZERO)) {
      rc = TRACKSLIP_E_FIX;
    /* newer: stamp - last in [1, 2^31), modulo 2^32 */
    } else if ((est->has_fix != 0) &&
               !((stamp != est->stamp) && ((stamp - est->stamp) < 0x80000000u))) {
      rc = TRACKSLIP_E_FIX_STAMP;
    } else {
      if (trackslip_est_kernel_pose(est, z, &next) != 0) {
        rc = TRACKSLIP_E_OUTPUT;
      } else {
        rc = trackslip_est_commit_compared(est, &next);
      }
      if (rc == TRACKSLIP_OK) {
        est->stamp = stamp;
        est->has_fix = 1;
      }
    }
  }
  if (est != NULL) {
    est->status = rc;
  }
  return rc;
}

int trackslip_est_output(const trackslip_est* est, const trackslip_real xi[2], trackslip_real q[3],
                         trackslip_real eta[2], trackslip_real a_hat[TRACKSLIP_EST_NA])
{
  trackslip_real q_out[3];
  trackslip_real eta_out[2];
  trackslip_real a_out[TRACKSLIP_EST_NA];
  trackslip_real sum;
  int j;
  int rc = trackslip_est_ready(est);
  if (rc == TRACKSLIP_OK) {
    if ((xi == NULL) || (q == NULL) || (eta == NULL)) {
      rc = TRACKSLIP_E_NULL;
    } else if (!(((xi[0] * TRACKSLIP_EST_ZERO) + (xi[1] * TRACKSLIP_EST_ZERO)) == TRACKSLIP_EST_ZERO)) {
      rc = TRACKSLIP_E_XI;
    } else if (trackslip_est_kernel_output(est, xi, q_out, eta_out, a_out) != 0) {
      rc = TRACKSLIP_E_OUTPUT;
    } else {
      /* finite results: the sum of each times zero is zero (one term a slip) */
      sum = (q_out[0] * TRACKSLIP_EST_ZERO) + (q_out[1] * TRACKSLIP_EST_ZERO) + (q_out[2] * TRACKSLIP_EST_ZERO) +
            (eta_out[0] * TRACKSLIP_EST_ZERO) + (eta_out[1] * TRACKSLIP_EST_ZERO);
      for (j = 0; j < TRACKSLIP_EST_NA; ++j) {
        sum += a_out[j] * TRACKSLIP_EST_ZERO;
      }
      if (!(sum == TRACKSLIP_EST_ZERO)) {
        rc = TRACKSLIP_E_OUTPUT;
      }
    }
    if (rc == TRACKSLIP_OK) {
      for (j = 0; j < 3; ++j) {
        q[j] = q_out[j];
      }
      for (j = 0; j < 2; ++j) {
        eta[j] = eta_out[j];
      }
      if (a_hat != NULL) {
        for (j = 0; j < TRACKSLIP_EST_NA; ++j) {
          a_hat[j] = a_out[j];
        }
      }
    }
  }
  return rc;
}
