"""LA -- linear averaging with a local-level state-space model (docs/method.md §4).

Per channel the K preprocessed recordings z (L, K) are observations of one random-walk state.
q (state variance) and h (observation variance: one shared value, or h_1..h_K with
``shared_variance=False``) are fitted by maximum likelihood with BFGS on the log-variances (as
KFAS ``fitSSM``); the exact-diffuse log-likelihood is the one statsmodels computes (see
``mocap_studio.kernels.kalman``). The template is the smoothed state and its smoothed variance
gives an uncertainty band.

Numerical choices:
- the objective is -loglik / L (statsmodels also scales by the number of observations); its
  gradient is analytic and the whole BFGS runs inside one numba kernel (``kernels.kalman``);
- observation variances are parameterised as h = floor + exp(theta) with
  floor = 1e-10 x the data's variance scale, so that identical recordings (they occur in the
  real data) do not drive h to 0 and the likelihood to infinity; the floor is far below any
  meaningful variance and does not change fitted values on ordinary data;
- a channel whose values are all equal returns that value with variance 0, q = h = 0 and
  loglik = +inf (degenerate likelihood), converged=True, iterations=0;
- a channel whose values spread over more than 2^60 or less than 2^-60 (only reachable through
  the API: the readers reject |value| > 1e6) is centred on its median and scaled by a power of
  two before the fit, and the fit is scaled back: the model is equivariant, and the kernels' sums
  of squared precisions would otherwise overflow or underflow (ZeroDivisionError at spreads near
  1e77). Ordinary channels take the plain path, bit for bit. Variances beyond float64 (spreads
  above ~1e154) come back as inf; the mean is always finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mocap_studio.kernels.kalman import as_observations, local_level_bfgs_kernel, local_level_smooth_kernel
from mocap_studio.kernels.parallel import parallel_map

__all__ = ["LocalLevelFit", "fit_local_level", "la_average", "la_average_many"]


@dataclass
class LocalLevelFit:
    mean: np.ndarray  # (L,) smoothed state = the template channel
    var: np.ndarray  # (L,) smoothed state variance
    q: float  # state (random-walk) variance
    h: np.ndarray  # (K,) observation variances (all equal when shared)
    loglik: float  # exact-diffuse log-likelihood at (q, h)
    converged: bool
    iterations: int
    shared_variance: bool = True


def _as_obs(z) -> np.ndarray:
    z = as_observations(z)
    if np.all(np.isnan(z)):
        raise ValueError("z holds no observed values")
    return z


def _start_values(z: np.ndarray, shared: bool):
    """Moment-based start: h from the cross-sectional spread, q from the differences of the
    cross-sectional mean (var(diff zbar) ~ q + 2 h / K)."""
    length, k = z.shape
    with np.errstate(all="ignore"):
        zbar = np.nanmean(z, axis=1)
        dev = z - zbar[:, None]
        if k > 1:
            hk = np.nanmean(dev * dev, axis=0) * k / (k - 1)
            h_shared = float(np.nanmean(hk))
        else:
            hk = np.array([np.nan])
            h_shared = np.nan
        dz = np.diff(zbar)
        vd = float(np.nanvar(dz)) if np.sum(np.isfinite(dz)) > 1 else np.nan
    if not np.isfinite(vd):
        vd = 0.0
    if k == 1 or not np.isfinite(h_shared):
        h_shared = vd / 3.0
        hk = np.full(k, h_shared)
        q0 = vd / 3.0
    else:
        q0 = vd - 2.0 * h_shared / k
    scale = max(vd, h_shared, float(np.nanvar(z)) * 1e-6, 0.0)
    if not scale > 0.0:
        return None
    q0 = max(q0, 0.05 * vd, 1e-6 * scale)
    h_shared = max(h_shared, 1e-6 * scale)
    hk = np.where(np.isfinite(hk), np.maximum(hk, 1e-6 * scale), h_shared)
    if shared:
        theta0 = np.log([q0, h_shared])
    else:
        theta0 = np.concatenate([[np.log(q0)], np.log(hk)])
    return theta0, scale


def _unpack(theta, k, shared, floor):
    q = float(np.exp(theta[0]))
    if shared:
        h = np.full(k, floor + np.exp(theta[1]))
    else:
        h = floor + np.exp(theta[1:])
    return q, np.ascontiguousarray(h)


def _constant_fit(z, shared, value=None) -> LocalLevelFit:
    length, k = z.shape
    value = float(np.nanmean(z)) if value is None else value
    return LocalLevelFit(
        mean=np.full(length, value),
        var=np.zeros(length),
        q=0.0,
        h=np.zeros(k),
        loglik=float("inf"),
        converged=True,
        iterations=0,
        shared_variance=shared,
    )


def fit_local_level(z, *, shared_variance=True, maxiter=500, gtol=1e-6) -> LocalLevelFit:
    """Maximum-likelihood local-level fit (BFGS on log-variances) and smoothed state.

    z: (L, K) -- L samples of K recordings (NaN = missing). shared_variance=True fits
    (q, h) with one h for all recordings; False fits (q, h_1..h_K).
    """
    z = _as_obs(z)
    lo, hi = float(np.nanmin(z)), float(np.nanmax(z))
    if lo == hi:  # exactly constant: any mean of the values would only add rounding (or overflow)
        return _constant_fit(z, shared_variance, lo)
    standard = _standardisation(z, lo, hi)
    if standard is None:
        return _fit(z, shared_variance, maxiter, gtol)
    centre, exponent = standard
    # z' = (z - centre) * 2^-exponent, halved first so that no difference overflows
    scaled = np.ldexp(z / 2.0 - centre / 2.0, 1 - exponent)
    fit = _fit(scaled, shared_variance, maxiter, gtol)
    observed = int(np.sum(~np.isnan(z)))
    return LocalLevelFit(
        mean=2.0 * (centre / 2.0 + np.ldexp(fit.mean, exponent - 1)),
        var=np.ldexp(fit.var, 2 * exponent),
        q=float(np.ldexp(fit.q, 2 * exponent)),
        h=np.ldexp(fit.h, 2 * exponent),
        # the diffuse likelihood of n observations scaled by f changes by -(n - 1) log f
        loglik=fit.loglik - (observed - 1) * exponent * math.log(2.0),
        converged=fit.converged,
        iterations=fit.iterations,
        shared_variance=fit.shared_variance,
    )


def _standardisation(z: np.ndarray, lo: float, hi: float) -> tuple[float, int] | None:
    """(median, exponent e) when the spread about the median is outside [2^-60, 2^60], so that
    (z - median) * 2^-e lies within ±1; None for an ordinary channel."""
    centre = float(np.nanmedian(z / 2.0)) * 2.0  # halved: the median of two values cannot overflow
    half_spread = max(hi / 2.0 - centre / 2.0, centre / 2.0 - lo / 2.0)  # halves: no overflow
    if 2.0**-61 <= half_spread <= 2.0**59:
        return None
    return centre, math.frexp(half_spread)[1] + 1


def _fit(z: np.ndarray, shared_variance, maxiter, gtol) -> LocalLevelFit:
    length, k = z.shape
    start = _start_values(z, shared_variance)
    if start is None:
        return _constant_fit(z, shared_variance)
    theta0, scale = start
    floor = 1e-10 * scale
    n_obs = float(length)
    shift = float(np.log(scale))
    shared = bool(shared_variance)

    lo = shift - 80.0
    hi = shift + 60.0
    theta = np.empty(theta0.shape[0])
    grad = np.empty(theta0.shape[0])
    _, iterations, status = local_level_bfgs_kernel(
        z,
        np.ascontiguousarray(theta0, dtype=np.float64),
        shared,
        floor,
        n_obs,
        lo,
        hi,
        int(maxiter),
        float(gtol),
        theta,
        grad,
    )
    # a line-search stop ("precision loss") at the optimum counts as converged when the
    # gradient is small
    converged = status == 0 or bool(np.max(np.abs(grad)) < 1e-4)
    q, h = _unpack(theta, k, shared, floor)
    mean = np.empty(length)
    var = np.empty(length)
    ll = local_level_smooth_kernel(z, q, h, mean, var)
    return LocalLevelFit(
        mean=mean,
        var=var,
        q=q,
        h=h,
        loglik=float(ll),
        converged=converged,
        iterations=int(iterations),
        shared_variance=shared,
    )


def la_average(z, *, shared_variance=True, **kw) -> LocalLevelFit:
    """LA template of one channel: alias of :func:`fit_local_level`."""
    return fit_local_level(z, shared_variance=shared_variance, **kw)


def la_average_many(stack, *, shared_variance=True, n_jobs=None, **kw) -> list[LocalLevelFit]:
    """LA for many channels: stack (C, L, K) -> one LocalLevelFit per channel.

    Channels run on the shared thread pool (the kernels release the GIL; n_jobs=1: serial).
    """
    arr = np.asarray(stack, dtype=np.float64)
    if arr.ndim != 3:
        raise ValueError(f"stack must be (C, L, K); got shape {arr.shape}")

    def run(ch):
        return fit_local_level(arr[ch], shared_variance=shared_variance, **kw)

    return parallel_map(run, range(arr.shape[0]), n_jobs)
