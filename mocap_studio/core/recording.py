"""A recording: a skeleton and its motion, frames × channels."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .skeleton import Skeleton

DEFAULT_FRAME_TIME = 0.01  # the suit records at 100 Hz

# The sane range of a recorded value: |value| <= VALUE_LIMIT for every motion channel and offset.
# Angles are degrees (1e6° is 2,800 turns, far beyond any unwrapped motion); positions are the
# file's lengths (mm, cm, m or inches: 1e6 of any is a kilometre or more, beyond any capture
# volume). A value beyond it cannot come from a suit, overflows the averaging's squares and sums
# and throws the 3D view off, so the readers reject the file, naming line, frame and channel:
# the error belongs to that recording, not to the group or the run that averages it.
VALUE_LIMIT = 1e6
# The sane frame times, seconds: 100 kHz to one frame in 10 s. A file's frame time outside them
# (1e300, a denormal 1e-320) cannot be a capture's; the reader refuses it, naming the line.
FRAME_TIME_RANGE = (1e-5, 10.0)


def first_value_beyond_limit(values: np.ndarray) -> tuple[int, int] | None:
    """(row, column) of the first |value| > VALUE_LIMIT in row order, or None."""
    beyond = np.abs(values) > VALUE_LIMIT
    if not beyond.any():
        return None
    row, column = np.argwhere(beyond)[0]
    return int(row), int(column)


@dataclass
class Recording:
    skeleton: Skeleton
    frame_time: float
    motion: np.ndarray  # (frames, channels), degrees and file lengths
    source: Path | None = None
    warnings: list[str] = field(default_factory=list)
    # the SHA-256 of the bytes it was read from ("" when not read from a file): what a result
    # averaged from it was made from, whatever the file's size and time say later
    source_sha256: str = ""

    def __post_init__(self):
        self.motion = np.asarray(self.motion, dtype=np.float64)
        if self.motion.ndim != 2 or self.motion.shape[1] != self.skeleton.channel_count:
            raise ValueError(f"motion has shape {self.motion.shape}, expected (frames, {self.skeleton.channel_count})")

    @property
    def frames(self) -> int:
        return self.motion.shape[0]

    @property
    def duration(self) -> float:
        return self.frames * self.frame_time

    @property
    def channel_names(self) -> list[str]:
        return self.skeleton.channel_names

    @property
    def name(self) -> str:
        return self.source.stem if self.source is not None else "recording"

    def channel(self, name: str) -> np.ndarray:
        return self.motion[:, self.skeleton.channel_index(name)]

    def with_motion(self, motion: np.ndarray, **changes) -> Recording:
        return replace(self, motion=np.asarray(motion, dtype=np.float64), warnings=list(self.warnings), **changes)
