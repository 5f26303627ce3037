"""Averaging a group off the GUI thread: snapshot a job, run it anywhere, install the result.

``Workspace.averaging_job`` snapshots what the engine needs (the group's input, the parameters,
the edits made so far); :func:`run_job` touches nothing else, so a worker thread can run it;
``Workspace.finish_averaging`` installs the result on the thread that owns the workspace.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..core.edits import Edit
from ..core.engine import average_group
from ..core.errors import MocapInputError
from ..core.group_input import GroupInput
from ..core.parameters import AveragingParameters
from ..core.results import GroupResult

if TYPE_CHECKING:
    from .result_cache import ResultCache


def result_key(parameters: AveragingParameters, edits) -> tuple:
    """What a result depends on: the parameters and the edits that change what is averaged."""
    return parameters.key(), tuple(e for e in edits if e.acts_before_averaging)


@dataclass(frozen=True)
class AveragingJob:
    """Everything the engine needs for one group, snapshotted so a worker thread can run it."""

    input: GroupInput  # the group's readable recordings; its unreadable files are left out
    parameters: AveragingParameters
    edits: tuple[Edit, ...]  # the group's edits when the job was made
    cache: ResultCache | None = None  # where the result is kept on disk for the next opening

    @property
    def group_path(self) -> str:
        return self.input.path

    @property
    def key(self) -> tuple:
        return result_key(self.parameters, self.edits)


def run_job(job: AveragingJob, progress=None, cancel=None) -> GroupResult:
    """The group's result with its edits; edits that could not be made again are in its warnings.
    The result as averaged is kept in the job's cache here, on the worker's thread."""
    result = average_group(job.input, job.parameters, edits=job.edits, progress=progress, cancel=cancel)
    if job.cache is not None:
        try:
            job.cache.store(job.input, job.parameters, job.edits, result)
        except (OSError, TypeError, ValueError) as exc:  # the cache is never needed: averaging goes on without it
            result.warnings.append(
                f"the result could not be kept on disk for the next opening: {getattr(exc, 'strerror', None) or exc}"
            )
    return result


def describe_exception(exc: BaseException) -> str:
    """One line for the user: the input error as the readers word it, anything else with its type."""
    if isinstance(exc, MocapInputError):
        return exc.describe()
    return f"{type(exc).__name__}: {exc}"
