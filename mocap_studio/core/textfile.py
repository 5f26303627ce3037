"""A user's text file as a string: UTF-8, a leading byte-order mark dropped, one clear error else."""

from __future__ import annotations

from pathlib import Path

from .errors import MocapInputError
from .regular_files import read_regular


def read_text_file(path: Path, error: type[MocapInputError], kind: str) -> str:
    """The text of ``path``; ``error`` (naming the file and, for bad bytes, the line) otherwise.

    ``kind`` names the expected format in the message ("BVH", "CSV").
    """
    return decode_text(read_file_bytes(path, error), path, error, kind)


def read_file_bytes(path: Path, error: type[MocapInputError]) -> bytes:
    """The bytes of ``path``; ``error`` naming the file when it cannot be read."""
    try:
        return read_regular(path)
    except OSError as exc:
        raise error(f"cannot read file: {exc.strerror or exc}", path) from None


def decode_text(data: bytes, where, error: type[MocapInputError], kind: str) -> str:
    nul = data.find(b"\x00")
    if nul >= 0:
        raise error(f"binary content (NUL byte), not a {kind} text file", where, data.count(b"\n", 0, nul) + 1)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = exc.object.count(b"\n", 0, exc.start) + 1  # exc.object: the bytes after a byte-order mark
        raise error(f"binary or non-UTF-8 content, not a {kind} text file", where, line) from None
