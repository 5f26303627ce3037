"""Maximum-likelihood fit of the local-level model (docs/method.md §4): the analytic score and BFGS.

BFGS runs on the log-variances theta = (log q, log(h - floor)...) inside one kernel, as scipy's
``minimize(method="BFGS")`` does it, because scipy's optimiser loop cost several times more than
the likelihood itself. The gradient is analytic: forward-mode differentiation of the filter of
``kalman_filter`` -- the same ``filter_pass``, with the derivatives of the predicted state mean
and variance carried along -- so one evaluation costs about two likelihood evaluations whatever
the number of parameters.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mocap_studio.kernels.kalman_filter import filter_pass

__all__ = ["local_level_bfgs_kernel", "local_level_score_kernel"]


@njit(nogil=True, cache=True)
def local_level_score_kernel(z, q, h, shared, dll):
    """Log-likelihood and its derivatives: dll[0] = d ll / d q, and d ll / d h (shared: one
    entry, dll[1]) or d ll / d h_j (dll[1 + j])."""
    no_moments = np.empty(0)
    return filter_pass(z, q, h, shared, dll, no_moments, no_moments)


@njit(nogil=True, cache=True)
def _objective(z, theta, shared, floor, n_obs, lo, hi, hbuf, dll, grad):
    """f = -loglik / n_obs at the log-variances theta = (log q, log(h - floor)...) and its
    gradient in theta. Outside [lo, hi] (or at a non-finite likelihood): 1e100, gradient 0."""
    npar = theta.shape[0]
    for i in range(npar):
        if not (lo <= theta[i] <= hi):
            grad[:] = 0.0
            return 1e100
    q = math.exp(theta[0])
    k = hbuf.shape[0]
    for j in range(k):
        hbuf[j] = floor + math.exp(theta[1] if shared else theta[1 + j])
    ll = local_level_score_kernel(z, q, hbuf, shared, dll)
    if not (abs(ll) < 1e300):
        grad[:] = 0.0
        return 1e100
    grad[0] = -dll[0] * q / n_obs
    for r in range(1, npar):
        grad[r] = -dll[r] * math.exp(theta[r]) / n_obs
    return -ll / n_obs


@njit(nogil=True, cache=True)
def _cubic_min(a, fa, ga, b, fb, gb):
    """Minimiser of the cubic through (a, fa, ga), (b, fb, gb); nan when it has none."""
    d1 = ga + gb - 3.0 * (fa - fb) / (a - b)
    rad = d1 * d1 - ga * gb
    if rad < 0.0:
        return np.nan
    d2 = math.sqrt(rad)
    if b < a:
        d2 = -d2
    den = gb - ga + 2.0 * d2
    if den == 0.0:
        return np.nan
    return b - (b - a) * (gb + d2 - d1) / den


@njit(nogil=True, cache=True)
def _line_search(z, x, f0, g0, direction, alpha1, shared, floor, n_obs, lo, hi, hbuf, dll, xt, gt, x_lo, g_lo):
    """Strong-Wolfe line search (Nocedal & Wright, Alg. 3.5 and 3.6; c1 = 1e-4, c2 = 0.9, the
    constants of scipy's BFGS) with cubic interpolation, written as one loop with a single
    objective call (each call site of the likelihood is compiled in again). On success returns
    (alpha, f) with xt = x + alpha * direction and gt its gradient; alpha = 0 on failure."""
    npar = x.shape[0]
    c1 = 1e-4
    c2 = 0.9
    dphi0 = 0.0
    for i in range(npar):
        dphi0 += g0[i] * direction[i]
    if not dphi0 < 0.0:
        return 0.0, f0
    zooming = False
    a_prev = 0.0
    f_prev = f0
    d_prev = dphi0
    lo_a = 0.0
    f_lo = f0
    d_lo = dphi0
    hi_a = 0.0
    f_hi = 0.0
    d_hi = 0.0
    x_lo[:] = x
    g_lo[:] = g0
    a = alpha1
    for evaluation in range(70):
        for i in range(npar):
            xt[i] = x[i] + a * direction[i]
        f = _objective(z, xt, shared, floor, n_obs, lo, hi, hbuf, dll, gt)
        d = 0.0
        for i in range(npar):
            d += gt[i] * direction[i]
        if not zooming:
            if f > f0 + c1 * a * dphi0 or (evaluation > 0 and f >= f_prev):
                hi_a, f_hi, d_hi = a, f, d  # lo stays at the previous trial
                zooming = True
            elif abs(d) <= -c2 * dphi0:
                return a, f
            elif d >= 0.0:
                hi_a, f_hi, d_hi = a_prev, f_prev, d_prev
                lo_a, f_lo, d_lo = a, f, d
                x_lo[:] = xt
                g_lo[:] = gt
                zooming = True
            else:
                a_prev, f_prev, d_prev = a, f, d
                lo_a, f_lo, d_lo = a, f, d
                x_lo[:] = xt
                g_lo[:] = gt
                a = 2.0 * a
                continue
        else:
            if f > f0 + c1 * a * dphi0 or f >= f_lo:
                hi_a, f_hi, d_hi = a, f, d
            else:
                if abs(d) <= -c2 * dphi0:
                    return a, f
                if d * (hi_a - lo_a) >= 0.0:
                    hi_a, f_hi, d_hi = lo_a, f_lo, d_lo
                lo_a, f_lo, d_lo = a, f, d
                x_lo[:] = xt
                g_lo[:] = gt
        width = hi_a - lo_a
        if abs(width) < 1e-12 * max(1.0, abs(lo_a)):
            break
        a = np.nan
        if f_hi < 1e99:
            a = _cubic_min(lo_a, f_lo, d_lo, hi_a, f_hi, d_hi)
        margin = 0.1 * abs(width)
        if not (min(lo_a, hi_a) + margin <= a <= max(lo_a, hi_a) - margin):
            a = lo_a + 0.5 * width
    if lo_a > 0.0 and f_lo < f0:  # sufficient decrease without the curvature condition
        xt[:] = x_lo
        gt[:] = g_lo
        return lo_a, f_lo
    return 0.0, f0


@njit(nogil=True, cache=True)
def local_level_bfgs_kernel(z, theta0, shared, floor, n_obs, lo, hi, maxiter, gtol, theta, grad):
    """BFGS on the log-variances (as scipy's ``minimize(method="BFGS")``: inverse-Hessian
    update from H0 = I, strong-Wolfe steps, first trial step min(1, 1.01 * 2 * (f - f_prev) /
    g'p) with f_prev = f + |g| / 2 at the start, stop when max |gradient| <= gtol).
    Writes the optimum into theta and its gradient into grad; returns (f, iterations, status)
    with status 0 = converged, 1 = iteration limit, 2 = line search failed (precision loss).
    One kernel of 70 lines: the inverse Hessian and the trial point live in its loop."""
    npar = theta0.shape[0]
    hbuf = np.empty(z.shape[1])
    dll = np.empty(npar)
    theta[:] = theta0
    f = _objective(z, theta, shared, floor, n_obs, lo, hi, hbuf, dll, grad)
    hinv = np.eye(npar)
    direction = np.empty(npar)
    xt = np.empty(npar)
    gt = np.empty(npar)
    s = np.empty(npar)
    y = np.empty(npar)
    hy = np.empty(npar)
    x_lo = np.empty(npar)
    g_lo = np.empty(npar)
    gnorm2 = 0.0
    for i in range(npar):
        gnorm2 += grad[i] * grad[i]
    f_prev = f + math.sqrt(gnorm2) / 2.0
    it = 0
    status = 1
    while it < maxiter:
        gmax = 0.0
        for i in range(npar):
            gmax = max(gmax, abs(grad[i]))
        if gmax <= gtol:
            status = 0
            break
        dphi0 = 0.0
        for i in range(npar):
            acc = 0.0
            for j in range(npar):
                acc -= hinv[i, j] * grad[j]
            direction[i] = acc
            dphi0 += grad[i] * acc
        alpha1 = 1.0
        if dphi0 < 0.0:
            alpha1 = min(1.0, 1.01 * 2.0 * (f - f_prev) / dphi0)
            if not alpha1 > 0.0:
                alpha1 = 1.0
        alpha, f_new = _line_search(
            z, theta, f, grad, direction, alpha1, shared, floor, n_obs, lo, hi, hbuf, dll, xt, gt, x_lo, g_lo
        )
        if alpha == 0.0:
            status = 2
            break
        sy = 0.0
        for i in range(npar):
            s[i] = xt[i] - theta[i]
            y[i] = gt[i] - grad[i]
            sy += s[i] * y[i]
            theta[i] = xt[i]
            grad[i] = gt[i]
        f_prev = f
        f = f_new
        it += 1
        rho = 1000.0 if sy == 0.0 else 1.0 / sy
        # H <- (I - rho s y') H (I - rho y s') + rho s s'
        yhy = 0.0
        for i in range(npar):
            acc = 0.0
            for j in range(npar):
                acc += hinv[i, j] * y[j]
            hy[i] = acc
            yhy += y[i] * acc
        for i in range(npar):
            for j in range(npar):
                hinv[i, j] += (rho * rho * yhy + rho) * s[i] * s[j] - rho * (hy[i] * s[j] + s[i] * hy[j])
        if not (f < 1e99):
            status = 2
            break
    return f, it, status
