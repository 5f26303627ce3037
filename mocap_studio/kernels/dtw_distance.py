"""symmetric2 DTW distances of 1-D series, without the path (docs/method.md §5 and §8).

Two sweeps of the same recursion (``step_pattern.symmetric2_step``), for two uses:
- one pair: an anti-diagonal sweep. The cells of one anti-diagonal are independent, so the
  inner loop carries no dependency and vectorises; O(N) memory.
- one series against K of equal length (a template against its recordings): the "lanes" of
  ``kernels.lanes``, row by row, innermost loop over the K series.
Both give the distance ``dtw_path`` gives, bit for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit, uint64

from mocap_studio.kernels.band import band_columns, band_rows_on_diagonal
from mocap_studio.kernels.lanes import clear_lane_cells, symmetric2_lane_cells
from mocap_studio.kernels.local_cost import faster_metric, with_scalar_cost
from mocap_studio.kernels.step_pattern import symmetric2_step

__all__ = ["dtw_distance_1d_kernel", "dtw_lanes_kernel"]


@njit(nogil=True, cache=True)
def dtw_distance_1d_kernel(x, y, window, metric):
    """symmetric2 DTW distance between 1-D float64 arrays (window < 0: no band; metric: a
    ``local_cost`` code)."""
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
