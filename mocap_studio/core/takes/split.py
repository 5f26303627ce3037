"""A cut take written out: every repetition a BVH file that is an exact slice of the take, and
the cuts file beside them.

A slice is the take's own header (the ``Frames:`` line giving the slice's count, every other
line as it was) and the take's own frame lines from the repetition's first to its last, byte for
byte: nothing is parsed and printed again, nothing resampled. The cuts file (``cuts.json``)
gives every repetition's frames and seconds, its confidence (and its distance to the template
when one was given), the method and every parameter, and the take's fingerprint (size and
SHA-256), so a cut can be traced to the exact take it came from.

Every file is written atomically (``core/atomic.py``), the repetitions first and the cuts file
last. A folder that already holds a cut is left alone unless ``force``; then the new files replace
it and the old repetitions the new cut does not rewrite are removed. A folder holding recordings
that are no cut's is never written into.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass
from pathlib import Path

from ..atomic import atomic_write_bytes, atomic_write_text
from ..bvh import motion_layout
from ..dataset import TAKE_SUFFIX, is_recording_name
from ..errors import BvhError, printable
from ..textfile import decode_text
from .cuts import TakeCuts, TakeError

__all__ = ["CUTS_FORMAT", "CUTS_NAME", "TakeText", "cuts_document", "default_folder", "take_name", "write_split"]

CUTS_NAME = "cuts.json"
CUTS_FORMAT = "mocap-studio cuts"
CUTS_VERSION = 1


@dataclass(frozen=True)
class TakeText:
    """A take file's lines as they are: its header (line endings kept) and its frame lines."""

    header: tuple[str, ...]
    frames_line: int  # index of the 'Frames:' line in the header
    rows: tuple[str, ...]  # the frame lines, endings kept, blank lines between them left out
    data: bytes

    @classmethod
    def read(cls, path: Path) -> TakeText:
        try:
            data = Path(path).read_bytes()
        except OSError as exc:
            raise BvhError(f"cannot read file: {exc.strerror or exc}", path) from None
        lines = decode_text(data, path, BvhError, "BVH").splitlines(keepends=True)
        frames_line, first = motion_layout([line.rstrip("\r\n") for line in lines], path)
        while first < len(lines) and not lines[first].split():
            first += 1  # blank lines before the first frame belong to the header
        rows = tuple(line for line in lines[first:] if line.split())
        return cls(tuple(lines[:first]), frames_line, rows, data)

    @property
    def newline(self) -> str:
        line = self.header[self.frames_line]
        return line[len(line.rstrip("\r\n")) :] or "\n"

    def slice_text(self, first: int, last: int) -> str:
        """The BVH text of frames first..last (inclusive): the header with their count, then the
        take's own frame lines."""
        header = list(self.header)
        header[self.frames_line] = f"Frames: {last - first + 1}{self.newline}"
        rows = list(self.rows[first : last + 1])
        if rows and not rows[-1].endswith(("\n", "\r")):
            rows[-1] += self.newline
        return "".join(header + rows)

    def fingerprint(self) -> dict:
        return {"size": len(self.data), "sha256": hashlib.sha256(self.data).hexdigest()}


def take_name(path: Path) -> str:
    """What a take's repetitions and their folder are named after: its name without ``.take.bvh``
    or ``.bvh``."""
    name = path.name
    for suffix in (TAKE_SUFFIX, ".bvh"):
        if name.lower().endswith(suffix):
            return name[: -len(suffix)] or name
    return path.stem


def default_folder(path: Path) -> Path:
    """Beside the take, named after it."""
    return path.parent / take_name(path)


def _repetition_files(name: str, count: int) -> list[str]:
    width = max(2, len(str(count)))
    return [f"{name}_{k + 1:0{width}d}.bvh" for k in range(count)]


def cuts_document(take_path: Path, text: TakeText, cuts: TakeCuts, files: list[str], template: dict | None) -> dict:
    """The cuts file's content (module docstring)."""
    with_distance = cuts.method == "template"
    return {
        "format": CUTS_FORMAT,
        "version": CUTS_VERSION,
        "take": {
            "file": printable(take_path.name),
            **text.fingerprint(),
            "frames": cuts.frames,
            "frame_time": cuts.frame_time,
        },
        "method": cuts.method,
        "template": template,
        "period_s": round(cuts.period, 4),
        "parameters": cuts.parameters,
        "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "repetitions": [
            {
                "file": file,
                "first_frame": r.first,
                "last_frame": r.last,
                "frames": r.frames,
                "start_s": round(r.first * cuts.frame_time, 6),
                "end_s": round(r.last * cuts.frame_time, 6),
                "confidence": round(r.confidence, 4),
            }
            | ({"distance": round(r.distance, 4)} if with_distance else {})
            for file, r in zip(files, cuts.repetitions)
        ],
    }


def _previous_cut(folder: Path) -> dict | None:
    try:
        document = json.loads((folder / CUTS_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return document if isinstance(document, dict) and document.get("format") == CUTS_FORMAT else None


def _check_folder(folder: Path, take_path: Path, force: bool) -> set[str]:
    """The files of a previous cut in the folder (which ``force`` lets the new cut replace)."""
    if folder.exists() and not folder.is_dir():
        raise TakeError("exists and is not a folder", folder)
    if not folder.is_dir():
        return set()
    previous = _previous_cut(folder)
    old = {str(r.get("file")) for r in previous.get("repetitions", []) if isinstance(r, dict)} if previous else set()
    foreign = sorted(p.name for p in folder.iterdir() if is_recording_name(p.name) and p.name not in old)
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
        raise TakeError(
            f"the folder holds recordings that are no cut of a take ({shown}); choose another --out", folder
        )
    if previous is not None and not force:
        source = previous.get("take", {}).get("file", "a take") if isinstance(previous.get("take"), dict) else "a take"
        raise TakeError(
            f"the folder already holds the cuts of {source} ({len(old)} repetitions, written "
            f"{previous.get('written', 'before')}); --force replaces them",
            folder,
        )
    if take_path.parent.resolve() == folder.resolve() and is_recording_name(take_path.name):
        raise TakeError(
            f"the take {take_path.name} is in the folder: its cuts would be a group with the take in it", folder
        )
    return old


def write_split(
    take_path: Path, cuts: TakeCuts, folder: Path, *, force: bool = False, template: dict | None = None
) -> list[Path]:
    """Write every repetition of the take and the cuts file into ``folder`` (module docstring);
    returns the repetition files in order."""
    take_path, folder = Path(take_path), Path(folder)
    text = TakeText.read(take_path)
    if len(text.rows) != cuts.frames:
        raise TakeError(f"the take holds {len(text.rows)} frame lines, its cut {cuts.frames} frames", take_path)
    old = _check_folder(folder, take_path, force)
    names = _repetition_files(take_name(take_path), len(cuts.repetitions))
    try:
        for name, repetition in zip(names, cuts.repetitions):
            atomic_write_bytes(folder / name, text.slice_text(repetition.first, repetition.last).encode("utf-8"))
        document = cuts_document(take_path, text, cuts, names, template)
        atomic_write_text(folder / CUTS_NAME, json.dumps(document, indent=1, ensure_ascii=True) + "\n")
        for stale in sorted(old - set(names)):
            if "/" not in stale and is_recording_name(stale):
                (folder / stale).unlink(missing_ok=True)
    except OSError as exc:
        raise TakeError(f"cannot write the cuts: {exc.strerror or exc}", exc.filename or folder) from None
    return [folder / name for name in names]
