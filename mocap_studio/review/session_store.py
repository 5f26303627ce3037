"""Session safety: one session per dataset that survives crashes, two windows, odd files and
read-only or full disks. This docstring is the design (the README says the same for users).

- **One session file per dataset**, ``DATASET/.mocap-studio-session.json``, JSON with a format
  version; every save is atomic (a temporary beside it renamed over it), so a crash at any moment
  leaves the previous or the new version, complete.
- **Save counter.** Every copy holds how often the session was saved (``saves``, counted across
  every place it lived in), when, by whom (``writer``: host, process, a random part per opening)
  and which save it was made from (``based_on``). Whenever more than one copy is found, the one
  with the highest counter (then the latest time) wins.
- **Advisory lock** (``session_lock``): the first window on a dataset holds it; a second window
  opens the session **read-only**, says so in its window and log, and refuses edits (nothing
  typed there is silently dropped). A dead process's lock never blocks (the kernel drops it).
- **Two writers anyway** (a lock that does not work on a network folder): a save first reads
  the copy it is about to replace; if someone else saved it since, the two are merged three-way
  (``session_merge``; the base is the save the other copy was made from when this window knows
  it, else nothing is dropped from either side), the window takes the other's changes and says so.
- **Unreadable file**: it is kept aside under a dated name (``….unreadable-DATE``), the session
  starts from the last good version (``….json.1`` … ``.5``: the copy before each save that changed
  a decision), and the window says so. A file with bad parts opens without them, each named, and
  its original is kept aside (``….set-aside-DATE``).
- **Fallback place**: when the dataset folder is read-only (at opening) or a save there fails (a
  full disk, a folder turned read-only), the session is saved in the user's config folder; the
  next opening compares the copies by their counters, so the newer one wins wherever it is. The
  older place gets a ``….stale`` note saying where the newest is, when it can be written; the log
  says it in any case. Where a save went is said only once it worked: when neither place takes
  it, the window says so (the edits are then only in the window, and closing it asks where to
  save them: ``unsaved``).
- **A renamed or moved read-only dataset**: a session stores its dataset's fingerprint (the
  recordings' names and content hashes, ``session_places.dataset_fingerprint``); when no session
  is found for a folder, a config-folder session with the same fingerprint is adopted, and the
  window says from where. Names and sizes alone never decide: another dataset with the same file
  names and sizes but other bytes keeps its own (empty) session.
"""

from __future__ import annotations

import os
import secrets
import socket
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

from ..core.atomic import atomic_write_text
from ..core.errors import MocapInputError, printable
from ..core.regular_files import read_regular
from . import session_places as places
from .session import Session
from .session_lock import LockRefused, SessionLock
from .session_merge import EMPTY_GROUP, changed_groups, merge_decisions
from .session_reader import ReadSession, parameters_from_json, read_session_file, review_from_json

_HISTORY = 64  # decisions of the latest versions this window read or wrote, by stamp (merge bases)


@dataclass
class Notice:
    level: str  # "info", "warning" or "error"
    message: str


@dataclass
class _Copy:
    place: Path  # the session file it belongs to (where it is saved again)
    source: Path  # the file it was read from: the place, a backup of it, or another dataset's
    read: ReadSession

    @property
    def session(self) -> Session:
        return self.read.session

    def order(self) -> tuple:
        saved_at = self.session.saved_at
        if not saved_at:  # written before save counters: its file's time
            try:
                saved_at = os.stat(self.source).st_mtime
            except OSError:
                saved_at = 0.0
        return self.session.saves, saved_at


@dataclass
class Changes:
    """What a save took from another copy: the window updates these groups (and the parameters)."""

    groups: list[str] = field(default_factory=list)
    parameters: bool = False


class SessionStore:
    def __init__(self, dataset: str | Path, fingerprint: str = ""):
        self.root = Path(dataset)
        self.primary = places.dataset_session_path(self.root)
        self.fallback = places.config_session_path(self.root)
        self.fingerprint = fingerprint
        self.writer = f"{socket.gethostname()}-{os.getpid()}-{secrets.token_hex(4)}"
        self.read_only: str | None = None  # why this window may not save
        self.lock: SessionLock | LockRefused | None = None
        self._notices: list[Notice] = []
        self._said: set[str] = set()
        self._on_disk: dict[Path, str | None] = {}  # the stamp of the copy each place held when last seen
        self._history: OrderedDict[str, dict] = OrderedDict()
        self._highest = 0
        self._primary_writable = False
        self._changes = Changes()
        self._told: Path | None = None  # the place the other one was last told is the newest
        self._saved_decisions: dict = {}  # those of the copy last read or written
        self._unsaved_said = False  # a failed save was said, and no save worked since

    @property
    def places(self) -> tuple[Path, Path]:
        return self.primary, self.fallback

    def take_notices(self) -> list[Notice]:
        notices, self._notices = self._notices, []
        return notices

    def take_changes(self) -> Changes:
        changes, self._changes = self._changes, Changes()
        return changes

    def _say(self, level: str, message: str, once: bool = False) -> None:
        if once and message in self._said:
            return
        self._said.add(message)
        self._notices.append(Notice(level, message))

    # ---------------------------------------------------------------- opening
    def open(self) -> Session:
        self._primary_writable = places.folder_is_writable(self.root)
        self._take_lock()
        legacy = [p.with_name(p.name + places.LEGACY_SUFFIX) for p in self.places]
        copies = []
        for place, belongs_to in zip((*self.places, *legacy), (*self.places, *self.places)):
            copy = self._read_place(place, belongs_to)
            if copy is not None:
                copies.append(copy)
        if not copies:
            adopted = self._adopt()
            copies = [adopted] if adopted is not None else []
        if not copies:
            session = Session(dataset=str(self.root), path=None)
            session.writer = self.writer
            self._saved_decisions = session.decisions()
            return session
        newest = max(copies, key=_Copy.order)
        self._report_copies(newest, copies)
        session = newest.session
        self._remember(session)
        self._saved_decisions = session.decisions()
        self._highest = max(c.session.saves for c in copies)
        session.dataset, session.path = str(self.root), newest.place
        return session

    def _take_lock(self) -> None:
        self.lock = SessionLock.acquire(places.lock_path(self.root, self._primary_writable))
        if isinstance(self.lock, LockRefused):
            if self.lock.holder is not None:
                self.read_only = (
                    f"read-only: {self.lock.describe()}; this window shows the session but saves "
                    "nothing: close the other window to edit here"
                )
                self._say("warning", self.read_only)
            else:
                self._say(
                    "warning",
                    f"{self.lock.describe()}: a second window on this dataset would not be noticed "
                    "(saves still merge instead of overwriting)",
                )

    def _read_place(self, place: Path, belongs_to: Path) -> _Copy | None:
        if not (place.exists() or place.is_symlink()):
            return None
        try:
            read = read_session_file(place)
        except MocapInputError as exc:
            if place != belongs_to:  # an older version's file beside it: only ever a candidate
                self._say("info", f"{exc.describe()} (a file of an older version, left as it is)")
                return None
            self._on_disk[belongs_to] = None
            return self._recover(place, belongs_to, exc)
        self._on_disk.setdefault(belongs_to, read.session.stamp)
        if read.set_aside:
            self._report_set_aside(place, read)
        return _Copy(belongs_to, place, read)

    def _recover(self, place: Path, belongs_to: Path, exc: MocapInputError) -> _Copy | None:
        """An unreadable file: kept aside (not by a read-only window), then the last good version."""
        kept = None if self.read_only else places.keep_aside(place, "unreadable", move=True)
        where = f"kept aside as {printable(kept.name)}" if kept else "left where it is"
        for backup in places.backup_paths(place):
            try:
                read = read_session_file(backup)
            except MocapInputError:
                continue
            saved = _when(read.session)
            self._say(
                "error",
                f"{exc.describe()} ({where}); the session starts from the last good copy, "
                f"{printable(backup)} (save {read.session.saves}{saved})",
            )
            return _Copy(belongs_to, backup, read)
        self._say("error", f"{exc.describe()} ({where}); no earlier good copy was found: a new session starts")
        return None

    def _report_set_aside(self, place: Path, read: ReadSession) -> None:
        original = place.read_bytes() if place.is_file() else b""
        kept = places.already_kept(place, "set-aside", original)
        if kept is None and not self.read_only:
            kept = places.keep_aside(place, "set-aside", move=False)
        where = f"; the file as it was is kept as {printable(kept.name)}" if kept else ""
        parts = "; ".join(read.set_aside)
        self._say(
            "warning",
            f"{printable(place)}: {len(read.set_aside)} part(s) could not be read and are set aside ({parts}){where}",
        )

    def _report_copies(self, newest: _Copy, copies: list[_Copy]) -> None:
        self._say(
            "info",
            f"restored the review session from {printable(newest.source)} "
            f"(save {newest.session.saves}{_when(newest.session)})",
        )
        for copy in copies:
            if copy.place != newest.place and copy.source == copy.place:
                self._say(
                    "info",
                    f"an older copy of the session, {printable(copy.source)} (save {copy.session.saves}), "
                    "is left as it is",
                )

    def _adopt(self) -> _Copy | None:
        """A config-folder session made for the same recordings (a renamed or moved dataset)."""
        if not self.fingerprint or not places.config_sessions_dir().is_dir():
            return None
        found = []
        for file in places.config_sessions_dir().glob("*.json"):
            try:
                read = read_session_file(file)
            except MocapInputError:
                continue
            if read.session.fingerprint == self.fingerprint and file != self.fallback:
                found.append(_Copy(self.fallback, file, read))
        if not found:
            return None
        best = max(found, key=_Copy.order)
        self._say(
            "warning",
            f"no session was found for {printable(self.root)}, but {printable(best.source)}, the session "
            f"of {printable(best.session.dataset)}, was made for the same recordings (a renamed or "
            "moved dataset): it is used and saved for this folder from now on; the old file is "
            "left as it was",
        )
        return best

    # ---------------------------------------------------------------- saving
    def save(self, session: Session) -> Path:
        """Save where the session belongs (module docstring); OSError when no place takes it."""
        if self.read_only:
            raise MocapInputError(self.read_only)
        if session.path is not None and session.path not in self.places:
            return self._save_at(session.path, session)  # pinned to a file of its own (tests, the smoke run)
        failed = []  # (where, why) of each place that refused it
        for place in (self.primary, self.fallback) if self._primary_writable else (self.fallback,):
            try:
                saved = self._save_at(place, session)
            except OSError as exc:
                failed.append((place, _reason(exc)))
                continue
            self._said_saved(saved, failed)
            return saved
        where = " nor ".join(f"in {printable(place)} ({why})" for place, why in failed)
        self._unsaved_said = True
        self._say(
            "error",
            f"the session could not be saved {where}: the edits since the last save are only in this "
            "window (closing it asks where to save them)",
            once=True,
        )
        raise OSError("; ".join(dict.fromkeys(why for _, why in failed)))

    def _said_saved(self, place: Path, failed: list[tuple[Path, str]]) -> None:
        """Where a save went, said only once it worked (and again after a save that failed)."""
        if failed:
            self._say(
                "warning",
                f"cannot save beside the dataset ({failed[0][1]}): the session is saved in "
                f"{printable(place)} until a save there works again",
                once=True,
            )
        if self._unsaved_said:
            self._unsaved_said = False
            self._said.clear()  # a later failure is said again
            self._say("warning", f"the session is saved again, in {printable(place)}")

    def unsaved(self, session: Session) -> bool:
        """Whether the session holds decisions that no file has (the last save failed since they were made)."""
        return session.decisions() != self._saved_decisions

    def _save_at(self, place: Path, session: Session) -> Path:
        disk, raw = self._read_for_save(place)
        foreign = disk is not None and disk.stamp != self._on_disk.get(place)  # someone else saved it since
        if foreign:
            self._merge(session, disk)
        based_on = disk.stamp if foreign else session.stamp
        session.saves = max(session.saves, disk.saves if disk else 0, self._highest) + 1
        session.saved_at, session.writer, session.fingerprint = time.time(), self.writer, self.fingerprint
        session.based_on = based_on
        if disk is not None and raw is not None and disk.decisions() != session.decisions():
            problem = places.keep_backup(place, raw)
            if problem:
                self._say("warning", f"could not keep a backup of {printable(place)}: {problem}", once=True)
        atomic_write_text(place, session.to_text())
        self._on_disk[place] = session.stamp
        self._saved_decisions = session.decisions()
        self._highest = session.saves
        session.path = place
        self._remember(session)
        self._tell_other_places(place, session)
        return place

    def _read_for_save(self, place: Path) -> tuple[Session | None, bytes | None]:
        """The copy a save would replace; an unreadable one is kept aside first (OSError if it cannot be)."""
        try:
            raw = read_regular(place)
        except FileNotFoundError:
            return None, None
        except OSError:
            raw = None
        try:
            return read_session_file(place).session, raw
        except MocapInputError as exc:
            kept = places.keep_aside(place, "unreadable", move=True) or places.keep_aside(
                place, "unreadable", move=False
            )
            if kept is None:
                raise OSError(f"{exc.describe()}, and it cannot be kept aside: not overwritten") from None
            self._say(
                "error", f"{exc.describe()}: kept aside as {printable(kept.name)}; this window's session replaces it"
            )
            return None, None

    def _merge(self, session: Session, disk: Session) -> None:
        # the save the other copy was made from, when this window knows it; else a base that
        # keeps everything of both sides (this window's parameters, every group of either)
        base = self._history.get(disk.based_on, {"parameters": disk.decisions()["parameters"], "groups": {}})
        before = session.decisions()
        merged, said = merge_decisions(base, before, disk.decisions())
        for name in changed_groups(before, merged):
            data = merged["groups"].get(name, EMPTY_GROUP)
            session.groups[name] = review_from_json(data)
        if merged["parameters"] != before["parameters"]:
            session.parameters = parameters_from_json(merged["parameters"])
            self._changes.parameters = True
        self._changes.groups += [g for g in changed_groups(before, merged) if g not in self._changes.groups]
        self._remember(disk)
        if said:
            who = f"another window ({disk.writer}, save {disk.saves}{_when(disk)})"
            self._say("warning", f"{who} saved this session too: merged, taking {'; '.join(said)}")

    def _remember(self, session: Session) -> None:
        self._history[session.stamp] = session.decisions()
        while len(self._history) > _HISTORY:
            self._history.popitem(last=False)

    def _tell_other_places(self, place: Path, session: Session) -> None:
        """The other place's older copy gets a note saying where the newest is (once per change)."""
        if self._told == place:
            return
        self._told = place
        places.untell_stale(place)
        for other in self.places:
            if other != place and other.exists():
                told = places.tell_stale(other, place, session.saves)
                where = "a note beside it says so" if told else "its folder takes no note: this log says it"
                self._say(
                    "info",
                    f"the session is now saved in {printable(place)}; the older copy {printable(other)} "
                    f"is left as it is ({where})",
                )

    def close(self) -> None:
        if self.lock is not None:
            self.lock.release()


def _reason(exc: OSError) -> str:
    return printable(exc.strerror or str(exc))


def _when(session: Session) -> str:
    if not session.saved_at:
        return ""
    return ", " + time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(session.saved_at))
