/* The sampled loop's calls of the kernels: the plant's right-hand side, the body velocity,
 * the wheel odometry and the tracking error. Runtime C: templates/sim/sil.c.j2 pastes it
 * after runtime/sil_loop.c and its wiring of each call (SIL_CALL_*: arg and res filled from
 * the locals named here, then the kernel), in work arrays that fit every kernel
 * (SIL_SZ_*). */

/* dx = the plant's right-hand side at time t under the held torque */
static void sil_plant_rhs(const sil_plant* pl, const double* segment, double t, const double* x,
                          const trackslip_real* tau, double* dx)
{
  const casadi_real* arg[SIL_SZ_ARG];
  casadi_real* res[SIL_SZ_RES];
  casadi_int iw[SIL_SZ_IW];
  casadi_real w[SIL_SZ_W];
  casadi_real xc[SIL_NX], dxc[SIL_NX];
  const casadi_real slip = (casadi_real) sim_slip(segment, t);
  const casadi_real slip_rate = (casadi_real) sim_slip_rate(segment, t);
  int j;
  for (j = 0; j < SIL_NX; ++j) xc[j] = (casadi_real) x[j];
  SIL_CALL_PLANT;
  for (j = 0; j < SIL_NX; ++j) dx[j] = (double) dxc[j];
}

/* eta = T(i) xi: the body velocity at the true slip i (SIL_TRUE) */
static void sil_velocity(const sil_plant* pl, const casadi_real* xi, casadi_real slip, casadi_real* eta)
{
  const casadi_real* arg[SIL_SZ_ARG];
  casadi_real* res[SIL_SZ_RES];
  casadi_int iw[SIL_SZ_IW];
  casadi_real w[SIL_SZ_W];
  SIL_CALL_VELOCITY;
}

/* eta = T(i_hat) xi: the wheel odometry at the controller's a_hat (SIL_ODOMETRY) */
static void sil_odometry(const sil_plant* pl, const casadi_real* xi, casadi_real a_hat, casadi_real* eta)
{
  const casadi_real* arg[SIL_SZ_ARG];
  casadi_real* res[SIL_SZ_RES];
  casadi_int iw[SIL_SZ_IW];
  casadi_real w[SIL_SZ_W];
  SIL_CALL_ODOMETRY;
}

/* e1..e3 of the true pose against the reference (the controller's e is of the pose it was
 * given), for the record. */
static void sil_true_error(const sil_state* st, const trackslip_reference* ref, trackslip_real* e)
{
  const casadi_real* arg[SIL_SZ_ARG];
  casadi_real* res[SIL_SZ_RES];
  casadi_int iw[SIL_SZ_IW];
  casadi_real w[SIL_SZ_W];
  casadi_real pose[SIL_NQ];
  int j;
  for (j = 0; j < SIL_NQ; ++j) pose[j] = (casadi_real) st->x[j];
  SIL_CALL_TRACKING_ERROR;
}
