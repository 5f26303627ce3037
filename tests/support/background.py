"""A ``review.background.Background`` whose jobs wait until the test answers them, so what a model
does while work is open (busy, superseded, cancelled) is tested without threads."""

from __future__ import annotations

from dataclasses import dataclass, field

from mocap_studio.review.background import Ticket, failure


@dataclass
class HeldJob:
    work: object
    finished: object
    failed: object
    cancelled: object
    progress: object
    ticket: Ticket = field(default_factory=Ticket)
    cancel_asked: bool = False


class HeldBackground:
    def __init__(self):
        self.jobs: list[HeldJob] = []

    def start(self, work, *, finished, failed, cancelled=None, progress=None) -> Ticket:
        job = HeldJob(work, finished, failed, cancelled, progress)
        job.ticket = Ticket(lambda: setattr(job, "cancel_asked", True))
        self.jobs.append(job)
        return job.ticket

    def answer(self, index: int = 0) -> None:
        """Run job ``index`` of those still open and deliver its answer, as a worker would."""
        job = self.jobs.pop(index)
        job.ticket.open = False
        if job.cancel_asked:
            job.cancelled()
            return
        try:
            outcome = job.work(job.progress or (lambda *_: None), lambda: job.cancel_asked)
        except Exception as exc:  # noqa: BLE001 - answered as a failure, as the worker does
            job.failed(*failure(exc))
        else:
            job.finished(outcome)
