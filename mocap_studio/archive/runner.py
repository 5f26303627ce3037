"""One run of `average` over an archive: find the groups, keep what ``--resume`` may keep, run
the rest on an executor, write each group as it arrives, and say so in group order."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..core.dataset import find_group_directories
from ..core.edits import Edit
from ..core.errors import MocapInputError
from ..core.parameters import AveragingParameters
from ..kernels.parallel import core_count
from .engine_adapter import FEEDBACK_AUTO
from .executors import ProcessExecutor, SerialExecutor
from .fingerprint import group_fingerprint, input_bytes
from .group_task import GroupOutcome, GroupTask, group_path
from .record import kept_part, output_settings, write_group
from .report_parts import ReportParts

LineCallback = Callable[[str], None]
WarningCallback = Callable[[str, str], None]  # (group path, warning)
ProgressCallback = Callable[[float, int, str], None]


@dataclass(frozen=True)
class ArchiveOptions:
    parameters: AveragingParameters
    out: Path | None  # None: write nothing (the parts still make the report)
    csv: bool = False
    skip_bad_files: bool = False
    resume: bool = False
    feedback: str | None = FEEDBACK_AUTO  # the template to give feedback against; None: no feedback
    # the reviewer's edits and exclusions of a group, by its folder (the review session's; the
    # CLI finds it); a group with edits records them, so --resume keeps it only while they hold
    edits_of: Callable[[Path], list[Edit]] | None = None

    def settings(self) -> dict:
        return output_settings(
            self.parameters, csv=self.csv, skip_bad_files=self.skip_bad_files, feedback=self.feedback
        )

    def group_settings(self, settings: dict, edits: tuple[Edit, ...]) -> dict:
        return {**settings, "edits": [edit.to_json() for edit in edits]} if edits else settings


class ArchiveRun:
    """What a run has done so far: filled in as groups finish, so an interrupted run can tell."""

    def __init__(self, root: Path, options: ArchiveOptions):
        self.root = root
        self.options = options
        self.parts = ReportParts()
        self.written: list[str] = []  # groups whose templates and record were written, as they finished
        self.kept: list[str] = []  # groups --resume kept
        self.groups = 0
        self.executor = ""  # where the groups ran, in words
        self.timing: dict = {}

    @property
    def failed(self) -> list[dict]:
        """{"path", "errors"} of every group that failed, in group order."""
        return [self.parts.failed[i] for i in sorted(self.parts.failed)]

    def close(self) -> None:
        self.parts.close()


def find_groups(root: Path) -> list[Path]:
    if not root.is_dir():
        raise MocapInputError("not a folder", root)
    directories = find_group_directories(root)
    if not directories:
        raise MocapInputError("no BVH recordings in this folder or below", root)
    return directories


def average_archive(
    root: Path,
    options: ArchiveOptions,
    make_executor,
    *,
    on_line: LineCallback | None = None,
    on_warning: WarningCallback | None = None,
    progress: ProgressCallback | None = None,
    run: ArchiveRun | None = None,
) -> ArchiveRun:
    """Average every group under ``root``; ``make_executor(number of groups to average)`` gives
    where they run. ``run`` (made here if not given) holds the parts, what was written and
    kept, and the timing. A template or record that cannot be written raises the OSError."""
    started = time.perf_counter()
    run = run or ArchiveRun(root, options)
    settings = options.settings()
    lines = OrderedLines(on_line, on_warning)
    tasks = _keep_or_queue(root, options, settings, run, lines)
    done = len(run.kept)
    if progress is not None:
        progress(done, run.groups, "")
    executor = make_executor(len(tasks))
    run.executor = executor.description
    if executor.workers > 1:  # the largest groups first, so no worker is left with a big one at the end
        tasks.sort(key=lambda task: -input_bytes(task.directory))

    edits = {task.index: task.edits for task in tasks}

    def finished(outcome: GroupOutcome):
        nonlocal done
        if options.out is not None:
            write_group(options.out, outcome, options.group_settings(settings, edits[outcome.index]))
        run.parts.add(outcome.index, outcome.part)
        if not outcome.failed:
            run.written.append(outcome.path)
        lines.add(outcome.index, group_line(outcome), [(outcome.path, w) for w in outcome.scan_warnings])
        done += 1
        if progress is not None:
            progress(done, run.groups, outcome.path)

    def within_group(fraction, message):
        progress(done + fraction, run.groups, message)

    try:
        executor.run(tasks, finished, progress=within_group if progress is not None else None)
    except BaseException:
        executor.abort()
        raise
    executor.close()
    run.timing = {
        "total_seconds": time.perf_counter() - started,
        "groups": run.groups,
        "workers": executor.workers,
        "kept": len(run.kept),
    }
    return run


def _keep_or_queue(root: Path, options: ArchiveOptions, settings: dict, run: ArchiveRun, lines) -> list[GroupTask]:
    """Keep the groups whose record matches (with --resume); the tasks of all the others."""
    absolute = Path(os.path.abspath(root))  # workers elsewhere see the archive at the same place
    directories = find_groups(root)
    run.groups = len(directories)
    tasks = []
    for index, directory in enumerate(directories):
        directory = absolute / directory.relative_to(root)
        path = group_path(directory, absolute)
        edits = tuple(options.edits_of(directory)) if options.edits_of is not None else ()
        part = None
        if options.resume and options.out is not None:
            inputs = group_fingerprint(directory, absolute)
            part = kept_part(options.out, path, inputs, options.group_settings(settings, edits))
        if part is None:
            tasks.append(
                GroupTask(
                    index,
                    absolute,
                    directory,
                    options.parameters,
                    options.csv,
                    options.skip_bad_files,
                    feedback=options.feedback,
                    edits=edits,
                )
            )
            continue
        run.parts.add(index, part)
        run.kept.append(path)
        lines.add(index, f"{path}: unchanged since its record, kept")
    return tasks


def group_line(outcome: GroupOutcome) -> str:
    part = outcome.part
    if outcome.failed:
        return f"{outcome.path}: failed: {part['errors'][-1]['message']}"
    flagged = sum(1 for c in part["channels"] if c.get("flagged"))
    return (
        f"{outcome.path}: {len(part['recordings'])} recordings, {len(part['channels'])} channels, "
        f"{flagged} flagged ({outcome.seconds:.1f} s)"
    )


class OrderedLines:
    """Lines of groups that finish in any order, passed on in group order, each group's
    warnings (group path, text) before its line."""

    def __init__(self, sink: LineCallback | None, warning_sink: WarningCallback | None = None):
        self.sink = sink
        self.warning_sink = warning_sink
        self.next = 0
        self.waiting: dict[int, tuple[str, list]] = {}

    def add(self, index: int, line: str, warnings: list[tuple[str, str]] = ()) -> None:
        self.waiting[index] = (line, list(warnings))
        while self.next in self.waiting:
            text, group_warnings = self.waiting.pop(self.next)
            for path, warning in group_warnings if self.warning_sink is not None else ():
                self.warning_sink(path, warning)
            if self.sink is not None:
                self.sink(text)
            self.next += 1


def choose_executor(tasks: int, *, jobs: int | None = None, scheduler: str | None = None):
    """``--scheduler``: a dask cluster (``local``: ``jobs`` workers, default one per core); else
    ``jobs`` worker processes (default one per core), none for a single group."""
    if scheduler is not None:
        from .dask_executor import DaskExecutor

        return DaskExecutor(scheduler, workers=jobs or core_count())
    workers = min(jobs or core_count(), tasks)
    return ProcessExecutor(workers) if workers > 1 else SerialExecutor()
