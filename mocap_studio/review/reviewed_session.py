"""The review session a command-line job follows, so that every output shows the reviewed result.

What the window shows of a group is its recordings averaged with the session's parameters, then
its edits (LCAC, flags, rotation-space joints, resolved flags) and exclusions. ``video``,
``evaluate`` and ``average`` show the same when the dataset has a session (``--ignore-session``
to average the recordings as they are), as ``report`` and the window's exports do.

The session of a folder is the one of the nearest folder at or above it that has one (beside it,
or in the user's config folder when the dataset was read-only: ``session_places``). It is read,
never written and never locked: a job may run while a window has the dataset open, and sees
its latest save. Of two copies the newer counts, as the window decides.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path

from ..core.edits import Edit
from ..core.edits.exclude import ExcludeRecordingEdit
from ..core.errors import MocapInputError, printable
from ..core.parameters import AveragingParameters
from .session import Session
from .session_places import config_session_path, dataset_session_path
from .session_reader import read_session_file


@dataclass(frozen=True)
class ReviewedSession:
    dataset: Path  # the folder the session belongs to (resolved)
    session: Session
    place: Path  # the file it was read from

    @property
    def parameters(self) -> AveragingParameters:
        return self.session.parameters

    def edits(self, group_dir: str | Path, root: str | Path | None = None) -> list[Edit]:
        """The reviewer's edits of the group in ``group_dir``, in order; a left-out recording is
        named relative to ``root`` (the folder the job names files from; the session's dataset
        by default), as the job's GroupInput names it."""
        review = self.session.groups.get(self.group_key(group_dir))
        if review is None:
            return []
        root = Path(root).resolve() if root is not None else self.dataset
        return [self._rooted(edit, root) for edit in review.edits]

    def group_key(self, group_dir: str | Path) -> str:
        relative = Path(os.path.abspath(group_dir)).resolve().relative_to(self.dataset)
        return printable(relative.as_posix()) or "."

    def _rooted(self, edit: Edit, root: Path) -> Edit:
        if not isinstance(edit, ExcludeRecordingEdit) or root == self.dataset:
            return edit
        try:
            name = (self.dataset / edit.recording).relative_to(root).as_posix()
        except ValueError:  # outside the job's folder: it cannot name a recording there
            return edit
        return replace(edit, recording=name)

    def describe(self, group_dirs: list[Path] | None = None) -> str:
        """One line: which session, and how much of it the job's groups take."""
        keys = None if group_dirs is None else {self.group_key(d) for d in group_dirs}
        reviews = [r for k, r in self.session.groups.items() if keys is None or k in keys]
        edits = [e for r in reviews for e in r.edits]
        excluded = sum(isinstance(e, ExcludeRecordingEdit) for e in edits)
        return (
            f"the review session of {printable(self.dataset)} ({printable(self.place.name)}): "
            f"{len(edits) - excluded} edit(s), {excluded} recording(s) left out; --ignore-session averages without them"
        )


def find_session(path: str | Path) -> ReviewedSession | None:
    """The session that covers ``path`` (a group folder or a dataset), or None."""
    start = Path(os.path.abspath(path)).resolve()
    for folder in (start, *start.parents):
        copies = []
        for place in (dataset_session_path(folder), config_session_path(folder)):
            if not place.is_file():
                continue
            try:
                copies.append((read_session_file(place).session, place))
            except MocapInputError:  # not a session the window could read either: it would start anew
                continue
        if copies:
            session, place = max(copies, key=lambda copy: (copy[0].saves, copy[0].saved_at))
            return ReviewedSession(folder, session, place)
    return None
