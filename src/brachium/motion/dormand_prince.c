/* Dormand-Prince 5(4) with error control and dense output, stepping a right-hand side compiled
 * by CasADi's code generator: the steps, error norm, step-size rule, first-step choice and
 * continuous extension of SciPy's RK45 (Hairer, Norsett and Wanner, Solving ODEs I, II.4;
 * Dormand and Prince 1980; Shampine 1986), in C, so that no call leaves machine code.
 *
 * The right-hand side is f(x, u) with u = c0 + c1 t, one (c0, c1) per segment of time; steps
 * end exactly at segment ends (where u bends) and never cross them. States at the output times
 * come from the continuous extension (the step's end where an output falls on it). */

#include <stdlib.h>
#include <string.h>

#include "compiled_rhs.h"

enum { SUCCESS = 0, TOO_MANY_STEPS = 1, STEP_TOO_SMALL = 2, RHS_FAILED = 3, NO_MEMORY = 4 };
/* RHS_FAILED: at the initial state only (elsewhere a failed stage shortens the step). */

static const double C[6] = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0};
static const double A[6][5] = {
    {0, 0, 0, 0, 0},
    {1.0 / 5, 0, 0, 0, 0},
    {3.0 / 40, 9.0 / 40, 0, 0, 0},
    {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656}};
static const double B[6] = {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84};
static const double E[7] = {-71.0 / 57600, 0, 71.0 / 16695, -71.0 / 1920, 17253.0 / 339200,
                            -22.0 / 525, 1.0 / 40};
static const double P[7][4] = {
    {1, -8048581381.0 / 2820520608, 8663915743.0 / 2820520608, -12715105075.0 / 11282082432},
    {0, 0, 0, 0},
    {0, 131558114200.0 / 32700410799, -68118460800.0 / 10900136933,
     87487479700.0 / 32700410799},
    {0, -1754552775.0 / 470086768, 14199869525.0 / 1410260304, -10690763975.0 / 1880347072},
    {0, 127303824393.0 / 49829197408, -318862633887.0 / 49829197408,
     701980252875.0 / 199316789632},
    {0, -282668133.0 / 205662961, 2019193451.0 / 616988883, -1453857185.0 / 822651844},
    {0, 40617522.0 / 29380423, -110615467.0 / 29380423, 69997945.0 / 29380423}};

static const double SAFETY = 0.9, MIN_FACTOR = 0.2, MAX_FACTOR = 10.0, EXPONENT = -0.2;

static double rms(const double *v, int n) {
  double sum = 0;
  for (int i = 0; i < n; i++) sum += v[i] * v[i];
  return sqrt(sum / n);
}

/* SciPy's select_initial_step for an order-4 error estimate over [t, t_bound]. */
static double first_step(System *s, double t, double t_bound, const double *x, const double *f0,
                         double rtol, double atol, double *scratch) {
  int n = s->nx;
  double *v = scratch, *x1 = scratch + n, *f1 = scratch + 2 * n;
  for (int i = 0; i < n; i++) v[i] = x[i] / (atol + fabs(x[i]) * rtol);
  double d0 = rms(v, n);
  for (int i = 0; i < n; i++) v[i] = f0[i] / (atol + fabs(x[i]) * rtol);
  double d1 = rms(v, n);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = fmin(h0, t_bound - t);
  for (int i = 0; i < n; i++) x1[i] = x[i] + h0 * f0[i];
  if (evaluate(s, t + h0, x1, f1))
    for (int i = 0; i < n; i++) f1[i] = NAN;
  for (int i = 0; i < n; i++) v[i] = (f1[i] - f0[i]) / (atol + fabs(x[i]) * rtol);
  double d2 = rms(v, n) / h0;                /* NaN where f1 failed: then h1 from d1 */
  double h1 = (d1 <= 1e-15 && d2 <= 1e-15) ? fmax(1e-6, h0 * 1e-3)
                                           : pow(0.01 / fmax(d1, d2), 1.0 / 5);
  return fmin(fmin(100 * h0, h1), t_bound - t);
}

/* The error norm of a step of length h from (t, x), K[0] = f(t, x): x_new and K[1..6] (K[6] =
 * f(t + h, x_new)); NaN where a stage failed. */
static double trial(System *s, double t, const double *x, double h, double rtol, double atol,
                    double *K, double *x_new, double *scratch) {
  int n = s->nx;
  for (int k = 1; k < 6; k++) {
    for (int i = 0; i < n; i++) {
      double dx = 0;
      for (int j = 0; j < k; j++) dx += K[j * n + i] * A[k][j];
      scratch[i] = x[i] + dx * h;
    }
    if (evaluate(s, t + C[k] * h, scratch, K + k * n)) return NAN;
  }
  for (int i = 0; i < n; i++) {
    double dx = 0;
    for (int j = 0; j < 6; j++) dx += K[j * n + i] * B[j];
    x_new[i] = x[i] + h * dx;
  }
  if (evaluate(s, t + h, x_new, K + 6 * n)) return NAN;
  for (int i = 0; i < n; i++) {
    double e = 0;
    for (int j = 0; j < 7; j++) e += K[j * n + i] * E[j];
    scratch[i] = e * h / (atol + fmax(fabs(x[i]), fabs(x_new[i])) * rtol);
  }
  return rms(scratch, n);
}

/* One accepted step from (t, x) with K[0] = f(t, x), at most to t_bound: *t_new, x_new, K[1..6]
 * (K[6] = f(t_new, x_new)), *h_abs the next step's size. */
static int step(System *s, double t, const double *x, double t_bound, double rtol, double atol,
                double *h_abs, double *K, double *x_new, double *t_new, double *scratch) {
  double min_step = 10 * fabs(nextafter(t, INFINITY) - t);
  double h = fmax(*h_abs, min_step);
  int rejected = 0;
  for (;;) {
    if (h < min_step) return STEP_TOO_SMALL;
    double end = t + h > t_bound ? t_bound : t + h;
    h = end - t;
    double error = trial(s, t, x, h, rtol, atol, K, x_new, scratch);
    if (error < 1) {
      double factor = error == 0 ? MAX_FACTOR : fmin(MAX_FACTOR, SAFETY * pow(error, EXPONENT));
      if (rejected) factor = fmin(1, factor);
      *h_abs = h * factor;
      *t_new = end;
      return SUCCESS;
    }
    h *= fmax(MIN_FACTOR, SAFETY * pow(error, EXPONENT));   /* NaN error: MIN_FACTOR */
    rejected = 1;
  }
}

/* State at t_old + theta h from the step's stages (Shampine's continuous extension). */
static void interpolate(int n, const double *x_old, const double *K, double h, double theta,
                        double *out) {
  double p[4] = {theta, theta * theta, theta * theta * theta, theta * theta * theta * theta};
  for (int i = 0; i < n; i++) {
    double dx = 0;
    for (int j = 0; j < 7; j++)
      dx += K[j * n + i] * (P[j][0] * p[0] + P[j][1] * p[1] + P[j][2] * p[2] + P[j][3] * p[3]);
    out[i] = x_old[i] + h * dx;
  }
}

/* Integrate from x0 at seg_t[0] to t_out[n_out - 1] (the last segment end); segment k is
 * [seg_t[k], seg_t[k + 1]] with controls pieces[k * 2 nu ...]. States at the output times go to
 * x_out (n_out x nx). stats: right-hand sides, accepted steps, outputs written, the time
 * reached. At most max_steps steps between two outputs. Returns one of the codes above. */
int brachium_dormand_prince(rhs_t f, int n_res, const double **arg, double **res, cint *iw,
                            double *w, int nx, int nu, int n_seg, const double *seg_t,
                            const double *pieces, int n_out, const double *t_out,
                            const double *x0, double rtol, double atol, long max_steps,
                            double *x_out, double *stats) {
  double *memory = malloc(sizeof(double) * (12 * nx + nu));
  if (!memory) return NO_MEMORY;
  double *x = memory, *x_new = x + nx, *K = x_new + nx, *scratch = K + 7 * nx;
  System s = {f, arg, res, iw, w, n_res, nx, nu, pieces, scratch + 3 * nx, 0};
  double t = seg_t[0], h_abs = 0, t_new = t;
  long steps = 0, since_output = 0;
  int segment = 0, written = 0, status = SUCCESS;
  memcpy(x, x0, sizeof(double) * nx);
  if (evaluate(&s, t, x, K))
    status = RHS_FAILED;
  else
    h_abs = first_step(&s, t, seg_t[n_seg], x, K, rtol, atol, scratch);
  while (status == SUCCESS && written < n_out) {
    if (t >= seg_t[segment + 1] && segment + 1 < n_seg) {
      s.piece = pieces + (size_t)(++segment) * 2 * nu;
      continue;
    }
    if (since_output >= max_steps) {
      status = TOO_MANY_STEPS;
      break;
    }
    status = step(&s, t, x, seg_t[segment + 1], rtol, atol, &h_abs, K, x_new, &t_new, scratch);
    if (status != SUCCESS) break;
    steps++;
    since_output++;
    for (; written < n_out && t_out[written] <= t_new; written++, since_output = 0) {
      double *out = x_out + (size_t)written * nx;
      if (t_out[written] == t_new)
        memcpy(out, x_new, sizeof(double) * nx);
      else
        interpolate(nx, x, K, t_new - t, (t_out[written] - t) / (t_new - t), out);
    }
    memcpy(x, x_new, sizeof(double) * nx);
    memcpy(K, K + 6 * nx, sizeof(double) * nx);
    t = t_new;
  }
  stats[0] = (double)s.n_eval;
  stats[1] = (double)steps;
  stats[2] = (double)written;
  stats[3] = t;
  free(memory);
  return status;
}
