"""K DTW matrices of equal shape filled side by side ("lanes"), innermost loop over the lanes.

Layout shared by ``dtw_distance.dtw_lanes_kernel`` and DBA's passes: the K series are
transposed and flattened (sample j of lane k at j*K + k); a DP row is a flat (m*K,) array with
cell (i, j) of lane k at j*K + k. Offsets are unsigned (``uint64``) so numba adds no
negative-index fix-ups and LLVM vectorises the loops over k.
"""

from __future__ import annotations

import numpy as np
from numba import njit, uint64

from mocap_studio.kernels.step_pattern import symmetric2_step

__all__ = ["clear_lane_cells", "symmetric2_lane_cells"]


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
