"""Continuous takes joined from single repetitions, with the frames each repetition occupies.

A lab cuts a continuous take into one file per repetition in one of two ways, and each has its join:

- **Consecutive cuts** (:func:`join_consecutive`): the last frame of one file is the first frame
  of the next, every channel equal. Joined in order with each shared frame once, the files give
  back the take exactly, and the cuts are known to the frame.
- **Cuts with gaps** (:func:`join_with_blends`): the files leave out what lay between the
  repetitions (the return to the guard after a block), so consecutive files end and start in
  different poses. Between two of them the join holds the last frame still for a moment, then
  moves to the next file's first pose along the shortest rotation of every joint (slerp) with
  smoothstep timing, so the body slows to rest at both ends as a real return does; the move
  lasts as long as the largest joint turn takes at a steady angular speed (within bounds). The
  repetitions' own frames are kept unchanged; the hold and the move are frames of no repetition.
  Where two of the files do share their boundary frame (a lab's cuts may mix both ways), they
  are joined as consecutive cuts.

``JoinedTake.cuts`` gives every repetition's (first, last) frame in the take, inclusive and
counted from 0; in a consecutive join the last frame of one is the first of the next.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..angles import wrap
from ..quaternions import geodesic_angle
from ..recording import Recording
from ..rotations import joint_quaternions, quaternion_to_euler, rotation_joints, slerp, translation_columns

__all__ = ["JoinedTake", "join_consecutive", "join_with_blends", "shares_boundary"]

HOLD_SECONDS = 0.1  # the last pose held before the return starts
RETURN_DEGREES_PER_SECOND = 250.0  # the largest joint turn of a return, at this steady speed
RETURN_SECONDS = (0.15, 1.0)  # a return never shorter, never longer


@dataclass(frozen=True)
class JoinedTake:
    recording: Recording
    cuts: tuple[tuple[int, int], ...]  # (first, last) frame of each source repetition, inclusive

    @property
    def boundaries(self) -> list[int]:
        """Every repetition's first and last frame, in order (a shared frame twice)."""
        return [frame for cut in self.cuts for frame in cut]


def shares_boundary(before: Recording, after: Recording) -> bool:
    """Whether ``after`` starts on the frame ``before`` ends with, every channel equal."""
    return before.frames > 0 and after.frames > 0 and np.array_equal(before.motion[-1], after.motion[0])


def _check_same_skeleton(recordings: Sequence[Recording]) -> None:
    if not recordings:
        raise ValueError("no recordings to join")
    first = recordings[0]
    for recording in recordings[1:]:
        difference = first.skeleton.first_difference(recording.skeleton)
        if difference is not None:
            raise ValueError(f"{recording.name} has another skeleton than {first.name}: {difference}")
        if recording.frame_time != first.frame_time:
            raise ValueError(f"{recording.name} has frame time {recording.frame_time}, {first.name} {first.frame_time}")


def join_consecutive(recordings: Sequence[Recording]) -> JoinedTake:
    """The take that consecutive cuts came from: each shared boundary frame once."""
    recordings = list(recordings)
    _check_same_skeleton(recordings)
    for before, after in zip(recordings, recordings[1:]):
        if not shares_boundary(before, after):
            raise ValueError(f"{after.name} does not start on the last frame of {before.name}")
    parts, cuts, start = [recordings[0].motion], [(0, recordings[0].frames - 1)], recordings[0].frames - 1
    for recording in recordings[1:]:
        parts.append(recording.motion[1:])
        cuts.append((start, start + recording.frames - 1))
        start += recording.frames - 1
    take = Recording(recordings[0].skeleton, recordings[0].frame_time, np.concatenate(parts))
    return JoinedTake(take, tuple(cuts))


def _return_frames(
    quaternions: tuple[np.ndarray, np.ndarray], frame_time: float, speed: float, bounds: tuple[float, float]
) -> int:
    largest = float(geodesic_angle(quaternions[0], quaternions[1]).max(initial=0.0))  # degrees
    seconds = min(max(largest / speed, bounds[0]), bounds[1])
    return max(1, int(round(seconds / frame_time)))


def _move(recording: Recording, before: np.ndarray, after: np.ndarray, frames: int) -> np.ndarray:
    """``frames`` motion rows strictly between two rows: slerp per joint, smoothstep timing."""
    skeleton = recording.skeleton
    u = np.arange(1, frames + 1) / (frames + 1)
    s = u * u * (3.0 - 2.0 * u)  # smoothstep: at rest at both ends
    ends = joint_quaternions(skeleton, np.stack([before, after]))
    out = before + s[:, None] * wrap(after - before)  # the shortest arc, channel by channel
    translations = translation_columns(skeleton)
    out[:, translations] = before[translations] + s[:, None] * (after[translations] - before[translations])
    joints = [j for j in rotation_joints(skeleton) if j.tait_bryan]
    if joints:
        q = slerp(ends[0][[j.index for j in joints]], ends[1][[j.index for j in joints]], s[:, None])
        start = np.array([[before[c] for c in j.columns] for j in joints])
        euler = quaternion_to_euler(q, [j.order for j in joints], unwrapped=False, start=start)
        for k, joint in enumerate(joints):
            out[:, list(joint.columns)] = euler[:, k]
    return out


def join_with_blends(
    recordings: Sequence[Recording],
    *,
    hold_seconds: float = HOLD_SECONDS,
    return_speed: float = RETURN_DEGREES_PER_SECOND,
    return_seconds: tuple[float, float] = RETURN_SECONDS,
    lead_seconds: float = 0.0,
    noise: tuple[np.random.Generator, float] | None = None,
) -> JoinedTake:
    """A take of repetitions cut with gaps: between two, a hold of the last pose and a return to
    the next first pose, or nothing where they share their boundary frame (module docstring); ``lead_seconds`` of the first and last pose held
    before the first and after the last repetition. ``noise``: (generator, degrees) of sensor
    noise added to the rotation channels of the frames that are not the repetitions' own."""
    recordings = list(recordings)
    _check_same_skeleton(recordings)
    first = recordings[0]
    dt = first.frame_time
    hold = max(0, int(round(hold_seconds / dt)))
    lead = max(0, int(round(lead_seconds / dt)))
    rotation = np.array([name.rsplit(".", 1)[1].startswith("R") for name in first.channel_names])

    def with_noise(rows: np.ndarray) -> np.ndarray:
        if noise is None or not len(rows):
            return rows
        rng, degrees = noise
        return np.where(rotation, wrap(rows + rng.normal(0.0, degrees, rows.shape)), rows)

    parts = [with_noise(np.repeat(first.motion[:1], lead, axis=0))]
    cuts, at = [], lead
    for k, recording in enumerate(recordings):
        shared = k > 0 and shares_boundary(recordings[k - 1], recording)
        parts.append(recording.motion[1:] if shared else recording.motion)
        at -= 1 if shared else 0
        cuts.append((at, at + recording.frames - 1))
        at += recording.frames
        if k + 1 < len(recordings) and not shares_boundary(recording, recordings[k + 1]):
            before, after = recording.motion[-1], recordings[k + 1].motion[0]
            ends = joint_quaternions(first.skeleton, np.stack([before, after]))
            frames = _return_frames((ends[0], ends[1]), dt, return_speed, return_seconds)
            between = np.concatenate([np.repeat(before[None], hold, axis=0), _move(first, before, after, frames)])
            parts.append(with_noise(between))
            at += len(between)
    parts.append(with_noise(np.repeat(recordings[-1].motion[-1:], lead, axis=0)))
    return JoinedTake(Recording(first.skeleton, dt, np.concatenate(parts)), tuple(cuts))
