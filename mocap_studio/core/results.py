"""What averaging a group produces: templates, stages, metrics, flags and the edits on them.

These types are the contract between the engine and everything that shows or saves its work
(the CLI report, the review workspace, the 3D viewer, recognition). A result keeps its templates
as averaged (``unedited_*``) and its current, edited state (``curves``, ``metrics``,
``pose_errors``, ``flag_choices``), which :func:`mocap_studio.core.edits.apply_edits` rebuilds
from a list of edits; ``applied`` records every edit in place with what it changed.

3D (docs/method.md §13): ``pose_errors[name]`` holds a template's aligned and plain errors against the
recordings (``pose_measures.TemplateErrors``: per recording and joint, and per template frame and
joint for the deviation colouring; joints as ``joint_names``) for every template computed —
the chosen methods and the rotation-space templates the fourth flag rule compares them with
(``rotation_motion``: their whole motion, whether chosen or not).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any

import numpy as np

from .angles import wrap
from .parameters import AveragingParameters
from .pose_inputs import PoseInputs
from .pose_measures import TemplateErrors, measure_templates
from .preprocessing import ChannelStages
from .recording import Recording
from .rotations import JointRotation
from .skeleton import ROTATION_SUFFIXES

if TYPE_CHECKING:
    from .edits import Edit, EditRecord

__all__ = ["AveragingParameters", "ChannelMetrics", "Flag", "FlagChoice", "GroupResult"]


@dataclass(frozen=True)
class ChannelMetrics:
    """Template vs each preprocessed recording (docs/method.md §8); the group value is the mean."""

    rmsd: float
    dtwn: float
    rmsd_per_recording: np.ndarray  # (K,)
    dtwn_per_recording: np.ndarray  # (K,)

    def to_json(self) -> dict:
        return {"rmsd": self.rmsd, "dtwn": self.dtwn}


@dataclass(frozen=True)
class Flag:
    channel: str
    kind: str  # "residual_jump" | "period_disagreement" | "outlier" | "geodesic_3d" (docs/method.md §13) | "manual"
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
    """The expert's choice for a channel's flag: by hand either way, or the rules' (docs/method.md §7)."""

    AUTOMATIC = "automatic"
    FLAGGED = "flagged"  # flagged by hand, whatever the rules say
    UNFLAGGED = "unflagged"  # unflagged by hand, even an automatic flag

    @classmethod
    def from_bool(cls, flagged: bool | None) -> FlagChoice:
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
    flags: list[Flag] = field(default_factory=list)  # automatic (docs/method.md §7)
    automatic_edits: tuple[Edit, ...] = ()  # made by the parameters (lcac = flagged), before the expert's
    warnings: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    skeleton_template: Recording | None = None  # first recording: skeleton and offsets for templates
    base_motion: np.ndarray | None = None  # (L, channels) non-averaged columns of the templates
    poses: PoseInputs | None = None  # the recordings as rotations (docs/method.md §12), for the 3D measures
    rotation_motion: dict[str, np.ndarray] = field(default_factory=dict)  # "la-rot"/"na-rot" -> (L,
    # channels) its whole template, unwrapped: every rotation-space template computed
    method_details: dict[str, dict] = field(default_factory=dict)  # method -> what its run reports
    unedited_pose_errors: dict[str, TemplateErrors] = field(default_factory=dict)  # template -> 3D errors
    medoid_errors: TemplateErrors | None = None  # NA-rot's medoid recording as a template: the floor
    rejected_edits: list[EditRecord] = field(default_factory=list)  # tried by lcac = auto, not kept
    # the edited state, rebuilt by edits.apply_edits (equal to the unedited one before any edit)
    curves: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)  # as displayed (unwrapped)
    metrics: dict[str, dict[str, ChannelMetrics]] = field(default_factory=dict)
    pose_errors: dict[str, TemplateErrors] = field(default_factory=dict)
    flag_choices: dict[str, FlagChoice] = field(default_factory=dict)  # channels chosen by hand
    applied: list[EditRecord] = field(default_factory=list)
    _memo: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        if not self.curves:
            self.reset_to_unedited()

    def reset_to_unedited(self) -> None:
        self.curves = {m: dict(v) for m, v in self.unedited_curves.items()}
        self.metrics = {m: dict(v) for m, v in self.unedited_metrics.items()}
        self.pose_errors = dict(self.unedited_pose_errors)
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
    def edits(self) -> list[Edit]:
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

    @property
    def joint_names(self) -> list[str]:
        """The joints of the 3D figures (``pose_errors``' J axis), in skeleton order."""
        return self.skeleton_template.skeleton.joint_names

    @property
    def per_channel_joints(self) -> list[JointRotation]:
        """Joints the rotation-space templates averaged per channel (not a full Tait–Bryan triple,
        with the reason); empty when no rotation-space template was computed."""
        return self.poses.per_channel_joints if self.rotation_motion and self.poses is not None else []

    def template_curve(self, method: str, channel: str) -> np.ndarray:
        """(L,) degrees, unwrapped, of any rotation channel of a template: an averaged channel as
        edited; another channel of a rotation-space template (computed or chosen) as averaged."""
        if channel in self.curves.get(method, {}):
            return self.curves[method][channel]
        if method in self.rotation_motion:
            return self.rotation_motion[method][:, self.skeleton_template.skeleton.channel_index(channel)]
        return self.base_motion[:, self.skeleton_template.skeleton.channel_index(channel)]

    def measure_3d(self, names) -> dict[str, TemplateErrors]:
        """Both 3D measures (docs/method.md §13) of the named templates as they stand, with the edits."""
        motions = {name: self.template(name).motion for name in names}
        return measure_templates(self.poses, self.skeleton_template.skeleton, motions)

    def template(self, method: str) -> Recording:
        """The complete template of a method as a recording: the group's skeleton and frame time,
        averaged channels from ``curves`` (with the edits), every rotation channel wrapped into
        [−180, 180). A rotation-space template (chosen, or computed for the 3D flag rule) has
        every joint from its own average; a paper template has every other rotation channel
        the per-frame circular mean and the translations the per-frame mean (docs/method.md §2)."""
        base = self.skeleton_template
        skeleton = base.skeleton
        motion = np.array(self.base_motion, dtype=np.float64, copy=True)  # wrapped already
        if method in self.rotation_motion:
            motion = np.array(self.rotation_motion[method], dtype=np.float64, copy=True)
            rotations = [
                i for i, name in enumerate(skeleton.channel_names) if name.rsplit(".", 1)[1] in ROTATION_SUFFIXES
            ]
            motion[:, rotations] = wrap(motion[:, rotations])
        for channel, curve in self.curves.get(method, {}).items():
            motion[:, skeleton.channel_index(channel)] = wrap(curve)
        return Recording(skeleton=skeleton, frame_time=self.frame_time, motion=motion, source=None, warnings=[])
