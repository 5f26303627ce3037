"""What the compare view draws, without drawing it: two aligned stick figures and their colours.

The student's recording sets the clock; at recording frame i the template shows its aligned frame
warp[i]. Each skeleton is projected onto a vertical plane (BVH: Y up) seen from the front of
that body or from its side (each from the way it faces at its first frame, so two takes
recorded facing different walls are still seen alike), and they stand next to each other,
template on the left. Every point of
the student's skeleton gets the deviation of its joint at that frame (End Sites and joints
outside the reported set get NaN, drawn neutral).

Qt-free, so that it is tested without a screen; ``mocap_studio.gui.compare_view`` only paints it.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from ..core.kinematics import Pose, forward_kinematics
from ..core.recording import Recording
from .compare import Comparison, compare_recordings


class Viewpoint(StrEnum):
    """Where the two figures are seen from: facing them, or from their side."""

    FRONT = "front"
    SIDE = "side"


GAP = 0.35  # space between the two figures, in body heights


def facing_direction(pose: Pose) -> np.ndarray:
    """Horizontal unit vector the body faces at its first frame (the thighs' left-right axis
    turned by 90° about Y). Falls back to +Z, the suit's facing, when the thighs are missing."""
    names = list(pose.names)
    if "LeftThigh" in names and "RightThigh" in names:
        across = pose.positions[0, names.index("LeftThigh")] - pose.positions[0, names.index("RightThigh")]
        forward = np.array([-across[2], 0.0, across[0]])  # left × up
        norm = np.linalg.norm(forward)
        if norm > 1e-9:
            return forward / norm
    return np.array([0.0, 0.0, 1.0])


def projection_axes(pose: Pose, view: Viewpoint) -> tuple[np.ndarray, np.ndarray]:
    """(horizontal, vertical) unit axes of the drawing plane seen from ``view``."""
    view = Viewpoint(view)
    forward = facing_direction(pose)
    up = np.array([0.0, 1.0, 0.0])
    right = np.cross(forward, up)  # the viewer's right when facing the body
    horizontal = -right if view is Viewpoint.FRONT else forward
    return horizontal, up


@dataclass
class CompareScene:
    comparison: Comparison
    template: Recording
    recording: Recording
    view: Viewpoint = Viewpoint.FRONT

    def __post_init__(self):
        self.template_pose = forward_kinematics(self.template.skeleton, self.template.motion)
        self.student_pose = forward_kinematics(self.recording.skeleton, self.recording.motion)
        self.bones = self.student_pose.bones
        self.set_view(self.view)
        names = list(self.student_pose.names)
        self._point_columns = np.array(
            [self.comparison.joints.index(n) if n in self.comparison.joints else -1 for n in names]
        )
        self.limits = (0.0, max(10.0, float(np.percentile(self.comparison.deviation, 99))))

    @classmethod
    def build(
        cls, template: Recording, recording: Recording, view: Viewpoint = Viewpoint.FRONT, **options
    ) -> CompareScene:
        return cls(compare_recordings(template, recording, **options), template, recording, view)

    @property
    def frames(self) -> int:
        return self.recording.frames

    def set_view(self, view: Viewpoint) -> None:
        self.view = view = Viewpoint(view)
        self._template_axes = projection_axes(self.template_pose, view)
        self._student_axes = projection_axes(self.student_pose, view)
        template = self._project(self.template_pose.positions, self._template_axes)
        student = self._project(self.student_pose.positions, self._student_axes)
        both = np.concatenate([template.reshape(-1, 2), student.reshape(-1, 2)])
        height = float(np.ptp(both[:, 1])) or 1.0
        t_x, s_x = template[..., 0], student[..., 0]
        # constant shifts over the whole take, so the figures never overlap however they move
        self._template_shift = np.array([-t_x.max() - GAP * height / 2, 0.0])
        self._student_shift = np.array([-s_x.min() + GAP * height / 2, 0.0])
        floor = float(both[:, 1].min())
        self._template_shift[1] = self._student_shift[1] = -floor
        self._place_in_space()

    def _place_in_space(self) -> None:
        """Where the 3D figures stand: the student on its first-frame root (horizontally), the
        template turned about Y to face the same way and moved beside it, clear of it over the
        whole take, on the viewer's left (as in the 2D drawing)."""
        up = np.array([0.0, 1.0, 0.0])
        f_s, f_t = facing_direction(self.student_pose), facing_direction(self.template_pose)
        angle = np.arctan2(np.dot(np.cross(f_t, f_s), up), np.dot(f_t, f_s))
        c, s = np.cos(angle), np.sin(angle)
        self._template_turn = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        root_s = self.student_pose.positions[0, 0] * np.array([1.0, 0.0, 1.0])
        root_t = self.template_pose.positions[0, 0] * np.array([1.0, 0.0, 1.0])
        self._student_origin = root_s
        self._template_origin = root_t
        student = self.student_pose.positions - root_s
        template = (self.template_pose.positions - root_t) @ self._template_turn.T
        self.forward = f_s
        self.right = np.cross(f_s, up)
        axis = self.right if self.view is Viewpoint.FRONT else -f_s
        height = float(np.ptp(np.concatenate([student[..., 1].ravel(), template[..., 1].ravel()]))) or 1.0
        gap = GAP * height
        shift = float((student @ axis).max() - (template @ axis).min()) + gap
        self._template_offset = axis * shift
        floor = min(float(student[..., 1].min()), float(template[..., 1].min()))
        self._floor = np.array([0.0, floor, 0.0])

    def placed_template(self, frame: int) -> np.ndarray:
        """(P, 3) the template in the 3D scene at the frame aligned with recording frame ``frame``."""
        positions = self.template_pose.positions[self.template_frame(frame)] - self._template_origin
        return positions @ self._template_turn.T + self._template_offset - self._floor

    def placed_student(self, frame: int) -> np.ndarray:
        return self.student_pose.positions[frame] - self._student_origin - self._floor

    def space_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        frames = range(self.frames)
        points = np.concatenate([np.concatenate([self.placed_template(f), self.placed_student(f)]) for f in frames])
        return points.min(axis=0), points.max(axis=0)

    @staticmethod
    def _project(positions: np.ndarray, axes) -> np.ndarray:
        horizontal, vertical = axes
        return np.stack([positions @ horizontal, positions @ vertical], axis=-1)

    def template_frame(self, frame: int) -> int:
        return int(self.comparison.warp[frame])

    def template_points(self, frame: int) -> np.ndarray:
        """(P, 2) the template at the frame aligned with recording frame ``frame``."""
        positions = self.template_pose.positions[self.template_frame(frame)]
        return self._project(positions, self._template_axes) + self._template_shift

    def student_points(self, frame: int) -> np.ndarray:
        return self._project(self.student_pose.positions[frame], self._student_axes) + self._student_shift

    def point_deviation(self, frame: int) -> np.ndarray:
        """(P,) deviation of each student point's joint at ``frame``; NaN where not measured."""
        values = np.full(len(self._point_columns), np.nan)
        measured = self._point_columns >= 0
        values[measured] = self.comparison.deviation[frame, self._point_columns[measured]]
        return values

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        points = np.concatenate(
            [
                self._project(self.template_pose.positions, self._template_axes).reshape(-1, 2) + self._template_shift,
                self._project(self.student_pose.positions, self._student_axes).reshape(-1, 2) + self._student_shift,
            ]
        )
        return points.min(axis=0), points.max(axis=0)
