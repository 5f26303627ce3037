"""The one family of errors a user's input can raise.

Every reader and validator raises :class:`MocapInputError` (or a subclass) with the file, the line
where known, and what is wrong, so the CLI and the GUI can show one line instead of a traceback.
"""

from __future__ import annotations

from pathlib import Path


class MocapInputError(Exception):
    """Bad input from the user: a malformed file, a mismatched group, an impossible parameter."""

    def __init__(self, message: str, file: str | Path | None = None, line: int | None = None):
        self.message = message
        self.file = str(file) if file is not None else None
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
