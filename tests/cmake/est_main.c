/* A consumer of the CMake package's estimator library: the late-fix layer's buffer set up
 * (trackslip_est_late.c, which the library must hold), then the controller's error text.
 * Prints the return code; exit 0 when init succeeds and rejects a NaN threshold. */
#include <math.h>
#include <stdio.h>
#include "trackslip_est_late.h"

int main(void)
{
  trackslip_est_late late;
  const int rc = trackslip_est_late_init(&late, (trackslip_real)0.01);
  const int nan_rc = trackslip_est_late_init(&late, (trackslip_real)NAN);
  printf("%d %s\n", rc, trackslip_strerror(rc));
  return (rc == TRACKSLIP_OK && nan_rc == TRACKSLIP_E_XI) ? 0 : 1;
}
