"""The one family of errors a user's input can raise.

Every reader and validator raises :class:`MocapInputError` (or a subclass) with the file, the line
where known, and what is wrong, so the CLI and the GUI can show one line instead of a traceback.
"""

from __future__ import annotations

import os
from pathlib import Path


def printable(path: str | os.PathLike) -> str:
    """How a path is shown in messages, reports and JSON: valid Unicode whatever the file system holds.

    A name that is not valid UTF-8 reaches Python with its bytes as lone surrogates
    (surrogateescape), which a strict stdout, a JSON reader or Qt cannot take; each such byte is
    written as ``\\xNN`` instead (``caf\\xe9``). Valid names are returned unchanged.
    """
    text = os.fspath(path)
    if isinstance(text, bytes):
        return text.decode("utf-8", "backslashreplace")
    try:
        text.encode("utf-8")
        return text
    except UnicodeEncodeError:
        pass
    try:
        raw = text.encode("utf-8", "surrogateescape")
    except UnicodeEncodeError:  # a surrogate that did not come from a file name
        return text.encode("utf-8", "backslashreplace").decode("utf-8")
    return raw.decode("utf-8", "backslashreplace")


class MocapInputError(Exception):
    """Bad input from the user: a malformed file, a mismatched group, an impossible parameter."""

    def __init__(self, message: str, file: str | Path | None = None, line: int | None = None):
        self.message = message
        self.file = printable(file) if file is not None else None
        self.line = line
        super().__init__(self.describe())

    def describe(self) -> str:
        where = ""
        if self.file is not None:
            where = self.file if self.line is None else f"{self.file}:{self.line}"
            where += ": "
        return f"{where}{self.message}"


class BvhError(MocapInputError):
    """A BVH file that cannot be read."""


class CsvError(MocapInputError):
    """A CSV motion file that cannot be read."""


class GroupError(MocapInputError):
    """Recordings that cannot be averaged together."""
