"""Find the channel groups where angle preprocessing probably went wrong (SPEC §7)."""

from __future__ import annotations

import numpy as np

from .results import ChannelMetrics, Flag
from .preprocessing import ChannelStages


def recording_label(index: int) -> str:
    return f"X{index + 1}"


def residual_jump_flags(channel: str, stages: ChannelStages, curves: dict[str, np.ndarray], tolerance: float) -> list[Flag]:
    """A preprocessed recording, or a template, that still jumps by more than τc between two samples."""
    flags = []
    steps = np.abs(np.diff(stages.rescaled, axis=1))
    worst = steps.max(axis=1) if steps.size else np.zeros(len(stages.rescaled))
    jumping = tuple(int(k) for k in np.flatnonzero(worst > tolerance))
    if jumping:
        k = jumping[0]
        t = int(np.argmax(steps[k]))
        names = ", ".join(recording_label(i) for i in jumping)
        flags.append(Flag(
            channel, "residual_jump",
            f"{names} still jump{'s' if len(jumping) == 1 else ''} after correction "
            f"({recording_label(k)}: {worst[k]:.0f}° between frames {t} and {t + 1}; τc = {tolerance:g}°)",
            jumping,
        ))  # fmt: skip
    for method, curve in curves.items():
        steps = np.abs(np.diff(curve))
        if steps.size and steps.max() > tolerance:
            t = int(np.argmax(steps))
            flags.append(Flag(
                channel, "residual_jump",
                f"the {method.upper()} template jumps by {steps[t]:.0f}° between frames {t} and {t + 1}",
                (), method,
            ))  # fmt: skip
    return flags


def period_disagreement_flags(channel: str, stages: ChannelStages) -> list[Flag]:
    """After rescaling, a sample more than 180° from the per-sample median of the group."""
    median = np.median(stages.rescaled, axis=0)
    distance = np.abs(stages.rescaled - median[None, :])
    far = distance > 180.0
    involved = tuple(int(k) for k in np.flatnonzero(far.any(axis=1)))
    if not involved:
        return []
    frames = int(far.any(axis=0).sum())
    names = ", ".join(recording_label(i) for i in involved)
    return [Flag(
        channel, "period_disagreement",
        f"{names} lie more than 180° from the group's median in {frames} frame{'s' if frames != 1 else ''} "
        f"after rescaling (largest {distance.max():.0f}°)",
        involved,
    )]  # fmt: skip


def outlier_flags(channel: str, metrics: dict[str, ChannelMetrics], factor: float, floor: float) -> list[Flag]:
    """A recording whose RMSD to the template exceeds factor × the group's median RMSD.

    The floor keeps tiny, harmless deviations (a median of 0.3° and one recording at 1°) from
    being reported: only a recording also more than ``floor`` degrees off is an outlier.
    """
    flags = []
    for method, m in metrics.items():
        per = m.rmsd_per_recording
        median = float(np.median(per))
        bad = tuple(int(k) for k in np.flatnonzero((per > factor * median) & (per > floor)))
        if bad:
            names = ", ".join(f"{recording_label(k)} ({per[k]:.1f}°)" for k in bad)
            flags.append(Flag(
                channel, "outlier",
                f"RMSD to the {method.upper()} template of {names} exceeds {factor:g}× the group median ({median:.1f}°)",
                bad, method,
            ))  # fmt: skip
    return flags


def flag_channel(
    channel: str,
    stages: ChannelStages,
    curves: dict[str, np.ndarray],
    metrics: dict[str, ChannelMetrics],
    *,
    correction_tolerance: float,
    outlier_factor: float,
    outlier_floor: float,
) -> list[Flag]:
    return [
        *residual_jump_flags(channel, stages, curves, correction_tolerance),
        *period_disagreement_flags(channel, stages),
        *outlier_flags(channel, metrics, outlier_factor, outlier_floor),
    ]
