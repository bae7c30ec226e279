/*
 * Late pose fixes and the standstill freeze, around the estimator of trackslip_est.h.
 *
 * A pose fix arrives late (GNSS: 50-200 ms after its epoch): applied when it arrives it
 * would correct the pose of now with the pose of then.  trackslip_est_late keeps the last
 * TRACKSLIP_EST_LATE_N control periods (the filter's state after each period and that
 * period's inputs); trackslip_est_late_fix applies a fix at the period it was taken
 * (its stamp), then re-runs the periods since then on the corrected state.
 *
 * Standing still (both wheel speeds below xi_still) the slip is unobservable
 * (derive/observability.py: encoders and pose fixes tell theta only while the robot moves,
 * the gyro only while it turns): over such a period the held entries of s
 * (TRACKSLIP_EST_HELD: the slip factors, and the skid filter's x_0) are constants of the
 * filter: its prediction adds no process noise to them, and after every update they and
 * their covariances among themselves are those before the update, their covariances with
 * the rest zero.
 *
 * Each control period, instead of trackslip_est_predict and trackslip_est_update_gyro:
 * trackslip_est_late_period (with dt = 0 for the first period: nothing to predict from),
 * then trackslip_est_late_fix for each fix that arrived, then trackslip_est_output.  With
 * fixes that arrive on time this is the filter of trackslip_est.h (and the freeze).
 */
#ifndef TRACKSLIP_EST_LATE_H
#define TRACKSLIP_EST_LATE_H

#include "trackslip_est.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The periods a late fix can reach back (its age at most TRACKSLIP_EST_LATE_N - 1 periods);
 * define it before including this header to change it (RAM: about 34 reals a period). */
#ifndef TRACKSLIP_EST_LATE_N
#define TRACKSLIP_EST_LATE_N 128
#endif

/* One control period as the buffer keeps it. */
typedef struct {
  trackslip_est_state state;     /* after the period's prediction and gyro update (and fixes) */
  trackslip_real xi_predict[2];  /* the wheel speeds held over the prediction, rad/s */
  trackslip_real dt;             /* the prediction's step, s (0: none) */
  trackslip_real xi[2];          /* the wheel speeds at the gyro's reading, rad/s */
  trackslip_real z_gyro;         /* the gyro's reading, rad/s */
  uint32_t stamp;                /* the period's stamp (the caller's tick counter) */
} trackslip_est_period;

typedef struct {
  trackslip_est_period ring[TRACKSLIP_EST_LATE_N];
  uint32_t count;           /* periods kept, at most TRACKSLIP_EST_LATE_N */
  uint32_t newest;          /* ring index of the newest */
  trackslip_real xi_still;  /* rad/s: both |xi| below it, the robot stands still (0: never) */
} trackslip_est_late;

/* Empty the buffer; xi_still (finite, >= 0) sets the standstill threshold.
 * TRACKSLIP_E_NULL, TRACKSLIP_E_XI. */
int trackslip_est_late_init(trackslip_est_late* late, trackslip_real xi_still);

/* One control period stamped `stamp` (newer than the last): the prediction over dt with
 * xi_predict (skipped when dt is 0), the gyro update with xi and z_gyro, the held entries
 * held when the robot stands still, and the period recorded.  The codes of trackslip_est_predict
 * and _update_gyro; TRACKSLIP_E_FIX_STAMP when the stamp is not newer.  On error est and
 * late are untouched. */
int trackslip_est_late_period(trackslip_est* est, trackslip_est_late* late,
                              const trackslip_real xi_predict[2], trackslip_real dt,
                              const trackslip_real xi[2], trackslip_real z_gyro, uint32_t stamp);

/* A pose fix z taken at the period stamped `stamp` (one of the kept periods, newer than the
 * last fix): the update at that period, then its successors re-run on the corrected state.
 * The codes of trackslip_est_update_pose; TRACKSLIP_E_FIX_STAMP when the period is not
 * kept (older than the buffer, or never recorded).  On error est and late are untouched. */
int trackslip_est_late_fix(trackslip_est* est, trackslip_est_late* late, const trackslip_real z[3],
                           uint32_t stamp);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* TRACKSLIP_EST_LATE_H */
