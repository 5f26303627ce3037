"""The 3D review pane: sources and templates as animated skeletons, with playback and options.

It observes the ``ReviewView`` model (templates, layout, arrangement, colouring, camera, the
recording in focus and solo, the playback position) and draws the group it is given with
``render`` (scene renderer, renderer stage). It draws the playback's fractional position, so
below 1× the poses move between frames at every tick. A pressed camera preset frames every new
scene; the side preset stands the skeletons along the performers' facing so it sees each one in
profile. Pointing at a source skeleton focuses its recording in every view, a click keeps the
focus (``SkeletonPointer``). A new group's scene comes through the ``SceneLoader`` without
holding the GUI thread. Where no OpenGL context can exist the pane says so and its clock and
controls keep working, so frame synchronisation with the channel plots still holds.
"""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QTimer, Signal
from PySide6.QtWidgets import QVBoxLayout, QWidget

from ..core.results import GroupResult
from ..render.stage import RendererStage
from ..review.camera import CameraPreset
from ..review.scene import ColourMode, ReviewScene, available_templates
from ..review.view_state import ReviewView
from .gl_canvas import is_software_renderer, make_canvas, release_canvas
from .observe import observe
from .scene_loader import SceneLoader, errors_of, templates_of
from .skeleton_pointer import SkeletonPointer
from .transport import TransportBar
from .video_export import VideoExport, VideoRequest
from .view_controls import ViewOptionsBar


class SkeletonViewer(QWidget):
    sceneReady = Signal()  # the group given to show_result (or set_result) is on screen now
    sceneFailed = Signal(str)  # the scene of the group given to show_result could not be made

    def __init__(self, view: ReviewView | None = None, parent: QWidget | None = None):
        super().__init__(parent)
        self.view = view or ReviewView()
        self.playback = self.view.playback
        self._result: GroupResult | None = None
        self._scene: ReviewScene | None = None
        self._camera_placed = False
        self._profile = (
            self.view.camera is CameraPreset.SIDE
        )  # the last preset's placement stays while the camera is free
        self._drawing_prepared = False
        self._installing = False  # the switch to a new scene renders once, after it
        canvas, self._plotter, self.unavailable_reason, self.gl_renderer = make_canvas(self)  # reason: why no 3D
        # a software renderer (Mesa llvmpipe) pays a third of a playback frame for the background's gradient
        software = is_software_renderer(self.gl_renderer)
        self.stage = RendererStage(self._plotter, gradient=not software) if self._plotter is not None else None
        self.loader = SceneLoader(self.stage, self._install, self.sceneFailed.emit, self)
        self.exporter = VideoExport(self, self.video_request)
        self.transport = TransportBar(self.playback, self._describe_frame)
        self.options = ViewOptionsBar(self.view, self.set_source_visible, self.exporter.ask)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.setSpacing(4)
        layout.addWidget(canvas, 1)
        layout.addWidget(self.transport)
        layout.addWidget(self.options)
        if self._plotter is not None:
            # orbiting with the mouse leaves the preset: the Free button lights up
            self._plotter.iren.add_observer("StartInteractionEvent", lambda *_: self.view.set_camera(CameraPreset.FREE))
            self.pointer = SkeletonPointer(self._plotter, lambda: self.renderer, self.view, self)
        events = self.view.events
        observe(self, self.playback.events.position, self._show_position)
        for event in (events.templates, events.template_layout, events.arrangement):
            observe(self, event, lambda _value: self._relayout())
        observe(self, events.colour_mode, self._colour_mode_changed)
        observe(self, events.camera, self._camera_changed)
        for event in (events.focus, events.solo):
            observe(self, event, lambda _value: self._focus_changed())
        self._update_controls()

    # ----- what is shown --------------------------------------------------------------------
    def available(self) -> bool:
        return self._plotter is not None

    @property
    def renderer(self):
        """The SceneRenderer drawing the current group (None without a group or without OpenGL)."""
        return self.stage.current if self.stage is not None else None

    def renderer_kept(self):
        """The renderer on screen, or the one kept hidden (empty pane) for the next group."""
        return self.stage.kept() if self.stage is not None else None

    @property
    def scene(self) -> ReviewScene | None:
        return self._scene

    @property
    def result(self) -> GroupResult | None:
        """The group on screen (a group still loading is not: see ``loading``)."""
        return self._result

    @property
    def loading(self) -> bool:
        return self.loader.loading

    def frame(self) -> int:
        """The frame drawn: the model's once a group's scene is on screen (0 before); without
        OpenGL the model's frame."""
        if self.renderer is not None:
            return self.renderer.frame
        return self.playback.frame if self._plotter is None else 0

    # ----- groups ---------------------------------------------------------------------------
    def set_result(self, result: GroupResult | None) -> None:
        """Show ``result`` (None: an empty pane) before returning."""
        self.loader.stop()
        if result is None:
            self._install(None, None, None, None)
            return
        layout = self._layout_wanted(result)
        scene = ReviewScene(list(result.sources), templates_of(result), errors=errors_of(result))
        scene.set_layout(**layout)
        renderer = self.stage.renderer_for(scene) if self.stage is not None else None
        self._install(result, scene, renderer, layout, render_now=True)

    def show_result(self, result: GroupResult | None) -> None:
        """Show ``result`` without holding the GUI thread (``SceneLoader``); what is on screen
        stays until the new scene is complete; sceneReady follows. A later call replaces this one."""
        self.loader.stop()
        if result is None:
            self._install(None, None, None, None)
            return
        self.loader.load(result, self._layout_wanted(result))

    def refresh_templates(self) -> None:
        """The templates changed (LCAC edit or undo): new poses for the same skeletons, in place."""
        self.loader.templates_changed()
        if self._result is None or self._scene is None:
            return
        errors = errors_of(self._result)
        for template in self._scene.templates:
            self._scene.replace_template(template.key, self._result.template(template.key), errors.get(template.key))
            if self.renderer is not None:
                self.renderer.refresh_template(template.key)
        self._render()

    def _layout_wanted(self, result: GroupResult) -> dict:
        """The scene's placement options (``compose_scene``'s) for what the model asks for."""
        view = self.view
        return dict(
            arrangement=view.arrangement,
            overlay_templates=view.overlaid,
            shown=view.templates_to_show(available_templates(result)),
            profile=self._profile,
        )

    def _install(self, result, scene, renderer, layout, render_now: bool = False) -> None:
        """Put ``scene`` drawn by ``renderer`` on screen in one go and render once, now or at the
        next event-loop turn, so that the switch and the first render of the new actors do not
        hold the GUI thread in one piece."""
        self._installing = True
        try:
            self._switch(result, scene, renderer, layout)
        finally:
            self._installing = False
        if render_now or result is None:
            self._render()
        else:
            QTimer.singleShot(0, self._render)
        self.sceneReady.emit()

    def _switch(self, result, scene, renderer, layout) -> None:
        if result is None:
            if self.stage is not None:
                self.stage.clear()
            self._result = self._scene = None
            self.playback.set_time_axis(0, 0.01)
        else:
            if result is not self._result and self._plotter is not None:
                self.pointer.forget()
            self._result, self._scene = result, scene
            wanted = self._layout_wanted(result)
            if layout != wanted:  # the template or arrangement choice changed meanwhile
                scene.set_layout(**wanted)
            if self.stage is not None:
                if renderer is None:
                    renderer = self.stage.renderer_for(scene)  # taken over: moved to the scene's places
                elif layout != wanted:
                    renderer.move_to_places()
                self._show_renderer(renderer)
            self.playback.set_time_axis(result.frames, result.frame_time)
        self.options.sources_button.rebuild(
            self._scene.sources if self._scene else [], list(result.recording_names) if result else []
        )
        self.options.show_methods(available_templates(result) if result else ())
        self._update_controls()
        if self.renderer is not None:
            self.renderer.set_position(self.playback.position)

    def _show_renderer(self, renderer) -> None:
        self.stage.show(renderer)
        renderer.set_focus(self.view.focus, self.view.solo)
        renderer.set_split(self.view.split and sum(t.visible for t in self._scene.templates) > 1)
        renderer.set_deviation_mode(self.view.colour_mode if self._scene.templates else ColourMode.OFF)
        camera = self.stage.last_camera
        if self.view.camera is CameraPreset.FREE and self._camera_placed and camera is not None:
            renderer.restore_camera(camera)  # where the user orbited to stays from group to group
        else:
            renderer.apply_camera(
                self.view.camera if self.view.camera is not CameraPreset.FREE else CameraPreset.FRONT
            )  # a preset frames every new scene
            self._camera_placed = True

    # ----- following the model ----------------------------------------------------------------
    def _show_position(self, position: float) -> None:
        if self.renderer is not None and not self._installing:
            self.renderer.set_position(position)
            self._render()

    def _focus_changed(self) -> None:
        if self.renderer is not None:
            self.renderer.set_focus(self.view.focus, self.view.solo)
            self._render()

    def _relayout(self) -> None:
        if self._scene is None:
            return
        self._scene.set_layout(**self._layout_wanted(self._result))
        renderer = self.renderer
        if renderer is not None:
            for template in self._scene.templates:
                renderer.set_visible(template.key, template.visible)
            renderer.set_split(self.view.split and sum(t.visible for t in self._scene.templates) > 1)
            renderer.move_to_places()
            if self.view.camera is not CameraPreset.FREE:
                renderer.apply_camera(self.view.camera)  # a preset frames the new layout
        self._render()

    def _colour_mode_changed(self, mode: ColourMode) -> None:
        if self.renderer is not None:
            self.renderer.set_deviation_mode(mode)
            self._render()

    def _camera_changed(self, preset: CameraPreset) -> None:
        if preset is CameraPreset.FREE:
            return
        profile = preset is CameraPreset.SIDE
        if profile != self._profile:
            self._profile = profile
            self._relayout()  # frames the new places too
            return
        if self.renderer is not None:
            self.renderer.apply_camera(preset)
            self._camera_placed = True
            self._render()

    def set_source_visible(self, index: int, visible: bool) -> None:
        if self._scene is None:
            return
        key = self._scene.sources[index].key
        if self.renderer is not None:
            self.renderer.set_visible(key, visible)
        else:
            self._scene.set_visible(key, visible)
        self.options.sources_button.show_visible(index, visible)
        self._render()

    # ----- drawing ----------------------------------------------------------------------------
    def _describe_frame(self, frame: int) -> str:
        return f"frame {frame + 1} / {self.playback.frames}  ·  {frame * self.playback.frame_time:.2f} s"

    def _update_controls(self) -> None:
        self.options.set_enabled(self._scene is not None, self._scene is not None and self.renderer is not None)

    def _render(self) -> None:
        # a pane behind another tab need not draw every tick; showEvent catches up
        if self._plotter is not None and self.isVisible():
            self._plotter.render()

    def showEvent(self, event) -> None:
        super().showEvent(event)
        if self._plotter is not None:
            self._plotter.render()
            if not self._drawing_prepared:
                self._drawing_prepared = True
                QTimer.singleShot(0, self._prepare_drawing)

    def _prepare_drawing(self) -> None:
        """Pay the first picture's shader and font costs while the window opens, unless a real
        scene is already there."""
        if self._plotter is None or self.renderer_kept() is not None or self.loading:
            return
        from ..render.warm_up import warm_up

        warm_up(self._plotter)

    def screenshot(self, path, *, controls: bool = False) -> None:
        """The 3D view as a PNG (``controls``: the whole pane, with the transport and options)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if self._plotter is None:
            self.grab().save(str(path))
        elif controls:
            from .export_image import grab_with_views

            grab_with_views(self, [(self._plotter, lambda: self._plotter.screenshot(return_img=True))]).save(str(path))
        else:
            self._plotter.render()
            self._plotter.screenshot(str(path))

    def video_request(self, path: Path, fps: float, size: tuple[int, int]) -> VideoRequest:
        """The scene as it is on screen, for the video export: a preset is re-fitted to the
        video's size, an orbited view is taken as it is."""
        from ..core.errors import MocapInputError

        if self._scene is None:
            raise MocapInputError("no group to export: average one first")
        camera = self.view.camera
        if camera is CameraPreset.FREE:
            camera = self.renderer.camera_state() if self.renderer is not None else CameraPreset.FRONT
        hidden = tuple(s.key for s in self._scene.sources if not s.visible)
        return VideoRequest(
            path=path,
            sources=tuple(self._result.sources),
            templates=templates_of(self._result),
            errors=errors_of(self._result),
            layout=self._layout_wanted(self._result),
            hidden=hidden,
            camera=camera,
            deviation=self.view.colour_mode,
            split=self.view.split,
            speed=self.playback.speed,
            fps=fps,
            size=size,
        )

    def shutdown(self) -> None:
        """Stop playing, loading and exporting, and let the worker threads go (the window is closing)."""
        self.playback.pause()
        self.loader.stop()
        self.loader.jobs.shutdown()
        self.exporter.shutdown()
        if self._plotter is not None:
            release_canvas(self._plotter)
            self._plotter = self.stage = None  # what is still queued (a warm-up, a tick) draws nothing

    def closeEvent(self, event) -> None:
        self.shutdown()
        super().closeEvent(event)
