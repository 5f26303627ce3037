"""DTW barycenter averaging (Petitjean et al. 2011) and the DTW medoid (SPEC §5).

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
squared cost changed by less than ``tol`` or rose. Every average it produces -- its final one
included, which is what tslearn returns -- is scored under OUR cost, and the best average under
our cost over both runs is returned (``iterations`` = updates of the run that produced it).
That makes "no worse than tslearn from the same start" hold by construction, not by luck.

Speed: the 1-D kernels align all K series in one pass per iteration, innermost loop over the
series (vectorised; flat arrays with unsigned offsets so numba emits no negative-index fix-ups);
the path of every series is backtracked from one step byte per cell chosen at fill time with
the same comparisons a backtrack over the accumulated costs would make, so the results are
those of the plain algorithm, bit for bit. The squared-cost pass computes our cost of the same
average in the same sweep, so scoring the tslearn run costs almost nothing.
Multivariate (K, L, d) input uses the plain abs-cost DBA only.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, uint64

from mocap_studio.kernels.dtw import (
    STEP_HORIZONTAL,
    STEP_VERTICAL,
    backtrack_steps,
    dtw_distance_1d_kernel,
    dtw_distance_nd_kernel,
    fill_steps_nd,
)
from mocap_studio.kernels.parallel import parallel_map

__all__ = ["medoid_index", "dba", "dba_many"]


# --------------------------------------------------------------------------------------------
# medoid
# --------------------------------------------------------------------------------------------


@njit(nogil=True, cache=True)
def _argmin_row_sums(dist):
    k = dist.shape[0]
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


@njit(nogil=True, cache=True)
def medoid_index_1d_kernel(series, window):
    """K(K-1)/2 distances d(series[a], series[b]), a < b, each computed once."""
    k = series.shape[0]
    dist = np.zeros((k, k))
    for a in range(k):
        for b in range(a + 1, k):
            d = dtw_distance_1d_kernel(series[a], series[b], window, 0)
            dist[a, b] = d
            dist[b, a] = d
    return _argmin_row_sums(dist)


@njit(nogil=True, cache=True)
def medoid_index_nd_kernel(series, window):
    k = series.shape[0]
    dist = np.zeros((k, k))
    for a in range(k):
        for b in range(a + 1, k):
            d = dtw_distance_nd_kernel(series[a], series[b], window)
            dist[a, b] = d
            dist[b, a] = d
    return _argmin_row_sums(dist)


# --------------------------------------------------------------------------------------------
# batched 1-D passes: the average (n,) against K series at once.
# xt is the series transposed and flattened: sample j of series k at xt[j*K + k]; rows are
# flat (m*K,) work arrays; steps is flat (n*m*K,), cell (i, j) of series k at (i*m + j)*K + k.
# Steps are int64, not bytes: LLVM vectorises the selects and the 8-byte store, while the
# narrowing store to uint8 made the sweep twice as slow (measured) -- memory is not the limit.
# --------------------------------------------------------------------------------------------


@njit(nogil=True, cache=True, inline="always")
def _band_lims(i, m, window):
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
def _abs_pass(avg, xt, m, kk, window, prev, cur, steps, keep_steps, per):
    """symmetric2/abs DTW of avg against every series: per[k] = distance; with keep_steps the
    step of every cell (dtw-python's tie rule: diagonal, (i, j-1), (i-1, j)) goes to steps.
    Returns the total."""
    n = avg.shape[0]
    K = uint64(kk)
    M = uint64(m)
    if window >= 0:
        prev[:] = np.inf
        cur[:] = np.inf
    for i in range(n):
        jlo, jhi = _band_lims(i, m, window)
        ai = avg[i]
        row = uint64(i) * M * K
        if jlo > 0:
            b = uint64(jlo - 1) * K
            for k in range(K):
                cur[b + k] = np.inf
        if i == 0:
            for k in range(K):
                cur[k] = abs(ai - xt[k])
            for j in range(uint64(1), uint64(jhi + 1)):
                b = j * K
                a = b - K
                for k in range(K):
                    cur[b + k] = cur[a + k] + abs(ai - xt[b + k])
                if keep_steps:
                    for k in range(K):
                        steps[row + b + k] = STEP_HORIZONTAL
            prev, cur = cur, prev
            continue
        j0 = jlo
        if j0 == 0:
            for k in range(K):
                cur[k] = prev[k] + abs(ai - xt[k])
            if keep_steps:
                for k in range(K):
                    steps[row + k] = STEP_VERTICAL
            j0 = 1
        if keep_steps:
            for j in range(uint64(j0), uint64(jhi + 1)):
                b = j * K
                a = b - K
                for k in range(K):
                    c = abs(ai - xt[b + k])
                    best = prev[a + k] + 2.0 * c
                    t = cur[a + k] + c
                    s = 1 if t < best else 0
                    best = t if t < best else best
                    t = prev[b + k] + c
                    s = 2 if t < best else s
                    best = t if t < best else best
                    cur[b + k] = best
                    steps[row + b + k] = s
        else:
            for j in range(uint64(j0), uint64(jhi + 1)):
                b = j * K
                a = b - K
                for k in range(K):
                    c = abs(ai - xt[b + k])
                    best = prev[a + k] + 2.0 * c
                    t = cur[a + k] + c
                    best = t if t < best else best
                    t = prev[b + k] + c
                    best = t if t < best else best
                    cur[b + k] = best
        prev, cur = cur, prev
    total = 0.0
    last = uint64(m - 1) * K
    for k in range(kk):
        per[k] = prev[last + uint64(k)]
        total += per[k]
    return total


@njit(nogil=True, cache=True)
def _squared_pass(avg, xt, m, kk, window, sq_prev, sq_cur, ab_prev, ab_cur, steps, per_sq, per_abs):
    """tslearn's alignment -- squared cost, symmetric1, tie rule diagonal, (i-1, j), (i, j-1) --
    with its steps, and in the same sweep our symmetric2/abs distances of the same average.
    Fills per_sq (accumulated squared costs) and per_abs; returns our total."""
    n = avg.shape[0]
    K = uint64(kk)
    M = uint64(m)
    if window >= 0:
        sq_prev[:] = np.inf
        sq_cur[:] = np.inf
        ab_prev[:] = np.inf
        ab_cur[:] = np.inf
    for i in range(n):
        jlo, jhi = _band_lims(i, m, window)
        ai = avg[i]
        row = uint64(i) * M * K
        if jlo > 0:
            b = uint64(jlo - 1) * K
            for k in range(K):
                sq_cur[b + k] = np.inf
                ab_cur[b + k] = np.inf
        if i == 0:
            for k in range(K):
                d = ai - xt[k]
                sq_cur[k] = d * d
                ab_cur[k] = abs(d)
            for j in range(uint64(1), uint64(jhi + 1)):
                b = j * K
                a = b - K
                for k in range(K):
                    d = ai - xt[b + k]
                    sq_cur[b + k] = sq_cur[a + k] + d * d
                    ab_cur[b + k] = ab_cur[a + k] + abs(d)
                    steps[row + b + k] = STEP_HORIZONTAL
            sq_prev, sq_cur = sq_cur, sq_prev
            ab_prev, ab_cur = ab_cur, ab_prev
            continue
        j0 = jlo
        if j0 == 0:
            for k in range(K):
                d = ai - xt[k]
                sq_cur[k] = sq_prev[k] + d * d
                ab_cur[k] = ab_prev[k] + abs(d)
                steps[row + k] = STEP_VERTICAL
            j0 = 1
        for j in range(uint64(j0), uint64(jhi + 1)):
            b = j * K
            a = b - K
            for k in range(K):
                d = ai - xt[b + k]
                best = sq_prev[a + k]
                t = sq_prev[b + k]
                s = 2 if t < best else 0
                best = t if t < best else best
                t = sq_cur[a + k]
                s = 1 if t < best else s
                best = t if t < best else best
                sq_cur[b + k] = best + d * d
                steps[row + b + k] = s
                c = abs(d)
                best = ab_prev[a + k] + 2.0 * c
                t = ab_cur[a + k] + c
                best = t if t < best else best
                t = ab_prev[b + k] + c
                best = t if t < best else best
                ab_cur[b + k] = best
        sq_prev, sq_cur = sq_cur, sq_prev
        ab_prev, ab_cur = ab_cur, ab_prev
    total = 0.0
    last = uint64(m - 1) * K
    for k in range(kk):
        per_sq[k] = sq_prev[last + uint64(k)]
        per_abs[k] = ab_prev[last + uint64(k)]
        total += per_abs[k]
    return total


@njit(nogil=True, cache=True)
def _mean_update(steps, xt, n, m, kk, sums, counts, avg):
    """Walk every series' path back from (n-1, m-1) along its step bytes, summing the samples
    aligned to each average index (series by series, each path from its end, as a backtrack
    over the cost matrix would), then avg = sums / counts."""
    K = uint64(kk)
    M = uint64(m)
    sums[:] = 0.0
    counts[:] = 0.0
    for k in range(K):
        i = n - 1
        j = m - 1
        sums[i] += xt[uint64(j) * K + k]
        counts[i] += 1.0
        while i > 0 or j > 0:
            s = steps[(uint64(i) * M + uint64(j)) * K + k]
            if s != STEP_HORIZONTAL:
                i -= 1
            if s != STEP_VERTICAL:
                j -= 1
            sums[i] += xt[uint64(j) * K + k]
            counts[i] += 1.0
    for i in range(n):
        avg[i] = sums[i] / counts[i]


@njit(nogil=True, cache=True)
def dba_batch_kernel(series, initial, max_iter, tol, window, history, refine):
    """1-D DBA with every series aligned in one batched pass per iteration.

    Phase 1 (SPEC §5): symmetric2/abs alignments, mean update, stop when the total cost falls
    by less than tol relative, best average kept. Phase 2 (refine): tslearn's DBA from the
    same start (see the module docstring), each average it makes scored under our cost.
    Returns (best, best_cost, updates of the phase that produced best, n_evals of phase 1)."""
    kk = series.shape[0]
    m = series.shape[1]
    n = initial.shape[0]
    xt = np.ascontiguousarray(series.T).reshape(m * kk)
    steps = np.empty(n * m * kk, dtype=np.int64)
    rows = np.empty((4, m * kk))
    per = np.empty(kk)
    per_sq = np.empty(kk)
    sums = np.empty(n)
    counts = np.empty(n)
    avg = initial.copy()
    best = initial.copy()
    best_cost = np.inf
    prev_cost = np.inf
    it = 0
    n_eval = 0
    while True:
        last = it >= max_iter
        cost = _abs_pass(avg, xt, m, kk, window, rows[0], rows[1], steps, not last, per)
        history[n_eval] = cost
        n_eval += 1
        if cost < best_cost:
            best_cost = cost
            best[:] = avg
        if last:
            break
        if prev_cost < np.inf and (prev_cost - cost) <= tol * prev_cost:
            break
        prev_cost = cost
        _mean_update(steps, xt, n, m, kk, sums, counts, avg)
        it += 1
    best_it = it
    if refine and max_iter > 0:
        avg[:] = initial
        mean_sq_prev = np.inf
        for it2 in range(max_iter):
            cost = _squared_pass(avg, xt, m, kk, window, rows[0], rows[1], rows[2], rows[3],
                                 steps, per_sq, per)
            # avg is the average of update it2 (it2 = 0: the start, scored in phase 1)
            if it2 > 0 and cost < best_cost:
                best_cost = cost
                best[:] = avg
                best_it = it2
            mean_sq = 0.0
            for k in range(kk):
                r = math.sqrt(per_sq[k])  # tslearn squares the distance it returns
                mean_sq += r * r
            mean_sq /= kk
            _mean_update(steps, xt, n, m, kk, sums, counts, avg)
            if abs(mean_sq_prev - mean_sq) < tol or mean_sq_prev < mean_sq:
                break
            mean_sq_prev = mean_sq
        cost = _abs_pass(avg, xt, m, kk, window, rows[0], rows[1], steps, False, per)
        if cost < best_cost:
            best_cost = cost
            best[:] = avg
            best_it = it2 + 1
    return best, best_cost, best_it, n_eval


@njit(nogil=True, cache=True)
def dba_nd_kernel(series, initial, max_iter, tol, window, history):
    """Multivariate DBA: series (K, L, d), initial (L, d)."""
    k = series.shape[0]
    m = series.shape[1]
    n = initial.shape[0]
    d = initial.shape[1]
    avg = initial.copy()
    best = initial.copy()
    best_cost = np.inf
    prev_cost = np.inf
    steps = np.empty((n, m), dtype=np.uint8)
    sums = np.empty((n, d))
    counts = np.empty(n)
    it = 0
    n_eval = 0
    while True:
        sums[:, :] = 0.0
        counts[:] = 0.0
        cost = 0.0
        if it >= max_iter:
            for s in range(k):
                cost += dtw_distance_nd_kernel(avg, series[s], window)
        else:
            for s in range(k):
                cost += fill_steps_nd(avg, series[s], window, steps)
                path = backtrack_steps(steps, n, m)
                for p in range(path.shape[0] - 1, -1, -1):
                    i = path[p, 0]
                    j = path[p, 1]
                    for c in range(d):
                        sums[i, c] += series[s, j, c]
                    counts[i] += 1.0
        history[n_eval] = cost
        n_eval += 1
        if cost < best_cost:
            best_cost = cost
            best[:, :] = avg
        if it >= max_iter:
            break
        if prev_cost < np.inf and (prev_cost - cost) <= tol * prev_cost:
            break
        prev_cost = cost
        for i in range(n):
            for c in range(d):
                avg[i, c] = sums[i, c] / counts[i]
        it += 1
    return best, best_cost, it, n_eval


@njit(nogil=True, cache=True)
def dba_channel_kernel(series, init_index, max_iter, tol, window, out_avg, history, refine):
    """One channel of dba_many: medoid start when init_index < 0. Writes out_avg; returns
    (cost, iterations, medoid_or_init_index)."""
    if init_index < 0:
        init_index = medoid_index_1d_kernel(series, window)
    best, cost, it, n_eval = dba_batch_kernel(
        series, series[init_index].copy(), max_iter, tol, window, history, refine
    )
    out_avg[:] = best
    return cost, it, init_index


# --------------------------------------------------------------------------------------------
# Python wrappers
# --------------------------------------------------------------------------------------------


def _window_code(window, length):
    if window is None:
        return -1
    w = int(window)
    if w < 0:
        raise ValueError(f"window must be >= 0 or None; got {window}")
    return w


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


def medoid_index(series, *, window=None) -> int:
    """Index of the series with the smallest sum of DTW distances to the others.

    series: (K, L) float array (or (K, L, d)); ties go to the lowest index.
    """
    arr = _as_stack(series)
    w = _window_code(window, arr.shape[1])
    if arr.ndim == 2:
        return int(medoid_index_1d_kernel(arr, w))
    return int(medoid_index_nd_kernel(arr, w))


def dba(series, initial, *, max_iter=50, tol=1e-5, window=None, refine=True,
        return_history=False):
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
    max_iter = int(max_iter)
    if max_iter < 0:
        raise ValueError("max_iter must be >= 0")
    tol = float(tol)
    w = _window_code(window, arr.shape[1])
    if w >= 0 and abs(init.shape[0] - arr.shape[1]) > w:
        raise ValueError(
            f"Sakoe-Chiba window {w} is too narrow for lengths {init.shape[0]} and {arr.shape[1]}"
        )
    history = np.empty(max_iter + 1)
    if arr.ndim == 2:
        best, cost, it, n_eval = dba_batch_kernel(arr, init, max_iter, tol, w, history,
                                                  bool(refine))
    else:
        best, cost, it, n_eval = dba_nd_kernel(arr, init, max_iter, tol, w, history)
    if return_history:
        return best, float(cost), int(it), history[:n_eval].copy()
    return best, float(cost), int(it)


def dba_many(stack, initial_indices=None, *, max_iter=50, tol=1e-5, window=None, n_jobs=None,
             refine=True, return_init=False):
    """DBA for many channels: stack (C, K, L) -> (averages (C, L), costs (C,), iterations (C,)).

    Channels run in parallel on the shared pool of threads over the nogil kernels (``n_jobs=1``:
    serial; default all cores). The start of channel c is series ``initial_indices[c]``, or the channel's medoid
    when ``initial_indices`` is None (or the entry is negative). With ``return_init=True`` a
    fourth array gives the start index used per channel.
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
    max_iter = int(max_iter)
    if max_iter < 0:
        raise ValueError("max_iter must be >= 0")
    tol = float(tol)
    w = _window_code(window, length)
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
