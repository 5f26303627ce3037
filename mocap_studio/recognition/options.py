"""How a classifier is set up: the feature set, the method that makes templates, the template mode.

A *feature set* is a base (:mod:`.feature_sets`) and what is done to it before DTW compares two
sequences (smoothing, centring, rates of change, a common frame rate). The named sets:

- ``paper``: docs/method.md §10's twelve angles as they are (the paper's protocol);
- ``improved``: the same angles smoothed (σ 4 frames), centred, plus their rates of change;
- ``legs``: trunk, thigh and shin directions in the pelvis's heading frame, plus their rates;
- ``body``: the whole body's directions and the pelvis's travel, plus their rates.

Template modes: ``class`` (one averaged template per class), ``set`` (one per class and set —
session, style — nearest wins; the same as ``class`` where the training data is one set) and
``knn`` (no averaging: the k nearest training recordings vote; a baseline).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace

import numpy as np

from ..core.methods import method_keys
from ..kernels.dtw import dtw_normalized_distance
from .feature_sets import BASES

TEMPLATE_MODES = ("class", "set", "knn")
FEATURE_SET_LABELS = {
    "paper": "Paper: the twelve leg angles",
    "improved": "Improved: the angles smoothed, centred, with their rates",
    "legs": "Legs: trunk, thigh and shin directions in the heading frame",
    "body": "Body: the whole body's directions and travel (arms too)",
}
TEMPLATE_MODE_LABELS = {
    "set": "one per class and set, nearest wins",
    "class": "one per class",
    "knn": "the k nearest recordings vote (no averaging)",
}
SHORT_BASE_NAMES = {"angles": "12 angles", "legs": "leg directions", "body": "body directions and travel"}


@dataclass(frozen=True)
class ClassifierOptions:
    """How templates are made and sequences compared.

    method: the averaging that makes each template (a registered method's key).
    base: what is measured per frame (:data:`.feature_sets.BASES`).
    rate: resample the measured sequences to this many frames per second before anything else
        (None: as recorded). Recordings of 100 Hz and 30 fps then compare frame for frame, and
        ``smoothing`` and the rates mean the same in both.
    smoothing: Gaussian σ (frames) applied to templates and recordings alike. An averaged
        template is smooth, a single recording carries sensor jitter the template never had;
        smoothing both compares like with like. 0 = off.
    centred: subtract from each feature its mean over the sequence. The stance a technique
        starts from and the suit's fit change from one session to another and shift whole
        curves; the shape of the movement is what tells the kicks apart.
    velocity_weight: append the features' rates of change (per frame, after Gaussian smoothing
        over ``velocity_smoothing`` frames, times this weight), so that the timing of the knee
        snap and the chamber weighs in beside the posture. 0 = off.
    window: optional Sakoe–Chiba half-width of the classifier's DTW, in frames.
    templates: ``class``, ``set`` or ``knn`` (:data:`TEMPLATE_MODES`); k: neighbours for ``knn``.
    """

    method: str = "la"
    base: str = "angles"
    smoothing: float = 0.0
    centred: bool = False
    velocity_weight: float = 0.0
    velocity_smoothing: float = 2.0
    rate: float | None = None
    window: int | None = None
    templates: str = "set"
    k: int = 1

    def __post_init__(self):
        if self.method not in method_keys():
            raise ValueError(f"method must be one of {', '.join(method_keys())}, got {self.method!r}")
        if self.base not in BASES:
            raise ValueError(f"base must be one of {', '.join(BASES)}, got {self.base!r}")
        if self.templates not in TEMPLATE_MODES:
            raise ValueError(f"templates must be one of {', '.join(TEMPLATE_MODES)}, got {self.templates!r}")
        if self.velocity_weight < 0 or self.velocity_smoothing < 0 or self.smoothing < 0:
            raise ValueError("smoothing, velocity_weight and velocity_smoothing must be ≥ 0")
        if self.rate is not None and self.rate <= 0:
            raise ValueError(f"rate must be > 0 frames per second, got {self.rate}")
        if self.k < 1:
            raise ValueError(f"k must be ≥ 1, got {self.k}")
        if self.window is not None and self.window < 0:
            raise ValueError(f"window must be ≥ 0 frames, got {self.window}")

    @property
    def feature_key(self) -> tuple:
        """What the compared sequences depend on (not the method nor the template mode)."""
        return (self.base, self.rate, self.smoothing, self.centred, self.velocity_weight, self.velocity_smoothing)

    @property
    def features(self) -> str:
        """The name of the feature set these options are, or "custom"."""
        for name, preset in FEATURE_SETS.items():
            if preset.feature_key == self.feature_key:
                return name
        return "custom"

    @property
    def is_paper(self) -> bool:
        return self.features == "paper" and self.window is None

    def describe(self) -> str:
        """One short line (the GUI shows it in a status bar)."""
        if self.templates == "knn":
            parts = [f"{self.k} nearest recording{'s' if self.k > 1 else ''}"]
        else:
            parts = [f"{self.method.upper()} templates" + (" per class" if self.templates == "class" else "")]
        parts.append(SHORT_BASE_NAMES[self.base])
        if self.rate:
            parts.append(f"at {self.rate:g}/s")
        if self.smoothing:
            parts.append(f"smoothed (σ {self.smoothing:g} frames)")
        if self.centred:
            parts.append("centred")
        if self.velocity_weight:
            parts.append(f"+ rates ×{self.velocity_weight:g} (σ {self.velocity_smoothing:g} frames)")
        if self.window is not None:
            parts.append(f"window {self.window}")
        return ", ".join(parts)

    def to_json(self) -> dict:
        return {"features": self.features, **asdict(self)}

    @classmethod
    def from_json(cls, data: dict) -> ClassifierOptions:
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in known})


FEATURE_SETS = {
    "paper": ClassifierOptions(),
    "improved": ClassifierOptions(smoothing=4.0, centred=True, velocity_weight=10.0, velocity_smoothing=2.0),
    "legs": ClassifierOptions(base="legs", rate=30.0, smoothing=1.0, velocity_weight=6.0, velocity_smoothing=1.0),
    "body": ClassifierOptions(base="body", rate=30.0, smoothing=1.0, velocity_weight=6.0, velocity_smoothing=1.0),
}
PAPER_OPTIONS = FEATURE_SETS["paper"]
IMPROVED_OPTIONS = FEATURE_SETS["improved"]


def feature_set(name: str, **changes) -> ClassifierOptions:
    """A named feature set with other fields (method, templates, k, window) changed."""
    if name not in FEATURE_SETS:
        raise ValueError(f"unknown feature set {name!r}; choose from {', '.join(FEATURE_SETS)}")
    return replace(FEATURE_SETS[name], **changes)


def with_method(options: ClassifierOptions, method: str) -> ClassifierOptions:
    return replace(options, method=method)


def resample_sequence(values: np.ndarray, frame_time: float, rate: float) -> np.ndarray:
    """Linear interpolation of (F, D) samples at 1/frame_time onto a grid of ``rate`` per second
    spanning the same duration (at least two samples)."""
    frames = len(values)
    if frames < 2:
        return values
    duration = (frames - 1) * frame_time
    count = max(2, int(round(duration * rate)) + 1)
    source = np.linspace(0.0, frames - 1, count)
    lower = np.minimum(np.floor(source).astype(np.int64), frames - 2)
    fraction = (source - lower)[:, None]
    return values[lower] * (1.0 - fraction) + values[lower + 1] * fraction


def sequence_features(
    measured: np.ndarray, options: ClassifierOptions, frame_time: float | None = None, motion_columns: int = 0
) -> np.ndarray:
    """What the DTW compares, (frames, D), from the base's per-frame measurements.

    The last ``motion_columns`` measure travel rather than posture: they are resampled and
    smoothed like the rest but neither centred nor differentiated.
    """
    from scipy.ndimage import gaussian_filter1d  # here, not at import: scipy.ndimage costs ~0.9 s to load

    measured = np.asarray(measured, dtype=np.float64)
    if options.rate is not None and frame_time is not None:
        measured = resample_sequence(measured, frame_time, options.rate)
    shape = measured
    if options.smoothing > 0:
        shape = gaussian_filter1d(measured, options.smoothing, axis=0, mode="nearest")
    posture = measured.shape[1] - motion_columns
    parts = [shape[:, :posture] - shape[:, :posture].mean(axis=0) if options.centred else shape[:, :posture]]
    if options.velocity_weight:
        smooth = measured[:, :posture]
        if options.velocity_smoothing > 0:
            smooth = gaussian_filter1d(smooth, options.velocity_smoothing, axis=0, mode="nearest")
        parts.append(np.gradient(smooth, axis=0) * options.velocity_weight)
    parts.append(shape[:, posture:])
    return np.ascontiguousarray(np.hstack(parts))


def sequence_distance(x: np.ndarray, y: np.ndarray, options: ClassifierOptions) -> float:
    window = options.window
    if window is not None:
        window = max(window, abs(len(x) - len(y)))  # the end cell must stay reachable
    return dtw_normalized_distance(x, y, window=window)
