"""A take as the input of a group: its repetitions are slices of the take, made in memory.

A take opened in the review is never cut into files: its group averages ``TakeSlices``, the take
as read and where each repetition lies (``spans``: first and last frame, inclusive, counted from
0). A slice is the take's own frames, nothing resampled, like a repetition ``split`` writes.

A slice is named after the take and its frames, ``<take without .take.bvh>@<first>-<last>.bvh``
beside the take (``kicks/mae_geri_right@189-429.bvh``): the name says exactly what was averaged
and stays the same when another repetition's cut changes, so what the reviewer decided about one
repetition (left out, with a reason) still names it after the next edit of the cuts. Its content
hash is the take's with its frames, so a result kept on disk is used again only for the same take
cut the same way.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, replace
from pathlib import PurePosixPath

from ..recording import Recording

__all__ = ["Span", "TakeSlices", "slice_name"]

Span = tuple[int, int]  # a repetition's first and last frame in the take, inclusive


def slice_name(take_name: str, span: Span) -> str:
    """The dataset-relative name of a repetition of the take ``take_name`` (module docstring)."""
    path = PurePosixPath(take_name)
    stem = path.name
    for suffix in (".take.bvh", ".bvh"):
        if stem.lower().endswith(suffix) and len(stem) > len(suffix):
            stem = stem[: -len(suffix)]
            break
    name = f"{stem}@{span[0]}-{span[1]}.bvh"
    return name if str(path.parent) == "." else f"{path.parent}/{name}"


@dataclass(frozen=True)
class TakeSlices:
    name: str  # the take's dataset-relative file name
    take: Recording  # the whole take, as read
    spans: tuple[Span, ...]

    def __post_init__(self):
        object.__setattr__(self, "spans", tuple((int(a), int(b)) for a, b in self.spans))

    @property
    def sha256(self) -> str:
        """The take's content hash (of the bytes it was read from)."""
        return self.take.source_sha256

    @property
    def frames(self) -> int:
        return self.take.frames

    def names(self) -> tuple[str, ...]:
        return tuple(slice_name(self.name, span) for span in self.spans)

    def recording(self, span: Span) -> Recording:
        """The repetition's frames of the take, as a recording of its own."""
        first, last = span
        digest = hashlib.sha256(f"{self.sha256}:{first}:{last}".encode()).hexdigest()
        return self.take.with_motion(self.take.motion[first : last + 1].copy(), source_sha256=digest)

    def recordings(self) -> tuple[Recording, ...]:
        return tuple(self.recording(span) for span in self.spans)

    def with_spans(self, spans) -> TakeSlices:
        return replace(self, spans=tuple(spans))
