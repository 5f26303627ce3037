"""Class templates: averaged recordings (any method the engine offers) or single recordings.

A template *unit* is what one template is made from: all training recordings of a class
(``class`` mode), those of one class in one set (``set`` mode), or one recording (``knn``). A unit
whose recordings have different skeletons (two producers in one class) is split by skeleton, one
template each: averaging needs one skeleton, the features do not (roles make them comparable).
A unit of one recording cannot be averaged; the recording is its own template, and says so.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.engine import average_group
from ..core.recording import Recording
from ..core.results import AveragingParameters
from .feature_sets import BASES
from .labelled import LabelledRecording, Measured

SINGLE = "recording"  # the method name of a template that is one recording


@dataclass(eq=False)
class Template(Measured):
    label: str = ""
    set: str | None = None  # None: the class over every set
    method: str = SINGLE
    members: tuple[LabelledRecording, ...] = ()

    @property
    def single(self) -> bool:
        return self.method == SINGLE

    @property
    def name(self) -> str:
        where = f" in {self.set}" if self.set not in (None, ".") else ""
        if self.single:
            return f"{self.label}{where}: {self.members[0].file}"
        return f"{self.label}{where}: {self.method.upper()} of {len(self.members)}"

    def to_json(self) -> dict:
        return {
            "label": self.label,
            "set": self.set,
            "method": self.method,
            "members": [m.file for m in self.members],
        }


def single_template(item: LabelledRecording, set_name: str | None) -> Template:
    """The recording itself, sharing its cache of measurements."""
    return Template(item.recording, item.roles, item._cache, label=item.label, set=set_name, members=(item,))


def averaged_template(
    label: str, set_name: str | None, items: list[LabelledRecording], method: str, base: str
) -> Template:
    reduced = [item.reduced(base) for item in items]
    result = average_group(reduced, AveragingParameters(methods=(method,)), group_path=label, templates_only=True)
    recording: Recording = result.template(method)
    roles = items[0].roles.restricted_to(recording.skeleton)
    return Template(recording, roles, label=label, set=set_name, method=method, members=tuple(items))


class TemplateCache:
    """Templates by (method, base, members): leave-one-out folds, leave-one-set-out folds and
    repeated runs reuse them; single-recording templates are not stored (they cost nothing)."""

    def __init__(self, share_distances: bool = False):
        self._templates: dict[tuple, Template] = {}
        # the store of evaluation.DistanceMemo, shared by the runs (None: each run its own). It
        # keeps every compared sequence alive: for a batch of runs on one data set (choosing
        # settings), not for a window that loads one training set after another
        self.distances: dict | None = {} if share_distances else None

    def __len__(self):
        return len(self._templates)

    def get(self, label: str, set_name: str | None, items: list[LabelledRecording], method: str, base: str) -> Template:
        if len(items) == 1:
            return single_template(items[0], set_name)
        # the files' absolute paths (two sessions use the same relative names) and the joints that
        # play the roles (a roles file changes what is averaged)
        key = (method, base, tuple(item.identity for item in items), items[0].roles.key(BASES[base].roles))
        if key not in self._templates:
            self._templates[key] = averaged_template(label, set_name, items, method, base)
        template = self._templates[key]
        if template.set != set_name:  # the same recordings as one set's unit and as a whole class
            return Template(
                template.recording, template.roles, template._cache, label, set_name, method, template.members
            )
        return template


@dataclass(frozen=True)
class Unit:
    label: str
    set: str | None
    members: tuple[LabelledRecording, ...]

    def without(self, item: LabelledRecording) -> Unit | None:
        members = tuple(m for m in self.members if m is not item)
        return Unit(self.label, self.set, members) if members else None


def template_units(items: list[LabelledRecording], mode: str, base: str) -> list[Unit]:
    """The units the training recordings make under a template mode, split by skeleton."""
    groups: dict[tuple, list[LabelledRecording]] = {}
    for item in items:
        if mode == "knn":
            key = (item.label, item.set, item.identity)
        elif mode == "set":
            key = (item.label, item.set, item.reduced(base).skeleton)
        else:
            key = (item.label, None, item.reduced(base).skeleton)
        groups.setdefault(key, []).append(item)
    return [Unit(key[0], key[1] if mode != "class" else None, tuple(members)) for key, members in groups.items()]
