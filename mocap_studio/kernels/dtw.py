"""Dynamic time warping kernels (SPEC §5 and §8).

Step pattern ``symmetric2`` (dtw-python naming): a diagonal step adds twice the local cost,
a horizontal or vertical step adds it once; g(0, 0) = d(0, 0); distance = g(N-1, M-1).
Normalised distance (DTWn, eq. 9) = distance / (N + M).

Local costs: ``"abs"`` = |x - y| (Euclidean norm for vector samples), ``"angle"`` = the circular
difference of eq. 6 (d = |x - y| mod 360; if d > 180 then 360 - d), 1-D only.

Optional Sakoe-Chiba band: cells with |i - j| <= window (raw indices, as dtw-python's
``"sakoechiba"`` window). The numba kernels are ``nogil`` so callers may run them in threads.

Every kernel evaluates a cell with the same arithmetic, in the same order -- the candidates
g(i-1, j-1) + 2c, g(i, j-1) + c, g(i-1, j) + c and their minimum -- so the single-pair kernel
(anti-diagonal sweep), the batched "lanes" kernel (one DP per series, innermost loop over the
series) and the path kernel give bit-identical distances. Paths are backtracked from one byte
per cell (the step chosen at fill time with dtw-python's tie rule) instead of re-reading two
float matrices.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, uint64

__all__ = [
    "dtw_distance",
    "dtw_normalized_distance",
    "dtw_path",
    "dtw_distances_to",
    "METRIC_ABS",
    "METRIC_ANGLE",
]

METRIC_ABS = 0
METRIC_ANGLE = 1

# Step codes stored per cell: where the optimal path into (i, j) came from.
STEP_DIAGONAL = 0
STEP_HORIZONTAL = 1  # from (i, j-1)
STEP_VERTICAL = 2  # from (i-1, j)


# --------------------------------------------------------------------------------------------
# local costs
# --------------------------------------------------------------------------------------------


@njit(nogil=True, cache=True)
def _angle_diff(a, b):
    d = abs(a - b) % 360.0
    if d > 180.0:
        d = 360.0 - d
    return d


@njit(nogil=True, cache=True)
def _angle_diff_below_720(a, b):
    """eq. 6 for |a - b| < 720 without the libm call (so loops vectorise): there
    |a - b| mod 360 is |a - b| or |a - b| - 360, both exact (Sterbenz), as fmod is."""
    d = abs(a - b)
    d = d - 360.0 if d >= 360.0 else d
    return 360.0 - d if d > 180.0 else d


@njit(nogil=True, cache=True)
def _max_abs_difference(x, y):
    """Upper bound of |x_i - y_j| over all pairs (rounding is monotone, so it is one)."""
    xmin = x.min()
    xmax = x.max()
    ymin = y.min()
    ymax = y.max()
    return max(xmax - ymin, ymax - xmin)


@njit(nogil=True, cache=True)
def _band(i, m, window):
    if window < 0:
        return 0, m - 1
    jlo = i - window
    if jlo < 0:
        jlo = 0
    jhi = i + window
    if jhi > m - 1:
        jhi = m - 1
    return jlo, jhi


# --------------------------------------------------------------------------------------------
# one pair, distance only: anti-diagonal sweep (cells of one anti-diagonal are independent,
# so the inner loop has no carried dependency and vectorises)
# --------------------------------------------------------------------------------------------


@njit(nogil=True, cache=True)
def dtw_distance_1d_kernel(x, y, window, metric):
    """symmetric2 DTW distance between 1-D float64 arrays (window < 0: none; metric 0 abs,
    1 angle). O(N) memory.

    Anti-diagonal d holds the cells (i, d - i). Buffers are indexed i + 1 so that index 0 is a
    permanent inf for i = -1; the cells just outside each diagonal's range are reset to inf
    so a neighbour never reads a value left from an older diagonal. Offsets are unsigned so
    numba adds no negative-index fix-ups and LLVM vectorises the sweep."""
    n = x.shape[0]
    m = y.shape[0]
    if metric == METRIC_ANGLE and _max_abs_difference(x, y) < 720.0:
        metric = 2
    yr = y[::-1].copy()
    g2 = np.full(n + 2, np.inf)  # diagonal d - 2
    g1 = np.full(n + 2, np.inf)  # diagonal d - 1
    g0 = np.full(n + 2, np.inf)  # diagonal d
    one = uint64(1)
    for d in range(n + m - 1):
        ilo = d - (m - 1)
        if ilo < 0:
            ilo = 0
        ihi = d
        if ihi > n - 1:
            ihi = n - 1
        if window >= 0:
            blo = (d - window + 1) // 2  # ceil((d - window) / 2)
            bhi = (d + window) // 2
            if blo > ilo:
                ilo = blo
            if bhi < ihi:
                ihi = bhi
        g0[ilo] = np.inf
        g0[ihi + 2] = np.inf
        if d == 0:
            if metric == METRIC_ABS:
                g0[1] = abs(x[0] - y[0])
            else:
                g0[1] = _angle_diff(x[0], y[0])
        elif ilo <= ihi:
            base = uint64(ilo)
            off = uint64(m - 1 - d + ilo)  # yr[off + t] = y[d - i]
            count = uint64(ihi - ilo + 1)
            if metric == METRIC_ABS:
                for t in range(count):
                    i = base + t
                    c = abs(x[i] - yr[off + t])
                    best = g2[i] + 2.0 * c  # (i-1, j-1)
                    v = g1[i + one] + c  # (i, j-1)
                    best = v if v < best else best
                    v = g1[i] + c  # (i-1, j)
                    best = v if v < best else best
                    g0[i + one] = best
            elif metric == 2:
                for t in range(count):
                    i = base + t
                    c = _angle_diff_below_720(x[i], yr[off + t])
                    best = g2[i] + 2.0 * c
                    v = g1[i + one] + c
                    best = v if v < best else best
                    v = g1[i] + c
                    best = v if v < best else best
                    g0[i + one] = best
            else:
                for t in range(count):
                    i = base + t
                    c = _angle_diff(x[i], yr[off + t])
                    best = g2[i] + 2.0 * c
                    v = g1[i + one] + c
                    best = v if v < best else best
                    v = g1[i] + c
                    best = v if v < best else best
                    g0[i + one] = best
        g2, g1, g0 = g1, g0, g2
    return g1[n]


# --------------------------------------------------------------------------------------------
# many pairs of equal shape at once ("lanes"): row-major DP, innermost loop over the lanes.
# yt is the lane series transposed and flattened (sample j of lane k at j*K + k), the rows
# are flat (m*K,) work arrays; unsigned offsets again keep the inner loops vectorised.
# --------------------------------------------------------------------------------------------


@njit(nogil=True, cache=True)
def _lane_cost(a, b, metric):
    if metric == METRIC_ABS:
        return abs(a - b)
    if metric == 2:
        return _angle_diff_below_720(a, b)
    return _angle_diff(a, b)


@njit(nogil=True, cache=True)
def dtw_lanes_kernel(x, yt, kk, window, metric, prev, cur, out):
    """symmetric2 distances of x (n,) to every lane series of yt (flat (m*K,)), written to
    out[k]; prev and cur are flat (m*K,) work rows (any content). Metric codes as
    dtw_distance_1d_kernel, 2 only if every |x_i - yt| < 720."""
    n = x.shape[0]
    K = uint64(kk)
    m = yt.shape[0] // kk
    if window >= 0:  # banded rows read cells they did not write: start from inf
        prev[:] = np.inf
        cur[:] = np.inf
    for i in range(n):
        jlo, jhi = _band(i, m, window)
        xi = x[i]
        if jlo > 0:
            b = uint64(jlo - 1) * K
            for k in range(K):
                cur[b + k] = np.inf
        if i == 0:
            for k in range(K):
                cur[k] = _lane_cost(xi, yt[k], metric)
            for j in range(uint64(1), uint64(jhi + 1)):
                b = j * K
                for k in range(K):
                    cur[b + k] = cur[b - K + k] + _lane_cost(xi, yt[b + k], metric)
            prev, cur = cur, prev
            continue
        j0 = jlo
        if j0 == 0:
            for k in range(K):
                cur[k] = prev[k] + _lane_cost(xi, yt[k], metric)
            j0 = 1
        if metric == METRIC_ABS:
            for j in range(uint64(j0), uint64(jhi + 1)):
                b = j * K
                a = b - K
                for k in range(K):
                    c = abs(xi - yt[b + k])
                    best = prev[a + k] + 2.0 * c
                    t = cur[a + k] + c
                    best = t if t < best else best
                    t = prev[b + k] + c
                    best = t if t < best else best
                    cur[b + k] = best
        elif metric == 2:
            for j in range(uint64(j0), uint64(jhi + 1)):
                b = j * K
                a = b - K
                for k in range(K):
                    c = _angle_diff_below_720(xi, yt[b + k])
                    best = prev[a + k] + 2.0 * c
                    t = cur[a + k] + c
                    best = t if t < best else best
                    t = prev[b + k] + c
                    best = t if t < best else best
                    cur[b + k] = best
        else:
            for j in range(uint64(j0), uint64(jhi + 1)):
                b = j * K
                a = b - K
                for k in range(K):
                    c = _angle_diff(xi, yt[b + k])
                    best = prev[a + k] + 2.0 * c
                    t = cur[a + k] + c
                    best = t if t < best else best
                    t = prev[b + k] + c
                    best = t if t < best else best
                    cur[b + k] = best
        prev, cur = cur, prev
    last = uint64(m - 1) * K
    for k in range(K):
        out[k] = prev[last + k]


# --------------------------------------------------------------------------------------------
# one pair with its warping path: step bytes written at fill time
# --------------------------------------------------------------------------------------------


@njit(nogil=True, cache=True)
def _choose(diag, horiz, vert):
    """dtw-python's tie rule: first minimum among diagonal, (i, j-1), (i-1, j)."""
    best = diag
    step = STEP_DIAGONAL
    if horiz < best:
        best = horiz
        step = STEP_HORIZONTAL
    if vert < best:
        best = vert
        step = STEP_VERTICAL
    return best, step


@njit(nogil=True, cache=True)
def _fill_steps_row(prev, cur, cost, i, jlo, jhi, steps):
    if jlo > 0:
        cur[jlo - 1] = np.inf
    if i == 0:
        acc = cost[0]
        cur[0] = acc
        for j in range(1, jhi + 1):
            acc = acc + cost[j]
            cur[j] = acc
            steps[0, j] = STEP_HORIZONTAL
        return
    j = jlo
    if j == 0:
        cur[0] = prev[0] + cost[0]
        steps[i, 0] = STEP_VERTICAL
        j = 1
    left = cur[j - 1]
    while j <= jhi:
        c = cost[j]
        best, step = _choose(prev[j - 1] + 2.0 * c, left + c, prev[j] + c)
        cur[j] = best
        steps[i, j] = step
        left = best
        j += 1


@njit(nogil=True, cache=True)
def _row_cost_1d(xi, y, jlo, jhi, metric, out):
    if metric == METRIC_ABS:
        for j in range(jlo, jhi + 1):
            out[j] = abs(xi - y[j])
    elif metric == 2:
        for j in range(jlo, jhi + 1):
            out[j] = _angle_diff_below_720(xi, y[j])
    else:
        for j in range(jlo, jhi + 1):
            out[j] = _angle_diff(xi, y[j])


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


@njit(nogil=True, cache=True)
def fill_steps_1d(x, y, window, metric, steps):
    """Accumulated cost at (N-1, M-1); steps (N, M) uint8 gets each cell's chosen step."""
    n = x.shape[0]
    m = y.shape[0]
    if metric == METRIC_ANGLE and _max_abs_difference(x, y) < 720.0:
        metric = 2
    prev = np.full(m, np.inf)
    cur = np.full(m, np.inf)
    cost = np.empty(m)
    for i in range(n):
        jlo, jhi = _band(i, m, window)
        _row_cost_1d(x[i], y, jlo, jhi, metric, cost)
        _fill_steps_row(prev, cur, cost, i, jlo, jhi, steps)
        prev, cur = cur, prev
    return prev[m - 1]


@njit(nogil=True, cache=True)
def fill_steps_nd(x, y, window, steps):
    n = x.shape[0]
    m = y.shape[0]
    prev = np.full(m, np.inf)
    cur = np.full(m, np.inf)
    cost = np.empty(m)
    for i in range(n):
        jlo, jhi = _band(i, m, window)
        _row_cost_nd(x, i, y, jlo, jhi, cost)
        _fill_steps_row(prev, cur, cost, i, jlo, jhi, steps)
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
        jlo, jhi = _band(i, m, window)
        _row_cost_nd(x, i, y, jlo, jhi, cost)
        if jlo > 0:
            cur[jlo - 1] = np.inf
        if i == 0:
            acc = cost[0]
            cur[0] = acc
            for j in range(1, jhi + 1):
                acc = acc + cost[j]
                cur[j] = acc
        else:
            j = jlo
            if j == 0:
                cur[0] = prev[0] + cost[0]
                j = 1
            left = cur[j - 1]
            while j <= jhi:
                c = cost[j]
                best = prev[j - 1] + 2.0 * c
                t = left + c
                best = t if t < best else best
                t = prev[j] + c
                best = t if t < best else best
                cur[j] = best
                left = best
                j += 1
        prev, cur = cur, prev
    return prev[m - 1]


@njit(nogil=True, cache=True)
def backtrack_steps(steps, n, m):
    """Warping path (P, 2) int64 from (0, 0) to (n-1, m-1), read from the step bytes."""
    buf = np.empty((n + m, 2), dtype=np.int64)
    i = n - 1
    j = m - 1
    p = 0
    buf[0, 0] = i
    buf[0, 1] = j
    while i > 0 or j > 0:
        step = steps[i, j]
        if step != STEP_HORIZONTAL:
            i -= 1
        if step != STEP_VERTICAL:
            j -= 1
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
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} contains NaN or infinite values")
    return arr


def _metric_code(metric, ndim):
    if metric == "abs":
        return METRIC_ABS
    if metric == "angle":
        if ndim != 1:
            raise ValueError('metric="angle" is defined for 1-D series only')
        return METRIC_ANGLE
    raise ValueError(f'metric must be "abs" or "angle"; got {metric!r}')


def _window_code(window, n, m):
    if window is None:
        return -1
    w = int(window)
    if w < 0:
        raise ValueError(f"window must be >= 0 or None; got {window}")
    if abs(n - m) > w:
        raise ValueError(
            f"Sakoe-Chiba window {w} is too narrow for lengths {n} and {m}: "
            "the end cell is unreachable (need window >= |N - M|)"
        )
    return w


def _prepare(x, y, window, metric):
    x = _as_series(x, "x")
    y = _as_series(y, "y")
    if x.ndim != y.ndim or (x.ndim == 2 and x.shape[1] != y.shape[1]):
        raise ValueError(f"x and y must have the same sample dimension; got {x.shape} and {y.shape}")
    code = _metric_code(metric, x.ndim)
    return x, y, _window_code(window, x.shape[0], y.shape[0]), code


def dtw_distance(x, y, *, window=None, metric="abs") -> float:
    """symmetric2 DTW distance (accumulated cost at (N, M)); O(N + M) memory."""
    x, y, w, code = _prepare(x, y, window, metric)
    if x.ndim == 1:
        return float(dtw_distance_1d_kernel(x, y, w, code))
    return float(dtw_distance_nd_kernel(x, y, w))


def dtw_normalized_distance(x, y, **kw) -> float:
    """DTWn = symmetric2 distance / (N + M) (SPEC §8, eq. 9)."""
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
    code = _metric_code(metric, 1)
    w = _window_code(window, x.shape[0], arr.shape[1])
    if code == METRIC_ANGLE and arr.size and _max_abs_difference(x, arr.ravel()) < 720.0:
        code = 2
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
