"""The majority of a group's recordings decides its skeleton and its frame time.

A group of ten karate takes and two walks of another skeleton is a group of karate takes with two
files that do not belong, whatever their names; a group of 100 Hz kicks with one 30 Hz take is a
100 Hz group. The recordings of another skeleton cannot be averaged with the others: they are the
group's bad files. A recording of another frame time can: its frames are picked at the group's
rate by time (as the averaging's own time normalisation picks them, nearest frame, no blending of
angles), so the template lasts as long as the motion. Either way the outliers are named, in one
line. A tie goes to the recordings listed first.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .recording import Recording

NAMES_IN_A_LINE = 5  # outliers named in one line; more are counted


def skeleton_clusters(recordings: Sequence[Recording]) -> list[list[int]]:
    """Indices of the recordings of each distinct skeleton, the majority's first (ties: in order)."""
    clusters: list[list[int]] = []
    for i, recording in enumerate(recordings):
        for cluster in clusters:
            if recordings[cluster[0]].skeleton.first_difference(recording.skeleton) is None:
                cluster.append(i)
                break
        else:
            clusters.append([i])
    return sorted(clusters, key=lambda c: (-len(c), c[0]))


def frame_time_clusters(frame_times: Sequence[float]) -> list[list[int]]:
    """Indices of the recordings of each frame time (equal to a millionth), the majority's first."""
    clusters: list[list[int]] = []
    for i, value in enumerate(frame_times):
        for cluster in clusters:
            if math.isclose(frame_times[cluster[0]], value, rel_tol=1e-6):
                cluster.append(i)
                break
        else:
            clusters.append([i])
    return sorted(clusters, key=lambda c: (-len(c), c[0]))


def majority_frame_time(recordings: Sequence[Recording]) -> float:
    return recordings[frame_time_clusters([r.frame_time for r in recordings])[0][0]].frame_time


def at_frame_time(recording: Recording, frame_time: float) -> Recording:
    """The recording with its frames picked at ``frame_time`` by time (itself when it has it)."""
    if math.isclose(recording.frame_time, frame_time, rel_tol=1e-6):
        return recording
    frames = max(1, round(recording.frames * recording.frame_time / frame_time))
    if frames == 1 or recording.frames == 1:
        picked = np.zeros(frames, dtype=np.int64)
    else:
        picked = np.rint(np.arange(frames) * (recording.frames - 1) / (frames - 1)).astype(np.int64)
    return recording.with_motion(recording.motion[picked], frame_time=frame_time)


def hertz(frame_time: float) -> str:
    return f"{1.0 / frame_time:.4g} Hz"


def named(names: Sequence[str]) -> str:
    shown = ", ".join(names[:NAMES_IN_A_LINE])
    more = len(names) - NAMES_IN_A_LINE
    return shown + (f" and {more} more" if more > 0 else "")


def skeleton_outlier_line(outliers: Sequence[str], total: int) -> str:
    return (
        f"{len(outliers)} of {total} recordings have another skeleton than the other "
        f"{total - len(outliers)} and are left out: {named(outliers)}"
    )


def frame_time_outlier_line(recordings: Sequence[Recording], names: Sequence[str]) -> str | None:
    """One line naming the recordings whose frame time is not the majority's, or None."""
    clusters = frame_time_clusters([r.frame_time for r in recordings])
    if len(clusters) < 2:
        return None
    majority = recordings[clusters[0][0]].frame_time
    outliers = sorted(i for cluster in clusters[1:] for i in cluster)
    listed = [f"{names[i]} ({hertz(recordings[i].frame_time)})" for i in outliers]
    return (
        f"{len(outliers)} of {len(recordings)} recordings have another frame time than the other "
        f"{len(recordings) - len(outliers)} ({majority:g} s, {hertz(majority)}): {named(listed)}; "
        f"their frames are picked at {hertz(majority)}, the group's rate"
    )
