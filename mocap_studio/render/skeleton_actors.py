"""PyVista drawing of a review scene: bone tubes, joint spheres, floor grid, labels, legend.

Every skeleton's meshes are built once (templates: real tube and sphere geometry; sources: one
polyline the GPU draws as tubes and spheres); showing another frame rewrites their point (and
normal) arrays in place, so playback never creates an actor and costs one numpy pass per
skeleton. Another group with the same skeletons takes over the existing meshes too
(``SceneRenderer.rebind``), and a new set of actors can be built a skeleton at a time
(``build_steps``) so that a GUI never waits for all of them at once. Nothing here renders: the
caller renders once when it is done (every pyvista ``add_*`` would otherwise render the whole
scene, 30 renders for one group). The same renderer serves the Qt viewer (a pyvistaqt
QtInteractor is a Plotter) and the off-screen video export.
"""

from __future__ import annotations

import math

import numpy as np
import pyvista as pv
from vtkmodules.vtkRenderingCore import vtkCoordinate, vtkRenderer, vtkTextActor

from ..review.scene import (
    DEVIATION_COLORMAP,
    DEVIATION_MODES,
    NO_DEVIATION_COLOR,
    SOURCE_COLOR,
    UP,
    ReviewScene,
    SceneSkeleton,
)

BACKGROUND_BOTTOM = "#1c2026"
BACKGROUND_TOP = "#3b434d"
FLOOR_COLOR = "#262b31"
GRID_COLOR = "#5b6570"
TEXT_COLOR = "#e6e9ed"
TEXT_RGB = (0.90, 0.91, 0.93)
DEVIATION_BONE_COLOR = (0.82, 0.84, 0.86)
SOURCE_OPACITY = 0.5
SOURCE_LINE_WIDTH = 3.0  # pixels: impostor tubes keep their screen width
SOURCE_POINT_SIZE = 6.5
LABEL_GAP_PIXELS = 4.0
LEGEND_FONT_SIZE = 15
LEGEND_LINE_PIXELS = 22
CAMERA_PRESETS = ("front", "side", "top", "free")
DEVIATION_TITLE = "Joint deviation from the sources (°)"
DEVIATION_JOINT_SCALE = 1.45
TEMPLATE_BONE_RADIUS = 0.016  # of the performers' height
TEMPLATE_JOINT_RADIUS = 0.026


def _unit_ring(sides: int) -> np.ndarray:
    theta = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    return np.stack([np.cos(theta), np.sin(theta)], axis=1)


def _unit_sphere(resolution: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (centred exactly on the origin) and VTK face array of a UV sphere."""
    sphere = pv.Sphere(radius=1.0, theta_resolution=resolution, phi_resolution=resolution)
    points = np.asarray(sphere.points, dtype=np.float64)
    points -= points.mean(axis=0)
    points /= np.linalg.norm(points, axis=1, keepdims=True)
    return points, np.asarray(sphere.faces)


class SkeletonMesh:
    """Tubes for the bones and spheres for the points of one skeleton, rewritten in place."""

    def __init__(
        self,
        bones: np.ndarray,
        point_count: int,
        *,
        bone_radius: float,
        joint_radius: float,
        end_site_from: int,
        sides: int = 10,
        sphere_resolution: int = 10,
    ):
        self.bones = np.asarray(bones, dtype=np.int64).reshape(-1, 2)
        self.point_count = int(point_count)
        self.bone_radius = float(bone_radius)
        self.joint_radius = float(joint_radius)
        self.ring = _unit_ring(sides)
        b, s = len(self.bones), sides
        # tube of bone i: ring at the parent (rows i·2s … i·2s+s−1), ring at the child after it
        quads = []
        for i in range(b):
            base = i * 2 * s
            for k in range(s):
                k2 = (k + 1) % s
                quads.append([4, base + k, base + k2, base + s + k2, base + s + k])
        self.bones_mesh = pv.PolyData(np.zeros((max(b, 1) * 2 * s, 3)), np.asarray(quads, dtype=np.int64).ravel() if quads else None)
        self.bones_mesh.point_data["Normals"] = np.zeros((max(b, 1) * 2 * s, 3))
        self.bones_mesh.point_data.active_normals_name = "Normals"

        unit, faces = _unit_sphere(sphere_resolution)
        n = len(unit)
        self._unit_sphere = unit
        self._radius_factors = np.ones(self.point_count)
        self._radius_factors[end_site_from:] = 0.7  # End Sites are tips, not joints
        self._joint_scale = 1.0
        self._sphere_vertices = n
        self._update_sphere_offsets()
        face_blocks = faces.reshape(-1, 4)  # pv.Sphere is all triangles: [3, a, b, c]
        all_faces = np.concatenate(
            [np.column_stack([face_blocks[:, 0], face_blocks[:, 1:] + j * n]) for j in range(self.point_count)]
        )
        self.joints_mesh = pv.PolyData(np.zeros((self.point_count * n, 3)), all_faces.ravel())
        self.joints_mesh.point_data["Normals"] = np.tile(unit, (self.point_count, 1))
        self.joints_mesh.point_data.active_normals_name = "Normals"
        self.joints_mesh.point_data["deviation"] = np.zeros(self.point_count * n)
        self.joints_mesh.point_data.active_scalars_name = "deviation"

    def update(self, positions: np.ndarray) -> None:
        """Move every vertex to the pose ``positions`` (P, 3); no new arrays reach VTK."""
        positions = np.asarray(positions, dtype=np.float64)
        centres = np.repeat(positions, self._sphere_vertices, axis=0)
        self.joints_mesh.points[:] = centres + self._sphere_offsets
        self.joints_mesh.GetPoints().Modified()
        if len(self.bones):
            start, end = positions[self.bones[:, 0]], positions[self.bones[:, 1]]
            axis = end - start
            length = np.linalg.norm(axis, axis=1, keepdims=True)
            direction = np.where(length > 1e-9, axis / np.maximum(length, 1e-12), UP)
            helper = np.where(np.abs(direction[:, 1:2]) < 0.9, UP, np.array([1.0, 0.0, 0.0]))
            u = np.cross(helper, direction)
            u /= np.linalg.norm(u, axis=1, keepdims=True)
            v = np.cross(direction, u)
            radial = self.ring[None, :, 0:1] * u[:, None, :] + self.ring[None, :, 1:2] * v[:, None, :]  # (B, s, 3)
            ring_start = start[:, None, :] + self.bone_radius * radial
            ring_end = end[:, None, :] + self.bone_radius * radial
            points = np.concatenate([ring_start, ring_end], axis=1).reshape(-1, 3)
            normals = np.concatenate([radial, radial], axis=1).reshape(-1, 3)
            self.bones_mesh.points[:] = points
            self.bones_mesh.point_data["Normals"][:] = normals
            self.bones_mesh.GetPoints().Modified()
            self.bones_mesh.GetPointData().GetNormals().Modified()

    def _update_sphere_offsets(self) -> None:
        # _unit_offsets: every sphere at its own radius (the compare view scales single spheres from it)
        radii = self.joint_radius * self._radius_factors
        self._unit_offsets = (self._unit_sphere[None, :, :] * radii[:, None, None]).reshape(-1, 3)
        self._sphere_offsets = self._unit_offsets * self._joint_scale

    def set_joint_scale(self, factor: float) -> None:
        """Grow the spheres (deviation colouring needs bigger dots to be read); applied on the next update."""
        self._joint_scale = float(factor)
        self._update_sphere_offsets()

    def set_radii(self, bone_radius: float, joint_radius: float) -> None:
        """New tube and sphere radii (another group's performer size); applied on the next update."""
        self.bone_radius = float(bone_radius)
        self.joint_radius = float(joint_radius)
        self._update_sphere_offsets()

    def set_point_values(self, values: np.ndarray) -> None:
        """Per skeleton point scalars (deviation) spread over that point's sphere."""
        self.joints_mesh.point_data["deviation"][:] = np.repeat(np.asarray(values, dtype=np.float64), self._sphere_vertices)
        self.joints_mesh.GetPointData().GetArray("deviation").Modified()

    def joint_centres(self) -> np.ndarray:
        """(P, 3) centre of every sphere as it is in the mesh now (what is drawn)."""
        return np.asarray(self.joints_mesh.points).reshape(self.point_count, self._sphere_vertices, 3).mean(axis=1)


class LineSkeletonMesh:
    """A thin skeleton: one polydata of points and bone lines, drawn by the GPU as tubes and
    spheres (impostors). 21 points per frame instead of ~1,400 vertices keeps ten of them cheap
    to rewrite and upload, which is what a software renderer pays most for."""

    def __init__(self, bones: np.ndarray, point_count: int):
        bones = np.asarray(bones, dtype=np.int64).reshape(-1, 2)
        self.point_count = int(point_count)
        self.mesh = pv.PolyData(np.zeros((self.point_count, 3)))
        self.mesh.verts = np.column_stack([np.ones(self.point_count, dtype=np.int64), np.arange(self.point_count)]).ravel()
        if len(bones):
            self.mesh.lines = np.column_stack([np.full(len(bones), 2), bones]).ravel()

    def update(self, positions: np.ndarray) -> None:
        self.mesh.points[:] = np.asarray(positions, dtype=np.float64)
        self.mesh.GetPoints().Modified()

    def joint_centres(self) -> np.ndarray:
        return np.asarray(self.mesh.points).copy()


class SkeletonActors:
    """One scene skeleton on a plotter: its meshes, their actors and its label.

    Templates are bold real geometry (tube and sphere meshes, joints colourable by deviation);
    sources are thin, half-transparent impostor lines and points.
    """

    def __init__(self, plotter: pv.Plotter, skeleton: SceneSkeleton, size: float):
        self.skeleton = skeleton
        template = skeleton.is_template
        pose = skeleton.pose
        self.bones = np.array(pose.bones, dtype=np.int64).reshape(-1, 2)
        if template:
            self.mesh = SkeletonMesh(
                pose.bones, pose.positions.shape[1], bone_radius=size * TEMPLATE_BONE_RADIUS,
                joint_radius=size * TEMPLATE_JOINT_RADIUS, end_site_from=pose.joint_count, sides=12, sphere_resolution=12,
            )  # fmt: skip
            self.mesh.update(skeleton.positions(0))
            # The meshes carry their own exact normals. pyvista's smooth_shading would put a Python
            # filter in the pipeline that recomputes them from the triangles at every frame (and at
            # the first bounds query of a new scene): Phong shading on our normals looks the same.
            style = dict(smooth_shading=False, reset_camera=False, pickable=False, specular=0.35, specular_power=20, ambient=0.18, render=False)
            self.bones_actor = plotter.add_mesh(self.mesh.bones_mesh, color=skeleton.color, **style)
            self.joints_actor = plotter.add_mesh(self.mesh.joints_mesh, color=skeleton.color, show_scalar_bar=False, **style)
            for actor in (self.bones_actor, self.joints_actor):
                actor.prop.interpolation = "phong"
            # deviation colouring reads the mesh's active "deviation" point scalars straight through
            # its lookup table (add_mesh(scalars=...) would splice another Python filter in)
            mapper = self.joints_actor.mapper
            table = pv.LookupTable(cmap=DEVIATION_COLORMAP, n_values=256)
            table.nan_color = NO_DEVIATION_COLOR
            mapper.lookup_table = table
            mapper.SetScalarModeToUsePointData()
            mapper.SetColorModeToMapScalars()
            mapper.scalar_range = (0.0, 1.0)
            mapper.scalar_visibility = False
            self.end_site_from = pose.joint_count
            drawn = [self.bones_actor, self.joints_actor]
        else:
            self.mesh = LineSkeletonMesh(pose.bones, pose.positions.shape[1])
            self.mesh.update(skeleton.positions(0))
            self.bones_actor = self.joints_actor = plotter.add_mesh(
                self.mesh.mesh, color=skeleton.color, opacity=SOURCE_OPACITY, render_lines_as_tubes=True,
                line_width=SOURCE_LINE_WIDTH, render_points_as_spheres=True, point_size=SOURCE_POINT_SIZE,
                ambient=0.35, reset_camera=False, pickable=False, render=False,
            )  # fmt: skip
            drawn = [self.bones_actor]
            self.end_site_from = None
        self.label_actor = _world_label(
            plotter, skeleton.label_position(), skeleton.label, size=18 if template else 14, bold=template,
            color=skeleton.color if template else TEXT_RGB,
        )  # fmt: skip
        _align_label(self.label_actor, skeleton.label, skeleton.label_align)
        self.actors = drawn + [self.label_actor]

    def fits(self, skeleton: SceneSkeleton) -> bool:
        """Can these meshes draw ``skeleton``: same role, same bones, same number of points?"""
        pose = skeleton.pose
        if skeleton.is_template != self.skeleton.is_template or pose.positions.shape[1] != self.mesh.point_count:
            return False
        if skeleton.is_template and pose.joint_count != self.end_site_from:
            return False
        return np.array_equal(np.asarray(pose.bones, dtype=np.int64).reshape(-1, 2), self.bones)

    def rebind(self, skeleton: SceneSkeleton, size: float) -> None:
        """Draw ``skeleton`` (another group's, which ``fits``) with these meshes and actors; the
        pose reaches the meshes and the label its place with the renderer's next relayout."""
        self.skeleton = skeleton
        if skeleton.is_template:
            self.mesh.set_radii(size * TEMPLATE_BONE_RADIUS, size * TEMPLATE_JOINT_RADIUS)
        for actor in {id(a): a for a in (self.bones_actor, self.joints_actor)}.values():
            actor.prop.color = skeleton.color

    def set_visible(self, visible: bool) -> None:
        for actor in self.actors:
            actor.SetVisibility(bool(visible))

    def set_deviation(self, values: np.ndarray | None, limits: tuple[float, float] | None = None) -> None:
        """Colour the joints by ``values`` on ``limits`` (None: the skeleton's own colour)."""
        mapper = self.joints_actor.mapper
        if values is None:
            mapper.scalar_visibility = False
            self.bones_actor.prop.color = self.skeleton.color
            self.mesh.set_joint_scale(1.0)
            return
        self.mesh.set_joint_scale(DEVIATION_JOINT_SCALE)
        self.mesh.set_point_values(values)
        mapper.scalar_range = limits
        mapper.scalar_visibility = True
        self.bones_actor.prop.color = DEVIATION_BONE_COLOR


def _world_label(plotter, position, text, *, size, bold, color):
    """A 2D caption pinned to a world point: never hidden by geometry, and far cheaper per
    frame than point-label placement (which re-sorts its labels on every render)."""
    actor = vtkTextActor()
    actor.SetInput(text)
    actor.SetTextScaleModeToNone()
    # the label's place = a world point plus a few pixels (the nudge apart of overlaid labels)
    anchor = vtkCoordinate()
    anchor.SetCoordinateSystemToWorld()
    anchor.SetValue(*(float(v) for v in position))
    coordinate = actor.GetPositionCoordinate()
    coordinate.SetCoordinateSystemToDisplay()
    coordinate.SetReferenceCoordinate(anchor)
    coordinate.SetValue(0.0, 0.0)
    prop = actor.GetTextProperty()
    prop.SetFontSize(size)
    prop.SetBold(bold)
    prop.SetColor(*color)
    prop.SetVerticalJustificationToBottom()
    prop.SetBackgroundColor(0.08, 0.09, 0.11)
    prop.SetBackgroundOpacity(0.6)
    prop.SetFrame(False)
    # no name: a pyvista name is unique per plotter, and the next group's actors are built
    # while this group's are still on screen
    plotter.add_actor(actor, reset_camera=False, pickable=False, render=False)
    return actor


def _align_label(actor, text: str, align: str) -> None:
    """Centred, or ending / starting a few pixels from the label point (two labels side by side)."""
    prop = actor.GetTextProperty()
    nudge = {"right": -LABEL_GAP_PIXELS, "left": LABEL_GAP_PIXELS}.get(align, 0.0)
    {"right": prop.SetJustificationToRight, "left": prop.SetJustificationToLeft}.get(align, prop.SetJustificationToCentered)()
    actor.GetPositionCoordinate().SetValue(nudge, 0.0)
    actor.SetInput(text)


class SceneRenderer:
    """Draws a ReviewScene on a plotter and moves it frame by frame in place.

    ``SceneRenderer(plotter, scene)`` adds every actor at once. With ``build=False`` nothing is
    added yet: iterate ``build_steps()`` (one skeleton per step, drawn hidden) and the scene
    appears at the last step, so the actors of the next group can be built while this one plays.
    """

    def __init__(self, plotter: pv.Plotter, scene: ReviewScene, *, legend: bool = True, overlay: bool = True, build: bool = True):
        self.plotter = plotter
        self.scene = scene
        self.frame = 0
        self.deviation_mode = "off"
        self.size = _performer_size(scene)  # sets tube and sphere sizes
        self.floor_actors = []
        self.extra_actors = []
        self.legend_actors = []
        self.skeletons: dict[str, SkeletonActors] = {}
        self.overlay_actor = None
        self.scalar_bar = None
        self.speed = None
        self.split_renderer = None  # the right-hand viewport when LA and NA are shown in two views
        self.built = False
        self.shown = True
        self._legend, self._overlay = legend, overlay
        if build:
            for _ in self.build_steps():
                pass

    def build_steps(self):
        """Add the actors a skeleton per step (hidden while they are made); the last step adds
        the floor, legend and overlay and shows the whole scene at frame 0. Nothing renders."""
        plotter = self.plotter
        plotter.set_background(BACKGROUND_BOTTOM, top=BACKGROUND_TOP)
        # Only the thin sources are translucent and they rarely cross each other, so plain alpha
        # blending is enough; order-independent transparency costs a third of a software frame.
        plotter.renderer.SetUseOIT(False)
        for skeleton in self.scene.skeletons:
            actors = SkeletonActors(plotter, skeleton, self.size)
            actors.set_visible(False)
            self.skeletons[skeleton.key] = actors
            yield skeleton.key
        self.floor_actors = self._add_floor()
        self.legend_actors = self._add_legend() if self._legend else []
        self.extra_actors.extend(self.legend_actors)
        if self._overlay:
            self.overlay_actor = plotter.add_text(" ", position=(0.012, 0.955), viewport=True, font_size=10, color=TEXT_COLOR, render=False)
            self.extra_actors.append(self.overlay_actor)
        self.built = True
        self.set_shown(True)
        self.set_frame(0)

    # ----- another group on the same actors ------------------------------------------------------
    def fits(self, scene: ReviewScene) -> bool:
        """Can this renderer's actors draw ``scene``: the same skeletons (keys, roles, bones)?"""
        if not self.built or [s.key for s in scene.skeletons] != list(self.skeletons):
            return False
        return all(self.skeletons[s.key].fits(s) for s in scene.skeletons)

    def rebind(self, scene: ReviewScene) -> None:
        """Show ``scene`` (which ``fits``) with the existing meshes and actors: new poses, labels
        and floor, nothing created but the floor; the camera stays where it is."""
        self.scene = scene
        self.size = _performer_size(scene)
        for skeleton in scene.skeletons:
            self.skeletons[skeleton.key].rebind(skeleton, self.size)
        self.frame = min(self.frame, scene.frames - 1)
        self._move_to_places()  # the scene comes placed
        for key, actors in self.skeletons.items():
            actors.set_visible(self.shown and scene.skeleton(key).visible)
        self._apply_deviation()
        self._update_overlay()

    def set_shown(self, shown: bool) -> None:
        """Show or hide the whole scene (an empty pane between two groups keeps its actors for
        the next group); a shown scene shows only the skeletons the scene has visible."""
        self.shown = bool(shown)
        for key, actors in self.skeletons.items():
            actors.set_visible(self.shown and self.scene.skeleton(key).visible)
        for actor in self.floor_actors + self.extra_actors:
            actor.SetVisibility(self.shown)
        if self.scalar_bar is not None:
            self.scalar_bar.SetVisibility(self.shown and self.deviation_mode != "off")
        if self.shown:
            for actors in self.skeletons.values():
                if actors.skeleton.visible:
                    actors.mesh.update(actors.skeleton.positions(self.frame))

    # ----- fixed furniture -------------------------------------------------------------------
    def _add_floor(self) -> list:
        """A floor with a grid on the scene's own axes (across the rows, along the performers' facing)."""
        prints = [self.scene.footprint(s) for s in self.scene.skeletons]
        a0, a1 = min(p.across[0] for p in prints), max(p.across[1] for p in prints)
        f0, f1 = min(p.forward[0] for p in prints), max(p.forward[1] for p in prints)
        spacing = _nice_spacing(max(a1 - a0, f1 - f0) / 14)
        margin = 1.5 * spacing
        a0, a1 = _floor_to(a0 - margin, spacing), _ceil_to(a1 + margin, spacing)
        f0, f1 = _floor_to(f0 - margin, spacing), _ceil_to(f1 + margin, spacing)
        across, forward = self.scene.across, self.scene.facing

        def world(a, f, lift=0.0):
            return a * across + f * forward + lift * UP

        below = -0.003 * self.size  # the plane sits a hair under the grid lines so they never flicker
        corners = np.array([world(a0, f0, below), world(a1, f0, below), world(a1, f1, below), world(a0, f1, below)])
        plane = pv.PolyData(corners, np.array([4, 0, 1, 2, 3]))
        segments = [(world(a, f0), world(a, f1)) for a in np.arange(a0, a1 + spacing / 2, spacing)]
        segments += [(world(a0, f), world(a1, f)) for f in np.arange(f0, f1 + spacing / 2, spacing)]
        points = np.asarray(segments, dtype=np.float64).reshape(-1, 3)
        n = len(segments)
        lines = np.column_stack([np.full(n, 2), np.arange(0, 2 * n, 2), np.arange(1, 2 * n, 2)])
        grid = pv.PolyData(points, lines=lines.ravel())
        self.floor_spacing = spacing
        return [
            self.plotter.add_mesh(plane, color=FLOOR_COLOR, lighting=False, reset_camera=False, pickable=False, render=False),
            self.plotter.add_mesh(grid, color=GRID_COLOR, line_width=1, lighting=False, reset_camera=False, pickable=False, render=False),
        ]

    def _add_legend(self) -> list:
        """Coloured lines of text pinned to the top right corner, in pixels: readable at any
        pane size (a VTK legend box scales its text with the viewport and turns tiny in a strip)."""
        entries = [(t.legend_label or t.label, t.color) for t in self.scene.templates]
        if self.scene.sources:
            count = len(self.scene.sources)
            entries.append((f"Sources X1–X{count}" if count > 1 else "Source X1", SOURCE_COLOR))
        actors = []
        for i, (text, color) in enumerate(entries):
            corner = vtkCoordinate()
            corner.SetCoordinateSystemToNormalizedViewport()
            corner.SetValue(1.0, 1.0)
            actor = vtkTextActor()
            actor.SetInput(text)  # the colour is the key (the bundled font has no bullet glyph)
            actor.SetTextScaleModeToNone()
            position = actor.GetPositionCoordinate()
            position.SetCoordinateSystemToDisplay()
            position.SetReferenceCoordinate(corner)
            position.SetValue(-12.0, -12.0 - LEGEND_LINE_PIXELS * (i + 1))
            prop = actor.GetTextProperty()
            prop.SetFontSize(LEGEND_FONT_SIZE)
            prop.SetColor(*color)
            prop.SetJustificationToRight()
            prop.SetVerticalJustificationToBottom()
            prop.SetBackgroundColor(0.08, 0.09, 0.11)
            prop.SetBackgroundOpacity(0.6)
            self.plotter.add_actor(actor, reset_camera=False, pickable=False, render=False)
            actors.append(actor)
        return actors

    # ----- frame, visibility, colouring ----------------------------------------------------------
    def set_frame(self, frame: int) -> None:
        self.frame = min(max(int(frame), 0), self.scene.frames - 1)
        for key, actors in self.skeletons.items():
            if actors.skeleton.visible:
                actors.mesh.update(actors.skeleton.positions(self.frame))
        if self.deviation_mode == "frame":
            self._apply_deviation()
        self._update_overlay()

    def set_speed_label(self, speed: float | None) -> None:
        self.speed = speed
        self._update_overlay()

    def _update_overlay(self) -> None:
        if self.overlay_actor is None:
            return
        seconds = self.frame * self.scene.frame_time
        text = f"frame {self.frame + 1} / {self.scene.frames}   t = {seconds:.2f} s"
        if self.speed is not None:
            text += f"   {self.speed:g}×"
        self.overlay_actor.SetInput(text)

    def relayout(self) -> None:
        """Re-place the scene (arrangement, overlay, which templates are shown) and move
        meshes, labels and floor to the new places; the camera is left where it is."""
        self.scene.place()
        self._move_to_places()

    def _move_to_places(self) -> None:
        """Meshes, labels and floor to where the scene has placed the skeletons."""
        if self.split_renderer is not None:
            for template in self.scene.templates:
                template.label_align = "center"  # one template per view: nothing to keep apart
        for actor in self.floor_actors:
            self.plotter.remove_actor(actor, render=False)
            if self.split_renderer is not None:
                self.split_renderer.RemoveViewProp(actor)
        self.floor_actors = self._add_floor()
        for actor in self.floor_actors:
            actor.SetVisibility(self.shown)
        if self.split_renderer is not None:
            for actor in self.floor_actors:
                self.split_renderer.AddViewProp(actor)
        for actors in self.skeletons.values():
            anchor = actors.label_actor.GetPositionCoordinate().GetReferenceCoordinate()
            anchor.SetValue(*(float(v) for v in actors.skeleton.label_position()))
            _align_label(actors.label_actor, actors.skeleton.label, actors.skeleton.label_align)
            if actors.skeleton.visible:
                actors.mesh.update(actors.skeleton.positions(self.frame))

    def set_visible(self, key: str, visible: bool) -> None:
        skeleton = self.scene.skeleton(key)
        skeleton.visible = bool(visible)
        actors = self.skeletons[key]
        if visible:
            actors.mesh.update(skeleton.positions(self.frame))  # hidden skeletons are not kept up to date
        actors.set_visible(visible and self.shown)

    def refresh_template(self, method: str) -> None:
        """Re-read a template skeleton's pose from the scene (after ReviewScene.replace_template)."""
        actors = self.skeletons[method]
        actors.mesh.update(actors.skeleton.positions(self.frame))
        if self.deviation_mode != "off":
            self._apply_deviation()

    def set_deviation_mode(self, mode: str) -> None:
        if mode not in DEVIATION_MODES:
            raise ValueError(f"deviation mode must be one of {DEVIATION_MODES}, got {mode!r}")
        self.deviation_mode = mode
        self._apply_deviation()

    def _apply_deviation(self) -> None:
        templates = [self.skeletons[t.key] for t in self.scene.templates]
        if self.deviation_mode == "off":
            for actors in templates:
                actors.set_deviation(None)
                actors.mesh.update(actors.skeleton.positions(self.frame))
            if self.scalar_bar is not None:
                self.scalar_bar.SetVisibility(False)
            return
        limits = self.scene.deviation_range(self.deviation_mode)
        frame = self.frame if self.deviation_mode == "frame" else None
        for actors in templates:
            actors.set_deviation(self.scene.joint_deviation(actors.skeleton.key, frame), limits)
            actors.mesh.update(actors.skeleton.positions(self.frame))
        self._show_scalar_bar(templates[0].joints_actor.mapper if templates else None)

    def _show_scalar_bar(self, mapper) -> None:
        if mapper is None:
            return
        title = DEVIATION_TITLE + (", this frame" if self.deviation_mode == "frame" else ", all frames")
        if self.scalar_bar is None:
            self.scalar_bar = self.plotter.add_scalar_bar(
                title=title, mapper=mapper, n_labels=5, fmt="%.0f", color=TEXT_COLOR, vertical=False,
                position_x=0.3, position_y=0.035, width=0.4, height=0.09, title_font_size=13, label_font_size=11,
            )  # fmt: skip
            self.scalar_bar.SetTextPositionToPrecedeScalarBar()  # numbers under the bar, clear of the title
        else:
            self.scalar_bar.SetTitle(title)
        self.scalar_bar.SetVisibility(self.shown)

    # ----- cameras ---------------------------------------------------------------------------
    def apply_camera(self, preset: str) -> None:
        """Front (facing the performers), side (from their left), top; "free" leaves the camera alone."""
        if preset not in CAMERA_PRESETS:
            raise ValueError(f"camera preset must be one of {CAMERA_PRESETS}, got {preset!r}")
        if preset == "free":
            return
        forward, across = self.scene.facing, self.scene.across
        if preset == "front":
            direction, up = forward + 0.42 * UP, UP  # from a little above, so the back row shows over the templates
        elif preset == "side":
            direction, up = across + 0.2 * UP, UP
        else:
            direction, up = UP, -forward  # looking down, the performers' front at the bottom
        direction = direction / np.linalg.norm(direction)
        up = up - (up @ direction) * direction
        up /= np.linalg.norm(up)
        right = np.cross(direction, up) * -1.0
        points = self._all_points()
        centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
        rel = points - centre
        half_width = np.abs(rel @ right).max()
        half_height = np.abs(rel @ up).max()
        half_depth = np.abs(rel @ direction).max()
        # the renderer's camera, not plotter.camera: on first use that one frames the scene its
        # own way first, with two renders of the whole scene
        camera = self.plotter.renderer.camera
        camera.is_set = True
        tan_half = math.tan(math.radians(camera.view_angle) / 2)
        width, height = self.plotter.window_size
        aspect = width * (0.5 if self.split_renderer is not None else 1.0) / max(height, 1)
        distance = 1.08 * max(half_height / tan_half, half_width / (tan_half * aspect)) + half_depth
        camera.focal_point = tuple(centre)
        camera.position = tuple(centre + distance * direction)
        camera.up = tuple(up)
        self.plotter.reset_camera_clipping_range()

    def _all_points(self) -> np.ndarray:
        """Every skeleton point over the take (every few frames is enough to frame the camera)."""
        step = max(1, self.scene.frames // 40)
        return np.concatenate(
            [(s.pose.positions[::step] + s.offset).reshape(-1, 3) for s in self.scene.skeletons]
            + [np.array([s.label_position() for s in self.scene.skeletons])]
        )

    def camera_state(self):
        return self.plotter.camera_position

    def restore_camera(self, state) -> None:
        if state is not None:
            self.plotter.camera_position = state
            self.plotter.reset_camera_clipping_range()

    # ----- two viewports ----------------------------------------------------------------------
    def set_split(self, split: bool) -> None:
        """LA on the left, NA on the right, each with the same sources and floor and one shared
        camera; the meshes are shared too, so a frame still costs one update per skeleton."""
        if bool(split) == (self.split_renderer is not None):
            return
        templates = [t.key for t in self.scene.templates]
        left, right_only = templates[:1], templates[1:]
        first = self.plotter.renderer
        if split:
            second = vtkRenderer()
            second.SetViewport(0.5, 0.0, 1.0, 1.0)
            second.GradientBackgroundOn()
            second.SetBackground(*first.GetBackground())
            second.SetBackground2(*first.GetBackground2())
            second.SetUseOIT(False)
            second.SetActiveCamera(first.GetActiveCamera())
            second.AutomaticLightCreationOff()
            lights = first.GetLights()
            lights.InitTraversal()
            for _ in range(lights.GetNumberOfItems()):
                second.AddLight(lights.GetNextItem())  # the same light kit, so LA and NA shade alike
            first.SetViewport(0.0, 0.0, 0.5, 1.0)
            for actor in self.floor_actors:
                second.AddViewProp(actor)
            for actor in self.legend_actors:  # the legend keeps to the window's top right corner
                first.RemoveViewProp(actor)
                second.AddViewProp(actor)
            for key, actors in self.skeletons.items():
                if key in left:
                    continue
                for actor in actors.actors:
                    second.AddViewProp(actor)
                    if key in right_only:
                        first.RemoveViewProp(actor)
            self.plotter.ren_win.AddRenderer(second)
            self.split_renderer = second
        else:
            second = self.split_renderer
            self.plotter.ren_win.RemoveRenderer(second)
            second.RemoveAllViewProps()
            first.SetViewport(0.0, 0.0, 1.0, 1.0)
            for key in right_only:
                for actor in self.skeletons[key].actors:
                    first.AddViewProp(actor)
            for actor in self.legend_actors:
                first.AddViewProp(actor)
            self.split_renderer = None
        self.relayout()
        first.ResetCameraClippingRange()

    def remove(self) -> None:
        self.set_split(False)
        for actors in self.skeletons.values():
            for actor in actors.actors:
                self.plotter.remove_actor(actor, render=False)
        for actor in self.extra_actors + self.floor_actors:
            self.plotter.remove_actor(actor, render=False)
        if self.scalar_bar is not None:
            self.plotter.remove_scalar_bar(render=False)
            self.scalar_bar = None
        self.skeletons = {}
        self.extra_actors = []
        self.floor_actors = []


def _performer_size(scene: ReviewScene) -> float:
    """The performers' height over the take (scene units)."""
    low, high = scene.bounds()
    return float(max(high[1] - low[1], 1e-6))


def project_to_display(plotter: pv.Plotter, points: np.ndarray) -> np.ndarray:
    """(N, 2) display pixels (origin bottom left) where the active camera shows world ``points``."""
    renderer = plotter.renderer
    out = np.empty((len(points), 2))
    for i, point in enumerate(np.asarray(points, dtype=np.float64)):
        renderer.SetWorldPoint(*point, 1.0)
        renderer.WorldToDisplay()
        out[i] = renderer.GetDisplayPoint()[:2]
    return out


def _nice_spacing(raw: float) -> float:
    """1, 2 or 5 times a power of ten, at least ``raw``."""
    raw = max(raw, 1e-9)
    power = 10 ** math.floor(math.log10(raw))
    for factor in (1, 2, 5, 10):
        if factor * power >= raw:
            return factor * power
    return 10 * power


def _floor_to(value: float, step: float) -> float:
    return math.floor(value / step) * step


def _ceil_to(value: float, step: float) -> float:
    return math.ceil(value / step) * step
