/*
 * The slip estimator for the controller of trackslip_controller.h when the body velocity
 * is not measured: an extended Kalman filter driven by the wheel (sprocket) speeds xi of
 * the encoders and corrected by a gyro and by pose fixes (GNSS, a total station, visual
 * odometry).  A build holds one filter, named by TRACKSLIP_EST_FILTER: the slip filter
 * (derive/estimator.py) on s = (X, Y, psi, theta, b_g), theta = 1 - i = 1/a the factor the
 * one slip leaves on the track speeds and b_g the gyro's bias, or the skid filter
 * (derive/skid_estimator.py) on s = (X, Y, psi, theta_L, theta_R, x_0, b_g), a factor for
 * each track and the ICR's longitudinal offset x_0.  Plain structs, no heap, no globals
 * that hold state.  The files to copy, the state's layout and sizes are in
 * trackslip_est_config.h, generated with the kernels and included here.
 *
 * Each control period: trackslip_est_predict over the period with the encoder speeds,
 * trackslip_est_update_gyro with the gyro's reading, trackslip_est_update_pose when a fix
 * has arrived, then trackslip_est_output for the controller's q and eta (and the slips a, for
 * trackslip_ctl_set_slip).  The slip factors are observable from pose fixes while the
 * robot moves (derive/observability.py, derive/skid_estimator.py: x_0 only while it turns);
 * standing still, they keep their estimates and their variances grow by q per second.
 *
 * Every function checks its inputs (finite, stamps increasing, deviations > 0) and its
 * result (finite); on error it returns the code and leaves the estimator untouched,
 * except status.
 */
#ifndef TRACKSLIP_EST_H
#define TRACKSLIP_EST_H

#include "trackslip_controller.h"
#include "trackslip_est_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The filter's noise: the process noise densities q (the state's variance grows by
 * dt * q per prediction; their units in trackslip_est_config.h) and the sensors' standard
 * deviations. */
typedef struct {
  trackslip_real q[TRACKSLIP_EST_NS];
  trackslip_real sigma_gyro;    /* of a gyro reading, rad/s */
  trackslip_real sigma_pose[3]; /* of a pose fix: X, Y in m, psi in rad */
#if TRACKSLIP_EST_SPEED_NOISE
  trackslip_real sigma_xi;      /* of an encoder speed, rad/s (in the gyro update's variance) */
#endif
} trackslip_est_noise;

/* The filter's state: the estimate and its covariance. */
typedef struct {
  trackslip_real s[TRACKSLIP_EST_NS];  /* X, Y, psi in m, m, rad; then trackslip_est_config.h's */
  trackslip_real P[TRACKSLIP_EST_NP]; /* the covariance of s, its upper triangle row by row */
} trackslip_est_state;

/* The estimator: configuration (validated by trackslip_est_init) and state.  Read state
 * freely but write nothing: to change a value, call trackslip_est_init again. */
typedef struct {
  trackslip_est_state state;
  trackslip_real p[TRACKSLIP_EST_N_PARAMS]; /* the robot's trackslip_params (the kinematics use
                                               b and r; not d) */
  trackslip_real q[TRACKSLIP_EST_NS];
  trackslip_real sigma_gyro;
  trackslip_real sigma_pose[3];
#if TRACKSLIP_EST_SPEED_NOISE
  trackslip_real sigma_xi;
#endif
  uint32_t stamp;       /* the stamp of the last pose fix accepted (has_fix) */
  int32_t has_fix;
  int32_t status;       /* the value the last call returned */
  uint32_t magic;       /* TRACKSLIP_EST_MAGIC once initialised */
} trackslip_est;

/* Validate p, noise, the initial state s0 (finite, each slip factor of
 * TRACKSLIP_EST_POSITIVE > 0: 1 when the slip is unknown) and covariance P0 (its upper-triangle entries, finite, positive definite) and
 * initialise est.  Returns TRACKSLIP_OK or the code of the first invalid value
 * (TRACKSLIP_E_B..TRACKSLIP_E_I, TRACKSLIP_E_EST_Q, TRACKSLIP_E_SIGMA,
 * TRACKSLIP_E_EST_STATE, TRACKSLIP_E_EST_P); on failure est cannot be used. */
int trackslip_est_init(trackslip_est* est, const trackslip_params* p,
                       const trackslip_est_noise* noise, const trackslip_real s0[TRACKSLIP_EST_NS],
                       const trackslip_real P0[TRACKSLIP_EST_NP]);

/* The prediction over dt (> 0) with the wheel speeds xi held over it: the kinematics (1)-(2)
 * at the slips 1 - theta (the skid filter's: with the lateral skid of x_0), the constants
 * random walks.  TRACKSLIP_E_DT, TRACKSLIP_E_XI,
 * TRACKSLIP_E_OUTPUT. */
int trackslip_est_predict(trackslip_est* est, const trackslip_real xi[2], trackslip_real dt);

/* The update with a gyro reading z_gyro = omega + b_g + noise (rad/s), omega that of the
 * wheel speeds xi at the slip factors.  TRACKSLIP_E_XI, TRACKSLIP_E_GYRO, TRACKSLIP_E_OUTPUT. */
int trackslip_est_update_gyro(trackslip_est* est, const trackslip_real xi[2],
                              trackslip_real z_gyro);

/* The update with a pose fix z = (X, Y, psi) stamped `stamp` (any monotonic tick counter,
 * modulo 2^32: a fix must be newer than the last one accepted by less than 2^31 ticks); the
 * heading innovation is wrapped into (-pi, pi].  TRACKSLIP_E_FIX (not finite),
 * TRACKSLIP_E_FIX_STAMP (not newer), TRACKSLIP_E_OUTPUT. */
int trackslip_est_update_pose(trackslip_est* est, const trackslip_real z[3], uint32_t stamp);

/* What the controller takes: the pose q, the body velocity eta = (v, omega) of the wheel
 * speeds xi at the slip factors ((2): T(1 - theta) xi) and the slips a = 1/theta, one per
 * factor (TRACKSLIP_EST_NA; a_hat may be NULL).  TRACKSLIP_E_XI, TRACKSLIP_E_OUTPUT. */
int trackslip_est_output(const trackslip_est* est, const trackslip_real xi[2], trackslip_real q[3],
                         trackslip_real eta[2], trackslip_real a_hat[TRACKSLIP_EST_NA]);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* TRACKSLIP_EST_H */
