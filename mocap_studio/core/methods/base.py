"""What an averaging method is: one object that every layer reads its facts from.

An :class:`AveragingMethod` carries its key, its labels, its colour, its twin in the other space,
its natural 3D measure (docs/method.md §13) and its implementation, a *planner*: it turns a
preprocessed group (:class:`~mocap_studio.core.preprocessing.PreparedGroup`) and the averaging
parameters into independent tasks, and the engine queues the tasks of every chosen method on
the shared pool at once, so both cores stay busy to the end. The paper's methods plan one task
per channel (:func:`per_channel`); a method that averages whole joints or the whole body (one
time warp for every joint) plans one task that yields the curves of many channels at once, and
may give the whole template's motion with them (the rotation-space methods average every joint,
whatever the channel set).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

MEASURES_3D = ("aligned", "plain")  # docs/method.md §13: along the pose DTW path, or frame against frame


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


Planner = Callable[..., list[Task]]  # (PreparedGroup, AveragingParameters) -> the tasks


@dataclass(frozen=True)
class AveragingMethod:
    key: str  # as typed on the command line and saved in sessions: "la"
    label: str  # legends and forms: "LA (Kalman)"
    short_label: str  # table heads and the name above a template in 3D: "LA"
    colour: str  # "#rrggbb", the same in the plots, the 3D view and every legend
    plan: Planner
    natural_measure: str = "aligned"  # the 3D measure it is judged by: "plain" without a time warp
    twin: str | None = None  # the method that averages the same way in the other space (la <-> la-rot)
    paper: bool = False  # the paper's: docs/method.md §7's channel rules judge it, LCAC repairs it,
    # Table 1 reports it, and its twin stands beside it for the 3D flag rule
    rotation_space: bool = False  # averages whole joint rotations (docs/method.md §12): it needs the
    # recordings as rotations and writes every joint of the template

    def __post_init__(self):
        if self.natural_measure not in MEASURES_3D:
            raise ValueError(f"{self.key}: a natural 3D measure is one of {', '.join(MEASURES_3D)}")
        if self.paper and self.twin is None:
            raise ValueError(f"{self.key}: a paper method has a rotation-space twin")


def per_channel(average_channel: Callable[..., tuple]) -> Planner:
    """A planner for a method that averages each channel on its own: ``average_channel(rescaled
    (K, L), parameters) -> (curve, variance or None)``, one task per channel."""

    def plan(prepared, parameters) -> list[Task]:
        return [
            Task((channel,), _one_channel, (average_channel, channel, prepared.stages[channel].rescaled, parameters))
            for channel in prepared.channels
        ]

    return plan


def _one_channel(average_channel, channel: str, rescaled: np.ndarray, parameters) -> MethodOutput:
    curve, variance = average_channel(rescaled, parameters)
    return MethodOutput({channel: curve}, {} if variance is None else {channel: variance})
