"""PyVista drawing of a review scene: skeletons, floor grid, labels, legend, deviation colours.

Every skeleton's meshes are built once; showing another frame rewrites their point (and normal)
arrays in place, so playback never creates an actor and costs one numpy pass per skeleton.
Another group with the same skeletons takes over the existing meshes too (``rebind``), and a
new set of actors can be built a skeleton at a time (``build_steps``) so that a GUI never waits
for all of them at once. Nothing here renders: the caller renders once when it is done (every
pyvista ``add_*`` would otherwise render the whole scene, 30 renders for one group). The same
renderer serves the Qt viewer (a pyvistaqt QtInteractor is a Plotter) and the off-screen video.
"""

from __future__ import annotations

import numpy as np
import pyvista as pv

from ..review.camera import CameraPreset, frame_scene
from ..review.evented import choose
from ..review.scene import ColourMode, ReviewScene
from .floor import add_floor, move_floor
from .labels import LabelPlacer
from .palette import (
    BACKGROUND_BOTTOM,
    BACKGROUND_FLAT,
    BACKGROUND_TOP,
    SOURCE_3D_COLOR,
    TEXT_COLOR,
    method_color,
    rgb,
    text_on_dark,
)
from .picking import nearest_skeleton
from .skeleton_actors import SkeletonActors
from .split_view import close_split, open_split
from .text import align_label, corner_lines, move_label, restack_corner_lines

DEVIATION_TITLE = (
    "Joint deviation from the sources (°)"  # docs/method.md §8 angles, where the result has no 3D measures
)
DEVIATION_TITLE_3D = "Joint rotation error from the recordings (3D, °)"  # docs/method.md §13 geodesic error


def _performer_size(scene: ReviewScene) -> float:
    """The performers' height over the take (scene units)."""
    low, high = scene.bounds()
    return float(max(high[1] - low[1], 1e-6))


class SceneRenderer:
    """Draws a ReviewScene on a plotter and moves it frame by frame in place.

    ``SceneRenderer(plotter, scene)`` adds every actor at once. With ``build=False`` nothing is
    added yet: iterate ``build_steps()`` (one skeleton per step, drawn hidden) and the scene
    appears at the last step, so the actors of the next group can be built while this one plays.
    """

    def __init__(
        self,
        plotter: pv.Plotter,
        scene: ReviewScene,
        *,
        overlay: bool = True,
        build: bool = True,
        gradient: bool = True,
    ):
        self.plotter = plotter
        self.scene = scene
        self.frame = 0
        self.position = 0.0  # fractional frame: between two frames the poses are slerped (slow motion)
        self.focus: int | None = None  # the source recording in focus (X1 = 0)
        self.solo = False  # only the source in focus is drawn
        self.deviation_mode = ColourMode.OFF
        self.size = _performer_size(scene)  # sets tube and sphere sizes
        self.floor_actors = []
        self.legend_actors = []
        self.skeletons: dict[str, SkeletonActors] = {}
        self.overlay_actor = None
        self.scalar_bar = None
        self.speed = None
        self.split_renderer = None  # the right-hand viewport when two templates are shown in two views
        self._split_left: str | None = None  # the template in the left view
        self.built = False
        self.shown = True
        self._overlay = overlay  # the frame and time written in the corner (the video's; the viewer has a label)
        self._gradient = gradient  # the background's gradient (off: one colour, cheaper on a software renderer)
        self.labels = LabelPlacer(self)  # before each picture: the labels that would overlap wait
        self._label_observer = None
        if build:
            for _ in self.build_steps():
                pass

    @property
    def extra_actors(self) -> list:
        return self.legend_actors + ([self.overlay_actor] if self.overlay_actor is not None else [])

    def build_steps(self):
        """Add the actors a skeleton per step (hidden while they are made); the last step adds
        the floor, legend and overlay and shows the whole scene at frame 0. Nothing renders."""
        plotter = self.plotter
        if self._gradient:
            plotter.set_background(BACKGROUND_BOTTOM, top=BACKGROUND_TOP)
        else:
            plotter.set_background(BACKGROUND_FLAT)
        # Only the thin sources are translucent and they rarely cross each other, so plain alpha
        # blending is enough; order-independent transparency costs a third of a software frame.
        plotter.renderer.SetUseOIT(False)
        for skeleton in self.scene.skeletons:
            actors = SkeletonActors(plotter, skeleton, self.size)
            actors.set_visible(False)
            self.skeletons[skeleton.key] = actors
            yield skeleton.key
        self.floor_actors, _ = add_floor(plotter, self.scene, self.size)
        self.legend_actors = corner_lines(plotter, self._legend_entries())
        self._update_legend()
        if self._overlay:
            self.overlay_actor = plotter.add_text(
                " ", position=(0.012, 0.955), viewport=True, font_size=10, color=TEXT_COLOR, render=False
            )
        self.built = True
        self._label_observer = plotter.ren_win.AddObserver("StartEvent", lambda *_: self.labels.update())
        self.set_shown(True)
        self.set_frame(0)

    def _legend_entries(self) -> list:
        entries = [(t.legend_label or t.label, text_on_dark(method_color(t.key))) for t in self.scene.templates]
        if self.scene.sources:
            count = len(self.scene.sources)
            entries.append((f"Sources X1–X{count}" if count > 1 else "Source X1", rgb(SOURCE_3D_COLOR)))
        return entries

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
        self.position = float(self.frame)
        self.move_to_places()  # the scene comes placed
        self.set_focus(None)  # a focus names a recording of the group before
        for key, actors in self.skeletons.items():
            actors.set_visible(self.shown and self._drawn(scene.skeleton(key)))
        self._apply_deviation()
        self._update_overlay()

    def set_shown(self, shown: bool) -> None:
        """Show or hide the whole scene (an empty pane between two groups keeps its actors for
        the next group); a shown scene shows only the skeletons the scene has visible."""
        self.shown = bool(shown)
        for key, actors in self.skeletons.items():
            actors.set_visible(self.shown and self._drawn(self.scene.skeleton(key)))
        for actor in self.floor_actors + self.extra_actors:
            actor.SetVisibility(self.shown)
        self._update_legend()
        if self.scalar_bar is not None:
            self.scalar_bar.SetVisibility(self.shown and self.deviation_mode is not ColourMode.OFF)
        if self.shown:
            self._update_visible_poses()

    def _update_visible_poses(self) -> None:
        shown = [a for a in self.skeletons.values() if self._drawn(a.skeleton)]  # hidden ones are not kept up to date
        if self.position == self.frame:
            for actors in shown:
                actors.show_pose(self.frame)
            return
        points = self.scene.positions_at(self.position, [a.skeleton.key for a in shown])
        for actors in shown:
            actors.show_points(points[actors.skeleton.key])

    def _drawn(self, skeleton) -> bool:
        """Shown in the scene and not left out by solo."""
        return skeleton.visible and not (self.solo and not skeleton.is_template and skeleton.index != self.focus)

    # ----- frame, layout, visibility ----------------------------------------------------------
    def set_frame(self, frame: int) -> None:
        self.set_position(float(int(frame)))

    def set_position(self, position: float) -> None:
        """Show the fractional frame ``position`` (whole frames as recorded, poses between two
        frames slerped per joint)."""
        position = min(max(float(position), 0.0), float(self.scene.frames - 1))
        frame = int(np.floor(position + 1e-9))
        changed = frame != self.frame
        self.frame, self.position = frame, (float(frame) if position - frame < 1e-9 else position)
        if self.deviation_mode is ColourMode.FRAME and changed:
            self._apply_deviation()  # new colours, and the poses
        else:
            self._update_visible_poses()
        self._update_overlay()

    def set_focus(self, index: int | None, solo: bool = False) -> None:
        """Bring source X(index + 1) forward and fade the others (None: all alike); ``solo``
        draws only it among the sources."""
        solo = bool(solo) and index is not None
        if (index, solo) == (self.focus, self.solo) and self.built:
            return
        was_solo = self.solo
        self.focus, self.solo = index, solo
        for actors in self.skeletons.values():
            skeleton = actors.skeleton
            if skeleton.is_template:
                continue
            actors.set_emphasis("normal" if index is None else "focused" if skeleton.index == index else "dimmed")
            actors.set_visible(self.shown and self._drawn(skeleton))
        if was_solo and not solo:
            self._update_visible_poses()  # the sources solo left out were not kept up to date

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
        self.move_to_places()

    def move_to_places(self) -> None:
        """Meshes, labels and floor to where the scene has placed the skeletons."""
        if self.split_renderer is not None:
            for template in self.scene.templates:
                template.label_align = "center"  # one template per view: nothing to keep apart
        if self.floor_actors:
            move_floor(self.floor_actors, self.scene, self.size)
        else:
            self.floor_actors, _ = add_floor(self.plotter, self.scene, self.size)
            if self.split_renderer is not None:
                for actor in self.floor_actors:
                    self.split_renderer.AddViewProp(actor)
        for actor in self.floor_actors:
            actor.SetVisibility(self.shown)
        for actors in self.skeletons.values():
            move_label(actors.label_actor, actors.skeleton.label_position())
            align_label(actors.label_actor, actors.skeleton.label, actors.skeleton.label_align)
        self._update_legend()
        if self.deviation_mode is not ColourMode.OFF:
            self._apply_deviation()  # the scale is the shown templates'
        else:
            self._update_visible_poses()

    def _update_legend(self) -> None:
        """The legend names the templates shown (and the sources), one line under the other."""
        shown = [t.visible for t in self.scene.templates] + [True] * (
            len(self.legend_actors) - len(self.scene.templates)
        )
        restack_corner_lines(self.legend_actors, [self.shown and v for v in shown])

    def set_visible(self, key: str, visible: bool) -> None:
        self.scene.set_visible(key, visible)
        actors = self.skeletons[key]
        drawn = self._drawn(actors.skeleton)
        if drawn:
            self._update_visible_poses()
        actors.set_visible(drawn and self.shown)

    def refresh_template(self, method: str) -> None:
        """Re-read a template skeleton's pose from the scene (after ReviewScene.replace_template)."""
        self._update_visible_poses()
        if self.deviation_mode is not ColourMode.OFF:
            self._apply_deviation()

    # ----- deviation colouring --------------------------------------------------------------
    def set_deviation_mode(self, mode: ColourMode) -> None:
        mode = choose(ColourMode, mode, "deviation mode")
        if mode is self.deviation_mode is ColourMode.OFF:
            return  # nothing coloured, nothing to undo
        self.deviation_mode = mode
        self._apply_deviation()

    def _apply_deviation(self) -> None:
        templates = [self.skeletons[t.key] for t in self.scene.templates]
        if self.deviation_mode is ColourMode.OFF:
            for actors in templates:
                actors.set_deviation(None)
            if self.scalar_bar is not None:
                self.scalar_bar.SetVisibility(False)
            self._update_visible_poses()  # the spheres take their new size with the next pose
            return
        limits = self.scene.deviation_range(self.deviation_mode)
        frame = self.frame if self.deviation_mode is ColourMode.FRAME else None
        for actors in templates:
            actors.set_deviation(self.scene.joint_deviation(actors.skeleton.key, frame), limits)
        self._update_visible_poses()
        if templates:
            self._show_scalar_bar(templates[0].joints_actor.mapper)

    def _show_scalar_bar(self, mapper) -> None:
        title = DEVIATION_TITLE_3D if self.scene.deviation_in_3d else DEVIATION_TITLE
        title += ", this frame" if self.deviation_mode is ColourMode.FRAME else ", all frames"
        if self.scalar_bar is None:
            self.scalar_bar = self.plotter.add_scalar_bar(
                title=title,
                mapper=mapper,
                n_labels=5,
                fmt="%.0f",
                color=TEXT_COLOR,
                vertical=False,
                position_x=0.3,
                position_y=0.035,
                width=0.4,
                height=0.09,
                title_font_size=13,
                label_font_size=11,
            )
            self.scalar_bar.SetTextPositionToPrecedeScalarBar()  # numbers under the bar, clear of the title
        else:
            self.scalar_bar.SetTitle(title)
        self.scalar_bar.SetVisibility(self.shown)

    # ----- pointing ---------------------------------------------------------------------------
    def source_at(self, x: float, y: float) -> int | None:
        """The recording index of the source skeleton drawn nearest display pixel (x, y, origin
        bottom left), or None when no source is near."""
        candidates = []
        for actors in self.skeletons.values():
            skeleton = actors.skeleton
            if skeleton.is_template or not (self.shown and self._drawn(skeleton)):
                continue
            points = np.asarray(actors.mesh.mesh.points)
            bones = actors.bones
            middles = 0.5 * (points[bones[:, 0]] + points[bones[:, 1]]) if len(bones) else points[:0]
            candidates.append(
                (skeleton.index, np.concatenate([points[skeleton.body], middles, [skeleton.label_position()]]))
            )
        renderers = [self.plotter.renderer] + ([self.split_renderer] if self.split_renderer is not None else [])
        return nearest_skeleton(renderers, self.plotter.window_size, candidates, x, y)

    # ----- cameras ---------------------------------------------------------------------------
    def apply_camera(self, preset: CameraPreset) -> None:
        """Frame the whole take from a preset (``review.camera``); FREE leaves the camera alone."""
        preset = choose(CameraPreset, preset, "camera preset")
        if preset is CameraPreset.FREE:
            return
        # the renderer's camera, not plotter.camera: on first use that one frames the scene its
        # own way first, with two renders of the whole scene
        camera = self.plotter.renderer.camera
        camera.is_set = True
        width, height = self.plotter.window_size
        aspect = width * (0.5 if self.split_renderer is not None else 1.0) / max(height, 1)
        pose = frame_scene(self.scene, preset, view_angle=camera.view_angle, aspect=aspect)
        camera.focal_point = pose.focal_point
        camera.position = pose.position
        camera.up = pose.up
        self.plotter.reset_camera_clipping_range()

    def camera_state(self):
        return self.plotter.camera_position

    def restore_camera(self, state) -> None:
        if state is not None:
            self.plotter.camera_position = state
            self.plotter.reset_camera_clipping_range()

    # ----- two viewports ----------------------------------------------------------------------
    @property
    def left_template(self) -> str | None:
        """The template drawn in the left view (the first shown), the others on the right."""
        shown = [t.key for t in self.scene.templates if t.visible] or [t.key for t in self.scene.templates]
        return shown[0] if shown else None

    def set_split(self, split: bool) -> None:
        """The first shown template on the left, the others on the right, each with the same
        sources and floor and one shared camera (another first template: the views are made again)."""
        left = self.left_template if split else None
        if bool(split) == (self.split_renderer is not None) and left == self._split_left:
            return
        if self.split_renderer is not None:
            self._close_split()
        if split:
            templates = [t.key for t in self.scene.templates]
            sources = [a for key, s in self.skeletons.items() if key not in templates for a in s.actors]
            self.split_renderer = open_split(
                self.plotter,
                shared=self.floor_actors + sources,
                moved=self.legend_actors,
                right_only=self._right_only(left),
            )
            self._split_left = left
        self.relayout()
        self.plotter.renderer.ResetCameraClippingRange()

    def _right_only(self, left: str | None) -> list:
        return [a for t in self.scene.templates if t.key != left for a in self.skeletons[t.key].actors]

    def _close_split(self) -> None:
        close_split(self.plotter, self.split_renderer, back=self._right_only(self._split_left) + self.legend_actors)
        self.split_renderer, self._split_left = None, None

    def label_viewport(self, actors):
        """The VTK renderer that draws a skeleton's label (the right half's for the second template in two views)."""
        if self.split_renderer is not None and actors.skeleton.is_template and actors.skeleton.key != self._split_left:
            return self.split_renderer
        return self.plotter.renderer

    def remove(self) -> None:
        if self._label_observer is not None:
            self.plotter.ren_win.RemoveObserver(self._label_observer)
            self._label_observer = None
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
        self.legend_actors, self.overlay_actor, self.floor_actors = [], None, []
