"""Background jobs, one protocol for all (averaging, recognition, the 3D scene, video export).

A ``JobRunner`` owns one worker thread and runs the jobs submitted to it one after the other. A
job is a plain function ``work(progress, cancel)``: ``progress(done, total, message)`` may be
called from the worker thread as often as it likes, ``cancel()`` says whether the job should stop
(it stops by raising; any exception after a cancel request counts as the cancellation). For every
job number ``submit`` returns, exactly one of ``finished``, ``failed`` or ``cancelled`` follows on
the thread the runner lives on, whatever the job does, and a job cancelled before it started is
not run at all.

Signals carry numbers and text only. The job and its result cross threads in a locked dict (a
finished job's result is fetched with ``take``), never inside a queued Qt signal: the PySide6 in
use loses references that way (see ``gui.runtime``).
"""

from __future__ import annotations

import atexit
import threading
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field

from PySide6.QtCore import QObject, QThread, Signal, Slot

from ..core.errors import MocapInputError
from ..review.background import Ticket
from ..review.workspace import describe_exception
from . import runtime

Progress = Callable[[int, int, str], None]
Work = Callable[[Progress, Callable[[], bool]], object]


@dataclass
class _Job:
    work: Work
    cancel: threading.Event = field(default_factory=threading.Event)


@dataclass
class _Answer:
    """Where a job started through ``JobRunner.start`` answers."""

    ticket: Ticket
    finished: Callable[[object], None]
    failed: Callable[[str, str], None]
    cancelled: Callable[[], None] | None
    progress: Callable[[int, int, str], None] | None


class _Book:
    """The jobs and results of one runner, shared by its two threads under one lock."""

    def __init__(self):
        self.lock = threading.Lock()
        self.jobs: dict[int, _Job] = {}
        self.results: dict[int, object] = {}
        self.last = 0

    def add(self, work: Work) -> int:
        with self.lock:
            self.last += 1
            self.jobs[self.last] = _Job(work)
            return self.last

    def job(self, number: int) -> _Job:
        with self.lock:
            return self.jobs[number]

    def done(self, number: int, result=None) -> None:
        with self.lock:
            del self.jobs[number]
            if result is not None:
                self.results[number] = result

    def start(self, work: Work, *, finished, failed, cancelled=None, progress=None) -> Ticket:
        """``review.background.Background``: ``work`` on the thread, its answer to the callbacks here."""
        number = self.submit(work)
        ticket = Ticket(lambda: self.cancel(number))
        self._answers[number] = _Answer(ticket, finished, failed, cancelled, progress)
        return ticket

    def _progress_answer(self, number: int, done: int, total: int, message: str) -> None:
        answer = self._answers.get(number)
        if answer is not None and answer.progress is not None:
            answer.progress(done, total, message)

    def _answer(self, number: int) -> _Answer | None:
        answer = self._answers.pop(number, None)
        if answer is not None:
            answer.ticket.open = False
        return answer

    def _finished_answer(self, number: int) -> None:
        answer = self._answer(number)
        if answer is not None:
            answer.finished(self.take(number))

    def _failed_answer(self, number: int, message: str, details: str) -> None:
        answer = self._answer(number)
        if answer is not None:
            answer.failed(message, details)

    def _cancelled_answer(self, number: int) -> None:
        answer = self._answer(number)
        if answer is not None and answer.cancelled is not None:
            answer.cancelled()

    def take(self, number: int):
        with self.lock:
            return self.results.pop(number, None)

    def cancel(self, number: int | None) -> None:
        with self.lock:
            jobs = list(self.jobs.values()) if number is None else [self.jobs[number]] if number in self.jobs else []
        for job in jobs:
            job.cancel.set()


class _Worker(QObject):
    """Lives on the runner's thread; runs one job per ``run`` and says how it ended."""

    progress = Signal(int, int, int, str)
    finished = Signal(int)
    failed = Signal(int, str, str)
    cancelled = Signal(int)

    def __init__(self, book: _Book):
        super().__init__()
        self._book = book

    @Slot(int)
    def run(self, number: int) -> None:
        job = self._book.job(number)
        if job.cancel.is_set():
            self._book.done(number)
            self.cancelled.emit(number)
            return
        runtime.prepare_worker_thread()

        def progress(done: int, total: int, message: str = "") -> None:
            self.progress.emit(number, int(done), int(total), str(message))

        try:
            result = job.work(progress, job.cancel.is_set)
        except BaseException as exc:  # noqa: BLE001 - the thread lives on and says what happened
            self._book.done(number)
            if job.cancel.is_set():
                self.cancelled.emit(number)
            else:
                details = "" if isinstance(exc, MocapInputError) else traceback.format_exc()
                self.failed.emit(number, describe_exception(exc), details)
        else:
            self._book.done(number, result)
            self.finished.emit(number)


def _stop(book: _Book, thread: QThread, timeout_ms: int = 10000) -> None:
    if _running(thread):  # (at exit Qt may have deleted it already: then it does not run)
        book.cancel(None)
        thread.quit()
        thread.wait(timeout_ms)


def _running(thread: QThread) -> bool:
    try:
        return thread.isRunning()
    except RuntimeError:
        return False


_threads: list[tuple[_Book, QThread]] = []  # every runner's, stopped at exit at the latest


@atexit.register
def _stop_all() -> None:
    for book, thread in _threads:
        _stop(book, thread)


class JobRunner(QObject):
    progress = Signal(int, int, int, str)  # job, done, total, message
    finished = Signal(int)  # job; take(job) gives its result
    failed = Signal(int, str, str)  # job, one line for the user, the traceback of a bug ("" for bad input)
    cancelled = Signal(int)  # job

    _start = Signal(int)

    def __init__(self, name: str, parent: QObject | None = None):
        super().__init__(parent)
        runtime.start()  # the work-arounds exist for threads like this one
        self._book = _Book()
        self._open: set[int] = set()  # submitted, not yet answered
        self._answers: dict[int, _Answer] = {}  # the callbacks of the jobs started with ``start``
        self._thread = QThread()
        self._thread.setObjectName(name)
        self.worker = _Worker(self._book)
        self.worker.moveToThread(self._thread)
        self._start.connect(self.worker.run)
        self.worker.progress.connect(self.progress)
        for signal, relay in (
            (self.worker.finished, self.finished),
            (self.worker.failed, self.failed),
            (self.worker.cancelled, self.cancelled),
        ):
            signal.connect(self._answered)
            signal.connect(relay)
        # a running QThread must never be destroyed (Qt aborts the process): stop it with its owner
        self.destroyed.connect(lambda *_, book=self._book, thread=self._thread: _stop(book, thread))
        _threads[:] = [(b, t) for b, t in _threads if _running(t)] + [(self._book, self._thread)]
        self.progress.connect(self._progress_answer)
        self.finished.connect(self._finished_answer)
        self.failed.connect(self._failed_answer)
        self.cancelled.connect(self._cancelled_answer)
        self._thread.start()

    @property
    def busy(self) -> bool:
        return bool(self._open)

    def submit(self, work: Work) -> int:
        """Queue ``work``; returns the job number the signals will carry."""
        number = self._book.add(work)
        self._open.add(number)
        self._start.emit(number)
        return number

    def start(self, work: Work, *, finished, failed, cancelled=None, progress=None) -> Ticket:
        """``review.background.Background``: ``work`` on the thread, its answer to the callbacks here."""
        number = self.submit(work)
        ticket = Ticket(lambda: self.cancel(number))
        self._answers[number] = _Answer(ticket, finished, failed, cancelled, progress)
        return ticket

    def _progress_answer(self, number: int, done: int, total: int, message: str) -> None:
        answer = self._answers.get(number)
        if answer is not None and answer.progress is not None:
            answer.progress(done, total, message)

    def _answer(self, number: int) -> _Answer | None:
        answer = self._answers.pop(number, None)
        if answer is not None:
            answer.ticket.open = False
        return answer

    def _finished_answer(self, number: int) -> None:
        answer = self._answer(number)
        if answer is not None:
            answer.finished(self.take(number))

    def _failed_answer(self, number: int, message: str, details: str) -> None:
        answer = self._answer(number)
        if answer is not None:
            answer.failed(message, details)

    def _cancelled_answer(self, number: int) -> None:
        answer = self._answer(number)
        if answer is not None and answer.cancelled is not None:
            answer.cancelled()

    def take(self, number: int):
        """The result of a finished job (once)."""
        return self._book.take(number)

    def cancel(self, number: int | None = None) -> None:
        """Ask one job (None: every job not answered yet) to stop; thread-safe."""
        self._book.cancel(number)

    def shutdown(self, timeout_ms: int = 10000) -> None:
        """Cancel everything and stop the thread (before the owner goes, or Qt aborts the process)."""
        _stop(self._book, self._thread, timeout_ms)

    def _answered(self, number: int, *_details) -> None:
        self._open.discard(number)
