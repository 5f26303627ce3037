"""One scene skeleton on a plotter: its meshes, their actors and its label.

Templates are bold real geometry in their method's colour, their joints colourable by
deviation; sources are thin, half-transparent impostor lines and points, and the one in focus
stands out in its recording colour while the others fade. Only the skeleton's body is drawn
(``SceneSkeleton.bones``; points no bone reaches get no sphere). Nothing here renders.
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from ..review.scene import SceneSkeleton
from .meshes import LineSkeletonMesh, SkeletonMesh
from .palette import (
    DEVIATION_BONE_COLOR,
    DEVIATION_COLORMAP,
    NO_VALUE_COLOR,
    SOURCE_3D_COLOR,
    TEXT_COLOR,
    method_color,
    recording_color,
    rgb,
    text_on_dark,
)
from .text import align_label, world_label

SOURCE_OPACITY = 0.5
DIMMED_OPACITY = 0.14  # the sources out of focus
SOURCE_LINE_WIDTH = 3.0  # pixels: impostor tubes keep their screen width
SOURCE_POINT_SIZE = 6.5
FOCUS_WIDTH_SCALE = 1.7  # the source in focus: thicker, opaque, in its recording colour
EMPHASES = ("normal", "focused", "dimmed")
TEMPLATE_BONE_RADIUS = 0.016  # of the performers' height
TEMPLATE_JOINT_RADIUS = 0.026
DEVIATION_JOINT_SCALE = 1.45
# The meshes carry their own exact normals. pyvista's smooth_shading would put a Python filter in
# the pipeline that recomputes them from the triangles at every frame (and at the first bounds
# query of a new scene): Phong shading on our normals looks the same.
TEMPLATE_STYLE = dict(
    smooth_shading=False,
    reset_camera=False,
    pickable=False,
    specular=0.35,
    specular_power=20,
    ambient=0.18,
    render=False,
)


def skeleton_color(skeleton: SceneSkeleton) -> tuple[float, float, float]:
    return rgb(method_color(skeleton.key) if skeleton.is_template else SOURCE_3D_COLOR)


def _label_color(skeleton: SceneSkeleton) -> tuple[float, float, float]:
    return text_on_dark(method_color(skeleton.key)) if skeleton.is_template else rgb(TEXT_COLOR)


def _drawn(skeleton: SceneSkeleton) -> np.ndarray:
    """Sphere scale per point: 1 on the body, 0 (no sphere) on points no bone reaches."""
    scales = np.zeros(skeleton.pose.positions.shape[1])
    scales[skeleton.body] = 1.0
    return scales


def _deviation_lookup(mapper) -> None:
    """Colour a joints mapper by the mesh's active "deviation" point scalars through a lookup table
    (add_mesh(scalars=...) would splice another Python filter in); off until asked for."""
    table = pv.LookupTable(cmap=DEVIATION_COLORMAP, n_values=256)
    table.nan_color = rgb(NO_VALUE_COLOR)
    mapper.lookup_table = table
    mapper.SetScalarModeToUsePointData()
    mapper.SetColorModeToMapScalars()
    mapper.scalar_range = (0.0, 1.0)
    mapper.scalar_visibility = False


class SkeletonActors:
    def __init__(self, plotter: pv.Plotter, skeleton: SceneSkeleton, size: float):
        self.skeleton = skeleton
        pose = skeleton.pose
        self.bones = np.asarray(skeleton.bones, dtype=np.int64).reshape(-1, 2)
        self.emphasis = "normal"
        self.label_waits = False
        color = skeleton_color(skeleton)
        if skeleton.is_template:
            self.mesh = SkeletonMesh(
                self.bones,
                pose.positions.shape[1],
                bone_radius=size * TEMPLATE_BONE_RADIUS,
                joint_radius=size * TEMPLATE_JOINT_RADIUS,
                end_site_from=pose.joint_count,
                sides=12,
                sphere_resolution=12,
            )
            self.mesh.set_point_scales(_drawn(skeleton))
            self.mesh.update(skeleton.positions(0))
            self.bones_actor = plotter.add_mesh(self.mesh.bones_mesh, color=color, **TEMPLATE_STYLE)
            self.joints_actor = plotter.add_mesh(
                self.mesh.joints_mesh, color=color, show_scalar_bar=False, **TEMPLATE_STYLE
            )
            for actor in (self.bones_actor, self.joints_actor):
                actor.prop.interpolation = "phong"
            _deviation_lookup(self.joints_actor.mapper)
            self.end_site_from = pose.joint_count
            drawn = [self.bones_actor, self.joints_actor]
        else:
            self.mesh = LineSkeletonMesh(self.bones, pose.positions.shape[1], points=skeleton.body)
            self.mesh.update(skeleton.positions(0))
            self.bones_actor = self.joints_actor = plotter.add_mesh(
                self.mesh.mesh,
                color=color,
                opacity=SOURCE_OPACITY,
                render_lines_as_tubes=True,
                line_width=SOURCE_LINE_WIDTH,
                render_points_as_spheres=True,
                point_size=SOURCE_POINT_SIZE,
                ambient=0.35,
                reset_camera=False,
                pickable=False,
                render=False,
            )
            drawn = [self.bones_actor]
            self.end_site_from = None
        self.label_actor = world_label(
            plotter,
            skeleton.label_position(),
            skeleton.label,
            size=18 if skeleton.is_template else 14,
            bold=skeleton.is_template,
            color=_label_color(skeleton),
        )
        align_label(self.label_actor, skeleton.label, skeleton.label_align)
        self.actors = drawn + [self.label_actor]

    def fits(self, skeleton: SceneSkeleton) -> bool:
        """Can these meshes draw ``skeleton``: same role, same bones, same number of points?"""
        pose = skeleton.pose
        if skeleton.is_template != self.skeleton.is_template or pose.positions.shape[1] != self.mesh.point_count:
            return False
        if skeleton.is_template and pose.joint_count != self.end_site_from:
            return False
        return np.array_equal(np.asarray(skeleton.bones, dtype=np.int64).reshape(-1, 2), self.bones)

    def rebind(self, skeleton: SceneSkeleton, size: float) -> None:
        """Draw ``skeleton`` (another group's, which ``fits``) with these meshes and actors; the
        pose reaches the meshes and the label its place with the renderer's next relayout."""
        self.skeleton = skeleton
        if skeleton.is_template:
            self.mesh.set_radii(size * TEMPLATE_BONE_RADIUS, size * TEMPLATE_JOINT_RADIUS)
            self.mesh.set_point_scales(_drawn(skeleton))
        else:
            self.mesh.set_points(skeleton.body)
        self.set_emphasis(self.emphasis)

    def show_pose(self, frame: int) -> None:
        self.mesh.update(self.skeleton.positions(frame))

    def show_points(self, points: np.ndarray) -> None:
        """Placed (P, 3) points (a pose between two frames)."""
        self.mesh.update(points)

    def set_emphasis(self, emphasis: str) -> None:
        """A source "focused" (its recording colour, opaque, thicker, its label bold), "dimmed"
        (faded, while another is in focus) or "normal"; templates stay as they are."""
        if emphasis not in EMPHASES:
            raise ValueError(f"emphasis must be one of {', '.join(EMPHASES)}, got {emphasis!r}")
        self.emphasis = emphasis
        if self.skeleton.is_template:
            return
        focused = emphasis == "focused"
        prop = self.bones_actor.prop
        prop.color = rgb(recording_color(self.skeleton.index or 0)) if focused else skeleton_color(self.skeleton)
        prop.opacity = {"normal": SOURCE_OPACITY, "focused": 1.0, "dimmed": DIMMED_OPACITY}[emphasis]
        prop.line_width = SOURCE_LINE_WIDTH * (FOCUS_WIDTH_SCALE if focused else 1.0)
        prop.point_size = SOURCE_POINT_SIZE  # dots that grow run into one blob on a small skeleton
        text = self.label_actor.GetTextProperty()
        text.SetBold(focused)
        text.SetColor(*(text_on_dark(recording_color(self.skeleton.index or 0)) if focused else rgb(TEXT_COLOR)))
        text.SetOpacity(0.45 if emphasis == "dimmed" else 1.0)

    def set_visible(self, visible: bool) -> None:
        for actor in self.actors:
            actor.SetVisibility(bool(visible) and not (actor is self.label_actor and self.label_waits))

    def set_label_waits(self, waits: bool) -> None:
        """Hide the label while it would overlap a more important one (``render.labels``)."""
        self.label_waits = bool(waits)
        self.label_actor.SetVisibility(self.bones_actor.GetVisibility() and not self.label_waits)

    def set_deviation(self, values: np.ndarray | None, limits: tuple[float, float] | None = None) -> None:
        """Colour the joints by ``values`` on ``limits`` (None: the skeleton's own colour)."""
        mapper = self.joints_actor.mapper
        if values is None:
            mapper.scalar_visibility = False
            self.bones_actor.prop.color = skeleton_color(self.skeleton)
            self.mesh.set_joint_scale(1.0)
            return
        self.mesh.set_joint_scale(DEVIATION_JOINT_SCALE)
        self.mesh.set_point_values(values)
        mapper.scalar_range = limits
        mapper.scalar_visibility = True
        self.bones_actor.prop.color = rgb(DEVIATION_BONE_COLOR)
