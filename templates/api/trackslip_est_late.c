#include <stdbool.h>
#include <stddef.h>
#include "trackslip_est_late.h"

/* a stamp newer than `last`: stamp - last in [1, 2^31), modulo 2^32 (as trackslip_est's) */
static bool trackslip_est_late_newer(uint32_t stamp, uint32_t last)
{
  return (stamp != last) && ((stamp - last) < 0x80000000u);
}

static trackslip_real trackslip_est_late_abs(trackslip_real x)
{
  return (x < TRACKSLIP_EST_ZERO) ? -x : x;
}

/* Whether the wheel speeds xi are those of a robot standing still. */
static bool trackslip_est_late_still(const trackslip_est_late* late, const trackslip_real xi[2])
{
  return (late->xi_still > TRACKSLIP_EST_ZERO) &&
         (trackslip_est_late_abs(xi[0]) < late->xi_still) &&
         (trackslip_est_late_abs(xi[1]) < late->xi_still);
}

/* The held entries of s (TRACKSLIP_EST_HELD: the slip factors, and the skid filter's x_0)
 * and their variances and covariances among themselves as in `before`, their covariances
 * with the rest zero: constants of the filter over this step (P stays positive definite). */
static void trackslip_est_late_hold(trackslip_est_state* next, const trackslip_est_state* before)
{
  static const int held[TRACKSLIP_EST_N_HELD] = TRACKSLIP_EST_HELD;
  static const int held_p[TRACKSLIP_EST_N_HELD_P] = TRACKSLIP_EST_HELD_P;
  static const int held_cross[TRACKSLIP_EST_N_HELD_CROSS] = TRACKSLIP_EST_HELD_CROSS;
  int j;
  for (j = 0; j < TRACKSLIP_EST_N_HELD; ++j) {
    next->s[held[j]] = before->s[held[j]];
  }
  for (j = 0; j < TRACKSLIP_EST_N_HELD_CROSS; ++j) {
    next->P[held_cross[j]] = TRACKSLIP_EST_ZERO;
  }
  for (j = 0; j < TRACKSLIP_EST_N_HELD_P; ++j) {
    next->P[held_p[j]] = before->P[held_p[j]];
  }
}

/* One period on est: prediction (dt != 0; no process noise on the held entries standing
 * still), gyro update, the held entries held standing still. */
static int trackslip_est_late_run(trackslip_est* est, const trackslip_est_late* late,
                                  const trackslip_real xi_predict[2], trackslip_real dt,
                                  const trackslip_real xi[2], trackslip_real z_gyro)
{
  static const int held[TRACKSLIP_EST_N_HELD] = TRACKSLIP_EST_HELD;
  const bool still = trackslip_est_late_still(late, xi);
  trackslip_real q_held[TRACKSLIP_EST_N_HELD];
  trackslip_est_state before;
  int rc = TRACKSLIP_OK;
  int j;
  if (dt != TRACKSLIP_EST_ZERO) {
    for (j = 0; j < TRACKSLIP_EST_N_HELD; ++j) {
      q_held[j] = est->q[held[j]];
      if (still) {
        est->q[held[j]] = TRACKSLIP_EST_ZERO;
      }
    }
    rc = trackslip_est_predict(est, xi_predict, dt);
    for (j = 0; j < TRACKSLIP_EST_N_HELD; ++j) {
      est->q[held[j]] = q_held[j];
    }
  }
  before = est->state;
  if (rc == TRACKSLIP_OK) {
    rc = trackslip_est_update_gyro(est, xi, z_gyro);
  }
  if ((rc == TRACKSLIP_OK) && still) {
    trackslip_est_late_hold(&est->state, &before);
  }
  return rc;
}

int trackslip_est_late_init(trackslip_est_late* late, trackslip_real xi_still)
{
  int rc = TRACKSLIP_OK;
  if (late == NULL) {
    rc = TRACKSLIP_E_NULL;
  } else if (!((xi_still >= TRACKSLIP_EST_ZERO) && ((xi_still * TRACKSLIP_EST_ZERO) == TRACKSLIP_EST_ZERO))) {
    rc = TRACKSLIP_E_XI;
  } else {
    late->count = 0u;
    late->newest = 0u;
    late->xi_still = xi_still;
  }
  return rc;
}

/* The first reason to refuse a period of trackslip_est_late_period (est not NULL). */
static int trackslip_est_late_period_error(const trackslip_est_late* late, const trackslip_real xi_predict[2],
                                           const trackslip_real xi[2], uint32_t stamp)
{
  int rc = TRACKSLIP_OK;
  if ((late == NULL) || (xi_predict == NULL) || (xi == NULL)) {
    rc = TRACKSLIP_E_NULL;
  } else if ((late->count > 0u) && !trackslip_est_late_newer(stamp, late->ring[late->newest].stamp)) {
    rc = TRACKSLIP_E_FIX_STAMP;
  } else {
    /* a period to run */
  }
  return rc;
}

int trackslip_est_late_period(trackslip_est* est, trackslip_est_late* late,
                              const trackslip_real xi_predict[2], trackslip_real dt,
                              const trackslip_real xi[2], trackslip_real z_gyro, uint32_t stamp)
{
  trackslip_est next;
  trackslip_est_period* period;
  uint32_t slot;
  int j;
  int rc = TRACKSLIP_E_NULL;
  if (est != NULL) {
    rc = trackslip_est_late_period_error(late, xi_predict, xi, stamp);
    if (rc == TRACKSLIP_OK) {
      next = *est;
      rc = trackslip_est_late_run(&next, late, xi_predict, dt, xi, z_gyro);
    }
    if (rc == TRACKSLIP_OK) {
      slot = (late->count == 0u) ? 0u : ((late->newest + 1u) % (uint32_t) TRACKSLIP_EST_LATE_N);
      period = &late->ring[slot];
      period->state = next.state;
      for (j = 0; j < 2; ++j) {
        period->xi_predict[j] = xi_predict[j];
        period->xi[j] = xi[j];
      }
      period->dt = dt;
      period->z_gyro = z_gyro;
      period->stamp = stamp;
      late->newest = slot;
      if (late->count < (uint32_t) TRACKSLIP_EST_LATE_N) {
        ++late->count;
      }
      *est = next;
    } else {
      est->status = rc;
    }
  }
  return rc;
}

/* How many periods before the newest the fix stamped `stamp` belongs to (late->count when
 * no kept period has that stamp). */
static uint32_t trackslip_est_late_age(const trackslip_est_late* late, uint32_t stamp)
{
  const uint32_t n = (uint32_t) TRACKSLIP_EST_LATE_N;
  uint32_t age = 0u;
  while ((age < late->count) && (late->ring[(late->newest + n - age) % n].stamp != stamp)) {
    ++age;
  }
  return age;
}

/* The update at the stamp and the re-run to the newest period (late->count > age); pass 0
 * runs them on a copy; pass 1, once it succeeded, runs them again (the same arithmetic on
 * the same inputs) writing the kept states; a fix of the newest period (on time) has nothing
 * to re-run and takes one pass. */
static int trackslip_est_late_apply(trackslip_est* est, trackslip_est_late* late, const trackslip_real z[3],
                                    uint32_t stamp, uint32_t age)
{
  const uint32_t n = (uint32_t) TRACKSLIP_EST_LATE_N;
  trackslip_est next;
  trackslip_est_state before;
  uint32_t k;
  int passes = 2;
  int pass = 0;
  int rc = TRACKSLIP_OK;
  next = *est;
  if (age == 0u) {
    passes = 1;
  }
  while ((pass < passes) && (rc == TRACKSLIP_OK)) {
    trackslip_est_period* at = &late->ring[(late->newest + n - age) % n];
    next = *est;
    next.state = at->state;
    before = next.state;
    rc = trackslip_est_update_pose(&next, z, stamp);
    if ((rc == TRACKSLIP_OK) && trackslip_est_late_still(late, at->xi)) {
      trackslip_est_late_hold(&next.state, &before);
    }
    if ((rc == TRACKSLIP_OK) && ((pass == 1) || (age == 0u))) {
      at->state = next.state;
    }
    k = age;
    while ((k > 0u) && (rc == TRACKSLIP_OK)) {
      trackslip_est_period* p = &late->ring[(late->newest + n - (k - 1u)) % n];
      rc = trackslip_est_late_run(&next, late, p->xi_predict, p->dt, p->xi, p->z_gyro);
      if (pass == 1) {
        p->state = next.state;
      }
      --k;
    }
    ++pass;
  }
  if (rc == TRACKSLIP_OK) {
    *est = next;
  }
  return rc;
}

int trackslip_est_late_fix(trackslip_est* est, trackslip_est_late* late, const trackslip_real z[3],
                           uint32_t stamp)
{
  uint32_t age;
  int rc = TRACKSLIP_E_NULL;
  if (est != NULL) {
    if ((late != NULL) && (z != NULL)) {
      age = trackslip_est_late_age(late, stamp);
      rc = (age == late->count) ? TRACKSLIP_E_FIX_STAMP : trackslip_est_late_apply(est, late, z, stamp, age);
    }
    if (rc != TRACKSLIP_OK) {
      est->status = rc;
    }
  }
  return rc;
}
