"""NA -- nonlinear averaging by DTW barycenter averaging (docs/method.md §5).

Per channel: start from the group's medoid (smallest sum of symmetric2/abs DTW distances to the
other recordings), then DBA (Petitjean et al. 2011) until the total cost falls by less than
``tol`` relative or ``max_iter`` updates. The average has the recordings' length L. The best
average seen is kept (the mean update does not guarantee a falling cost).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mocap_studio.kernels.dba import dba, dba_many, medoid_index

__all__ = ["NaResult", "na_average", "na_average_many"]


@dataclass
class NaResult:
    average: np.ndarray  # (L,) template channel
    cost: float  # total symmetric2 DTW distance of the recordings to the average
    iterations: int  # DBA updates made
    medoid: int  # index of the recording used as the initial average


def na_average(series, *, max_iter=50, tol=1e-5, window=None) -> NaResult:
    """DBA template of one channel; series (K, L) of resampled, preprocessed recordings."""
    arr = np.ascontiguousarray(series, dtype=np.float64)
    if arr.ndim != 2:
        raise ValueError(f"series must be (K, L); got shape {arr.shape}")
    m = medoid_index(arr, window=window)
    avg, cost, it = dba(arr, arr[m], max_iter=max_iter, tol=tol, window=window)
    return NaResult(average=avg, cost=cost, iterations=it, medoid=m)


def na_average_many(stack, *, max_iter=50, tol=1e-5, window=None, n_jobs=None) -> list[NaResult]:
    """DBA templates of many channels, stack (C, K, L), run on all cores."""
    arr = np.ascontiguousarray(stack, dtype=np.float64)
    if arr.ndim != 3:
        raise ValueError(f"stack must be (C, K, L); got shape {arr.shape}")
    avgs, costs, iters, used = dba_many(
        arr, None, max_iter=max_iter, tol=tol, window=window, n_jobs=n_jobs, return_init=True
    )
    return [
        NaResult(average=avgs[c].copy(), cost=float(costs[c]), iterations=int(iters[c]), medoid=int(used[c]))
        for c in range(arr.shape[0])
    ]
