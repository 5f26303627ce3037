"""How far, and which way, a repetition's joint departs from the template's at a pair of frames.

A departure is the joint's *own*: the repetition's rotation of that joint put into the
template's pose, everything above it as the template holds it. So a spine leaning back is said
once, at the spine, and not again at every joint it carries along. Per kind of joint
(``anatomy``):

- **bend**: the flexion angle, 180° − the angle between the segment above the joint (back
  towards its parent) and the segment below it; the departure is the repetition's minus the
  template's (positive: more bent);
- **direction**: the angle between the template's segment and the repetition's segment, both
  hanging from the template's parent; which way it moved is the difference of the two unit
  vectors in the template's heading frame (right, forward, up: ``recognition/heading.py``);
- **pelvis**: the whole body's orientation: its *turn*, the signed angle about the vertical
  from the template's right–left hip line to the repetition's (positive: to the left), counted
  from how the repetition faced at its start (``facing_as_the_template``), and its *tilt*, the
  angle between the two pelvis segments (towards the spine), each in its own heading frame, so a
  turn is not also a tilt. Its size is the larger of the two.

Every array here is over pairs of frames (template frame ``ti[p]``, repetition frame ``rj[p]``)
and joints at once; nothing loops over frames.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..core.quaternions import quaternion_to_matrix
from ..recognition.heading import heading_frames, up_axis
from .anatomy import Body

__all__ = ["Departures", "Posture", "departures", "departures_within", "facing_as_the_template", "posture"]


@dataclass(frozen=True)
class Posture:
    """What departures read of one pose sequence of F frames and J joints."""

    world: np.ndarray  # (F, J, 3, 3) world rotation of each joint (root at the origin)
    segment: np.ndarray  # (F, J, 3) each joint's segment in its parent's frame (zero where it has none)
    flexion: np.ndarray  # (F, J) degrees for the hinge joints, NaN elsewhere
    pelvis_segment: np.ndarray  # (F, 3) the pelvis's segment in its heading frame (the world's without one)
    right: np.ndarray | None  # (F, 3) right hip − left hip with its vertical part removed
    heading: np.ndarray | None  # (F, 3, 3) rows right, forward, up
    to_heading: np.ndarray | None  # (F, J, 3, 3) from each joint's parent frame to the heading frame
    facing: float = 0.0  # degrees about the vertical the pelvis turn is counted from (a repetition's start)

    @property
    def frames(self) -> int:
        return self.world.shape[0]


def _world(local: np.ndarray, parents: np.ndarray) -> np.ndarray:
    world = np.empty_like(local)
    for j, p in enumerate(parents):  # parents come first: one batched product per joint
        world[:, j] = local[:, j] if p < 0 else world[:, p] @ local[:, j]
    return world


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b along the last axis (np.cross's axis handling costs more than the products here)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _rotate(matrices: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """matrices (..., 3, 3) times vectors (..., 3), broadcast."""
    return np.matmul(matrices, vectors[..., None])[..., 0]


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Degrees between vectors along the last axis (atan2: exact near 0° and 180°)."""
    return np.degrees(np.arctan2(np.linalg.norm(_cross(a, b), axis=-1), np.sum(a * b, axis=-1)))


def posture(quaternions: np.ndarray, positions: np.ndarray, body: Body, up: np.ndarray | None = None) -> Posture:
    """quaternions (F, J, 4) local joint rotations, positions (F, J, 3) their root-relative
    positions; ``up``: the vertical to use (the template's, so that two postures share it)."""
    local = quaternion_to_matrix(quaternions)
    world = _world(local, body.parents)
    segments = np.stack([j.segment if j.segment is not None else np.zeros(3) for j in body.joints])
    segment = _rotate(local, segments)
    flexion = np.full(segment.shape[:2], np.nan)
    hinges = body.of("bend")
    if hinges:
        above = -body.offsets[hinges]  # back up the segment above, in the parent's frame
        flexion[:, hinges] = 180.0 - _angle(np.broadcast_to(above, segment[:, hinges].shape), segment[:, hinges])
    pelvis = body.joints[body.pelvis]
    pelvis_segment = _rotate(world[:, body.pelvis], pelvis.segment if pelvis.kind == "pelvis" else np.zeros(3))
    if body.heading is None:
        return Posture(world, segment, flexion, pelvis_segment, None, None, None)
    points = {role: positions[:, j] for role, j in body.heading.items()}
    frames = heading_frames(points, up_axis(points) if up is None else up)
    parent_world = world[:, np.maximum(body.parents, 0)]
    parent_world[:, body.parents < 0] = np.eye(3)
    to_heading = np.matmul(frames[:, None], parent_world)
    return Posture(world, segment, flexion, _rotate(frames, pelvis_segment), frames[:, 0], frames, to_heading)


def _turn(template: Posture, repetition: Posture, ti: np.ndarray, rj: np.ndarray) -> np.ndarray:
    """Signed degrees about the template's vertical from its hip line to the repetition's."""
    right_t, right_r, up = template.right[ti], repetition.right[rj], template.heading[ti, 2]
    return np.degrees(np.arctan2(np.sum(_cross(right_t, right_r) * up, axis=-1), np.sum(right_t * right_r, axis=-1)))


def facing_as_the_template(repetition: Posture, template: Posture, matched: np.ndarray, frames: int) -> Posture:
    """The repetition with its pelvis turn counted from how it faces the template over the
    template's first ``frames`` frames (the circular mean there): facing another wall is no
    fault; turning differently during the technique is."""
    if template.heading is None or repetition.right is None:
        return repetition
    opening = np.arange(min(max(frames, 1), len(matched)))
    offset = np.radians(_turn(template, repetition, opening, matched[opening]))
    return replace(repetition, facing=float(np.degrees(np.angle(np.exp(1j * offset).mean()))))


@dataclass(frozen=True)
class Departures:
    """Departures of a repetition from the template at pairs of frames (shape ``...``), per joint."""

    degrees: np.ndarray  # (..., J) size: |flexion difference|, segment angle, pelvis max(turn, tilt); NaN if unreported
    flexion: np.ndarray  # (..., J) signed flexion difference (bend joints), NaN elsewhere
    towards: np.ndarray | None  # (..., J, 3) where the segment went: right, forward, up components
    turn: np.ndarray | None  # (...) pelvis turn about the vertical, degrees, positive to the left
    tilt: np.ndarray  # (...) pelvis tilt, degrees
    frames: np.ndarray  # (..., J) the repetition frame each joint's departure is read at


def departures(template: Posture, repetition: Posture, ti: np.ndarray, rj: np.ndarray, body: Body) -> Departures:
    """Every joint's departure at the pairs (template frame ti[n], repetition frame rj[..., n]):
    ti (n,), rj (n,) or (s, n) — the template's side is read once and shared by every row of rj."""
    ti, rj = np.asarray(ti, dtype=np.intp), np.asarray(rj, dtype=np.intp)
    seg_t, seg_r = template.segment[ti], repetition.segment[rj]
    degrees = np.full(seg_r.shape[:-1], np.nan)
    directions = body.of("direction")
    degrees[..., directions] = _angle(seg_t[:, directions], seg_r[..., directions, :])
    flexion = repetition.flexion[rj] - template.flexion[ti]
    hinges = body.of("bend")
    degrees[..., hinges] = np.abs(flexion[..., hinges])
    frames = np.broadcast_to(rj[..., None], degrees.shape)
    towards = None
    if template.to_heading is not None:
        towards = _rotate(template.to_heading[ti], seg_r - seg_t)
    pelvis_t, pelvis_r = template.pelvis_segment[ti], repetition.pelvis_segment[rj]
    tilt = _angle(pelvis_t, pelvis_r)
    turn = None
    if body.joints[body.pelvis].kind != "pelvis":
        return Departures(degrees, flexion, towards, turn, tilt, frames)
    if template.heading is not None:
        turn = (_turn(template, repetition, ti, rj) - repetition.facing + 180.0) % 360.0 - 180.0
        towards[..., body.pelvis, :] = pelvis_r - pelvis_t
    degrees[..., body.pelvis] = tilt if turn is None else np.maximum(tilt, np.abs(turn))
    return Departures(degrees, flexion, towards, turn, tilt, frames)


def departures_within(
    template: Posture, repetition: Posture, matched: np.ndarray, body: Body, tolerance: int
) -> Departures:
    """Per template frame and joint, the smallest departure from the repetition within
    ±``tolerance`` frames of its aligned frame ``matched`` (L,): a posture the template held a
    moment earlier or later is not a fault, however fast the joint moves there."""
    shifts = np.arange(-tolerance, tolerance + 1)
    rj = np.clip(matched[None, :] + shifts[:, None], 0, repetition.frames - 1)
    every = departures(template, repetition, np.arange(len(matched)), rj, body)
    best = np.argmin(np.where(np.isnan(every.degrees), np.inf, every.degrees), axis=0)[None]  # (1, L, J)

    def pick(values: np.ndarray) -> np.ndarray:  # (S, L, J[, 3]) -> (L, J[, 3]) at each joint's best shift
        index = best if values.ndim == 3 else best[..., None]
        return np.take_along_axis(values, index, axis=0)[0]

    pelvis = best[0, :, body.pelvis]
    frame_index = np.arange(len(matched))
    return Departures(
        pick(every.degrees),
        pick(every.flexion),
        None if every.towards is None else pick(every.towards),
        None if every.turn is None else every.turn[pelvis, frame_index],
        every.tilt[pelvis, frame_index],
        pick(np.ascontiguousarray(every.frames)),
    )
