/* The continuous loop's right-hand side, record, clamp, divergence test and fixed-step chunk
 * (trackslip_gen.sim.loop): runtime C after the driver's glue, which defines the sizes
 * (SIM_NZ, SIM_NNOISE, SIM_NC, SIM_ROW, SIM_NE, SIM_NTAU, SIM_SZ_*), the row's fields
 * (SIM_ROW_*), the fixed-step tableau (sim_fixed_*, sim_step_increment: sil.c.j2 and
 * runtime/sil_period.c), the laws' constants, bounds and estimates (sim_n_constants,
 * sim_bounds_at, sim_estimate, sim_estimate_bounds) and their closed loops' calls
 * (SIM_LAW_CALLS). */

/* The loop's constant inputs: those of the law's closed-loop function after (z, i, di,
 * noise), in its order (trackslip_gen.sim.loop.Loop.array), in the kernels' precision in
 * c and as given (double, for the bounds of sim_clamp) in constants. */
typedef struct {
  casadi_real c[SIM_NC];
  const double* constants;
  int law; /* an index of trackslip_gen.sim.loop.LAWS (SIM_LAW_CALLS names them) */
} sim_loop;

static void sim_loop_init(sim_loop* loop, const double* constants, int law)
{
  int j;
  for (j = 0; j < sim_n_constants[law]; ++j) loop->c[j] = (casadi_real) constants[j];
  loop->constants = constants;
  loop->law = law;
}

/* dz = f(z) at time t of the segment (slip i and di/dt from it): the law's generated
 * closed loop (SIM_LAW_CALLS, on these locals); e and tau are its other outputs. */
static void sim_rhs(const sim_loop* loop, const double* segment, double t, const double* noise,
                    const double* z, double* dz, casadi_real* e, casadi_real* tau)
{
  const casadi_real* arg[SIM_SZ_ARG];
  casadi_real* res[SIM_SZ_RES];
  casadi_int iw[SIM_SZ_IW];
  casadi_real w[SIM_SZ_W];
  casadi_real zc[SIM_NZ], dzc[SIM_NZ], slip, slip_rate, noise_c[SIM_NNOISE] = {0};
  int j;
  for (j = 0; j < SIM_NZ; ++j) zc[j] = (casadi_real) z[j];
  slip = (casadi_real) sim_slip(segment, t);
  slip_rate = (casadi_real) sim_slip_rate(segment, t);
  if (noise) {
    for (j = 0; j < SIM_NNOISE; ++j) noise_c[j] = (casadi_real) noise[j];
  }
  switch (loop->law) {
  SIM_LAW_CALLS
  }
  for (j = 0; j < SIM_NZ; ++j) dz[j] = (double) dzc[j];
}

/* The estimates of z clamped onto their bounds, when the law projects them
 * (trackslip_gen.sim.loop.Loop.clamp); returns whether one moved */
static int sim_clamp(const sim_loop* loop, double* z)
{
  const double* bounds;
  int n, moved = 0;
  if (sim_bounds_at[loop->law] < 0) return 0;
  bounds = loop->constants + sim_bounds_at[loop->law];
  for (n = 0; n < SIM_N_ESTIMATES; ++n) {
    const int at = sim_estimate[n];
    const double lo = bounds[sim_estimate_bounds[n]], hi = bounds[sim_estimate_bounds[n] + 1];
    const double x = z[at] < lo ? lo : (z[at] > hi ? hi : z[at]);
    moved = moved || x != z[at];
    z[at] = x;
  }
  return moved;
}

/* A record (trackslip_gen.sim.loop.ROW): t, the state z, the slip i, then e and tau */
static void sim_record(double* row, double t, const double* z, double i, const casadi_real* e,
                       const casadi_real* tau)
{
  int j;
  row[0] = t;
  for (j = 0; j < SIM_NZ; ++j) row[1 + j] = z[j];
  row[SIM_ROW_I] = i;
  for (j = 0; j < SIM_NE; ++j) row[SIM_ROW_E + j] = (double) e[j];
  for (j = 0; j < SIM_NTAU; ++j) row[SIM_ROW_TAU + j] = (double) tau[j];
}

/* The record at time t of the segment */
static void sim_row(const sim_loop* loop, const double* segment, double t, const double* noise,
                    const double* z, double* row)
{
  double dz[SIM_NZ];
  casadi_real e[SIM_NE], tau[SIM_NTAU];
  sim_rhs(loop, segment, t, noise, z, dz, e, tau);
  sim_record(row, t, z, sim_slip(segment, t), e, tau);
}

int trackslip_sim_sample(const double* constants, int law, const double* segment, double h,
                         long k, const double* noise, const double* z, double* row)
{
  sim_loop loop;
  sim_loop_init(&loop, constants, law);
  sim_row(&loop, segment, segment[0] + (double) k * h, noise, z, row);
  return 0;
}

/* 1 when the state has diverged: a component is not finite or exceeds bound in magnitude
 * (the one divergence test of both integrators, as trackslip_gen.sim.rk4.has_diverged) */
static int sim_diverged(const double* z, double bound)
{
  int j;
  for (j = 0; j < SIM_NZ; ++j) {
    if (!(fabs(z[j]) <= bound)) return 1; /* NaN compares false */
  }
  return 0;
}

/* Steps k_begin..k_end-1 of a segment of n steps h of the fixed-step tableau (sim_fixed_*;
 * noise: SIM_NNOISE values a step, or NULL), recording a row after every `every`-th step
 * and after the last. Returns the number of rows, or -1 with *t_fail set when the state
 * diverges (sim_diverged). */
long trackslip_sim_chunk(const double* constants, int law, const double* segment, double h,
                         long n, long every, long k_begin, long k_end, const double* noise,
                         double bound, double* z, double* rows, double* t_fail)
{
  sim_loop loop;
  double k[SIM_FIXED_STAGES][SIM_NZ], zs[SIM_NZ];
  casadi_real e[SIM_NE], tau[SIM_NTAU];
  long step, n_rows = 0;
  int j, s;
  sim_loop_init(&loop, constants, law);
  for (step = k_begin; step < k_end; ++step) {
    const double* nk = noise ? noise + SIM_NNOISE * (step - k_begin) : 0;
    double t = segment[0] + (double) step * h;
    sim_rhs(&loop, segment, t, nk, z, k[0], e, tau);
    SIM_UNROLL_STAGES
    for (s = 1; s < SIM_FIXED_STAGES; ++s) {
      for (j = 0; j < SIM_NZ; ++j) {
        zs[j] = z[j] + sim_step_increment(sim_fixed_a[s], sim_fixed_a_den[s], &k[0][j], SIM_NZ, h);
      }
      sim_rhs(&loop, segment, t + sim_step_offset(sim_fixed_c[s], h), nk, zs, k[s], e, tau);
    }
    for (j = 0; j < SIM_NZ; ++j) {
      z[j] = z[j] + sim_step_increment(sim_fixed_b, sim_fixed_b_den, &k[0][j], SIM_NZ, h);
    }
    sim_clamp(&loop, z);
    if (sim_diverged(z, bound)) {
      *t_fail = segment[0] + (double) (step + 1) * h;
      return -1;
    }
    if ((step + 1) % every == 0 || step + 1 == n) {
      sim_row(&loop, segment, segment[0] + (double) (step + 1) * h, nk, z, rows + SIM_ROW * n_rows);
      ++n_rows;
    }
  }
  return n_rows;
}
