"""What an edit is, how edits are applied to a result, and the undo/redo list of a group.

An edit is one decision of the expert about a group (LCAC on a channel, a flag by hand, ...),
small and immutable: it holds what is needed to make it again, never its computed curves. A
result's edited state is rebuilt from its list of edits by :func:`apply_edits`: back to the
templates as averaged, then every edit in order. So undo is "the list without it", edits on the
same channel compose without knowing of each other, and an edit's costly part (LCAC's curve) is
kept per result (``GroupResult.memo``) so a replay does not recompute it.

A new kind of edit is one class with the :func:`edit_kind` decorator (in its own module, listed in
``__init__.py``): ``channels``, ``apply`` and ``describe``; ``targets`` if it changes templates;
``problem`` if it can fail on some results; ``acts_before_averaging`` and ``apply_to_input`` if
it changes what is averaged (leaving a recording out), in which case the engine applies it to
the :class:`~mocap_studio.core.group_input.GroupInput` and results are cached per such edits.

An edit that changes templates is measured in 3D too (docs/method.md §13): after it, the 3D errors of its
targets are measured again (kept per result and list of edits, so a replay does not measure
again), and its record holds its joints' 3D errors before and after
(``pose_measures.Joint3D``), shown next to RMSD.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, fields
from typing import ClassVar

from ..channels import joint_of
from ..errors import GroupError
from ..group_input import GroupInput
from ..methods import short_label
from ..pose_measures import Joint3D, joint_error
from ..results import ChannelMetrics, GroupResult


class Edit:
    kind: ClassVar[str] = ""  # its name in session files and reports
    acts_before_averaging: ClassVar[bool] = False
    targets: tuple[str, ...] = ()  # the methods whose templates it changes (none: a flag)

    @property
    def channels(self) -> tuple[str, ...]:
        """The averaged channels it is about."""
        raise NotImplementedError

    @property
    def joints(self) -> tuple[str, ...]:
        """The joints of its channels, in order."""
        return tuple(dict.fromkeys(joint_of(c) for c in self.channels))

    def concerns(self, result: GroupResult) -> bool:
        """Whether it belongs on this result (a result of another channel set may lack its channels)."""
        return all(c in result.channels for c in self.channels)

    def problem(self, result: GroupResult) -> str | None:
        """Why it cannot be applied to a result it concerns, or None."""
        return None

    def apply(self, result: GroupResult) -> None:
        """Change the result's edited state (curves, metrics, flag choices) in place."""
        raise NotImplementedError

    def apply_to_input(self, group_input: GroupInput) -> GroupInput:
        """For an edit that acts before averaging: the input it leaves."""
        return group_input

    def describe(self) -> str:
        """One line for the log and the edit list: "LCAC on Chest.Rz (companion Chest.Ry, LA+NA)"."""
        raise NotImplementedError

    def to_json(self) -> dict:
        data = {"kind": self.kind}
        for f in fields(self):
            value = getattr(self, f.name)
            data[f.name] = (
                list(value) if isinstance(value, tuple) else value.value if isinstance(value, enum.Enum) else value
            )
        return data

    @classmethod
    def from_json(cls, data: dict) -> Edit:
        return cls(**{f.name: data[f.name] for f in fields(cls)})


EDIT_KINDS: dict[str, type[Edit]] = {}


def edit_kind(cls: type[Edit]) -> type[Edit]:
    """Class decorator: register an edit kind by its ``kind`` for reading sessions."""
    if not cls.kind or cls.kind in EDIT_KINDS:
        raise ValueError(f"edit kind {cls.kind!r} is empty or registered already")
    EDIT_KINDS[cls.kind] = cls
    return cls


def edit_from_json(data: dict) -> Edit:
    kind = data.get("kind") if isinstance(data, dict) else None
    if kind not in EDIT_KINDS:
        raise ValueError(f"unknown edit kind {kind!r}; known: {', '.join(EDIT_KINDS)}")
    return EDIT_KINDS[kind].from_json(data)


MetricsOf = dict[str, dict[str, ChannelMetrics]]  # method -> channel -> metrics
Errors3DOf = dict[str, dict[str, Joint3D]]  # method -> joint -> its 3D error


@dataclass(frozen=True)
class EditRecord:
    """An edit in place on a result, with the metrics of what it changed before and after it:
    per channel (RMSD, DTWn) and per joint in 3D."""

    edit: Edit
    automatic: bool  # made by the parameters (lcac = flagged or auto), not by the expert
    before: MetricsOf
    after: MetricsOf
    before_3d: Errors3DOf = field(default_factory=dict)
    after_3d: Errors3DOf = field(default_factory=dict)

    def describe(self) -> str:
        changes = []
        for method, channels in self.after.items():
            for channel, after in channels.items():
                before = self.before[method][channel]
                where = f" {channel}" if len(self.edit.channels) > 1 else ""
                changes.append(f"{short_label(method)}{where} RMSD {before.rmsd:.2f}° → {after.rmsd:.2f}°")
            for joint, after in self.after_3d.get(method, {}).items():
                changes.append(f"{short_label(method)} 3D {after.describe(self.before_3d[method][joint])}")
        return self.edit.describe() + (": " + ", ".join(changes) if changes else "")

    def lowers_3d_error(self, method: str, joint: str) -> bool:
        return self.after_3d[method][joint].geodesic < self.before_3d[method][joint].geodesic

    def to_json(self, channel: str) -> dict:
        """For a report entry of one channel: the edit, that channel's metrics and its joint's 3D
        error before and after."""
        joint = joint_of(channel)
        return {
            **self.edit.to_json(),
            "automatic": self.automatic,
            "metrics_before": {m: c[channel].to_json() for m, c in self.before.items() if channel in c},
            "metrics_after": {m: c[channel].to_json() for m, c in self.after.items() if channel in c},
            "errors_3d_before": {m: j[joint].to_json() for m, j in self.before_3d.items() if joint in j},
            "errors_3d_after": {m: j[joint].to_json() for m, j in self.after_3d.items() if joint in j},
        }


def _changed_metrics(result: GroupResult, edit: Edit) -> MetricsOf:
    return {m: {c: result.metrics[m][c] for c in edit.channels} for m in edit.targets if m in result.metrics}


def _joint_errors(result: GroupResult, edit: Edit) -> Errors3DOf:
    names = result.joint_names
    out = {}
    for method in edit.targets:
        if method in result.pose_errors:
            errors, parents = result.pose_errors[method], result.poses.parents
            out[method] = {j: joint_error(errors, method, names.index(j), names, parents) for j in edit.joints}
    return out


def _measure_again(result: GroupResult, edit: Edit) -> None:
    """The 3D errors of the edit's targets with it, once per result and list of edits so far."""
    for method in edit.targets:
        if method in result.pose_errors:
            so_far = tuple(r.edit for r in result.applied if method in r.edit.targets) + (edit,)
            key = ("3d", method, so_far)
            result.pose_errors[method] = result.memo(key, lambda m=method: result.measure_3d([m])[m])


def apply_edit(result: GroupResult, edit: Edit, *, automatic: bool = False) -> EditRecord:
    """Apply one more edit to a result; GroupError when it does not belong there or cannot apply."""
    if not edit.concerns(result):
        raise GroupError(f"{edit.describe()}: {', '.join(edit.channels)} not averaged in this group", result.group_path)
    problem = edit.problem(result)
    if problem is not None:
        raise GroupError(f"{edit.describe()}: {problem}", result.group_path)
    before, before_3d = _changed_metrics(result, edit), _joint_errors(result, edit)
    if not edit.acts_before_averaging:  # those are in the result already, through its input
        edit.apply(result)
        _measure_again(result, edit)
    record = EditRecord(edit, automatic, before, _changed_metrics(result, edit), before_3d, _joint_errors(result, edit))
    result.applied.append(record)
    return record


def apply_edits(result: GroupResult, edits) -> list[str]:
    """Rebuild the result's edited state: the automatic edits, then ``edits`` in order. Edits of
    channels the result lacks are left out silently; the others that cannot apply are left out
    and returned, each with its reason."""
    result.reset_to_unedited()
    skipped = []
    for automatic, edit in [(True, e) for e in result.automatic_edits] + [(False, e) for e in edits]:
        if not edit.concerns(result):
            continue
        try:
            apply_edit(result, edit, automatic=automatic)
        except GroupError as exc:
            skipped.append(f"{exc.message} (not applied)")
    return skipped


@dataclass
class EditHistory:
    """A group's edits in the order they were made, and the ones undone (for redo, not saved)."""

    edits: list[Edit] = field(default_factory=list)
    undone: list[Edit] = field(default_factory=list)  # the last undone last

    def push(self, edit: Edit) -> None:
        self.edits.append(edit)
        self.undone.clear()

    def undo(self, edit: Edit | None = None) -> Edit | None:
        """Take back ``edit`` (its last occurrence), or the last edit; None when there is none."""
        if not self.edits:
            return None
        edit = self.edits[-1] if edit is None else edit
        for i in range(len(self.edits) - 1, -1, -1):
            if self.edits[i] == edit:
                del self.edits[i]
                self.undone.append(edit)
                return edit
        raise ValueError(f"{edit.describe()} is not among this group's edits")

    def redo(self) -> Edit | None:
        if not self.undone:
            return None
        edit = self.undone.pop()
        self.edits.append(edit)
        return edit

    def input_edits(self) -> tuple[Edit, ...]:
        """The edits that change what is averaged: part of the identity of a result."""
        return tuple(e for e in self.edits if e.acts_before_averaging)
