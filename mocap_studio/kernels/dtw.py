"""Dynamic time warping (docs/method.md §5 and §8): the DTW family, and the numerics every DTW
of the package shares (DBA's passes, the pose DTW), in stumpy's three layers: the cell and the
row loops, the kernels that sweep a whole matrix, and the validating Python functions.

Step pattern ``symmetric2`` (dtw-python naming): a diagonal step adds twice the local cost,
a horizontal or vertical step adds it once; g(0, 0) = d(0, 0); distance = g(N-1, M-1).
Normalised distance (DTWn, eq. 9) = distance / (N + M). Local costs ``"abs"`` and ``"angle"``;
optional Sakoe-Chiba band of half-width ``window``. The kernels are ``nogil``, so callers may
run them in threads.

The sections, in order: the band; the local costs; the step patterns (one cell of each
recursion); the lanes (K matrices side by side); the distance kernels (one pair, one series
against K); the path kernels (and the distance of vector series); the Python functions. Every
kernel evaluates a cell with ``symmetric2_step``, so all of them give bit-identical distances.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, uint64

__all__ = [
    "METRIC_ABS",
    "METRIC_ANGLE",
    "METRIC_ANGLE_BELOW_720",
    "STEP_DIAGONAL",
    "STEP_HORIZONTAL",
    "STEP_VERTICAL",
    "dtw_distance",
    "dtw_distances_to",
    "dtw_normalized_distance",
    "dtw_path",
    "metric_code",
    "window_code",
]


# ---- the Sakoe-Chiba band ------------------------------------------------------------------------
# The Sakoe-Chiba band shared by every DTW and DBA kernel (docs/method.md §5).
#
# Cells with |i - j| <= window (raw indices, as dtw-python's ``"sakoechiba"`` window; window < 0
# in the kernels: no band). ``window`` is the band's half-width, in samples, in every wrapper and
# kernel. A band narrower than |N - M| leaves the end cell unreachable, so the wrappers refuse it.


@njit(inline="always")
def band_columns(i, m, window):
    """The columns jlo..jhi of row i (of a DP with m columns) inside the band."""
    if window < 0:
        return 0, m - 1
    return max(i - window, 0), min(i + window, m - 1)


@njit(inline="always")
def band_rows_on_diagonal(d, n, m, window):
    """The rows ilo..ihi of anti-diagonal d (the cells (i, d - i)) inside the n x m matrix and
    the band: |i - (d - i)| <= window, i.e. ceil((d - window) / 2) <= i <= floor((d + window) / 2)."""
    ilo = max(d - (m - 1), 0)
    ihi = min(d, n - 1)
    if window >= 0:
        ilo = max(ilo, (d - window + 1) // 2)
        ihi = min(ihi, (d + window) // 2)
    return ilo, ihi


def window_code(window, n: int, m: int) -> int:
    """The kernels' window (-1: none) for series of lengths n and m; a clear error when the band
    cannot reach the end cell."""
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


# ---- local costs ---------------------------------------------------------------------------------
# Local costs of DTW (docs/method.md §5 and §8): what one cell (i, j) of the cost matrix adds.
#
# ``"abs"`` = |x_i - y_j| (the Euclidean norm for vector samples), ``"angle"`` = the circular
# difference of eq. 6 (d = |x - y| mod 360; if d > 180 then 360 - d), 1-D only.
#
# Kernels take the cost as a function argument of an inline helper, chosen once per call by
# ``with_scalar_cost``: numba then compiles one specialised loop per cost. (A cost chosen per
# cell, by a branch on the metric code, made the one-pair sweep 25x slower, measured.) Eq. 6
# needs a libm ``fmod``, which also keeps a loop from vectorising; where every |x_i - y_j| < 720
# (always, for preprocessed angles) the kernels use an exact form without it
# (``faster_metric``), so a caller never has to choose.


METRIC_ABS = 0  # |x - y| (for vector samples the Euclidean norm, in the nd kernels)
METRIC_ANGLE = 1  # eq. 6, scalar samples only
METRIC_ANGLE_BELOW_720 = 2  # eq. 6 where every |x - y| < 720, without fmod


@njit(inline="always")
def abs_difference(a, b):
    return abs(a - b)


@njit(inline="always")
def angle_difference(a, b):
    d = abs(a - b) % 360.0
    if d > 180.0:
        d = 360.0 - d
    return d


@njit(inline="always")
def angle_difference_below_720(a, b):
    """eq. 6 for |a - b| < 720 without the libm call (so loops vectorise): there
    |a - b| mod 360 is |a - b| or |a - b| - 360, both exact (Sterbenz), as fmod is."""
    d = abs(a - b)
    d = d - 360.0 if d >= 360.0 else d
    return 360.0 - d if d > 180.0 else d


@njit(nogil=True, cache=True)
def euclidean_distance(a, b):
    """||a - b|| of two vector samples (1-D arrays of equal length); a plain function, as
    every helper that takes arrays (see ``kernels``)."""
    s = 0.0
    for k in range(a.shape[0]):
        t = a[k] - b[k]
        s += t * t
    return math.sqrt(s)


@njit(inline="always")
def faster_metric(metric, x, y):
    """METRIC_ANGLE_BELOW_720 in place of METRIC_ANGLE when every |x_i - y_j| < 720 (the bound
    max(max x - min y, max y - min x) is exact: rounding is monotone)."""
    if metric == METRIC_ANGLE and max(x.max() - y.min(), y.max() - x.min()) < 720.0:
        return METRIC_ANGLE_BELOW_720
    return metric


@njit(inline="always")
def with_scalar_cost(metric, kernel, args):
    """kernel(cost, args) with the cost function of a scalar metric code."""
    if metric == METRIC_ABS:
        return kernel(abs_difference, args)
    if metric == METRIC_ANGLE_BELOW_720:
        return kernel(angle_difference_below_720, args)
    return kernel(angle_difference, args)


def metric_code(metric: str, ndim: int) -> int:
    """The kernels' code of a metric name for series of 1 or 2 dimensions."""
    if metric == "abs":
        return METRIC_ABS
    if metric == "angle":
        if ndim != 1:
            raise ValueError('metric="angle" is defined for 1-D series only')
        return METRIC_ANGLE
    raise ValueError(f'metric must be "abs" or "angle"; got {metric!r}')


# ---- step patterns -------------------------------------------------------------------------------
# The DTW recursions, one cell at a time: symmetric2 (ours), symmetric1 (the pose DTW of
# NA-rot) and tslearn's symmetric1 (DBA's replay of tslearn).
#
# ``symmetric2`` (dtw-python naming): g(i, j) = min(g(i-1, j-1) + 2c, g(i, j-1) + c, g(i-1, j) + c)
# with c the local cost of (i, j); g(0, 0) = c(0, 0); distance = g(N-1, M-1). Every kernel
# evaluates a cell through ``symmetric2_step`` -- the same candidates, compared in the same order
# -- which is why the single-pair, the batched and the path kernels give bit-identical distances.
# The step taken into a cell is chosen with dtw-python's tie rule (first minimum among diagonal,
# (i, j-1), (i-1, j)), so a path backtracked from the step codes is dtw-python's path.
#
# ``symmetric1`` adds the cost once on every step, with the same tie rule (the pose DTW, ``kernels.pose``). With the
# squared cost and tslearn's tie rule (diagonal, (i-1, j), (i, j-1)) it is the alignment of
# tslearn's ``dtw_barycenter_averaging``, which DBA's ``refine`` replays (``tslearn_step``).
#
# The comparisons are written as selects (``x if t < best else y``), not branches: the lane
# loops that call these vectorise only so.


# Step codes stored per cell: where the optimal path into (i, j) came from.
STEP_DIAGONAL = 0
STEP_HORIZONTAL = 1  # from (i, j-1)
STEP_VERTICAL = 2  # from (i-1, j)


@njit(inline="always")
def symmetric2_step(diagonal, left, up, cost):
    """(g(i, j), step) from g(i-1, j-1), g(i, j-1), g(i-1, j) and the local cost of (i, j)."""
    return _first_minimum(diagonal + 2.0 * cost, left + cost, up + cost)


@njit(inline="always")
def symmetric1_step(diagonal, left, up, cost):
    """symmetric1 (every step adds the cost once) with dtw-python's tie rule, as symmetric2_step."""
    return _first_minimum(diagonal + cost, left + cost, up + cost)


@njit(inline="always")
def _first_minimum(from_diagonal, from_left, from_up):
    best = from_diagonal
    step = STEP_HORIZONTAL if from_left < best else STEP_DIAGONAL
    best = from_left if from_left < best else best
    step = STEP_VERTICAL if from_up < best else step
    best = from_up if from_up < best else best
    return best, step


@njit(inline="always")
def tslearn_step(diagonal, up, left, cost):
    """tslearn's (g(i, j), step): min(g(i-1, j-1), g(i-1, j), g(i, j-1)) + cost, first minimum
    in that order."""
    best = diagonal
    step = STEP_VERTICAL if up < best else STEP_DIAGONAL
    best = up if up < best else best
    step = STEP_HORIZONTAL if left < best else step
    best = left if left < best else best
    return best + cost, step


# ---- lanes ---------------------------------------------------------------------------------------
# K DTW matrices of equal shape filled side by side ("lanes"), innermost loop over the lanes.
#
# Layout shared by ``dtw_lanes_kernel`` and DBA's passes: the K series are
# transposed and flattened (sample j of lane k at j*K + k); a DP row is a flat (m*K,) array with
# cell (i, j) of lane k at j*K + k. Offsets are unsigned (``uint64``) so numba adds no
# negative-index fix-ups and LLVM vectorises the loops over k.


@njit(nogil=True, cache=True)
def clear_lane_cells(row, b, K):
    """Cell b / K of every lane's row reads as unreachable (so a band's edge or the pruned
    part of a row never hands on a value from an older row)."""
    for k in range(K):
        row[b + k] = np.inf


@njit(inline="always")
def symmetric2_lane_cells(cost, prev, cur, xi, yt, K, j0, j1):
    """symmetric2 cells (i, j0..j1) of every lane, i >= 1 and j0 >= 1, from the previous row
    and the cells to their left; xi is sample i of the series the lanes are aligned to."""
    for j in range(uint64(j0), uint64(j1 + 1)):
        b = j * K
        a = b - K
        for k in range(K):
            c = cost(xi, yt[b + k])
            cur[b + k] = symmetric2_step(prev[a + k], cur[a + k], prev[b + k], c)[0]


# ---- distances -----------------------------------------------------------------------------------
# symmetric2 DTW distances of 1-D series, without the path (docs/method.md §5 and §8).
#
# Two sweeps of the same recursion (``symmetric2_step``), for two uses:
# - one pair: an anti-diagonal sweep. The cells of one anti-diagonal are independent, so the
#   inner loop carries no dependency and vectorises; O(N) memory.
# - one series against K of equal length (a template against its recordings): the "lanes" of
#   lanes above, row by row, innermost loop over the K series.
# Both give the distance the path kernels give, bit for bit.


@njit(nogil=True, cache=True)
def dtw_distance_1d_kernel(x, y, window, metric):
    """symmetric2 DTW distance between 1-D float64 arrays (window < 0: no band; metric: a
    metric code of the local costs)."""
    return with_scalar_cost(faster_metric(metric, x, y), _antidiagonal_sweep, (x, y, window))


@njit(inline="always")
def _antidiagonal_sweep(cost, args):
    """Anti-diagonal d holds the cells (i, d - i). Buffers are indexed i + 1 so that index 0 is a
    permanent inf for i = -1; the cells just outside each diagonal's range are reset to inf
    so a neighbour never reads a value left from an older diagonal."""
    x, y, window = args
    n = x.shape[0]
    m = y.shape[0]
    yr = y[::-1].copy()
    g2 = np.full(n + 2, np.inf)  # diagonal d - 2
    g1 = np.full(n + 2, np.inf)  # diagonal d - 1
    g0 = np.full(n + 2, np.inf)  # diagonal d
    one = uint64(1)
    for d in range(n + m - 1):
        ilo, ihi = band_rows_on_diagonal(d, n, m, window)
        g0[ilo] = np.inf
        g0[ihi + 2] = np.inf
        if d == 0:
            g0[1] = cost(x[0], y[0])
        elif ilo <= ihi:
            base = uint64(ilo)
            off = uint64(m - 1 - d + ilo)  # yr[off + t] = y[d - i]
            for t in range(uint64(ihi - ilo + 1)):
                i = base + t
                c = cost(x[i], yr[off + t])
                g0[i + one] = symmetric2_step(g2[i], g1[i + one], g1[i], c)[0]
        g2, g1, g0 = g1, g0, g2
    return g1[n]


@njit(nogil=True, cache=True)
def dtw_lanes_kernel(x, yt, kk, window, metric, prev, cur, out):
    """symmetric2 distances of x (n,) to every lane series of yt (flat (m*K,)), written to
    out[k]; prev and cur are flat (m*K,) work rows (any content)."""
    args = (x, yt, kk, window, prev, cur, out)
    with_scalar_cost(faster_metric(metric, x, yt), _lanes_sweep, args)


@njit(inline="always")
def _lanes_sweep(cost, args):
    x, yt, kk, window, prev, cur, out = args
    n = x.shape[0]
    K = uint64(kk)
    m = yt.shape[0] // kk
    if window >= 0:  # banded rows read cells they did not write: start from inf
        prev[:] = np.inf
        cur[:] = np.inf
    for i in range(n):
        jlo, jhi = band_columns(i, m, window)
        xi = x[i]
        if jlo > 0:
            clear_lane_cells(cur, uint64(jlo - 1) * K, K)
        if i == 0:
            for k in range(K):
                cur[k] = cost(xi, yt[k])
            for j in range(uint64(1), uint64(jhi + 1)):
                b = j * K
                for k in range(K):
                    cur[b + k] = cur[b - K + k] + cost(xi, yt[b + k])
        else:
            j0 = jlo
            if j0 == 0:
                for k in range(K):
                    cur[k] = prev[k] + cost(xi, yt[k])
                j0 = 1
            symmetric2_lane_cells(cost, prev, cur, xi, yt, K, j0, jhi)
        prev, cur = cur, prev
    last = uint64(m - 1) * K
    for k in range(K):
        out[k] = prev[last + k]


# ---- paths ---------------------------------------------------------------------------------------
# symmetric2 DTW with the warping path, and the distance of vector series (docs/method.md §5 and §8).
#
# Row by row over the cost matrix, O(M) floats of memory. The step taken into each cell is
# written at fill time, one byte per cell (the step codes, dtw-python's tie rule), and
# the path is backtracked from those bytes instead of re-reading two float matrices. The same
# row fill, without the bytes, is the distance kernel of (N, d) series (Euclidean local cost);
# 1-D distances have the faster sweeps above.


@njit(nogil=True, cache=True)
def fill_steps_1d(x, y, window, metric, steps):
    """Accumulated cost at (N-1, M-1) of 1-D x and y; steps (N, M) uint8 gets each cell's step."""
    return with_scalar_cost(faster_metric(metric, x, y), _fill_rows, (x, y, window, steps, True))


@njit(nogil=True, cache=True)
def fill_steps_nd(x, y, window, steps):
    """fill_steps_1d for (N, d) and (M, d) series, Euclidean local cost."""
    return _fill_rows(euclidean_distance, (x, y, window, steps, True))


@njit(nogil=True, cache=True)
def dtw_distance_nd_kernel(x, y, window):
    """symmetric2 DTW distance between (N, d) and (M, d) float64 arrays, Euclidean cost."""
    return _fill_rows(euclidean_distance, (x, y, window, np.empty((0, 0), dtype=np.uint8), False))


@njit(inline="always")
def _fill_rows(cost, args):
    """Accumulated cost at (N-1, M-1); with keep_steps each cell's step goes to steps[i, j]."""
    x, y, window, steps, keep_steps = args
    n = x.shape[0]
    m = y.shape[0]
    prev = np.full(m, np.inf)
    cur = np.full(m, np.inf)
    costs = np.empty(m)
    for i in range(n):
        jlo, jhi = band_columns(i, m, window)
        xi = x[i]
        for j in range(jlo, jhi + 1):
            costs[j] = cost(xi, y[j])
        _fill_row(prev, cur, costs, i, jlo, jhi, steps, keep_steps)
        prev, cur = cur, prev
    return prev[m - 1]


@njit(nogil=True, cache=True)
def _fill_row(prev, cur, costs, i, jlo, jhi, steps, keep_steps):
    """Row i over the band's columns jlo..jhi from the previous row and the local costs."""
    if jlo > 0:
        cur[jlo - 1] = np.inf
    if i == 0:
        acc = costs[0]
        cur[0] = acc
        for j in range(1, jhi + 1):
            acc = acc + costs[j]
            cur[j] = acc
            if keep_steps:
                steps[0, j] = STEP_HORIZONTAL
        return
    j = jlo
    if j == 0:
        cur[0] = prev[0] + costs[0]
        if keep_steps:
            steps[i, 0] = STEP_VERTICAL
        j = 1
    left = cur[j - 1]
    while j <= jhi:
        best, step = symmetric2_step(prev[j - 1], left, prev[j], costs[j])
        cur[j] = best
        if keep_steps:
            steps[i, j] = step
        left = best
        j += 1


@njit(nogil=True, cache=True)
def backtrack_steps(steps, n, m):
    """Warping path (P, 2) int64 from (0, 0) to (n-1, m-1), read from the step bytes (N, M)."""
    return walk_back(_step_of_cell, steps, n, m)


@njit(inline="always")
def _step_of_cell(steps, n, i, j):
    return steps[i, j]


@njit(inline="always")
def walk_back(step_at, steps, n, m):
    """The path (P, 2) int64 from (0, 0) to (n-1, m-1) that the step codes step_at(steps, n, i, j)
    lead back along from the end cell (any layout of the codes)."""
    buf = np.empty((n + m, 2), dtype=np.int64)
    i = n - 1
    j = m - 1
    p = 0
    buf[0, 0] = i
    buf[0, 1] = j
    while i > 0 or j > 0:
        step = step_at(steps, n, i, j)
        if step != STEP_HORIZONTAL:
            i -= 1
        if step != STEP_VERTICAL:
            j -= 1
        p += 1
        buf[p, 0] = i
        buf[p, 1] = j
    return buf[p::-1].copy()


# ---- the validating Python functions -------------------------------------------------------------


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
