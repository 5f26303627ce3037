"""symmetric2 DTW with the warping path, and the distance of vector series (docs/method.md §5 and §8).

Row by row over the cost matrix, O(M) floats of memory. The step taken into each cell is
written at fill time, one byte per cell (``step_pattern``'s codes, dtw-python's tie rule), and
the path is backtracked from those bytes instead of re-reading two float matrices. The same
row fill, without the bytes, is the distance kernel of (N, d) series (Euclidean local cost);
1-D distances have the faster sweeps of ``dtw_distance``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mocap_studio.kernels.band import band_columns
from mocap_studio.kernels.local_cost import euclidean_distance, faster_metric, with_scalar_cost
from mocap_studio.kernels.step_pattern import STEP_HORIZONTAL, STEP_VERTICAL, symmetric2_step

__all__ = [
    "backtrack_steps",
    "dtw_distance_nd_kernel",
    "fill_steps_1d",
    "fill_steps_nd",
    "walk_back",
]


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
