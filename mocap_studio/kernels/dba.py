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
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, uint64

from mocap_studio.kernels.dtw import (
    STEP_HORIZONTAL,
    STEP_VERTICAL,
    _band,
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


# Pruning (as PrunedDTW, Silva & Batista 2016, here over all lanes at once). Local costs are
# >= 0, so accumulated costs never fall along a path: a cell whose cost exceeds an upper bound
# ub[k] >= distance[k] cannot be on lane k's optimal path, nor be the chosen predecessor of a
# cell that is. Each row is therefore computed only over the columns where some lane may still
# be within its bound -- from the first column of the previous row within a bound, to the last
# one plus the horizontal run after it -- and cells outside that range read as inf. Cells
# within a bound keep their exact values and steps, so distances and paths are unchanged. The
# bound is the cost, in the same floating-point order as the recursion, of a valid path (the
# previous iteration's alignment under the new average), hence never below the distance.


@njit(nogil=True, cache=True)
def _any_within(row, b, K, ub, row2, ub2):
    hit = False
    for k in range(K):
        hit |= row[b + k] <= ub[k]
        hit |= row2[b + k] <= ub2[k]
    return hit


@njit(nogil=True, cache=True)
def _abs_pass(avg, xt, m, kk, window, prev, cur, steps, keep_steps, ub, per):
    """symmetric2/abs DTW of avg against every series: per[k] = distance; with keep_steps the
    step of every cell within a bound (dtw-python's tie rule: diagonal, (i, j-1), (i-1, j)) goes
    to steps. ub (K,): upper bounds of the distances (inf: no pruning). Returns the total."""
    n = avg.shape[0]
    K = uint64(kk)
    M = uint64(m)
    never = np.full(kk, -1.0)  # the second bound of _any_within, never met
    if window >= 0:
        prev[:] = np.inf
        cur[:] = np.inf
    plo = 0  # columns of the previous row that some lane has within its bound
    phi = m - 1
    for i in range(n):
        jlo, jhi = _band(i, m, window)
        ai = avg[i]
        row = uint64(i) * M * K
        sc = max(jlo, plo)
        if sc > 0:
            b = uint64(sc - 1) * K
            for k in range(K):
                cur[b + k] = np.inf
        if i == 0:
            for k in range(K):
                cur[k] = abs(ai - xt[k])
            e = 0
            for j in range(uint64(1), uint64(jhi + 1)):
                b = j * K
                a = b - K
                for k in range(K):
                    cur[b + k] = cur[a + k] + abs(ai - xt[b + k])
                if keep_steps:
                    for k in range(K):
                        steps[row + b + k] = STEP_HORIZONTAL
                e = int(j)
                if not _any_within(cur, b, K, ub, cur, never):
                    break
        else:
            j0 = sc
            if j0 == 0:
                for k in range(K):
                    cur[k] = prev[k] + abs(ai - xt[k])
                if keep_steps:
                    for k in range(K):
                        steps[row + k] = STEP_VERTICAL
                j0 = 1
            full_end = min(jhi, phi + 1)
            if keep_steps:
                for j in range(uint64(j0), uint64(full_end + 1)):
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
                for j in range(uint64(j0), uint64(full_end + 1)):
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
            e = max(full_end, j0 - 1)
            # beyond the previous row's range only the horizontal step can stay within a bound
            for j in range(uint64(full_end + 1), uint64(jhi + 1)):
                b = j * K
                a = b - K
                for k in range(K):
                    cur[b + k] = cur[a + k] + abs(ai - xt[b + k])
                if keep_steps:
                    for k in range(K):
                        steps[row + b + k] = STEP_HORIZONTAL
                e = int(j)
                if not _any_within(cur, b, K, ub, cur, never):
                    break
        if e + 1 <= m - 1:
            b = uint64(e + 1) * K
            for k in range(K):
                cur[b + k] = np.inf
        # the next row's range: this row's columns with some lane within its bound
        lo = sc
        while lo < e and not _any_within(cur, uint64(lo) * K, K, ub, cur, never):
            lo += 1
        hi = e
        while hi > lo and not _any_within(cur, uint64(hi) * K, K, ub, cur, never):
            hi -= 1
        plo = lo
        phi = hi
        prev, cur = cur, prev
    total = 0.0
    last = uint64(m - 1) * K
    for k in range(kk):
        per[k] = prev[last + uint64(k)]
        total += per[k]
    return total


@njit(nogil=True, cache=True)
def _squared_pass(avg, xt, m, kk, window, sq_prev, sq_cur, ab_prev, ab_cur, steps, ub_sq, ub_ab,
                  per_sq, per_abs):
    """tslearn's alignment -- squared cost, symmetric1, tie rule diagonal, (i-1, j), (i, j-1) --
    with its steps, and in the same sweep our symmetric2/abs distances of the same average.
    ub_sq, ub_ab: upper bounds of either (a bound of -1 leaves that DP out of the pruning; its
    values are then not meaningful). Fills per_sq and per_abs; returns our total."""
    n = avg.shape[0]
    K = uint64(kk)
    M = uint64(m)
    if window >= 0:
        sq_prev[:] = np.inf
        sq_cur[:] = np.inf
        ab_prev[:] = np.inf
        ab_cur[:] = np.inf
    plo = 0
    phi = m - 1
    for i in range(n):
        jlo, jhi = _band(i, m, window)
        ai = avg[i]
        row = uint64(i) * M * K
        sc = max(jlo, plo)
        if sc > 0:
            b = uint64(sc - 1) * K
            for k in range(K):
                sq_cur[b + k] = np.inf
                ab_cur[b + k] = np.inf
        if i == 0:
            for k in range(K):
                d = ai - xt[k]
                sq_cur[k] = d * d
                ab_cur[k] = abs(d)
            e = 0
            for j in range(uint64(1), uint64(jhi + 1)):
                b = j * K
                a = b - K
                for k in range(K):
                    d = ai - xt[b + k]
                    sq_cur[b + k] = sq_cur[a + k] + d * d
                    ab_cur[b + k] = ab_cur[a + k] + abs(d)
                    steps[row + b + k] = STEP_HORIZONTAL
                e = int(j)
                if not _any_within(sq_cur, b, K, ub_sq, ab_cur, ub_ab):
                    break
        else:
            j0 = sc
            if j0 == 0:
                for k in range(K):
                    d = ai - xt[k]
                    sq_cur[k] = sq_prev[k] + d * d
                    ab_cur[k] = ab_prev[k] + abs(d)
                    steps[row + k] = STEP_VERTICAL
                j0 = 1
            full_end = min(jhi, phi + 1)
            for j in range(uint64(j0), uint64(full_end + 1)):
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
            e = max(full_end, j0 - 1)
            for j in range(uint64(full_end + 1), uint64(jhi + 1)):
                b = j * K
                a = b - K
                for k in range(K):
                    d = ai - xt[b + k]
                    sq_cur[b + k] = sq_cur[a + k] + d * d
                    ab_cur[b + k] = ab_cur[a + k] + abs(d)
                    steps[row + b + k] = STEP_HORIZONTAL
                e = int(j)
                if not _any_within(sq_cur, b, K, ub_sq, ab_cur, ub_ab):
                    break
        if e + 1 <= m - 1:
            b = uint64(e + 1) * K
            for k in range(K):
                sq_cur[b + k] = np.inf
                ab_cur[b + k] = np.inf
        lo = sc
        while lo < e and not _any_within(sq_cur, uint64(lo) * K, K, ub_sq, ab_cur, ub_ab):
            lo += 1
        hi = e
        while hi > lo and not _any_within(sq_cur, uint64(hi) * K, K, ub_sq, ab_cur, ub_ab):
            hi -= 1
        plo = lo
        phi = hi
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
def _mean_update(steps, xt, n, m, kk, sums, counts, avg, path, path_len):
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
def _path_bounds(avg, xt, kk, path, path_len, ub_ab, ub_sq):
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
def _staircase_bounds(avg, xt, m, kk, window, ub_ab, ub_sq):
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


@njit(nogil=True, cache=True)
def _checked_abs_pass(avg, xt, m, kk, window, rows, steps, keep_steps, ub, per):
    """_abs_pass with a safety net: if a lane's distance exceeds its bound (impossible for a
    valid bound) the pass is repeated without pruning. One call site keeps compiling short."""
    for attempt in range(2):
        cost = _abs_pass(avg, xt, m, kk, window, rows[0], rows[1], steps, keep_steps, ub, per)
        if np.all(per <= ub):
            break
        ub[:] = np.inf
    return cost


@njit(nogil=True, cache=True)
def _checked_squared_pass(avg, xt, m, kk, window, rows, steps, ub_sq, ub_ab, score, per_sq, per):
    """_squared_pass with the same safety net (our DP's bound only counts when scoring)."""
    for attempt in range(2):
        cost = _squared_pass(avg, xt, m, kk, window, rows[0], rows[1], rows[2], rows[3], steps,
                             ub_sq, ub_ab, per_sq, per)
        if np.all(per_sq <= ub_sq) and (not score or np.all(per <= ub_ab)):
            break
        ub_sq[:] = np.inf
        ub_ab[:] = np.inf if score else -1.0
    return cost


@njit(nogil=True, cache=True)
def dba_batch_kernel(series, initial, max_iter, tol, window, history, refine):
    """1-D DBA with every series aligned in one batched pass per iteration.

    Phase 1 (SPEC §5): symmetric2/abs alignments, mean update, stop when the total cost falls
    by less than tol relative, best average kept. Phase 2 (refine): tslearn's DBA from the
    same start (see the module docstring), each average it makes scored under our cost.
    An update that leaves the average unchanged ends a run at once: the next alignment would
    repeat the last one, so its cost is known and both stop rules fire.
    Returns (best, best_cost, updates of the phase that produced best, n_evals of phase 1)."""
    kk = series.shape[0]
    m = series.shape[1]
    n = initial.shape[0]
    xt = np.ascontiguousarray(series.T).reshape(m * kk)
    steps = np.empty(n * m * kk, dtype=np.int64)
    rows = np.empty((4, m * kk))
    path = np.empty((kk, n + m, 2), dtype=np.int64)
    path_len = np.zeros(kk, dtype=np.int64)
    ub_ab = np.empty(kk)
    ub_sq = np.empty(kk)
    start_ub_sq = np.empty(kk)
    per = np.empty(kk)
    per_sq = np.empty(kk)
    sums = np.empty(n)
    counts = np.empty(n)
    avg = initial.copy()
    before = initial.copy()
    best = initial.copy()
    best_cost = np.inf
    prev_cost = np.inf
    it = 0
    n_eval = 0
    _staircase_bounds(avg, xt, m, kk, window, ub_ab, start_ub_sq)
    while True:
        last = it >= max_iter
        cost = _checked_abs_pass(avg, xt, m, kk, window, rows, steps, not last, ub_ab, per)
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
        before[:] = avg
        _mean_update(steps, xt, n, m, kk, sums, counts, avg, path, path_len)
        it += 1
        if it == 1:  # the start's alignment also bounds phase 2's first one
            _path_bounds(before, xt, kk, path, path_len, ub_ab, start_ub_sq)
        if np.array_equal(avg, before):
            history[n_eval] = cost
            n_eval += 1
            break
        _path_bounds(avg, xt, kk, path, path_len, ub_ab, ub_sq)
    best_it = it
    if refine and max_iter > 0:
        avg[:] = initial
        ub_sq[:] = start_ub_sq
        never = np.full(kk, -1.0)
        mean_sq_prev = np.inf
        for it2 in range(max_iter):
            # tslearn's alignment, pruned by its own bounds only; our DP runs in the same sweep
            # over those cells, so its values are costs of real paths: bounds of our distances
            # (exact unless one of our optimal paths leaves the cells tslearn's needs)
            bound = _checked_squared_pass(avg, xt, m, kk, window, rows, steps, ub_sq, never,
                                          False, per_sq, per)
            # avg is the average of update it2 (it2 = 0: the start, scored in phase 1); when it
            # may beat the best, its exact cost, pruned by those bounds
            if it2 > 0 and bound < best_cost:
                ub_ab[:] = per
                cost = _checked_abs_pass(avg, xt, m, kk, window, rows, steps, False, ub_ab, per)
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
            _mean_update(steps, xt, n, m, kk, sums, counts, avg, path, path_len)
            if abs(mean_sq_prev - mean_sq) < tol or mean_sq_prev < mean_sq:
                break
            mean_sq_prev = mean_sq
            if np.array_equal(avg, before):
                break  # tslearn's next pass would repeat this one: Δ = 0, same average
            _path_bounds(avg, xt, kk, path, path_len, ub_ab, ub_sq)
        if not np.array_equal(avg, before):
            _path_bounds(avg, xt, kk, path, path_len, ub_ab, ub_sq)
            cost = _checked_abs_pass(avg, xt, m, kk, window, rows, steps, False, ub_ab, per)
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
