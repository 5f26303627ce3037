"""What an averaging method is, and the registry that knows them by name.

A method turns a preprocessed group (:class:`~mocap_studio.core.preprocessing.PreparedGroup`)
into template curves. It does not run anything itself: it *plans* independent tasks, and the
engine queues the tasks of every chosen method on the shared pool at once, so both cores stay
busy to the end. The paper's methods plan one task per channel (:func:`per_channel`); a method
that averages whole joints or the whole body (one time warp for every joint) plans one task that
yields the curves of many channels at once, and may give the whole template's motion with them
(the rotation-space methods average every joint, whatever the channel set).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..parameters import AveragingParameters
    from ..preprocessing import PreparedGroup


@dataclass
class MethodOutput:
    """Template curves of one task: channel -> (L,) degrees, unwrapped as the rescaled stage is
    (the metrics and plots compare them with it), plus a variance per channel where the method
    estimates one (LA's smoothed state variance, drawn as the ±2 sd band)."""

    curves: dict[str, np.ndarray]
    variances: dict[str, np.ndarray] = field(default_factory=dict)
    motion: np.ndarray | None = None  # (L, every channel of the file), unwrapped: the whole template
    # of a method that averages every joint (without it: the averaged channels over the per-frame
    # circular mean of the others, docs/method.md §2)
    details: dict = field(default_factory=dict)  # what a report may say about the run (JSON values)


@dataclass(frozen=True)
class Task:
    """One independent piece of a method's work: ``function(*arguments)`` -> MethodOutput."""

    channels: tuple[str, ...]  # the channels whose curves it yields (progress counts them)
    function: Callable[..., MethodOutput]
    arguments: tuple


Planner = Callable[["PreparedGroup", "AveragingParameters"], list[Task]]


@dataclass(frozen=True)
class AveragingMethod:
    name: str  # as typed on the command line and saved in sessions: "la"
    label: str  # as shown in legends: "LA (Kalman)"
    plan: Planner


_REGISTRY: dict[str, AveragingMethod] = {}


def register(method: AveragingMethod) -> AveragingMethod:
    if method.name in _REGISTRY:
        raise ValueError(f"an averaging method {method.name!r} is registered already")
    _REGISTRY[method.name] = method
    return method


def registered() -> dict[str, AveragingMethod]:
    return dict(_REGISTRY)


def per_channel(average_channel: Callable[[np.ndarray, AveragingParameters], tuple]) -> Planner:
    """A planner for a method that averages each channel on its own: ``average_channel(rescaled
    (K, L), parameters) -> (curve, variance or None)``, one task per channel."""

    def plan(prepared: PreparedGroup, parameters: AveragingParameters) -> list[Task]:
        return [
            Task((channel,), _one_channel, (average_channel, channel, prepared.stages[channel].rescaled, parameters))
            for channel in prepared.channels
        ]

    return plan


def _one_channel(average_channel, channel: str, rescaled: np.ndarray, parameters) -> MethodOutput:
    curve, variance = average_channel(rescaled, parameters)
    return MethodOutput({channel: curve}, {} if variance is None else {channel: variance})
