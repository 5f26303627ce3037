"""The review session: everything an expert decided about a dataset, saved after every edit.

A session holds the dataset path, the averaging parameters, and per technique group the list of
edits (``core/edits``: LCAC, flags by hand, ...; each knows how to save itself and is made again
when the group is averaged again), the review status and a free-text note, plus the UI
selection. It is JSON with a format version, written atomically (``core/atomic.py``).

Where it lives, how two windows share it, what happens to a broken or stale copy and how it
survives a read-only folder or a full disk is ``session_store.py`` (its docstring is the design);
how a file is read, with its bad parts set aside, is ``session_reader.py``.

Version 2 keeps one list of edits per group, each with its ``kind``. Version 1 (the first
releases) kept the manual flags and unflags as two lists and the LCAC edits without a kind; it is read and
turned into the list, and written back as version 2. A later release added to a file its save
counter, the time and writer of that save and the dataset's fingerprint: keys a version-2 reader
of before ignores, so the version stayed 2.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

from ..core.atomic import atomic_write_text
from ..core.edits import Edit, EditHistory
from ..core.parameters import AveragingParameters

SESSION_FILENAME = ".mocap-studio-session.json"
SESSION_FORMAT = "mocap-studio-session"
SESSION_VERSION = 2


class ReviewStatus(StrEnum):
    """Where the expert's review of a group stands (saved by value)."""

    TO_REVIEW = "to review"
    APPROVED = "approved"
    NEEDS_WORK = "needs work"


REVIEW_STATUSES = tuple(ReviewStatus)
DEFAULT_STATUS = ReviewStatus.TO_REVIEW


@dataclass
class GroupReview:
    status: ReviewStatus = DEFAULT_STATUS
    note: str = ""
    history: EditHistory = field(default_factory=EditHistory)  # the undone edits are not saved

    def __post_init__(self):
        self.status = ReviewStatus(self.status)

    @property
    def edits(self) -> list[Edit]:
        return self.history.edits

    def is_empty(self) -> bool:
        return self.status == DEFAULT_STATUS and not self.note and not self.edits

    def to_json(self) -> dict:
        return {"status": self.status, "note": self.note, "edits": [e.to_json() for e in self.edits]}


@dataclass
class Session:
    dataset: str  # the dataset root as given when it was opened (absolute)
    parameters: AveragingParameters = field(default_factory=AveragingParameters)
    groups: dict[str, GroupReview] = field(default_factory=dict)
    ui: dict = field(default_factory=dict)  # what the window shows: group, channel, frame, camera, ...
    path: Path | None = None  # where it was read from or last saved
    saves: int = 0  # how many times this session was saved, over every place it lived in
    saved_at: float = 0.0  # when (time.time()) that last save was made
    writer: str = ""  # who made it: host, process and a random part, one per opening
    fingerprint: str = ""  # the dataset's recordings (names and contents) it was made for
    based_on: str = ""  # the save it was made from ("writer#saves"): the base of a three-way merge

    def review(self, group_path: str) -> GroupReview:
        """The group's review record, created on first use."""
        if group_path not in self.groups:
            self.groups[group_path] = GroupReview()
        return self.groups[group_path]

    @property
    def stamp(self) -> str:
        """This save's identity: "writer#saves"."""
        return f"{self.writer}#{self.saves}"

    def decisions(self) -> dict:
        """What the expert decided: the part two copies are compared and merged by."""
        return {
            "parameters": self.parameters.to_json(),
            "groups": {p: r.to_json() for p, r in sorted(self.groups.items()) if not r.is_empty()},
        }

    def to_json(self) -> dict:
        return {
            "format": SESSION_FORMAT,
            "version": SESSION_VERSION,
            "dataset": self.dataset,
            "fingerprint": self.fingerprint,
            "saves": self.saves,
            "saved_at": self.saved_at,
            "writer": self.writer,
            "based_on": self.based_on,
            **self.decisions(),
            "ui": dict(self.ui),
        }

    def to_text(self) -> str:
        # ASCII with \\u escapes: a name that is not valid UTF-8 (its bytes as lone surrogates)
        # reads back exactly, and no encoding of the file system or editor can garble it
        return json.dumps(self.to_json(), indent=2, ensure_ascii=True) + "\n"

    def save(self, path: str | Path) -> Path:
        """Write a copy atomically to ``path`` (the dataset's own places are ``session_store``'s)."""
        path = Path(path)
        atomic_write_text(path, self.to_text())
        return path
