"""How unlike a take is to itself a given time later: the lag profile of its pose features.

For every lag ℓ = 0..max_lag, the mean over frames t of ‖x_t − x_{t+ℓ}‖² (the mean along the
ℓ-th diagonal of the take's self-distance matrix, which is never built: memory stays that of
the take, time n·max_lag·d). A take that repeats a movement every P frames is most like itself
at ℓ ≈ P (a dip of the profile); unrelated frames give about twice the features' total variance.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["lag_profile"]


@njit(nogil=True, cache=True)
def lag_profile_kernel(x, max_lag, out):
    """out (max_lag + 1,) = mean over t < n − ℓ of ‖x[t] − x[t + ℓ]‖²; x (n, d) C-contiguous."""
    n, d = x.shape
    for lag in range(max_lag + 1):
        total = 0.0
        for t in range(n - lag):
            s = 0.0
            for k in range(d):
                diff = x[t, k] - x[t + lag, k]
                s += diff * diff
            total += s
        out[lag] = total / (n - lag)


def lag_profile(features, max_lag: int) -> np.ndarray:
    """(max_lag + 1,) mean squared distance between frames ℓ apart, features (n, d)."""
    x = np.ascontiguousarray(features, dtype=np.float64)
    if x.ndim != 2 or not np.isfinite(x).all():
        raise ValueError(f"features must be finite (n, d); got shape {x.shape}")
    if not 0 <= max_lag < len(x):
        raise ValueError(f"max_lag must be within 0..{len(x) - 1}; got {max_lag}")
    out = np.empty(int(max_lag) + 1)
    lag_profile_kernel(x, int(max_lag), out)
    return out
