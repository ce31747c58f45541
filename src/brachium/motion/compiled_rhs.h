/* A right-hand side compiled by CasADi's code generator, f(x, u) with u = c0 + c1 t on each
 * segment of time, as the C integrators (dormand_prince.c, cvodes_adams.c) call it. */

#ifndef BRACHIUM_COMPILED_RHS_H
#define BRACHIUM_COMPILED_RHS_H

#include <math.h>

typedef long long cint;                     /* casadi_int */
typedef int (*rhs_t)(const double **arg, double **res, cint *iw, double *w, int mem);

typedef struct {
  rhs_t f;
  const double **arg;
  double **res;
  cint *iw;
  double *w;
  int n_res, nx, nu;
  const double *piece;                      /* c0 (nu), c1 (nu) of the current segment */
  double *u;
  long n_eval;
} System;

/* xdot = f(x, u(t)); nonzero where the compiled function fails or gives a non-finite value
 * (the integrators then shorten the step). */
static int evaluate(System *s, double t, const double *x, double *xdot) {
  for (int i = 0; i < s->nu; i++) s->u[i] = s->piece[i] + s->piece[s->nu + i] * t;
  s->arg[0] = x;
  s->arg[1] = s->u;
  s->res[0] = xdot;
  for (int k = 1; k < s->n_res; k++) s->res[k] = 0;
  s->n_eval++;
  if (s->f(s->arg, s->res, s->iw, s->w, 0)) return 1;
  for (int i = 0; i < s->nx; i++)
    if (!isfinite(xdot[i])) return 1;
  return 0;
}

#endif
