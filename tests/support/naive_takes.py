"""Plain references for the take kernels (kernels/take_lags.py, kernels/take_segments.py):
the lag profile by its definition, and the best cut of a tiny take by trying every way to cut it."""

from __future__ import annotations

import itertools

import numpy as np


def lag_profile(x, max_lag: int) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    return np.array(
        [np.mean([np.sum((x[t] - x[t + lag]) ** 2) for t in range(len(x) - lag)]) for lag in range(max_lag + 1)]
    )


def allowed(previous: int, current: int, m: int) -> bool:
    """May frame t be in state ``current`` (−1 filler, else a template frame) after ``previous``?"""
    if previous == -1:
        return current in (-1, 0)
    if previous == m - 1 and current in (-1, 0):
        return True
    return current - previous in (0, 1, 2)


def cut_cost(phase, x, template, filler, penalty, stay, skip) -> float:
    """The cost of one way to cut (module docstring of take_segments), or inf if it is no cut."""
    m = len(template)
    total = 0.0
    for t, state in enumerate(phase):
        total += filler if state == -1 else float(np.sum((x[t] - template[state]) ** 2))
        if t == 0:  # the take may begin inside an occurrence (and end inside one)
            total += penalty if state >= 0 else 0.0
            continue
        before = phase[t - 1]
        if not allowed(before, state, m):
            return np.inf
        if state == 0 and (before == -1 or (before == m - 1 and m > 1)):
            total += penalty  # an occurrence begins
        elif state != -1 and state == before:
            total += stay
        elif state != -1 and state - before == 2:
            total += skip
    return total


def best_cut(x, template, filler, penalty=0.0, stay=0.0, skip=0.0) -> float:
    """The least cost over every sequence of states (exponential: tiny takes only)."""
    m = len(template)
    return min(
        cut_cost(phase, x, template, filler, penalty, stay, skip)
        for phase in itertools.product(range(-1, m), repeat=len(x))
    )
