"""Local-level Kalman filter and smoother with exact diffuse initialisation (SPEC §4).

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
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["local_level_loglik", "local_level_smooth", "local_level_filter"]

_LOG_2PI = math.log(2.0 * math.pi)


@njit(nogil=True, cache=True)
def _step_stats_diffuse(zt, w, logh):
    """Precision-weighted mean, total precision, count, sum log h and weighted SS of one step."""
    k = zt.shape[0]
    s = 0.0
    sz = 0.0
    lh = 0.0
    n = 0
    for j in range(k):
        v = zt[j]
        if v == v:  # not NaN
            s += w[j]
            sz += w[j] * v
            lh += logh[j]
            n += 1
    if n == 0:
        return 0.0, 0.0, 0, 0.0, 0.0
    mean = sz / s
    ss = 0.0
    for j in range(k):
        v = zt[j]
        if v == v:
            d = v - mean
            ss += w[j] * d * d
    return mean, s, n, lh, ss


@njit(nogil=True, cache=True)
def local_level_filter_kernel(z, q, h, a_f, p_f):
    """Filtered mean a_f (L,) and variance p_f (L,) (inf while diffuse); returns loglik."""
    length = z.shape[0]
    k = z.shape[1]
    w = np.empty(k)
    logh = np.empty(k)
    for j in range(k):
        w[j] = 1.0 / h[j]
        logh[j] = math.log(h[j])
    log2pi = math.log(2.0 * math.pi)
    ll = 0.0
    diffuse = True
    a = 0.0
    p = 0.0
    for t in range(length):
        zt = z[t]
        if diffuse:
            mean, s, n, lh, ss = _step_stats_diffuse(zt, w, logh)
            if n == 0:
                a_f[t] = np.nan
                p_f[t] = np.inf
                continue
            ll -= 0.5 * (n * log2pi + lh + math.log(s) + ss)
            a = mean
            p = 1.0 / s
            diffuse = False
        else:
            s = 0.0
            sv = 0.0
            svv = 0.0
            lh = 0.0
            n = 0
            for j in range(k):
                v = zt[j]
                if v == v:
                    v = v - a
                    s += w[j]
                    sv += w[j] * v
                    svv += w[j] * v * v
                    lh += logh[j]
                    n += 1
            if n > 0:
                denom = 1.0 + p * s
                ll -= 0.5 * (n * log2pi + lh + math.log(denom) + svv - p * sv * sv / denom)
                a = a + p * sv / denom
                p = p / denom
        a_f[t] = a
        p_f[t] = p
        p = p + q
    return ll


@njit(nogil=True, cache=True)
def local_level_loglik_kernel(z, q, h):
    """Log-likelihood only (no arrays written): the inner loop of the ML fit."""
    length = z.shape[0]
    k = z.shape[1]
    w = np.empty(k)
    logh = np.empty(k)
    for j in range(k):
        w[j] = 1.0 / h[j]
        logh[j] = math.log(h[j])
    log2pi = math.log(2.0 * math.pi)
    ll = 0.0
    diffuse = True
    a = 0.0
    p = 0.0
    for t in range(length):
        zt = z[t]
        if diffuse:
            mean, s, n, lh, ss = _step_stats_diffuse(zt, w, logh)
            if n == 0:
                continue
            ll -= 0.5 * (n * log2pi + lh + math.log(s) + ss)
            a = mean
            p = 1.0 / s
            diffuse = False
        else:
            s = 0.0
            sv = 0.0
            svv = 0.0
            lh = 0.0
            n = 0
            for j in range(k):
                v = zt[j]
                if v == v:
                    v = v - a
                    s += w[j]
                    sv += w[j] * v
                    svv += w[j] * v * v
                    lh += logh[j]
                    n += 1
            if n > 0:
                denom = 1.0 + p * s
                ll -= 0.5 * (n * log2pi + lh + math.log(denom) + svv - p * sv * sv / denom)
                a = a + p * sv / denom
                p = p / denom
        p = p + q
    return ll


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


# --------------------------------------------------------------------------------------------
# Python wrappers
# --------------------------------------------------------------------------------------------


def _prepare(z, q, h):
    z = np.asarray(z, dtype=np.float64)
    if z.ndim == 1:
        z = z[:, None]
    if z.ndim != 2 or z.shape[0] < 1 or z.shape[1] < 1:
        raise ValueError(f"z must be (L, K) with L, K >= 1; got shape {z.shape}")
    z = np.ascontiguousarray(z)
    if np.any(np.isinf(z)):
        raise ValueError("z contains infinite values")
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
    z, q, h = _prepare(z, q, h)
    return float(local_level_loglik_kernel(z, q, h))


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


@njit(nogil=True, cache=True)
def _negll_theta(z, theta, shared, floor, hbuf):
    q = math.exp(theta[0])
    k = hbuf.shape[0]
    if shared:
        hv = floor + math.exp(theta[1])
        for j in range(k):
            hbuf[j] = hv
    else:
        for j in range(k):
            hbuf[j] = floor + math.exp(theta[1 + j])
    return -local_level_loglik_kernel(z, q, hbuf)


@njit(nogil=True, cache=True)
def local_level_objective_kernel(z, theta, shared, floor, n_obs, lo, hi, eps, grad):
    """ML objective of the local-level fit on log-variances theta = (log q, log h...):
    returns -loglik / n_obs and writes its central-difference gradient into grad.
    Outside [lo, hi] (any component) returns 1e100 with a zero gradient."""
    npar = theta.shape[0]
    for i in range(npar):
        if theta[i] < lo or theta[i] > hi or theta[i] != theta[i]:
            for j in range(npar):
                grad[j] = 0.0
            return 1e100
    hbuf = np.empty(z.shape[1])
    f = _negll_theta(z, theta, shared, floor, hbuf) / n_obs
    tmp = theta.copy()
    for i in range(npar):
        tmp[i] = theta[i] + eps
        fp = _negll_theta(z, tmp, shared, floor, hbuf)
        tmp[i] = theta[i] - eps
        fm = _negll_theta(z, tmp, shared, floor, hbuf)
        tmp[i] = theta[i]
        grad[i] = (fp - fm) / (2.0 * eps * n_obs)
    if not (f < 1e100):
        for j in range(npar):
            grad[j] = 0.0
        return 1e100
    return f
