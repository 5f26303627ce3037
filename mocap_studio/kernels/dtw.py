"""Dynamic time warping (docs/method.md §5 and §8): the validating Python functions over the kernels.

Step pattern ``symmetric2`` (dtw-python naming): a diagonal step adds twice the local cost,
a horizontal or vertical step adds it once; g(0, 0) = d(0, 0); distance = g(N-1, M-1).
Normalised distance (DTWn, eq. 9) = distance / (N + M). Local costs ``"abs"`` and ``"angle"``
(``local_cost``); optional Sakoe-Chiba band of half-width ``window`` (``band``). The kernels
are ``nogil``, so callers may run them in threads.

Where the kernels are: ``dtw_distance`` (1-D distances: one pair, or one series against many),
``dtw_path`` (the path, and the distance of vector series); every one evaluates a cell with
``step_pattern.symmetric2_step``, so all of them give bit-identical distances.
"""

from __future__ import annotations

import numpy as np

from mocap_studio.kernels.band import window_code
from mocap_studio.kernels.dtw_distance import dtw_distance_1d_kernel, dtw_lanes_kernel
from mocap_studio.kernels.dtw_path import (
    backtrack_steps,
    dtw_distance_nd_kernel,
    fill_steps_1d,
    fill_steps_nd,
)
from mocap_studio.kernels.local_cost import metric_code

__all__ = ["dtw_distance", "dtw_normalized_distance", "dtw_path", "dtw_distances_to"]


def _as_series(a, name):
    arr = np.ascontiguousarray(a, dtype=np.float64)
    if arr.ndim == 2 and arr.shape[1] == 1:
        arr = np.ascontiguousarray(arr[:, 0])
    if arr.ndim not in (1, 2):
        raise ValueError(f"{name} must be 1-D (N,) or 2-D (N, d); got shape {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name} is empty")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains NaN or infinite values")
    return arr


def _prepare(x, y, window, metric):
    x = _as_series(x, "x")
    y = _as_series(y, "y")
    if x.ndim != y.ndim or (x.ndim == 2 and x.shape[1] != y.shape[1]):
        raise ValueError(f"x and y must have the same sample dimension; got {x.shape} and {y.shape}")
    code = metric_code(metric, x.ndim)
    return x, y, window_code(window, x.shape[0], y.shape[0]), code


def dtw_distance(x, y, *, window=None, metric="abs") -> float:
    """symmetric2 DTW distance (accumulated cost at (N, M)); O(N + M) memory."""
    x, y, w, code = _prepare(x, y, window, metric)
    if x.ndim == 1:
        return float(dtw_distance_1d_kernel(x, y, w, code))
    return float(dtw_distance_nd_kernel(x, y, w))


def dtw_normalized_distance(x, y, **kw) -> float:
    """DTWn = symmetric2 distance / (N + M) (docs/method.md §8, eq. 9)."""
    n = np.shape(x)[0]
    m = np.shape(y)[0]
    return dtw_distance(x, y, **kw) / (n + m)


def dtw_distances_to(x, series, *, window=None, metric="abs") -> np.ndarray:
    """symmetric2 distances of the 1-D series x (N,) to each row of series (K, M), in one
    batched pass; equal, bit for bit, to ``[dtw_distance(x, s) for s in series]``."""
    x = _as_series(x, "x")
    arr = np.asarray(series, dtype=np.float64)
    if x.ndim != 1 or arr.ndim != 2 or arr.shape[1] == 0:
        raise ValueError(f"need x (N,) and series (K, M); got {x.shape} and {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError("series contains NaN or infinite values")
    code = metric_code(metric, 1)
    w = window_code(window, x.shape[0], arr.shape[1])
    k, m = arr.shape
    out = np.empty(k)
    if k:
        yt = np.ascontiguousarray(arr.T).reshape(-1)
        dtw_lanes_kernel(x, yt, k, w, code, np.empty(m * k), np.empty(m * k), out)
    return out


def dtw_path(x, y, *, window=None, metric="abs") -> tuple[float, np.ndarray]:
    """Distance and warping path (P, 2) int64 of (i, j) pairs from (0, 0) to (N-1, M-1).

    Ties are broken as dtw-python does (diagonal, then (i, j-1), then (i-1, j)).
    """
    x, y, w, code = _prepare(x, y, window, metric)
    n, m = x.shape[0], y.shape[0]
    steps = np.empty((n, m), dtype=np.uint8)
    if x.ndim == 1:
        dist = fill_steps_1d(x, y, w, code, steps)
    else:
        dist = fill_steps_nd(x, y, w, steps)
    return float(dist), backtrack_steps(steps, n, m)
