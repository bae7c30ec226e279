/* The error-controlled integrator of the C driver, DOPRI5 (Dormand-Prince 5(4) with its
 * continuous extension; first-same-as-last), its step-size control as scipy's RK45, the
 * sink its rows go to and the batch of many runs (trackslip_sim_batch, trackslip_gen.sim.batch).
 *
 * Runtime C, not a template: the driver (templates/sim/driver.c.j2) pastes it after its
 * definitions, which it uses: SIM_NZ, SIM_ROW, SIM_NE, SIM_NTAU and the row's offsets
 * SIM_ROW_TAU, SIM_ROW_E, SIM_ROW_A_HAT, SIM_ROW_I; SIM_RK_STAGES and the step control's
 * exponent SIM_RK_EXPONENT; the failure codes
 * SIM_E_*; the batch records' SIM_RUN*, SIM_SEGMENT*, SIM_RESULT*, SIM_SEGMENT_RESULT*
 * (trackslip_gen.sim.records); sim_loop with sim_loop_init, sim_rhs, sim_row, sim_clamp
 * and sim_diverged; the tableau as tables (sim_rk_c, sim_rk_a, sim_rk_e, sim_rk_p with
 * SIM_RK_DENSE_ORDER, and the rows of p not all zero, sim_rk_dense_rows with SIM_RK_DENSE_N),
 * and sim_dot and SIM_UNROLL_STAGES (runtime/sil_period.c).
 */

/* step size control as scipy's RK45: h_new = h * clamp(0.9 err^SIM_RK_EXPONENT, 0.2, 10) */
#define SIM_RK_SAFETY 0.9
#define SIM_RK_MIN_FACTOR 0.2
#define SIM_RK_MAX_FACTOR 10.0

/* One step from (t, z) to t1 = t + h: z1 the result, k[s] the stages, k[0] = f(t, z),
 * tau1 the torque at (t1, z1) (the last stage's, FSAL). */
typedef struct {
  double t, t1, h;
  double z[SIM_NZ], z1[SIM_NZ], k[SIM_RK_STAGES][SIM_NZ];
  casadi_real tau1[SIM_NTAU];
} sim_rk_step;

/* dz = f(t, z): the loop at the slip of time t, without noise; its torque into tau_out
 * unless that is NULL */
static void sim_f(const sim_loop* loop, const double* segment, double t, const double* z, double* dz,
                  casadi_real* tau_out)
{
  casadi_real e[SIM_NE], tau[SIM_NTAU];
  sim_rhs(loop, segment, t, 0, z, dz, e, tau_out ? tau_out : tau);
}

/* the RMS norm of v / scale */
static double sim_norm(const double* v, const double* scale)
{
  double sum = 0.0;
  int j;
  for (j = 0; j < SIM_NZ; ++j) sum += (v[j] / scale[j]) * (v[j] / scale[j]);
  return sqrt(sum) / sqrt((double) SIM_NZ);
}

/* the least step from t: h_min, and at least 10 units in the last place of t */
/* The stages after the first and z1 (the last stage's argument, FSAL) of the tableau
 * (sim_rk_c, sim_rk_a); returns the RMS norm of the error estimate (sim_rk_e) relative to
 * atol + rtol max(|z|, |z1|). */
static double sim_rk_attempt(const sim_loop* loop, const double* segment, sim_rk_step* st,
                             const double* rtol, const double* atol)
{
  double zs[SIM_NZ], error[SIM_NZ], scale[SIM_NZ], h = st->h;
  int j, s;
  SIM_UNROLL_STAGES
  for (s = 1; s < SIM_RK_STAGES; ++s) {
    const int last = s == SIM_RK_STAGES - 1;
    double* target = last ? st->z1 : zs;
    for (j = 0; j < SIM_NZ; ++j) target[j] = st->z[j] + h * sim_dot(sim_rk_a[s], SIM_RK_STAGES, &st->k[0][j], SIM_NZ);
    sim_f(loop, segment, st->t + sim_rk_c[s] * h, target, st->k[s], last ? st->tau1 : 0);
  }
  for (j = 0; j < SIM_NZ; ++j) {
    error[j] = h * sim_dot(sim_rk_e, SIM_RK_STAGES, &st->k[0][j], SIM_NZ);
    scale[j] = atol[j] + fmax(fabs(st->z[j]), fabs(st->z1[j])) * rtol[j];
  }
  return sim_norm(error, scale);
}

/* z(t + theta h) by the continuous extension of the step: the weight of stage s is
 * sum_m p[s][m] theta^(m+1) by Horner's rule (zero coefficients left out), over the stages
 * whose row is not all zero (sim_rk_dense_rows), left to right. */
static void sim_rk_dense(const sim_rk_step* st, double theta, double* z)
{
  double w[SIM_RK_DENSE_N];
  int n, m, j;
  SIM_UNROLL_STAGES
  for (n = 0; n < SIM_RK_DENSE_N; ++n) {
    const double* p = sim_rk_p[sim_rk_dense_rows[n]];
    double v = 0.0;
    int started = 0;
    SIM_UNROLL_STAGES
    for (m = SIM_RK_DENSE_ORDER - 1; m >= 0; --m) {
      if (p[m] != 0.0) {
        v = started ? p[m] + theta * v : p[m];
        started = 1;
      } else if (started) {
        v = theta * v;
      }
    }
    w[n] = theta * v;
  }
  for (j = 0; j < SIM_NZ; ++j) {
    double sum = w[0] * st->k[sim_rk_dense_rows[0]][j];
    SIM_UNROLL_STAGES
    for (n = 1; n < SIM_RK_DENSE_N; ++n) sum = sum + w[n] * st->k[sim_rk_dense_rows[n]][j];
    z[j] = st->z[j] + st->h * sum;
  }
}

static double sim_min_step(double t, double h_min)
{
  return fmax(h_min, 10.0 * (nextafter(t, INFINITY) - t));
}

/* The first step size from (t, z), f0 = f(t, z), at most span: Hairer, Norsett & Wanner,
 * Solving ODEs I, II.4, as scipy's select_initial_step. */
static double sim_rk_initial_step(const sim_loop* loop, const double* segment, double t,
                                  double span, const double* z, const double* f0,
                                  const double* rtol, const double* atol)
{
  double scale[SIM_NZ], z1[SIM_NZ], f1[SIM_NZ], d0, d1, d2, h0, h1;
  int j;
  for (j = 0; j < SIM_NZ; ++j) scale[j] = atol[j] + fabs(z[j]) * rtol[j];
  d0 = sim_norm(z, scale);
  d1 = sim_norm(f0, scale);
  h0 = fmin(d0 < 1e-5 || d1 < 1e-5 ? 1e-6 : 0.01 * d0 / d1, span);
  for (j = 0; j < SIM_NZ; ++j) z1[j] = z[j] + h0 * f0[j];
  sim_f(loop, segment, t + h0, z1, f1, 0);
  for (j = 0; j < SIM_NZ; ++j) f1[j] -= f0[j];
  d2 = sim_norm(f1, scale) / h0;
  if (d1 <= 1e-15 && d2 <= 1e-15) h1 = fmax(1e-6, 1e-3 * h0);
  else h1 = pow(0.01 / fmax(d1, d2), -SIM_RK_EXPONENT);
  return fmin(fmin(100.0 * h0, h1), span);
}

/* Where the rows go: every row into rows (trackslip_sim_dopri5), or, with rows NULL,
 * only what trackslip_sim_batch measures (trackslip_gen.sim.batch): the largest |tau| over
 * the rows and the accepted steps' ends, the largest |e| over the rows at t >= window, and
 * the last row's a_hat and slip i. A NaN among the values compared sticks, as numpy's max. */
typedef struct {
  double* rows;
  double window, peak_abs_tau, max_e, a_hat, i;
} sim_sink;

static double sim_max(double peak, double v)
{
  return (v > peak || isnan(v)) && !isnan(peak) ? v : peak;
}

/* the n-th row of the segment to the sink */
static void sim_sink_put(sim_sink* sink, long n, const double* row)
{
  int j;
  if (sink->rows) {
    for (j = 0; j < SIM_ROW; ++j) sink->rows[SIM_ROW * n + j] = row[j];
    return;
  }
  for (j = 0; j < SIM_NTAU; ++j) sink->peak_abs_tau = sim_max(sink->peak_abs_tau, fabs(row[SIM_ROW_TAU + j]));
  if (row[0] >= sink->window) {
    for (j = 0; j < SIM_NE; ++j) sink->max_e = sim_max(sink->max_e, fabs(row[SIM_ROW_E + j]));
  }
  sink->a_hat = row[SIM_ROW_A_HAT];
  sink->i = row[SIM_ROW_I];
}

/* Rows at the times[n_rows..] within the step (at t1 itself, z1); returns the new n_rows. */
static long sim_rk_record(const sim_loop* loop, const double* segment, const sim_rk_step* st,
                          const double* times, long n_times, long n_rows, sim_sink* sink)
{
  double z[SIM_NZ], row[SIM_ROW];
  for (; n_rows < n_times && times[n_rows] <= st->t1; ++n_rows) {
    if (times[n_rows] == st->t1) {
      sim_row(loop, segment, st->t1, 0, st->z1, row);
    } else {
      sim_rk_dense(st, (times[n_rows] - st->t) / st->h, z);
      sim_clamp(loop, z);
      sim_row(loop, segment, times[n_rows], 0, z, row);
    }
    sim_sink_put(sink, n_rows, row);
  }
  return n_rows;
}

/* One accepted step from st->t towards t_end, h the proposed size; returns the next
 * step's size, or 0 when the size fell below sim_min_step. ++*rejected per rejection. */
static double sim_rk_advance(const sim_loop* loop, const double* segment, sim_rk_step* st,
                             double h, double t_end, const double* rtol, const double* atol,
                             double h_min, long* rejected)
{
  double error, factor;
  int retried = 0;
  h = fmax(h, sim_min_step(st->t, h_min));
  for (;;) {
    st->t1 = fmin(st->t + h, t_end);
    st->h = st->t1 - st->t;
    error = sim_rk_attempt(loop, segment, st, rtol, atol);
    if (error < 1.0) break;
    h = st->h * fmax(SIM_RK_MIN_FACTOR, SIM_RK_SAFETY * pow(error, SIM_RK_EXPONENT));
    retried = 1;
    ++*rejected;
    if (!(h >= sim_min_step(st->t, h_min))) return 0.0;
  }
  factor = error == 0.0 ? SIM_RK_MAX_FACTOR
                        : fmin(SIM_RK_MAX_FACTOR, SIM_RK_SAFETY * pow(error, SIM_RK_EXPONENT));
  return st->h * (retried ? fmin(1.0, factor) : factor);
}

/* Integrates a segment from segment[0] to times[n_times - 1] at tolerances rtol, atol (one
 * per component), handing the sink a row at each of the increasing times after segment[0];
 * z advances in place, steps = (accepted, rejected). limits = (h_min, max_steps, bound).
 * Returns n_times, or with *t_fail set: SIM_E_MIN_STEP when the step size falls below
 * sim_min_step, SIM_E_MAX_STEPS after max_steps accepted and rejected steps, SIM_E_DIVERGED
 * when the state diverges (sim_diverged). */
static long sim_rk_segment(const sim_loop* loop, const double* segment, const double* times,
                           long n_times, const double* rtol, const double* atol,
                           const double* limits, double* z, sim_sink* sink, long* steps,
                           double* t_fail)
{
  sim_rk_step st;
  double h, t_end = times[n_times - 1];
  long n_rows = 0;
  int j;
  st.t = segment[0];
  for (j = 0; j < SIM_NZ; ++j) st.z[j] = z[j];
  sim_f(loop, segment, st.t, st.z, st.k[0], 0);
  h = sim_rk_initial_step(loop, segment, st.t, t_end - st.t, st.z, st.k[0], rtol, atol);
  steps[0] = steps[1] = 0;
  while (st.t < t_end) {
    if ((double) (steps[0] + steps[1]) >= limits[1]) {
      *t_fail = st.t;
      return SIM_E_MAX_STEPS;
    }
    h = sim_rk_advance(loop, segment, &st, h, t_end, rtol, atol, limits[0], steps + 1);
    if (h == 0.0) {
      *t_fail = st.t;
      return SIM_E_MIN_STEP;
    }
    if (sim_diverged(st.z1, limits[2])) {
      *t_fail = st.t1;
      return SIM_E_DIVERGED;
    }
    /* the accepted state with its estimates clamped; the first stage of the next step is
     * the last of this one (FSAL) unless the clamp moved the state */
    if (sim_clamp(loop, st.z1)) sim_f(loop, segment, st.t1, st.z1, st.k[SIM_RK_STAGES - 1], st.tau1);
    if (!sink->rows) {
      for (j = 0; j < SIM_NTAU; ++j) sink->peak_abs_tau = sim_max(sink->peak_abs_tau, fabs((double) st.tau1[j]));
    }
    n_rows = sim_rk_record(loop, segment, &st, times, n_times, n_rows, sink);
    st.t = st.t1;
    for (j = 0; j < SIM_NZ; ++j) {
      st.z[j] = st.z1[j];
      st.k[0][j] = st.k[SIM_RK_STAGES - 1][j];
    }
    ++steps[0];
  }
  for (j = 0; j < SIM_NZ; ++j) z[j] = st.z[j];
  return n_rows;
}

/* One segment (sim_rk_segment), each row into rows (SIM_ROW doubles a row). */
long trackslip_sim_dopri5(const double* constants, int law, const double* segment,
                         const double* times, long n_times, const double* rtol,
                         const double* atol, const double* limits, double* z, double* rows,
                         long* steps, double* t_fail)
{
  sim_loop loop;
  sim_sink sink;
  sim_loop_init(&loop, constants, law);
  sink.rows = rows;
  return sim_rk_segment(&loop, segment, times, n_times, rtol, atol, limits, z, &sink, steps, t_fail);
}

/* Runs 0..n_runs-1 (SIM_RUN doubles each) through their segments (max_segments SIM_SEGMENT
 * records a run; the sample times of each in times), every segment by sim_rk_segment; a
 * run's results (SIM_RESULT doubles, then SIM_SEGMENT_RESULT a segment) are written as it
 * ends or fails (status: 0, or sim_rk_segment's failure code with t_fail; a failed run's
 * segment results are left as they were and its peak_abs_tau is meaningless). */
void trackslip_sim_batch(long n_runs, long max_segments, const double* runs,
                         const double* segments, const double* times, double* results)
{
  long r, k, steps[2];
  for (r = 0; r < n_runs; ++r) {
    const double* run = runs + SIM_RUN * r;
    double* out = results + (SIM_RESULT + SIM_SEGMENT_RESULT * max_segments) * r;
    const long n_segments = (long) run[SIM_RUN_N_SEGMENTS];
    sim_loop loop;
    sim_sink sink;
    double z[SIM_NZ], row[SIM_ROW], t_fail = 0.0;
    long code = 0;
    int j;
    sim_loop_init(&loop, run + SIM_RUN_CONSTANTS, (int) run[SIM_RUN_LAW]);
    for (j = 0; j < SIM_NZ; ++j) z[j] = run[SIM_RUN_Z0 + j];
    sink.rows = 0;
    sink.peak_abs_tau = -INFINITY;
    for (k = 0; k < n_segments; ++k) {
      const double* seg = segments + SIM_SEGMENT * (max_segments * r + k);
      const double* coefficients = seg + SIM_SEGMENT_COEFFICIENTS;
      double* seg_out = out + SIM_RESULT + SIM_SEGMENT_RESULT * k;
      sink.window = seg[SIM_SEGMENT_WINDOW];
      sink.max_e = -INFINITY;
      if (k == 0) { /* the row at t = 0 belongs to the first segment */
        sim_row(&loop, coefficients, coefficients[0], 0, z, row);
        sim_sink_put(&sink, 0, row);
      }
      code = sim_rk_segment(&loop, coefficients, times + (long) seg[SIM_SEGMENT_TIMES_AT],
                            (long) seg[SIM_SEGMENT_N_TIMES], run + SIM_RUN_RTOL, run + SIM_RUN_ATOL,
                            run + SIM_RUN_LIMITS, z, &sink, steps, &t_fail);
      if (code < 0) break;
      seg_out[SIM_SEGMENT_RESULT_A_HAT] = sink.a_hat;
      seg_out[SIM_SEGMENT_RESULT_A_TRUE] = 1.0 / (1.0 - sink.i);
      seg_out[SIM_SEGMENT_RESULT_MAX_E] = sink.max_e;
    }
    out[SIM_RESULT_STATUS] = (double) (code < 0 ? code : 0);
    out[SIM_RESULT_T_FAIL] = t_fail;
    out[SIM_RESULT_PEAK_ABS_TAU] = sink.peak_abs_tau;
  }
}
