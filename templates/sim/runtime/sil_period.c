/* The sampled loop's period: the sensors' sample, the filter's start and the plant's steps
 * over the period. Runtime C: templates/sim/sil.c.j2 pastes it after the functions that call
 * kernels (sil_plant_rhs, sil_velocity, sil_odometry), the fixed-step tableau's tables
 * (SIM_FIXED_STAGES, sim_fixed_*) and the estimator's indices (SIL_EST_*, sil_est_diagonal). */

/* The loops over the stages unrolled (GCC's pragma, which clang reads too): the tables'
 * entries are then constants, their zero terms gone at compile time, as fast as the
 * written-out stages. */
#if defined(__GNUC__)
#define SIM_UNROLL_STAGES _Pragma("GCC unroll 16")
#else
#define SIM_UNROLL_STAGES
#endif

/* w . k = sum of w[m] k[m stride] over m < n, left to right, the first term alone and the
 * zero weights left out: a tableau row's weighted sum of the stages as the written-out sum
 * (k[m stride] is stage m's value). */
static inline double sim_dot(const double* w, int n, const double* k, int stride)
{
  double sum = 0.0;
  int m, first = 1;
  SIM_UNROLL_STAGES
  for (m = 0; m < n; ++m) {
    if (w[m] != 0.0) {
      sum = first ? w[m] * k[m * stride] : sum + w[m] * k[m * stride];
      first = 0;
    }
  }
  return sum;
}

/* (h / den) (num . k): a weight row of the fixed-step tableau (sim_fixed_a[s], sim_fixed_b)
 * as trackslip_gen.tableau.increment writes it */
static inline double sim_step_increment(const double* num, double den, const double* k, int stride, double h)
{
  return (h / den) * sim_dot(num, SIM_FIXED_STAGES, k, stride);
}

/* c h for c = (numerator, denominator), as trackslip_gen.tableau.offset writes it */
static double sim_step_offset(const double* c, double h)
{
  return h * c[0] / c[1];
}

/* Sample the plant at t = n period into the ring buffer (noise: the body velocity's, or
 * NULL); returns the sample the controller gets: that of `delay` periods ago, the first
 * one until then. */
static const trackslip_real* sil_measure(const sil_plant* pl, sil_state* st,
                                         const trackslip_ctl* ctl, const double* noise)
{
  const double t = (double) st->n * pl->period;
  const casadi_real slip = (casadi_real) sim_slip(sil_segment(pl, st, t), t);
  trackslip_real* sample = st->history + SIL_NMEAS * (st->n % (pl->delay + 1));
  casadi_real xi[SIL_NXI], eta[SIL_NETA];
  int j;
  for (j = 0; j < SIL_NQ; ++j) sample[j] = (trackslip_real) st->x[j];
  for (j = 0; j < SIL_NXI; ++j) xi[j] = sample[SIL_SAMPLE_XI + j] = (trackslip_real) st->x[SIL_NQ + j];
  if (pl->velocity == SIL_ODOMETRY) {
    sil_odometry(pl, xi, ctl->a_hat, eta);
  } else {
    sil_velocity(pl, xi, slip, eta);
  }
  for (j = 0; j < SIL_NETA; ++j) {
    sample[SIL_SAMPLE_ETA + j] = noise ? (trackslip_real) ((double) eta[j] + noise[j]) : eta[j];
  }
  return st->history + SIL_NMEAS * (st->n < pl->delay ? 0 : (st->n - pl->delay) % (pl->delay + 1));
}

/* The period after the controller's step: the reference by trackslip_ref_step, the plant by
 * `substeps` steps of the fixed-step tableau under the held torque; returns
 * trackslip_ref_step's code. */
static int sil_advance(const sil_plant* pl, sil_state* st, trackslip_reference* ref,
                       const trackslip_real* tau)
{
  const double h = pl->period / (double) pl->substeps;
  double k[SIM_FIXED_STAGES][SIL_NX], xs[SIL_NX];
  long m;
  int j, s;
  const int rc = trackslip_ref_step(ref, (trackslip_real) pl->period);
  if (rc != TRACKSLIP_OK) return rc;
  for (m = 0; m < pl->substeps; ++m) {
    const double t = (double) st->n * pl->period + (double) m * h;
    const double* segment = sil_segment(pl, st, t);
    sil_plant_rhs(pl, segment, t, st->x, tau, k[0]);
    SIM_UNROLL_STAGES
    for (s = 1; s < SIM_FIXED_STAGES; ++s) {
      for (j = 0; j < SIL_NX; ++j) {
        xs[j] = st->x[j] + sim_step_increment(sim_fixed_a[s], sim_fixed_a_den[s], &k[0][j], SIL_NX, h);
      }
      sil_plant_rhs(pl, segment, t + sim_step_offset(sim_fixed_c[s], h), xs, tau, k[s]);
    }
    for (j = 0; j < SIL_NX; ++j) {
      st->x[j] = st->x[j] + sim_step_increment(sim_fixed_b, sim_fixed_b_den, &k[0][j], SIL_NX, h);
    }
  }
  ++st->n;
  return TRACKSLIP_OK;
}

/* Start the filter of the estimated loop (SIL_ESTIMATED) as every caller does: at the
 * plant's initial pose st->x, each slip factor (TRACKSLIP_EST_POSITIVE) 1/a_hat0, the rest
 * (the gyro's bias, the skid filter's x_0) 0, P0 diagonal of sigma0^2, the process noise q,
 * the encoder speeds' deviation sigma_xi (when the filter takes it: TRACKSLIP_EST_SPEED_NOISE)
 * and the sensors' deviations of pl->sensors; the noise generator seeded. Returns
 * trackslip_est_init's code. */
static int sil_filter_init(const sil_plant* pl, sil_state* st, const trackslip_params* params,
                           const double* q, const double* sigma0, double sigma_xi, double a_hat0,
                           uint64_t seed)
{
  static const int positive[TRACKSLIP_EST_N_POSITIVE] = TRACKSLIP_EST_POSITIVE;
  trackslip_est_noise noise;
  trackslip_real s0[SIL_NEST], P0[SIL_NEST_P] = {0};
  int j;
  for (j = 0; j < SIL_NEST; ++j) {
    noise.q[j] = (trackslip_real) q[j];
    s0[j] = j < SIL_NQ ? (trackslip_real) st->x[j] : (trackslip_real) 0;
  }
  noise.sigma_gyro = (trackslip_real) pl->sensors.gyro_sigma;
  for (j = 0; j < SIL_NQ; ++j) noise.sigma_pose[j] = (trackslip_real) pl->sensors.pose_sigma[j];
#if TRACKSLIP_EST_SPEED_NOISE
  noise.sigma_xi = (trackslip_real) sigma_xi;
#else
  (void) sigma_xi;
#endif
  for (j = 0; j < TRACKSLIP_EST_N_POSITIVE; ++j) s0[positive[j]] = (trackslip_real) (1.0 / a_hat0);
  for (j = 0; j < SIL_NEST; ++j) P0[sil_est_diagonal[j]] = (trackslip_real) (sigma0[j] * sigma0[j]);
  st->filter.rng = seed;
  st->filter.has_spare = 0;
  return trackslip_est_init(&st->filter.est, params, &noise, s0, P0);
}
