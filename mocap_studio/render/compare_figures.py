"""The compare view's two bodies in 3D: the template beside the student's recording, whose joints
carry their deviation colours. Meshes are made once per comparison and moved per frame."""

from __future__ import annotations

import numpy as np
import pyvista as pv

from ..recognition.compare_scene import CompareScene, Viewpoint
from .meshes import SkeletonMesh
from .palette import (
    BACKGROUND_BOTTOM,
    BACKGROUND_TOP,
    DEVIATION_COLORMAP,
    FLOOR_COLOR,
    NO_VALUE_COLOR,
    STUDENT_COLOR,
    TEXT_COLOR,
    method_color,
    rgb,
)

BONE_RADIUS = 0.014  # of the bodies' height
JOINT_RADIUS = 0.024
HIGHLIGHT_SCALE = 1.8  # a selected joint's sphere
ZOOM = 1.6  # VTK fits the bounding sphere, far wider than two standing bodies
STYLE = dict(smooth_shading=True, reset_camera=False, pickable=False, specular=0.3, ambient=0.2)


def floor_plane(low: np.ndarray, high: np.ndarray, size: float) -> pv.PolyData:
    centre = (low + high) / 2
    span = max(float(high[0] - low[0]), float(high[2] - low[2])) + 0.4 * size
    return pv.Plane(center=(centre[0], low[1] - 0.002 * size, centre[2]), direction=(0, 1, 0), i_size=span, j_size=span)


class CompareFigures:
    def __init__(self, plotter):
        self.plotter = plotter
        self.plotter.set_background(BACKGROUND_BOTTOM, top=BACKGROUND_TOP)
        self.template_mesh: SkeletonMesh | None = None
        self.student_mesh: SkeletonMesh | None = None

    def set_scene(self, scene: CompareScene, method: str = "la") -> None:
        """Everything anew for a comparison (or another view of it); the template in ``method``'s colour."""
        self.plotter.clear()
        low, high = scene.space_bounds()
        size = float(high[1] - low[1]) or 1.0
        pose = scene.student_pose
        self.template_mesh, self.student_mesh = (
            SkeletonMesh(
                pose.bones,
                pose.positions.shape[1],
                bone_radius=size * BONE_RADIUS,
                joint_radius=size * JOINT_RADIUS,
                end_site_from=pose.joint_count,
                sides=12,
                sphere_resolution=12,
            )
            for _ in range(2)
        )
        self.template_mesh.update(scene.placed_template(0))
        self.student_mesh.update(scene.placed_student(0))
        template, student = rgb(method_color(method)), rgb(STUDENT_COLOR)
        self.plotter.add_mesh(self.template_mesh.bones_mesh, color=template, **STYLE)
        self.plotter.add_mesh(self.template_mesh.joints_mesh, color=template, scalars=None, **STYLE)
        self.plotter.add_mesh(self.student_mesh.bones_mesh, color=student, **STYLE)
        self.plotter.add_mesh(
            self.student_mesh.joints_mesh,
            scalars="deviation",
            cmap=DEVIATION_COLORMAP,
            clim=scene.limits,
            nan_color=rgb(NO_VALUE_COLOR),
            show_scalar_bar=False,
            **STYLE,
        )
        self.plotter.add_mesh(
            floor_plane(low, high, size), color=FLOOR_COLOR, ambient=0.6, pickable=False, reset_camera=False
        )
        for text, points in (("Template", scene.placed_template(0)), ("Student", scene.placed_student(0))):
            anchor = np.array([points[:, 0].mean(), high[1] + 0.08 * size, points[:, 2].mean()])
            self.plotter.add_point_labels(
                anchor[None, :],
                [text],
                font_size=16,
                text_color=TEXT_COLOR,
                shape=None,
                show_points=False,
                always_visible=True,
                name=f"label-{text}",
            )
        self.frame_camera(scene)

    def frame_camera(self, scene: CompareScene) -> None:
        up = np.array([0.0, 1.0, 0.0])
        low, high = scene.space_bounds()
        centre = (low + high) / 2
        width = float(np.max(high - low))
        direction = scene.forward + 0.25 * up if scene.view is Viewpoint.FRONT else scene.right + 0.25 * up
        direction = direction / np.linalg.norm(direction)
        self.plotter.camera_position = [tuple(centre + direction * width * 1.9), tuple(centre), tuple(up)]
        top = high[1] + 0.16 * (high[1] - low[1])  # room for the labels above the heads
        self.plotter.reset_camera(bounds=(low[0], high[0], low[1], top, low[2], high[2]))
        self.plotter.camera.zoom(ZOOM)
        self.plotter.render()

    def show_frame(self, scene: CompareScene, frame: int, values: np.ndarray, highlighted: int | None) -> None:
        """Both bodies at recording frame ``frame``; the student's joints coloured by ``values``,
        the ``highlighted`` point's sphere grown."""
        scales = None
        if highlighted is not None:
            scales = np.ones(len(values))
            scales[highlighted] = HIGHLIGHT_SCALE
        self.student_mesh.set_point_scales(scales)
        self.student_mesh.set_point_values(values)
        self.template_mesh.update(scene.placed_template(frame))
        self.student_mesh.update(scene.placed_student(frame))
        self.plotter.render()

    def image(self) -> np.ndarray:
        self.plotter.render()
        return self.plotter.screenshot(return_img=True)
