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

The sections, in stumpy's three layers: the loops (the medoid, DBA's batched and pruned
alignment passes, the mean update and the bounds the next pass prunes with), the kernels that
drive them (the method's run, tslearn's replay, the multivariate run), and the validating
Python functions.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, uint64

from mocap_studio.kernels.dtw import (
    METRIC_ABS,
    STEP_HORIZONTAL,
    STEP_VERTICAL,
    abs_difference,
    backtrack_steps,
    band_columns,
    clear_lane_cells,
    dtw_distance_1d_kernel,
    dtw_distance_nd_kernel,
    fill_steps_nd,
    symmetric2_lane_cells,
    symmetric2_step,
    tslearn_step,
    window_code,
)
from mocap_studio.kernels.parallel import parallel_map

__all__ = ["dba", "dba_many", "medoid_index"]


# ---- the medoid ----------------------------------------------------------------------------------
# The DTW medoid of a group (docs/method.md §5): the series with the smallest sum of symmetric2/abs DTW
# distances to the others, ties to the lowest index. DBA starts from it.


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


# ---- alignment passes ----------------------------------------------------------------------------
# DBA's alignment passes: the average (n,) against its K series at once (docs/method.md §5).
#
# One sweep of the ``lanes`` layout aligns every series, row i = average sample i; steps is flat
# (n*m*K,), cell (i, j) of series k at (i*m + j)*K + k. Steps are int64, not bytes: LLVM
# vectorises the selects and the 8-byte store, while the narrowing store to uint8 made the sweep
# twice as slow (measured) -- memory is not the limit. Two kinds of pass share the sweep:
# - ours: symmetric2/abs DTW, the step of every cell with dtw-python's tie rule (``keep_steps``);
# - fused: tslearn's alignment (squared cost, symmetric1, its tie rule) with its steps, and in
#   the same sweep our symmetric2/abs DP over the cells tslearn's needs -- costs of real paths,
#   so bounds of our distances of the same average.
#
# Pruning (as PrunedDTW, Silva & Batista 2016, here over all lanes at once). Local costs are
# >= 0, so accumulated costs never fall along a path: a cell whose cost exceeds an upper bound
# ub[k] >= distance[k] cannot be on lane k's optimal path, nor be the chosen predecessor of a
# cell that is. Each row is therefore computed only over the columns where some lane may still
# be within its bound -- from the first column of the previous row within a bound, to the last
# one plus the horizontal run after it -- and cells outside that range read as inf. Cells
# within a bound keep their exact values and steps, so distances and paths are unchanged. The
# bound is the cost, in the same floating-point order as the recursion, of a valid path (the
# previous iteration's alignment under the new average), hence never below the distance. The
# pass that prunes is the one whose steps are kept: ours, or tslearn's in a fused pass (ours
# then only bounds).


@njit(nogil=True, cache=True)
def our_pass(avg, xt, m, kk, window, rows, steps, keep_steps, ub, per):
    """Our symmetric2/abs distances of avg to every series into per (K,); returns their total.
    With keep_steps the step of every cell within a bound goes to steps. rows (>= 2, m*K): work
    rows (any content); ub (K,): upper bounds of the distances (inf: no pruning)."""
    return _checked_pass(False, avg, xt, m, kk, window, rows, steps, keep_steps, ub, per, per)


@njit(nogil=True, cache=True)
def fused_pass(avg, xt, m, kk, window, rows, steps, ub_sq, per_sq, per):
    """tslearn's alignment of avg to every series: its steps, its distances into per_sq, pruned
    by their bounds ub_sq; ours over the same cells into per (bounds of our distances), and
    their total. rows (4, m*K): work rows."""
    return _checked_pass(True, avg, xt, m, kk, window, rows, steps, True, ub_sq, per, per_sq)


@njit(inline="always")
def _checked_pass(fused, avg, xt, m, kk, window, rows, steps, keep_steps, ub, per, per_sq):
    """The pass with a safety net: if a lane's distance exceeds its bound (impossible for a
    valid bound) the pass is repeated without pruning. ``fused`` is a constant at each of the
    two call sites, so each compiles to one kind of pass only."""
    for _attempt in range(2):
        total = _lane_pass(fused, avg, xt, m, kk, window, rows, steps, keep_steps, ub, per, per_sq)
        if np.all((per_sq if fused else per) <= ub):
            break
        ub[:] = np.inf
    return total


@njit(inline="always")
def _lane_pass(fused, avg, xt, m, kk, window, rows, steps, keep_steps, ub, per, per_sq):
    """One sweep: ab_* are our DP's rows, sq_* tslearn's (fused only); the DP whose steps are
    kept prunes. A kernel loop of 70 lines: the edge cells and the pruned range are few
    operations each, and as helpers (calls that pass a dozen arrays) they cost 5-8%."""
    n = avg.shape[0]
    K = uint64(kk)
    row_size = uint64(m) * K
    keep_steps = keep_steps or fused
    ab_prev, ab_cur = rows[0], rows[1]
    sq_prev, sq_cur = (rows[2], rows[3]) if fused else (rows[0], rows[1])
    if window >= 0:  # banded rows read cells they did not write
        rows[: 4 if fused else 2] = np.inf
    plo = 0  # columns of the previous row that some lane has within its bound
    phi = m - 1
    for i in range(n):
        jlo, jhi = band_columns(i, m, window)
        ai = avg[i]
        row = uint64(i) * row_size
        pruned = sq_cur if fused else ab_cur
        sc = max(jlo, plo)
        if sc > 0:
            _clear(fused, ab_cur, sq_cur, uint64(sc - 1) * K, K)
        if i == 0:
            for k in range(K):
                d = ai - xt[k]
                ab_cur[k] = abs(d)
                if fused:
                    sq_cur[k] = d * d
            full_end = 0
            e = 0
        else:
            j0 = sc
            if j0 == 0:  # the first column: only the vertical step
                for k in range(K):
                    d = ai - xt[k]
                    ab_cur[k] = ab_prev[k] + abs(d)
                    if fused:
                        sq_cur[k] = sq_prev[k] + d * d
                if keep_steps:
                    for k in range(K):
                        steps[row + k] = STEP_VERTICAL
                j0 = 1
            full_end = min(jhi, phi + 1)
            if fused:
                _fused_cells(ai, xt, K, j0, full_end, ab_prev, ab_cur, sq_prev, sq_cur, steps, row)
            elif keep_steps:
                _symmetric2_cells_with_steps(ai, xt, K, j0, full_end, ab_prev, ab_cur, steps, row)
            else:
                _symmetric2_cells(ai, xt, K, j0, full_end, ab_prev, ab_cur)
            e = max(full_end, j0 - 1)
        # beyond the previous row's range only the horizontal step can stay within a bound
        for j in range(uint64(full_end + 1), uint64(jhi + 1)):
            b = j * K
            a = b - K
            for k in range(K):
                d = ai - xt[b + k]
                ab_cur[b + k] = ab_cur[a + k] + abs(d)
                if fused:
                    sq_cur[b + k] = sq_cur[a + k] + d * d
            if keep_steps:
                for k in range(K):
                    steps[row + b + k] = STEP_HORIZONTAL
            e = int(j)
            if not _any_within(pruned, b, K, ub):
                break
        if e + 1 <= m - 1:
            _clear(fused, ab_cur, sq_cur, uint64(e + 1) * K, K)
        # the next row's range: this row's columns with some lane within its bound
        lo = sc
        while lo < e and not _any_within(pruned, uint64(lo) * K, K, ub):
            lo += 1
        hi = e
        while hi > lo and not _any_within(pruned, uint64(hi) * K, K, ub):
            hi -= 1
        plo = lo
        phi = hi
        ab_prev, ab_cur = ab_cur, ab_prev
        if fused:
            sq_prev, sq_cur = sq_cur, sq_prev
    total = 0.0
    last = uint64(m - 1) * K
    for k in range(kk):
        per[k] = ab_prev[last + uint64(k)]
        total += per[k]
        if fused:
            per_sq[k] = sq_prev[last + uint64(k)]
    return total


@njit(nogil=True, cache=True)
def _clear(fused, ab, sq, b, K):
    clear_lane_cells(ab, b, K)
    if fused:
        clear_lane_cells(sq, b, K)


@njit(nogil=True, cache=True)
def _symmetric2_cells(ai, xt, K, j0, j1, prev, cur):
    symmetric2_lane_cells(abs_difference, prev, cur, ai, xt, K, j0, j1)


@njit(nogil=True, cache=True)
def _symmetric2_cells_with_steps(ai, xt, K, j0, j1, prev, cur, steps, row):
    for j in range(uint64(j0), uint64(j1 + 1)):
        b = j * K
        a = b - K
        for k in range(K):
            best, step = symmetric2_step(prev[a + k], cur[a + k], prev[b + k], abs(ai - xt[b + k]))
            cur[b + k] = best
            steps[row + b + k] = step


@njit(nogil=True, cache=True)
def _fused_cells(ai, xt, K, j0, j1, ab_prev, ab_cur, sq_prev, sq_cur, steps, row):
    """tslearn's cells with their steps and ours without, in one loop over the lanes."""
    for j in range(uint64(j0), uint64(j1 + 1)):
        b = j * K
        a = b - K
        for k in range(K):
            d = ai - xt[b + k]
            best, step = tslearn_step(sq_prev[a + k], sq_prev[b + k], sq_cur[a + k], d * d)
            sq_cur[b + k] = best
            steps[row + b + k] = step
            ab_cur[b + k] = symmetric2_step(ab_prev[a + k], ab_cur[a + k], ab_prev[b + k], abs(d))[0]


@njit(nogil=True, cache=True)
def _any_within(row, b, K, ub):
    hit = False
    for k in range(K):
        hit |= row[b + k] <= ub[k]
    return hit


# ---- the mean update and the bounds --------------------------------------------------------------
# What a DBA iteration does after its alignment pass: the mean update, and the upper bounds
# that let the next pass prune.
#
# The series are in the lanes layout (``kernels.dtw``): sample j of series k at xt[j*K + k];
# the steps of a pass are flat, cell (i, j) of series k at (i*m + j)*K + k.


@njit(nogil=True, cache=True)
def mean_update(steps, xt, n, m, kk, sums, counts, avg, path, path_len):
    """Walk every series' path back from (n-1, m-1) along its step codes, summing the samples
    aligned to each average index (series by series, each path from its end, as a backtrack
    over the cost matrix would), then avg = sums / counts. The paths are kept (path[k, p] =
    (i, j), end first) to bound the next iteration's distances."""
    K = uint64(kk)
    M = uint64(m)
    sums[:] = 0.0
    counts[:] = 0.0
    for k in range(K):
        i = n - 1
        j = m - 1
        p = 0
        path[k, 0, 0] = i
        path[k, 0, 1] = j
        sums[i] += xt[uint64(j) * K + k]
        counts[i] += 1.0
        while i > 0 or j > 0:
            s = steps[(uint64(i) * M + uint64(j)) * K + k]
            if s != STEP_HORIZONTAL:
                i -= 1
            if s != STEP_VERTICAL:
                j -= 1
            p += 1
            path[k, p, 0] = i
            path[k, p, 1] = j
            sums[i] += xt[uint64(j) * K + k]
            counts[i] += 1.0
        path_len[k] = p + 1
    for i in range(n):
        avg[i] = sums[i] / counts[i]


@njit(nogil=True, cache=True)
def path_bounds(avg, xt, kk, path, path_len, ub_ab, ub_sq):
    """Costs of the kept paths under avg, accumulated from (0, 0) in the recursion's order:
    symmetric2/abs (a diagonal step counts its cell twice) into ub_ab, squared/symmetric1 into
    ub_sq. As costs of valid paths they bound the distances from above."""
    K = uint64(kk)
    for k in range(kk):
        p = path_len[k] - 1
        i = path[k, p, 0]
        j = path[k, p, 1]
        d = avg[i] - xt[uint64(j) * K + uint64(k)]
        g_ab = abs(d)
        g_sq = d * d
        while p > 0:
            p -= 1
            ni = path[k, p, 0]
            nj = path[k, p, 1]
            d = avg[ni] - xt[uint64(nj) * K + uint64(k)]
            c = abs(d)
            g_ab = g_ab + 2.0 * c if (ni != i and nj != j) else g_ab + c
            g_sq = g_sq + d * d
            i = ni
            j = nj
        ub_ab[k] = g_ab
        ub_sq[k] = g_sq


@njit(nogil=True, cache=True)
def staircase_bounds(avg, xt, m, kk, ub_ab, ub_sq):
    """Bounds for a first alignment: the costs of the path that runs diagonally from (0, 0)
    and then straight to (n-1, m-1) (inside any Sakoe-Chiba band that reaches the end)."""
    n = avg.shape[0]
    K = uint64(kk)
    for k in range(kk):
        d = avg[0] - xt[uint64(k)]
        g_ab = abs(d)
        g_sq = d * d
        i = 0
        j = 0
        while i < n - 1 or j < m - 1:
            di = 1 if i < n - 1 else 0
            dj = 1 if j < m - 1 else 0
            i += di
            j += dj
            d = avg[i] - xt[uint64(j) * K + uint64(k)]
            c = abs(d)
            g_ab = g_ab + 2.0 * c if (di == 1 and dj == 1) else g_ab + c
            g_sq = g_sq + d * d
        ub_ab[k] = g_ab
        ub_sq[k] = g_sq


# ---- the iterations ------------------------------------------------------------------------------
# The DBA iterations (docs/method.md §5): the method's run, tslearn's replay, and the multivariate run.
#
# The module's docstring explains the algorithm; these are its loops. The 1-D kernels work in
# the lanes layout (``kernels.dtw``) with the passes and the update and bounds above; an update
# that leaves the average unchanged ends a run at once: the next alignment would repeat the last
# one, so its cost is known and both stop rules fire.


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


# ---- the validating Python functions -------------------------------------------------------------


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
