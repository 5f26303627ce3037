"""A take cut into occurrences of one template: a one-pass DTW over the whole take.

Every frame of the take is either matched to a frame j of the template or left to a *filler*
that stands for "no occurrence here". An occurrence runs through the template from its first
frame to its last; from take frame t to t + 1 its template frame stays (the take is slower), moves
on by one, or by two (faster); as soon as it has reached the template's last frame the next frame
may begin another occurrence at once (repetitions back to back) or go to the filler. Costs:

- a matched frame ‖x_t − τ_j‖² (the sum over joints of squared distances, as the pose DTW);
- a filler frame ``filler`` (so a stretch is cut as an occurrence only where it matches the
  template better than that, frame for frame);
- ``stay`` and ``skip`` added to those steps (a small price on every change of pace);
- ``penalty`` on every occurrence begun (positive: fewer occurrences; negative: more).

The take may begin and end inside an occurrence (a take started or stopped mid-repetition): its
first frame is a filler frame or any template frame, its last likewise. Each take frame counts
once whatever the warping, so two cuts of one take compare by their totals. Time n·m·d, memory n·(m + 1) step bytes: the take's length times
the template's, never the take's length squared.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["segment_take"]

STAY, STEP, SKIP, FROM_FILLER, FROM_END = 0, 1, 2, 3, 4  # how a template state was reached
FILLER_FROM_FILLER, FILLER_FROM_END = 0, 1  # how the filler state was reached
_INF = np.inf


@njit(nogil=True, cache=True)
def segment_take_kernel(x, template, filler, penalty, stay, skip, steps, phase, cost):
    """Fills steps (n, m + 1) int8, then phase (n,) int64 (template frame, −1 filler) and cost
    (n,) (each frame's local cost, ``filler`` on filler frames) along the best cut; returns its
    total. x (n, d), template (m, d) C-contiguous, m ≥ 2."""
    n, d = x.shape
    m = template.shape[0]
    prev = np.full(m, _INF)
    here = np.empty(m)
    local = np.empty(m)
    prev_filler = _INF
    for t in range(n):
        for j in range(m):
            s = 0.0
            for k in range(d):
                diff = x[t, k] - template[j, k]
                s += diff * diff
            local[j] = s
        end = prev[m - 1]
        if t == 0:
            for j in range(m):
                here[j] = local[j] + penalty
                steps[t, j] = FROM_FILLER
            filler_here = filler
            steps[t, m] = FILLER_FROM_FILLER
        else:
            # template frame 0: stay in it, or begin an occurrence after the filler or an occurrence's end
            best, how = prev[0] + stay, STAY
            if prev_filler + penalty < best:
                best, how = prev_filler + penalty, FROM_FILLER
            if end + penalty < best:
                best, how = end + penalty, FROM_END
            here[0] = local[0] + best
            steps[t, 0] = how
            for j in range(1, m):
                best, how = prev[j - 1], STEP
                if prev[j] + stay < best:
                    best, how = prev[j] + stay, STAY
                if j >= 2 and prev[j - 2] + skip < best:
                    best, how = prev[j - 2] + skip, SKIP
                here[j] = local[j] + best
                steps[t, j] = how
            if end < prev_filler:
                filler_here = filler + end
                steps[t, m] = FILLER_FROM_END
            else:
                filler_here = filler + prev_filler
                steps[t, m] = FILLER_FROM_FILLER
        for j in range(m):
            prev[j] = here[j]
        prev_filler = filler_here
    # walk back from the cheapest way to end: the filler or any template frame
    state, total = m, prev_filler
    for j in range(m):
        if prev[j] < total:
            state, total = j, prev[j]
    for t in range(n - 1, -1, -1):
        if state == m:
            phase[t] = -1
            cost[t] = filler
            state = m if steps[t, m] == FILLER_FROM_FILLER else m - 1
            continue
        phase[t] = state
        s = 0.0
        for k in range(d):
            diff = x[t, k] - template[state, k]
            s += diff * diff
        cost[t] = s
        how = steps[t, state]
        if t == 0:
            break
        if how == STAY:
            pass
        elif how == STEP:
            state -= 1
        elif how == SKIP:
            state -= 2
        elif how == FROM_FILLER:
            state = m
        else:
            state = m - 1
    return total


def segment_take(
    features, template, *, filler: float, penalty: float = 0.0, stay: float = 0.0, skip: float = 0.0
) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """The best cut of a take (n, d) into occurrences of a template (m, d) (module docstring).

    Returns (total cost, phase (n,) — each frame's template frame or −1 for the filler —, each
    frame's cost (n,), and the frames where an occurrence begins (k,) in order)."""
    x = np.ascontiguousarray(features, dtype=np.float64)
    tau = np.ascontiguousarray(template, dtype=np.float64)
    if x.ndim != 2 or tau.ndim != 2 or x.shape[1] != tau.shape[1] or not len(x) or len(tau) < 2:
        raise ValueError(f"need features (n, d) and a template (m ≥ 2, d); got {x.shape} and {tau.shape}")
    if not (np.isfinite(x).all() and np.isfinite(tau).all()):
        raise ValueError("features and template must be finite")
    for name, value in (("filler", filler), ("penalty", penalty), ("stay", stay), ("skip", skip)):
        if not np.isfinite(value):
            raise ValueError(f"{name} must be finite; got {value}")
    n, m = len(x), len(tau)
    steps = np.empty((n, m + 1), dtype=np.int8)
    phase = np.empty(n, dtype=np.int64)
    cost = np.empty(n)
    total = segment_take_kernel(x, tau, float(filler), float(penalty), float(stay), float(skip), steps, phase, cost)
    begins = np.flatnonzero(_begins(phase, steps, m))
    return float(total), phase, cost, begins


def _begins(phase: np.ndarray, steps: np.ndarray, m: int) -> np.ndarray:
    """True where the best cut begins an occurrence: frame 0 of the template reached from the
    filler or from an occurrence's end (not by staying in it), or the take's first frame inside
    an occurrence."""
    at_start = phase == 0
    how = steps[np.arange(len(phase)), np.where(at_start, 0, m)]
    out = at_start & ((how == FROM_FILLER) | (how == FROM_END))
    out[0] = phase[0] >= 0
    return out
