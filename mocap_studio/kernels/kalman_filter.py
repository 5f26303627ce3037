"""Local-level Kalman filter and smoother with exact diffuse initialisation (docs/method.md §4).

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

One pass (``filter_pass``) serves the filter and the ML fit's score (``kalman_fit``): the score
is this pass with its derivatives carried along.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["filter_pass", "local_level_filter_kernel", "local_level_smooth_kernel"]

_LOG_2PI = math.log(2.0 * math.pi)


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
