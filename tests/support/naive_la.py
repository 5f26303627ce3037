"""docs/method.md §4's local-level model written as one multivariate Gaussian, with no Kalman recursion.

x_t = x_0 + (w_1 + … + w_t), w ~ N(0, q); z_tk = x_t + v_tk, v_tk ~ N(0, h_k). Given x_0 the
stacked observations z (L·K) are Gaussian with mean x_0·1 and covariance
    Σ[(t,k),(u,l)] = q·min(t, u) + h_k·[t = u and k = l]
(t, u counted from 0). The diffuse initial state is a flat prior on x_0, so:

- the exact-diffuse log-likelihood (the one KFAS and statsmodels report: the limit of
  log p_κ(z) + ½ log κ for x_0 ~ N(0, κ), κ → ∞) is
      −½ [n log 2π + log|Σ| + zᵀΣ⁻¹z − (1ᵀΣ⁻¹z)² / c + log c],  c = 1ᵀΣ⁻¹1;
- the smoothed state E[x_t | z] is the generalised-least-squares estimate of x_0 plus the
  Gaussian conditional mean of x_t − x_0 (universal kriging), and its variance the kriging
  variance.

NaN observations are left out of the stacked vector. O((LK)³): for small inputs only. The ML
fit maximises this likelihood with scipy's general-purpose optimiser.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.optimize import minimize


def _stacked(z, q, h):
    z = np.asarray(z, dtype=np.float64)
    length, k = z.shape
    h = np.broadcast_to(np.asarray(h, dtype=np.float64), (k,))
    times = np.repeat(np.arange(length), k)
    recordings = np.tile(np.arange(k), length)
    values = z.reshape(-1)
    observed = ~np.isnan(values)
    times, recordings, values = times[observed], recordings[observed], values[observed]
    sigma = q * np.minimum.outer(times, times) + np.diag(h[recordings])
    return values, times, sigma


def loglik(z, q, h) -> float:
    values, _, sigma = _stacked(z, q, h)
    n = values.size
    factor = cho_factor(sigma, lower=True)
    logdet = 2.0 * np.sum(np.log(np.diag(factor[0])))
    ones = np.ones(n)
    si_z = cho_solve(factor, values)
    si_1 = cho_solve(factor, ones)
    c = ones @ si_1
    b = ones @ si_z
    return float(-0.5 * (n * np.log(2 * np.pi) + logdet + values @ si_z - b * b / c + np.log(c)))


def smooth(z, q, h) -> tuple[np.ndarray, np.ndarray]:
    """E[x_t | z] and Var[x_t | z] for t = 0..L−1."""
    values, times, sigma = _stacked(z, q, h)
    length = np.asarray(z).shape[0]
    factor = cho_factor(sigma, lower=True)
    ones = np.ones(values.size)
    si_1 = cho_solve(factor, ones)
    c = ones @ si_1
    x0 = (si_1 @ values) / c
    residual = cho_solve(factor, values - x0)
    mean = np.empty(length)
    var = np.empty(length)
    for t in range(length):
        cov_t = q * np.minimum(t, times)  # Cov(x_t − x_0, z)
        si_cov = cho_solve(factor, cov_t)
        mean[t] = x0 + cov_t @ residual
        var[t] = q * t - cov_t @ si_cov + (1.0 - ones @ si_cov) ** 2 / c
    return mean, var


def fit(z, shared: bool = True) -> tuple[float, np.ndarray, float]:
    """Maximum-likelihood (q, h) on the log-variances; returns (q, h (K,), loglik)."""
    z = np.asarray(z, dtype=np.float64)
    k = z.shape[1]
    spread = float(np.nanvar(z - np.nanmean(z, axis=1, keepdims=True))) + 1e-12
    steps = float(np.nanvar(np.diff(np.nanmean(z, axis=1)))) + 1e-12
    start = np.log([steps, spread] if shared else [steps] + [spread] * k)

    def unpack(theta):
        h = np.full(k, np.exp(theta[1])) if shared else np.exp(theta[1:])
        return float(np.exp(theta[0])), h

    def objective(theta):
        q, h = unpack(theta)
        return -loglik(z, q, h)

    best = minimize(objective, start, method="BFGS", options={"gtol": 1e-8})
    best = minimize(objective, best.x, method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-12})
    q, h = unpack(best.x)
    return q, h, -float(best.fun)
