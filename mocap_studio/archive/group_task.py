"""One group's work, wherever an executor runs it: fingerprint, read, average, format.

A task names its folder by absolute path (workers on other machines see the archive on a shared
filesystem at the same place); names in the outcome stay relative to the archive's root. The
templates come back as the bytes of their files, so the process that owns the output folder
writes them (a worker's current folder, or machine, need not be the caller's).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..core.bvh import format_bvh
from ..core.csvio import format_csv
from ..core.dataset import TechniqueGroup, load_group
from ..core.edits import Edit
from ..core.methods import TEMPLATE_DECIMALS, template_file_name
from ..core.parameters import AveragingParameters
from ..core.recording import Recording
from .engine_adapter import FEEDBACK_AUTO, average_one
from .fingerprint import group_fingerprint
from .worker_setup import use_threads


@dataclass(frozen=True)
class GroupTask:
    index: int  # the group's place in the archive (report order)
    root: Path  # the archive (PATH), absolute
    directory: Path  # the group's folder, absolute
    parameters: AveragingParameters
    csv: bool = False
    skip_bad_files: bool = False
    threads: int | None = None  # kernel and BLAS threads in the worker; None: as the worker decides
    feedback: str | None = FEEDBACK_AUTO  # the template the report's feedback is against; None: none
    edits: tuple[Edit, ...] = ()  # the review session's edits and exclusions of this group

    @property
    def path(self) -> str:
        """The group's printable path relative to the root, as in the report."""
        return group_path(self.directory, self.root)


@dataclass
class GroupOutcome:
    index: int
    path: str
    part: dict  # the group's entry of the report
    inputs: list[dict]  # fingerprints of the recordings, taken before they were read
    files: dict[str, bytes] = field(default_factory=dict)  # output file name -> content
    seconds: float = 0.0
    scan_warnings: list[str] = field(default_factory=list)  # what reading the folder found (a duplicate)

    @property
    def failed(self) -> bool:
        return not self.files


def group_path(directory: Path, root: Path) -> str:
    return TechniqueGroup(root=root, directory=directory, files=[]).path


def run_group_task(task: GroupTask, progress=None) -> GroupOutcome:
    """Average one group; nothing of it stays in this process once the outcome is returned."""
    started = time.perf_counter()
    use_threads(task.threads)
    inputs = group_fingerprint(task.directory, task.root)
    group = load_group(task.directory, task.root)
    product = average_one(
        group,
        task.parameters,
        skip_bad_files=task.skip_bad_files,
        edits=task.edits,
        progress=progress,
        feedback=task.feedback,
    )
    files = {}
    for method, template in product.templates.items():
        files.update(template_files(method, template, task.csv))
    seconds = time.perf_counter() - started
    return GroupOutcome(task.index, group.path, product.part, inputs, files, seconds, list(group.warnings))


def template_files(method: str, template: Recording, csv: bool) -> dict[str, bytes]:
    """The bytes `write_bvh` and `write_csv` would write for one method's template file."""
    if not np.isfinite(template.motion).all():
        raise ValueError("cannot write a recording with NaN or infinite values")
    files = {template_file_name(method, "bvh"): format_bvh(template, TEMPLATE_DECIMALS).encode("utf-8")}
    if csv:
        files[template_file_name(method, "csv")] = format_csv(template, TEMPLATE_DECIMALS).encode("utf-8")
    return files
