"""MINPACK's ``lmdif`` (Levenberg–Marquardt with a forward-difference Jacobian) for one unknown
and one residual, as a branch-free CasADi expression.

OpenSim's ``WrapTorus`` finds its closest point with ``lmdif``; where the residual has no root
near the start, lmdif stops at a point that depends on its trust-region history, and only the
same iteration lands there. This follows MINPACK's ``lmdif``/``lmpar`` step for step (scaling
mode 1, ``gtol`` 0), with a fixed number of trial steps and of ``lmpar`` iterations; the result
is the point where a stopping test first passes (the iteration runs on unused after that; its
values, NaN included, are masked out). Checked against ``scipy.optimize.leastsq`` (which is
MINPACK) in tests/test_lmdif.py.
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np

TRIALS = 10
"""Trial steps (function evaluations after the first). On 8,000 torus searches
(tests/validation/test_torus_segments.py's segments, both directions): 99 % stop within 10; with
16 trials and 3 lmpar iterations every search ends within 1e-8 of MINPACK's, with 10 and 2 all but
15 within 1e-6 (5 beyond 1e-4), at half the instructions (the torus lengths of that test are the
same)."""
LMPAR_ITERATIONS = 2
"""Iterations of lmpar's search for the damping parameter (MINPACK allows 10; on the torus
searches more than 3 never changed a result)."""
EPSMCH = float(np.finfo(float).eps)
DWARF = float(np.finfo(float).tiny)

Residual = Callable[[ca.SX], ca.SX]


def lmdif_1d(residual: Residual, x0: float, *, ftol: float, xtol: float, factor: float,
             trials: int = TRIALS, lmpar_iterations: int = LMPAR_ITERATIONS) -> ca.SX:
    """The point where ``lmdif`` (epsfcn 0, gtol 0) stops, started from ``x0`` (or where it is
    after ``trials`` trial steps)."""
    x, fv = ca.SX(x0), residual(ca.SX(x0))
    fnorm, jacobian = ca.fabs(fv), _jacobian(residual, x, fv)
    diag = ca.if_else(jacobian == 0, 1.0, ca.fabs(jacobian))
    xnorm = ca.fabs(diag * x)
    delta = ca.if_else(xnorm == 0, factor, factor * xnorm)
    par, first, done, result = ca.SX(0), ca.SX(1), fnorm == 0, x
    for _ in range(trials):
        jacobian = _jacobian(residual, x, fv)
        diag = ca.fmax(diag, ca.fabs(jacobian))
        r = -jacobian
        par_new, step = _lmpar(r, diag, -fv, delta, par, lmpar_iterations)
        step = -step
        trial = x + step
        pnorm = ca.fabs(diag * step)
        delta_now = ca.if_else(first, ca.fmin(delta, pnorm), delta)
        f_trial = residual(trial)
        fnorm1 = ca.fabs(f_trial)
        actred = ca.if_else(0.1 * fnorm1 < fnorm, 1 - (fnorm1 / fnorm) ** 2, -1.0)
        t1, t2 = ca.fabs(r * step) / fnorm, ca.sqrt(par_new) * pnorm / fnorm
        prered = t1**2 + t2**2 / 0.5
        dirder = -(t1**2 + t2**2)
        ratio = ca.if_else(prered != 0, actred / prered, 0.0)
        shrink = ca.if_else(actred >= 0, 0.5, 0.5 * dirder / (dirder + 0.5 * actred))
        shrink = ca.if_else(ca.logic_or(0.1 * fnorm1 >= fnorm, shrink < 0.1), 0.1, shrink)
        poor = ratio <= 0.25
        good = ca.logic_and(ca.logic_not(poor), ca.logic_or(par_new == 0, ratio >= 0.75))
        delta_new = ca.if_else(poor, shrink * ca.fmin(delta_now, pnorm / 0.1),
                               ca.if_else(good, pnorm / 0.5, delta_now))
        par_new = ca.if_else(poor, par_new / shrink, ca.if_else(good, 0.5 * par_new, par_new))
        success = ratio >= 1e-4
        x_new = ca.if_else(success, trial, x)
        xnorm_new = ca.if_else(success, ca.fabs(diag * trial), xnorm)
        small = ca.logic_and(ca.fabs(actred) <= ftol, prered <= ftol)
        small = ca.logic_and(small, 0.5 * ratio <= 1)
        tiny = ca.logic_and(ca.fabs(actred) <= EPSMCH, prered <= EPSMCH)
        stop = ca.logic_or(ca.logic_or(small, delta_new <= xtol * xnorm_new),
                           ca.logic_or(ca.logic_and(tiny, 0.5 * ratio <= 1),
                                       delta_new <= EPSMCH * xnorm_new))
        stop = ca.logic_or(stop, ca.logic_and(success, ca.fabs(f_trial) == 0))
        result = ca.if_else(done, result, x_new)
        x, xnorm, delta, par = x_new, xnorm_new, delta_new, par_new
        fv = ca.if_else(success, f_trial, fv)
        fnorm = ca.if_else(success, fnorm1, fnorm)
        first = ca.if_else(success, 0.0, first)
        done = ca.logic_or(done, stop)
    return result


def _jacobian(residual: Residual, x: ca.SX, fv: ca.SX) -> ca.SX:
    """MINPACK's forward difference (epsfcn 0)."""
    h = ca.sqrt(EPSMCH) * ca.fabs(x)
    h = ca.if_else(h == 0, ca.sqrt(EPSMCH), h)
    return (residual(x + h) - fv) / h


def _lmpar(r: ca.SX, diag: ca.SX, qtb: ca.SX, delta: ca.SX, par: ca.SX, iterations: int):
    """MINPACK's lmpar for one unknown: (damping parameter, step solving
    (r^2 + par diag^2) x = r qtb with |diag x| within 10 % of ``delta``, or the Gauss-Newton step
    with par 0 where that is short enough)."""
    gauss_newton = qtb / r
    dxnorm = ca.fabs(diag * gauss_newton)
    fp = dxnorm - delta
    short = fp <= 0.1 * delta
    scaled = ca.fabs(diag * diag * gauss_newton / (dxnorm * r))
    parl = ((fp / delta) / scaled) / scaled
    gnorm = ca.fabs(r * qtb / diag)
    paru = gnorm / delta
    paru = ca.if_else(paru == 0, DWARF / ca.fmin(delta, 0.1), paru)
    p = ca.fmin(ca.fmax(par, parl), paru)
    p = ca.if_else(p == 0, gnorm / dxnorm, p)
    step, settled, result_par = gauss_newton, short, p
    for k in range(iterations):
        p = ca.if_else(p == 0, ca.fmax(DWARF, 0.001 * paru), p)
        s = ca.sqrt(r * r + p * diag * diag)
        x = r * qtb / (s * s)
        dx = ca.fabs(diag * x)
        previous, fp_new = fp, dx - delta
        accept = ca.logic_or(ca.fabs(fp_new) <= 0.1 * delta,
                             ca.logic_and(parl == 0, ca.logic_and(fp_new <= previous,
                                                                  previous < 0)))
        if k == iterations - 1:
            accept = ca.SX(1)
        w = diag * (diag * x / dx) / s
        parc = ((fp_new / delta) / ca.fabs(w)) / ca.fabs(w)
        parl_new = ca.if_else(fp_new > 0, ca.fmax(parl, p), parl)
        paru_new = ca.if_else(fp_new < 0, ca.fmin(paru, p), paru)
        p_next = ca.fmax(parl_new, p + parc)
        step = ca.if_else(settled, step, x)
        result_par = ca.if_else(settled, result_par, p)
        fp, parl, paru, p = fp_new, parl_new, paru_new, p_next
        settled = ca.logic_or(settled, accept)
    return ca.if_else(short, 0.0, result_par), step
