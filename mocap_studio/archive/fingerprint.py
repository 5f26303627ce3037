"""What a group's templates were made from: each recording's name, size, modification time and
SHA-256, taken before the recordings are read (so a file changed while it was read is seen as
changed by the next run, never the other way round)."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from ..core.dataset import recording_files
from ..core.errors import printable
from ..core.regular_files import open_regular

CHUNK = 1 << 20


def file_fingerprint(file: Path, root: Path) -> dict:
    """A file that cannot be read gets size, time and hash None: fixing it is a change."""
    entry = {"file": printable(file.relative_to(root).as_posix()), "size": None, "mtime_ns": None, "sha256": None}
    try:
        digest = hashlib.sha256()
        with open_regular(file) as fh:  # a FIFO named .bvh would block the run for good
            info = os.fstat(fh.fileno())
            while chunk := fh.read(CHUNK):
                digest.update(chunk)
    except OSError:
        return entry
    entry.update(size=info.st_size, mtime_ns=info.st_mtime_ns, sha256=digest.hexdigest())
    return entry


def group_fingerprint(directory: Path, root: Path) -> list[dict]:
    """Every recording file of a group folder, in the order the group reads them."""
    return [file_fingerprint(file, root) for file in recording_files(directory)]


def same_inputs(recorded: list[dict], current: list[dict]) -> bool:
    """The same files with the same contents. A new modification time alone (a copy, a touch) is
    not a change: the content hash decides."""

    def key(entries):
        return [(e["file"], e["size"], e["sha256"]) for e in entries]

    return key(recorded) == key(current)


def input_bytes(directory: Path) -> int:
    """The size of a group's recordings, to start the largest groups first."""
    total = 0
    for file in recording_files(directory):
        try:
            total += file.stat().st_size
        except OSError:
            pass
    return total
