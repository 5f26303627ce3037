"""Labelled recordings: a class (the group folder's name), a set (session, style) and features.

A class is a technique group's folder name, so ``session1/mae_geri_left`` and
``session2/mae_geri_left`` are one class. Its *set* says which session, person or style a
recording belongs to, for one template per set and for leave-one-set-out:

- ``folder`` (default): the folders above the group (``session1``); "." for groups at the top;
- ``none``: every recording in one set;
- a regular expression with one group, searched in the recording's path below the root:
  ``_([a-z-]+)_\\d+\\.bvh$`` gives Bandai Namco's style (``dataset-1_walk_proud_002.bvh`` →
  ``proud``); a path it does not match is an error naming it.

Everything measured on a recording is computed once and kept on it: the role points (forward
kinematics), each base's per-frame measurements, each feature set's sequences, and the reduced
(and, for heading-frame features, turned) recording that templates are averaged from.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.dataset import scan_dataset
from ..core.errors import MocapInputError
from ..core.recording import Recording
from .facing import face_forward
from .feature_sets import BASES
from .features import role_points
from .options import ClassifierOptions, sequence_features
from .reduction import reduce_recording
from .roles import RoleMap, RoleOverrides, resolve_roles

SET_RULES = ("folder", "none")


@dataclass(eq=False)
class Measured:
    """A recording (or template) with its roles, and everything measured on it, cached."""

    recording: Recording
    roles: RoleMap
    _cache: dict = field(default_factory=dict, repr=False)

    def _cached(self, key, make):
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    def points(self) -> dict[str, np.ndarray]:
        return self._cached("points", lambda: role_points(self.recording, self.roles))

    def measured(self, base: str) -> np.ndarray:
        """The base's per-frame measurements, (frames, D)."""
        spec = BASES[base]
        return self._cached(("base", base), lambda: spec.compute(self.points(), self.recording.frame_time))

    def features(self, options: ClassifierOptions) -> np.ndarray:
        """The sequence DTW compares under ``options``."""
        key = ("features",) + options.feature_key
        frame_time, motion = self.recording.frame_time, BASES[options.base].motion_columns
        return self._cached(key, lambda: sequence_features(self.measured(options.base), options, frame_time, motion))

    def usable_for(self, base: str) -> str | None:
        """Why this recording cannot give the base's features, or None."""
        spec = BASES[base]
        if self.recording.frames < 2:
            return f"{self.recording.frames} frame(s); a movement needs at least 2"
        try:
            self.roles.require(spec.roles, spec.purpose, self.recording.source)
        except MocapInputError as exc:
            return exc.message
        return None


@dataclass(eq=False)
class LabelledRecording(Measured):
    file: str = ""  # relative to the set's root, "/"-separated
    label: str = ""
    set: str = "."

    @property
    def identity(self) -> str:
        source = self.recording.source
        return str(Path(source).resolve()) if source is not None else f"{self.label}/{self.file}#{id(self)}"

    def reduced(self, base: str) -> Recording:
        """What templates are averaged from: the joints of the base's roles only, turned to face
        forward when the base is measured in the heading frame."""

        def make():
            spec = BASES[base]
            joints = self.roles.key(spec.roles)
            reduced = reduce_recording(self.recording, joints, rigid_invariant=spec.rigid_invariant)
            return reduced if spec.rigid_invariant else face_forward(reduced, self.roles)

        return self._cached(("reduced", base), make)


@dataclass
class LabelledSet:
    root: Path
    classes: list[str]
    items: list[LabelledRecording]
    skipped: list[str] = field(default_factory=list)  # files or groups that could not be used
    roles: RoleOverrides | None = None  # the user's roles file the skeletons were read with

    def of_class(self, label: str) -> list[LabelledRecording]:
        return [item for item in self.items if item.label == label]

    @property
    def sets(self) -> list[str]:
        return sorted({item.set for item in self.items})

    def usable(self, options: ClassifierOptions) -> tuple[list[LabelledRecording], list[str]]:
        """The recordings that have the roles ``options`` need, and why the others have not."""
        items, reasons = [], []
        for item in self.items:
            why = item.usable_for(options.base)
            if why is None:
                items.append(item)
            else:
                reasons.append(f"{item.file}: {why}")
        return items, reasons


def set_namer(rule: str | None):
    """A function (group path, file path, both relative to the root) -> set name."""
    rule = rule or "folder"
    if rule == "folder":
        return lambda group_path, file: group_path.rsplit("/", 1)[0] if "/" in group_path else "."
    if rule == "none":
        return lambda group_path, file: "."
    try:
        pattern = re.compile(rule)
    except re.error as exc:
        raise MocapInputError(f"--sets is not a valid regular expression: {exc}") from None
    if pattern.groups < 1:
        raise MocapInputError(f"--sets {rule!r} needs one group in parentheses: the part that names the set")

    def by_pattern(group_path: str, file: str) -> str:
        match = pattern.search(file)
        if match is None or match.group(1) is None:
            raise MocapInputError(f"--sets {rule!r} does not match this path, so it has no set", file)
        return match.group(1)

    return by_pattern


def load_labelled_set(
    root: str | Path,
    classes: str | None = None,
    *,
    roles: RoleOverrides | None = None,
    sets: str | None = None,
) -> LabelledSet:
    """Every recording under ``root`` whose group (folder) name matches the regex ``classes``.

    Groups with the same folder name in different places (two sessions under one root) make one
    class. Unreadable files are listed in ``skipped`` and the rest is used; roles are resolved
    per skeleton (``roles`` overrides the built-in namings).
    """
    root = Path(root)
    if not root.exists():
        raise MocapInputError("no such folder", root)
    try:
        pattern = re.compile(classes or "")
    except re.error as exc:
        raise MocapInputError(f"--classes is not a valid regular expression: {exc}") from None
    name_set = set_namer(sets)
    dataset = scan_dataset(root)
    items, skipped, role_maps = [], [e.describe() for e in dataset.skipped], {}
    for group in dataset.groups:
        if not pattern.search(group.name):
            continue
        skipped += [e.describe() for e in group.errors]
        for recording in group.recordings:
            file = group.relative(recording.source)
            skeleton = recording.skeleton
            if skeleton not in role_maps:
                role_maps[skeleton] = resolve_roles(skeleton, roles, recording.source)
            item = LabelledRecording(recording, role_maps[skeleton], file=file, label=group.name)
            item.set = name_set(group.path, file)
            items.append(item)
    if not items:
        what = f" matching {classes!r}" if classes else ""
        raise MocapInputError(f"no readable recordings in technique groups{what}", root)
    labels = sorted({item.label for item in items})
    return LabelledSet(root, labels, items, skipped, roles)
