"""The review session file: everything an expert decided about a dataset, saved after every edit.

A session holds the dataset path, the averaging parameters, and per technique group the list of
edits (``core/edits``: LCAC, flags by hand, ...; each knows how to save itself and is made again
when the group is averaged again), the review status and a free-text note, plus the UI
selection. It is JSON with a version field, written atomically, and lives
beside the dataset as ``.mocap-studio-session.json`` unless the user saves it elsewhere. When
the dataset folder is read-only (the shared real recordings are) it goes to the user's config
folder under a name derived from the dataset path, so reopening the dataset still finds it.

Version 2 keeps one list of edits per group, each with its ``kind``. Version 1 (until issue 10)
kept the manual flags and unflags as two lists and the LCAC edits without a kind; it is read and
turned into the list (flags first: they commute with LCAC), and written back as version 2.
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
import sys
from dataclasses import dataclass, field
from pathlib import Path

from ..core.atomic import atomic_write_text
from ..core.errors import MocapInputError
from ..core.edits import Edit, EditHistory, FlagEdit, LcacEdit, edit_from_json
from ..core.parameters import AveragingParameters
from ..core.results import FlagChoice

SESSION_FILENAME = ".mocap-studio-session.json"
SESSION_VERSION = 2
REVIEW_STATUSES = ("to review", "approved", "needs work")
DEFAULT_STATUS = REVIEW_STATUSES[0]


@dataclass
class GroupReview:
    status: str = DEFAULT_STATUS
    note: str = ""
    history: EditHistory = field(default_factory=EditHistory)  # the undone edits are not saved

    @property
    def edits(self) -> list[Edit]:
        return self.history.edits

    def is_empty(self) -> bool:
        return self.status == DEFAULT_STATUS and not self.note and not self.edits

    def to_json(self) -> dict:
        return {"status": self.status, "note": self.note, "edits": [e.to_json() for e in self.edits]}

    @classmethod
    def from_json(cls, data: dict, version: int = SESSION_VERSION) -> "GroupReview":
        status = data.get("status", DEFAULT_STATUS)
        if status not in REVIEW_STATUSES:
            raise ValueError(f"status {status!r} is not one of {', '.join(REVIEW_STATUSES)}")
        edits = _version1_edits(data) if version == 1 else [edit_from_json(e) for e in data.get("edits", [])]
        return cls(status=status, note=str(data.get("note", "")), history=EditHistory(edits))


def _version1_edits(data: dict) -> list[Edit]:
    flags = [FlagEdit(str(c), FlagChoice.FLAGGED) for c in sorted(data.get("manual_flags", []))]
    flags += [FlagEdit(str(c), FlagChoice.UNFLAGGED) for c in sorted(data.get("manual_unflags", []))]
    return flags + [LcacEdit.from_json(e) for e in data.get("edits", [])]  # v1 edits were LCAC only


@dataclass
class Session:
    dataset: str  # the dataset root as given when it was opened (absolute)
    parameters: AveragingParameters = field(default_factory=AveragingParameters)
    groups: dict[str, GroupReview] = field(default_factory=dict)
    ui: dict = field(default_factory=dict)  # selection: group, channel, frame, ...
    path: Path | None = None  # where it is saved; None until the first save

    def review(self, group_path: str) -> GroupReview:
        """The group's review record, created on first use."""
        if group_path not in self.groups:
            self.groups[group_path] = GroupReview()
        return self.groups[group_path]

    def to_json(self) -> dict:
        return {
            "format": "mocap-studio-session",
            "version": SESSION_VERSION,
            "dataset": self.dataset,
            "parameters": self.parameters.to_json(),
            "groups": {p: r.to_json() for p, r in sorted(self.groups.items()) if not r.is_empty()},
            "ui": dict(self.ui),
        }

    def save(self, path: str | Path | None = None) -> Path:
        """Write atomically to ``path`` (or the last place); the first save picks the default place."""
        if path is not None:
            self.path = Path(path)
        if self.path is None:
            self.path = default_session_path(self.dataset)
        text = json.dumps(self.to_json(), indent=2, ensure_ascii=False) + "\n"
        try:
            atomic_write_text(self.path, text)
        except OSError:
            fallback = config_session_path(self.dataset)
            if self.path == fallback:
                raise
            # the folder became read-only (or was never writable): keep the session in the config folder
            self.path = fallback
            atomic_write_text(self.path, text)
        return self.path


def parse_session(data: dict, path: str | Path) -> Session:
    """A session from its JSON; anything malformed is a MocapInputError naming the file."""
    if not isinstance(data, dict) or data.get("format") != "mocap-studio-session":
        raise MocapInputError("not a MoCap Studio session file", path)
    version = data.get("version")
    if not isinstance(version, int) or version > SESSION_VERSION or version < 1:
        raise MocapInputError(
            f"session format version {version!r} is not supported (this program reads up to {SESSION_VERSION})",
            path,
        )
    try:
        groups = {str(p): GroupReview.from_json(r, version) for p, r in data.get("groups", {}).items()}
        parameters = AveragingParameters.from_json(data.get("parameters", {}))
    except (KeyError, TypeError, ValueError) as exc:
        raise MocapInputError(f"invalid session content: {exc}", path) from None
    ui = data.get("ui", {})
    return Session(
        dataset=str(data.get("dataset", "")),
        parameters=parameters,
        groups=groups,
        ui=ui if isinstance(ui, dict) else {},
        path=Path(path),
    )


def load_session(path: str | Path) -> Session:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise MocapInputError(f"cannot read the session file: {exc.strerror or exc}", path) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MocapInputError(f"the session file is not valid JSON: {exc.msg}", path, exc.lineno) from None
    return parse_session(data, path)


def user_config_dir() -> Path:
    if sys.platform.startswith("win"):
        base = os.environ.get("APPDATA") or str(Path.home() / "AppData" / "Roaming")
    elif sys.platform == "darwin":
        base = str(Path.home() / "Library" / "Application Support")
    else:
        base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / "mocap-studio"


def config_session_path(dataset: str | Path) -> Path:
    """The session of a dataset whose own folder is read-only, in the user's config folder."""
    resolved = str(Path(dataset).resolve())
    digest = hashlib.sha1(resolved.encode("utf-8")).hexdigest()[:16]
    return user_config_dir() / "sessions" / f"{Path(resolved).name or 'dataset'}-{digest}.json"


def folder_is_writable(folder: Path) -> bool:
    """Writable, and not marked read-only: a folder without write permission bits (the shared
    recordings) is left alone even by a user who could write there anyway (root)."""
    try:
        mode = folder.stat().st_mode
    except OSError:
        return False
    if not mode & (stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH) or not os.access(folder, os.W_OK):
        return False
    probe = folder / f".mocap-studio-write-probe-{os.getpid()}"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError:
        return False
    return True


def default_session_path(dataset: str | Path) -> Path:
    root = Path(dataset)
    if folder_is_writable(root):
        return root / SESSION_FILENAME
    return config_session_path(root)


def find_session(dataset: str | Path) -> Path | None:
    """The existing session of a dataset: beside it first, then in the config folder."""
    for candidate in (Path(dataset) / SESSION_FILENAME, config_session_path(dataset)):
        if candidate.is_file():
            return candidate
    return None


def open_session(dataset: str | Path) -> tuple[Session, str | None]:
    """The dataset's saved session, or a new one; the second value explains a session that was
    found but could not be read (the new session will not overwrite it until the first edit)."""
    dataset = str(Path(dataset).resolve())
    found = find_session(dataset)
    if found is None:
        return Session(dataset=dataset), None
    try:
        session = load_session(found)
    except MocapInputError as exc:
        return Session(dataset=dataset, path=found.with_name(found.name + ".new")), exc.describe()
    session.dataset = dataset
    return session, None
