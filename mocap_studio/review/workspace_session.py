"""The workspace's side of the session: open it safely, autosave it, say what happened.

The rules (where the file lives, the lock, broken and stale copies, merging) are
``session_store``'s; this part of the :class:`~mocap_studio.review.workspace.Workspace` turns
what the store did into log lines and events, keeps a read-only window from taking edits it
could not save, and brings the other window's changes into the results a merge touched.
"""

from __future__ import annotations

from pathlib import Path

from ..core.dataset import Dataset
from ..core.errors import MocapInputError, printable
from .log import LogLevel
from .session import Session
from .session_places import dataset_fingerprint
from .session_store import Notice, SessionStore


class WorkspaceSession:
    """Mixin of Workspace: needs ``events``, ``log``, ``session``, ``dataset``, ``autosave``."""

    _store: SessionStore | None = None
    session: Session | None
    session_notices: list[Notice]

    @property
    def read_only(self) -> str | None:
        """Why this window may not change the session (another window has it), or None."""
        return self._store.read_only if self._store is not None else None

    def _open_session(self, dataset: Dataset) -> Session:
        self.close_session()
        self._store = SessionStore(Path(dataset.root).resolve(), dataset_fingerprint(dataset))
        self.session_notices = []
        return self._store.open()

    def _report_session(self) -> None:
        """The store's notices go to the log; warnings and errors also to the window."""
        for notice in self._store.take_notices():
            level = LogLevel(notice.level)
            self.log(notice.message, level)
            if level is not LogLevel.INFO:
                self.session_notices.append(notice)
                self.events.session_notice.emit(level, notice.message)

    def _require_writable(self) -> Session:
        session = self._require_session()
        if self.read_only:
            raise MocapInputError(self.read_only)
        return session

    @property
    def unsaved_changes(self) -> bool:
        """Decisions of this window that no session file holds (its saves failed since)."""
        return self._store is not None and self.session is not None and self._store.unsaved(self.session)

    def _save(self) -> None:
        """The autosave after every change: a failure is said in the log and the window (the
        store's notice), never raised into the command that changed something."""
        if self.autosave and self.session is not None and not self.read_only:
            try:
                self.save_session()
            except MocapInputError:
                pass

    def save_session(self, path: str | Path | None = None) -> Path:
        """Save now: to the dataset's own place, or (``path``) a copy elsewhere, after which the
        autosave goes on in the dataset's place (so reopening the dataset finds every edit)."""
        session = self._require_session()
        if path is not None:
            return self._save_copy(session, Path(path))
        try:
            saved = self._store.save(session)
        except OSError as exc:
            message = f"could not save the session: {printable(exc.strerror or str(exc))}"
            self.log(
                f"{message}; the edits stay in this window and are saved with the next save that works", LogLevel.ERROR
            )
            raise MocapInputError(message, getattr(exc, "filename", None) or session.path) from None
        finally:
            self._report_session()
            self._take_merged_changes()
        self.events.session_saved.emit(saved)
        return saved

    def _save_copy(self, session: Session, path: Path) -> Path:
        try:
            saved = session.save(path)
        except OSError as exc:
            raise MocapInputError(f"could not save the session: {exc.strerror or exc}", path) from None
        self.log(f"saved a copy of the session as {printable(saved)}")
        return saved

    def _take_merged_changes(self) -> None:
        changes = self._store.take_changes()
        for group_path in changes.groups:
            result = self.result(group_path)
            if result is not None:
                self._replay(group_path, result)
            self.events.review_changed.emit(group_path)
            self.events.group_changed.emit(group_path)
        if changes.parameters:
            self.events.parameters_changed.emit(self.session.parameters)
            for group_path in self.group_paths():
                self.events.group_changed.emit(group_path)

    def take_over(self) -> bool:
        """In a read-only window, once the other window closed: open the session for editing
        (read again from disk, so the other window's last edits are there). True on success."""
        if self.dataset is None or not self.read_only:
            return not self.read_only
        store = SessionStore(self._store.root, self._store.fingerprint)
        session = store.open()
        if store.read_only:
            store.close()
            self.log(store.read_only, LogLevel.WARNING)
            return False
        self._store.close()
        session.ui = self.session.ui  # the window's view keeps its selection (and writes into this dict)
        self._store, self.session = store, session
        self.session_notices = []
        self._report_session()
        for group_path in self.group_paths():
            result = self.result(group_path)
            if result is not None:
                self._replay(group_path, result)
            self.events.review_changed.emit(group_path)
            self.events.group_changed.emit(group_path)
        self.events.parameters_changed.emit(session.parameters)
        self.events.read_only_changed.emit(None)
        return True

    def close_session(self) -> None:
        """Let go of the dataset's session (the lock): on closing the window or opening another."""
        if self._store is not None:
            self._store.close()
            self._store = None
