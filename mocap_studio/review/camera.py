"""Where a camera preset puts the 3D view's camera, as model code (napari's ``reset_view``).

Front faces the performers from a little above (so the back row shows over the templates), side
looks from their left, top looks down with their front at the bottom of the picture. The camera
stands just far enough away that every point of the take, labels included, fits the view at the
given vertical view angle and aspect ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from .scene import UP, ReviewScene


class CameraPreset(StrEnum):
    """A preset frames the whole scene from the front, side or top; FREE is wherever the user orbited to."""

    FRONT = "front"
    SIDE = "side"
    TOP = "top"
    FREE = "free"


FRAMED_PRESETS = (CameraPreset.FRONT, CameraPreset.SIDE, CameraPreset.TOP)
MARGIN = 1.08  # a little air around the scene
FRAMING_SAMPLES = 40  # frames of the take looked at (every few frames is enough to frame it)


@dataclass(frozen=True)
class CameraPose:
    position: tuple[float, float, float]
    focal_point: tuple[float, float, float]
    up: tuple[float, float, float]


def preset_axes(scene: ReviewScene, preset: CameraPreset) -> tuple[np.ndarray, np.ndarray]:
    """(unit direction from the scene to the camera, unit up) of a preset."""
    forward, across = scene.facing, scene.across
    if preset == CameraPreset.FRONT:
        direction, up = forward + 0.42 * UP, UP
    elif preset == CameraPreset.SIDE:
        direction, up = across + 0.2 * UP, UP
    elif preset == CameraPreset.TOP:
        direction, up = UP, -forward
    else:
        framed = ", ".join(p.value for p in FRAMED_PRESETS)
        raise ValueError(f"a camera preset to frame is one of {framed}, got {preset!r}")
    direction = direction / np.linalg.norm(direction)
    up = up - (up @ direction) * direction
    return direction, up / np.linalg.norm(up)


def framing_points(scene: ReviewScene) -> np.ndarray:
    """Every skeleton's points every few frames, and the labels above the heads."""
    step = max(1, scene.frames // FRAMING_SAMPLES)
    return np.concatenate(
        [s.track(step=step).reshape(-1, 3) for s in scene.skeletons]
        + [np.array([s.label_position() for s in scene.skeletons])]
    )


def frame_scene(scene: ReviewScene, preset: CameraPreset, *, view_angle: float, aspect: float) -> CameraPose:
    """The camera of ``preset`` that shows the whole take (``view_angle``: vertical, degrees;
    ``aspect``: the viewport's width / height)."""
    direction, up = preset_axes(scene, preset)
    right = -np.cross(direction, up)
    points = framing_points(scene)
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    rel = points - centre
    half_width, half_height = np.abs(rel @ right).max(), np.abs(rel @ up).max()
    half_depth = np.abs(rel @ direction).max()
    tan_half = math.tan(math.radians(view_angle) / 2)
    distance = MARGIN * max(half_height / tan_half, half_width / (tan_half * max(aspect, 1e-6))) + half_depth
    return CameraPose(tuple(centre + distance * direction), tuple(centre), tuple(up))
