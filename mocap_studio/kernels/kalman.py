"""The local-level model (docs/method.md §4): the validating Python functions over the Kalman kernels.

The kernels: ``kalman_filter`` (the exact-diffuse filter and the smoother; the model and its
likelihood are explained there) and ``kalman_fit`` (the analytic score and the BFGS fit that
``core.la`` runs). The kernels ``core.la`` calls are importable from here too.
"""

from __future__ import annotations

import math

import numpy as np

from mocap_studio.kernels.kalman_filter import local_level_filter_kernel, local_level_smooth_kernel
from mocap_studio.kernels.kalman_fit import local_level_bfgs_kernel, local_level_score_kernel

__all__ = [
    "local_level_bfgs_kernel",
    "local_level_filter",
    "local_level_loglik",
    "local_level_score",
    "local_level_smooth",
    "local_level_smooth_kernel",
]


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
