"""The 3D review pane: sources and templates as animated skeletons, with playback controls.

A thin widget over three Qt-free pieces: the playback clock (``review.playback``), the scene
model (``review.scene``) and the renderer (``render.skeleton_actors``). Where no OpenGL context
can exist (``QT_QPA_PLATFORM=offscreen``, a broken driver) the pane says so in words and keeps
its clock and controls working, so frame synchronisation with the channel plots still holds.

A new group's scene takes a few hundred milliseconds to make (forward kinematics of a dozen
recordings, then a dozen skeletons' meshes and actors). ``show_result`` keeps that off the
GUI thread's critical path: the scene model is computed on a helper thread, the actors are added
one skeleton per event-loop turn while the previous group stays on screen, and a group whose
skeletons match the shown ones takes over their meshes and actors instead (only the points move).
``set_result`` does the same at once, for callers that want the scene before it returns.
"""

from __future__ import annotations

import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from PySide6.QtCore import QEvent, Qt, QTimer, Signal
from PySide6.QtGui import QAction, QGuiApplication
from PySide6.QtWidgets import (
    QButtonGroup,
    QCheckBox,
    QComboBox,
    QDoubleSpinBox,
    QFileDialog,
    QHBoxLayout,
    QLabel,
    QMenu,
    QMessageBox,
    QProgressDialog,
    QPushButton,
    QSizePolicy,
    QSlider,
    QToolButton,
    QVBoxLayout,
    QWidget,
)

from ..core.errors import MocapInputError
from ..core.results import GroupResult
from ..review.playback import DEFAULT_SPEED, MAX_SPEED, MIN_SPEED, PlaybackClock
from ..review.scene import ReviewScene

NO_GL_PLATFORMS = {"offscreen", "minimal", "vnc"}  # Qt platforms that cannot host a VTK render window
TICK_MS = 15
TEMPLATE_MODES = (  # text, templates shown, overlaid on one spot, in two viewports
    ("LA and NA side by side", ("la", "na"), False, False),
    ("LA and NA overlaid", ("la", "na"), True, False),
    ("LA | NA in two views", ("la", "na"), True, True),
    ("LA only", ("la",), False, False),
    ("NA only", ("na",), False, False),
)
ARRANGEMENT_MODES = (("Sources in a row", "row"), ("Sources in an arc", "arc"))
COLOUR_MODES = (("Skeleton colours", "off"), ("Deviation at this frame", "frame"), ("Deviation over all frames", "overall"))
CAMERA_BUTTONS = (("Front", "front"), ("Side", "side"), ("Top", "top"), ("Free", "free"))
SCENE_POLL_MS = 5  # how often the GUI thread looks whether the helper thread has the scene
WARM_UP_BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 10 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.01
0 10 0 0 0 0 0 0 0
0 10 0 0 0 0 0 0 10
"""


SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swiftshader", "software rasterizer", "gdi generic")


def probe_opengl() -> tuple[str | None, str]:
    """(why a 3D view cannot start here or None, the OpenGL renderer's name)."""
    platform = QGuiApplication.platformName()
    if platform in NO_GL_PLATFORMS:
        return f"no OpenGL context (Qt platform '{platform}')", ""
    try:
        from PySide6.QtGui import QOffscreenSurface, QOpenGLContext
    except ImportError:
        return "no OpenGL context (Qt was built without OpenGL)", ""
    context = QOpenGLContext()
    if not context.create():
        return "no OpenGL context (the graphics driver refused one)", ""
    surface = QOffscreenSurface()
    surface.create()
    if not (surface.isValid() and context.makeCurrent(surface)):
        return "no OpenGL context (cannot make one current)", ""
    try:
        name = str(context.functions().glGetString(0x1F01) or "")  # GL_RENDERER
    finally:
        context.doneCurrent()
    return None, name


def opengl_unavailable_reason() -> str | None:
    return probe_opengl()[0]


def is_software_renderer(name: str) -> bool:
    return any(s in name.lower() for s in SOFTWARE_RENDERERS)


def compose_scene(sources, templates, *, arrangement: str, overlay_templates: bool, shown_methods) -> ReviewScene:
    """The scene model of a group, placed for the templates shown (runs on the helper thread:
    it reads only the recordings it is given)."""
    scene = ReviewScene(sources, templates, arrangement=arrangement, overlay_templates=overlay_templates)
    for template in scene.templates:
        template.visible = template.key in shown_methods
    scene.place()
    return scene


@dataclass
class _SceneLoading:
    """A group on its way to the screen (``SkeletonViewer.show_result``)."""

    result: GroupResult
    layout: tuple  # (arrangement, overlay, shown methods) the scene is being placed for
    future: Future
    scene: ReviewScene | None = None
    renderer: object = None  # a SceneRenderer being built, or one that takes the scene over
    steps: object = None  # the renderer's build_steps() still to run
    templates_changed: bool = False  # an LCAC edit or undo arrived meanwhile


class SkeletonViewer(QWidget):
    frameChanged = Signal(int)  # emitted whenever the shown frame changes (playback, slider, step)
    sceneReady = Signal()  # the group given to show_result (or set_result) is on screen now

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self.playback = PlaybackClock()
        self._result: GroupResult | None = None
        self._scene: ReviewScene | None = None
        self._renderer = None
        self._plotter = None
        self._shown_frame = 0
        self._camera_preset = "front"
        self._camera_placed = False
        self._last_camera = None  # survives an empty pane between two groups
        self._template_methods: tuple[str, ...] = ("la", "na")
        self._overlay_templates = False
        self._split = False
        self._arrangement = "row"
        self._colour_mode = "off"
        self._last_tick = None
        self._unavailable_reason: str | None = None
        self._spare_renderer = None  # the last group's actors, hidden, for the next group to take over
        self._loading: _SceneLoading | None = None
        self._scene_thread: ThreadPoolExecutor | None = None
        self._drawing_prepared = False
        self._loading_timer = QTimer(self)
        self._loading_timer.timeout.connect(self._continue_loading)

        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.setSpacing(4)
        self._view_area = self._create_view()
        layout.addWidget(self._view_area, 1)
        layout.addLayout(self._create_transport())
        layout.addLayout(self._create_options())

        self._timer = QTimer(self)
        self._timer.setInterval(TICK_MS)
        self._timer.timeout.connect(self._tick)
        self._update_controls()

    # ----- construction -------------------------------------------------------------------------
    def _create_view(self) -> QWidget:
        reason, self.gl_renderer = probe_opengl()
        if reason is None:
            try:
                from pyvistaqt import QtInteractor

                # Anti-aliasing on a software renderer (Mesa llvmpipe) costs 4× (MSAA) to 6× (FXAA)
                # the whole frame, measured here: there the view plays smoothly without it.
                software = is_software_renderer(self.gl_renderer)
                # The interactor is a QOpenGLWidget: in a window of plain widgets it would make Qt
                # compose the whole window through OpenGL on every repaint (20-80 ms per progress
                # bar step under Mesa). In a native child window of its own only this area is
                # composed that way, and the rest of the window repaints as plain raster.
                container = QWidget(self)
                container.setAttribute(Qt.WA_DontCreateNativeAncestors)
                container.setAttribute(Qt.WA_NativeWindow)
                self._plotter = QtInteractor(container, auto_update=False, multi_samples=0 if software else 4)
                self._plotter.set_background("#1c2026", top="#3b434d")
                # VTK's and pyvista's one-letter keys (q quits the render window, w turns every mesh
                # into wireframe, arrows zoom) would fight the workspace's own shortcuts: keys go to Qt
                self._plotter.iren.clear_key_event_callbacks()
                self._plotter.installEventFilter(self)
                # orbiting with the mouse leaves the preset: the Free button lights up
                self._plotter.iren.add_observer("StartInteractionEvent", lambda *_: self._mark_free_camera())
                box = QVBoxLayout(container)
                box.setContentsMargins(0, 0, 0, 0)
                box.addWidget(self._plotter)
                return container
            except Exception as exc:  # any VTK/GL failure must leave a usable window behind
                self._plotter = None
                reason = f"no OpenGL context ({type(exc).__name__}: {exc})"
        self._unavailable_reason = reason
        message = QLabel(f"3D view unavailable: {reason}.\nThe plots, flags and exports still work.")
        message.setObjectName("viewer3dUnavailable")
        message.setAlignment(Qt.AlignCenter)
        message.setWordWrap(True)
        message.setStyleSheet("QLabel { background: #2b3036; color: #e6e9ed; padding: 24px; font-size: 13px; }")
        message.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Expanding)
        return message

    def _create_transport(self) -> QHBoxLayout:
        row = QHBoxLayout()
        row.setContentsMargins(6, 0, 6, 0)
        self.step_back_button = QToolButton(text="◀|", toolTip="Previous frame (←)")
        self.step_back_button.clicked.connect(lambda: self.step(-1))
        self.play_button = QToolButton(text="▶", toolTip="Play / pause (space)")
        self.play_button.setMinimumWidth(34)
        self.play_button.clicked.connect(self.toggle_play)
        self.step_button = QToolButton(text="|▶", toolTip="Next frame (→)")
        self.step_button.clicked.connect(lambda: self.step(1))
        self.slider = QSlider(Qt.Horizontal)
        self.slider.setRange(0, 0)
        self.slider.valueChanged.connect(self.set_frame)
        self.frame_label = QLabel("—")
        self.frame_label.setMinimumWidth(170)
        self.speed_box = QDoubleSpinBox(suffix="×", decimals=2, singleStep=0.05, toolTip="Playback speed; 1× is real time")
        self.speed_box.setRange(MIN_SPEED, MAX_SPEED)
        self.speed_box.setValue(DEFAULT_SPEED)
        self.speed_box.valueChanged.connect(self.set_speed)
        self.loop_box = QCheckBox("Loop", checked=True)
        self.loop_box.toggled.connect(self._set_loop)
        for widget in (self.step_back_button, self.play_button, self.step_button):
            row.addWidget(widget)
        row.addWidget(self.slider, 1)
        row.addWidget(self.frame_label)
        row.addWidget(QLabel("Speed"))
        row.addWidget(self.speed_box)
        row.addWidget(self.loop_box)
        return row

    def _create_options(self) -> QHBoxLayout:
        row = QHBoxLayout()
        row.setContentsMargins(6, 0, 6, 4)
        row.addWidget(QLabel("Camera"))
        self.camera_buttons = QButtonGroup(self)
        self.camera_buttons.setExclusive(True)
        for text, preset in CAMERA_BUTTONS:
            button = QPushButton(text, checkable=True, checked=preset == self._camera_preset)
            button.setProperty("preset", preset)
            button.setMaximumWidth(64)
            button.setToolTip("Orbit with the mouse" if preset == "free" else f"{text} view of the whole scene")
            self.camera_buttons.addButton(button)
            row.addWidget(button)
        self.camera_buttons.buttonClicked.connect(lambda b: self.set_camera(b.property("preset")))
        row.addSpacing(12)
        self.template_box = QComboBox(toolTip="Which templates stand in front, and how")
        for text, methods, overlaid, split in TEMPLATE_MODES:
            self.template_box.addItem(text, (methods, overlaid, split))
        self.template_box.currentIndexChanged.connect(lambda i: self.set_templates(*self.template_box.itemData(i)))
        row.addWidget(self.template_box)
        self.arrangement_box = QComboBox(toolTip="How the source recordings stand behind the templates")
        for text, arrangement in ARRANGEMENT_MODES:
            self.arrangement_box.addItem(text, arrangement)
        self.arrangement_box.currentIndexChanged.connect(lambda i: self.set_arrangement(self.arrangement_box.itemData(i)))
        row.addWidget(self.arrangement_box)
        self.colour_box = QComboBox(toolTip="Colour template joints by mean angular deviation from the sources")
        for text, mode in COLOUR_MODES:
            self.colour_box.addItem(text, mode)
        self.colour_box.currentIndexChanged.connect(lambda i: self.set_colour_mode(self.colour_box.itemData(i)))
        row.addWidget(self.colour_box)
        self.sources_button = QToolButton(text="Sources", toolTip="Show or hide source recordings")
        self.sources_button.setPopupMode(QToolButton.InstantPopup)
        self.sources_menu = QMenu(self.sources_button)
        self.sources_button.setMenu(self.sources_menu)
        row.addWidget(self.sources_button)
        row.addStretch(1)
        self.export_button = QPushButton("Export video…", toolTip="Render the scene to MP4 or GIF at the current speed")
        self.export_button.clicked.connect(self._ask_export_video)
        row.addWidget(self.export_button)
        return row

    # ----- public API (the main window's) --------------------------------------------------------
    def available(self) -> bool:
        return self._plotter is not None

    def unavailable_reason(self) -> str | None:
        return self._unavailable_reason

    @property
    def renderer(self):
        """The SceneRenderer drawing the current group (None without a group or without OpenGL)."""
        return self._renderer

    @property
    def scene(self) -> ReviewScene | None:
        return self._scene

    def renderer_kept(self):
        """The renderer on screen, or the one kept hidden (empty pane) for the next group."""
        return self._renderer or self._spare_renderer

    @property
    def result(self) -> GroupResult | None:
        """The group on screen (a group still loading is not: see ``loading``)."""
        return self._result

    @property
    def loading(self) -> bool:
        return self._loading is not None

    def set_result(self, result: GroupResult | None) -> None:
        """Show ``result`` (None: an empty pane) before returning."""
        self._stop_loading()
        if result is None:
            self._install(None, None, None)
            return
        layout = self._layout_wanted()
        scene = compose_scene(list(result.sources), self._templates_of(result), **self._layout_options(layout))
        renderer = None
        if self._plotter is not None:
            renderer = self._take_over(scene)
            if renderer is None:
                from ..render.skeleton_actors import SceneRenderer

                renderer = SceneRenderer(self._plotter, scene, overlay=False)  # the frame label says it
        self._install(result, scene, renderer)

    def show_result(self, result: GroupResult | None) -> None:
        """Show ``result`` without holding the GUI thread: the scene model is made on a helper
        thread, new actors are added a skeleton per event-loop turn, and what is on screen stays
        until the new scene is complete; sceneReady follows. A later call replaces this one."""
        self._stop_loading()
        if result is None:
            self._install(None, None, None)
            return
        if self._scene_thread is None:
            self._scene_thread = ThreadPoolExecutor(max_workers=1, thread_name_prefix="review-scene")
        layout = self._layout_wanted()
        templates = self._templates_of(result)  # read here: LCAC edits change the result on this thread
        future = self._scene_thread.submit(compose_scene, list(result.sources), templates, **self._layout_options(layout))
        self._loading = _SceneLoading(result=result, layout=layout, future=future)
        self._loading_timer.setInterval(SCENE_POLL_MS)
        self._loading_timer.start()

    def _continue_loading(self) -> None:
        try:
            self._loading_step()
        except Exception:
            self._stop_loading()  # a failed group is dropped once, not retried on every tick
            raise  # on to the window's log through the application's exception hook

    def _loading_step(self) -> None:
        """One short piece of the loading per timer tick: wait for the scene, then one skeleton's
        actors per tick, then the switch (taking over the actors on screen when they fit)."""
        loading = self._loading
        if loading is None:
            self._loading_timer.stop()
            return
        if loading.scene is None:
            if not loading.future.done():
                return
            loading.scene = loading.future.result()  # an error in the scene model surfaces here, on the GUI thread
            if self._plotter is not None and not any(r is not None and r.fits(loading.scene) for r in (self._renderer, self._spare_renderer)):
                from ..render.skeleton_actors import SceneRenderer

                loading.renderer = SceneRenderer(self._plotter, loading.scene, overlay=False, build=False)
                loading.steps = loading.renderer.build_steps()
                self._loading_timer.setInterval(0)  # the actors: as fast as the event loop turns
                return
        if loading.steps is not None:
            try:
                next(loading.steps)
                return
            except StopIteration:
                loading.steps = None
        self._loading = None
        self._loading_timer.stop()
        scene = loading.scene
        if loading.templates_changed:
            for template in scene.templates:
                scene.replace_template(template.key, loading.result.template(template.key))
        renderer = loading.renderer
        if loading.layout != self._layout_wanted():  # the template or arrangement choice changed meanwhile
            self._apply_layout(scene)
            if renderer is not None:
                renderer.relayout()
        if renderer is None and self._plotter is not None:
            renderer = self._take_over(scene)
        self._install(loading.result, scene, renderer, render_now=False)

    def _stop_loading(self) -> None:
        loading, self._loading = self._loading, None
        self._loading_timer.stop()
        if loading is not None and loading.steps is not None:
            loading.renderer.remove()  # the half-built actors of a group nobody waits for any more

    def _take_over(self, scene: ReviewScene):
        """The renderer on screen (or kept from the last group) when its skeletons fit ``scene``,
        moved over to ``scene``; None when new actors are needed."""
        for renderer in (self._renderer, self._spare_renderer):
            if renderer is not None and renderer.fits(scene):
                renderer.rebind(scene)
                return renderer
        return None

    def _templates_of(self, result: GroupResult) -> dict:
        from ..core.results import METHODS

        return {m: result.template(m) for m in METHODS if m in result.methods}

    def _layout_wanted(self) -> tuple:
        return (self._arrangement, self._overlay_templates, self._template_methods)

    @staticmethod
    def _layout_options(layout: tuple) -> dict:
        arrangement, overlay, methods = layout
        return dict(arrangement=arrangement, overlay_templates=overlay, shown_methods=methods)

    def _apply_layout(self, scene: ReviewScene) -> None:
        scene.arrangement = self._arrangement
        scene.overlay_templates = self._overlay_templates
        for template in scene.templates:
            template.visible = template.key in self._template_methods
        scene.place()

    def _install(self, result: GroupResult | None, scene: ReviewScene | None, renderer, render_now: bool = True) -> None:
        """Put ``scene`` drawn by ``renderer`` on screen in one go (the old actors go, or stay
        hidden for the next group when the pane becomes empty) and render once, now or (not
        ``render_now``) at the next event-loop turn, so that the switch and the first render of
        the new actors do not hold the GUI thread in one piece."""
        previous = self._renderer
        if previous is not None:
            self._last_camera = previous.camera_state()
        camera = self._last_camera
        if result is None:
            if previous is not None:
                previous.set_shown(False)
                if self._spare_renderer is not None and self._spare_renderer is not previous:
                    self._spare_renderer.remove()
                self._spare_renderer = previous
        else:
            for old in {id(r): r for r in (previous, self._spare_renderer) if r is not None}.values():
                if old is not renderer:
                    old.remove()
            self._spare_renderer = None
        self._renderer = renderer if result is not None else None
        self._result, self._scene = result, scene
        if result is None:
            self.pause()
            self._rebuild_sources_menu()
            self._update_controls()
            self._render()
            self.sceneReady.emit()
            return
        self.playback.reset(result.frames, result.frame_time)
        self._apply_template_visibility()
        if self._renderer is not None:
            self._renderer.set_shown(True)
            self._renderer.set_split(self._split and len(self._scene.templates) > 1)
            self._renderer.set_deviation_mode(self._colour_mode if self._scene.templates else "off")
            if self._camera_placed and camera is not None:
                self._renderer.restore_camera(camera)  # the camera keeps its place from group to group
            else:
                self._renderer.apply_camera(self._camera_preset if self._camera_preset != "free" else "front")
                self._camera_placed = True
        self._rebuild_sources_menu()
        self._update_controls()
        self._show(self.playback.frame, force=True, render=render_now)
        if not render_now:
            QTimer.singleShot(0, self._render)
        self.sceneReady.emit()

    def refresh_templates(self) -> None:
        """The templates changed (LCAC edit or undo): new poses for the same skeletons, in place."""
        if self._loading is not None:
            self._loading.templates_changed = True  # the group being loaded takes them when it lands
        if self._result is None or self._scene is None:
            return
        for template in self._scene.templates:
            self._scene.replace_template(template.key, self._result.template(template.key))
            if self._renderer is not None:
                self._renderer.refresh_template(template.key)
        self._render()

    def frame(self) -> int:
        return self._shown_frame

    def set_frame(self, frame: int) -> None:
        """Show ``frame``; emits frameChanged only when the frame really changes, so two-way links settle."""
        frame = self.playback.set_frame(int(frame))
        self._show(frame)

    def play(self) -> None:
        if self._scene is None:
            return
        self.playback.play()
        self._last_tick = time.monotonic()
        self._timer.start()
        self._show(self.playback.frame)
        self._update_play_button()

    def pause(self) -> None:
        self.playback.pause()
        self._timer.stop()
        self._update_play_button()

    def toggle_play(self) -> None:
        self.pause() if self.playback.playing else self.play()

    def step(self, n: int = 1) -> None:
        self.pause()  # stepping is for looking closely: the clock stops on the frame stepped to
        self._show(self.playback.step(n))

    def advance(self, dt_seconds: float) -> int:
        """Let ``dt_seconds`` pass on the playback clock (the timer calls this with elapsed time)."""
        frame = self.playback.advance(dt_seconds)
        self._show(frame)
        if not self.playback.playing:
            self.pause()
        return frame

    def set_speed(self, speed: float) -> None:
        self.playback.speed = speed
        if abs(self.speed_box.value() - self.playback.speed) > 1e-9:
            self.speed_box.setValue(self.playback.speed)

    def set_camera(self, preset: str) -> None:
        self._camera_preset = preset
        for button in self.camera_buttons.buttons():
            button.setChecked(button.property("preset") == preset)
        if self._renderer is not None and preset != "free":
            self._renderer.apply_camera(preset)
            self._camera_placed = True
            self._render()

    def set_templates(self, methods, overlaid: bool = False, split: bool = False) -> None:
        """Which templates stand in front: ("la", "na") side by side, overlaid, or in two
        viewports with one camera (split: LA left, NA right, both on the same spot), or one."""
        self._template_methods = tuple(methods)
        two = len(self._template_methods) > 1
        self._split = bool(split) and two
        self._overlay_templates = (bool(overlaid) or self._split) and two
        wanted = (self._template_methods, self._overlay_templates, self._split)
        _select_quietly(self.template_box, lambda data: (tuple(data[0]), data[1], data[2]) == wanted)
        if self._scene is not None:
            self._scene.overlay_templates = self._overlay_templates
        self._apply_template_visibility()
        if self._renderer is not None:
            self._renderer.set_split(self._split and len(self._scene.templates) > 1)
        self._relayout()

    def set_arrangement(self, arrangement: str) -> None:
        """"row" or "arc" for the sources behind the templates."""
        self._arrangement = arrangement
        _select_quietly(self.arrangement_box, lambda data: data == arrangement)
        if self._scene is not None:
            self._scene.arrangement = arrangement
        self._relayout()

    def _relayout(self) -> None:
        if self._scene is None:
            return
        if self._renderer is not None:
            self._renderer.relayout()
            if self._camera_preset != "free":
                self._renderer.apply_camera(self._camera_preset)  # a preset frames the new layout
        else:
            self._scene.place()
        self._render()

    def set_colour_mode(self, mode: str) -> None:
        """"off", "frame" (deviation at the shown frame) or "overall" (over all frames)."""
        self._colour_mode = mode
        _select_quietly(self.colour_box, lambda data: data == mode)
        if self._renderer is not None:
            self._renderer.set_deviation_mode(mode)
            self._render()

    def set_source_visible(self, index: int, visible: bool) -> None:
        if self._scene is None:
            return
        key = self._scene.sources[index].key
        if self._renderer is not None:
            self._renderer.set_visible(key, visible)
        else:
            self._scene.set_source_visible(index, visible)
        actions = [a for a in self.sources_menu.actions() if a.data() is not None]
        if index < len(actions) and actions[index].isChecked() != visible:
            actions[index].setChecked(visible)
        self._render()

    def screenshot(self, path) -> None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if self._plotter is not None:
            self._plotter.render()
            self._plotter.screenshot(str(path))
        else:
            self.grab().save(str(path))

    def export_video(self, path, *, fps: float = 30, size=(800, 600), speed: float | None = None, progress=None, cancel=None) -> int:
        """The scene as MP4 or GIF, rendered off screen at the current speed and colouring."""
        if self._scene is None:
            raise MocapInputError("no group to export: average one first")
        from ..render.video import render_video

        # a preset is re-fitted to the video's size; an orbited view is taken as it is
        camera = self._camera_preset
        if camera == "free":
            camera = self._renderer.camera_state() if self._renderer is not None else "front"
        return render_video(
            self._scene, path, speed=speed or self.playback.speed, fps=fps, size=size, camera=camera,
            deviation=self._colour_mode, split=self._split, progress=progress, cancel=cancel,
        )  # fmt: skip

    # ----- internals -----------------------------------------------------------------------------
    def eventFilter(self, watched, event) -> bool:
        if watched is self._plotter and event.type() in (QEvent.KeyPress, QEvent.KeyRelease):
            event.ignore()  # not consumed by VTK: it travels on to this widget and the window
            if event.type() == QEvent.KeyPress:
                self.keyPressEvent(event)
            return True
        return super().eventFilter(watched, event)

    def _tick(self) -> None:
        now = time.monotonic()
        dt = now - (self._last_tick or now)
        self._last_tick = now
        self.advance(dt)

    def _show(self, frame: int, force: bool = False, render: bool = True) -> None:
        changed = frame != self._shown_frame
        if not (changed or force):
            return
        self._shown_frame = frame
        if self._renderer is not None:
            self._renderer.set_frame(frame)
        self.slider.blockSignals(True)
        self.slider.setValue(frame)
        self.slider.blockSignals(False)
        self._update_frame_label()
        if render:
            self._render()
        if changed:
            self.frameChanged.emit(frame)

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
        """Draw a throwaway two-bone scene once, as soon as the pane is on screen: the first
        picture of each kind of actor compiles OpenGL shaders and builds font textures (50-90 ms
        under Mesa), a one-off cost better paid while the window opens than when the first
        group appears. Skipped once a real scene is there."""
        if self._plotter is None or self._renderer is not None or self._spare_renderer is not None or self._loading is not None:
            return
        from ..core.bvh import parse_bvh
        from ..render.skeleton_actors import SceneRenderer

        figure = parse_bvh(WARM_UP_BVH, source="warm-up")
        renderer = SceneRenderer(self._plotter, ReviewScene([figure, figure], {"la": figure, "na": figure}), overlay=False)
        renderer.apply_camera("front")
        self._plotter.render()
        renderer.remove()
        self._plotter.render()  # the pane shows the empty scene again before anyone sees the other

    def _mark_free_camera(self) -> None:
        self._camera_preset = "free"
        for button in self.camera_buttons.buttons():
            button.setChecked(button.property("preset") == "free")

    def _set_loop(self, loop: bool) -> None:
        self.playback.loop = bool(loop)

    def _apply_template_visibility(self) -> None:
        if self._scene is None:
            return
        for template in self._scene.templates:
            visible = template.key in self._template_methods
            if self._renderer is not None:
                self._renderer.set_visible(template.key, visible)
            else:
                template.visible = visible

    def _rebuild_sources_menu(self) -> None:
        self.sources_menu.clear()
        if self._scene is None:
            return
        show_all = self.sources_menu.addAction("Show all")
        show_all.triggered.connect(lambda: [self.set_source_visible(i, True) for i in range(len(self._scene.sources))])
        hide_all = self.sources_menu.addAction("Hide all")
        hide_all.triggered.connect(lambda: [self.set_source_visible(i, False) for i in range(len(self._scene.sources))])
        self.sources_menu.addSeparator()
        names = self._result.recording_names if self._result is not None else []
        for i, source in enumerate(self._scene.sources):
            name = names[i] if i < len(names) else source.label
            action = QAction(f"{source.label}  {name}", self.sources_menu, checkable=True, checked=source.visible)
            action.setData(i)
            action.toggled.connect(lambda on, i=i: self.set_source_visible(i, on))
            self.sources_menu.addAction(action)

    def _update_controls(self) -> None:
        has_group = self._scene is not None
        self.slider.setRange(0, max(self.playback.frames - 1, 0) if has_group else 0)
        for widget in (self.play_button, self.step_button, self.step_back_button, self.slider, self.sources_button):
            widget.setEnabled(has_group)
        drawing = has_group and self._renderer is not None
        for widget in [self.template_box, self.arrangement_box, self.colour_box, self.export_button, *self.camera_buttons.buttons()]:
            widget.setEnabled(drawing)
        self._update_frame_label()
        self._update_play_button()

    def _update_frame_label(self) -> None:
        if self._scene is None:
            self.frame_label.setText("no group")
            return
        frame = self._shown_frame
        self.frame_label.setText(f"frame {frame + 1} / {self.playback.frames}  ·  {frame * self.playback.frame_time:.2f} s")

    def _update_play_button(self) -> None:
        self.play_button.setText("❚❚" if self.playback.playing else "▶")

    def _ask_export_video(self) -> None:
        if self._scene is None:
            return
        path, _ = QFileDialog.getSaveFileName(self, "Export video", "review.mp4", "MP4 video (*.mp4);;GIF animation (*.gif)")
        if not path:
            return
        dialog = QProgressDialog("Rendering video…", "Cancel", 0, 100, self)
        dialog.setWindowModality(Qt.WindowModal)
        dialog.setMinimumDuration(300)

        def progress(done: int, total: int) -> None:
            dialog.setMaximum(total)
            dialog.setValue(done)
            QGuiApplication.processEvents()

        try:
            count = self.export_video(path, progress=progress, cancel=dialog.wasCanceled)
        except MocapInputError as exc:
            QMessageBox.warning(self, "Export video", exc.describe())
            return
        except KeyboardInterrupt:
            return
        finally:
            dialog.close()
        QMessageBox.information(self, "Export video", f"Wrote {path}\n{count} frames at {self.playback.speed:g}× speed.")

    def shutdown(self) -> None:
        """Stop playing and loading, and let the helper thread go (the window is closing)."""
        self.pause()
        self._stop_loading()
        if self._scene_thread is not None:
            self._scene_thread.shutdown(wait=False, cancel_futures=True)
            self._scene_thread = None

    def closeEvent(self, event) -> None:
        self.shutdown()
        if self._plotter is not None:
            self._plotter.close()
        super().closeEvent(event)


def _select_quietly(box: QComboBox, matches) -> None:
    """Show the entry whose data matches, without re-entering the handler that called this."""
    for i in range(box.count()):
        if matches(box.itemData(i)):
            box.blockSignals(True)
            box.setCurrentIndex(i)
            box.blockSignals(False)
            return
