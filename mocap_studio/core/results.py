"""What averaging a group produces: templates, stages, metrics, flags and the edits on them.

These types are the contract between the engine and everything that shows or saves its work
(the CLI report, the review workspace, the 3D viewer, recognition). A result keeps its templates
as averaged (``unedited_*``) and its current, edited state (``curves``, ``metrics``,
``flag_choices``), which :func:`mocap_studio.core.edits.apply_edits` rebuilds from a list of
edits; ``applied`` records every edit in place with what it changed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from .angles import wrap
from .methods import METHOD_LABELS, METHODS
from .parameters import AveragingParameters
from .preprocessing import ChannelStages
from .recording import Recording

if TYPE_CHECKING:
    from .edits import Edit, EditRecord

# AveragingParameters and the method names have their own homes (parameters.py, methods/);
# they are re-exported here because every reader of a result needs them
__all__ = ["METHODS", "METHOD_LABELS", "AveragingParameters", "ChannelMetrics", "Flag", "FlagChoice", "GroupResult"]


@dataclass(frozen=True)
class ChannelMetrics:
    """Template vs each preprocessed recording (SPEC §8); the group value is the mean."""

    rmsd: float
    dtwn: float
    rmsd_per_recording: np.ndarray  # (K,)
    dtwn_per_recording: np.ndarray  # (K,)

    def to_json(self) -> dict:
        return {"rmsd": self.rmsd, "dtwn": self.dtwn}


@dataclass(frozen=True)
class Flag:
    channel: str
    kind: str  # "residual_jump" | "period_disagreement" | "outlier" | "manual"
    reason: str  # one sentence a user can read
    recordings: tuple[int, ...] = ()  # indices into GroupResult.recording_names
    method: str | None = None  # the template involved, if any

    def to_json(self, names: list[str] | None = None) -> dict:
        return {
            "channel": self.channel,
            "kind": self.kind,
            "reason": self.reason,
            "recordings": [names[i] if names else i for i in self.recordings],
            "method": self.method,
        }


class FlagChoice(str, Enum):
    """The expert's choice for a channel's flag: by hand either way, or the rules' (SPEC §7)."""

    AUTOMATIC = "automatic"
    FLAGGED = "flagged"  # flagged by hand, whatever the rules say
    UNFLAGGED = "unflagged"  # unflagged by hand, even an automatic flag

    @classmethod
    def from_bool(cls, flagged: bool | None) -> "FlagChoice":
        return {True: cls.FLAGGED, False: cls.UNFLAGGED, None: cls.AUTOMATIC}[flagged]

    def decide(self, automatic: bool) -> bool:
        return automatic if self is FlagChoice.AUTOMATIC else self is FlagChoice.FLAGGED


@dataclass
class GroupResult:
    group_path: str
    parameters: AveragingParameters
    recording_names: list[str]  # X1..XK in this order
    frame_time: float
    frames: int  # L, the longest recording's frame count
    channels: list[str]  # the averaged (rotation) channels of the chosen set
    stages: dict[str, ChannelStages]  # channel -> raw / corrected / rescaled (K, L)
    sources: list[Recording]  # each recording resampled to L frames (raw values): shared time axis
    unedited_curves: dict[str, dict[str, np.ndarray]]  # method -> channel -> (L,) template as averaged
    unedited_metrics: dict[str, dict[str, ChannelMetrics]]  # method -> channel -> its metrics
    variances: dict[str, dict[str, np.ndarray]]  # method -> channel -> (L,) where the method has one
    flags: list[Flag] = field(default_factory=list)  # automatic (SPEC §7)
    automatic_edits: tuple["Edit", ...] = ()  # made by the parameters (lcac = flagged), before the expert's
    warnings: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    skeleton_template: Recording | None = None  # first recording: skeleton and offsets for templates
    base_motion: np.ndarray | None = None  # (L, channels) non-averaged columns of the templates
    # the edited state, rebuilt by edits.apply_edits (equal to the unedited one before any edit)
    curves: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)  # as displayed (unwrapped)
    metrics: dict[str, dict[str, ChannelMetrics]] = field(default_factory=dict)
    flag_choices: dict[str, FlagChoice] = field(default_factory=dict)  # channels chosen by hand
    applied: list["EditRecord"] = field(default_factory=list)
    _memo: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        if not self.curves:
            self.reset_to_unedited()

    def reset_to_unedited(self) -> None:
        self.curves = {m: dict(v) for m, v in self.unedited_curves.items()}
        self.metrics = {m: dict(v) for m, v in self.unedited_metrics.items()}
        self.flag_choices = {}
        self.applied = []

    def memo(self, key, compute: Callable[[], Any]):
        """compute() once per key for this result: an edit's costly part, reused when edits are replayed."""
        if key not in self._memo:
            self._memo[key] = compute()
        return self._memo[key]

    @property
    def methods(self) -> tuple[str, ...]:
        return tuple(self.curves)

    @property
    def edits(self) -> list["Edit"]:
        """The edits in place, in the order they were applied (the automatic ones first)."""
        return [record.edit for record in self.applied]

    @property
    def la_variance(self) -> dict[str, np.ndarray]:
        """LA's smoothed state variance per channel: the plots' ±2 sd band."""
        return self.variances.get("la", {})

    def flag_choice(self, channel: str) -> FlagChoice:
        return self.flag_choices.get(channel, FlagChoice.AUTOMATIC)

    def flagged_channels(self) -> list[str]:
        automatic = {f.channel for f in self.flags}
        return [c for c in self.channels if self.flag_choice(c).decide(c in automatic)]

    def flags_of(self, channel: str) -> list[Flag]:
        return [f for f in self.flags if f.channel == channel]

    def template(self, method: str) -> Recording:
        """The complete template of a method as a recording: the group's skeleton and frame time,
        averaged channels from ``curves`` (with the edits) wrapped into [−180, 180), every other
        rotation channel the per-frame circular mean and the root translation the per-frame mean."""
        base = self.skeleton_template
        motion = np.array(self.base_motion, dtype=np.float64, copy=True)
        for channel, curve in self.curves[method].items():
            motion[:, base.skeleton.channel_index(channel)] = wrap(curve)
        return Recording(skeleton=base.skeleton, frame_time=self.frame_time, motion=motion, source=None, warnings=[])
