"""DTW barycenter averaging (Petitjean et al. 2011) and the DTW medoid (docs/method.md §5).

DTW is symmetric2 with the absolute (Euclidean) local cost, as in ``kernels.dtw``. Each DBA
iteration aligns every series to the current average (average = rows, series = columns of the
cost matrix, dtw-python's tie-breaking) and sets each average sample to the mean of the series
samples aligned to it. The total cost of an average is the sum of the DTW distances of the series
to it. Iteration stops when the total cost falls by less than ``tol`` relative (this includes a
rise), or after ``max_iter`` updates. The mean update does not minimise the symmetric2/abs cost,
so the cost is not guaranteed to fall: the best average seen is returned.

Because that abs-cost DBA often stalls in a worse average than the classic squared-cost DBA
(tslearn's ``dtw_barycenter_averaging``, Petitjean's original), ``refine=True`` (default, 1-D)
also runs tslearn's algorithm from the same start: squared local cost, symmetric1 steps, its
tie rule, the mean update, at most ``max_iter`` updates, stopping after the update whose mean
squared cost changed by less than ``tol`` or rose. Its final average, which is what tslearn
returns, is scored exactly under OUR cost, and so is every intermediate one whose bound (our
DP over the cells tslearn's alignment needs) is below the best so far -- on the 576 real
paper16 channels of session1 that loses nothing against scoring every one exactly. The best
average under our cost over both runs is returned (``iterations`` = updates of the run that
produced it). That makes "no worse than tslearn from the same start" hold by construction.

Speed: the 1-D kernels align all K series in one pass per iteration, innermost loop over the
series (vectorised; flat arrays with unsigned offsets so numba emits no negative-index fix-ups);
the path of every series is backtracked from a step code per cell chosen at fill time with
the same comparisons a backtrack over the accumulated costs would make; cells that cannot lie
on an optimal path (accumulated cost above a bound) are skipped; an update that leaves the
average unchanged ends the run. The results are those of the plain algorithm, bit for bit
(checked against the unoptimised kernels on all 576 real paper16 channels of session1). The
squared-cost pass bounds our cost of the same average in the same sweep, so the tslearn run
needs an exact pass of our DTW only for the few averages that may beat the best.
Multivariate (K, L, d) input uses the plain abs-cost DBA only.

Where the pieces are: ``dba_kernel`` (the iterations), ``dba_passes`` (the batched, pruned
alignments), ``dba_update`` (mean update and bounds), ``medoid`` (the start); this module holds
the validating Python functions.
"""

from __future__ import annotations

import numpy as np

from mocap_studio.kernels.band import window_code
from mocap_studio.kernels.dba_kernel import dba_batch_kernel, dba_channel_kernel, dba_nd_kernel
from mocap_studio.kernels.medoid import medoid_index_1d_kernel, medoid_index_nd_kernel
from mocap_studio.kernels.parallel import parallel_map

__all__ = ["medoid_index", "dba", "dba_many"]


def _as_stack(series, name="series"):
    arr = np.ascontiguousarray(series, dtype=np.float64)
    if arr.ndim not in (2, 3):
        raise ValueError(f"{name} must be (K, L) or (K, L, d); got shape {arr.shape}")
    if arr.shape[0] < 1 or arr.shape[1] < 1:
        raise ValueError(f"{name} is empty: shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite values")
    if arr.ndim == 3 and arr.shape[2] == 1:
        arr = np.ascontiguousarray(arr[:, :, 0])
    return arr


def _stop_rule(max_iter, tol) -> tuple[int, float]:
    max_iter = int(max_iter)
    if max_iter < 0:
        raise ValueError("max_iter must be >= 0")
    return max_iter, float(tol)


def medoid_index(series, *, window=None) -> int:
    """Index of the series with the smallest sum of DTW distances to the others.

    series: (K, L) float array (or (K, L, d)); ties go to the lowest index.
    """
    arr = _as_stack(series)
    w = window_code(window, arr.shape[1], arr.shape[1])
    if arr.ndim == 2:
        return int(medoid_index_1d_kernel(arr, w))
    return int(medoid_index_nd_kernel(arr, w))


def dba(series, initial, *, max_iter=50, tol=1e-5, window=None, refine=True, return_history=False):
    """DTW barycenter averaging from ``initial``.

    Returns (average, final total cost, iterations): the best average seen (never one whose
    total cost is worse than an earlier one), its total cost (sum of symmetric2/abs DTW
    distances of the series to it) and the number of average updates made. With
    ``return_history=True`` a fourth item holds the total cost of every average evaluated.
    """
    arr = _as_stack(series)
    init = np.ascontiguousarray(initial, dtype=np.float64)
    if arr.ndim == 2:
        if init.ndim == 2 and init.shape[1] == 1:
            init = np.ascontiguousarray(init[:, 0])
        if init.ndim != 1:
            raise ValueError(f"initial must be 1-D for 1-D series; got shape {init.shape}")
    else:
        if init.ndim != 2 or init.shape[1] != arr.shape[2]:
            raise ValueError(f"initial must be (L, {arr.shape[2]}); got shape {init.shape}")
    if init.shape[0] < 1 or not np.all(np.isfinite(init)):
        raise ValueError("initial must be non-empty and finite")
    max_iter, tol = _stop_rule(max_iter, tol)
    w = window_code(window, init.shape[0], arr.shape[1])
    history = np.empty(max_iter + 1)
    if arr.ndim == 2:
        best, cost, it, n_eval = dba_batch_kernel(arr, init, max_iter, tol, w, history, bool(refine))
    else:
        best, cost, it, n_eval = dba_nd_kernel(arr, init, max_iter, tol, w, history)
    if return_history:
        return best, float(cost), int(it), history[:n_eval].copy()
    return best, float(cost), int(it)


def dba_many(
    stack, initial_indices=None, *, max_iter=50, tol=1e-5, window=None, n_jobs=None, refine=True, return_init=False
):
    """DBA for many channels: stack (C, K, L) -> (averages (C, L), costs (C,), iterations (C,)).

    Channels run in parallel on the shared pool of threads over the nogil kernels (``n_jobs=1``:
    serial; default all cores). The start of channel c is series ``initial_indices[c]``, or the
    channel's medoid when ``initial_indices`` is None (or the entry is negative). With
    ``return_init=True`` a fourth array gives the start index used per channel.
    """
    arr = np.ascontiguousarray(stack, dtype=np.float64)
    if arr.ndim != 3:
        raise ValueError(f"stack must be (C, K, L); got shape {arr.shape}")
    c, k, length = arr.shape
    if k < 1 or length < 1:
        raise ValueError(f"stack is empty: shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("stack contains NaN or infinite values")
    if initial_indices is None:
        init_idx = np.full(c, -1, dtype=np.int64)
    else:
        init_idx = np.asarray(initial_indices, dtype=np.int64).reshape(-1)
        if init_idx.shape[0] != c:
            raise ValueError(f"initial_indices must have {c} entries; got {init_idx.shape[0]}")
        if np.any(init_idx >= k):
            raise ValueError(f"initial_indices must be < K = {k}")
    max_iter, tol = _stop_rule(max_iter, tol)
    w = window_code(window, length, length)
    averages = np.empty((c, length))
    costs = np.empty(c)
    iters = np.empty(c, dtype=np.int64)
    used = np.empty(c, dtype=np.int64)

    def run(ch):
        history = np.empty(max_iter + 1)
        cost, it, idx = dba_channel_kernel(
            arr[ch], int(init_idx[ch]), max_iter, tol, w, averages[ch], history, bool(refine)
        )
        costs[ch] = cost
        iters[ch] = it
        used[ch] = idx

    parallel_map(run, range(c), n_jobs)
    if return_init:
        return averages, costs, iters, used
    return averages, costs, iters
