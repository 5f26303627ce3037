"""What is measured on a body per frame, before any smoothing: the feature bases.

- ``angles``: the paper's twelve thigh and shin angles against the body's own axes (docs/method.md §10,
  :mod:`.features`); only the legs, in degrees.
- ``legs``: the directions of the trunk, thighs and shins in the pelvis's heading frame
  (:mod:`.heading`); unit vectors, 15 numbers.
- ``body``: the whole body for techniques that are not kicks: ``legs`` plus the head and both
  upper arms and forearms (30 numbers), and the pelvis's travel and turning in its heading frame
  (4 numbers), so that a block is told from a punch and a walk from a walk backwards. Travel is
  motion, not posture: centring and rates of change leave it alone.

A base names the roles it needs (:mod:`.roles`) and says whether it is unchanged by every rigid
motion of the body (then averaging may leave out the rotation of the joint above all its points).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .features import PAPER_ROLES, angles_from_points
from .heading import BODY_SEGMENTS, LEG_SEGMENTS, heading_frames, pelvis_motion, roles_of, segment_directions

# Pelvis travel (leg lengths per second) beside unit vectors: a walk is 1–2 leg lengths a second,
# and ×4 lets the direction of travel (forward, back, sideways) outweigh how the arms swing in
# this or that style (chosen on Bandai Namco's ten actions, leave-one-style-out with the nearest
# recording and directions alone: ×0 62%, ×1 77%, ×4 80%). Turning is a rate of change like the
# posture rates: ×0.2 per second is the ×6 per frame those get at 30 frames a second.
TRAVEL_WEIGHT = 4.0
TURNING_WEIGHT = 0.2
MOTION_WEIGHTS = np.array([TRAVEL_WEIGHT] * 3 + [TURNING_WEIGHT])


@dataclass(frozen=True)
class FeatureBase:
    name: str
    description: str
    roles: tuple[str, ...]
    rigid_invariant: bool
    compute: Callable[[dict, float], np.ndarray]  # (role points, frame time) -> (frames, D)
    motion_columns: int = 0  # the last columns measure travel, not posture: never centred

    @property
    def purpose(self) -> str:
        return f"the {self.name!r} features"


def _angles(points: dict, frame_time: float) -> np.ndarray:
    return angles_from_points(points)


def _legs(points: dict, frame_time: float) -> np.ndarray:
    return segment_directions(points, LEG_SEGMENTS, heading_frames(points))


def _body(points: dict, frame_time: float) -> np.ndarray:
    frames = heading_frames(points)
    motion = pelvis_motion(points, frames, frame_time) * MOTION_WEIGHTS
    return np.hstack([segment_directions(points, BODY_SEGMENTS, frames), motion])


BASES = {
    "angles": FeatureBase("angles", "the paper's twelve thigh and shin angles (degrees)", PAPER_ROLES, True, _angles),
    "legs": FeatureBase(
        "legs", "trunk, thigh and shin directions in the pelvis's heading frame", roles_of(LEG_SEGMENTS), False, _legs
    ),
    "body": FeatureBase(
        "body",
        "trunk, head, arm and leg directions in the pelvis's heading frame, pelvis travel and turning",
        roles_of(BODY_SEGMENTS),
        False,
        _body,
        motion_columns=4,
    ),
}
