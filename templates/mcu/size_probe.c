/* Size probe: an application of the controller API and nothing else (init, step and the
 * reference step on inputs the compiler cannot see), built with TRACKSLIP_LAW_ONLY set to
 * one law and linked with --gc-sections, so that the link map shows what the controller
 * with that law costs in flash and RAM (trackslip_gen.mcu.report).  Exits with the steps'
 * status. */
#include "trackslip_controller.h"

#ifndef TRACKSLIP_LAW_ONLY
#error "build the size probe with -DTRACKSLIP_LAW_ONLY=<a TRACKSLIP_LAW_ value>"
#endif

static volatile float input[16];

int main(void)
{
    const trackslip_params params = {input[0], input[1], input[2], input[3], input[13]};
    const trackslip_gains gains = {input[4], input[5], input[6], input[7], input[8], input[9],
                                   input[14]};
    const trackslip_limits limits = {input[10], input[11], input[12]};
    trackslip_reference ref = {{input[12], input[13], input[14]}, {input[15], 0.0f},
                               {0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}};
    const float q[3] = {input[0], input[1], input[2]};
    const float xi[2] = {input[3], input[4]};
    const float eta[2] = {input[5], input[6]};
    float tau[2], e[5];
    trackslip_ctl ctl;
    int rc = trackslip_ctl_init(&ctl, TRACKSLIP_LAW_ONLY, &params, &gains, &limits, 1.0f);
    rc |= trackslip_ctl_step(&ctl, q, xi, eta, &ref, 0.001f, tau, e);
    rc |= trackslip_ref_step(&ref, 0.001f);
    return rc;
}
