"""DBA's alignment passes: the average (n,) against its K series at once (docs/method.md §5).

One sweep of the ``lanes`` layout aligns every series, row i = average sample i; steps is flat
(n*m*K,), cell (i, j) of series k at (i*m + j)*K + k. Steps are int64, not bytes: LLVM
vectorises the selects and the 8-byte store, while the narrowing store to uint8 made the sweep
twice as slow (measured) -- memory is not the limit. Two kinds of pass share the sweep:
- ours: symmetric2/abs DTW, the step of every cell with dtw-python's tie rule (``keep_steps``);
- fused: tslearn's alignment (squared cost, symmetric1, its tie rule) with its steps, and in
  the same sweep our symmetric2/abs DP over the cells tslearn's needs -- costs of real paths,
  so bounds of our distances of the same average.

Pruning (as PrunedDTW, Silva & Batista 2016, here over all lanes at once). Local costs are
>= 0, so accumulated costs never fall along a path: a cell whose cost exceeds an upper bound
ub[k] >= distance[k] cannot be on lane k's optimal path, nor be the chosen predecessor of a
cell that is. Each row is therefore computed only over the columns where some lane may still
be within its bound -- from the first column of the previous row within a bound, to the last
one plus the horizontal run after it -- and cells outside that range read as inf. Cells
within a bound keep their exact values and steps, so distances and paths are unchanged. The
bound is the cost, in the same floating-point order as the recursion, of a valid path (the
previous iteration's alignment under the new average), hence never below the distance. The
pass that prunes is the one whose steps are kept: ours, or tslearn's in a fused pass (ours
then only bounds).
"""

from __future__ import annotations

import numpy as np
from numba import njit, uint64

from mocap_studio.kernels.band import band_columns
from mocap_studio.kernels.lanes import clear_lane_cells, symmetric2_lane_cells
from mocap_studio.kernels.local_cost import abs_difference
from mocap_studio.kernels.step_pattern import (
    STEP_HORIZONTAL,
    STEP_VERTICAL,
    symmetric2_step,
    tslearn_step,
)

__all__ = ["fused_pass", "our_pass"]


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
