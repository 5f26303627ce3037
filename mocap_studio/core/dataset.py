"""A dataset is a folder tree; every folder that holds recordings is a technique group (SPEC §1)."""

from __future__ import annotations

import hashlib
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from .bvh import read_bvh
from .errors import MocapInputError
from .recording import Recording

RECORDING_SUFFIXES = (".bvh",)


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
        rel = self.directory.relative_to(self.root).as_posix()
        return rel or "."

    @property
    def name(self) -> str:
        return self.directory.name

    def relative(self, file: Path) -> str:
        return file.relative_to(self.root).as_posix()


@dataclass
class Dataset:
    root: Path
    groups: list[TechniqueGroup]

    def group(self, path: str) -> TechniqueGroup:
        for group in self.groups:
            if group.path == path:
                return group
        raise KeyError(f"no technique group {path!r} in {self.root}")


def find_group_directories(root: Path) -> list[Path]:
    found = []
    for directory, subdirs, files in os.walk(root):
        subdirs[:] = sorted((d for d in subdirs if not d.startswith(".")), key=natural_key)
        if any(f.lower().endswith(RECORDING_SUFFIXES) for f in files):
            found.append(Path(directory))
    return sorted(found, key=lambda p: natural_key(p.relative_to(root).as_posix()))


def load_group(directory: str | Path, root: str | Path | None = None) -> TechniqueGroup:
    """Read every recording of one folder; unreadable or mismatched files become errors, not stops."""
    directory = Path(directory)
    root = Path(root) if root is not None else directory
    files = sorted(
        (p for p in directory.iterdir() if p.is_file() and p.suffix.lower() in RECORDING_SUFFIXES),
        key=lambda p: natural_key(p.name),
    )
    group = TechniqueGroup(root=root, directory=directory, files=files)
    digests: dict[str, str] = {}
    for file in files:
        rel = group.relative(file)
        try:
            recording = read_bvh(file)
        except MocapInputError as exc:
            group.errors.append(FileError(rel, exc.message, exc.line))
            continue
        if group.recordings:
            difference = group.recordings[0].skeleton.first_difference(recording.skeleton)
            if difference is not None:
                reference = group.relative(group.recordings[0].source)
                group.errors.append(FileError(rel, f"does not match {reference}: {difference}"))
                continue
        digest = hashlib.sha1(recording.motion.tobytes()).hexdigest()
        if digest in digests:
            group.warnings.append(f"{rel} has the same motion data as {digests[digest]} (duplicate recording)")
        else:
            digests[digest] = rel
        group.recordings.append(recording)
    return group


def scan_dataset(root: str | Path) -> Dataset:
    root = Path(root)
    if not root.is_dir():
        raise MocapInputError("not a folder", root)
    return Dataset(root=root, groups=[load_group(d, root) for d in find_group_directories(root)])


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
    return {"root": str(dataset.root), "groups": [group_summary(g) for g in dataset.groups]}


def file_summary(recording: Recording, name: str) -> dict:
    return {
        "file": name,
        "frames": recording.frames,
        "frame_time": recording.frame_time,
        "joints": recording.skeleton.joint_names,
        "channels": recording.channel_names,
        "warnings": list(recording.warnings),
    }
