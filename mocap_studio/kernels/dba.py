"""DTW barycenter averaging (Petitjean et al. 2011) and the DTW medoid (SPEC §5).

DTW is symmetric2 with the absolute (Euclidean) local cost, as in ``kernels.dtw``. Each DBA
iteration aligns every series to the current average (average = rows, series = columns of the
cost matrix, dtw-python's tie-breaking) and sets each average sample to the mean of the series
samples aligned to it. The total cost of an average is the sum of the DTW distances of the series
to it. Iteration stops when the total cost falls by less than ``tol`` relative (this includes a
rise), or after ``max_iter`` updates. The mean update does not minimise the symmetric2/abs cost,
so the cost is not guaranteed to fall: the best average seen is returned.

Because that abs-cost DBA often stalls in a worse average than the classic squared-cost DBA
(tslearn's, Petitjean's original), ``refine=True`` (default, 1-D) also runs the squared-cost,
symmetric1 DBA from the same start with the same iteration cap (stop: mean squared cost
changes by less than tol, tslearn's rule) and scores its iterates under OUR cost; the best
average under our cost over both runs is returned (``iterations`` = updates of the run that
produced it). The 1-D kernels align all K series in one batched pass (innermost loop over
the series). Multivariate (K, L, d) input uses the plain abs-cost DBA only.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import njit

from mocap_studio.kernels.dtw import (
    _back_step,
    dtw_distance_1d_kernel,
    dtw_distance_nd_kernel,
    fill_cost_matrix_1d,
    fill_cost_matrix_nd,
)

__all__ = ["medoid_index", "dba", "dba_many"]


# --------------------------------------------------------------------------------------------
# numba kernels
# --------------------------------------------------------------------------------------------


@njit(nogil=True, cache=True)
def medoid_index_1d_kernel(series, window):
    k = series.shape[0]
    dist = np.zeros((k, k))
    for a in range(k):
        for b in range(a + 1, k):
            d = dtw_distance_1d_kernel(series[a], series[b], window, 0)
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


@njit(nogil=True, cache=True)
def medoid_index_nd_kernel(series, window):
    k = series.shape[0]
    dist = np.zeros((k, k))
    for a in range(k):
        for b in range(a + 1, k):
            d = dtw_distance_nd_kernel(series[a], series[b], window)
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


@njit(nogil=True, cache=True)
def _align_accumulate_1d(avg, s, window, g, lc, sums, counts):
    dist = fill_cost_matrix_1d(avg, s, window, 0, g, lc)
    i = avg.shape[0] - 1
    j = s.shape[0] - 1
    sums[i] += s[j]
    counts[i] += 1.0
    while i > 0 or j > 0:
        i, j = _back_step(g, lc, i, j)
        sums[i] += s[j]
        counts[i] += 1.0
    return dist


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
def _fill_batch(avg, xt, window, squared, g):
    """Accumulated costs of avg (n,) against all K series at once: xt (m, K), g (n, m, K).
    squared=False: symmetric2 with |a - x| (the DTW of kernels.dtw, identical arithmetic);
    squared=True: symmetric1 with (a - x)^2 (tslearn's DBA). The innermost loop runs over
    the K series, which the compiler vectorises."""
    n = avg.shape[0]
    m = xt.shape[0]
    kk = xt.shape[1]
    for i in range(n):
        jlo, jhi = _band_lims(i, m, window)
        ai = avg[i]
        for j in range(0, jlo):
            for k in range(kk):
                g[i, j, k] = np.inf
        for j in range(jhi + 1, m):
            for k in range(kk):
                g[i, j, k] = np.inf
        j0 = jlo
        if i == 0:
            for k in range(kk):
                d = ai - xt[0, k]
                g[0, 0, k] = d * d if squared else abs(d)
            for j in range(1, jhi + 1):
                for k in range(kk):
                    d = ai - xt[j, k]
                    c = d * d if squared else abs(d)
                    g[0, j, k] = g[0, j - 1, k] + c
            continue
        if j0 == 0:
            for k in range(kk):
                d = ai - xt[0, k]
                c = d * d if squared else abs(d)
                g[i, 0, k] = g[i - 1, 0, k] + c
            j0 = 1
        if squared:
            for j in range(j0, jhi + 1):
                for k in range(kk):
                    d = ai - xt[j, k]
                    c = d * d
                    v = g[i - 1, j - 1, k]
                    t = g[i - 1, j, k]
                    v = t if t < v else v
                    t = g[i, j - 1, k]
                    v = t if t < v else v
                    g[i, j, k] = v + c
        else:
            for j in range(j0, jhi + 1):
                for k in range(kk):
                    c = abs(ai - xt[j, k])
                    v = g[i - 1, j - 1, k] + 2.0 * c
                    t = g[i - 1, j, k] + c
                    v = t if t < v else v
                    t = g[i, j - 1, k] + c
                    v = t if t < v else v
                    g[i, j, k] = v


@njit(nogil=True, cache=True)
def _backtrack_accumulate(avg, xt, g, k, squared, sums, counts):
    """Walk series k's path back from (n-1, m-1), adding aligned samples to sums/counts.
    Ties: symmetric2/abs as dtw-python (diagonal, (i, j-1), (i-1, j)); symmetric1/squared
    diagonal, (i-1, j), (i, j-1)."""
    n = avg.shape[0]
    m = xt.shape[0]
    i = n - 1
    j = m - 1
    sums[i] += xt[j, k]
    counts[i] += 1.0
    while i > 0 or j > 0:
        if i == 0:
            j -= 1
        elif j == 0:
            i -= 1
        elif squared:
            best = g[i - 1, j - 1, k]
            bi = i - 1
            bj = j - 1
            if g[i - 1, j, k] < best:
                best = g[i - 1, j, k]
                bi = i - 1
                bj = j
            if g[i, j - 1, k] < best:
                bi = i
                bj = j - 1
            i = bi
            j = bj
        else:
            c = abs(avg[i] - xt[j, k])
            best = g[i - 1, j - 1, k] + 2.0 * c
            bi = i - 1
            bj = j - 1
            t = g[i, j - 1, k] + c
            if t < best:
                best = t
                bi = i
                bj = j - 1
            t = g[i - 1, j, k] + c
            if t < best:
                bi = i - 1
                bj = j
            i = bi
            j = bj
        sums[i] += xt[j, k]
        counts[i] += 1.0


@njit(nogil=True, cache=True)
def _total_distance_batch(avg, xt, window, prev, cur):
    """Sum over the K series of the symmetric2/abs DTW distance to avg (two rows (m, K))."""
    n = avg.shape[0]
    m = xt.shape[0]
    kk = xt.shape[1]
    for i in range(n):
        jlo, jhi = _band_lims(i, m, window)
        ai = avg[i]
        if jlo > 0:
            for k in range(kk):
                cur[jlo - 1, k] = np.inf
        if i == 0:
            for k in range(kk):
                cur[0, k] = abs(ai - xt[0, k])
            for j in range(1, jhi + 1):
                for k in range(kk):
                    cur[j, k] = cur[j - 1, k] + abs(ai - xt[j, k])
        else:
            j0 = jlo
            if j0 == 0:
                for k in range(kk):
                    cur[0, k] = prev[0, k] + abs(ai - xt[0, k])
                j0 = 1
            for j in range(j0, jhi + 1):
                for k in range(kk):
                    c = abs(ai - xt[j, k])
                    v = prev[j - 1, k] + 2.0 * c
                    t = prev[j, k] + c
                    v = t if t < v else v
                    t = cur[j - 1, k] + c
                    v = t if t < v else v
                    cur[j, k] = v
        prev, cur = cur, prev
    total = 0.0
    for k in range(kk):
        total += prev[m - 1, k]
    return total


@njit(nogil=True, cache=True)
def _final_costs(g, m, out):
    n = g.shape[0]
    total = 0.0
    for k in range(g.shape[2]):
        out[k] = g[n - 1, m - 1, k]
        total += out[k]
    return total


@njit(nogil=True, cache=True)
def dba_batch_kernel(series, initial, max_iter, tol, window, history, refine):
    """1-D DBA with every series aligned in one batched pass per iteration.

    Phase 1 (SPEC §5): symmetric2/abs alignments, mean update, stop when the total cost
    falls by less than tol relative, best average kept. Phase 2 (refine): squared-cost
    symmetric1 alignments with the mean update from the same start (tslearn's DBA, whose
    stop rule -- mean squared cost changing by less than tol -- it shares), each iterate
    scored under our cost; the best average under our cost over both phases is returned.
    Returns (best, best_cost, updates of the phase that produced best, n_evals of phase 1)."""
    kk = series.shape[0]
    m = series.shape[1]
    n = initial.shape[0]
    xt = np.ascontiguousarray(series.T)
    g = np.empty((n, m, kk))
    prev_row = np.full((m, kk), np.inf)
    cur_row = np.full((m, kk), np.inf)
    per = np.empty(kk)
    sums = np.empty(n)
    counts = np.empty(n)
    avg = initial.copy()
    best = initial.copy()
    best_cost = np.inf
    prev_cost = np.inf
    it = 0
    n_eval = 0
    while True:
        if it >= max_iter:
            cost = _total_distance_batch(avg, xt, window, prev_row, cur_row)
        else:
            _fill_batch(avg, xt, window, False, g)
            cost = _final_costs(g, m, per)
        history[n_eval] = cost
        n_eval += 1
        if cost < best_cost:
            best_cost = cost
            best[:] = avg
        if it >= max_iter:
            break
        if prev_cost < np.inf and (prev_cost - cost) <= tol * prev_cost:
            break
        prev_cost = cost
        sums[:] = 0.0
        counts[:] = 0.0
        for k in range(kk):
            _backtrack_accumulate(avg, xt, g, k, False, sums, counts)
        for i in range(n):
            avg[i] = sums[i] / counts[i]
        it += 1
    best_it = it
    if refine:
        avg[:] = initial
        prev2 = np.inf
        it2 = 0
        while it2 < max_iter:
            _fill_batch(avg, xt, window, True, g)
            c2 = _final_costs(g, m, per)
            if prev2 < np.inf and abs(prev2 - c2) / kk < tol:
                break
            prev2 = c2
            sums[:] = 0.0
            counts[:] = 0.0
            for k in range(kk):
                _backtrack_accumulate(avg, xt, g, k, True, sums, counts)
            for i in range(n):
                avg[i] = sums[i] / counts[i]
            it2 += 1
            cost = _total_distance_batch(avg, xt, window, prev_row, cur_row)
            if cost < best_cost:
                best_cost = cost
                best[:] = avg
                best_it = it2
    return best, best_cost, best_it, n_eval


@njit(nogil=True, cache=True)
def dba_1d_kernel(series, initial, max_iter, tol, window, history):
    """DBA over series (K, L) from initial (L,). history gets the cost of every average
    evaluated (length >= max_iter + 1). Returns (best average, best cost, updates, n_evals)."""
    k = series.shape[0]
    m = series.shape[1]
    n = initial.shape[0]
    avg = initial.copy()
    best = initial.copy()
    best_cost = np.inf
    prev_cost = np.inf
    g = np.empty((n, m))
    lc = np.empty((n, m))
    sums = np.empty(n)
    counts = np.empty(n)
    it = 0
    n_eval = 0
    while True:
        sums[:] = 0.0
        counts[:] = 0.0
        cost = 0.0
        if it >= max_iter:
            # last evaluation: distances only
            for s in range(k):
                cost += dtw_distance_1d_kernel(avg, series[s], window, 0)
        else:
            for s in range(k):
                cost += _align_accumulate_1d(avg, series[s], window, g, lc, sums, counts)
        history[n_eval] = cost
        n_eval += 1
        if cost < best_cost:
            best_cost = cost
            best[:] = avg
        if it >= max_iter:
            break
        if prev_cost < np.inf and (prev_cost - cost) <= tol * prev_cost:
            break
        prev_cost = cost
        for i in range(n):
            avg[i] = sums[i] / counts[i]
        it += 1
    return best, best_cost, it, n_eval


@njit(nogil=True, cache=True)
def _align_accumulate_nd(avg, s, window, g, lc, sums, counts):
    dist = fill_cost_matrix_nd(avg, s, window, g, lc)
    d = avg.shape[1]
    i = avg.shape[0] - 1
    j = s.shape[0] - 1
    for c in range(d):
        sums[i, c] += s[j, c]
    counts[i] += 1.0
    while i > 0 or j > 0:
        i, j = _back_step(g, lc, i, j)
        for c in range(d):
            sums[i, c] += s[j, c]
        counts[i] += 1.0
    return dist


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
    g = np.empty((n, m))
    lc = np.empty((n, m))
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
                cost += _align_accumulate_nd(avg, series[s], window, g, lc, sums, counts)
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
def _align_accumulate_sq1_1d(avg, s, window, g, sums, counts):
    """Squared-cost, symmetric1 DTW alignment (the DBA of Petitjean 2011 / tslearn):
    g[i, j] = (a_i - s_j)^2 + min(g[i-1, j-1], g[i, j-1], g[i-1, j]). Accumulates the aligned
    samples into sums/counts and returns the accumulated squared cost."""
    n = avg.shape[0]
    m = s.shape[0]
    for i in range(n):
        if window < 0:
            jlo = 0
            jhi = m - 1
        else:
            jlo = max(0, i - window)
            jhi = min(m - 1, i + window)
        ai = avg[i]
        for j in range(0, jlo):
            g[i, j] = np.inf
        for j in range(jhi + 1, m):
            g[i, j] = np.inf
        for j in range(jlo, jhi + 1):
            d = ai - s[j]
            c = d * d
            if i == 0 and j == 0:
                g[i, j] = c
                continue
            best = np.inf
            if i > 0 and j > 0:
                best = g[i - 1, j - 1]
            if j > 0 and g[i, j - 1] < best:
                best = g[i, j - 1]
            if i > 0 and g[i - 1, j] < best:
                best = g[i - 1, j]
            g[i, j] = best + c
    i = n - 1
    j = m - 1
    sums[i] += s[j]
    counts[i] += 1.0
    while i > 0 or j > 0:
        if i == 0:
            j -= 1
        elif j == 0:
            i -= 1
        else:
            bi = i - 1
            bj = j - 1
            best = g[i - 1, j - 1]
            if g[i - 1, j] < best:
                best = g[i - 1, j]
                bi = i - 1
                bj = j
            if g[i, j - 1] < best:
                bi = i
                bj = j - 1
            i = bi
            j = bj
        sums[i] += s[j]
        counts[i] += 1.0
    return g[n - 1, m - 1]


@njit(nogil=True, cache=True)
def dba_sq1_1d_kernel(series, initial, max_iter, tol, window, best, best_cost):
    """Second DBA candidate: squared-cost symmetric1 alignments with the mean update (a true
    majorise-minimise descent on its own cost), iterates scored under OUR cost (symmetric2,
    abs). Starts from ``initial``; updates ``best`` in place when an iterate beats
    ``best_cost``. Returns (best_cost, updates, improved)."""
    k = series.shape[0]
    m = series.shape[1]
    n = initial.shape[0]
    avg = initial.copy()
    g = np.empty((n, m))
    sums = np.empty(n)
    counts = np.empty(n)
    prev = np.inf
    it = 0
    improved = False
    while it < max_iter:
        sums[:] = 0.0
        counts[:] = 0.0
        c2 = 0.0
        for s in range(k):
            c2 += _align_accumulate_sq1_1d(avg, series[s], window, g, sums, counts)
        # tslearn's rule for this phase: the mean squared cost changes by less than tol
        if prev < np.inf and abs(prev - c2) / k < tol:
            break
        prev = c2
        for i in range(n):
            avg[i] = sums[i] / counts[i]
        it += 1
        cost = 0.0
        for s in range(k):
            cost += dtw_distance_1d_kernel(avg, series[s], window, 0)
        if cost < best_cost:
            best_cost = cost
            best[:] = avg
            improved = True
    return best_cost, it, improved


@njit(nogil=True, cache=True)
def dba_best_1d_kernel(series, initial, max_iter, tol, window, history, refine):
    """The spec's DBA (abs/symmetric2 alignments, mean update); with ``refine`` also the
    squared-cost candidate from the same start; the best average under our cost wins."""
    best, cost, it, n_eval = dba_1d_kernel(series, initial, max_iter, tol, window, history)
    if refine:
        cost2, it2, improved = dba_sq1_1d_kernel(series, initial, max_iter, tol, window, best, cost)
        if improved:
            cost = cost2
            it = it2
    return best, cost, it, n_eval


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


def _n_workers(n_tasks):
    return max(1, min(n_tasks, os.cpu_count() or 1))


def dba_many(stack, initial_indices=None, *, max_iter=50, tol=1e-5, window=None, n_jobs=None,
             refine=True, return_init=False):
    """DBA for many channels: stack (C, K, L) -> (averages (C, L), costs (C,), iterations (C,)).

    Channels run in parallel threads over the nogil kernels (``n_jobs`` threads, default all
    cores). The start of channel c is series ``initial_indices[c]``, or the channel's medoid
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

    workers = _n_workers(c) if n_jobs is None else max(1, int(n_jobs))
    if workers == 1 or c <= 1:
        for ch in range(c):
            run(ch)
    else:
        with ThreadPoolExecutor(max_workers=workers) as ex:
            list(ex.map(run, range(c)))
    if return_init:
        return averages, costs, iters, used
    return averages, costs, iters
