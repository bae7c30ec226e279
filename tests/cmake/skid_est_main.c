/* A consumer of the CMake package's skid estimator library: its headers are the skid
 * filter's (found before the C folder's), its init takes seven states and the encoder speeds'
 * deviation, its output two slips.  Prints the return code; exit 0 when init succeeds,
 * refuses theta_R = 0 and gives a = 1/theta for each track. */
#include <stdio.h>
#include "trackslip_est_late.h"

typedef char skid_build[(TRACKSLIP_EST_NS == 7 && TRACKSLIP_EST_NA == 2) ? 1 : -1];

int main(void)
{
  const trackslip_params p = {0.55f, 0.1f, 40.0f, 2.2f, 0.0f};
  trackslip_est_noise noise = {{1e-6f, 1e-6f, 1e-6f, 1e-3f, 1e-3f, 1e-4f, 1e-8f}, 0.005f,
                               {0.01f, 0.01f, 0.01f}, 1.0f};
  trackslip_real s0[7] = {0, 0, 0, 0.8f, 0.5f, 0, 0}, P0[28] = {0}, q[3], eta[2], a[2];
  const trackslip_real xi[2] = {1, 1};
  trackslip_est est;
  int j, k, rc, refused;
  for (j = 0, k = 0; j < 7; k += 7 - j, ++j) P0[k] = (trackslip_real)0.01;
  rc = trackslip_est_init(&est, &p, &noise, s0, P0);
  if (rc == TRACKSLIP_OK) rc = trackslip_est_output(&est, xi, q, eta, a);
  s0[4] = 0;
  refused = trackslip_est_init(&est, &p, &noise, s0, P0) == TRACKSLIP_E_EST_STATE;
  printf("%d %s %s\n", rc, trackslip_strerror(rc), TRACKSLIP_EST_FILTER);
  return (rc == TRACKSLIP_OK && refused && a[0] > 1.2f && a[0] < 1.3f && a[1] > 1.9f && a[1] < 2.1f) ? 0 : 1;
}
