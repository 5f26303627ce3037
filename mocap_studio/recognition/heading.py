"""Segment directions in the pelvis's heading frame: posture free of Euler angles and of the room.

The heading frame of a frame: *up* is the world axis nearest the trunk over the recording (BVH
files are Y-up by habit, not by rule; Bandai Namco's rest pose lies along +X and its rotations
stand it up), *right* is the pelvis's right_hip − left_hip with its vertical part removed, and
*forward* = up × right. A segment's direction (its unit vector from the upper point to the lower)
written in that frame does not change when the athlete stands elsewhere or faces another wall,
and it is one vector per segment however the producer wrote the rotations (no Euler branch, no
wrap-around, no rest-pose convention): two producers' skeletons give comparable numbers.

What the heading frame deliberately keeps: the trunk's lean (a bow), a limb's height (a kick),
which way a limb points relative to where the pelvis faces (a side kick against a front kick).
"""

from __future__ import annotations

import numpy as np

LEG_SEGMENTS = (
    ("hips", "chest"),
    ("left_hip", "left_knee"),
    ("left_knee", "left_ankle"),
    ("right_hip", "right_knee"),
    ("right_knee", "right_ankle"),
)
ARM_SEGMENTS = (
    ("neck", "head"),
    ("left_shoulder", "left_elbow"),
    ("left_elbow", "left_wrist"),
    ("right_shoulder", "right_elbow"),
    ("right_elbow", "right_wrist"),
)
BODY_SEGMENTS = LEG_SEGMENTS + ARM_SEGMENTS
HEADING_ROLES = ("hips", "chest", "left_hip", "right_hip")


def roles_of(segments) -> tuple[str, ...]:
    out: list[str] = [r for r in HEADING_ROLES]
    for a, b in segments:
        out += [r for r in (a, b) if r not in out]
    return tuple(out)


def _unit(v: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(norm > 0, norm, 1.0)


def up_axis(points: dict[str, np.ndarray]) -> np.ndarray:
    """The signed world axis (3,) nearest the mean trunk direction hips → chest."""
    trunk = np.mean(_unit(points["chest"] - points["hips"]), axis=0)
    axis = int(np.argmax(np.abs(trunk)))
    out = np.zeros(3)
    out[axis] = 1.0 if trunk[axis] >= 0 else -1.0
    return out


def heading_frames(points: dict[str, np.ndarray], up: np.ndarray | None = None) -> np.ndarray:
    """(F, 3, 3): rows right, forward, up of each frame's heading frame.

    Where the pelvis stands on end (its right–left line vertical), the heading of the last
    frame that had one is kept; with none at all, the first frame's is the world's.
    """
    up = up_axis(points) if up is None else up
    right = points["right_hip"] - points["left_hip"]
    right = right - np.outer(right @ up, up)
    norm = np.linalg.norm(right, axis=1)
    usable = norm > 1e-6 * max(float(norm.max(initial=0.0)), 1e-12)
    if not usable.any():
        right = np.broadcast_to(np.roll(up, 1), right.shape).copy()
    else:
        last = np.maximum.accumulate(np.where(usable, np.arange(len(norm)), -1))
        last[last < 0] = int(np.argmax(usable))
        right = right[last] / norm[last, None]
    forward = np.cross(up, right)
    return np.stack([right, forward, np.broadcast_to(up, right.shape)], axis=1)


def segment_directions(points: dict[str, np.ndarray], segments, frames: np.ndarray) -> np.ndarray:
    """(F, 3·S): each segment's unit vector (upper → lower point) in the heading frame."""
    parts = [np.einsum("fij,fj->fi", frames, _unit(points[b] - points[a])) for a, b in segments]
    return np.concatenate(parts, axis=1)


def body_scale(points: dict[str, np.ndarray]) -> float:
    """Median leg length (hip → knee → ankle, mean of both legs): the unit of pelvis travel."""
    lengths = []
    for side in ("left", "right"):
        thigh = np.linalg.norm(points[f"{side}_knee"] - points[f"{side}_hip"], axis=1)
        shin = np.linalg.norm(points[f"{side}_ankle"] - points[f"{side}_knee"], axis=1)
        lengths.append(np.median(thigh + shin))
    scale = float(np.mean(lengths))
    return scale if scale > 0 else 1.0


def pelvis_motion(points: dict[str, np.ndarray], frames: np.ndarray, frame_time: float) -> np.ndarray:
    """(F, 4): the pelvis's velocity in its heading frame (leg lengths per second: right,
    forward, up) and its turning rate about up (radians per second, positive = to the left)."""
    if len(frames) < 2:
        return np.zeros((len(frames), 4))
    velocity = np.gradient(points["hips"], frame_time, axis=0) / body_scale(points)
    local = np.einsum("fij,fj->fi", frames, velocity)
    up = frames[0, 2]
    forward = frames[:, 1]
    reference = frames[0, 0]  # a fixed horizontal axis to measure the heading from
    heading = np.unwrap(np.arctan2(np.cross(reference, forward) @ up, forward @ reference))
    turning = np.gradient(heading, frame_time)
    return np.column_stack([local, turning])
