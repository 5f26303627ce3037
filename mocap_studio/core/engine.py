"""Average a technique group: one entry point for the CLI and the review workspace.

``average_group`` resamples, preprocesses every channel of the chosen set, runs LA and/or NA,
measures and flags, and returns a :class:`GroupResult`. LCAC edits are applied to and undone on
that result, so what is shown, saved and exported is always result.template(method).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np

from ..kernels.parallel import submit
from .angles import circular_mean, correct
from .channels import joint_of, select_channels, sibling_rotation_channels
from .dataset import TechniqueGroup
from .errors import GroupError
from .flagging import flag_channel
from .la import fit_local_level
from .lcac import companion_by_sine_variance, last_chance_correction
from .metrics import channel_metrics, channel_metrics_many
from .na import na_average
from .preprocessing import preprocess_channel, resample_motion
from .recording import Recording
from .results import AveragingParameters, GroupResult, LcacEdit

ProgressCallback = Callable[[int, int, str], None]
CancelCheck = Callable[[], bool]
CHANNELS_PER_STEP = 8  # progress and cancellation are checked after each block of channels


class AveragingCancelled(Exception):
    """The user cancelled; nothing of the group's result is kept."""


def _recordings_and_names(group_or_recordings) -> tuple[list[Recording], list[str], str | None]:
    if isinstance(group_or_recordings, TechniqueGroup):
        group = group_or_recordings
        if group.errors:
            first = group.errors[0]
            more = f" (and {len(group.errors) - 1} more)" if len(group.errors) > 1 else ""
            raise GroupError(f"cannot average: {first.describe()}{more}", group.path)
        return list(group.recordings), [group.relative(r.source) for r in group.recordings], group.path
    recordings = list(group_or_recordings)
    names = [r.source.name if r.source is not None else f"recording{i + 1}" for i, r in enumerate(recordings)]
    return recordings, names, None


def validate_group(recordings: Sequence[Recording], names: Sequence[str], group_path: str) -> None:
    if len(recordings) < 2:
        raise GroupError(f"{len(recordings)} recording(s); averaging needs at least 2", group_path)
    reference = recordings[0]
    for recording, name in zip(recordings[1:], names[1:]):
        difference = reference.skeleton.first_difference(recording.skeleton)
        if difference is not None:
            raise GroupError(f"{name} does not match {names[0]}: {difference}", group_path)
    for recording, name in zip(recordings, names):
        if recording.frames < 2:
            raise GroupError(f"{name} has {recording.frames} frame(s); averaging needs at least 2", group_path)
        bad = ~np.isfinite(recording.motion)
        if bad.any():
            frame, column = (int(v) for v in np.argwhere(bad)[0])
            raise GroupError(
                f"{name} has a NaN or infinite value in {recording.channel_names[column]} at frame {frame}",
                group_path,
            )


def _average_channel(method: str, rescaled: np.ndarray, parameters: AveragingParameters):
    """One channel's template by one method: (curve, LA smoothed variance or None, seconds)."""
    t0 = time.perf_counter()
    if method == "la":
        fit = fit_local_level(rescaled.T, shared_variance=parameters.shared_variance)
        return fit.mean, fit.var, time.perf_counter() - t0
    result = na_average(
        rescaled, max_iter=parameters.dba_max_iter, tol=parameters.dba_tol, window=parameters.dtw_window
    )
    return result.average, None, time.perf_counter() - t0


def average_group(
    group_or_recordings,
    parameters: AveragingParameters = AveragingParameters(),
    *,
    group_path: str | None = None,
    progress: ProgressCallback | None = None,
    cancel: CancelCheck | None = None,
) -> GroupResult:
    started = time.perf_counter()
    recordings, names, path_from_group = _recordings_and_names(group_or_recordings)
    group_path = group_path or path_from_group or "."
    validate_group(recordings, names, group_path)
    if not 0 <= parameters.reference < len(recordings):
        raise GroupError(f"reference recording {parameters.reference + 1} is not among the {len(recordings)}", group_path)
    skeleton = recordings[0].skeleton
    try:
        channels = select_channels(skeleton, parameters.channel_set)
    except ValueError as exc:
        raise GroupError(str(exc), group_path) from None

    frames = max(r.frames for r in recordings)
    sources = [r.with_motion(resample_motion(r.motion, frames)) for r in recordings]
    stack = np.stack([s.motion for s in sources])  # (K, L, all channels)
    columns = [skeleton.channel_index(c) for c in channels]
    stages = {
        c: preprocess_channel(
            stack[:, :, col].copy(),
            parameters.correction_tolerance,
            parameters.rescaling_tolerance,
            parameters.reference,
        )
        for c, col in zip(channels, columns)
    }
    timings = {"preprocessing": time.perf_counter() - started}

    total = len(channels) * len(parameters.methods)
    curves: dict[str, dict[str, np.ndarray]] = {m: {} for m in parameters.methods}
    la_variance: dict[str, np.ndarray] = {}
    if cancel is not None and cancel():
        raise AveragingCancelled(group_path)
    # Every channel of both methods is queued on the shared pool at once, so both cores stay
    # busy to the end (blocks run one after the other left a core idle at each block's tail);
    # results are collected block by block, in order, for progress and cancellation.
    futures = {
        (method, c): submit(_average_channel, method, stages[c].rescaled, parameters)
        for method in parameters.methods
        for c in channels
    }
    elapsed = dict.fromkeys(parameters.methods, 0.0)
    done = 0
    try:
        for method in parameters.methods:
            for start in range(0, len(channels), CHANNELS_PER_STEP):
                if cancel is not None and cancel():
                    raise AveragingCancelled(group_path)
                block = channels[start : start + CHANNELS_PER_STEP]
                for c in block:
                    curve, variance, seconds = futures[(method, c)].result()
                    curves[method][c] = curve
                    if variance is not None:
                        la_variance[c] = variance
                    elapsed[method] += seconds
                done += len(block)
                if progress is not None:
                    progress(done, total, f"{method.upper()} {block[-1]}")
    finally:
        for future in futures.values():
            future.cancel()
    timings.update(elapsed)  # compute time per method (the methods overlap in wall time)

    t0 = time.perf_counter()
    cells = [(m, c) for m in curves for c in channels]
    measured = channel_metrics_many([(curves[m][c], stages[c].rescaled) for m, c in cells])
    metrics: dict[str, dict] = {m: {} for m in curves}
    for (m, c), value in zip(cells, measured):
        metrics[m][c] = value
    timings["metrics"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    flags = []
    for c in channels:
        flags += flag_channel(
            c,
            stages[c],
            {m: curves[m][c] for m in curves},
            {m: metrics[m][c] for m in curves},
            correction_tolerance=parameters.correction_tolerance,
            outlier_factor=parameters.outlier_factor,
            outlier_floor=parameters.outlier_floor,
        )
    timings["flagging"] = time.perf_counter() - t0

    result = GroupResult(
        group_path=group_path,
        parameters=parameters,
        recording_names=list(names),
        frame_time=recordings[0].frame_time,
        frames=frames,
        channels=list(channels),
        stages=stages,
        sources=sources,
        curves=curves,
        unedited_curves={m: dict(v) for m, v in curves.items()},
        la_variance=la_variance,
        metrics=metrics,
        flags=flags,
        warnings=_group_warnings(recordings, names),
        timings=timings,
        skeleton_template=recordings[0],
        base_motion=_base_motion(stack, skeleton),
    )
    if parameters.lcac == "flagged":
        t0 = time.perf_counter()
        for c in result.flagged_channels():
            apply_lcac(result, c, targets=parameters.methods)
        timings["lcac"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - started
    return result


def _group_warnings(recordings, names) -> list[str]:
    warnings = []
    for recording, name in zip(recordings, names):
        warnings += [f"{name}: {w}" for w in recording.warnings if "Frame Time" not in w]
    frame_times = {r.frame_time for r in recordings}
    if len(frame_times) > 1:
        warnings.append(
            f"recordings have different frame times ({', '.join(f'{t:g}' for t in sorted(frame_times))}); "
            f"the template uses the first's"
        )
    return warnings


def _base_motion(stack: np.ndarray, skeleton) -> np.ndarray:
    """Per-frame circular mean of every rotation channel, plain mean of translations (SPEC §2)."""
    base = np.empty(stack.shape[1:])
    for i, name in enumerate(skeleton.channel_names):
        if name.rsplit(".", 1)[1].startswith("D"):
            base[:, i] = stack[:, :, i].mean(axis=0)
        else:
            base[:, i] = circular_mean(stack[:, :, i], axis=0)
    return base


# ---- LCAC edits -------------------------------------------------------------------------------


def companion_candidates(result: GroupResult, channel: str) -> list[str]:
    skeleton = result.skeleton_template.skeleton
    return sibling_rotation_channels(skeleton, channel)


def raw_channel(result: GroupResult, channel: str) -> np.ndarray:
    """(K, L) resampled, unprocessed values of any channel."""
    column = result.skeleton_template.skeleton.channel_index(channel)
    return np.stack([s.motion[:, column] for s in result.sources])


def default_companion(result: GroupResult, channel: str) -> str:
    candidates = companion_candidates(result, channel)
    if not candidates:
        raise GroupError(f"{channel}: its joint has no other rotation channel to serve as LCAC companion", result.group_path)
    return companion_by_sine_variance({c: raw_channel(result, c) for c in candidates})


def _display_curve(curve: np.ndarray, result: GroupResult, channel: str) -> np.ndarray:
    """Unwrap by Alg. 2, then put it in the period of the rescaled recordings for plotting."""
    unwrapped = correct(curve, result.parameters.correction_tolerance)
    level = np.median(result.stages[channel].rescaled) if channel in result.stages else 0.0
    return unwrapped + 360.0 * np.round((level - np.median(unwrapped)) / 360.0)


def apply_lcac(
    result: GroupResult,
    channel: str,
    *,
    companion: str | None = None,
    targets: Sequence[str] = ("la", "na"),
    median_window: int | None = None,
) -> LcacEdit:
    """Replace a template channel with its LCAC result; returns the edit (kept in result.edits)."""
    if channel not in result.stages:
        raise GroupError(f"{channel} is not an averaged channel of this group", result.group_path)
    targets = tuple(m for m in targets if m in result.curves)
    if not targets:
        raise GroupError("LCAC needs a target template (LA or NA) that was computed", result.group_path)
    companion = companion or default_companion(result, channel)
    if joint_of(companion) != joint_of(channel) or companion == channel:
        raise GroupError(f"companion {companion} must be another rotation channel of {joint_of(channel)}", result.group_path)
    window = median_window or result.parameters.median_window
    if window < 1 or window % 2 == 0:
        raise GroupError(f"median window must be a positive odd number, got {window}", result.group_path)
    curve = last_chance_correction(
        result.stages[channel].raw,
        raw_channel(result, companion),
        reference=result.parameters.reference,
        median_window=window,
        shared_variance=result.parameters.shared_variance,
    )
    edit = LcacEdit(
        channel=channel,
        companion=companion,
        targets=targets,
        median_window=window,
        reference=result.parameters.reference,
        curve=curve,
        metrics_before={m: result.metrics[m][channel] for m in targets},
        metrics_after={},
    )
    display = _display_curve(curve, result, channel)
    for method in targets:
        result.curves[method][channel] = display
        result.metrics[method][channel] = channel_metrics(display, result.stages[channel].rescaled)
        edit.metrics_after[method] = result.metrics[method][channel]
    result.edits.append(edit)
    return edit


def undo_lcac(result: GroupResult, edit: LcacEdit) -> None:
    """Take an edit back; the channel returns to its template with the remaining edits applied."""
    try:
        result.edits.remove(edit)
    except ValueError:
        raise GroupError(f"this LCAC edit of {edit.channel} is not applied", result.group_path) from None
    for method in edit.targets:
        curve = result.unedited_curves[method][edit.channel]
        for other in result.edits:
            if other.channel == edit.channel and method in other.targets:
                curve = _display_curve(other.curve, result, edit.channel)
        result.curves[method][edit.channel] = curve
        result.metrics[method][edit.channel] = channel_metrics(curve, result.stages[edit.channel].rescaled)


def redo_lcac(result: GroupResult, edit: LcacEdit) -> None:
    """Apply an undone edit again, exactly as it was computed."""
    display = _display_curve(edit.curve, result, edit.channel)
    for method in edit.targets:
        result.curves[method][edit.channel] = display
        result.metrics[method][edit.channel] = channel_metrics(display, result.stages[edit.channel].rescaled)
    result.edits.append(edit)


def set_manual_flag(result: GroupResult, channel: str, flagged: bool | None) -> None:
    """True: flag by hand; False: unflag by hand (even an automatic flag); None: back to automatic."""
    if channel not in result.stages:
        raise GroupError(f"{channel} is not an averaged channel of this group", result.group_path)
    result.manual_flags.discard(channel)
    result.manual_unflags.discard(channel)
    if flagged is True:
        result.manual_flags.add(channel)
    elif flagged is False:
        result.manual_unflags.add(channel)
