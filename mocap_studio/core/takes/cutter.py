"""Cut a continuous take into its repetitions (docs/method.md, Cutting takes into repetitions).

``cut_take(take)`` finds how many repetitions of one technique the take holds and where each
starts and ends; ``count=N`` fixes their number; ``template=`` (a recording of the technique, or
``group_template`` of a group of them) finds that technique's occurrences in a longer, mixed
take and leaves the rest. Three stages:

1. **Search** at a reduced rate (``features``): the repetition found in the take itself
   (``discovery``: self-similarity over whole-body pose features, refined as a medoid) or the
   template given; then the one-pass DTW of the take against it (``occurrences``), which cuts the
   take into occurrences back to back or with frames of no repetition between them.
2. **Settle** at the take's own rate: every boundary moves to the slowest frame of the smoothed
   whole-body speed within ``settle_radius`` of where the search put it. Repetitions back to back
   share their boundary frame (the last frame of one is the first of the next, as a lab cuts).
3. **Confidence**: 1 − (the repetition's RMS distance to the template ÷ the RMS distance between
   two unrelated frames of the take), in 0..1.

Bad input is a :class:`TakeError` saying what was found: a take shorter than ``shortest_take``,
one that hardly moves, one with no repeated movement or a single one, a count the take cannot
hold, a template of another skeleton, a template with no occurrence.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...kernels.pose import pose_dtw_distance
from ..recording import Recording
from .cuts import Repetition, TakeCuts, TakeError
from .discovery import counted_structure, discover_template, repeated_structure
from .features import TakeSignals, reduce_rate, search_factor, take_signals
from .occurrences import Segmentation, find_occurrences, occurrences_with_count
from .parameters import CutParameters

__all__ = ["CutParameters", "TakeTemplate", "cut_take", "group_template"]

DEFAULTS = CutParameters()
_MOVING = 0.25  # a movement: whole-body speed above this fraction of the take's fast speed


@dataclass(frozen=True)
class TakeTemplate:
    """What occurrences are looked for: a recording of the technique, and what it is called."""

    recording: Recording
    name: str


def group_template(recordings: Sequence[Recording], name: str, parameters: CutParameters = DEFAULTS) -> TakeTemplate:
    """The medoid of a group's recordings (the one with the least DTW distance to the others,
    over the cutter's pose features at the search rate)."""
    recordings = list(recordings)
    if not recordings:
        raise TakeError("the group holds no recordings", name)
    pieces = []
    for recording in recordings:
        signals = take_signals(recording, parameters.speed_smoothing)
        pieces.append(reduce_rate(signals.features, search_factor(recording.frame_time, parameters.search_rate)))
    k = len(pieces)
    distance = np.zeros((k, k))
    for a in range(k):
        for b in range(a + 1, k):
            distance[a, b] = distance[b, a] = pose_dtw_distance(pieces[a], pieces[b]) / (
                len(pieces[a]) + len(pieces[b])
            )
    medoid = recordings[int(np.argmin(distance.sum(axis=1)))]
    return TakeTemplate(medoid, f"{name} (its medoid {medoid.name})")


def _check_take(take: Recording, signals: TakeSignals, parameters: CutParameters) -> None:
    if take.duration < parameters.shortest_take:
        raise TakeError(
            f"the take lasts {take.duration:.2f} s ({take.frames} frames): cutting needs at least "
            f"{parameters.shortest_take:g} s",
            take.source,
        )
    x = signals.features
    joints = signals.joints
    extent = float(np.sqrt(((x - x.mean(axis=0)) ** 2).sum(axis=1).mean() / joints))
    body = float(np.sqrt((x**2).sum(axis=1).mean() / joints))
    if extent < parameters.still_level * body:
        raise TakeError(
            f"the body hardly moves in the take: its joints move {extent:.2g} length units from their mean "
            f"(RMS), {extent / body:.1%} of the body's size, over {take.duration:.1f} s; nothing to cut",
            take.source,
        )


def _movements(speed: np.ndarray, frame_time: float, shortest: float) -> list[tuple[int, int]]:
    """Stretches of at least ``shortest`` seconds where the body moves fast (``_MOVING``)."""
    fast = float(np.percentile(speed, 95))
    moving = np.concatenate([[False], speed > _MOVING * fast, [False]])
    edges = np.flatnonzero(np.diff(moving.astype(np.int8)))
    runs = list(zip(edges[::2], edges[1::2] - 1))
    return [(int(a), int(b)) for a, b in runs if (b - a + 1) * frame_time >= shortest]


def _no_structure(
    take: Recording, signals: TakeSignals, structure, rate: float, parameters: CutParameters
) -> TakeError:
    movements = _movements(signals.speed, take.frame_time, parameters.shortest_repetition)
    margin = int(round(parameters.shortest_repetition / take.frame_time))
    between_rests = len(movements) == 1 and movements[0][0] >= margin and movements[0][1] < take.frames - margin
    if between_rests:
        a, b = movements[0]
        return TakeError(
            f"the take holds one repetition only: one movement of {(b - a + 1) * take.frame_time:.2f} s "
            f"(from {a * take.frame_time:.2f} s) between rests; cutting needs two or more",
            take.source,
        )
    return TakeError(
        f"no repeated movement in the take: it is never much more like itself a while later than two "
        f"unrelated moments are (closest at {structure.dip_lag / rate:.2f} s later: {structure.dip:.2f} of "
        f"the unrelated distance; a repetition needs {parameters.structure_level:g} or less)",
        take.source,
    )


def _template_features(template: TakeTemplate, take: Recording, parameters: CutParameters) -> np.ndarray:
    difference = take.skeleton.first_difference(template.recording.skeleton)
    if difference is not None:
        raise TakeError(f"the template {template.name} has another skeleton than the take: {difference}", take.source)
    signals = take_signals(template.recording, parameters.speed_smoothing)
    x = reduce_rate(signals.features, search_factor(template.recording.frame_time, parameters.search_rate))
    if len(x) < 2:
        raise TakeError(f"the template {template.name} is too short to look for ({template.recording.frames} frames)")
    return x


def _settle(estimate: int, speed: np.ndarray, radius: int, flat: float) -> int:
    """Where the body is slowest within ``radius`` of the estimate: the slowest frame, or, when
    the body rests there (frames as slow within ``flat`` of the window's speed range on both
    sides of it), the middle of that rest. The take's own ends stay where they are."""
    n = len(speed)
    if estimate <= 0:
        return 0
    if estimate >= n - 1:
        return n - 1
    low, high = max(0, estimate - radius), min(n - 1, estimate + radius)
    window = speed[low : high + 1]
    slowest = low + int(np.argmin(window))
    level = speed[slowest] + flat * (window.max() - speed[slowest])
    first = last = slowest
    while first > max(0, slowest - 4 * radius) and speed[first - 1] <= level:
        first -= 1
    while last < min(n - 1, slowest + 4 * radius) and speed[last + 1] <= level:
        last += 1
    return (first + last) // 2


def _settled(cut: Segmentation, factor: int, speed: np.ndarray, radius: int, flat: float) -> list[tuple[int, int]]:
    """Full-rate (first, last) of every occurrence, each boundary at its slowest frame nearby."""
    n = len(speed)
    out: list[list[int]] = []
    for k, o in enumerate(cut.occurrences):
        if k > 0 and cut.back_to_back(k - 1):
            first = out[-1][1]  # shared with the previous repetition's last frame
        else:
            first = _settle(min(o.first * factor, n - 1), speed, radius, flat)
        if cut.back_to_back(k):
            last = _settle(min(cut.occurrences[k + 1].first * factor, n - 1), speed, radius, flat)
        else:
            last = _settle(min((o.last + 1) * factor - 1, n - 1), speed, radius, flat)
        if out:
            first = max(first, out[-1][1])
        out.append([first, max(last, first + 1)])
    return [(a, min(b, n - 1)) for a, b in out]


def _search_template(
    take: Recording,
    signals: TakeSignals,
    x: np.ndarray,
    factor: int,
    template: TakeTemplate | None,
    count: int | None,
    parameters: CutParameters,
) -> tuple[np.ndarray, float]:
    """The template to cut with, at the search rate, and the filler cost that goes with it."""
    rate = 1.0 / (take.frame_time * factor)
    if template is None:
        if count is not None and count >= 1:
            structure = counted_structure(x, count, parameters)
        else:
            structure = repeated_structure(x, rate, parameters)
        if structure.period is None:
            raise _no_structure(take, signals, structure, rate, parameters)
        discovery = discover_template(x, reduce_rate(signals.speed, factor), structure, parameters)
        return discovery.template, discovery.filler
    tau = _template_features(template, take, parameters)
    if len(tau) > len(x):
        raise TakeError(
            f"the template {template.name} ({template.recording.duration:.2f} s) is longer than the take "
            f"({take.duration:.2f} s)",
            take.source,
        )
    extent2 = float(((tau - tau.mean(axis=0)) ** 2).sum(axis=1).mean())
    return tau, parameters.template_level**2 * extent2


def _check_count(
    count: int, take: Recording, x: np.ndarray, typical: int | None, rate: float, parameters: CutParameters
) -> None:
    """A count the take can hold: repetitions at least half as long as the typical one (the
    template's, or the period the take repeats at), or than the shortest looked for."""
    if count < 1:
        raise TakeError(f"--count must be 1 or more; got {count}", take.source)
    if typical:
        capacity, why = len(x) // max(1, -(-typical // 2)), f"with repetitions of about {typical / rate:.2f} s"
    else:
        shortest = max(1, int(np.ceil(parameters.shortest_repetition * rate)))
        capacity, why = len(x) // shortest, f"with none shorter than {parameters.shortest_repetition:g} s"
    if count > capacity:
        raise TakeError(
            f"--count {count} is more than the take holds: {take.duration:.1f} s {why} holds at most {capacity}"
            + (" (each at least half as long as the typical one)" if typical else ""),
            take.source,
        )


def cut_take(
    take: Recording,
    *,
    count: int | None = None,
    template: TakeTemplate | None = None,
    parameters: CutParameters = DEFAULTS,
) -> TakeCuts:
    """The take's repetitions (module docstring)."""
    signals = take_signals(take, parameters.speed_smoothing)
    _check_take(take, signals, parameters)
    factor = search_factor(take.frame_time, parameters.search_rate)
    rate = 1.0 / (take.frame_time * factor)
    x = reduce_rate(signals.features, factor)
    background = 2.0 * float(x.var(axis=0).sum())
    if count is not None:
        typical = len(_template_features(template, take, parameters)) if template is not None else None
        _check_count(count, take, x, typical or repeated_structure(x, rate, parameters).period, rate, parameters)
    tau, filler = _search_template(take, signals, x, factor, template, count, parameters)
    if count is not None:
        cut = occurrences_with_count(x, tau, count, filler=filler, scale=background)
    else:
        cut = find_occurrences(x, tau, filler=filler)
    if template is not None and not cut.occurrences:
        raise TakeError(f"no occurrence of {template.name} in the take", take.source)
    if template is None and count is None and len(cut.occurrences) < 2:
        raise _no_structure(take, signals, repeated_structure(x, rate, parameters), rate, parameters)
    radius = max(0, int(round(parameters.settle_radius / take.frame_time)))
    spans = _settled(cut, factor, signals.speed, radius, parameters.rest_flatness)
    repetitions = tuple(
        Repetition(
            a, b, float(np.clip(1.0 - np.sqrt(o.cost / background), 0.0, 1.0)), float(np.sqrt(o.cost / signals.joints))
        )
        for (a, b), o in zip(spans, cut.occurrences)
    )
    return TakeCuts(
        repetitions=repetitions,
        frames=take.frames,
        frame_time=take.frame_time,
        method="template" if template is not None else "count" if count is not None else "repetitions",
        template_frames=len(tau) * factor,
        period=len(tau) / rate,
        parameters=parameters.to_json() | {"search_factor": factor, "filler": filler},
    )
