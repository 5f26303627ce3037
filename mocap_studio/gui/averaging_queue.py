"""Averaging off the GUI thread: a queue of groups ("average all") run one at a time as worker
jobs (``gui.workers``), each result installed in the workspace on the GUI thread, so the
workspace is only ever touched there. The job runs ``Workspace.run_job``, which reads nothing but
its snapshot of the group."""

from __future__ import annotations

from PySide6.QtCore import QObject, Signal

from ..review.log import LogLevel
from ..review.workspace import AveragingJob, Workspace, describe_exception
from .workers import JobRunner


class AveragingController(QObject):
    busy_changed = Signal(bool)
    progress = Signal(str, int, int, str)  # group, done, total, message (of the running job)
    queue_changed = Signal(int, int)  # done so far, total in this batch
    group_finished = Signal(str)
    group_failed = Signal(str, str)

    def __init__(self, workspace: Workspace, parent: QObject | None = None):
        super().__init__(parent)
        self._workspace = workspace
        self.jobs = JobRunner("averaging", self)
        self.jobs.progress.connect(self._on_progress)
        self.jobs.finished.connect(self._on_finished)
        self.jobs.failed.connect(self._on_failed)
        self.jobs.cancelled.connect(self._on_cancelled)
        self._queue: list[str] = []
        self._running: tuple[int, AveragingJob] | None = None
        self._batch_total = 0
        self._batch_done = 0

    @property
    def busy(self) -> bool:
        return self._running is not None

    @property
    def running_group(self) -> str | None:
        return self._running[1].group_path if self._running else None

    def request(self, group_paths: list[str]) -> None:
        """Queue groups (already queued or running ones are not added twice)."""
        new = [g for g in group_paths if g not in self._queue and g != self.running_group]
        if not new:
            return
        if not self.busy and not self._queue:
            self._batch_total, self._batch_done = 0, 0
        self._queue.extend(new)
        self._batch_total += len(new)
        self.queue_changed.emit(self._batch_done, self._batch_total)
        self._next()

    def cancel(self) -> None:
        """Drop the queue and stop the running group at its next check."""
        for group in self._queue:
            self._workspace.log(f"{group}: averaging not started (cancelled)")
        self._queue.clear()
        self._batch_total = self._batch_done + (1 if self.busy else 0)
        if self.busy:
            self.jobs.cancel(self._running[0])
        self.queue_changed.emit(self._batch_done, self._batch_total)

    def _next(self) -> None:
        if self.busy:
            return
        while self._queue:
            group = self._queue.pop(0)
            try:
                job = self._workspace.averaging_job(group)
            except Exception as exc:  # noqa: BLE001
                self._workspace.fail_averaging(group, describe_exception(exc))
                self._batch_done += 1
                continue
            run_job = self._workspace.run_job
            number = self.jobs.submit(
                lambda progress, cancel, job=job, run_job=run_job: run_job(job, progress=progress, cancel=cancel)
            )
            self._running = (number, job)
            self._workspace.begin_averaging(group)
            self.busy_changed.emit(True)
            return
        self.busy_changed.emit(False)

    def _current(self, number: int) -> AveragingJob | None:
        return self._running[1] if self._running is not None and self._running[0] == number else None

    def _done(self) -> None:
        self._running = None
        self._batch_done += 1
        self.queue_changed.emit(self._batch_done, self._batch_total)
        self._next()

    def _on_progress(self, number: int, done: int, total: int, message: str) -> None:
        job = self._current(number)
        if job is not None:
            self._workspace.report_progress(job.group_path, done, total, message)
            self.progress.emit(job.group_path, done, total, message)

    def _on_finished(self, number: int) -> None:
        job, outcome = self._current(number), self.jobs.take(number)
        try:
            self._workspace.finish_averaging(job, outcome)
        except Exception as exc:  # noqa: BLE001 - e.g. a saved edit that fails to sync
            self._workspace.fail_averaging(job.group_path, describe_exception(exc))
            self.group_failed.emit(job.group_path, describe_exception(exc))
        else:
            self.group_finished.emit(job.group_path)
        self._done()

    def _on_failed(self, number: int, message: str, details: str) -> None:
        job = self._current(number)
        self._workspace.fail_averaging(job.group_path, message)
        if details:  # a bug, not the user's input: the traceback goes to the log
            self._workspace.log(details.rstrip(), LogLevel.DEBUG)
        self.group_failed.emit(job.group_path, message)
        self._done()

    def _on_cancelled(self, number: int) -> None:
        self._workspace.cancel_averaging(self._current(number).group_path)
        self._done()

    def shutdown(self) -> None:
        """Stop the thread (cancelling what runs); called when the window closes."""
        self._queue.clear()
        self.jobs.shutdown(5000)
