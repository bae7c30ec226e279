/* The sampled loop on the host (controller.period > 0, trackslip_gen.sim.sil): trackslip_sil_run
 * around the model plant, trackslip_sil_run_engine around a plant outside the driver
 * (plant.engine = mujoco, trackslip_gen.sim.engine), with the same controller API,
 * estimator, sensors, delay and hold. Runtime C after the driver's glue, which defines the
 * setup's offsets and lengths (SIM_SETUP_*, SIM_SETUP_N_*: trackslip_gen.sim.sil.setup_layout),
 * the recorded state's (SIM_STATE_*: sil.state_layout), the controller's parameter, gain and
 * limit fields (SIL_PARAMS, SIL_GAINS, SIL_LIMITS: X(field, index) lists) and an engine
 * sample's size and slip (SIL_NENGINE, SIL_ENGINE_I). */

/* measurement.seed from its two exact 32-bit halves in a setup array (trackslip_gen.sim.sil) */
#define SIL_SETUP_SEED(setup) (((uint64_t) (setup)[SIM_SETUP_SEED] << 32) | (uint64_t) (setup)[SIM_SETUP_SEED + 1])

/* The estimated loop's late-fix buffer on the host (trackslip_est_late: a fix arrives
 * measurement.pose_delay periods after its epoch; theta held standing still, below
 * estimator.xi_still): TRACKSLIP_E_NULL when out of memory, else trackslip_est_late_init's. */
static int sil_host_late(sil_state* st, const double* setup)
{
  st->filter.late = (trackslip_est_late*) malloc(sizeof(trackslip_est_late));
  if (st->filter.late == 0) return TRACKSLIP_E_NULL;
  st->filter.pose_delay = (long) setup[SIM_SETUP_POSE_DELAY];
  st->filter.pending_first = 0;
  st->filter.pending_count = 0;
  return trackslip_est_late_init(st->filter.late, (trackslip_real) setup[SIM_SETUP_XI_STILL]);
}

static void sil_host_free(sil_state* st)
{
  free(st->history);
  free(st->filter.late);
}

/* The controller's parameters, the reference and the plant's settings of a host run from its
 * setup array, ctl initialised from them; the code of trackslip_ctl_init. */
static int sil_host_setup(const double* setup, trackslip_params* params_out, trackslip_reference* ref_out,
                          trackslip_ctl* ctl, sil_plant* pl)
{
  trackslip_params params;
  trackslip_gains gains;
  trackslip_limits limits;
  trackslip_reference ref;
  int j, code;
#define SIL_SET_PARAM(field, k) params.field = (trackslip_real) setup[SIM_SETUP_PARAMS + (k)];
#define SIL_SET_GAIN(field, k) gains.field = (trackslip_real) setup[SIM_SETUP_GAINS + (k)];
#define SIL_SET_LIMIT(field, k) limits.field = (trackslip_real) setup[SIM_SETUP_LIMITS + (k)];
  SIL_PARAMS(SIL_SET_PARAM)
  SIL_GAINS(SIL_SET_GAIN)
  SIL_LIMITS(SIL_SET_LIMIT)
  for (j = 0; j < SIM_SETUP_N_QR; ++j) {
    ref.qr[j] = (trackslip_real) setup[SIM_SETUP_QR + j];
    ref.qr_carry[j] = (trackslip_real) 0;
  }
  for (j = 0; j < SIM_SETUP_N_ETA_R; ++j) {
    ref.eta_r[j] = (trackslip_real) setup[SIM_SETUP_ETA_R + j];
    ref.deta_r[j] = (trackslip_real) setup[SIM_SETUP_DETA_R + j];
  }
  code = trackslip_ctl_init(ctl, (int32_t) setup[SIM_SETUP_LAW], &params, &gains, &limits,
                             (trackslip_real) setup[SIM_SETUP_A_HAT0]);
  for (j = 0; j < SIM_SETUP_N_PLANT_P; ++j) pl->p[j] = (casadi_real) setup[SIM_SETUP_PLANT_P + j];
  pl->period = setup[SIM_SETUP_PERIOD];
  pl->substeps = (long) setup[SIM_SETUP_SUBSTEPS];
  pl->delay = (long) setup[SIM_SETUP_DELAY];
  pl->velocity = (int) setup[SIM_SETUP_VELOCITY];
  pl->sensors.pose_every = (long) setup[SIM_SETUP_POSE_EVERY];
  for (j = 0; j < SIM_SETUP_N_POSE_SIGMA; ++j) pl->sensors.pose_sigma[j] = setup[SIM_SETUP_POSE_SIGMA + j];
  pl->sensors.gyro_sigma = setup[SIM_SETUP_GYRO_SIGMA];
  pl->sensors.gyro_bias = setup[SIM_SETUP_GYRO_BIAS];
  pl->sensors.certainty = setup[SIM_SETUP_CERTAINTY] != 0.0;
  *params_out = params;
  *ref_out = ref;
  return code;
}

/* st at the plant state x before the first period: under SIL_ESTIMATED the filter and its
 * late-fix buffer started; the delay's ring buffer allocated. Returns 0, -2 with *code when
 * the estimator API refuses, -3 when out of memory (st freed). */
static long sil_host_start(const sil_plant* pl, sil_state* st, const trackslip_params* params,
                           const double* setup, const double* x, int* code)
{
  int j;
  for (j = 0; j < SIL_NX; ++j) st->x[j] = x[j];
  st->n = 0;
  st->segment = 0;
  st->history = 0;
  st->filter.late = 0;
  if (pl->velocity == SIL_ESTIMATED) {
    *code = sil_filter_init(pl, st, params, setup + SIM_SETUP_EST_Q, setup + SIM_SETUP_EST_SIGMA0,
                            setup[SIM_SETUP_EST_SIGMA_XI], setup[SIM_SETUP_A_HAT0], SIL_SETUP_SEED(setup));
    if (*code != TRACKSLIP_OK) return -2;
    *code = sil_host_late(st, setup);
    if (*code != TRACKSLIP_OK) {
      sil_host_free(st);
      return *code == TRACKSLIP_E_NULL ? -3 : -2;
    }
  }
  st->history = (trackslip_real*) malloc(sizeof(trackslip_real) * SIL_NMEAS * (size_t) (pl->delay + 1));
  if (st->history == 0) {
    sil_host_free(st);
    return -3;
  }
  return 0;
}

/* The recorded state z (trackslip_gen.sim.loop.STATE) of the plant, the reference and the
 * estimates a_hat, theta_hat */
static void sil_host_state(const sil_state* st, const trackslip_reference* ref, trackslip_real a_hat,
                           trackslip_real theta_hat, double* z)
{
  int j;
  for (j = 0; j < SIM_STATE_N_X; ++j) z[SIM_STATE_X + j] = (double) st->x[j];
  for (j = 0; j < SIM_STATE_N_QR; ++j) z[SIM_STATE_QR + j] = (double) ref->qr[j];
  z[SIM_STATE_A_HAT] = (double) a_hat;
  z[SIM_STATE_THETA_HAT] = (double) theta_hat;
}

/* The controller's array estimates (SIL_RECORDED) as one record of SIM_ESTIMATES doubles. */
static void sil_host_estimates(const trackslip_ctl* ctl, double* record)
{
  int j;
#define SIL_RECORD_ESTIMATE(member, at, length) \
  for (j = 0; j < (length); ++j) record[(at) + j] = (double) ctl->member[j];
  SIL_RECORDED(SIL_RECORD_ESTIMATE)
}

/* The controller's period n on the sample the sensors took: the estimator's (SIL_ESTIMATED),
 * then trackslip_ctl_step; a record at t of every `every`-th period and the last (with the
 * estimates before the step, after the estimator's, and the slip i), into *rows, and its
 * array estimates into estimates. Returns the API's code. */
static int sil_host_period(const sil_plant* pl, sil_state* st, trackslip_ctl* ctl,
                           trackslip_reference* ref, const trackslip_real* sample, long n,
                           long n_periods, long every, double i, double* rows, double* estimates,
                           long* n_rows, trackslip_real* tau, trackslip_real* e)
{
  trackslip_real input[SIL_NMEAS], a_hat, theta_hat;
  double z[SIM_NZ], recorded[SIM_ESTIMATES];
  int rc = TRACKSLIP_OK;
  if (pl->velocity == SIL_ESTIMATED) {
    rc = sil_estimate(pl, st, ctl, sample, input);
    sample = input;
  }
  a_hat = ctl->a_hat; /* the estimator's, when it hands the controller its slip */
  theta_hat = ctl->theta_hat;
  sil_host_estimates(ctl, recorded);
  if (rc == TRACKSLIP_OK) {
    rc = trackslip_ctl_step(ctl, sample, sample + SIL_SAMPLE_XI, sample + SIL_SAMPLE_ETA, ref,
                            (trackslip_real) pl->period, tau, e);
  }
  if (rc == TRACKSLIP_OK && pl->velocity == SIL_ESTIMATED) sil_true_error(st, ref, e);
  if (rc == TRACKSLIP_OK && (n % every == 0 || n == n_periods)) {
    int j;
    sil_host_state(st, ref, a_hat, theta_hat, z);
    for (j = 0; j < SIM_ESTIMATES; ++j) estimates[SIM_ESTIMATES * (*n_rows) + j] = recorded[j];
    sim_record(rows + SIM_ROW * (*n_rows)++, (double) n * pl->period, z, i, e, tau);
  }
  return rc;
}

/* The end of period n at t: the API's code rc, then the divergence test of the state (the
 * estimates after the step). Returns 0 to go on, else what the loop returns (st freed): -2
 * with *t_fail = t and *code = rc, -1 with *t_fail = t + period. */
static long sil_host_check(sil_state* st, const trackslip_reference* ref, const trackslip_ctl* ctl, int rc,
                           double t, double period, double bound, double* t_fail, int* code)
{
  double z[SIM_NZ];
  if (rc != TRACKSLIP_OK) {
    *t_fail = t;
    *code = rc;
    sil_host_free(st);
    return -2;
  }
  sil_host_state(st, ref, ctl->a_hat, ctl->theta_hat, z);
  if (sim_diverged(z, bound)) {
    *t_fail = t + period;
    sil_host_free(st);
    return -1;
  }
  return 0;
}

/* Periods 0..n_periods of the sampled loop from the plant state x (advanced in place): a
 * row (SIM_ROW) at every `every`-th period and the last, with the estimates before and
 * e and tau of that period's step, and with it a record of the array estimates before the
 * step (SIM_ESTIMATES) into estimates. Returns the number of rows; -1 with *t_fail when the
 * state diverges (sim_diverged), -2 with *t_fail and *code when the controller API returns
 * an error, -3 when out of memory. */
long trackslip_sil_run(const double* setup, const double* segments, long n_segments,
                       long n_periods, long every, const double* noise, double bound,
                       double* x, double* rows, double* estimates, double* t_fail, int* code)
{
  trackslip_params params;
  trackslip_reference ref;
  trackslip_ctl ctl;
  sil_plant pl;
  sil_state st;
  trackslip_real tau[SIM_NTAU], e[SIM_NE];
  long n, n_rows = 0, started, failed;
  int j, rc;
  *t_fail = 0.0;
  *code = sil_host_setup(setup, &params, &ref, &ctl, &pl);
  if (*code != TRACKSLIP_OK) return -2;
  pl.segments = segments;
  pl.n_segments = n_segments;
  started = sil_host_start(&pl, &st, &params, setup, x, code);
  if (started != 0) return started;
  for (n = 0; n <= n_periods; ++n) {
    const double t = (double) n * pl.period;
    const trackslip_real* sample = sil_measure(&pl, &st, &ctl, noise ? noise + SIL_NETA * n : 0);
    rc = sil_host_period(&pl, &st, &ctl, &ref, sample, n, n_periods, every,
                         sim_slip(sil_segment(&pl, &st, t), t), rows, estimates, &n_rows, tau, e);
    if (rc == TRACKSLIP_OK && n < n_periods) rc = sil_advance(&pl, &st, &ref, tau);
    failed = sil_host_check(&st, &ref, &ctl, rc, t, pl.period, bound, t_fail, code);
    if (failed != 0) return failed;
  }
  for (j = 0; j < SIL_NX; ++j) x[j] = st.x[j];
  sil_host_free(&st);
  return n_rows;
}

/* Periods 0..n_periods of the sampled loop on the plant `advance` (rows and estimates as trackslip_sil_run;
 * a sample of it: trackslip_gen.sim.engine.SAMPLE's first SIL_NENGINE, the pose, wheel speeds
 * and body velocity as a sample of sil_measure, then the slip i = 1 - 1/a it shows).
 * Returns the number of rows; -1 with *t_fail when the state diverges, -2 with *t_fail and
 * *code when the controller API returns an error, -3 when out of memory, -4 with *t_fail
 * when the plant lost the robot. */
long trackslip_sil_run_engine(const double* setup, long n_periods, long every, const double* noise,
                              double bound, sil_engine advance, double* rows, double* estimates,
                              double* t_fail, int* code)
{
  trackslip_params params;
  trackslip_reference ref;
  trackslip_ctl ctl;
  sil_plant pl;
  sil_state st;
  trackslip_real tau[SIM_NTAU], e[SIM_NE];
  double measured[SIL_NENGINE], held[SIM_NTAU];
  long n, n_rows = 0, started, failed;
  int j, rc;
  *t_fail = 0.0;
  *code = sil_host_setup(setup, &params, &ref, &ctl, &pl);
  if (*code != TRACKSLIP_OK) return -2;
  pl.segments = 0;
  pl.n_segments = 0;
  if (advance(0, measured) != 0) return -4;
  started = sil_host_start(&pl, &st, &params, setup, measured, code);
  if (started != 0) return started;
  for (n = 0; n <= n_periods; ++n) {
    const double t = (double) n * pl.period;
    trackslip_real* stored = st.history + SIL_NMEAS * (n % (pl.delay + 1));
    for (j = 0; j < SIL_SAMPLE_ETA; ++j) stored[j] = (trackslip_real) measured[j];
    if (pl.velocity == SIL_ODOMETRY) { /* eta = T(i_hat) xi, as sil_measure */
      casadi_real xi[SIL_NXI], eta[SIL_NETA];
      for (j = 0; j < SIL_NXI; ++j) xi[j] = stored[SIL_SAMPLE_XI + j];
      sil_odometry(&pl, xi, ctl.a_hat, eta);
      for (j = 0; j < SIL_NETA; ++j) stored[SIL_SAMPLE_ETA + j] = noise ? (trackslip_real) ((double) eta[j] + noise[SIL_NETA * n + j]) : eta[j];
    } else {
      for (j = 0; j < SIL_NETA; ++j) {
        stored[SIL_SAMPLE_ETA + j] = (trackslip_real) (noise ? measured[SIL_SAMPLE_ETA + j] + noise[SIL_NETA * n + j]
                                                       : measured[SIL_SAMPLE_ETA + j]);
      }
    }
    rc = sil_host_period(&pl, &st, &ctl, &ref,
                         st.history + SIL_NMEAS * (n < pl.delay ? 0 : (n - pl.delay) % (pl.delay + 1)),
                         n, n_periods, every, measured[SIL_ENGINE_I], rows, estimates, &n_rows, tau, e);
    if (rc == TRACKSLIP_OK && n < n_periods) {
      rc = trackslip_ref_step(&ref, (trackslip_real) pl.period);
      for (j = 0; j < SIM_NTAU; ++j) held[j] = (double) tau[j];
      if (rc == TRACKSLIP_OK && advance(held, measured) != 0) {
        *t_fail = t + pl.period;
        sil_host_free(&st);
        return -4;
      }
      for (j = 0; j < SIL_NX; ++j) st.x[j] = measured[j];
      ++st.n;
    }
    failed = sil_host_check(&st, &ref, &ctl, rc, t, pl.period, bound, t_fail, code);
    if (failed != 0) return failed;
  }
  sil_host_free(&st);
  return n_rows;
}
