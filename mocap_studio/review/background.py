"""Work a model hands off its thread: a ``Background`` runs it and answers on the model's thread.

A model never starts a thread itself: it is given a ``Background`` (the window gives each model a
``gui.workers.JobRunner``, whose answers come on the GUI thread; tests and a window-less caller
use ``RunNow``). ``start(work, finished=..., failed=...)`` runs ``work(progress, cancelled)``
and calls exactly one of ``finished(result)``, ``failed(message, details)`` (``details``: the
traceback of a bug, "" for the user's bad input) or ``cancelled()``, with ``progress(done, total,
message)`` on the way. It returns a ``Ticket``: open until that answer came, ``cancel()`` asks
the job to stop.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable
from typing import Protocol

from ..core.errors import MocapInputError
from .averaging_jobs import describe_exception

Progress = Callable[[int, int, str], None]
Work = Callable[[Progress, Callable[[], bool]], object]


class Ticket:
    """One started job: ``open`` until it answered; ``cancel()`` asks it to stop."""

    def __init__(self, cancel: Callable[[], None] = lambda: None):
        self.open = True
        self._cancel = cancel

    def cancel(self) -> None:
        if self.open:
            self._cancel()


class Background(Protocol):
    def start(
        self,
        work: Work,
        *,
        finished: Callable[[object], None],
        failed: Callable[[str, str], None],
        cancelled: Callable[[], None] | None = None,
        progress: Progress | None = None,
    ) -> Ticket: ...


def failure(exc: BaseException) -> tuple[str, str]:
    """(one line for the user, the traceback of a bug or "" for bad input) of a job's exception."""
    return describe_exception(exc), "" if isinstance(exc, MocapInputError) else traceback.format_exc()


class RunNow:
    """Runs each job at once on the calling thread (tests, and a model used without a window)."""

    def start(self, work, *, finished, failed, cancelled=None, progress=None) -> Ticket:
        ticket = Ticket()
        try:
            outcome = work(progress or (lambda done, total, message="": None), lambda: False)
        except Exception as exc:  # noqa: BLE001 - answered as a failure, as a worker thread does
            ticket.open = False
            failed(*failure(exc))
        else:
            ticket.open = False
            finished(outcome)
        return ticket
