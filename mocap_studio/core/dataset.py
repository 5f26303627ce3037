"""A dataset is a folder tree; every folder that holds recordings is a technique group (docs/method.md §1).

Folders whose name starts with "." are not scanned. A symlinked folder is followed, once: every
folder is scanned at most once (by device and inode), real folders before links, so a link that
leads back to a folder already scanned (a cycle, or a second way to the same folder) is listed in
``Dataset.skipped`` with the folder it leads to, and so is a folder that cannot be listed. A
``.bvh`` link whose target is missing is an error of its group, like an unreadable file. A
folder below the root holding ``OUTPUT_MARKER`` is templates written by ``mocap-studio average``
(``average .`` inside a dataset puts them there): it is listed in ``skipped``, never averaged again.
A file whose name ends in ``TAKE_SUFFIX`` (``.take.bvh``) is a continuous take of many repetitions,
waiting to be cut (``core/takes``): it is no recording of its folder's group, so a folder of takes
of several techniques is no group of mixed techniques. The takes found are listed in
``Dataset.takes`` (the review opens each as a group of its own, cut in memory).

Names: ``TechniqueGroup.path``, ``TechniqueGroup.relative()`` and every ``FileError.file`` are
relative to the dataset root, "/"-separated and always valid Unicode: bytes of a name that are not
UTF-8 are written ``\\xNN`` (see ``errors.printable``), so reports, JSON and messages can hold
them. The files themselves are reached through the ``Path`` objects (``directory``, ``files``,
``Recording.source``), which keep the original bytes.
"""

from __future__ import annotations

import hashlib
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from .bvh import read_bvh
from .errors import MocapInputError, printable
from .majority import frame_time_outlier_line, skeleton_clusters, skeleton_outlier_line
from .recording import Recording

RECORDING_SUFFIXES = (".bvh",)
TAKE_SUFFIX = ".take.bvh"  # a continuous take to cut, not a repetition of a group
OUTPUT_MARKER = ".mocap-studio-output"  # in a folder of templates written by `mocap-studio average`


def natural_key(text: str):
    """sample2 before sample10."""
    return [int(part) if part.isdigit() else part.lower() for part in re.split(r"(\d+)", text)]


@dataclass(frozen=True)
class FileError:
    file: str  # relative to the dataset root, "/"-separated
    message: str
    line: int | None = None

    def describe(self) -> str:
        where = self.file if self.line is None else f"{self.file}:{self.line}"
        return f"{where}: {self.message}"

    def to_json(self) -> dict:
        return {"file": self.file, "line": self.line, "message": self.message}


@dataclass
class TechniqueGroup:
    root: Path
    directory: Path
    files: list[Path]
    recordings: list[Recording] = field(default_factory=list)
    errors: list[FileError] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    @property
    def path(self) -> str:
        """Relative to the dataset root, "/"-separated ("." when the root itself is the group)."""
        return _relative(self.directory, self.root)

    @property
    def name(self) -> str:
        return printable(self.directory.name)

    def relative(self, file: Path) -> str:
        return _relative(file, self.root)


def _relative(path: Path, root: Path) -> str:
    return printable(path.relative_to(root).as_posix()) or "."


@dataclass
class Dataset:
    root: Path
    groups: list[TechniqueGroup]
    skipped: list[FileError] = field(default_factory=list)  # folders not scanned, with the reason
    takes: list[Path] = field(default_factory=list)  # the continuous takes (``TAKE_SUFFIX``) found, in order

    def group(self, path: str) -> TechniqueGroup:
        for group in self.groups:
            if group.path == path:
                return group
        raise KeyError(f"no technique group {path!r} in {self.root}")


def find_group_directories(root: Path) -> list[Path]:
    return _scan_folders(Path(root))[0]


def _scan_folders(root: Path) -> tuple[list[Path], list[FileError], list[Path]]:
    """The folders holding recordings, the folders not scanned with why, and the takes found
    (module docstring)."""
    groups: list[Path] = []
    skipped: list[FileError] = []
    takes: list[Path] = []
    seen: dict[tuple[int, int], Path] = {}
    links: list[Path] = []  # symlinked folders, followed once every real folder is scanned
    queue = [root]
    _first_visit(root, seen, skipped, root)
    while queue or links:
        if not queue:
            link = links.pop(0)
            if _first_visit(link, seen, skipped, root):
                queue.append(link)
            continue
        folder = queue.pop()
        try:
            entries = list(os.scandir(folder))
        except OSError as exc:
            skipped.append(FileError(_relative(folder, root), f"cannot list the folder: {exc.strerror or exc}"))
            continue
        if folder != root and any(entry.name == OUTPUT_MARKER for entry in entries):
            skipped.append(FileError(_relative(folder, root), "templates written by mocap-studio average: not scanned"))
            continue
        if _sort_entries(entries, queue, links, seen, skipped, root, takes):
            groups.append(folder)
    groups.sort(key=lambda folder: natural_key(folder.relative_to(root).as_posix()))
    takes.sort(key=lambda file: natural_key(file.relative_to(root).as_posix()))
    return groups, sorted(skipped, key=lambda error: natural_key(error.file)), takes


def _sort_entries(entries, queue: list[Path], links: list[Path], seen, skipped, root: Path, takes) -> bool:
    """Queue a folder's subfolders (symlinked ones for later) and list its takes; True if it
    holds recordings."""
    holds_recordings = False
    for entry in entries:
        if _is_folder(entry):
            if entry.name.startswith("."):
                continue
            if entry.is_symlink():
                links.append(Path(entry.path))
            elif _first_visit(Path(entry.path), seen, skipped, root):
                queue.append(Path(entry.path))
        elif is_recording_name(entry.name):
            holds_recordings = True
        elif is_take_name(entry.name):
            takes.append(Path(entry.path))
    return holds_recordings


def _is_folder(entry: os.DirEntry) -> bool:
    try:
        return entry.is_dir()  # follows a link
    except OSError:
        return False


def _first_visit(folder: Path, seen: dict, skipped: list[FileError], root: Path) -> bool:
    """True the first time a folder is reached; otherwise lists it in skipped with the first path."""
    try:
        info = os.stat(folder)
    except OSError as exc:
        skipped.append(FileError(_relative(folder, root), f"cannot open the folder: {exc.strerror or exc}"))
        return False
    key = (info.st_dev, info.st_ino)
    if key in seen:
        first = _relative(seen[key], root)
        message = f"leads to the folder {first!r}, already scanned: not scanned again"
        skipped.append(FileError(_relative(folder, root), message))
        return False
    seen[key] = folder
    return True


def is_take_name(name: str) -> bool:
    return name.lower().endswith(TAKE_SUFFIX)


def is_recording_name(name: str) -> bool:
    """A repetition of a group by its name: a .bvh file that is not a take."""
    return name.lower().endswith(RECORDING_SUFFIXES) and not is_take_name(name)


def recording_files(directory: Path) -> list[Path]:
    """Every .bvh entry that is not a folder or a take: files, and links whether or not their
    target exists."""
    files = []
    try:
        entries = list(os.scandir(directory))
    except OSError as exc:
        raise MocapInputError(f"cannot list the folder: {exc.strerror or exc}", directory) from None
    for entry in entries:
        if is_recording_name(entry.name) and not _is_folder(entry):
            files.append(Path(entry.path))
    return sorted(files, key=lambda p: natural_key(p.name))


def _broken_link(file: Path) -> str | None:
    if file.is_symlink() and not file.exists():
        return f"broken link: its target {printable(os.readlink(file))} does not exist"
    return None


def load_group(directory: str | Path, root: str | Path | None = None) -> TechniqueGroup:
    """Read every recording of one folder; unreadable files and those of another skeleton than the
    majority's (``majority``) become errors, not stops."""
    directory = Path(directory)
    root = Path(root) if root is not None else directory
    group = TechniqueGroup(root=root, directory=directory, files=recording_files(directory))
    read: list[Recording] = []
    for file in group.files:
        rel = group.relative(file)
        broken = _broken_link(file)
        if broken is not None:
            group.errors.append(FileError(rel, broken))
            continue
        try:
            read.append(read_bvh(file))
        except MocapInputError as exc:
            group.errors.append(FileError(rel, exc.message, exc.line))
    group.recordings = _of_the_majority_skeleton(group, read)
    _say_duplicates(group)
    line = frame_time_outlier_line(group.recordings, [group.relative(r.source) for r in group.recordings])
    if line is not None:
        group.warnings.append(line)
    group.errors.sort(key=lambda error: natural_key(error.file))
    return group


def _of_the_majority_skeleton(group: TechniqueGroup, read: list[Recording]) -> list[Recording]:
    if not read:
        return []
    majority, *others = skeleton_clusters(read)
    reference = read[majority[0]]
    outliers = sorted(i for cluster in others for i in cluster)
    for i in outliers:
        difference = reference.skeleton.first_difference(read[i].skeleton)
        message = (
            f"another skeleton than the group's majority ({len(majority)} of {len(read)} recordings, "
            f"as {group.relative(reference.source)}): {difference}"
        )
        group.errors.append(FileError(group.relative(read[i].source), message))
    if outliers:
        group.warnings.append(skeleton_outlier_line([group.relative(read[i].source) for i in outliers], len(read)))
    return [read[i] for i in sorted(majority)]


def _say_duplicates(group: TechniqueGroup) -> None:
    digests: dict[str, str] = {}
    for recording in group.recordings:
        rel = group.relative(recording.source)
        digest = hashlib.sha1(recording.motion.tobytes()).hexdigest()
        if digest in digests:
            group.warnings.append(f"{rel} has the same motion data as {digests[digest]} (duplicate recording)")
        else:
            digests[digest] = rel


def scan_dataset(root: str | Path) -> Dataset:
    root = Path(root)
    if not root.is_dir():
        raise MocapInputError("not a folder", root)
    directories, skipped, takes = _scan_folders(root)
    return Dataset(root=root, groups=[load_group(d, root) for d in directories], skipped=skipped, takes=takes)


def recording_summary(recording: Recording, name: str) -> dict:
    return {
        "file": name,
        "frames": recording.frames,
        "frame_time": recording.frame_time,
        "warnings": list(recording.warnings),
    }


def group_summary(group: TechniqueGroup) -> dict:
    return {
        "path": group.path,
        "recordings": [recording_summary(r, group.relative(r.source)) for r in group.recordings],
        "warnings": list(group.warnings),
        "errors": [e.to_json() for e in group.errors],
    }


def dataset_summary(dataset: Dataset) -> dict:
    return {
        "root": printable(dataset.root),
        "groups": [group_summary(g) for g in dataset.groups],
        "skipped": [s.to_json() for s in dataset.skipped],
    }


def file_summary(recording: Recording, name: str) -> dict:
    return {
        "file": printable(name),
        "frames": recording.frames,
        "frame_time": recording.frame_time,
        "joints": recording.skeleton.joint_names,
        "channels": recording.channel_names,
        "warnings": list(recording.warnings),
    }
