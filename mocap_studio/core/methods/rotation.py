"""What the two rotation-space methods share: one whole-body task, and its output as Euler channels.

LA-rot and NA-rot (docs/method.md §12) average every joint of the skeleton as one rotation, so each plans
one task for the whole body and yields the template's whole motion: every Tait–Bryan joint's
Euler channels back-converted from its quaternion track (``rotations.template_motion``: the
branch nearest the previous frame, unwrapped, starting nearest the reference recording's first
frame so that the channel plots compare like with like), every translation channel averaged
with them. A joint whose rotation channels are not a full Tait–Bryan triple (one or two rotation
channels, a repeated axis) cannot be written back from a rotation: it is averaged per channel as
in the paper, by the paper method of the same family (LA's curve in LA-rot, NA's in NA-rot) when
the channel set averages it, else as the per-frame circular mean (docs/method.md §2); the result says which
joints these are (``GroupResult.per_channel_joints``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..angles import circular_mean
from ..rotations import template_motion
from .base import MethodOutput, Planner, Task

AverageChannel = Callable  # (rescaled (K, L), parameters) -> (curve, variance or None)
AverageBody = Callable  # (pose inputs, parameters) -> (quaternions (L, J, 4), translations (L, P), details)


def whole_body(average_body: AverageBody, average_channel: AverageChannel) -> Planner:
    """A planner of one task that averages the whole body (``average_body``) and the joints that
    are not Tait–Bryan triples per channel (``average_channel``)."""

    def plan(prepared, parameters) -> list[Task]:
        return [Task(tuple(prepared.channels), _run, (average_body, average_channel, prepared, parameters))]

    return plan


def _run(average_body, average_channel, prepared, parameters) -> MethodOutput:
    quaternions, translations, details = average_body(prepared.poses, parameters)
    fallback = _per_channel_columns(prepared, parameters, average_channel)
    skeleton = prepared.skeleton
    motion = template_motion(
        skeleton, quaternions, translations, fallback, start=prepared.sources[parameters.reference].motion[0]
    )
    curves = {c: motion[:, skeleton.channel_index(c)].copy() for c in prepared.channels}
    return MethodOutput(curves, motion=motion, details=details)


def _per_channel_columns(prepared, parameters, average_channel) -> np.ndarray | None:
    """(L, channels) holding the per-channel averages of the joints that are not Tait–Bryan
    triples (zeros elsewhere), or None when every joint is one."""
    joints = prepared.poses.per_channel_joints
    if not joints:
        return None
    skeleton = prepared.skeleton
    fallback = np.zeros((prepared.frames, skeleton.channel_count))
    for joint in joints:
        for column in joint.columns:
            channel = skeleton.channel_names[column]
            if channel in prepared.stages:
                fallback[:, column] = average_channel(prepared.stages[channel].rescaled, parameters)[0]
            else:
                fallback[:, column] = circular_mean(prepared.stack[:, :, column], axis=0)
    return fallback
