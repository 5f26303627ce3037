"""What a recording's content is, for deciding whether something made from it still holds: the
SHA-256 of its file's bytes. The reader hashes the bytes it parses (``Recording.source_sha256``),
so a result and the hash always describe the same bytes, and nothing is read twice; a file that
was not read (unreadable, of another skeleton) is hashed here."""

from __future__ import annotations

import hashlib
from pathlib import Path

from .recording import Recording
from .regular_files import open_regular

_CHUNK = 1 << 20


def file_sha256(path: Path) -> str:
    """The hash of a file's bytes (OSError when it cannot be read)."""
    digest = hashlib.sha256()
    with open_regular(path) as fh:
        while chunk := fh.read(_CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


def recording_sha256(recording: Recording) -> str:
    """The hash of the bytes a recording was read from; of its file now for one made otherwise."""
    return recording.source_sha256 or file_sha256(Path(recording.source))
