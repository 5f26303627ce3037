"""The DTW medoid of a group (docs/method.md §5): the series with the smallest sum of symmetric2/abs DTW
distances to the others, ties to the lowest index. DBA starts from it."""

from __future__ import annotations

import numpy as np
from numba import njit

from mocap_studio.kernels.dtw_distance import dtw_distance_1d_kernel
from mocap_studio.kernels.dtw_path import dtw_distance_nd_kernel
from mocap_studio.kernels.local_cost import METRIC_ABS

__all__ = ["medoid_index_1d_kernel", "medoid_index_nd_kernel"]


@njit(nogil=True, cache=True)
def medoid_index_1d_kernel(series, window):
    """series (K, L)."""
    return _medoid(_abs_distance_1d, series, window)


@njit(nogil=True, cache=True)
def medoid_index_nd_kernel(series, window):
    """series (K, L, d), Euclidean local cost."""
    return _medoid(dtw_distance_nd_kernel, series, window)


@njit(inline="always")
def _abs_distance_1d(x, y, window):
    return dtw_distance_1d_kernel(x, y, window, METRIC_ABS)


@njit(inline="always")
def _medoid(distance, series, window):
    """K(K-1)/2 distances d(series[a], series[b]), a < b, each computed once; the first index
    with the smallest row sum."""
    k = series.shape[0]
    dist = np.zeros((k, k))
    for a in range(k):
        for b in range(a + 1, k):
            d = distance(series[a], series[b], window)
            dist[a, b] = d
            dist[b, a] = d
    best = 0
    best_sum = np.inf
    for a in range(k):
        s = 0.0
        for b in range(k):
            s += dist[a, b]
        if s < best_sum:
            best_sum = s
            best = a
    return best
