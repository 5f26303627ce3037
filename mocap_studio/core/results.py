"""What averaging a group produces: parameters in, templates, stages, metrics, flags and edits out.

These types are the contract between the engine and everything that shows or saves its work
(the CLI report, the review workspace, the 3D viewer, recognition).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from .angles import CORRECTION_TOLERANCE, RESCALING_TOLERANCE
from .preprocessing import ChannelStages
from .recording import Recording

METHODS = ("la", "na")
METHOD_LABELS = {"la": "LA (Kalman)", "na": "NA (DBA)"}


@dataclass(frozen=True)
class AveragingParameters:
    methods: tuple[str, ...] = METHODS
    channel_set: str = "all"  # "all" | "paper16"
    correction_tolerance: float = CORRECTION_TOLERANCE  # τc
    rescaling_tolerance: float = RESCALING_TOLERANCE  # τr
    reference: int = 0  # index of the rescaling (and LCAC) reference recording
    shared_variance: bool = True  # LA: one observation variance; False = per recording ("robust")
    dba_max_iter: int = 50
    dba_tol: float = 1e-5
    dtw_window: int | None = None  # Sakoe–Chiba half-width for NA, None = no band
    median_window: int = 5  # LCAC median filter
    outlier_factor: float = 3.0  # flagging: recording RMSD > factor × group median
    outlier_floor: float = 10.0  # flagging: ...and more than this many degrees
    lcac: str = "off"  # "off" | "flagged": apply LCAC to every flagged channel

    def __post_init__(self):
        bad = [m for m in self.methods if m not in METHODS]
        if bad or not self.methods:
            raise ValueError(f"methods must be among {METHODS}, got {self.methods}")
        if self.lcac not in ("off", "flagged"):
            raise ValueError(f"lcac must be 'off' or 'flagged', got {self.lcac!r}")
        if self.median_window < 1 or self.median_window % 2 == 0:
            raise ValueError("median_window must be a positive odd number")
        if self.reference < 0:
            raise ValueError("reference must be a recording index ≥ 0")
        if self.dba_max_iter < 1 or self.dba_tol < 0:
            raise ValueError("dba_max_iter must be ≥ 1 and dba_tol ≥ 0")

    def to_json(self) -> dict:
        data = asdict(self)
        data["methods"] = list(self.methods)
        return data

    @classmethod
    def from_json(cls, data: dict) -> "AveragingParameters":
        data = dict(data)
        data["methods"] = tuple(data.get("methods", METHODS))
        known = {f for f in cls.__dataclass_fields__}
        return cls(**{k: v for k, v in data.items() if k in known})

    def key(self) -> tuple:
        """Hashable identity for caching results per group and parameter set."""
        return tuple((k, tuple(v) if isinstance(v, list) else v) for k, v in sorted(self.to_json().items()))


@dataclass(frozen=True)
class ChannelMetrics:
    """Template vs each preprocessed recording (SPEC §8); the group value is the mean."""

    rmsd: float
    dtwn: float
    rmsd_per_recording: np.ndarray  # (K,)
    dtwn_per_recording: np.ndarray  # (K,)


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


@dataclass(frozen=True)
class LcacEdit:
    """One LCAC replacement of a template channel; enough to redo, undo and save it."""

    channel: str
    companion: str
    targets: tuple[str, ...]  # methods whose template channel was replaced
    median_window: int
    reference: int
    curve: np.ndarray  # (L,) result in [−180, 180)
    metrics_before: dict  # method -> ChannelMetrics
    metrics_after: dict  # method -> ChannelMetrics

    def to_json(self) -> dict:
        return {
            "channel": self.channel,
            "companion": self.companion,
            "targets": list(self.targets),
            "median_window": self.median_window,
            "reference": self.reference,
            "metrics_before": {m: _metrics_json(v) for m, v in self.metrics_before.items()},
            "metrics_after": {m: _metrics_json(v) for m, v in self.metrics_after.items()},
        }


def _metrics_json(m: ChannelMetrics) -> dict:
    return {"rmsd": m.rmsd, "dtwn": m.dtwn}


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
    curves: dict[str, dict[str, np.ndarray]]  # method -> channel -> (L,) template as displayed (unwrapped)
    unedited_curves: dict[str, dict[str, np.ndarray]]  # the same before any LCAC edit
    la_variance: dict[str, np.ndarray]  # channel -> (L,) smoothed state variance
    metrics: dict[str, dict[str, ChannelMetrics]]  # method -> channel -> metrics of the current template
    flags: list[Flag] = field(default_factory=list)  # automatic
    manual_flags: set[str] = field(default_factory=set)
    manual_unflags: set[str] = field(default_factory=set)
    edits: list[LcacEdit] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    timings: dict[str, float] = field(default_factory=dict)
    skeleton_template: Recording | None = None  # first recording: skeleton and offsets for templates
    base_motion: np.ndarray | None = None  # (L, channels) non-averaged columns of the templates

    @property
    def methods(self) -> tuple[str, ...]:
        return tuple(self.curves)

    def flagged_channels(self) -> list[str]:
        automatic = {f.channel for f in self.flags}
        chosen = (automatic | self.manual_flags) - self.manual_unflags
        return [c for c in self.channels if c in chosen]

    def flags_of(self, channel: str) -> list[Flag]:
        return [f for f in self.flags if f.channel == channel]

    def template(self, method: str) -> Recording:
        """The complete template of a method as a recording: the group's skeleton and frame time,
        averaged channels from ``curves`` (with LCAC edits) wrapped into [−180, 180), every other
        rotation channel the per-frame circular mean and the root translation the per-frame mean."""
        from .angles import wrap

        base = self.skeleton_template
        motion = np.array(self.base_motion, dtype=np.float64, copy=True)
        for channel, curve in self.curves[method].items():
            motion[:, base.skeleton.channel_index(channel)] = wrap(curve)
        return Recording(
            skeleton=base.skeleton,
            frame_time=self.frame_time,
            motion=motion,
            source=None,
            warnings=[],
        )
