"""What goes into averaging a group: the recordings, their names, and what was left out and why.

The CLI and the review workspace both build it with :meth:`GroupInput.from_group`, so a group
with unreadable or mismatched files is handled one way: those files are left out, by name and
with the reader's reason, and the result says so. (The CLI refuses such a group unless
``--skip-bad-files`` is given; that is its policy, not another path.)

A take's group (:meth:`GroupInput.from_take`) averages slices of the take (``takes/slices.py``)
and keeps them in ``take``, so an edit of its cuts (``edits/take_cuts.py``) makes the slices again
(:meth:`GroupInput.with_spans`); a repetition the reviewer left out stays out.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .dataset import TechniqueGroup
from .errors import GroupError
from .majority import at_frame_time, frame_time_outlier_line, majority_frame_time
from .recording import Recording
from .takes.slices import Span, TakeSlices


@dataclass(frozen=True)
class LeftOut:
    name: str  # dataset-relative file name
    reason: str

    def describe(self) -> str:
        return f"left out {self.name}: {self.reason}"


@dataclass(frozen=True)
class GroupInput:
    path: str  # the group's dataset-relative path ("." for the dataset root)
    recordings: tuple[Recording, ...]  # X1..XK
    names: tuple[str, ...]  # their dataset-relative file names, in the same order
    left_out: tuple[LeftOut, ...] = ()
    take: TakeSlices | None = None  # a take's group: the take and its cuts, which the slices come from

    @classmethod
    def from_group(cls, group: TechniqueGroup) -> GroupInput:
        """The readable recordings of a group, at the majority's frame time (``majority``); its
        unreadable or mismatched files are left out."""
        frame_time = majority_frame_time(group.recordings) if group.recordings else None
        return cls(
            path=group.path,
            recordings=tuple(at_frame_time(r, frame_time) for r in group.recordings),
            names=tuple(group.relative(r.source) for r in group.recordings),
            left_out=tuple(
                LeftOut(e.file, e.message if e.line is None else f"line {e.line}: {e.message}") for e in group.errors
            ),
        )

    @classmethod
    def from_take(cls, path: str, slices: TakeSlices, left_out: tuple[LeftOut, ...] = ()) -> GroupInput:
        """The repetitions of a take, each a slice of it; those named in ``left_out`` stay out."""
        out = {left.name for left in left_out}
        kept = [(name, span) for name, span in zip(slices.names(), slices.spans) if name not in out]
        return cls(
            path=path,
            recordings=tuple(slices.recording(span) for _, span in kept),
            names=tuple(name for name, _ in kept),
            left_out=tuple(left_out),
            take=slices,
        )

    def with_spans(self, spans: tuple[Span, ...]) -> GroupInput:
        """A take's group cut otherwise (ValueError for a group that is no take's)."""
        if self.take is None:
            raise ValueError(f"{self.path} is no take: it has no cuts to change")
        return GroupInput.from_take(self.path, self.take.with_spans(spans), self.left_out)

    @classmethod
    def from_recordings(cls, recordings: Sequence[Recording], path: str = ".") -> GroupInput:
        names = [r.source.name if r.source is not None else f"recording{i + 1}" for i, r in enumerate(recordings)]
        return cls(path=path, recordings=tuple(recordings), names=tuple(names))

    def check_averageable(self) -> None:
        """Raise GroupError naming the first recording that cannot be averaged with the others."""
        if len(self.recordings) < 2:
            raise GroupError(f"{len(self.recordings)} recording(s); averaging needs at least 2", self.path)
        reference = self.recordings[0]
        for recording, name in zip(self.recordings[1:], self.names[1:]):
            difference = reference.skeleton.first_difference(recording.skeleton)
            if difference is not None:
                raise GroupError(f"{name} does not match {self.names[0]}: {difference}", self.path)
        for recording, name in zip(self.recordings, self.names):
            if recording.frames < 2:
                raise GroupError(f"{name} has {recording.frames} frame(s); averaging needs at least 2", self.path)
            bad = ~np.isfinite(recording.motion)
            if bad.any():
                frame, column = (int(v) for v in np.argwhere(bad)[0])
                raise GroupError(
                    f"{name} has a NaN or infinite value in {recording.channel_names[column]} at frame {frame}",
                    self.path,
                )

    def warnings(self) -> list[str]:
        """What a user should know about the input: left-out files, recording warnings, frame times."""
        warnings = [left.describe() for left in self.left_out]
        for recording, name in zip(self.recordings, self.names):
            warnings += [f"{name}: {w}" for w in recording.warnings if "Frame Time" not in w]
        line = frame_time_outlier_line(self.recordings, self.names)
        if line is not None:  # given as they are (from_group picks every recording's frames at one rate)
            warnings.append(line)
        return warnings
