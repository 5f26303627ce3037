"""Where a dataset's session can live, and the files kept next to it (see ``session_store``).

- beside the dataset: ``DATASET/.mocap-studio-session.json``, the place of choice;
- the fallback in the user's config folder (``~/.config/mocap-studio/sessions/NAME-DIGEST.json``,
  the digest of the dataset's path) when the dataset folder is read-only or a save there fails;
- ``….json.1`` … ``….json.5``: the last good versions, newest first;
- ``….json.unreadable-DATE`` and ``….json.set-aside-DATE``: a file that could not be read, or the
  original of one whose bad parts were set aside, kept as it was;
- ``….json.stale``: a note in a place whose copy is older than the newest, saying where that is;
- ``….lock``: the advisory lock of the windows on the dataset (``session_lock``).
"""

from __future__ import annotations

import hashlib
import os
import stat
import sys
import time
from pathlib import Path

from ..core.atomic import atomic_write_bytes, atomic_write_text
from ..core.content_hash import file_sha256, recording_sha256
from ..core.dataset import Dataset
from ..core.errors import printable
from ..core.regular_files import read_regular
from .session import SESSION_FILENAME

BACKUPS = 5  # good versions kept of each copy
LOCK_FILENAME = ".mocap-studio-session.lock"
LEGACY_SUFFIX = ".new"  # where releases before the save counters saved after finding an unreadable session


def user_config_dir() -> Path:
    if sys.platform.startswith("win"):
        base = os.environ.get("APPDATA") or str(Path.home() / "AppData" / "Roaming")
    elif sys.platform == "darwin":
        base = str(Path.home() / "Library" / "Application Support")
    else:
        base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / "mocap-studio"


def config_sessions_dir() -> Path:
    return user_config_dir() / "sessions"


def config_session_path(dataset: str | Path) -> Path:
    """The session of a dataset whose own folder is read-only, in the user's config folder."""
    resolved = Path(dataset).resolve()
    digest = hashlib.sha1(os.fsencode(resolved)).hexdigest()[:16]  # the name's bytes, whatever they are
    name = printable(resolved.name) or "dataset"
    return config_sessions_dir() / f"{name}-{digest}.json"


def dataset_session_path(dataset: str | Path) -> Path:
    return Path(dataset) / SESSION_FILENAME


def lock_path(dataset: str | Path, beside_dataset: bool) -> Path:
    if beside_dataset:
        return Path(dataset) / LOCK_FILENAME
    return config_session_path(dataset).with_suffix(".lock")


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


def backup_paths(place: Path) -> list[Path]:
    return [place.with_name(f"{place.name}.{i}") for i in range(1, BACKUPS + 1)]


def keep_backup(place: Path, data: bytes) -> str | None:
    """Shift the backups of ``place`` by one and keep ``data`` as the newest; None, or why not."""
    paths = backup_paths(place)
    try:
        for older, newer in zip(reversed(paths[1:]), reversed(paths[:-1])):
            if newer.exists():
                os.replace(newer, older)
        atomic_write_bytes(paths[0], data)
    except OSError as exc:
        return exc.strerror or str(exc)
    return None


def keep_aside(place: Path, why: str, *, move: bool) -> Path | None:
    """Keep the file at ``place`` under a dated name (``….unreadable-20250314-101502``), moved or
    copied; the new path, or None when the folder does not allow it."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    target = place.with_name(f"{place.name}.{why}-{stamp}")
    number = 2
    while target.exists() or target.is_symlink():
        target = place.with_name(f"{place.name}.{why}-{stamp}-{number}")
        number += 1
    try:
        if move:
            os.rename(place, target)
        else:
            atomic_write_bytes(target, read_regular(place))
    except OSError:
        return None
    return target


def already_kept(place: Path, why: str, data: bytes) -> Path | None:
    """A copy of these bytes kept aside before (so a file is not copied again at every opening)."""
    for kept in sorted(place.parent.glob(f"{place.name}.{why}-*")):
        try:
            if kept.stat().st_size == len(data) and read_regular(kept) == data:
                return kept
        except OSError:
            continue
    return None


def stale_note_path(place: Path) -> Path:
    return place.with_name(place.name + ".stale")


def tell_stale(place: Path, newest: Path, saves: int) -> bool:
    """Leave a note beside an older copy saying where the newest is; False when it cannot."""
    text = (
        f"This copy of the MoCap Studio review session is older than {printable(newest)} (save {saves}).\n"
        "MoCap Studio opens the copy with the highest save counter; this note is for you.\n"
    )
    try:
        atomic_write_text(stale_note_path(place), text)
    except OSError:
        return False
    return True


def untell_stale(place: Path) -> None:
    try:
        stale_note_path(place).unlink()
    except OSError:
        pass


def dataset_fingerprint(dataset: Dataset) -> str:
    """The recordings' dataset-relative names and contents (``core/content_hash``, the hashes the
    result cache keys by): the same after the folder is renamed, moved or copied, different once a
    recording is added, removed or changed in any byte."""
    lines = []
    for group in dataset.groups:
        read = {r.source: r for r in group.recordings}
        for file in group.files:
            try:
                digest = recording_sha256(read[file]) if file in read else file_sha256(file)
            except OSError:
                digest = "unreadable"
            lines.append(f"{group.relative(file)}\t{digest}")
    if not lines:
        return ""
    return hashlib.sha256("\n".join(sorted(lines)).encode("utf-8", "surrogateescape")).hexdigest()
