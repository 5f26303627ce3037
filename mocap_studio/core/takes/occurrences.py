"""Occurrences of one template in a take, at the search rate: the one-pass DTW of
``kernels/take_segments`` read back as spans, and a count forced on it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...kernels.take_segments import segment_take

__all__ = ["Occurrence", "Segmentation", "find_occurrences", "occurrences_with_count"]

_COUNT_ROUNDS = 48  # halvings of the per-occurrence price when a count is asked for
PARTIAL_COVERAGE = 0.5  # a take that begins or ends mid-repetition: that part counts if it holds this much of it


@dataclass(frozen=True)
class Occurrence:
    first: int  # first search frame
    last: int  # last search frame, inclusive
    cost: float  # mean squared feature distance per frame along the alignment

    @property
    def frames(self) -> int:
        return self.last - self.first + 1


@dataclass(frozen=True)
class Segmentation:
    occurrences: tuple[Occurrence, ...]
    phase: np.ndarray  # (n,) template frame of every search frame, −1 where no occurrence is

    def back_to_back(self, k: int) -> bool:
        """Whether occurrence k + 1 begins right after occurrence k ends."""
        return k + 1 < len(self.occurrences) and self.occurrences[k + 1].first == self.occurrences[k].last + 1


def _spans(phase: np.ndarray, cost: np.ndarray, begins: np.ndarray, m: int) -> tuple[Occurrence, ...]:
    """The occurrences of a cut; one the take begins or ends inside is kept when it holds at
    least ``PARTIAL_COVERAGE`` of the template (its frames are left to no repetition otherwise)."""
    out = []
    filler = np.flatnonzero(phase < 0)
    for k, first in enumerate(begins):
        stop = begins[k + 1] if k + 1 < len(begins) else len(phase)
        after = filler[np.searchsorted(filler, first) :]
        if after.size and after[0] < stop:
            stop = int(after[0])
        covered = (phase[stop - 1] - phase[first] + 1) / m
        if covered < PARTIAL_COVERAGE:
            phase[first:stop] = -1
            continue
        out.append(Occurrence(int(first), int(stop - 1), float(cost[first:stop].mean())))
    return tuple(out)


def find_occurrences(features, template, *, filler: float, penalty: float = 0.0) -> Segmentation:
    """Every occurrence of the template in the take's features where matching beats ``filler``
    per frame."""
    _, phase, cost, begins = segment_take(features, template, filler=filler, penalty=penalty)
    return Segmentation(_spans(phase, cost, begins, len(template)), phase)


def occurrences_with_count(features, template, count: int, *, filler: float, scale: float) -> Segmentation:
    """Exactly ``count`` occurrences: the price of beginning one is searched for (halving an
    interval of ± ``scale``·template length) until the best cut has that many. When no price
    gives exactly that many (two occurrences appear at once), the nearest cut with more is
    taken and its worst-matching occurrences are dropped; ``None``-free: always returns."""
    template = np.asarray(template)
    bound = abs(scale) * len(template) + 1.0
    low, high = -bound, bound  # a price of `low` gives the most occurrences, `high` the fewest
    best_more = None
    for _ in range(_COUNT_ROUNDS):
        price = 0.5 * (low + high)
        cut = find_occurrences(features, template, filler=filler, penalty=price)
        found = len(cut.occurrences)
        if found == count:
            return cut
        if found > count:
            best_more = cut
            low = price
        else:
            high = price
    if best_more is None:
        best_more = find_occurrences(features, template, filler=filler, penalty=-bound)
    keep = sorted(sorted(best_more.occurrences, key=lambda o: o.cost)[:count], key=lambda o: o.first)
    phase = np.full(len(best_more.phase), -1)
    for occurrence in keep:
        phase[occurrence.first : occurrence.last + 1] = best_more.phase[occurrence.first : occurrence.last + 1]
    return Segmentation(tuple(keep), phase)
