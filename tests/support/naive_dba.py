"""docs/method.md §5's NA written out plainly: the DTW medoid and DBA, every DTW the O(NM) table of
``naive.dtw``.

``dba`` is docs/method.md §5 (align every recording to the average, each average sample the mean of the
samples aligned to it, stop on a relative fall below tol or after max_iter updates, keep the best
average seen). ``squared_dba`` is the classic DBA of Petitjean et al. (tslearn's
``dtw_barycenter_averaging``: squared local cost, each step weighing 1, stop after the update
whose mean squared cost changed by less than tol or rose), which the product also runs from the
same start (``kernels/dba.py``, "refine"). Both return every average they make, so a test can ask
whether the product's average is one of them.
"""

from __future__ import annotations

import math

from .naive import abs_cost, backtrack, dtw


def total_cost(series, average, window=None) -> float:
    return sum(dtw(average, s, abs_cost, window)[0] for s in series)


def medoid(series, window=None) -> int:
    """The recording with the smallest sum of DTW distances to the others; the first on a tie."""
    sums = [sum(dtw(a, b, abs_cost, window)[0] for b in series) for a in series]
    return min(range(len(series)), key=lambda k: (sums[k], k))


def _mean_of_aligned(series, paths, length) -> list[float]:
    sums = [0.0] * length
    counts = [0] * length
    for s, path in zip(series, paths):
        for i, j in path:
            sums[i] += s[j]
            counts[i] += 1
    return [total / count for total, count in zip(sums, counts)]


def dba(
    series, initial, max_iter: int = 50, tol: float = 1e-5, window=None
) -> tuple[list[float], float, list[list[float]]]:
    """(best average, its total cost, every average evaluated, in order)."""
    average = [float(v) for v in initial]
    best, best_cost, previous = average, math.inf, math.inf
    visited = []
    for iteration in range(max_iter + 1):
        alignments = [dtw(average, s, abs_cost, window) for s in series]
        cost = sum(distance for distance, _ in alignments)
        visited.append(average)
        if cost < best_cost:
            best, best_cost = average, cost
        if iteration == max_iter or (previous < math.inf and previous - cost <= tol * previous):
            break
        previous = cost
        average = _mean_of_aligned(series, [path for _, path in alignments], len(average))
    return best, best_cost, visited


def _squared_symmetric1(x, y, window=None) -> tuple[float, list[tuple[int, int]]]:
    """DTW with local cost (x − y)², steps weighing 1; ties: diagonal, then (i−1, j), then (i, j−1)."""
    n, m = len(x), len(y)
    g = [[math.inf] * m for _ in range(n)]
    came_from = [[None] * m for _ in range(n)]
    for i in range(n):
        for j in range(m):
            if window is not None and abs(i - j) > window:
                continue
            d = (x[i] - y[j]) ** 2
            if i == 0 and j == 0:
                g[0][0] = d
                continue
            candidates = []
            if i > 0 and j > 0:
                candidates.append((g[i - 1][j - 1], (i - 1, j - 1)))
            if i > 0:
                candidates.append((g[i - 1][j], (i - 1, j)))
            if j > 0:
                candidates.append((g[i][j - 1], (i, j - 1)))
            best, origin = candidates[0]
            for value, where in candidates[1:]:
                if value < best:
                    best, origin = value, where
            g[i][j] = best + d
            came_from[i][j] = origin
    return g[n - 1][m - 1], backtrack(came_from)


def squared_dba(series, initial, max_iter: int = 50, tol: float = 1e-5, window=None) -> list[list[float]]:
    """Every average the classic DBA makes from ``initial``, the last one being what it returns."""
    average = [float(v) for v in initial]
    made = []
    previous = math.inf
    for _ in range(max_iter):
        alignments = [_squared_symmetric1(average, s, window) for s in series]
        cost = sum(distance for distance, _ in alignments) / len(series)
        average = _mean_of_aligned(series, [path for _, path in alignments], len(average))
        made.append(average)
        if abs(previous - cost) < tol or previous < cost:
            break
        previous = cost
    return made
