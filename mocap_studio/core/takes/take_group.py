"""A take as a technique group of the review: its recordings are its repetitions, cut in memory.

The review opens a take (a ``.take.bvh`` file of the dataset, or any long BVH file opened as a
take) as a group of its own, named by the take's dataset-relative path. :func:`cut_take_file`
reads it and cuts it with the cutter's defaults (``cutter.cut_take``; slow enough to run off the
window's thread) and keeps what the review shows of it: the slices the group averages
(``slices.py``), the cutter's own cut (its confidences), and the take's whole-body speed, the
curve a timeline of the take draws. The take file is only read, never written.

A take the cutter refuses (too short, still, one repetition, nothing repeated) or cannot read is
a ``TakeError`` / ``BvhError`` saying so in one line, as ``split`` says it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..bvh import read_bvh
from ..dataset import FileError
from ..errors import MocapInputError, printable
from ..group_input import GroupInput
from ..recording import Recording
from .cuts import TakeCuts
from .cutter import DEFAULTS, cut_take
from .features import take_signals
from .slices import TakeSlices

__all__ = ["TakeGroup", "cut_take_file"]


@dataclass
class TakeGroup:
    """What a ``TechniqueGroup`` offers the review (``path``, ``name``, ``files``,
    ``recordings``, ``errors``, ``warnings``, ``relative``), for a take."""

    root: Path
    file: Path
    slices: TakeSlices | None = None  # the cutter's cut; None until cut
    cuts: TakeCuts | None = None
    speed: np.ndarray | None = None  # the take's whole-body speed per frame, file lengths per second
    errors: list[FileError] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    @property
    def path(self) -> str:
        return self.relative(self.file)

    @property
    def name(self) -> str:
        return printable(self.file.name)

    @property
    def directory(self) -> Path:
        return self.file.parent

    @property
    def files(self) -> list[Path]:
        return [self.file]

    @property
    def take(self) -> Recording | None:
        return self.slices.take if self.slices is not None else None

    @property
    def recordings(self) -> list[Recording]:
        """Its repetitions as the cutter cut them (the reviewer's edits act on the group's input)."""
        return list(self.slices.recordings()) if self.slices is not None else []

    def relative(self, file: Path) -> str:
        """Relative to the dataset root, "/"-separated, as a group's names are."""
        return printable(Path(file).relative_to(self.root).as_posix())

    def group_input(self) -> GroupInput:
        if self.slices is None:
            raise MocapInputError("the take is not cut yet", self.path)
        return GroupInput.from_take(self.path, self.slices)


def cut_take_file(
    root: Path, file: Path, progress: Callable[[int, int, str], None] | None = None, cancel=None
) -> TakeGroup:
    """Read and cut a take (module docstring); MocapInputError when it cannot be read or cut."""
    progress = progress or (lambda done, total, message="": None)
    group = TakeGroup(Path(root), Path(file))
    progress(0, 3, f"reading {group.path}")
    take = read_bvh(group.file)
    if cancel is not None and cancel():
        raise InterruptedError("cancelled")
    progress(1, 3, f"cutting {group.path} ({take.duration:.1f} s) into its repetitions")
    cuts = cut_take(take)
    if cancel is not None and cancel():
        raise InterruptedError("cancelled")
    progress(2, 3, "measuring the take's speed")
    group.speed = take_signals(take, DEFAULTS.speed_smoothing).speed
    group.cuts = cuts
    group.slices = TakeSlices(group.path, take, tuple((r.first, r.last) for r in cuts.repetitions))
    group.warnings = list(take.warnings)
    progress(3, 3, f"{len(cuts.repetitions)} repetitions, typical {cuts.period:.2f} s")
    return group
