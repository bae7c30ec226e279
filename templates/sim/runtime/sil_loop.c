/* The sampled loop's state and what needs no generated code: the slip of a segment, the
 * sensors', the filter's and the plant's records, the slip segment of a time, the noise
 * generator (splitmix64, Box-Muller) and the estimator's period (fixes on time, or late
 * through trackslip_est_late). Runtime C, not a template: templates/sim/sil.c.j2 pastes it
 * after its definitions, which it uses (SIL_NX, SIL_NQ, SIL_NXI, SIL_NETA, SIL_NP,
 * SIL_NSEGMENT, SIL_NMEAS, SIL_SAMPLE_*, SIL_PENDING, SIL_TRUE/ODOMETRY/ESTIMATED, the slip's
 * terms SIM_SLIP_*), before the functions that call kernels. */

/* Hooks around each estimator call of sil_estimate (`call`: predict, update_gyro,
 * update_pose, output): empty here; the firmware counts the instructions between them. */
#ifndef SIL_ESTIMATOR_BEGIN
#define SIL_ESTIMATOR_BEGIN(call) ((void) 0)
#define SIL_ESTIMATOR_END(call) ((void) 0)
#endif

/* The slip i(t) of a segment (its coefficients: SIM_SLIP_*, rendered from
 * trackslip_gen.sim.profile.SLIP), the sine part only when it has one. */
static double sim_slip(const double* segment, double t)
{
  double value = SIM_SLIP_LINEAR;
  if (SIM_SLIP_HAS_SINE) value = value + SIM_SLIP_SINE;
  return value;
}

/* di/dt of sim_slip (trackslip_gen.sim.profile.SLIP_RATE) */
static double sim_slip_rate(const double* segment, double t)
{
  double rate = SIM_SLIP_RATE_LINEAR;
  if (SIM_SLIP_HAS_SINE) rate = rate + SIM_SLIP_RATE_SINE;
  return rate;
}

/* The sensors of the estimated loop (SIL_ESTIMATED): a gyro every period, a pose fix every
 * pose_every periods, Gaussian noise of these deviations (seeded, sil_gauss). */
typedef struct {
  long pose_every;
  double pose_sigma[SIL_NQ]; /* m, m, rad */
  double gyro_sigma, gyro_bias; /* rad/s */
  int certainty; /* controller.slip_source = estimator: the controller's a_hat is the filter's */
} sil_sensors;

/* The estimator and its sensors' state. */
typedef struct {
  trackslip_est est;
  trackslip_real xi[SIL_NXI]; /* the last period's wheel speeds: the next prediction's input */
  uint64_t rng; /* splitmix64 */
  double spare; /* Box-Muller's second value, when has_spare */
  int has_spare;
#ifdef TRACKSLIP_EST_LATE_H
  /* Late fixes and the standstill freeze (trackslip_est_late.h; NULL: fixes on time, no
   * freeze): a fix taken at period n arrives at n + pose_delay. */
  trackslip_est_late* late;
  long pose_delay;
  trackslip_real pending[SIL_PENDING][SIL_NQ];
  uint32_t pending_stamp[SIL_PENDING];
  long pending_first, pending_count;
#endif
} sil_filter;

/* The plant side of the loop: the true slip, the true robot, the sampling. */
typedef struct {
  const double* segments; /* n_segments rows of SIL_NSEGMENT (sim_slip), switches on the sub-step grid */
  long n_segments;
  casadi_real p[SIL_NP]; /* the plant's robot (b, r, m, I) */
  double period; /* the control period, s */
  long substeps; /* plant steps per period */
  long delay; /* measurement delay, periods */
  int velocity; /* SIL_TRUE, SIL_ODOMETRY or SIL_ESTIMATED */
  sil_sensors sensors; /* SIL_ESTIMATED */
} sil_plant;

typedef struct {
  double x[SIL_NX]; /* the plant's state */
  long n; /* periods done: t = n period */
  long segment; /* the slip segment of the last time asked */
  trackslip_real* history; /* the ring buffer: (delay + 1) samples of SIL_NMEAS */
  sil_filter filter; /* SIL_ESTIMATED */
} sil_state;

/* The slip segment of time t (t never decreases). */
static const double* sil_segment(const sil_plant* pl, sil_state* st, double t)
{
  while (st->segment + 1 < pl->n_segments && t >= pl->segments[SIL_NSEGMENT * (st->segment + 1)]) ++st->segment;
  return pl->segments + SIL_NSEGMENT * st->segment;
}

/* A uniform deviate in (0, 1) of splitmix64 (Steele, Lea, Flood 2014). */
static double sil_uniform(uint64_t* state)
{
  uint64_t z = (*state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return ((double) (z >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

/* A standard normal deviate (Box-Muller, in pairs), in double on every target. */
static double sil_gauss(sil_filter* f)
{
  double radius, angle;
  if (f->has_spare) {
    f->has_spare = 0;
    return f->spare;
  }
  radius = sqrt(-2.0 * log(sil_uniform(&f->rng)));
  angle = 6.283185307179586 * sil_uniform(&f->rng);
  f->spare = radius * sin(angle);
  f->has_spare = 1;
  return radius * cos(angle);
}

#ifdef TRACKSLIP_EST_LATE_H
/* sil_estimate's filter through trackslip_est_late: the period (prediction over the last
 * period with its wheel speeds, gyro update, theta held standing still), a pose fix taken
 * every pose_every periods (pose + noise, stamped n) and held until it arrives pose_delay
 * periods later, then applied at its stamp. Returns the first API error, or TRACKSLIP_OK. */
static int sil_estimate_late(const sil_plant* pl, sil_state* st, const trackslip_real* sample)
{
  const sil_sensors* sn = &pl->sensors;
  sil_filter* f = &st->filter;
  const double gyro = (double) sample[SIL_SAMPLE_OMEGA] + sn->gyro_bias + sn->gyro_sigma * sil_gauss(f);
  const trackslip_real dt = st->n > 0 ? (trackslip_real) pl->period : (trackslip_real) 0;
  int j, rc = trackslip_est_late_period(&f->est, f->late, f->xi, dt, sample + SIL_SAMPLE_XI, (trackslip_real) gyro,
                                        (uint32_t) st->n);
  if (rc == TRACKSLIP_OK && st->n % sn->pose_every == 0) {
    const long slot = (f->pending_first + f->pending_count) % SIL_PENDING;
    if (f->pending_count == SIL_PENDING) return TRACKSLIP_E_FIX_STAMP;
    for (j = 0; j < SIL_NQ; ++j) {
      f->pending[slot][j] = (trackslip_real) ((double) sample[j] + sn->pose_sigma[j] * sil_gauss(f));
    }
    f->pending_stamp[slot] = (uint32_t) st->n;
    ++f->pending_count;
  }
  while (rc == TRACKSLIP_OK && f->pending_count > 0 &&
         (long) f->pending_stamp[f->pending_first] + f->pose_delay <= st->n) {
    rc = trackslip_est_late_fix(&f->est, f->late, f->pending[f->pending_first],
                                f->pending_stamp[f->pending_first]);
    f->pending_first = (f->pending_first + 1) % SIL_PENDING;
    --f->pending_count;
  }
  return rc;
}
#endif

/* The filter's period n with fixes on time: the prediction over the last period from its
 * wheel speeds, the gyro's update (omega + bias + noise), a pose fix (pose + noise) every
 * pose_every periods, stamped n. Returns the first API error, or TRACKSLIP_OK. */
static int sil_estimate_on_time(const sil_plant* pl, sil_state* st, const trackslip_real* sample)
{
  const sil_sensors* sn = &pl->sensors;
  sil_filter* f = &st->filter;
  trackslip_real z[SIL_NQ];
  int j, rc = TRACKSLIP_OK;
  if (st->n > 0) {
    SIL_ESTIMATOR_BEGIN(predict);
    rc = trackslip_est_predict(&f->est, f->xi, (trackslip_real) pl->period);
    SIL_ESTIMATOR_END(predict);
  }
  if (rc == TRACKSLIP_OK) {
    const double gyro = (double) sample[SIL_SAMPLE_OMEGA] + sn->gyro_bias + sn->gyro_sigma * sil_gauss(f);
    const trackslip_real reading = (trackslip_real) gyro;
    SIL_ESTIMATOR_BEGIN(update_gyro);
    rc = trackslip_est_update_gyro(&f->est, sample + SIL_SAMPLE_XI, reading);
    SIL_ESTIMATOR_END(update_gyro);
  }
  if (rc == TRACKSLIP_OK && st->n % sn->pose_every == 0) {
    for (j = 0; j < SIL_NQ; ++j) z[j] = (trackslip_real) ((double) sample[j] + sn->pose_sigma[j] * sil_gauss(f));
    SIL_ESTIMATOR_BEGIN(update_pose);
    rc = trackslip_est_update_pose(&f->est, z, (uint32_t) st->n);
    SIL_ESTIMATOR_END(update_pose);
  }
  return rc;
}

/* The controller's input (q, xi, eta) of period n from the true sample (SIL_ESTIMATED):
 * the filter's period (sil_estimate_on_time, or with late fixes sil_estimate_late), then
 * its output; with `certainty` the controller's a_hat is set to the filter's slip (its
 * first: config refuses certainty with the skid filter's two), clamped onto [a_min, a_max].
 * Returns the first API error, or TRACKSLIP_OK. */
static int sil_estimate(const sil_plant* pl, sil_state* st, trackslip_ctl* ctl,
                        const trackslip_real* sample, trackslip_real* input)
{
  const sil_sensors* sn = &pl->sensors;
  sil_filter* f = &st->filter;
  trackslip_real a[TRACKSLIP_EST_NA];
  int j;
#ifdef TRACKSLIP_EST_LATE_H
  int rc = f->late != 0 ? sil_estimate_late(pl, st, sample) : sil_estimate_on_time(pl, st, sample);
#else
  int rc = sil_estimate_on_time(pl, st, sample);
#endif
  for (j = 0; j < SIL_NXI; ++j) f->xi[j] = input[SIL_SAMPLE_XI + j] = sample[SIL_SAMPLE_XI + j];
  SIL_ESTIMATOR_BEGIN(output);
  if (rc == TRACKSLIP_OK) rc = trackslip_est_output(&f->est, sample + SIL_SAMPLE_XI, input, input + SIL_SAMPLE_ETA, a);
  if (rc == TRACKSLIP_OK && sn->certainty) {
    rc = trackslip_ctl_set_slip(ctl, a[0] < ctl->a_min ? ctl->a_min : (a[0] > ctl->a_max ? ctl->a_max : a[0]));
  }
  SIL_ESTIMATOR_END(output);
  return rc;
}
