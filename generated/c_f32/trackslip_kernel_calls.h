/*
 * Generator: trackslip_gen 0.1.0 (trackslip_gen.api)
 *
 * For test rigs only (tests/api/fuzz_api.c, templates/mcu/closed_loop.c), not part of the API: for
 * each law of the controller API, the arguments and results trackslip_ctl_step hands the
 * law's kernel, rendered from the same table (trackslip_gen.api.LAWS) as the step itself,
 * so that a rig can evaluate or count the kernel alone on the step's inputs.
 * DO NOT EDIT.
 */
#ifndef TRACKSLIP_KERNEL_CALLS_H
#define TRACKSLIP_KERNEL_CALLS_H

#include "trackslip_controller.h"
#include "trackslip_model.h"

#define TRACKSLIP_N_LAWS 3
#define TRACKSLIP_N_RATES_MAX 14 /* the most rates of one law */

/* TRACKSLIP_LAW_DERIVED: trackslip_controller(arg, res, ...) after this call computes torque[2],
 * rate[1] (the rates of a_hat) and, unless error is NULL, error[5]. */
#define TRACKSLIP_KERNEL_DERIVED trackslip_controller
#define TRACKSLIP_N_RATES_DERIVED 1
static void trackslip_kernel_args_derived(const trackslip_ctl* ctl, const trackslip_real q[3],
                                         const trackslip_real xi[2], const trackslip_real eta[2],
                                         const trackslip_reference* ref, const casadi_real** arg,
                                         casadi_real** res, trackslip_real torque[2],
                                         trackslip_real rate[], trackslip_real error[5])
{
  arg[0] = q;
  arg[1] = xi;
  arg[2] = eta;
  arg[3] = ref->qr;
  arg[4] = ref->eta_r;
  arg[5] = ref->deta_r;
  arg[6] = &ctl->a_hat;
  arg[7] = ctl->gains;
  arg[8] = ctl->p;
  res[0] = torque;
  res[1] = &rate[0];
  res[2] = error;
}

/* TRACKSLIP_LAW_CORRECTED: trackslip_controller_corrected(arg, res, ...) after this call computes torque[2],
 * rate[2] (the rates of a_hat, theta_hat) and, unless error is NULL, error[5]. */
#define TRACKSLIP_KERNEL_CORRECTED trackslip_controller_corrected
#define TRACKSLIP_N_RATES_CORRECTED 2
static void trackslip_kernel_args_corrected(const trackslip_ctl* ctl, const trackslip_real q[3],
                                         const trackslip_real xi[2], const trackslip_real eta[2],
                                         const trackslip_reference* ref, const casadi_real** arg,
                                         casadi_real** res, trackslip_real torque[2],
                                         trackslip_real rate[], trackslip_real error[5])
{
  arg[0] = q;
  arg[1] = xi;
  arg[2] = eta;
  arg[3] = ref->qr;
  arg[4] = ref->eta_r;
  arg[5] = ref->deta_r;
  arg[6] = &ctl->a_hat;
  arg[7] = &ctl->theta_hat;
  arg[8] = ctl->gains;
  arg[9] = ctl->p;
  res[0] = torque;
  res[1] = &rate[0];
  res[2] = &rate[1];
  res[3] = error;
}

/* TRACKSLIP_LAW_SKID: trackslip_controller_skid(arg, res, ...) after this call computes torque[2],
 * rate[14] (the rates of a_hat_lr[2], p_hat[12]) and, unless error is NULL, error[5]. */
#define TRACKSLIP_KERNEL_SKID trackslip_controller_skid
#define TRACKSLIP_N_RATES_SKID 14
static void trackslip_kernel_args_skid(const trackslip_ctl* ctl, const trackslip_real q[3],
                                         const trackslip_real xi[2], const trackslip_real eta[2],
                                         const trackslip_reference* ref, const casadi_real** arg,
                                         casadi_real** res, trackslip_real torque[2],
                                         trackslip_real rate[], trackslip_real error[5])
{
  arg[0] = q;
  arg[1] = xi;
  arg[2] = eta;
  arg[3] = ref->qr;
  arg[4] = ref->eta_r;
  arg[5] = ref->deta_r;
  arg[6] = ctl->a_hat_lr;
  arg[7] = ctl->p_hat;
  arg[8] = ctl->gains;
  arg[9] = ctl->p;
  res[0] = torque;
  res[1] = &rate[0];
  res[2] = &rate[2];
  res[3] = error;
}

#endif /* TRACKSLIP_KERNEL_CALLS_H */
