"""Naive reference implementations of the method's steps, written from docs/method.md and the paper.

Every function works on Python lists and floats, one sample at a time, in the order docs/method.md
states it: slow and obviously right. Nothing here imports the package, so a test that compares
the product with these never measures the product with itself.

- §3: ``resample_indices``, ``wrap`` (Alg. 1), ``correct`` (Alg. 2), ``rescale`` (Alg. 3)
- §5/§8 DTW: ``dtw`` (O(NM) table, symmetric2, dtw-python's tie rule) with ``abs_cost``,
  ``euclidean_cost`` and ``angle_cost`` (eq. 6)
- §6: ``warp_onto_reference``, ``median_filter``, ``sine_variance_companion``
- §7: ``residual_jumps``, ``period_disagreement``, ``outliers``
- §8: ``angular_difference`` (eq. 6), ``rmsd``, ``dtwn``, ``median``, ``table1_statistics``
"""

from __future__ import annotations

import math
from fractions import Fraction

# ---- §3 preprocessing ---------------------------------------------------------------------------


def resample_indices(source_frames: int, target_frames: int) -> list[int]:
    """Source index round(i·(N−1)/(L−1)), i = 0..L−1, rounded half to even as R's round()
    (exact rational arithmetic, so no float rounding decides a tie). A one-frame target takes
    the first frame (i = 0), a one-frame source is repeated."""
    if target_frames == 1:
        return [0]
    return [round(Fraction(i * (source_frames - 1), target_frames - 1)) for i in range(target_frames)]


def resample(rows: list, target_frames: int) -> list:
    return [rows[i] for i in resample_indices(len(rows), target_frames)]


def wrap(angle: float) -> float:
    """Alg. 1, into [−180, 180)."""
    a = float(angle)
    while a >= 180.0:
        a -= 360.0
    while a < -180.0:
        a += 360.0
    return a


def correct(signal, tolerance: float = 120.0) -> list[float]:
    """Alg. 2 exactly as docs/method.md §3 writes it: a running correction added after each wrap-around."""
    x = [float(v) for v in signal]
    out = list(x)
    correction = 0.0
    for t in range(1, len(x)):
        p = wrap(out[t - 1])
        a = wrap(out[t])
        if p > tolerance and a < -tolerance:
            correction += 360.0
        elif p < -tolerance and a > tolerance:
            correction -= 360.0
        out[t] = x[t] + correction
    return out


def rescale(signals, reference: int = 0, tolerance: float = 300.0) -> list[list[float]]:
    """Alg. 3: one pass, sample by sample, every other recording toward the reference's period."""
    s = [[float(v) for v in row] for row in signals]
    ref = s[reference]
    for k in range(len(s)):
        if k == reference:
            continue
        for t in range(len(ref)):
            d = ref[t] - s[k][t]
            if d > tolerance:
                s[k][t] += 360.0
            elif d < -tolerance:
                s[k][t] -= 360.0
    return s


# ---- DTW (docs/method.md §5, §6, §8) ----------------------------------------------------------------------


def abs_cost(a: float, b: float) -> float:
    return abs(a - b)


def euclidean_cost(a, b) -> float:
    return math.sqrt(sum((u - v) * (u - v) for u, v in zip(a, b)))


def angle_cost(a: float, b: float) -> float:
    return angular_difference(a, b)


def dtw(x, y, cost=abs_cost, window: int | None = None) -> tuple[float, list[tuple[int, int]]]:
    """symmetric2 DTW: g(0,0) = d(0,0); g(i,j) = min(g(i−1,j−1) + 2d, g(i,j−1) + d, g(i−1,j) + d),
    the first of equal candidates in that order winning (dtw-python's rule); with a window only
    cells with |i − j| ≤ window exist. Returns g(N−1, M−1) and the path from (0, 0)."""
    n, m = len(x), len(y)
    inf = math.inf
    g = [[inf] * m for _ in range(n)]
    came_from = [[None] * m for _ in range(n)]
    for i in range(n):
        for j in range(m):
            if window is not None and abs(i - j) > window:
                continue
            d = cost(x[i], y[j])
            if i == 0 and j == 0:
                g[0][0] = d
                continue
            candidates = []
            if i > 0 and j > 0:
                candidates.append((g[i - 1][j - 1] + 2.0 * d, (i - 1, j - 1)))
            if j > 0:
                candidates.append((g[i][j - 1] + d, (i, j - 1)))
            if i > 0:
                candidates.append((g[i - 1][j] + d, (i - 1, j)))
            best, origin = candidates[0]
            for value, where in candidates[1:]:
                if value < best:
                    best, origin = value, where
            g[i][j] = best
            came_from[i][j] = origin
    return g[n - 1][m - 1], backtrack(came_from)


def backtrack(came_from) -> list[tuple[int, int]]:
    """The warping path from (0, 0) to the last cell, following each cell's chosen predecessor."""
    path = [(len(came_from) - 1, len(came_from[0]) - 1)]
    while path[-1] != (0, 0):
        i, j = path[-1]
        path.append(came_from[i][j])
    return path[::-1]


# ---- §6 LCAC pieces -----------------------------------------------------------------------------


def warp_onto_reference(path, query, reference_length: int) -> list[float]:
    """Each reference index takes the mean of the query samples aligned to it."""
    out = []
    for r in range(reference_length):
        aligned = [query[j] for i, j in path if i == r]
        total = 0.0
        for value in aligned:
            total += value
        out.append(total / len(aligned))
    return out


def median(values) -> float:
    v = sorted(float(x) for x in values)
    n = len(v)
    return v[n // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2.0


def median_filter(signal, window: int) -> list[float]:
    """Running median over an odd window; beyond the ends the end sample repeats (docs/method.md is
    silent on the ends; repeating them keeps a flat start flat)."""
    half = window // 2
    last = len(signal) - 1
    out = []
    for t in range(len(signal)):
        neighbourhood = [signal[min(max(t + o, 0), last)] for o in range(-half, half + 1)]
        out.append(median(neighbourhood))
    return out


def variance(values) -> float:
    v = [float(x) for x in values]
    mean = sum(v) / len(v)
    return sum((x - mean) * (x - mean) for x in v) / len(v)


def sine_variance_companion(candidates: dict) -> str:
    """docs/method.md §6 default companion: the candidate whose sine (over all its samples) varies most;
    the first such candidate on a tie."""
    best_name, best_var = None, -math.inf
    for name, rows in candidates.items():
        sines = [math.sin(math.radians(v)) for row in rows for v in row]
        var = variance(sines)
        if var > best_var:
            best_name, best_var = name, var
    return best_name


# ---- §8 metrics ---------------------------------------------------------------------------------


def angular_difference(x: float, y: float) -> float:
    """Eq. 6: d = |x − y| mod 360; if d > 180 then 360 − d."""
    d = abs(float(x) - float(y)) % 360.0
    if d > 180.0:
        d = 360.0 - d
    return d


def rmsd(template, recording) -> float:
    squares = [angular_difference(a, b) ** 2 for a, b in zip(template, recording)]
    return math.sqrt(sum(squares) / len(squares))


def dtwn(template, recording, window: int | None = None) -> float:
    distance, _ = dtw(template, recording, angle_cost, window)
    return distance / (len(template) + len(recording))


def table1_statistics(values) -> dict | None:
    """Table 1 over the finite cells: max, min, mean, SD with n − 1 (as R's sd), median."""
    v = [float(x) for x in values if x is not None and math.isfinite(x)]
    if not v:
        return None
    n = len(v)
    mean = sum(v) / n
    sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (n - 1)) if n > 1 else 0.0
    return {"max": max(v), "min": min(v), "mean": mean, "sd": sd, "median": median(v)}


# ---- §7 flagging --------------------------------------------------------------------------------


def largest_step(signal) -> tuple[float, int]:
    """The largest |x[t+1] − x[t]| and its first t."""
    best, where = -1.0, -1
    for t in range(len(signal) - 1):
        step = abs(signal[t + 1] - signal[t])
        if step > best:
            best, where = step, t
    return best, where


def residual_jumps(rescaled, templates: dict, tolerance: float) -> tuple[list[int], list[str]]:
    """Recordings (after Alg. 2–3), and templates, with a step larger than τc somewhere."""
    recordings = [k for k, row in enumerate(rescaled) if largest_step(row)[0] > tolerance]
    methods = [method for method, curve in templates.items() if largest_step(curve)[0] > tolerance]
    return recordings, methods


def period_disagreement(rescaled) -> tuple[list[int], int, float]:
    """Recordings with a sample more than 180° from the per-sample median, the number of frames
    where that happens, and the largest distance to the median."""
    k_count, length = len(rescaled), len(rescaled[0])
    involved, frames, largest = set(), 0, 0.0
    for t in range(length):
        centre = median([rescaled[k][t] for k in range(k_count)])
        far_here = False
        for k in range(k_count):
            distance = abs(rescaled[k][t] - centre)
            largest = max(largest, distance)
            if distance > 180.0:
                involved.add(k)
                far_here = True
        frames += far_here
    return sorted(involved), frames, largest


def outliers(rmsd_per_recording, factor: float, floor: float) -> list[int]:
    """Recordings whose RMSD exceeds factor × the group's median RMSD and also the floor."""
    centre = median(rmsd_per_recording)
    return [k for k, value in enumerate(rmsd_per_recording) if value > factor * centre and value > floor]
