/* CVODES's Adams method with fixed-point (functional) iteration on a right-hand side compiled by
 * CasADi's code generator, driven from C: the same calls, in the same order, as CasADi's
 * integrator makes (as read in CasADi's integrator.cpp and cvodes_interface.cpp), but the
 * right-hand side is called directly, not through CasADi's function interface (which times
 * every call with two system calls).
 *
 * SUNDIALS is CasADi's own copy (2.x interface), in the shared libraries of its CVODES plugin,
 * which this file is linked with. Its functions are declared here, as SUNDIALS 2.x documents
 * them: N_Vector and the solver memory stay opaque.
 *
 * The right-hand side is f(x, u) with u = c0 + c1 t, one (c0, c1) per segment of time. As with
 * CasADi, the solver never steps past a segment's end (the stop time) and is not restarted
 * there (u is continuous); the states at the output times come from CVODES's interpolation. */

#include <stdio.h>
#include <string.h>

#include "compiled_rhs.h"

typedef void *N_Vector;
typedef int (*CVRhsFn)(double t, N_Vector y, N_Vector ydot, void *user_data);
typedef void (*CVErrHandlerFn)(int error_code, const char *module, const char *function,
                               char *message, void *user_data);

enum { CV_ADAMS = 1, CV_FUNCTIONAL = 1, CV_NORMAL = 1 };

extern N_Vector N_VMake_Serial(long length, double *data);
extern void N_VDestroy_Serial(N_Vector v);
extern double *N_VGetArrayPointer(N_Vector v);
extern void *CVodeCreate(int lmm, int iter);
extern void CVodeFree(void **memory);
extern int CVodeInit(void *memory, CVRhsFn f, double t0, N_Vector y0);
extern int CVodeSStolerances(void *memory, double rtol, double atol);
extern int CVodeSetUserData(void *memory, void *user_data);
extern int CVodeSetErrHandlerFn(void *memory, CVErrHandlerFn handler, void *user_data);
extern int CVodeSetMaxNumSteps(void *memory, long steps);
extern int CVodeSetStopTime(void *memory, double t_stop);
extern int CVodeGetCurrentTime(void *memory, double *t);
extern int CVodeGetNumSteps(void *memory, long *steps);
extern int CVodeGetNumRhsEvals(void *memory, long *evaluations);
extern int CVode(void *memory, double t_out, N_Vector y, double *t_reached, int task);

enum { SETUP_FAILED = -100 };
static const double SAME_TIME = 1e-9;      /* CasADi's: no call where the output time is reached */

typedef struct {
  char *text;
  int size;
} Report;

/* CVODES's last error message goes to the report (none is printed). */
static void keep_message(int code, const char *module, const char *function, char *message,
                         void *data) {
  Report *report = data;
  (void)code;
  (void)module;
  snprintf(report->text, report->size, "%s: %s", function, message);
}

/* A recoverable failure (1) where the compiled function fails or is not finite: CVODES then
 * shortens the step. */
static int right_hand_side(double t, N_Vector x, N_Vector xdot, void *system) {
  return evaluate(system, t, N_VGetArrayPointer(x), N_VGetArrayPointer(xdot)) ? 1 : 0;
}

static int set_up(void *memory, System *s, Report *report, double t0, N_Vector x, double rtol,
                  double atol, long max_steps) {
  if (CVodeSetErrHandlerFn(memory, keep_message, report) || CVodeSetUserData(memory, s) ||
      CVodeInit(memory, right_hand_side, t0, x) || CVodeSStolerances(memory, rtol, atol) ||
      CVodeSetMaxNumSteps(memory, max_steps))
    return SETUP_FAILED;
  return 0;
}

/* Integrate from x0 at seg_t[0] through the output times t_out (increasing, every segment end
 * among them); segment k is [seg_t[k], seg_t[k + 1]] with controls pieces[k * 2 nu ...]. States
 * at the output times go to x_out (n_out x nx). stats: right-hand sides, steps, outputs
 * written, the time reached. At most max_steps steps between two outputs. Returns 0, CVODE's
 * (negative) flag where it failed, or SETUP_FAILED; message: CVODES's last error. */
int brachium_cvodes_adams(rhs_t f, int n_res, const double **arg, double **res, cint *iw,
                          double *w, int nx, int nu, int n_seg, const double *seg_t,
                          const double *pieces, int n_out, const double *t_out,
                          const double *x0, double rtol, double atol, long max_steps,
                          double *x_out, double *stats, char *message, int message_size,
                          double *scratch) {
  double *x = scratch, *u = scratch + nx;
  System s = {f, arg, res, iw, w, n_res, nx, nu, pieces, u, 0};
  Report report = {message, message_size};
  memcpy(x, x0, sizeof(double) * nx);
  void *memory = CVodeCreate(CV_ADAMS, CV_FUNCTIONAL);
  N_Vector y = N_VMake_Serial(nx, x);
  int flag = memory && y ? set_up(memory, &s, &report, seg_t[0], y, rtol, atol, max_steps)
                         : SETUP_FAILED;
  double t = seg_t[0], internal = t;
  int segment = 0, written = 0;
  for (; flag >= 0 && written < n_out; written++) {
    double next = t_out[written];
    if (next > seg_t[segment + 1] && segment + 1 < n_seg)
      s.piece = pieces + (size_t)(++segment) * 2 * nu;
    CVodeGetCurrentTime(memory, &internal);
    if (seg_t[segment + 1] >= internal) CVodeSetStopTime(memory, seg_t[segment + 1]);
    if (fabs(t - next) >= SAME_TIME) {
      double reached = t;
      flag = CVode(memory, next, y, &reached, CV_NORMAL);
      if (flag < 0) break;
      t = next;
    }
    memcpy(x_out + (size_t)written * nx, x, sizeof(double) * nx);
  }
  long steps = 0;
  if (memory) CVodeGetNumSteps(memory, &steps);
  stats[0] = (double)s.n_eval;
  stats[1] = (double)steps;
  stats[2] = (double)written;
  stats[3] = t;
  if (y) N_VDestroy_Serial(y);
  if (memory) CVodeFree(&memory);
  return flag < 0 ? flag : 0;
}
