"""Dynamic time warping kernels (SPEC §5 and §8).

Step pattern ``symmetric2`` (dtw-python naming): a diagonal step adds twice the local cost,
a horizontal or vertical step adds it once; g(0, 0) = d(0, 0); distance = g(N-1, M-1).
Normalised distance (DTWn, eq. 9) = distance / (N + M).

Local costs: ``"abs"`` = |x - y| (Euclidean norm for vector samples), ``"angle"`` = the circular
difference of eq. 6 (d = |x - y| mod 360; if d > 180 then 360 - d), 1-D only.

Optional Sakoe-Chiba band: cells with |i - j| <= window (raw indices, as dtw-python's
``"sakoechiba"`` window). The numba kernels are ``nogil`` so callers may run them in threads.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "dtw_distance",
    "dtw_normalized_distance",
    "dtw_path",
    "METRIC_ABS",
    "METRIC_ANGLE",
]

METRIC_ABS = 0
METRIC_ANGLE = 1

_INF = np.inf


# --------------------------------------------------------------------------------------------
# numba kernels (top level so that cache=True works)
# --------------------------------------------------------------------------------------------


@njit(nogil=True, cache=True, inline="always")
def _angle_diff(a, b):
    d = abs(a - b) % 360.0
    if d > 180.0:
        d = 360.0 - d
    return d


@njit(nogil=True, cache=True)
def _row_cost_1d(xi, y, jlo, jhi, metric, out):
    """out[j] = local cost between the scalar xi and y[j] for j in [jlo, jhi]."""
    if metric == 1:
        for j in range(jlo, jhi + 1):
            out[j] = _angle_diff(xi, y[j])
    else:
        for j in range(jlo, jhi + 1):
            out[j] = abs(xi - y[j])


@njit(nogil=True, cache=True)
def _row_cost_nd(x, i, y, jlo, jhi, out):
    """out[j] = Euclidean distance between x[i, :] and y[j, :]."""
    d = x.shape[1]
    for j in range(jlo, jhi + 1):
        s = 0.0
        for k in range(d):
            t = x[i, k] - y[j, k]
            s += t * t
        out[j] = math.sqrt(s)


@njit(nogil=True, cache=True, inline="always")
def _band(i, n, m, window):
    if window < 0:
        return 0, m - 1
    jlo = i - window
    if jlo < 0:
        jlo = 0
    jhi = i + window
    if jhi > m - 1:
        jhi = m - 1
    return jlo, jhi


@njit(nogil=True, cache=True)
def _dp_row(prev, cur, cost, i, jlo, jhi):
    """One row of the symmetric2 recursion (two-row storage)."""
    if jlo > 0:
        cur[jlo - 1] = np.inf
    if i == 0:
        # first row: only horizontal steps
        acc = cost[0]
        cur[0] = acc
        for j in range(1, jhi + 1):
            acc = acc + cost[j]
            cur[j] = acc
        return
    j = jlo
    if j == 0:
        cur[0] = prev[0] + cost[0]
        j = 1
    left = cur[j - 1]
    while j <= jhi:
        c = cost[j]
        v = prev[j - 1] + 2.0 * c
        t = prev[j] + c
        if t < v:
            v = t
        t = left + c
        if t < v:
            v = t
        cur[j] = v
        left = v
        j += 1


@njit(nogil=True, cache=True)
def dtw_distance_1d_kernel(x, y, window, metric):
    """symmetric2 DTW distance between 1-D float64 arrays, O(M) memory. window < 0: none."""
    n = x.shape[0]
    m = y.shape[0]
    prev = np.full(m, np.inf)
    cur = np.full(m, np.inf)
    cost = np.empty(m)
    for i in range(n):
        jlo, jhi = _band(i, n, m, window)
        _row_cost_1d(x[i], y, jlo, jhi, metric, cost)
        _dp_row(prev, cur, cost, i, jlo, jhi)
        prev, cur = cur, prev
    return prev[m - 1]


@njit(nogil=True, cache=True)
def dtw_distance_nd_kernel(x, y, window):
    """symmetric2 DTW distance between (N, d) and (M, d) float64 arrays, Euclidean cost."""
    n = x.shape[0]
    m = y.shape[0]
    prev = np.full(m, np.inf)
    cur = np.full(m, np.inf)
    cost = np.empty(m)
    for i in range(n):
        jlo, jhi = _band(i, n, m, window)
        _row_cost_nd(x, i, y, jlo, jhi, cost)
        _dp_row(prev, cur, cost, i, jlo, jhi)
        prev, cur = cur, prev
    return prev[m - 1]


@njit(nogil=True, cache=True)
def fill_cost_matrix_1d(x, y, window, metric, g, lc):
    """Accumulated cost g (N, M) and local cost lc (N, M); cells outside the band are inf."""
    n = x.shape[0]
    m = y.shape[0]
    for i in range(n):
        jlo, jhi = _band(i, n, m, window)
        gi = g[i]
        li = lc[i]
        for j in range(0, jlo):
            gi[j] = np.inf
        for j in range(jhi + 1, m):
            gi[j] = np.inf
        _row_cost_1d(x[i], y, jlo, jhi, metric, li)
        if i == 0:
            _dp_row(gi, gi, li, 0, jlo, jhi)
        else:
            _dp_row(g[i - 1], gi, li, i, jlo, jhi)
    return g[n - 1, m - 1]


@njit(nogil=True, cache=True)
def fill_cost_matrix_nd(x, y, window, g, lc):
    n = x.shape[0]
    m = y.shape[0]
    for i in range(n):
        jlo, jhi = _band(i, n, m, window)
        gi = g[i]
        li = lc[i]
        for j in range(0, jlo):
            gi[j] = np.inf
        for j in range(jhi + 1, m):
            gi[j] = np.inf
        _row_cost_nd(x, i, y, jlo, jhi, li)
        if i == 0:
            _dp_row(gi, gi, li, 0, jlo, jhi)
        else:
            _dp_row(g[i - 1], gi, li, i, jlo, jhi)
    return g[n - 1, m - 1]


@njit(nogil=True, cache=True, inline="always")
def _back_step(g, lc, i, j):
    """Predecessor of (i, j) with dtw-python's tie-breaking (first minimum among
    diagonal, (i, j-1), (i-1, j) -- the order of the symmetric2 pattern)."""
    if i == 0:
        return 0, j - 1
    if j == 0:
        return i - 1, 0
    c = lc[i, j]
    best = g[i - 1, j - 1] + 2.0 * c
    bi = i - 1
    bj = j - 1
    t = g[i, j - 1] + c
    if t < best:
        best = t
        bi = i
        bj = j - 1
    t = g[i - 1, j] + c
    if t < best:
        bi = i - 1
        bj = j
    return bi, bj


@njit(nogil=True, cache=True)
def backtrack(g, lc):
    """Warping path (P, 2) int64 from (0, 0) to (N-1, M-1)."""
    n = g.shape[0]
    m = g.shape[1]
    buf = np.empty((n + m, 2), dtype=np.int64)
    i = n - 1
    j = m - 1
    p = 0
    buf[0, 0] = i
    buf[0, 1] = j
    while i > 0 or j > 0:
        i, j = _back_step(g, lc, i, j)
        p += 1
        buf[p, 0] = i
        buf[p, 1] = j
    out = np.empty((p + 1, 2), dtype=np.int64)
    for k in range(p + 1):
        out[k, 0] = buf[p - k, 0]
        out[k, 1] = buf[p - k, 1]
    return out


# --------------------------------------------------------------------------------------------
# Python wrappers
# --------------------------------------------------------------------------------------------


def _as_series(a, name):
    arr = np.ascontiguousarray(a, dtype=np.float64)
    if arr.ndim == 2 and arr.shape[1] == 1:
        arr = np.ascontiguousarray(arr[:, 0])
    if arr.ndim not in (1, 2):
        raise ValueError(f"{name} must be 1-D (N,) or 2-D (N, d); got shape {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name} is empty")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return arr


def _prepare(x, y, window, metric):
    x = _as_series(x, "x")
    y = _as_series(y, "y")
    if x.ndim != y.ndim or (x.ndim == 2 and x.shape[1] != y.shape[1]):
        raise ValueError(f"x and y must have the same sample dimension; got {x.shape} and {y.shape}")
    if metric == "abs":
        code = METRIC_ABS
    elif metric == "angle":
        code = METRIC_ANGLE
        if x.ndim != 1:
            raise ValueError('metric="angle" is defined for 1-D series only')
    else:
        raise ValueError(f'metric must be "abs" or "angle"; got {metric!r}')
    if window is None:
        w = -1
    else:
        w = int(window)
        if w < 0:
            raise ValueError(f"window must be >= 0 or None; got {window}")
        n, m = x.shape[0], y.shape[0]
        if abs(n - m) > w:
            raise ValueError(
                f"Sakoe-Chiba window {w} is too narrow for lengths {n} and {m}: "
                "the end cell is unreachable (need window >= |N - M|)"
            )
    return x, y, w, code


def dtw_distance(x, y, *, window=None, metric="abs") -> float:
    """symmetric2 DTW distance (accumulated cost at (N, M)); O(M) memory."""
    x, y, w, code = _prepare(x, y, window, metric)
    if x.ndim == 1:
        return float(dtw_distance_1d_kernel(x, y, w, code))
    return float(dtw_distance_nd_kernel(x, y, w))


def dtw_normalized_distance(x, y, **kw) -> float:
    """DTWn = symmetric2 distance / (N + M) (SPEC §8, eq. 9)."""
    n = np.shape(x)[0]
    m = np.shape(y)[0]
    return dtw_distance(x, y, **kw) / (n + m)


def dtw_path(x, y, *, window=None, metric="abs") -> tuple[float, np.ndarray]:
    """Distance and warping path (P, 2) int64 of (i, j) pairs from (0, 0) to (N-1, M-1).

    Ties are broken as dtw-python does (diagonal, then (i, j-1), then (i-1, j)).
    """
    x, y, w, code = _prepare(x, y, window, metric)
    n, m = x.shape[0], y.shape[0]
    g = np.empty((n, m))
    lc = np.empty((n, m))
    if x.ndim == 1:
        dist = fill_cost_matrix_1d(x, y, w, code, g, lc)
    else:
        dist = fill_cost_matrix_nd(x, y, w, g, lc)
    return float(dist), backtrack(g, lc)
