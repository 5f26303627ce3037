"""Edits of a take's cuts: a cut moved, a repetition split in two, two merged, one dropped (a
false start). Each acts before averaging: it changes which frames of the take each repetition
holds (``GroupInput.with_spans``), so the group is averaged on the cuts as the coach set them,
and undoing it gives back the cuts before it.

An edit names what it acts on by frames of the take, not by the repetition's number, which
changes as repetitions are split, merged or dropped: "the cut at frame 429" is the same cut
after the repetition before it was dropped. And it names the take by its content (SHA-256 of its
bytes): on a take that changed on disk since, the edit no longer applies (``problem_on``) and is
kept, said and shown as such until the reviewer drops it, never made on frames it was not made
for.

A cut is a repetition's first or last frame; back-to-back repetitions share theirs, so moving
it moves the end of one and the start of the next. A cut never moves onto or past another (so
every repetition keeps two frames or more), cuts stay inside the take, and a take keeps two
repetitions (averaging needs two).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from ..errors import GroupError
from ..group_input import GroupInput
from ..results import GroupResult
from ..takes.slices import Span, TakeSlices
from .base import Edit, edit_kind

__all__ = [
    "DropRepetitionEdit",
    "MergeRepetitionsEdit",
    "MoveCutEdit",
    "SplitRepetitionEdit",
    "TakeCutEdit",
    "cuts_after",
]


class CutProblem(ValueError):
    """Why an edit of the cuts cannot be made on the cuts it is given."""


class TakeCutEdit(Edit):
    """What every edit of a take's cuts shares (module docstring); each kind its own class."""

    acts_before_averaging = True
    take_sha256: str
    frame_time: float

    def _check_common(self) -> None:
        if not (isinstance(self.take_sha256, str) and len(self.take_sha256) == 64):
            raise ValueError(f"take_sha256 {self.take_sha256!r} is not a SHA-256 in hex")
        if not (isinstance(self.frame_time, (int, float)) and 0 < self.frame_time < 10):
            raise ValueError(f"frame_time {self.frame_time!r} is not a frame time in seconds")

    @property
    def channels(self) -> tuple[str, ...]:
        return ()

    def apply(self, result: GroupResult) -> None:
        """Nothing to change afterwards: the result was averaged on the cuts it makes."""

    def cut(self, spans: tuple[Span, ...], frames: int) -> tuple[Span, ...]:
        """The cuts with this edit made; CutProblem when it cannot be."""
        raise NotImplementedError

    def problem_on(self, slices: TakeSlices | None) -> str | None:
        """Why it cannot be made on the take's cuts, or None."""
        if slices is None:
            return "the group is no take: it has no cuts to change"
        if slices.sha256 != self.take_sha256:
            return "the take changed on disk since this edit: it was made on other frames"
        try:
            self.cut(slices.spans, slices.frames)
        except CutProblem as exc:
            return str(exc)
        return None

    def apply_to_input(self, group_input: GroupInput) -> GroupInput:
        problem = self.problem_on(group_input.take)
        if problem is not None:
            raise GroupError(f"{self.describe()}: {problem}", group_input.path)
        return group_input.with_spans(self.cut(group_input.take.spans, group_input.take.frames))

    def at(self, frame: int) -> str:
        return f"{frame * self.frame_time:.2f} s"


def _frame(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError(f"{name} {value!r} is not a frame number")
    return value


def _inside(spans: list[Span], frames: int, what: str) -> tuple[Span, ...]:
    if spans[-1][1] > frames - 1:
        raise CutProblem(f"{what} would put a cut outside the take (frames 0–{frames - 1})")
    return tuple(spans)


def _two_left(spans, what: str) -> None:
    if len(spans) <= 2:
        raise CutProblem(f"{what} would leave one repetition; averaging needs two")


@edit_kind
@dataclass(frozen=True)
class MoveCutEdit(TakeCutEdit):
    kind = "take_move_cut"
    cut_frame: int  # where the cut is: a repetition's first or last frame (both, back to back)
    to: int
    take_sha256: str
    frame_time: float

    def __post_init__(self):
        _frame(self.cut_frame, "cut_frame"), _frame(self.to, "to")
        self._check_common()

    def cut(self, spans, frames):
        if not any(self.cut_frame in span for span in spans):
            raise CutProblem(f"no cut at frame {self.cut_frame} ({self.at(self.cut_frame)}) any more")
        low, high = sorted((self.cut_frame, self.to))
        crossed = sorted({f for span in spans for f in span if f != self.cut_frame and low <= f <= high})
        if crossed:
            nearest = crossed[0] if self.to > self.cut_frame else crossed[-1]
            raise CutProblem(f"moving the cut to frame {self.to} would cross the cut at frame {nearest}")
        moved = [tuple(self.to if f == self.cut_frame else f for f in span) for span in spans]
        return _inside(moved, frames, f"moving the cut to frame {self.to}")

    def describe(self) -> str:
        return f"moved the cut at {self.at(self.cut_frame)} to {self.at(self.to)} (frame {self.cut_frame} → {self.to})"


@edit_kind
@dataclass(frozen=True)
class SplitRepetitionEdit(TakeCutEdit):
    kind = "take_split"
    at_frame: int  # the new cut: the end of the first half and the start of the second
    take_sha256: str
    frame_time: float

    def __post_init__(self):
        _frame(self.at_frame, "at_frame")
        self._check_common()

    def cut(self, spans, frames):
        for k, (first, last) in enumerate(spans):
            if first < self.at_frame < last:
                return (*spans[:k], (first, self.at_frame), (self.at_frame, last), *spans[k + 1 :])
        raise CutProblem(f"no repetition runs through frame {self.at_frame} ({self.at(self.at_frame)}) to split")

    def describe(self) -> str:
        return f"split the repetition at {self.at(self.at_frame)} in two (frame {self.at_frame})"


@edit_kind
@dataclass(frozen=True)
class MergeRepetitionsEdit(TakeCutEdit):
    kind = "take_merge"
    cut_frame: int  # the last frame of the first of the two (back to back: the first of the second)
    take_sha256: str
    frame_time: float

    def __post_init__(self):
        _frame(self.cut_frame, "cut_frame")
        self._check_common()

    def cut(self, spans, frames):
        for k in range(len(spans) - 1):
            if spans[k][1] == self.cut_frame:
                _two_left(spans, "merging them")
                return (*spans[:k], (spans[k][0], spans[k + 1][1]), *spans[k + 2 :])
        raise CutProblem(f"no repetition ends at frame {self.cut_frame} ({self.at(self.cut_frame)}) before another")

    def describe(self) -> str:
        return f"merged the repetitions either side of {self.at(self.cut_frame)} into one (frame {self.cut_frame})"


@edit_kind
@dataclass(frozen=True)
class DropRepetitionEdit(TakeCutEdit):
    kind = "take_drop"
    first: int
    last: int
    take_sha256: str
    frame_time: float
    reason: str = ""

    def __post_init__(self):
        _frame(self.first, "first"), _frame(self.last, "last")
        self._check_common()
        object.__setattr__(self, "reason", str(self.reason).strip())

    def cut(self, spans, frames):
        if (self.first, self.last) not in spans:
            raise CutProblem(f"no repetition from frame {self.first} to {self.last} any more")
        _two_left(spans, "dropping it")
        return tuple(span for span in spans if span != (self.first, self.last))

    def describe(self) -> str:
        span = f"{self.first * self.frame_time:.2f}–{self.at(self.last)}"
        said = f"dropped the repetition {span} (frames {self.first}–{self.last})"
        return said + (f": {self.reason}" if self.reason else "")


def cuts_after(slices: TakeSlices, edits: Iterable[Edit]) -> tuple[tuple[Span, ...], list[tuple[Edit, str]]]:
    """The take's cuts with every edit of them that can be made, in order, and the others with
    why not (each is tried on the cuts the ones before it left)."""
    spans, refused = slices.spans, []
    for edit in edits:
        if not isinstance(edit, TakeCutEdit):
            continue
        problem = edit.problem_on(slices.with_spans(spans))
        if problem is None:
            spans = edit.cut(spans, slices.frames)
        else:
            refused.append((edit, problem))
    return spans, refused
