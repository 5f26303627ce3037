"""Averaging off the GUI thread: a worker QObject living in a QThread, driven by signals.

The controller keeps a queue of groups ("average all"), hands one job at a time to the worker and
installs each result in the workspace on the GUI thread, so the workspace is only ever touched
there. The worker runs ``Workspace.run_job``, which reads nothing but its job.
"""

from __future__ import annotations

import threading
import traceback

from PySide6.QtCore import QObject, QThread, Signal, Slot

from ..kernels.parallel import lower_this_thread_priority, run_workers_in_background

from ..review.workspace import AveragingJob, Workspace, describe_exception

# Averaging yields the CPU to the GUI thread and the display server: with every core computing,
# a window at the same priority can wait a whole time slice for its turn.
WORKER_NICENESS = 10


class AveragingWorker(QObject):
    """Signals carry only a job number and text; the job and its outcome are handed over in a
    locked dict, so no Python object has to cross threads inside a queued Qt signal."""

    progress = Signal(str, int, int, str)  # group, done, total, message
    finished = Signal(int)  # job number; take_outcome() has the outcome
    failed = Signal(int, str, str)  # job number, one-line message, traceback for the log
    cancelled = Signal(int)  # job number

    def __init__(self, workspace: Workspace):
        super().__init__()
        self._workspace = workspace
        self._cancel = threading.Event()
        self._lock = threading.Lock()
        self._jobs: dict[int, AveragingJob] = {}
        self._outcomes: dict[int, object] = {}

    def submit(self, number: int, job: AveragingJob) -> None:
        with self._lock:
            self._jobs[number] = job

    def take_outcome(self, number: int):
        with self._lock:
            return self._outcomes.pop(number, None)

    def request_cancel(self) -> None:
        """Thread-safe: the engine checks it between blocks of channels."""
        self._cancel.set()

    @Slot(int)
    def run(self, number: int) -> None:
        """Exactly one of finished, failed or cancelled is emitted per job, whatever happens."""
        self._cancel.clear()
        lower_this_thread_priority(WORKER_NICENESS)  # this thread runs the engine's Python parts
        with self._lock:
            job = self._jobs.pop(number)
        group = job.group_path

        def progress(done: int, total: int, message: str) -> None:
            self.progress.emit(group, int(done), int(total), str(message))

        try:
            outcome = self._workspace.run_job(job, progress=progress, cancel=self._cancel.is_set)
        except Exception as exc:  # noqa: BLE001 - any failure is reported, the thread lives on
            if type(exc).__name__ == "AveragingCancelled":
                self.cancelled.emit(number)
            else:
                self.failed.emit(number, describe_exception(exc), traceback.format_exc())
        else:
            with self._lock:
                self._outcomes[number] = outcome
            self.finished.emit(number)


class AveragingController(QObject):
    """One worker thread and a queue of groups to average."""

    busy_changed = Signal(bool)
    progress = Signal(str, int, int, str)  # group, done, total, message (of the running job)
    queue_changed = Signal(int, int)  # done so far, total in this batch
    group_finished = Signal(str)
    group_failed = Signal(str, str)
    _start = Signal(int)

    def __init__(self, workspace: Workspace, parent: QObject | None = None):
        super().__init__(parent)
        self._workspace = workspace
        run_workers_in_background(WORKER_NICENESS)
        self._thread = QThread()
        self._thread.setObjectName("averaging")
        self._worker = AveragingWorker(workspace)
        self._worker.moveToThread(self._thread)
        self._start.connect(self._worker.run)
        self._worker.progress.connect(self._on_progress)
        self._worker.finished.connect(self._on_finished)
        self._worker.failed.connect(self._on_failed)
        self._worker.cancelled.connect(self._on_cancelled)
        self._thread.start()
        self._queue: list[str] = []
        self._running: AveragingJob | None = None
        self._number = 0
        self._batch_total = 0
        self._batch_done = 0

    @property
    def busy(self) -> bool:
        return self._running is not None

    @property
    def running_group(self) -> str | None:
        return self._running.group_path if self._running else None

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
            self._worker.request_cancel()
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
            self._running = job
            self._number += 1
            self._worker.submit(self._number, job)
            self._workspace.begin_averaging(group)
            self.busy_changed.emit(True)
            self._start.emit(self._number)
            return
        self.busy_changed.emit(False)

    def _done(self) -> None:
        self._running = None
        self._batch_done += 1
        self.queue_changed.emit(self._batch_done, self._batch_total)
        self._next()

    @Slot(str, int, int, str)
    def _on_progress(self, group: str, done: int, total: int, message: str) -> None:
        self._workspace.report_progress(group, done, total, message)
        self.progress.emit(group, done, total, message)

    @Slot(int)
    def _on_finished(self, number: int) -> None:
        job, outcome = self._running, self._worker.take_outcome(number)
        try:
            self._workspace.finish_averaging(job, outcome)
        except Exception as exc:  # noqa: BLE001 - e.g. a saved edit that fails to sync
            self._workspace.fail_averaging(job.group_path, describe_exception(exc))
            self.group_failed.emit(job.group_path, describe_exception(exc))
        else:
            self.group_finished.emit(job.group_path)
        self._done()

    @Slot(int, str, str)
    def _on_failed(self, number: int, message: str, details: str) -> None:
        job = self._running
        self._workspace.fail_averaging(job.group_path, message)
        if "MocapInputError" not in details and "GroupError" not in details:
            self._workspace.log(details.rstrip(), "debug")
        self.group_failed.emit(job.group_path, message)
        self._done()

    @Slot(int)
    def _on_cancelled(self, number: int) -> None:
        job = self._running
        self._workspace.cancel_averaging(job.group_path)
        self._done()

    def shutdown(self, timeout_ms: int = 5000) -> None:
        """Stop the thread (cancelling what runs); called when the window closes."""
        self._queue.clear()
        self._worker.request_cancel()
        self._thread.quit()
        self._thread.wait(timeout_ms)
