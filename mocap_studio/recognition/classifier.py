"""DTW classifier over kick-feature sequences with averaged templates (SPEC §10, paper §3.5).

A class is a technique group name. Its template is the group's averaged recording (LA or NA,
made by the engine) turned into the twelve kick features; a recording goes to the class whose
template has the smallest DTWn to it (symmetric2, Euclidean local cost over the feature vector).

Protocols:
- leave-one-out: every recording of every class is classified against the templates of all
  classes, its own class's template rebuilt from the other K−1 recordings;
- cross-set: templates from one set (a person or a session) classify every recording of another.

The paper's protocol is :data:`PAPER_OPTIONS`. :data:`IMPROVED_OPTIONS` adds what makes the
classifier hold up from one session to another (see ``ClassifierOptions``); both stay available.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.ndimage import gaussian_filter1d

from ..core.dataset import scan_dataset
from ..core.engine import average_group
from ..core.errors import MocapInputError
from ..core.recording import Recording
from ..core.results import METHODS, AveragingParameters
from ..core.skeleton import Joint, Skeleton
from ..kernels.dtw import dtw_normalized_distance
from .features import feature_channels, kick_features

ProgressCallback = Callable[[int, int, str], None]
CancelCheck = Callable[[], bool]
PROTOCOLS = ("loo", "cross-set")


class ClassificationCancelled(Exception):
    """The user stopped a run; nothing of it is kept."""


@dataclass(frozen=True)
class ClassifierOptions:
    """How templates are made and sequences compared.

    method: the averaging that makes each class template (``la`` or ``na``).
    smoothing: Gaussian σ (frames) applied to the angles of templates and recordings alike. An
        averaged template is smooth, a single recording carries sensor jitter the template
        never had; smoothing both compares like with like. 0 = off.
    centred: subtract from each angle its mean over the sequence. The stance a technique starts
        from and the suit's fit change from one session to another and shift whole angle
        curves; the shape of the movement is what tells the kicks apart.
    velocity_weight: append the angles' rates of change (degrees per frame, after Gaussian
        smoothing over ``velocity_smoothing`` frames, times this weight) to the features, so
        that the timing of the knee snap and the chamber weighs in beside the angles. 0 = off.
    window: optional Sakoe–Chiba half-width of the classifier's DTW, in frames.
    """

    method: str = "la"
    smoothing: float = 0.0
    centred: bool = False
    velocity_weight: float = 0.0
    velocity_smoothing: float = 2.0
    window: int | None = None

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}, got {self.method!r}")
        if self.velocity_weight < 0 or self.velocity_smoothing < 0 or self.smoothing < 0:
            raise ValueError("smoothing, velocity_weight and velocity_smoothing must be ≥ 0")

    @property
    def is_paper(self) -> bool:
        return not self.centred and not self.smoothing and self.velocity_weight == 0 and self.window is None

    def describe(self) -> str:
        parts = [f"{self.method.upper()} templates", "12 angles"]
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
        return asdict(self)


PAPER_OPTIONS = ClassifierOptions()
IMPROVED_OPTIONS = ClassifierOptions(smoothing=4.0, centred=True, velocity_weight=10.0, velocity_smoothing=2.0)
FEATURE_MODES = {"paper": PAPER_OPTIONS, "improved": IMPROVED_OPTIONS}


def sequence_features(angles: np.ndarray, options: ClassifierOptions) -> np.ndarray:
    """What the DTW compares, (frames, D), from the twelve angles (frames, 12)."""
    angles = np.asarray(angles, dtype=np.float64)
    shape = angles
    if options.smoothing > 0:
        shape = gaussian_filter1d(angles, options.smoothing, axis=0, mode="nearest")
    parts = [shape - shape.mean(axis=0) if options.centred else shape]
    if options.velocity_weight:
        smooth = angles
        if options.velocity_smoothing > 0:
            smooth = gaussian_filter1d(angles, options.velocity_smoothing, axis=0, mode="nearest")
        parts.append(np.gradient(smooth, axis=0) * options.velocity_weight)
    return np.ascontiguousarray(np.hstack(parts))


def sequence_distance(x: np.ndarray, y: np.ndarray, options: ClassifierOptions) -> float:
    window = options.window
    if window is not None:
        window = max(window, abs(len(x) - len(y)))  # the end cell must stay reachable
    return dtw_normalized_distance(x, y, window=window)


# ---- what the averaging needs ------------------------------------------------------------------


def feature_skeleton(skeleton: Skeleton) -> tuple[Skeleton, list[int]]:
    """The joints the features are built from, keeping only the rotation channels that move them.

    Returns the reduced skeleton and, for each of its channels, the column in the full motion.
    Averaging the reduced recordings gives the same features as averaging the full ones (every
    channel is averaged on its own) at a third of the cost.
    """
    needed_channels = set(feature_channels(skeleton))
    keep = set()
    for name in ("LeftFoot", "RightFoot", "Chest", "Hips"):
        i = skeleton.joint_index(name)
        while i >= 0:
            keep.add(i)
            i = skeleton.joints[i].parent
    kept = sorted(keep)
    new_index = {old: new for new, old in enumerate(kept)}
    joints, columns = [], []
    slices = skeleton.joint_channel_slices()
    for old in kept:
        joint = skeleton.joints[old]
        channels = []
        for k, channel in enumerate(joint.channels):
            full_name = f"{joint.name}.{channel}"
            if channel.startswith("D") or full_name in needed_channels:
                channels.append(channel)
                columns.append(slices[old].start + k)
        joints.append(
            Joint(
                name=joint.name,
                parent=-1 if joint.parent < 0 else new_index[joint.parent],
                offset=joint.offset,
                channels=tuple(channels),
                end_sites=(),
            )
        )
    return Skeleton(tuple(joints)), columns


def reduce_to_features(recording: Recording) -> Recording:
    skeleton, columns = feature_skeleton(recording.skeleton)
    return Recording(
        skeleton=skeleton,
        frame_time=recording.frame_time,
        motion=recording.motion[:, columns],
        source=recording.source,
        warnings=list(recording.warnings),
    )


# ---- templates ----------------------------------------------------------------------------------


@dataclass
class ClassTemplate:
    label: str
    method: str
    members: tuple[str, ...]  # files averaged into it
    recording: Recording  # the averaged recording (feature joints only)
    angles: np.ndarray  # (L, 12)


class TemplateCache:
    """Templates by (method, members): leave-one-out folds and repeated runs reuse them."""

    def __init__(self):
        self._templates: dict[tuple, ClassTemplate] = {}

    def __len__(self):
        return len(self._templates)

    def get(self, label: str, items: list["LabelledRecording"], method: str) -> ClassTemplate:
        # the files' absolute paths: two sessions use the same relative names
        key = (method, tuple(item.identity for item in items))
        if key not in self._templates:
            self._templates[key] = build_template(label, items, method)
        return self._templates[key]


def build_template(label: str, items: list["LabelledRecording"], method: str) -> ClassTemplate:
    if len(items) < 2:
        raise MocapInputError(f"class {label!r} needs at least 2 recordings for a template, has {len(items)}")
    reduced = [item.reduced for item in items]
    result = average_group(
        reduced,
        AveragingParameters(methods=(method,)),
        group_path=label,
    )
    template = result.template(method)
    return ClassTemplate(
        label=label,
        method=method,
        members=tuple(item.file for item in items),
        recording=template,
        angles=kick_features(template),
    )


# ---- data ----------------------------------------------------------------------------------------


@dataclass
class LabelledRecording:
    file: str  # relative to the set's root, "/"-separated
    label: str
    recording: Recording
    angles: np.ndarray  # (frames, 12)
    reduced: Recording

    @property
    def identity(self) -> str:
        source = self.recording.source
        return str(Path(source).resolve()) if source is not None else f"{self.label}/{self.file}#{id(self)}"


@dataclass
class LabelledSet:
    root: Path
    classes: list[str]
    items: list[LabelledRecording]
    skipped: list[str] = field(default_factory=list)  # files or groups that could not be used

    def of_class(self, label: str) -> list[LabelledRecording]:
        return [item for item in self.items if item.label == label]


def load_labelled_set(root: str | Path, classes: str | None = None) -> LabelledSet:
    """Every recording under ``root`` whose group (folder) name matches the regex ``classes``.

    Groups with the same folder name in different places (two sessions under one root) make one
    class. Unreadable files are listed in ``skipped`` and the rest is used.
    """
    root = Path(root)
    if not root.exists():
        raise MocapInputError("no such folder", root)
    try:
        pattern = re.compile(classes or "")
    except re.error as exc:
        raise MocapInputError(f"--classes is not a valid regular expression: {exc}") from None
    dataset = scan_dataset(root)
    items, skipped, labels = [], [], []
    for group in dataset.groups:
        if not pattern.search(group.name):
            continue
        skipped += [e.describe() for e in group.errors]
        for recording in group.recordings:
            file = group.relative(recording.source)
            try:
                angles = kick_features(recording)
                reduced = reduce_to_features(recording)
            except MocapInputError as exc:
                skipped.append(f"{file}: {exc.message}")
                continue
            items.append(LabelledRecording(file, group.name, recording, angles, reduced))
            if group.name not in labels:
                labels.append(group.name)
    if not items:
        what = f" matching {classes!r}" if classes else ""
        raise MocapInputError(f"no usable recordings in technique groups{what}", root)
    return LabelledSet(root=root, classes=sorted(labels), items=items, skipped=skipped)


# ---- evaluation ----------------------------------------------------------------------------------


@dataclass
class ClassifiedItem:
    file: str
    true: str
    predicted: str
    distances: dict[str, float]  # class -> DTWn to its template

    @property
    def correct(self) -> bool:
        return self.true == self.predicted

    def to_json(self) -> dict:
        return {"file": self.file, "true": self.true, "predicted": self.predicted, "distances": dict(self.distances)}


@dataclass
class Evaluation:
    protocol: str  # "loo" | "cross-set"
    options: ClassifierOptions
    classes: list[str]
    items: list[ClassifiedItem]
    train: str = ""
    test: str = ""
    skipped: list[str] = field(default_factory=list)

    @property
    def method(self) -> str:
        return self.options.method

    @property
    def confusion(self) -> np.ndarray:
        """Rows: true class; columns: predicted class (the paper's Table 2)."""
        index = {c: i for i, c in enumerate(self.classes)}
        out = np.zeros((len(self.classes), len(self.classes)), dtype=np.int64)
        for item in self.items:
            out[index[item.true], index[item.predicted]] += 1
        return out

    @property
    def accuracy(self) -> float:
        return sum(item.correct for item in self.items) / len(self.items) if self.items else float("nan")

    def items_in_cell(self, true: str, predicted: str) -> list[ClassifiedItem]:
        return [item for item in self.items if item.true == true and item.predicted == predicted]

    def to_json(self) -> dict:
        return {
            "protocol": self.protocol,
            "method": self.method,
            "classes": list(self.classes),
            "accuracy": self.accuracy,
            "confusion": self.confusion.tolist(),
            "items": [item.to_json() for item in self.items],
            "features": "paper" if self.options.is_paper else "improved",
            "options": self.options.to_json(),
            "train": self.train,
            "test": self.test,
            "skipped": list(self.skipped),
        }


def _nearest(features: np.ndarray, templates: dict[str, np.ndarray], options: ClassifierOptions):
    distances = {label: sequence_distance(features, t, options) for label, t in templates.items()}
    predicted = min(distances, key=lambda label: (distances[label], label))
    return predicted, distances


class _Steps:
    """Progress and cancellation between templates and between classified recordings."""

    def __init__(self, total: int, progress: ProgressCallback | None, cancel: CancelCheck | None):
        self.total, self.done, self.progress, self.cancel = total, 0, progress, cancel

    def check(self):
        if self.cancel is not None and self.cancel():
            raise ClassificationCancelled()

    def step(self, message: str):
        self.done += 1
        if self.progress is not None:
            self.progress(self.done, self.total, message)
        self.check()


def leave_one_out(
    data: LabelledSet,
    options: ClassifierOptions = PAPER_OPTIONS,
    *,
    cache: TemplateCache | None = None,
    progress: ProgressCallback | None = None,
    cancel: CancelCheck | None = None,
) -> Evaluation:
    """Each recording against every class template, its own class's rebuilt without it."""
    cache = cache if cache is not None else TemplateCache()
    steps = _Steps(len(data.classes) + len(data.items), progress, cancel)
    steps.check()
    full = {}
    for label in data.classes:
        full[label] = sequence_features(cache.get(label, data.of_class(label), options.method).angles, options)
        steps.step(f"template {label}")
    results = []
    for item in data.items:
        others = [o for o in data.of_class(item.label) if o is not item]
        templates = dict(full)
        templates[item.label] = sequence_features(cache.get(item.label, others, options.method).angles, options)
        predicted, distances = _nearest(sequence_features(item.angles, options), templates, options)
        results.append(ClassifiedItem(item.file, item.label, predicted, distances))
        steps.step(f"{item.file} → {predicted}")
    return Evaluation("loo", options, list(data.classes), results, train=str(data.root), skipped=list(data.skipped))


def cross_set(
    train: LabelledSet,
    test: LabelledSet,
    options: ClassifierOptions = PAPER_OPTIONS,
    *,
    cache: TemplateCache | None = None,
    progress: ProgressCallback | None = None,
    cancel: CancelCheck | None = None,
) -> Evaluation:
    """Templates from ``train`` classify every recording of ``test`` whose group is a class."""
    cache = cache if cache is not None else TemplateCache()
    usable = [item for item in test.items if item.label in train.classes]
    if not usable:
        raise MocapInputError(
            f"no recording under the test folder belongs to a class of the training set ({', '.join(train.classes)})",
            test.root,
        )
    steps = _Steps(len(train.classes) + len(usable), progress, cancel)
    steps.check()
    templates = {}
    for label in train.classes:
        templates[label] = sequence_features(cache.get(label, train.of_class(label), options.method).angles, options)
        steps.step(f"template {label}")
    results = []
    for item in usable:
        predicted, distances = _nearest(sequence_features(item.angles, options), templates, options)
        results.append(ClassifiedItem(item.file, item.label, predicted, distances))
        steps.step(f"{item.file} → {predicted}")
    skipped = list(train.skipped) + list(test.skipped)
    skipped += [f"{item.file}: group {item.label!r} is not a class of the training set" for item in test.items if item.label not in train.classes]
    return Evaluation(
        "cross-set", options, list(train.classes), results, train=str(train.root), test=str(test.root), skipped=skipped
    )


def with_method(options: ClassifierOptions, method: str) -> ClassifierOptions:
    return replace(options, method=method)


# ---- one run, as the GUI asks for it --------------------------------------------------------------


@dataclass
class RecognitionRun:
    """An evaluation with the sets it came from, so that any item can be shown beside a template."""

    evaluation: Evaluation
    train: LabelledSet
    test: LabelledSet | None = None

    def item(self, file: str) -> LabelledRecording:
        source = self.train if self.test is None else self.test
        for item in source.items:
            if item.file == file:
                return item
        raise KeyError(file)

    def template_members(self, file: str, label: str) -> list[LabelledRecording]:
        """The training recordings of ``label`` that made the template ``file`` was compared with:
        in leave-one-out, the recording's own class without it."""
        members = self.train.of_class(label)
        if self.test is None:
            members = [m for m in members if m.file != file]
        return members


def run_recognition(
    train_root,
    *,
    test_root=None,
    classes: str = "",
    options: ClassifierOptions = PAPER_OPTIONS,
    cache: TemplateCache | None = None,
    progress: ProgressCallback | None = None,
    cancel: CancelCheck | None = None,
) -> RecognitionRun:
    """Leave-one-out within ``train_root`` when ``test_root`` is None, else cross-set."""
    train = load_labelled_set(train_root, classes)
    if test_root is None:
        return RecognitionRun(leave_one_out(train, options, cache=cache, progress=progress, cancel=cancel), train)
    test = load_labelled_set(test_root, classes)
    return RecognitionRun(cross_set(train, test, options, cache=cache, progress=progress, cancel=cancel), train, test)


def full_template(members: list[LabelledRecording], method: str, label: str) -> Recording:
    """The complete template (every joint) of a class, for showing beside a recording; the
    classifier's own templates carry only the feature joints."""
    if len(members) < 2:
        raise MocapInputError(f"class {label!r} needs at least 2 recordings for a template, has {len(members)}")
    result = average_group([m.recording for m in members], AveragingParameters(methods=(method,)), group_path=label)
    return result.template(method)
