"""Find the channel groups where angle preprocessing probably went wrong (docs/method.md §7).

Three rules read one channel at a time (a jump left after correction, a period disagreement, an
outlier recording); the fourth (docs/method.md §13, ``metrics3d.geodesic_flags``) reads a joint in 3D: its
paper template's rotation lies too far from the recordings beside the same method's
rotation-space template's, and flags the joint's Euler channels.
"""

from __future__ import annotations

import numpy as np

from .methods import methods, short_label
from .metrics3d import geodesic_flags, rotation_channels_by_joint
from .pose_measures import TemplateErrors
from .preprocessing import ChannelStages
from .results import ChannelMetrics, Flag
from .skeleton import Skeleton


def recording_label(index: int) -> str:
    return f"X{index + 1}"


def frame_words(index: int, frame_time: float | None) -> str:
    """A frame as the 3D view's frame label and the plots' frame axis count it (from 1), with its
    time on the plots' seconds axis: "frames 13 and 14 (0.12 s)"."""
    at = f" ({index * frame_time:.2f} s)" if frame_time else ""
    return f"frames {index + 1} and {index + 2}{at}"


def residual_jump_flags(
    channel: str,
    stages: ChannelStages,
    curves: dict[str, np.ndarray],
    tolerance: float,
    frame_time: float | None = None,
) -> list[Flag]:
    """A preprocessed recording, or a template, that still jumps by more than τc between two samples."""
    flags = []
    steps = np.abs(np.diff(stages.rescaled, axis=1))
    worst = steps.max(axis=1) if steps.size else np.zeros(len(stages.rescaled))
    jumping = tuple(int(k) for k in np.flatnonzero(worst > tolerance))
    if jumping:
        k = jumping[0]
        t = int(np.argmax(steps[k]))
        names = ", ".join(recording_label(i) for i in jumping)
        flags.append(
            Flag(
                channel,
                "residual_jump",
                f"{names} still jump{'s' if len(jumping) == 1 else ''} after correction "
                f"({recording_label(k)}: {worst[k]:.0f}° between {frame_words(t, frame_time)}; τc = {tolerance:g}°)",
                jumping,
            )
        )
    for method, curve in curves.items():
        steps = np.abs(np.diff(curve))
        if steps.size and steps.max() > tolerance:
            t = int(np.argmax(steps))
            flags.append(
                Flag(
                    channel,
                    "residual_jump",
                    f"the {short_label(method)} template jumps by {steps[t]:.0f}° between {frame_words(t, frame_time)}",
                    (),
                    method,
                )
            )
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
    return [
        Flag(
            channel,
            "period_disagreement",
            f"{names} lie more than 180° from the group's median in {frames} frame{'s' if frames != 1 else ''} "
            f"after rescaling (largest {distance.max():.0f}°)",
            involved,
        )
    ]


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
            flags.append(
                Flag(
                    channel,
                    "outlier",
                    f"RMSD to the {short_label(method)} template of {names} exceeds {factor:g}× the group median ({median:.1f}°)",
                    bad,
                    method,
                )
            )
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
    frame_time: float | None = None,
) -> list[Flag]:
    return [
        *residual_jump_flags(channel, stages, curves, correction_tolerance, frame_time),
        *period_disagreement_flags(channel, stages),
        *outlier_flags(channel, metrics, outlier_factor, outlier_floor),
    ]


def geodesic_3d_flags(
    pose_errors: dict[str, TemplateErrors], skeleton: Skeleton, channels: list[str], threshold: float
) -> list[Flag]:
    """The fourth rule for each paper template (LA, NA) whose rotation-space twin was measured,
    each by its natural measure; a flagged joint names its channels among ``channels`` (the
    averaged set: a joint outside it is not the paper template's work)."""
    averaged = set(channels)
    joint_channels = [
        (name, tuple(c for c in own if c in averaged)) for name, own in rotation_channels_by_joint(skeleton)
    ]
    flags = []
    for method in (m for m in methods() if m.paper):
        if method.key not in pose_errors or method.twin not in pose_errors:
            continue
        measure = method.natural_measure
        paper, rotation = pose_errors[method.key].by(measure), pose_errors[method.twin].by(measure)
        for found in geodesic_flags(
            method.key, paper.geodesic_per_joint, rotation.geodesic_per_joint, joint_channels, threshold=threshold
        ):
            flags += [Flag(**fields) for fields in found.flag_fields()]
    return flags
