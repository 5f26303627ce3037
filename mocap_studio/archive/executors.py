"""Where the groups run: in this process, in a pool of worker processes, or on a dask cluster.

Every executor takes tasks and calls ``on_outcome`` with each group's outcome as it arrives (in
any order). The pool and the cluster keep a bounded number of groups in flight, a few per
worker, so neither the queue nor the finished results grow with the archive.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import replace

from ..core.errors import MocapInputError
from ..kernels.parallel import core_count
from .group_task import GroupOutcome, GroupTask, run_group_task
from .worker_setup import worker_pool

OutcomeCallback = Callable[[GroupOutcome], None]
IN_FLIGHT_PER_WORKER = 2  # one running, one queued: a worker never waits for the next group


def threads_per_worker(workers: int) -> int:
    """Each of N workers on this machine gets its share of the cores."""
    return max(1, core_count() // max(1, workers))


class SerialExecutor:
    """Groups one after the other in this process, each on every core (the kernels' own pool)."""

    workers = 1
    description = "this process"

    def run(self, tasks: Iterable[GroupTask], on_outcome: OutcomeCallback, progress=None) -> None:
        for task in tasks:
            step = None if progress is None else _group_steps(progress, task)
            on_outcome(run_group_task(task, progress=step))

    def close(self) -> None:
        pass

    def abort(self) -> None:
        pass


def _group_steps(progress, task: GroupTask):
    def step(done, total, message):
        progress(done / max(total, 1), f"{task.path}: {message}")

    return step


class ProcessExecutor:
    """N worker processes of this machine, a group at a time each, one core's threads each."""

    def __init__(self, workers: int, threads: int | None = None):
        self.workers = workers
        self.description = f"{workers} worker processes"
        self._threads = threads or threads_per_worker(workers)  # kernel and BLAS threads of each
        self._pool = worker_pool(workers, self._threads)

    def run(self, tasks: Iterable[GroupTask], on_outcome: OutcomeCallback, progress=None) -> None:
        waiting = iter(tasks)
        running = {}  # future -> the group's path
        limit = IN_FLIGHT_PER_WORKER * self.workers
        while True:
            for task in waiting:
                running[self._pool.submit(run_group_task, with_threads(task, self._threads))] = task.path
                if len(running) >= limit:
                    break
            if not running:
                return
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in done:
                path = running.pop(future)
                try:
                    outcome = future.result()
                except BrokenProcessPool:
                    raise MocapInputError(
                        f"a worker process ended abruptly (killed, or out of memory?); {path} and the groups after "
                        "it were not averaged, those written are kept: run again with --resume"
                    ) from None
                on_outcome(outcome)

    def close(self) -> None:
        self._pool.shutdown(wait=True)

    def abort(self) -> None:
        """Stop at once: queued groups are dropped, running ones ended (their outputs are the
        parent's to write, so nothing is left half-written)."""
        # the pool has no public way to end running work before Python 3.14's terminate_workers()
        processes = list((getattr(self._pool, "_processes", None) or {}).values())
        self._pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(5)


def with_threads(task: GroupTask, threads: int | None) -> GroupTask:
    return replace(task, threads=threads)
