"""The DBA iterations (docs/method.md §5): the method's run, tslearn's replay, and the multivariate run.

``dba`` (the Python functions) explains the algorithm; this module is its loop. The 1-D
kernels work in the lanes layout (``kernels.lanes``) with the passes of ``dba_passes`` and the
update and bounds of ``dba_update``; an update that leaves the average unchanged ends a run at
once: the next alignment would repeat the last one, so its cost is known and both stop rules
fire.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mocap_studio.kernels.dba_passes import fused_pass, our_pass
from mocap_studio.kernels.dba_update import mean_update, path_bounds, staircase_bounds
from mocap_studio.kernels.dtw_path import backtrack_steps, dtw_distance_nd_kernel, fill_steps_nd
from mocap_studio.kernels.medoid import medoid_index_1d_kernel

__all__ = ["dba_batch_kernel", "dba_channel_kernel", "dba_nd_kernel"]


@njit(nogil=True, cache=True)
def dba_channel_kernel(series, init_index, max_iter, tol, window, out_avg, history, refine):
    """One channel of dba_many: medoid start when init_index < 0. Writes out_avg; returns
    (cost, iterations, medoid_or_init_index)."""
    if init_index < 0:
        init_index = medoid_index_1d_kernel(series, window)
    best, cost, it, n_eval = dba_batch_kernel(series, series[init_index].copy(), max_iter, tol, window, history, refine)
    out_avg[:] = best
    return cost, it, init_index


@njit(nogil=True, cache=True)
def dba_batch_kernel(series, initial, max_iter, tol, window, history, refine):
    """1-D DBA of series (K, m) from initial (n,), every series aligned in one batched pass per
    iteration. Phase 1 (docs/method.md §5): symmetric2/abs alignments, mean update, stop when the total
    cost falls by less than tol relative, best average kept; history gets the total cost of
    every average evaluated. Phase 2 (refine): tslearn's DBA from the same start, the averages
    it makes scored under our cost. Returns (best, best_cost, updates of the phase that
    produced best, number of phase 1's evaluations)."""
    kk = series.shape[0]
    m = series.shape[1]
    n = initial.shape[0]
    lanes = (
        np.ascontiguousarray(series.T).reshape(m * kk),
        m,
        kk,
        window,
        np.empty((4, m * kk)),  # DP rows of a pass
        np.empty(n * m * kk, dtype=np.int64),  # its steps
        np.empty((kk, n + m, 2), dtype=np.int64),  # each series' path of the last update
        np.zeros(kk, dtype=np.int64),  # its length
    )
    by_sample = np.empty((4, n))
    by_series = np.empty((4, kk))
    # the average, the one before the last update, sums, counts; bounds of our distances and
    # of tslearn's, our distances and tslearn's (rows of 2-D arrays keep numba's C layout)
    vectors = (
        by_sample[0],
        by_sample[1],
        by_sample[2],
        by_sample[3],
        by_series[0],
        by_series[1],
        by_series[2],
        by_series[3],
    )
    best = initial.copy()
    start_ub_sq = np.empty(kk)  # bounds of tslearn's first alignment, found in phase 1
    best_cost, best_it, n_eval = _spec_run(lanes, vectors, initial, max_iter, tol, history, best, start_ub_sq)
    if refine and max_iter > 0:
        best_cost, best_it = _tslearn_replay(
            lanes, vectors, initial, max_iter, tol, best, best_cost, best_it, start_ub_sq
        )
    return best, best_cost, best_it, n_eval


@njit(nogil=True, cache=True)
def _spec_run(lanes, vectors, initial, max_iter, tol, history, best, start_ub_sq):
    """Phase 1; writes the best average into best. Returns (its cost, updates, evaluations)."""
    avg, before, sums, counts, ub_ab, ub_sq, per, per_sq = vectors
    avg[:] = initial
    best_cost = np.inf
    prev_cost = np.inf
    it = 0
    n_eval = 0
    _staircase(lanes, avg, ub_ab, start_ub_sq)
    while True:
        last = it >= max_iter
        cost = _align(lanes, avg, not last, ub_ab, per)
        history[n_eval] = cost
        n_eval += 1
        if cost < best_cost:
            best_cost = cost
            best[:] = avg
        if last or (prev_cost < np.inf and (prev_cost - cost) <= tol * prev_cost):
            break
        prev_cost = cost
        before[:] = avg
        _update(lanes, avg, sums, counts)
        it += 1
        if it == 1:  # the start's alignment also bounds phase 2's first one
            _bounds(lanes, before, ub_ab, start_ub_sq)
        if np.array_equal(avg, before):
            history[n_eval] = cost
            n_eval += 1
            break
        _bounds(lanes, avg, ub_ab, ub_sq)
    return best_cost, it, n_eval


@njit(nogil=True, cache=True)
def _tslearn_replay(lanes, vectors, initial, max_iter, tol, best, best_cost, best_it, start_ub_sq):
    """Phase 2: tslearn's DBA from the same start (squared cost, symmetric1, its tie rule, the
    mean update, at most max_iter updates, stop after the update whose mean squared cost changed
    by less than tol or rose). An average that may beat the best is scored exactly under our
    cost; so is tslearn's result, its last update. Returns the best's (cost, updates)."""
    avg, before, sums, counts, ub_ab, ub_sq, per, per_sq = vectors
    kk = per.shape[0]
    avg[:] = initial
    ub_sq[:] = start_ub_sq
    mean_sq_prev = np.inf
    for it2 in range(max_iter):
        # tslearn's alignment, pruned by its own bounds only; our DP runs in the same sweep
        # over those cells, so its values are costs of real paths: bounds of our distances
        # (exact unless one of our optimal paths leaves the cells tslearn's needs)
        bound = _align_as_tslearn(lanes, avg, ub_sq, per_sq, per)
        # avg is the average of update it2 (it2 = 0: the start, scored in phase 1); when it
        # may beat the best, its exact cost, pruned by those bounds
        if it2 > 0 and bound < best_cost:
            ub_ab[:] = per
            cost = _align(lanes, avg, False, ub_ab, per)
            if cost < best_cost:
                best_cost = cost
                best[:] = avg
                best_it = it2
        mean_sq = 0.0
        for k in range(kk):
            r = math.sqrt(per_sq[k])  # tslearn squares the distance it returns
            mean_sq += r * r
        mean_sq /= kk
        before[:] = avg
        _update(lanes, avg, sums, counts)
        if abs(mean_sq_prev - mean_sq) < tol or mean_sq_prev < mean_sq:
            break
        mean_sq_prev = mean_sq
        if np.array_equal(avg, before):
            break  # tslearn's next pass would repeat this one: Δ = 0, same average
        _bounds(lanes, avg, ub_ab, ub_sq)
    if not np.array_equal(avg, before):
        _bounds(lanes, avg, ub_ab, ub_sq)
        cost = _align(lanes, avg, False, ub_ab, per)
        if cost < best_cost:
            best_cost = cost
            best[:] = avg
            best_it = it2 + 1
    return best_cost, best_it


@njit(nogil=True, cache=True)
def _align(lanes, avg, keep_steps, ub, per):
    xt, m, kk, window, rows, steps, path, path_len = lanes
    return our_pass(avg, xt, m, kk, window, rows, steps, keep_steps, ub, per)


@njit(nogil=True, cache=True)
def _align_as_tslearn(lanes, avg, ub_sq, per_sq, per):
    xt, m, kk, window, rows, steps, path, path_len = lanes
    return fused_pass(avg, xt, m, kk, window, rows, steps, ub_sq, per_sq, per)


@njit(nogil=True, cache=True)
def _update(lanes, avg, sums, counts):
    xt, m, kk, window, rows, steps, path, path_len = lanes
    mean_update(steps, xt, avg.shape[0], m, kk, sums, counts, avg, path, path_len)


@njit(nogil=True, cache=True)
def _bounds(lanes, avg, ub_ab, ub_sq):
    xt, m, kk, window, rows, steps, path, path_len = lanes
    path_bounds(avg, xt, kk, path, path_len, ub_ab, ub_sq)


@njit(nogil=True, cache=True)
def _staircase(lanes, avg, ub_ab, ub_sq):
    xt, m, kk, window, rows, steps, path, path_len = lanes
    staircase_bounds(avg, xt, m, kk, ub_ab, ub_sq)


@njit(nogil=True, cache=True)
def dba_nd_kernel(series, initial, max_iter, tol, window, history):
    """Multivariate DBA (phase 1 only): series (K, L, d), initial (L, d), Euclidean cost."""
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
        if it >= max_iter or (prev_cost < np.inf and (prev_cost - cost) <= tol * prev_cost):
            break
        prev_cost = cost
        for i in range(n):
            for c in range(d):
                avg[i, c] = sums[i, c] / counts[i]
        it += 1
    return best, best_cost, it, n_eval
