"""Average a technique group: one entry point for the CLI and the review workspace.

``average_group`` runs four steps, each a function of its own: **preprocess** (resample, Alg. 2
and 3: ``preprocessing.preprocess_group``), **average** (every chosen method, ``methods/``),
**measure** (RMSD and DTWn, SPEC §8) and **flag** (SPEC §7). Then it assembles the
:class:`GroupResult` and applies the edits (``edits/``): those made by the parameters
(``lcac = flagged``) and the expert's, so what is shown, saved and exported is always
``result.template(method)``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..kernels.parallel import submit
from .angles import circular_mean
from .dataset import TechniqueGroup
from .edits import Edit, LcacEdit, apply_edits
from .errors import GroupError
from .flagging import flag_channel
from .group_input import GroupInput
from .methods import MethodOutput, Task, get_method
from .metrics import channel_metrics_many
from .parameters import AveragingParameters
from .preprocessing import PreparedGroup, preprocess_group
from .recording import Recording
from .results import ChannelMetrics, Flag, GroupResult

ProgressCallback = Callable[[int, int, str], None]
CancelCheck = Callable[[], bool]
TASKS_PER_STEP = 8  # progress and cancellation are checked after each block of tasks


class AveragingCancelled(Exception):
    """The user cancelled; nothing of the group's result is kept."""


def average_group(
    group: GroupInput | TechniqueGroup | Sequence[Recording],
    parameters: AveragingParameters = AveragingParameters(),
    *,
    edits: Sequence[Edit] = (),
    group_path: str | None = None,
    progress: ProgressCallback | None = None,
    cancel: CancelCheck | None = None,
) -> GroupResult:
    """The group's templates with ``edits`` applied; edits that cannot apply are named in its warnings.

    ``group``: a GroupInput; a TechniqueGroup (refused when it has unreadable files: build a
    GroupInput to leave them out); or plain recordings, named after their files (``group_path``
    names the group then)."""
    started = time.perf_counter()
    group_input = as_group_input(group, group_path)
    for edit in edits:
        if edit.acts_before_averaging:
            group_input = edit.apply_to_input(group_input)
    prepared = preprocess_group(group_input, parameters)
    timings = {"preprocessing": time.perf_counter() - started}
    curves, variances, seconds = average(prepared, parameters, progress=progress, cancel=cancel)
    timings.update(seconds)  # compute time per method (the methods overlap in wall time)
    t0 = time.perf_counter()
    metrics = measure(prepared, curves)
    timings["metrics"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    flags = flag(prepared, curves, metrics, parameters)
    timings["flagging"] = time.perf_counter() - t0
    result = _assemble(prepared, parameters, curves, variances, metrics, flags, timings)
    t0 = time.perf_counter()
    if parameters.lcac == "flagged":
        result.automatic_edits = tuple(LcacEdit.on(result, c, targets=parameters.methods) for c in result.flagged_channels())
    result.warnings += apply_edits(result, edits)
    if parameters.lcac == "flagged":
        timings["lcac"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - started
    return result


def as_group_input(group, group_path: str | None = None) -> GroupInput:
    if isinstance(group, GroupInput):
        return group
    if isinstance(group, TechniqueGroup):
        if group.errors:
            first = group.errors[0]
            more = f" (and {len(group.errors) - 1} more)" if len(group.errors) > 1 else ""
            raise GroupError(f"cannot average: {first.describe()}{more}", group.path)
        return GroupInput.from_group(group)
    return GroupInput.from_recordings(list(group), path=group_path or ".")


# ---- step 2: average ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Planned:
    method: str
    task: Task


def average(
    prepared: PreparedGroup,
    parameters: AveragingParameters,
    *,
    progress: ProgressCallback | None = None,
    cancel: CancelCheck | None = None,
) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, dict[str, np.ndarray]], dict[str, float]]:
    """Every chosen method's curves: (method -> channel -> curve, method -> channel -> variance,
    method -> compute seconds)."""
    planned = [_Planned(m, task) for m in parameters.methods for task in get_method(m).plan(prepared, parameters)]
    total = sum(len(p.task.channels) for p in planned)
    _stop_if_cancelled(cancel, prepared)
    # Every task of every method is queued on the shared pool at once, so both cores stay busy to
    # the end (blocks run one after the other left a core idle at each block's tail); results are
    # collected block by block, in order, for progress and cancellation.
    futures = [submit(_timed, p.task) for p in planned]
    curves = {m: {} for m in parameters.methods}
    variances = {m: {} for m in parameters.methods}
    seconds = dict.fromkeys(parameters.methods, 0.0)
    done = 0
    try:
        for start in range(0, len(planned), TASKS_PER_STEP):
            _stop_if_cancelled(cancel, prepared)
            block = range(start, min(start + TASKS_PER_STEP, len(planned)))
            for i in block:
                output, elapsed = futures[i].result()
                method = planned[i].method
                curves[method].update(output.curves)
                variances[method].update(output.variances)
                seconds[method] += elapsed
                done += len(planned[i].task.channels)
            if progress is not None:
                last = planned[block[-1]]
                progress(done, total, f"{last.method.upper()} {last.task.channels[-1]}")
    finally:
        for future in futures:
            future.cancel()
    return _in_channel_order(curves, prepared), variances, seconds


def _timed(task: Task) -> tuple[MethodOutput, float]:
    t0 = time.perf_counter()
    output = task.function(*task.arguments)
    return output, time.perf_counter() - t0


def _stop_if_cancelled(cancel: CancelCheck | None, prepared: PreparedGroup) -> None:
    if cancel is not None and cancel():
        raise AveragingCancelled(prepared.input.path)


def _in_channel_order(curves: dict[str, dict[str, np.ndarray]], prepared: PreparedGroup):
    for method, by_channel in curves.items():
        missing = [c for c in prepared.channels if c not in by_channel]
        if missing:
            raise RuntimeError(f"the {method} method left out {', '.join(missing)}")
    return {m: {c: by_channel[c] for c in prepared.channels} for m, by_channel in curves.items()}


# ---- steps 3 and 4: measure, flag --------------------------------------------------------------


def measure(prepared: PreparedGroup, curves: dict[str, dict[str, np.ndarray]]) -> dict[str, dict[str, ChannelMetrics]]:
    """RMSD and DTWn of every template channel against the rescaled recordings (SPEC §8)."""
    cells = [(m, c) for m in curves for c in prepared.channels]
    measured = channel_metrics_many([(curves[m][c], prepared.stages[c].rescaled) for m, c in cells])
    metrics: dict[str, dict[str, ChannelMetrics]] = {m: {} for m in curves}
    for (m, c), value in zip(cells, measured):
        metrics[m][c] = value
    return metrics


def flag(prepared: PreparedGroup, curves, metrics, parameters: AveragingParameters) -> list[Flag]:
    """The channels where preprocessing probably went wrong (SPEC §7), in channel order."""
    flags = []
    for c in prepared.channels:
        flags += flag_channel(
            c,
            prepared.stages[c],
            {m: curves[m][c] for m in curves},
            {m: metrics[m][c] for m in curves},
            correction_tolerance=parameters.correction_tolerance,
            outlier_factor=parameters.outlier_factor,
            outlier_floor=parameters.outlier_floor,
        )
    return flags


# ---- the result --------------------------------------------------------------------------------


def _assemble(prepared: PreparedGroup, parameters, curves, variances, metrics, flags, timings) -> GroupResult:
    first = prepared.input.recordings[0]
    return GroupResult(
        group_path=prepared.input.path,
        parameters=parameters,
        recording_names=list(prepared.input.names),
        frame_time=first.frame_time,
        frames=prepared.frames,
        channels=list(prepared.channels),
        stages=prepared.stages,
        sources=prepared.sources,
        unedited_curves=curves,
        unedited_metrics=metrics,
        variances={m: v for m, v in variances.items() if v},
        flags=flags,
        warnings=prepared.input.warnings(),
        timings=timings,
        skeleton_template=first,
        base_motion=_base_motion(prepared.stack, prepared.skeleton),
    )


def _base_motion(stack: np.ndarray, skeleton) -> np.ndarray:
    """Per-frame circular mean of every rotation channel, plain mean of translations (SPEC §2)."""
    base = np.empty(stack.shape[1:])
    for i, name in enumerate(skeleton.channel_names):
        if name.rsplit(".", 1)[1].startswith("D"):
            base[:, i] = stack[:, :, i].mean(axis=0)
        else:
            base[:, i] = circular_mean(stack[:, :, i], axis=0)
    return base
