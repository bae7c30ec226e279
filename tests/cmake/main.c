/* A consumer of the CMake package: one corrected-law step at the README's settings from
 * a pose off the reference; prints the torques. Exit 0 when the step succeeds and
 * saturates as configured, 1 otherwise. */
#include <stdio.h>
#include "trackslip_controller.h"

int main(void)
{
  const trackslip_params p = {0.65f, 0.35f, 0.80f, 0.0608f};
  const trackslip_gains g = {6.0f, 8.0f, 6.0f, 10.0f, 10.0f, 0.1f};
  const trackslip_limits limits = {TRACKSLIP_A_MIN_DEFAULT, TRACKSLIP_A_MAX_DEFAULT, 2.0f};
  const trackslip_reference ref = {{0.0f, 0.0f, 0.0f}, {0.5f, 0.0f}, {0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}};
  const trackslip_real q[3] = {0.0f, -1.0f, 0.3927f};
  const trackslip_real xi[2] = {0.0f, 0.0f};
  const trackslip_real eta[2] = {0.0f, 0.0f};
  trackslip_ctl ctl;
  trackslip_real tau[2] = {0.0f, 0.0f};
  int rc = trackslip_ctl_init(&ctl, TRACKSLIP_LAW_CORRECTED, &p, &g, &limits, 1.0f);
  if (rc == TRACKSLIP_OK) {
    rc = trackslip_ctl_step(&ctl, q, xi, eta, &ref, 0.001f, tau, NULL);
  }
  printf("%d %.9g %.9g %s\n", rc, (double)tau[0], (double)tau[1], trackslip_strerror(rc));
  return (rc == TRACKSLIP_OK && tau[0] >= -2.0f && tau[0] <= 2.0f && tau[1] >= -2.0f &&
          tau[1] <= 2.0f && (tau[0] == 2.0f || tau[0] == -2.0f || tau[1] == 2.0f ||
                             tau[1] == -2.0f)) ? 0 : 1;
}
