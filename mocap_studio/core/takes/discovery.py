"""The repetition a take is made of, found in the take itself (no template given).

1. **Period**: the lag profile of the search-rate features (``kernels/take_lags``: how unlike
   the take is to itself ℓ frames later, for every ℓ up to the longest repetition) dips where the
   take repeats; its depth (÷ the distance between unrelated frames) says whether anything
   repeats at all, and the period is the first dip deep enough (the deepest may be two periods).
   With the count given, the period is the deepest dip near the take's length ÷ count, or that
   length itself (``counted_structure``): the count says how often the repetitions come even
   when they differ too much for the profile to dip.
2. **Seed**: the stretch of one period that is most like the stretch one period later (a
   matrix-profile motif at the period's lag).
3. **Refinement**: cut the take into occurrences of the template (``occurrences``), take the
   medoid occurrence (least DTW distance to the others) as the next template; a few passes.
4. **Phase**: a template found this way starts anywhere in the cycle. The cycle's whole-body
   speed, averaged over every occurrence phase by phase, shows where the body rests; a
   repetition starts at the rest that leads into the cycle's most vigorous movement (an elbow
   strike that pauses, then returns slowly to the guard, starts before the strike, not before the
   return), the longer rest where two movements are alike (a stance: down, then up). The template is turned to start there (the stretch of the take from that phase of
   one occurrence to the same phase of the next), so every repetition starts and ends at rest.
5. **Average**: the final template is the mean of every occurrence aligned to it (one DBA
   update), so no repetition is measured against itself; the take is cut once more with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...kernels.pose import pose_dtw_distance
from ...kernels.take_lags import lag_profile
from .occurrences import Segmentation, find_occurrences
from .parameters import CutParameters

__all__ = ["Discovery", "Structure", "counted_structure", "discover_template", "repeated_structure"]

_MEDOID_CANDIDATES = 15  # occurrences nearest the median length that the medoid is chosen among


@dataclass(frozen=True)
class Structure:
    period: int | None  # search frames; None: nothing repeats
    dip: float  # the lag profile's lowest value ÷ the background (1 = unrelated frames)
    dip_lag: int  # where that lowest value is
    background: float  # mean squared distance between unrelated frames (twice the total variance)


@dataclass(frozen=True)
class Discovery:
    template: np.ndarray  # (m, d) search-rate features of the repetition
    segmentation: Segmentation
    filler: float  # the filler cost the final cut used


def repeated_structure(x: np.ndarray, rate: float, parameters: CutParameters) -> Structure:
    """The take's period from its lag profile (module docstring, step 1)."""
    n = len(x)
    background = 2.0 * float(x.var(axis=0).sum())
    shortest = max(2, int(np.ceil(parameters.shortest_repetition * rate)))
    longest = min(n // 2, int(parameters.longest_repetition * rate))
    if longest <= shortest or background <= 0.0:
        return Structure(None, 1.0, 0, background)
    a = lag_profile(x, longest + 1) / background
    lags = np.arange(shortest, longest + 1)
    minima = lags[(a[lags] <= a[lags - 1]) & (a[lags] < a[lags + 1])]
    dip_lag = int(lags[np.argmin(a[lags])])
    dip = float(a[dip_lag])
    if not minima.size or float(a[minima].min()) > parameters.structure_level:
        return Structure(None, dip, dip_lag, background)
    period = int(minima[a[minima] <= parameters.structure_level][0])
    return Structure(period, float(a[period]), dip_lag, background)


def counted_structure(x: np.ndarray, count: int, parameters: CutParameters) -> Structure:
    """The period when the count is given: the deepest dip of the lag profile within ±40 % of
    the take's length ÷ count, or that length itself where the profile has no dip there (the
    repetitions differ too much for it: the count says how often they come)."""
    n = len(x)
    background = 2.0 * float(x.var(axis=0).sum())
    expected = n / max(1, count)
    low, high = max(2, int(0.6 * expected)), min(n - 2, int(np.ceil(1.4 * expected)))
    if high <= low or background <= 0.0:
        return Structure(max(2, min(n - 1, int(round(expected)))), 1.0, 0, background)
    a = lag_profile(x, high + 1) / background
    lags = np.arange(low, high + 1)
    minima = lags[(a[lags] <= a[lags - 1]) & (a[lags] < a[lags + 1])]
    period = int(minima[np.argmin(a[minima])]) if minima.size else max(2, int(round(expected)))
    return Structure(period, float(a[period]), period, background)


def _seed(x: np.ndarray, period: int) -> np.ndarray:
    """The period-long stretch most like the one a period later (step 2)."""
    lagged = np.sum((x[:-period] - x[period:]) ** 2, axis=1)
    window = np.convolve(lagged, np.ones(period), mode="valid")
    start = int(np.argmin(window))
    return x[start : start + period]


def _medoid(x: np.ndarray, cut: Segmentation) -> np.ndarray | None:
    inner = [o for o in cut.occurrences if o.first > 0 and o.last < len(x) - 1] or list(cut.occurrences)
    if len(inner) < 2:
        return None
    median = np.median([o.frames for o in inner])
    chosen = sorted(inner, key=lambda o: abs(o.frames - median))[:_MEDOID_CANDIDATES]
    pieces = [x[o.first : o.last + 1] for o in chosen]
    k = len(pieces)
    distance = np.zeros((k, k))
    for a in range(k):
        for b in range(a + 1, k):
            distance[a, b] = distance[b, a] = pose_dtw_distance(pieces[a], pieces[b]) / (
                len(pieces[a]) + len(pieces[b])
            )
    return pieces[int(np.argmin(distance.sum(axis=1)))]


def _phase_speed(cut: Segmentation, speed: np.ndarray, m: int) -> np.ndarray:
    """(m,) mean whole-body speed at every template frame over the occurrences (gaps filled
    from the neighbours where a frame was skipped everywhere)."""
    inside = cut.phase >= 0
    total = np.bincount(cut.phase[inside], weights=speed[inside], minlength=m)
    count = np.bincount(cut.phase[inside], minlength=m)
    seen = count > 0
    if not seen.any():
        return np.zeros(m)
    return np.interp(np.arange(m), np.flatnonzero(seen), total[seen] / count[seen])


def _turned(x: np.ndarray, cut: Segmentation, start_phase: int) -> np.ndarray | None:
    """The take from ``start_phase`` of one occurrence to the same phase of the next (step 4):
    of the best-matching occurrence that has another right after it."""
    pairs = [k for k in range(len(cut.occurrences)) if cut.back_to_back(k)]
    if not pairs:
        return None
    k = min(pairs, key=lambda i: cut.occurrences[i].cost)
    this, following = cut.occurrences[k], cut.occurrences[k + 1]

    def at_phase(o) -> int:
        frames = np.flatnonzero(cut.phase[o.first : o.last + 1] >= start_phase)
        return o.first + int(frames[0]) if frames.size else o.last

    a, b = at_phase(this), at_phase(following)
    return x[a:b] if b - a >= 2 else None


def _phase_mean(x: np.ndarray, cut: Segmentation, m: int) -> np.ndarray:
    """(m, d) the mean of every occurrence's frames aligned to each template frame (one DBA
    update over the cut's own alignment): a template that is no single occurrence."""
    inside = cut.phase >= 0
    count = np.bincount(cut.phase[inside], minlength=m)
    total = np.zeros((m, x.shape[1]))
    np.add.at(total, cut.phase[inside], x[inside])
    seen = np.flatnonzero(count > 0)
    mean = total[seen] / count[seen, None]
    return np.stack([np.interp(np.arange(m), seen, mean[:, k]) for k in range(x.shape[1])], axis=1)


def _start_phase(phase_speed: np.ndarray, rest_level: float) -> int:
    """Where in the cycle a repetition starts (step 4): at the rest that leads into the cycle's
    most vigorous movement, the longer rest between two movements alike. Rests are the cycle's
    dips of speed below ``rest_level`` of its range (the slowest frame when none is); the movement
    after a rest runs to the next rest, and its vigour is its peak speed (0..1 of the range); a
    rest's length as a fraction of the cycle is added to it."""
    m = len(phase_speed)
    low, high = float(phase_speed.min()), float(phase_speed.max())
    if high <= low:
        return 0
    s = (phase_speed - low) / (high - low)
    before, after = np.roll(s, 1), np.roll(s, -1)
    rests = np.flatnonzero((s <= before) & (s <= after) & (s < rest_level))
    if rests.size < 2:
        return int(np.argmin(s))
    score = []
    for k, rest in enumerate(rests):
        following = rests[(k + 1) % len(rests)]
        span = (following - rest) % m or m
        vigour = float(s[(rest + np.arange(span + 1)) % m].max())
        score.append(vigour + _rest_width(s, rest, rest_level) / m)
    return int(rests[int(np.argmax(score))])


def _rest_width(s: np.ndarray, rest: int, level: float) -> int:
    """How many template frames around a rest stay below the rest level (circularly)."""
    m = len(s)
    width = 1
    for direction in (1, -1):
        k = 1
        while k < m and s[(rest + direction * k) % m] < level:
            k += 1
            width += 1
    return min(width, m)


def discover_template(x: np.ndarray, speed: np.ndarray, structure: Structure, parameters: CutParameters) -> Discovery:
    """Steps 2–5 of the module docstring on search-rate features x and speed."""
    filler = parameters.filler_level * structure.background
    template = _seed(x, structure.period)
    cut = find_occurrences(x, template, filler=filler)
    for _ in range(parameters.passes):
        medoid = _medoid(x, cut)
        if medoid is None:
            break
        template = medoid
        cut = find_occurrences(x, template, filler=filler)
    slowest = _start_phase(_phase_speed(cut, speed, len(template)), parameters.rest_level)
    if 0 < slowest < len(template) - 1:
        turned = _turned(x, cut, slowest)
        if turned is not None:
            template = turned
            cut = find_occurrences(x, template, filler=filler)
            medoid = _medoid(x, cut)
            if medoid is not None:
                template = medoid
                cut = find_occurrences(x, template, filler=filler)
    if cut.occurrences:
        template = _phase_mean(x, cut, len(template))
        cut = find_occurrences(x, template, filler=filler)
    return Discovery(np.ascontiguousarray(template), cut, filler)
