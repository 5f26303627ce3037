"""A take's cuts: where every repetition starts and ends, how sure the cutter is, and why."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import MocapInputError

__all__ = ["Repetition", "TakeCuts", "TakeError"]


class TakeError(MocapInputError):
    """A take that cannot be cut as asked: what was found, in one line."""


@dataclass(frozen=True)
class Repetition:
    first: int  # first frame, counted from 0
    last: int  # last frame, inclusive (back-to-back repetitions share it with the next one's first)
    confidence: float  # 0..1: 1 − its distance to the template ÷ the distance between unrelated frames
    distance: float  # RMS joint distance to the template along their alignment, the file's length unit

    @property
    def frames(self) -> int:
        return self.last - self.first + 1


@dataclass(frozen=True)
class TakeCuts:
    repetitions: tuple[Repetition, ...]
    frames: int  # of the take
    frame_time: float
    method: str  # "repetitions" (found in the take), "count" (--count N), "template" (--template/--like)
    template_frames: int  # of the template the occurrences were matched with, at the take's rate
    period: float  # seconds: the typical repetition the search found (the template's duration)
    parameters: dict = field(default_factory=dict)  # every setting that shaped the cut

    def seconds(self, frame: int) -> float:
        return frame * self.frame_time
