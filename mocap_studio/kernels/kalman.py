"""The local-level model (docs/method.md §4): the Kalman filter and smoother, the analytic
score and the BFGS maximum-likelihood fit that ``core.la`` runs, in three layers as stumpy has
them: the one filter loop (``filter_pass``), the kernels that drive it (filter, smoother,
score, the BFGS fit), and the validating Python functions.

Model: x_t = x_{t-1} + w_t, w_t ~ N(0, q);  z_t = 1 x_t + v_t, z_t in R^K, v_t ~ N(0, diag(h)).

With diagonal H one time step is a precision-weighted scalar update, O(K):
  s = sum_k 1/h_k,  F = P 1 1' + H,  log|F| = sum log h_k + log(1 + P s),
  v' F^-1 v = sum v_k^2/h_k - P (sum v_k/h_k)^2 / (1 + P s).

Diffuse start (statsmodels ``initialization="diffuse"``, KFAS): the state prior is
N(0, kappa) with kappa -> infinity. Until the first observed value the state stays diffuse. At
the first time step with observations the filtered state is the precision-weighted mean of the
observed values with variance 1/s, and the log-likelihood term is the exact-diffuse one that
statsmodels' univariate diffuse filter produces: the first observed element contributes
-0.5 log(2 pi F_inf) with F_inf = 1 (no data term, the h_1-dependence vanishes in the limit)
and the remaining elements their ordinary Gaussian terms. Summed, this is

  -0.5 [ n log(2 pi) + sum log h_k + log s + sum (z_k - zbar)^2 / h_k ]

(n = number of observed values, zbar the precision-weighted mean), which does not depend on the
order of the K recordings. NaN observations are skipped.

Smoothed state: Rauch-Tung-Striebel backwards pass on the filtered moments. This is exact for
the diffuse model because the filtered density after the first observations is proper; for
leading all-NaN steps the smoothed variance grows by q per step backwards.

The fit: BFGS runs on the log-variances theta = (log q, log(h - floor)...) inside one kernel,
as scipy's ``minimize(method="BFGS")`` does it, because scipy's optimiser loop cost several
times more than the likelihood itself. The gradient is analytic: forward-mode differentiation
of the same ``filter_pass``, with the derivatives of the predicted state mean and variance
carried along, so one evaluation costs about two likelihood evaluations whatever the number of
parameters.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "as_observations",
    "local_level_bfgs_kernel",
    "local_level_filter",
    "local_level_loglik",
    "local_level_score",
    "local_level_smooth",
    "local_level_smooth_kernel",
]

_LOG_2PI = math.log(2.0 * math.pi)


# ---- the filter loop -------------------------------------------------------------------------


@njit(nogil=True, cache=True)
def _weighted_squares(zt, w, mean):
    """sum w_k (z_k - mean)^2 over the observed values."""
    ss = 0.0
    for j in range(zt.shape[0]):
        v = zt[j]
        if v == v:
            d = v - mean
            ss += w[j] * d * d
    return ss


@njit(inline="always")
def filter_pass(z, q, h, shared, dll, a_f, p_f):
    """The exact-diffuse filter over z (L, K): returns the log-likelihood; a_f, p_f (L,) get the
    filtered mean and variance (inf while diffuse) unless they are empty.

    dll (empty: none): the derivatives of the log-likelihood, by forward-mode differentiation
    of this same pass -- dll[0] = d ll / d q, and d ll / d h (shared: one entry, dll[1]) or
    d ll / d h_j (dll[1 + j]). The derivatives of the predicted state mean and variance (da,
    dp) are carried along, so a pass with derivatives costs about two without, whatever their
    number (the per-recording terms of a step are O(1) given the step's sums).
    One loop body on purpose (a kernel of 90 lines): with the step in a helper the pass ran
    1.7-2.6x slower, a call and the arrays' reference counts for a step of ~10 observations."""
    k = z.shape[1]
    npar = dll.shape[0]
    keep = a_f.shape[0] > 0
    w = np.empty(k)
    logh = np.empty(k)
    for j in range(k):
        w[j] = 1.0 / h[j]
        logh[j] = math.log(h[j])
    da = np.zeros(npar)
    dp = np.zeros(npar)
    dll[:] = 0.0
    ll = 0.0
    diffuse = True
    a = 0.0
    p = 0.0
    for t in range(z.shape[0]):
        zt = z[t]
        # sums over the observed values of v = z - a (a = 0 while diffuse)
        s = 0.0
        sv = 0.0
        svv = 0.0
        lh = 0.0
        s2 = 0.0
        s2v = 0.0
        s2vv = 0.0
        n = 0
        for j in range(k):
            v = zt[j]
            if v == v:  # not NaN
                v = v - a
                wj = w[j]
                s += wj
                sv += wj * v
                svv += wj * v * v
                lh += logh[j]
                w2 = wj * wj
                s2 += w2
                s2v += w2 * v
                s2vv += w2 * v * v
                n += 1
        if n == 0:
            if diffuse:
                if keep:
                    a_f[t] = np.nan
                    p_f[t] = np.inf
                continue
        elif diffuse:  # the exact-diffuse start
            mean = sv / s
            ss = _weighted_squares(zt, w, mean)
            ll -= 0.5 * (n * _LOG_2PI + lh + math.log(s) + ss)
            if npar > 0:
                _diffuse_start_derivatives(zt, w, mean, s, shared, dll, da, dp)
            a = mean
            p = 1.0 / s
            diffuse = False
        else:
            denom = 1.0 + p * s
            ll -= 0.5 * (n * _LOG_2PI + lh + math.log(denom) + svv - p * sv * sv / denom)
            for r in range(npar):
                # this step's direct dependence on parameter r through the weights
                if r == 0:
                    ds = 0.0
                    e1 = 0.0
                    e2 = 0.0
                    dlh = 0.0
                elif shared:
                    ds = -s2
                    e1 = -s2v
                    e2 = -s2vv
                    dlh = s
                else:
                    v = zt[r - 1]
                    if v == v:
                        v = v - a
                        w2 = w[r - 1] * w[r - 1]
                        ds = -w2
                        e1 = -w2 * v
                        e2 = -w2 * v * v
                        dlh = w[r - 1]
                    else:
                        ds = 0.0
                        e1 = 0.0
                        e2 = 0.0
                        dlh = 0.0
                dll_r, da[r], dp[r] = _tangent_step(da[r], dp[r], ds, e1, e2, dlh, s, sv, p, denom)
                dll[r] -= dll_r
            a = a + p * sv / denom
            p = p / denom
        if keep:
            a_f[t] = a
            p_f[t] = p
        p = p + q
        if npar > 0:
            dp[0] += 1.0
    return ll


@njit(inline="always")
def _tangent_step(dar, dpr, ds, e1, e2, dlh, s, sv, p, denom):
    """For one parameter: the derivative of a proper step's term of -loglik and those of the
    updated state mean and variance, from the predicted ones' (dar, dpr) and the step's
    direct dependence (ds, e1, e2, dlh: of s, sum w v, sum w v^2, sum log h)."""
    dsv = e1 - s * dar
    dsvv = e2 - 2.0 * sv * dar
    ddenom = dpr * s + p * ds
    dll_r = 0.5 * (
        dlh
        + ddenom / denom
        + dsvv
        - (dpr * sv * sv + 2.0 * p * sv * dsv) / denom
        + p * sv * sv * ddenom / (denom * denom)
    )
    da_r = dar + (dpr * sv + p * dsv) / denom - p * sv * ddenom / (denom * denom)
    dp_r = dpr / denom - p * ddenom / (denom * denom)
    return dll_r, da_r, dp_r


@njit(nogil=True, cache=True)
def _diffuse_start_derivatives(zt, w, mean, s, shared, dll, da, dp):
    """d/dh_j of the exact-diffuse first term, of zbar and of 1/s (the q-terms are 0)."""
    for j in range(zt.shape[0]):
        v = zt[j]
        if v == v:
            w2 = w[j] * w[j]
            e = v - mean
            r = 0 if shared else j
            dll[1 + r] -= 0.5 * (w[j] - w2 / s - w2 * e * e)
            da[1 + r] -= w2 * e / s
            dp[1 + r] += w2 / (s * s)


@njit(nogil=True, cache=True)
def local_level_filter_kernel(z, q, h, a_f, p_f):
    """Filtered mean a_f (L,) and variance p_f (L,) (inf while diffuse); returns loglik."""
    return filter_pass(z, q, h, False, np.empty(0), a_f, p_f)


@njit(nogil=True, cache=True)
def local_level_smooth_kernel(z, q, h, mean, var):
    """Smoothed mean/var written into mean (L,), var (L,); returns loglik."""
    length = z.shape[0]
    a_f = np.empty(length)
    p_f = np.empty(length)
    ll = local_level_filter_kernel(z, q, h, a_f, p_f)
    mean[length - 1] = a_f[length - 1]
    var[length - 1] = p_f[length - 1]
    for t in range(length - 2, -1, -1):
        pf = p_f[t]
        if not (pf < np.inf):
            mean[t] = mean[t + 1]
            var[t] = var[t + 1] + q
            continue
        pp = pf + q
        if pp > 0.0:
            gain = pf / pp
        else:
            gain = 1.0
        mean[t] = a_f[t] + gain * (mean[t + 1] - a_f[t])
        v = pf + gain * gain * (var[t + 1] - pp)
        if v < 0.0:
            v = 0.0
        var[t] = v
    return ll


# ---- the maximum-likelihood fit ---------------------------------------------------------------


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


# ---- the validating Python functions ---------------------------------------------------------


def as_observations(z) -> np.ndarray:
    """z as the kernels take it: a C-contiguous float64 (L, K) array (a 1-D z is one recording);
    a ValueError for another shape or an infinite value (NaN marks a missing observation)."""
    z = np.asarray(z, dtype=np.float64)
    if z.ndim == 1:
        z = z[:, None]
    if z.ndim != 2 or z.shape[0] < 1 or z.shape[1] < 1:
        raise ValueError(f"z must be (L, K) with L, K >= 1; got shape {z.shape}")
    if np.any(np.isinf(z)):
        raise ValueError("z contains infinite values")
    return np.ascontiguousarray(z)


def _prepare(z, q, h):
    z = as_observations(z)
    q = float(q)
    if not (q >= 0.0 and math.isfinite(q)):
        raise ValueError(f"q must be finite and >= 0; got {q}")
    h = np.asarray(h, dtype=np.float64).reshape(-1)
    if h.shape[0] == 1 and z.shape[1] > 1:
        h = np.full(z.shape[1], h[0])
    if h.shape[0] != z.shape[1]:
        raise ValueError(f"h must have K = {z.shape[1]} entries (or 1); got {h.shape[0]}")
    if not np.all((h > 0.0) & np.isfinite(h)):
        raise ValueError("observation variances h must be finite and > 0")
    return z, q, np.ascontiguousarray(h)


def local_level_loglik(z, q, h) -> float:
    """Exact-diffuse log-likelihood of z (L, K) under the local-level model (q, diag(h))."""
    return local_level_filter(z, q, h)[2]


def local_level_filter(z, q, h):
    """Filtered (mean (L,), var (L,), loglik); var is inf while the state is still diffuse."""
    z, q, h = _prepare(z, q, h)
    a = np.empty(z.shape[0])
    p = np.empty(z.shape[0])
    ll = local_level_filter_kernel(z, q, h, a, p)
    return a, p, float(ll)


def local_level_smooth(z, q, h) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed state E[x_t | z_1..L] (L,) and its variance (L,)."""
    z, q, h = _prepare(z, q, h)
    mean = np.empty(z.shape[0])
    var = np.empty(z.shape[0])
    local_level_smooth_kernel(z, q, h, mean, var)
    return mean, var


def local_level_score(z, q, h, *, shared: bool = False):
    """(loglik, gradient): d loglik / d q, then d / d h_j per recording (shared=True: one
    derivative with respect to the common h, every h_j equal)."""
    z, q, h = _prepare(z, q, h)
    if shared and not np.all(h == h[0]):
        raise ValueError("shared=True needs equal observation variances")
    dll = np.empty(2 if shared else 1 + z.shape[1])
    ll = local_level_score_kernel(z, q, h, bool(shared), dll)
    return float(ll), dll
