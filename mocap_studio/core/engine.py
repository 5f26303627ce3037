"""Average a technique group: one entry point for the CLI and the review workspace.

``average_group`` runs four steps, each a function of its own: **preprocess** (resample, Alg. 2
and 3, and the recordings as rotations: ``preprocessing.preprocess_group``), **average** (every
chosen method, ``methods/``), **measure** (RMSD and DTWn, docs/method.md §8, and every template in 3D,
docs/method.md §13) and **flag** (docs/method.md §7 and the 3D rule of §13). Then it assembles the
:class:`GroupResult` and applies the edits (``edits/``): those made by the parameters
(``lcac = flagged | auto``) and the expert's, so what is shown, saved and exported is always
``result.template(method)``.

What runs when: the chosen methods; and, while the 3D flag is on (``geodesic_threshold``, the
default), the rotation-space twin of each chosen paper method (LA-rot for LA, NA-rot for NA),
which the fourth flag rule compares it with and the "rotation-space template for this joint"
repair takes its channels from. Such a twin is measured and kept (``rotation_motion``) but is not
one of the result's methods: it is not written or listed as a template unless chosen.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..kernels.blas_threads import single_threaded_blas
from ..kernels.parallel import submit
from .angles import circular_mean
from .dataset import TechniqueGroup
from .edits import Edit, apply_edits
from .edits.automatic import automatic_edits
from .errors import GroupError
from .flagging import flag_channel, geodesic_3d_flags
from .group_input import GroupInput
from .methods import MethodOutput, Task, get_method, short_label
from .metrics import channel_metrics_many
from .parameters import AveragingParameters
from .pose_measures import TemplateErrors, measure_templates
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
    templates_only: bool = False,
) -> GroupResult:
    """The group's templates with ``edits`` applied; edits that cannot apply are named in its warnings.

    ``group``: a GroupInput; a TechniqueGroup (refused when it has unreadable files: build a
    GroupInput to leave them out); or plain recordings, named after their files (``group_path``
    names the group then). ``templates_only``: the templates alone, the preprocess and average
    steps only (what a classifier needs): no metrics, no 3D measures, no flags, so neither edits
    nor automatic LCAC, and no rotation-space twin; the chosen methods' templates are the same."""
    if templates_only and (edits or parameters.lcac != "off"):
        raise ValueError("templates without measuring take no edits and no automatic LCAC: nothing is flagged")
    with single_threaded_blas():  # taken here when called on the main thread (kernels/blas_threads.py)
        return _average_group(group, parameters, edits, group_path, progress, cancel, templates_only)


def _average_group(group, parameters, edits, group_path, progress, cancel, templates_only=False) -> GroupResult:
    started = time.perf_counter()
    group_input = as_group_input(group, group_path)
    for edit in edits:
        if edit.acts_before_averaging:
            group_input = edit.apply_to_input(group_input)
    if templates_only:  # no 3D flag, so no rotation-space twin to compare with
        parameters = replace(parameters, geodesic_threshold=None)
    with_poses = not templates_only or any(get_method(m).rotation_space for m in parameters.methods)
    prepared = preprocess_group(group_input, parameters, with_poses)
    timings = {"preprocessing": time.perf_counter() - started}
    averages = average(prepared, parameters, progress=progress, cancel=cancel)
    timings.update(averages.seconds)  # compute time per method (the methods overlap in wall time)
    if templates_only:
        result = _assemble(prepared, parameters, averages, {m: {} for m in averages.curves}, timings)
        timings["total"] = time.perf_counter() - started
        return result
    t0 = time.perf_counter()
    metrics = measure(prepared, averages.curves)
    timings["metrics"] = time.perf_counter() - t0
    result = _assemble(prepared, parameters, averages, metrics, timings)
    t0 = time.perf_counter()
    result.unedited_pose_errors, result.medoid_errors = measure_3d(result)
    timings["metrics_3d"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    result.flags = flag(prepared, averages.curves, metrics, parameters, pose_errors=result.unedited_pose_errors)
    timings["flagging"] = time.perf_counter() - t0
    result.reset_to_unedited()
    t0 = time.perf_counter()
    automatic_edits(result, parameters.lcac)
    result.warnings += apply_edits(result, edits)
    if parameters.lcac != "off":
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


@dataclass
class Averages:
    """What the average step yields: per chosen method its curves (channel -> (L,)) and
    variances, per method run (the chosen ones and the rotation-space twins the 3D flag needs)
    the whole motion of a method that gives one, what its run reports, and its compute seconds."""

    curves: dict[str, dict[str, np.ndarray]]
    variances: dict[str, dict[str, np.ndarray]]
    seconds: dict[str, float]
    motions: dict[str, np.ndarray] = field(default_factory=dict)
    details: dict[str, dict] = field(default_factory=dict)


def methods_to_run(parameters: AveragingParameters) -> tuple[str, ...]:
    """The chosen methods, then the rotation-space twins of the chosen paper methods while the
    3D flag is on (see the module's docstring)."""
    twins = ()
    if parameters.geodesic_threshold is not None:
        twins = tuple(get_method(m).twin for m in parameters.methods if get_method(m).paper)
    return tuple(dict.fromkeys(parameters.methods + twins))


def average(
    prepared: PreparedGroup,
    parameters: AveragingParameters,
    *,
    progress: ProgressCallback | None = None,
    cancel: CancelCheck | None = None,
) -> Averages:
    """Every method's curves (see :class:`Averages`)."""
    methods = methods_to_run(parameters)
    planned = [_Planned(m, task) for m in methods for task in get_method(m).plan(prepared, parameters)]
    total = sum(len(p.task.channels) for p in planned)
    _stop_if_cancelled(cancel, prepared)
    # Every task of every method is queued on the shared pool at once, so both cores stay busy to
    # the end (blocks run one after the other left a core idle at each block's tail); results are
    # collected block by block, in order, for progress and cancellation.
    futures = [submit(_timed, p.task) for p in planned]
    averages = Averages({m: {} for m in methods}, {m: {} for m in methods}, dict.fromkeys(methods, 0.0))
    done = 0
    try:
        for start in range(0, len(planned), TASKS_PER_STEP):
            _stop_if_cancelled(cancel, prepared)
            block = range(start, min(start + TASKS_PER_STEP, len(planned)))
            for i in block:
                output, elapsed = futures[i].result()
                _collect(averages, planned[i].method, output, elapsed)
                done += len(planned[i].task.channels)
            if progress is not None:
                last = planned[block[-1]]
                progress(done, total, f"{short_label(last.method)} {last.task.channels[-1]}")
    finally:
        for future in futures:
            future.cancel()
    averages.curves = _in_channel_order(averages.curves, prepared)
    for name in (m for m in methods if m not in parameters.methods):  # twins: measured, not templates
        del averages.curves[name], averages.variances[name]
    return averages


def _collect(averages: Averages, method: str, output: MethodOutput, elapsed: float) -> None:
    averages.curves[method].update(output.curves)
    averages.variances[method].update(output.variances)
    averages.seconds[method] += elapsed
    if output.motion is not None:
        averages.motions[method] = output.motion
    averages.details.setdefault(method, {}).update(output.details)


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
    """RMSD and DTWn of every template channel against the rescaled recordings (docs/method.md §8)."""
    cells = [(m, c) for m in curves for c in prepared.channels]
    measured = channel_metrics_many([(curves[m][c], prepared.stages[c].rescaled) for m, c in cells])
    metrics: dict[str, dict[str, ChannelMetrics]] = {m: {} for m in curves}
    for (m, c), value in zip(cells, measured):
        metrics[m][c] = value
    return metrics


def measure_3d(result: GroupResult) -> tuple[dict[str, TemplateErrors], TemplateErrors | None]:
    """docs/method.md §13 for every template of the result (the chosen methods and the rotation-space
    twins), and for NA-rot's medoid recording taken as a template (the floor an average must beat)."""
    errors = result.measure_3d([*result.methods, *(m for m in result.rotation_motion if m not in result.methods)])
    medoid = result.method_details.get("na-rot", {}).get("medoid")
    if medoid is None:
        return errors, None
    quaternions = {"medoid": result.poses.quaternions[medoid]}
    return errors, measure_templates(result.poses, result.skeleton_template.skeleton, {}, quaternions)["medoid"]


def flag(
    prepared: PreparedGroup,
    curves,
    metrics,
    parameters: AveragingParameters,
    *,
    pose_errors: dict[str, TemplateErrors] | None = None,
) -> list[Flag]:
    """The channels where preprocessing probably went wrong (docs/method.md §7), in channel order: the
    channel rules judge the paper templates (a per-channel rule cannot judge a rotation-space
    template's Euler branch); with ``pose_errors`` and the 3D flag on, the fourth rule too."""
    paper = [m for m in curves if get_method(m).paper]
    flags = []
    for c in prepared.channels:
        flags += flag_channel(
            c,
            prepared.stages[c],
            {m: curves[m][c] for m in paper},
            {m: metrics[m][c] for m in paper},
            correction_tolerance=parameters.correction_tolerance,
            outlier_factor=parameters.outlier_factor,
            outlier_floor=parameters.outlier_floor,
            frame_time=prepared.input.recordings[0].frame_time,  # reasons name frames and seconds as the views do
        )
    if pose_errors and parameters.geodesic_threshold is not None:
        flags += geodesic_3d_flags(pose_errors, prepared.skeleton, prepared.channels, parameters.geodesic_threshold)
    order = {c: i for i, c in enumerate(prepared.channels)}
    return sorted(flags, key=lambda f: order[f.channel])


# ---- the result --------------------------------------------------------------------------------


def _assemble(prepared: PreparedGroup, parameters, averages: Averages, metrics, timings) -> GroupResult:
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
        unedited_curves=averages.curves,
        unedited_metrics=metrics,
        variances={m: v for m, v in averages.variances.items() if v},
        warnings=prepared.input.warnings() + _per_channel_warnings(prepared, averages),
        timings=timings,
        skeleton_template=first,
        base_motion=_base_motion(prepared.stack, prepared.skeleton),
        poses=prepared.poses,
        rotation_motion=dict(averages.motions),
        method_details={m: d for m, d in averages.details.items() if d},
    )


def _per_channel_warnings(prepared: PreparedGroup, averages: Averages) -> list[str]:
    """Bad input: joints the rotation-space templates could not average as rotations, and why."""
    if not averages.motions:
        return []
    return [
        f"{j.name}: {j.reason}; the rotation-space templates average it per channel, as the paper does"
        for j in prepared.poses.per_channel_joints
    ]


def _base_motion(stack: np.ndarray, skeleton) -> np.ndarray:
    """Per-frame circular mean of every rotation channel, plain mean of translations (docs/method.md §2)."""
    base = np.empty(stack.shape[1:])
    for i, name in enumerate(skeleton.channel_names):
        if name.rsplit(".", 1)[1].startswith("D"):
            base[:, i] = stack[:, :, i].mean(axis=0)
        else:
            base[:, i] = circular_mean(stack[:, :, i], axis=0)
    return base
