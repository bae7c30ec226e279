/* The adaptive torque controller for a tracked robot with unknown longitudinal slip,
 * for microcontrollers: plain structs, no heap, no globals that hold state (every
 * function is re-entrant; the state lives in the caller's trackslip_ctl), no VLAs, no
 * recursion.  This build's precision, laws, error codes, parameters and gains, its cost
 * per call and the files to copy are in trackslip_controller_config.h, generated with the
 * kernels and included here.
 *
 * Units: SI throughout.  Poses q = (X, Y, psi) in m, m, rad; wheel (sprocket) speeds
 * xi = (omega_L, omega_R) in rad/s; body velocity eta = (v, omega) in m/s, rad/s;
 * torques tau = (tau_L, tau_R) in N m; dt in s.  a = 1/(1 - i) >= 1 is the slip
 * parameter the controller estimates (a_hat); the slip itself is i = 1 - 1/a.
 *
 * Laws: chosen by trackslip_ctl_init among the TRACKSLIP_LAW_ values; all are compiled in
 * unless TRACKSLIP_LAW_ONLY is defined, see below.
 *
 * Call rate: trackslip_ctl_step once per control period, at a fixed rate of 100 Hz to
 * a few kHz (it is checked on an emulated Cortex-M at 1 kHz); the torque it returns is
 * meant to be held until the next call.
 *
 * The code needs IEEE 754 arithmetic with NaN and Inf (never -ffast-math or
 * -ffinite-math-only: the NaN/Inf guards rely on them).
 */
#ifndef TRACKSLIP_CONTROLLER_H
#define TRACKSLIP_CONTROLLER_H

#include <stdint.h>
#include "trackslip_controller_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Define TRACKSLIP_LAW_ONLY to one of the TRACKSLIP_LAW_ values when compiling
 * trackslip_controller.c to leave the other laws (and their kernels) out of the build: init
 * then rejects them with TRACKSLIP_E_LAW.  With all compiled in, -Wl,--gc-sections cannot
 * drop any kernel. */

/* Limits: 1 <= a_min < a_max, both finite (the skid law takes a_min < 1, its inner track
 * braking in a turn: TRACKSLIP_E_A_MIN's text says how far); tau_max finite and >= 0.  The estimates are kept in a_hat and a_hat_lr
 * in [a_min, a_max] and theta_hat in [1/a_max, 1/a_min]; the true a must lie in
 * [a_min, a_max] for the corrected law's proof to hold (derive/correction.py). */
typedef struct {
  trackslip_real a_min;   /* lower bound of a (default TRACKSLIP_A_MIN_DEFAULT) */
  trackslip_real a_max;   /* upper bound of a (default TRACKSLIP_A_MAX_DEFAULT) */
  trackslip_real tau_max; /* > 0: each torque is saturated to [-tau_max, tau_max], N m;
                             0: no saturation */
} trackslip_limits;

/* The reference trajectory: pose, body velocity and its derivative, all finite.  Set it
 * every period, or set it once (qr_carry zero) and advance it with trackslip_ref_step. */
typedef struct {
  trackslip_real qr[3];       /* (X_r, Y_r, psi_r): m, m, rad */
  trackslip_real eta_r[2];    /* (v_r, omega_r): m/s, rad/s */
  trackslip_real deta_r[2];   /* d/dt (v_r, omega_r): m/s^2, rad/s^2 */
  trackslip_real qr_carry[3]; /* what rounding took from qr: set it to 0 with qr */
} trackslip_reference;

/* The controller: configuration (validated by trackslip_ctl_init, in the kernels' layout)
 * and state.  Read a_hat and status freely but write nothing: to change a value, call
 * trackslip_ctl_init again. */
typedef struct {
  trackslip_real p[TRACKSLIP_N_PARAMS];    /* the trackslip_params fields the law reads, in
                                              their order; 0 after them */
  trackslip_real gains[TRACKSLIP_N_GAINS]; /* the trackslip_gains fields the law reads, in
                                              their order; 0 after them */
  trackslip_real a_min;
  trackslip_real a_max;
  trackslip_real tau_max;
  trackslip_real theta_min;     /* 1/a_max: the bounds of theta_hat */
  trackslip_real theta_max;     /* 1/a_min */
  trackslip_real a_hat;         /* the estimate of a = 1/(1 - i), kept in [a_min, a_max] */
  trackslip_real a_hat_dot;     /* its rate at the last successful step, 1/s */
  trackslip_real theta_hat;     /* the corrected law's estimate of 1/a = 1 - i, kept in
                                   [theta_min, theta_max]; 1/a_hat0 and constant under
                                   the derived law */
  trackslip_real theta_hat_dot; /* its rate at the last successful step, 1/s */
  trackslip_real a_hat_lr[TRACKSLIP_N_A_HAT_LR];     /* the skid law's estimates of a_L and
                                                        a_R, one per track, kept in [a_min,
                                                        a_max]; a_hat0 and constant under the
                                                        other laws (unset in a build without
                                                        the skid law, as p_hat) */
  trackslip_real a_hat_lr_dot[TRACKSLIP_N_A_HAT_LR]; /* their rates at the last step, 1/s */
  trackslip_real p_hat[TRACKSLIP_N_P_HAT];     /* the skid law's estimates of its lumped
                                                  dynamic parameters (derive/skid_control.py),
                                                  from 0, not projected */
  trackslip_real p_hat_dot[TRACKSLIP_N_P_HAT]; /* their rates at the last step */
  int32_t law;              /* the TRACKSLIP_LAW_ value given to init */
  int32_t status;           /* the value the last init or step returned */
  uint32_t magic;           /* TRACKSLIP_CTL_MAGIC once initialised */
} trackslip_ctl;

/* Validate the law, p, gains, limits and the initial estimate a_hat0 (in [a_min, a_max];
 * 1 when the slip is unknown) and initialise ctl, with theta_hat = 1/a_hat0, both entries of
 * a_hat_lr = a_hat0 and p_hat = 0.  Only the fields of p and gains the law reads are
 * checked (api_spec: d and gamma_p by the skid law, gamma2 by the corrected law).  Returns
 * TRACKSLIP_OK or the code of the first invalid value, checked in the order of the error
 * list; on failure ctl cannot step. */
int trackslip_ctl_init(trackslip_ctl* ctl, int32_t law, const trackslip_params* p,
                       const trackslip_gains* gains, const trackslip_limits* limits,
                       trackslip_real a_hat0);

/* Set the slip estimate from outside (certainty equivalence: a slip estimator's a, e.g.
 * trackslip_est_output's): a_hat <- a_hat, theta_hat <- 1/a_hat and both entries of
 * a_hat_lr <- a_hat (the skid law's, one slip for both tracks), the next step's torque
 * computed at them.  The step still integrates its update law from there; set the estimate
 * before every step to use the outside one alone.  Returns TRACKSLIP_OK,
 * TRACKSLIP_E_NULL, TRACKSLIP_E_NOT_INIT or TRACKSLIP_E_A_HAT (a_hat not finite or outside
 * [a_min, a_max]: clamp it first); on error ctl is untouched, except status. */
int trackslip_ctl_set_slip(trackslip_ctl* ctl, trackslip_real a_hat);

/* One control period: the torque tau of the law for pose q, wheel speeds xi, measured body
 * velocity eta and reference ref, then each estimate integrated over dt by explicit Euler
 * and projected (clamped) onto its bounds:
 *   a_hat     <- min(a_max, max(a_min, a_hat + dt * a_hat_dot)),
 *   theta_hat <- min(1/a_min, max(1/a_max, theta_hat + dt * theta_hat_dot))  (corrected law),
 *   a_hat_lr[k] <- min(a_max, max(a_min, a_hat_lr[k] + dt * a_hat_lr_dot[k])),
 *   p_hat[j] <- p_hat[j] + dt * p_hat_dot[j]  (skid law),
 * the rates evaluated at the same instant as tau (the sampled-data form of the continuous
 * update laws with projection; its error is O(dt)).
 * e (may be NULL) receives the tracking error (e1, e2, e3, e4, e5) = (posture error in
 * the robot frame: m, m, rad; wheel-speed error: rad/s, rad/s).
 * Every input must be finite and dt > 0; otherwise, or when the result is not finite
 * (inputs too large for the precision), an error code is returned and tau, e and the
 * controller are untouched, except status. */
int trackslip_ctl_step(trackslip_ctl* ctl, const trackslip_real q[3], const trackslip_real xi[2],
                       const trackslip_real eta[2], const trackslip_reference* ref,
                       trackslip_real dt, trackslip_real tau[2], trackslip_real e[5]);

/* Advance the reference over dt: q_r by the classical Runge-Kutta method (RK4) on the
 * reference kinematics with eta_r moving linearly, eta_r(t) = eta_r + t deta_r (exact for
 * constant deta_r), then eta_r <- eta_r + dt deta_r.  The increment of q_r is added by
 * compensated (Kahan) summation, qr_carry keeping the rounding error for the next step:
 * X_r = 40 m has a coarse resolution in single precision (this build's: trackslip_real
 * in trackslip_controller_config.h), so plain sums of 1 ms increments would drift (by up
 * to half a unit each step).  psi_r is not wrapped: the controller depends on psi and psi_r
 * through sin and cos only, so the caller may wrap both angles into [-pi, pi) to keep
 * their resolution.  Returns TRACKSLIP_OK, TRACKSLIP_E_NULL, TRACKSLIP_E_DT,
 * TRACKSLIP_E_REF (a value not finite) or TRACKSLIP_E_OUTPUT; on error ref is untouched. */
int trackslip_ref_step(trackslip_reference* ref, trackslip_real dt);

/* A short English description of a return value ("unknown error code" for others). */
const char* trackslip_strerror(int code);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* TRACKSLIP_CONTROLLER_H */
