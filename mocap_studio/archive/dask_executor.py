"""Groups on a dask.distributed cluster: an existing scheduler, or a LocalCluster of processes.

dask is an optional extra (``pip install "mocap-studio[cluster]"``). Workers read the recordings
from a filesystem they share with this machine (tasks name them by absolute path) and send the
templates back as bytes, so the output folder and the report are written here.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable

from ..core.errors import MocapInputError
from .executors import IN_FLIGHT_PER_WORKER, OutcomeCallback, threads_per_worker, with_threads
from .group_task import GroupTask, run_group_task
from .worker_setup import dask_worker_plugin

INSTALL_HINT = 'pip install "mocap-studio[cluster]"'
CONNECT_TIMEOUT = "20s"


def _distributed():
    try:
        import distributed
    except ImportError:
        raise MocapInputError(f"--scheduler needs dask.distributed, which is not installed: {INSTALL_HINT}") from None
    return distributed


class DaskExecutor:
    """``address``: a scheduler's address (``tcp://host:8786``) or "local" for a LocalCluster of
    ``workers`` processes (one thread each) on this machine."""

    def __init__(self, address: str, workers: int | None = None):
        distributed = _distributed()
        self._cluster = None
        if address == "local":
            self.workers = workers or 2
            self._threads = threads_per_worker(self.workers)
            self._cluster = distributed.LocalCluster(
                n_workers=self.workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # its HTTP server starts anyway: on a free port, not a busy 8787
                silence_logs=logging.ERROR,
            )
            self._client = distributed.Client(self._cluster)
            self.description = f"a local dask cluster of {self.workers} worker processes"
        else:
            self._threads = None  # each worker gives a task its cores ÷ its threads
            try:
                self._client = distributed.Client(address, timeout=CONNECT_TIMEOUT)
            except (OSError, TimeoutError, ValueError) as exc:
                raise MocapInputError(f"cannot reach the dask scheduler at {address}: {exc}") from None
            self.workers = max(1, sum(self._client.nthreads().values()))
            self.description = f"the dask scheduler at {address} ({self.workers} worker threads)"
        self._client.register_plugin(dask_worker_plugin())  # workers joining later get it too
        self._distributed = distributed
        self._paths: dict[str, str] = {}  # task key -> its group's path

    def run(self, tasks: Iterable[GroupTask], on_outcome: OutcomeCallback, progress=None) -> None:
        waiting = iter(tasks)
        limit = IN_FLIGHT_PER_WORKER * self.workers
        first = [self._submit(task) for _, task in zip(range(limit), waiting)]
        finished = self._distributed.as_completed(first)
        del first
        for future in finished:
            outcome = self._outcome(future)
            future.release()
            del future
            for task in waiting:
                finished.add(self._submit(task))
                break
            on_outcome(outcome)

    def _submit(self, task: GroupTask):
        future = self._client.submit(run_group_task, with_threads(task, self._threads), pure=False)
        self._paths[future.key] = task.path
        return future

    def _outcome(self, future):
        path = self._paths.pop(future.key)
        try:
            return future.result()
        except self._distributed.KilledWorker:  # the scheduler gave up after its allowed failures
            raise MocapInputError(
                f"the dask workers that ran {path} died (killed, or out of memory?); it and the groups not "
                "yet written were not averaged, those written are kept: run again with --resume"
            ) from None

    def close(self) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def abort(self) -> None:
        self.close()
