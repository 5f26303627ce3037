"""Compare a student's recording with a master's template: both played aligned, side by side.

A thin widget over ``recognition.compare_scene`` (what to draw) and ``review.playback`` (the
clock). Where OpenGL is available the figures are 3D skeletons drawn with the review's
renderer meshes (``render.skeleton_actors.SkeletonMesh``: built once, rewritten in place every
frame); elsewhere (``QT_QPA_PLATFORM=offscreen``, no driver) a 2D stick-figure projection drawn
with pyqtgraph takes their place, so the view works wherever Qt does. The student's joints are
coloured by their deviation at the shown frame; below, the deviation over time (mean of the joint angles and the
three joints that deviate most) with a cursor that follows playback and can be dragged, and the
moments of largest deviation marked.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, QTimer, Signal
from PySide6.QtGui import QColor
from PySide6.QtWidgets import (
    QComboBox,
    QDoubleSpinBox,
    QFileDialog,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QToolButton,
    QVBoxLayout,
    QWidget,
)

from ..core.bvh import read_bvh
from ..core.errors import MocapInputError
from ..core.recording import Recording
from ..recognition.compare_scene import VIEWS, CompareScene
from ..review.playback import DEFAULT_SPEED, MAX_SPEED, MIN_SPEED, PlaybackClock
from ..review.scene import DEVIATION_COLORMAP, deviation_colors

TICK_MS = 15
BACKGROUND_TOP = "#3b434d"
TEMPLATE_RGB = tuple(c / 255 for c in (240, 140, 60))
STUDENT_BONE_RGB = tuple(c / 255 for c in (200, 205, 212))
TEMPLATE_PEN = (240, 140, 60)  # the master: orange, as the LA template in the 3D review
STUDENT_BONE_PEN = (200, 205, 212)
CURVE_COLORS = ((93, 173, 226), (88, 214, 141), (245, 176, 65))
BACKGROUND = "#1c2026"


def gradient_stylesheet(colormap: str = DEVIATION_COLORMAP, stops: int = 8) -> str:
    from matplotlib import colormaps

    cmap = colormaps[colormap]
    parts = []
    for i in range(stops):
        r, g, b, _ = cmap(i / (stops - 1))
        parts.append(f"stop:{i / (stops - 1):.3f} rgb({int(r * 255)},{int(g * 255)},{int(b * 255)})")
    return "QLabel { background: qlineargradient(x1:0, y1:0, x2:1, y2:0, " + ", ".join(parts) + "); }"


class _Figures3D:
    """The two skeletons in one PyVista scene; meshes made once per comparison, moved per frame."""

    def __init__(self, parent: QWidget):
        from pyvistaqt import QtInteractor

        self.plotter = QtInteractor(parent, auto_update=False, multi_samples=4)
        self.plotter.set_background(BACKGROUND, top=BACKGROUND_TOP)
        self.template_mesh = None
        self.student_mesh = None

    @property
    def widget(self) -> QWidget:
        return self.plotter

    def set_scene(self, scene: CompareScene) -> None:
        from ..render.skeleton_actors import SkeletonMesh
        from ..review.scene import NO_DEVIATION_COLOR

        self.plotter.clear()
        low, high = scene.space_bounds()
        size = float(high[1] - low[1]) or 1.0
        pose = scene.student_pose
        meshes = []
        for _ in range(2):
            meshes.append(
                SkeletonMesh(
                    pose.bones, pose.positions.shape[1], bone_radius=size * 0.014, joint_radius=size * 0.024,
                    end_site_from=pose.joint_count, sides=12, sphere_resolution=12,
                )  # fmt: skip
            )
        self.template_mesh, self.student_mesh = meshes
        self.template_mesh.update(scene.placed_template(0))
        self.student_mesh.update(scene.placed_student(0))
        style = dict(smooth_shading=True, reset_camera=False, pickable=False, specular=0.3, ambient=0.2)
        self.plotter.add_mesh(self.template_mesh.bones_mesh, color=TEMPLATE_RGB, **style)
        self.plotter.add_mesh(self.template_mesh.joints_mesh, color=TEMPLATE_RGB, scalars=None, **style)
        self.plotter.add_mesh(self.student_mesh.bones_mesh, color=STUDENT_BONE_RGB, **style)
        self.plotter.add_mesh(
            self.student_mesh.joints_mesh, scalars="deviation", cmap=DEVIATION_COLORMAP, clim=scene.limits,
            nan_color=NO_DEVIATION_COLOR, show_scalar_bar=False, **style,
        )  # fmt: skip
        floor = pv_floor(low, high, size)
        self.plotter.add_mesh(floor, color="#262b31", ambient=0.6, pickable=False, reset_camera=False)
        centre = (low + high) / 2
        for text, points in (("Template", scene.placed_template(0)), ("Student", scene.placed_student(0))):
            anchor = np.array([points[:, 0].mean(), high[1] + 0.08 * size, points[:, 2].mean()])
            self.plotter.add_point_labels(
                anchor[None, :], [text], font_size=16, text_color="#e6e9ed", shape=None, show_points=False,
                always_visible=True, name=f"label-{text}",
            )  # fmt: skip
        self._centre, self._size = centre, size
        self.set_camera(scene)

    def set_camera(self, scene: CompareScene) -> None:
        up = np.array([0.0, 1.0, 0.0])
        low, high = scene.space_bounds()
        centre = (low + high) / 2
        width = float(np.max(high - low))
        direction = scene.forward + 0.25 * up if scene.view == "front" else scene.right + 0.25 * up
        direction = direction / np.linalg.norm(direction)
        self.plotter.camera_position = [tuple(centre + direction * width * 1.9), tuple(centre), tuple(up)]
        top = high[1] + 0.16 * (high[1] - low[1])  # room for the labels above the heads
        self.plotter.reset_camera(bounds=(low[0], high[0], low[1], top, low[2], high[2]))
        self.plotter.camera.zoom(1.6)  # VTK fits the bounding sphere, far wider than two standing bodies
        self.plotter.render()

    def show_frame(self, scene: CompareScene, frame: int, values: np.ndarray, highlighted: int | None) -> None:
        self.student_mesh.set_joint_scale(1.0)
        self.student_mesh.set_point_values(values)
        if highlighted is not None:
            scale = np.ones(len(values))
            scale[highlighted] = 1.8
            offsets = self.student_mesh._unit_offsets.reshape(len(values), -1, 3) * scale[:, None, None]
            self.student_mesh._sphere_offsets = offsets.reshape(-1, 3)
        self.template_mesh.update(scene.placed_template(frame))
        self.student_mesh.update(scene.placed_student(frame))
        self.plotter.render()

    def image(self) -> np.ndarray:
        self.plotter.render()
        return self.plotter.screenshot(return_img=True)


def pv_floor(low: np.ndarray, high: np.ndarray, size: float):
    import pyvista as pv

    centre = (low + high) / 2
    span = max(float(high[0] - low[0]), float(high[2] - low[2])) + 0.4 * size
    return pv.Plane(center=(centre[0], low[1] - 0.002 * size, centre[2]), direction=(0, 1, 0), i_size=span, j_size=span)


class CompareView(QWidget):
    frameChanged = Signal(int)

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self._scene: CompareScene | None = None
        self._dataset_root: Path | None = None
        self._template: Recording | None = None
        self._recording: Recording | None = None
        self._highlighted: str | None = None
        self.playback = PlaybackClock()
        self._last_tick = None

        layout = QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        layout.addLayout(self._create_header())
        splitter = QSplitter(Qt.Vertical)
        top = QSplitter(Qt.Horizontal)
        top.addWidget(self._create_figures())
        top.addWidget(self._create_ranking())
        top.setStretchFactor(0, 4)
        top.setStretchFactor(1, 1)
        splitter.addWidget(top)
        splitter.addWidget(self._create_time_plot())
        splitter.setStretchFactor(0, 3)
        splitter.setStretchFactor(1, 1)
        layout.addWidget(splitter, 1)
        layout.addLayout(self._create_transport())

        self._timer = QTimer(self)
        self._timer.setInterval(TICK_MS)
        self._timer.timeout.connect(self._tick)
        self._update_enabled()

    # ----- construction -------------------------------------------------------------------------
    def _create_header(self) -> QHBoxLayout:
        row = QHBoxLayout()
        self.open_template_button = QPushButton("Template…", toolTip="The master's template or recording (BVH)")
        self.open_template_button.clicked.connect(lambda: self._ask_file("template"))
        self.open_recording_button = QPushButton("Recording…", toolTip="The student's recording (BVH)")
        self.open_recording_button.clicked.connect(lambda: self._ask_file("recording"))
        self.title = QLabel("Open a template and a recording, or pick a recording in the recognition tab.")
        self.title.setObjectName("compareTitle")
        self.status = QLabel("")
        self.status.setObjectName("compareStatus")
        self.status.setStyleSheet("QLabel { color: #e74c3c; }")
        row.addWidget(self.open_template_button)
        row.addWidget(self.open_recording_button)
        row.addWidget(self.title, 1)
        row.addWidget(self.status)
        return row

    def _create_figures(self) -> QWidget:
        self.figures3d = None
        self.figures_note = ""
        from .viewer3d import opengl_unavailable_reason

        reason = opengl_unavailable_reason()
        if reason is None:
            try:
                self.figures3d = _Figures3D(self)
            except Exception as exc:  # any VTK/GL failure: fall back to the 2D drawing
                reason = f"{type(exc).__name__}: {exc}"
                self.figures3d = None
        if reason is not None:
            self.figures_note = f"2D drawing ({reason})"
        self.figure_plot = pg.PlotWidget(background=BACKGROUND)
        self.figure_plot.setAspectLocked(True)
        self.figure_plot.hideAxis("left")
        self.figure_plot.hideAxis("bottom")
        self.figure_plot.setMenuEnabled(False)
        self.template_bones = pg.PlotDataItem(connect="pairs", pen=pg.mkPen(TEMPLATE_PEN, width=4))
        self.template_joints = pg.ScatterPlotItem(size=9, brush=pg.mkBrush(TEMPLATE_PEN), pen=None)
        self.student_bones = pg.PlotDataItem(connect="pairs", pen=pg.mkPen(STUDENT_BONE_PEN, width=4))
        self.student_joints = pg.ScatterPlotItem(size=13, pen=pg.mkPen("#101214", width=1))
        for item in (self.template_bones, self.template_joints, self.student_bones, self.student_joints):
            self.figure_plot.addItem(item)
        self.template_label = pg.TextItem("Template", color=TEMPLATE_PEN, anchor=(0.5, 0))
        self.student_label = pg.TextItem("Student", color=STUDENT_BONE_PEN, anchor=(0.5, 0))
        self.figure_plot.addItem(self.template_label)
        self.figure_plot.addItem(self.student_label)
        box = QWidget()
        col = QVBoxLayout(box)
        col.setContentsMargins(0, 0, 0, 0)
        if self.figures3d is not None:
            col.addWidget(self.figures3d.widget, 1)
            self.figure_plot.hide()
        else:
            col.addWidget(self.figure_plot, 1)
        legend = QHBoxLayout()
        legend.addWidget(QLabel("Joint deviation"))
        self.low_label = QLabel("0°")
        self.gradient = QLabel()
        self.gradient.setFixedHeight(12)
        self.gradient.setMinimumWidth(160)
        self.gradient.setStyleSheet(gradient_stylesheet())
        self.high_label = QLabel("—")
        legend.addWidget(self.low_label)
        legend.addWidget(self.gradient, 1)
        legend.addWidget(self.high_label)
        legend.addSpacing(16)
        legend.addWidget(QLabel("View"))
        self.view_box = QComboBox()
        for view in VIEWS:
            self.view_box.addItem(view.capitalize(), view)
        self.view_box.currentIndexChanged.connect(lambda i: self.set_view(self.view_box.itemData(i)))
        legend.addWidget(self.view_box)
        col.addLayout(legend)
        return box

    def _create_ranking(self) -> QWidget:
        self.ranking_table = QTableWidget(0, 3)
        self.ranking_table.setHorizontalHeaderLabels(["Joint", "Mean °", "Max °"])
        self.ranking_table.verticalHeader().setVisible(False)
        self.ranking_table.setEditTriggers(QTableWidget.NoEditTriggers)
        self.ranking_table.setSelectionBehavior(QTableWidget.SelectRows)
        self.ranking_table.setSelectionMode(QTableWidget.SingleSelection)
        header = self.ranking_table.horizontalHeader()
        header.setSectionResizeMode(0, QHeaderView.Stretch)
        header.setSectionResizeMode(1, QHeaderView.ResizeToContents)
        header.setSectionResizeMode(2, QHeaderView.ResizeToContents)
        self.ranking_table.itemSelectionChanged.connect(self._on_joint_selected)
        self.ranking_table.setToolTip("Joint angles by mean deviation after alignment; select one to plot it")
        self.moments_label = QLabel("")
        self.moments_label.setWordWrap(True)
        self.moments_label.setTextInteractionFlags(Qt.TextSelectableByMouse)
        box = QWidget()
        col = QVBoxLayout(box)
        col.setContentsMargins(0, 0, 0, 0)
        col.addWidget(QLabel("Joints, largest deviation first"))
        col.addWidget(self.ranking_table, 1)
        col.addWidget(self.moments_label)
        box.setMinimumWidth(300)
        return box

    def _create_time_plot(self) -> QWidget:
        self.time_plot = pg.PlotWidget(background=BACKGROUND)
        self.time_plot.setLabel("bottom", "time in the recording", units="s")
        self.time_plot.setLabel("left", "deviation", units="°")
        self.time_plot.addLegend(offset=(-10, 10))
        self.time_plot.showGrid(x=True, y=True, alpha=0.2)
        self.mean_curve = self.time_plot.plot(pen=pg.mkPen("w", width=2.5), name="mean of joint angles")
        self.joint_curves = [self.time_plot.plot(pen=pg.mkPen(c, width=1.5), name="—") for c in CURVE_COLORS]
        self.selected_curve = self.time_plot.plot(pen=pg.mkPen((231, 76, 60), width=2, style=Qt.DashLine), name="selected")
        self.moment_points = pg.ScatterPlotItem(size=10, symbol="t", brush=pg.mkBrush(231, 76, 60), pen=None)
        self.time_plot.addItem(self.moment_points)
        self.cursor = pg.InfiniteLine(pos=0, angle=90, movable=True, pen=pg.mkPen((255, 255, 255, 160), width=1.5))
        self.cursor.sigPositionChanged.connect(self._on_cursor_moved)
        self.time_plot.addItem(self.cursor)
        self.time_plot.setMinimumHeight(150)
        return self.time_plot

    def _create_transport(self) -> QHBoxLayout:
        from PySide6.QtWidgets import QSlider

        row = QHBoxLayout()
        self.play_button = QToolButton(text="▶", toolTip="Play / pause")
        self.play_button.setMinimumWidth(34)
        self.play_button.clicked.connect(self.toggle_play)
        self.slider = QSlider(Qt.Horizontal)
        self.slider.setRange(0, 0)
        self.slider.valueChanged.connect(self.set_frame)
        self.frame_label = QLabel("—")
        self.frame_label.setMinimumWidth(230)
        self.speed_box = QDoubleSpinBox(suffix="×", decimals=2, singleStep=0.05, toolTip="Playback speed; 1× is real time")
        self.speed_box.setRange(MIN_SPEED, MAX_SPEED)
        self.speed_box.setValue(DEFAULT_SPEED)
        self.speed_box.valueChanged.connect(self._set_speed)
        row.addWidget(self.play_button)
        row.addWidget(self.slider, 1)
        row.addWidget(self.frame_label)
        row.addWidget(QLabel("Speed"))
        row.addWidget(self.speed_box)
        return row

    # ----- public API ---------------------------------------------------------------------------
    def set_dataset_root(self, path) -> None:
        """Where the file dialogs start."""
        self._dataset_root = Path(path) if path else None

    @property
    def scene(self) -> CompareScene | None:
        return self._scene

    def compare(
        self,
        template: Recording,
        recording: Recording,
        *,
        template_name: str | None = None,
        recording_name: str | None = None,
    ) -> bool:
        """Align and show; on bad input say why in the view and keep what was shown. True if shown."""
        try:
            scene = CompareScene.build(template, recording, view=self.view_box.currentData())
        except MocapInputError as exc:
            self.status.setText(exc.describe())
            return False
        self.pause()
        self._template, self._recording = template, recording
        self._scene = scene
        self.status.setText("")
        c = scene.comparison
        self.title.setText(
            f"<b>{recording_name or recording.name}</b> against <b>{template_name or template.name}</b> — "
            f"{c.frames} frames, aligned by DTW over the joint rotations"
        )
        self.playback.reset(recording.frames, recording.frame_time)
        self.slider.blockSignals(True)
        self.slider.setRange(0, recording.frames - 1)
        self.slider.setValue(0)
        self.slider.blockSignals(False)
        self.high_label.setText(f"{scene.limits[1]:.0f}°")
        self._fill_ranking()
        self._fill_time_plot()
        self._fit_figures()
        if self.figures3d is not None:
            self.figures3d.set_scene(scene)
        self._show_frame(0)
        self._update_enabled()
        return True

    def compare_files(self, template_path, recording_path) -> bool:
        try:
            template = read_bvh(template_path)
            recording = read_bvh(recording_path)
        except MocapInputError as exc:
            self.status.setText(exc.describe())
            return False
        return self.compare(template, recording)

    def frame(self) -> int:
        return self.playback.frame

    def set_frame(self, frame: int) -> None:
        if self._scene is None:
            return
        self.playback.set_frame(int(frame))
        self._show_frame(self.playback.frame)

    def set_view(self, view: str) -> None:
        if self._scene is not None and view in VIEWS:
            self._scene.set_view(view)
            self._fit_figures()
            if self.figures3d is not None:
                self.figures3d.set_scene(self._scene)
            self._show_frame(self.playback.frame)

    def play(self) -> None:
        if self._scene is None:
            return
        self.playback.play()
        self._last_tick = time.perf_counter()
        self._timer.start()
        self.play_button.setText("❚❚")

    def pause(self) -> None:
        self.playback.pause()
        self._timer.stop()
        self.play_button.setText("▶")

    def toggle_play(self) -> None:
        self.pause() if self._timer.isActive() else self.play()

    def highlight_joint(self, joint: str | None) -> None:
        """Plot one joint's deviation dashed and enlarge its dot."""
        self._highlighted = joint
        if self._scene is None or joint not in (self._scene.comparison.joints if self._scene else []):
            self.selected_curve.setData([], [])
        else:
            c = self._scene.comparison
            self.selected_curve.setData(self._times(), c.deviation[:, c.joints.index(joint)])
        self._show_frame(self.playback.frame)

    # ----- drawing ------------------------------------------------------------------------------
    def _times(self) -> np.ndarray:
        return np.arange(self._scene.frames) * self._recording.frame_time

    def _fill_ranking(self) -> None:
        c = self._scene.comparison
        ranking = c.ranking()
        self.ranking_table.blockSignals(True)
        self.ranking_table.setRowCount(len(ranking))
        colours = deviation_colors(np.array([v for _, v in ranking]), self._scene.limits)
        for row, ((name, mean), rgb) in enumerate(zip(ranking, colours)):
            items = [
                QTableWidgetItem(name),
                QTableWidgetItem(f"{mean:.1f}"),
                QTableWidgetItem(f"{c.joint_max[c.joints.index(name)]:.1f}"),
            ]
            items[0].setData(Qt.DecorationRole, QColor.fromRgbF(*rgb))
            for col, item in enumerate(items):
                if col:
                    item.setTextAlignment(Qt.AlignRight | Qt.AlignVCenter)
                self.ranking_table.setItem(row, col, item)
        self.ranking_table.blockSignals(False)
        lines = ["<b>Largest deviations</b>"]
        for m in c.moments:
            lines.append(f"{m.time:.2f} s: {m.joint} {m.joint_deviation:.0f}° (mean {m.deviation:.0f}°)")
        if c.root is not None:
            lines.append(f"Body orientation ({c.root}): mean {c.root_deviation.mean():.0f}°, max {c.root_deviation.max():.0f}°")
        self.moments_label.setText("<br>".join(lines))

    def _fill_time_plot(self) -> None:
        c = self._scene.comparison
        t = self._times()
        self.mean_curve.setData(t, c.over_time)
        legend = self.time_plot.plotItem.legend
        for curve, (name, _) in zip(self.joint_curves, c.ranking()[:3]):
            curve.setData(t, c.deviation[:, c.joints.index(name)])
            label = legend.getLabel(curve)
            if label is not None:
                label.setText(name)
        for curve in self.joint_curves[len(c.ranking()[:3]):]:
            curve.setData([], [])
        self.moment_points.setData([m.time for m in c.moments], [m.deviation for m in c.moments])
        self.selected_curve.setData([], [])
        self.cursor.setBounds((0, t[-1]))
        self.time_plot.setXRange(0, t[-1], padding=0.02)
        self.time_plot.enableAutoRange(axis="y")

    def _fit_figures(self) -> None:
        low, high = self._scene.bounds()
        height = high[1] - low[1]
        self.figure_plot.setRange(
            xRange=(low[0] - 0.05 * height, high[0] + 0.05 * height),
            yRange=(low[1] - 0.05 * height, high[1] + 0.15 * height),
            padding=0,
        )
        self._label_height = high[1] + 0.12 * height

    def _show_frame(self, frame: int) -> None:
        scene = self._scene
        if scene is None:
            return
        bones = scene.bones.ravel()
        template = scene.template_points(frame)
        student = scene.student_points(frame)
        self.template_bones.setData(template[bones, 0], template[bones, 1])
        self.template_joints.setData(template[:, 0], template[:, 1])
        self.student_bones.setData(student[bones, 0], student[bones, 1])
        values = scene.point_deviation(frame)
        colours = deviation_colors(values, scene.limits)
        brushes = [pg.mkBrush(int(r * 255), int(g * 255), int(b * 255)) for r, g, b in colours]
        sizes = np.where(np.isfinite(values), 13, 7).astype(float)
        if self._highlighted in scene.comparison.joints:
            names = list(scene.student_pose.names)
            if self._highlighted in names:
                sizes[names.index(self._highlighted)] = 22
        self.student_joints.setData(student[:, 0], student[:, 1], brush=brushes, size=sizes)
        self.template_label.setPos(float(template[:, 0].mean()), self._label_height)
        self.student_label.setPos(float(student[:, 0].mean()), self._label_height)
        if self.figures3d is not None:
            names = list(scene.student_pose.names)
            highlighted = names.index(self._highlighted) if self._highlighted in names else None
            self.figures3d.show_frame(scene, frame, values, highlighted)
        time_s = frame * self._recording.frame_time
        self.cursor.blockSignals(True)
        self.cursor.setValue(time_s)
        self.cursor.blockSignals(False)
        self.slider.blockSignals(True)
        self.slider.setValue(frame)
        self.slider.blockSignals(False)
        self.frame_label.setText(
            f"frame {frame + 1}/{scene.frames} · template frame {scene.template_frame(frame) + 1}/{self._template.frames}"
            f" · {time_s:.2f} s"
        )
        self.frameChanged.emit(frame)

    # ----- events -------------------------------------------------------------------------------
    def _tick(self) -> None:
        now = time.perf_counter()
        dt, self._last_tick = now - (self._last_tick or now), now
        before = self.playback.frame
        frame = self.playback.advance(dt)
        if frame != before:
            self._show_frame(frame)
        if not self.playback.playing:
            self.pause()

    def _set_speed(self, speed: float) -> None:
        self.playback.speed = speed

    def _on_cursor_moved(self) -> None:
        if self._scene is None:
            return
        frame = int(round(self.cursor.value() / self._recording.frame_time))
        self.set_frame(min(max(frame, 0), self._scene.frames - 1))

    def _on_joint_selected(self) -> None:
        rows = {i.row() for i in self.ranking_table.selectedItems()}
        if not rows:
            self.highlight_joint(None)
            return
        self.highlight_joint(self.ranking_table.item(min(rows), 0).text())

    def _ask_file(self, which: str) -> None:
        start = str(self._dataset_root) if self._dataset_root else ""
        path, _ = QFileDialog.getOpenFileName(self, f"Open the {which}", start, "BVH files (*.bvh);;All files (*)")
        if not path:
            return
        try:
            recording = read_bvh(path)
        except MocapInputError as exc:
            self.status.setText(exc.describe())
            return
        if which == "template":
            self._template = recording
        else:
            self._recording = recording
        if self._template is not None and self._recording is not None:
            self.compare(self._template, self._recording)
        else:
            self.title.setText(f"{which.capitalize()} {recording.name} loaded; now open the other file.")

    def _update_enabled(self) -> None:
        has = self._scene is not None
        for widget in (self.play_button, self.slider, self.speed_box, self.view_box):
            widget.setEnabled(has)

    def screenshot(self, path) -> None:
        """The whole view as a PNG; the 3D figures are rendered by VTK and painted in place
        (a plain widget grab cannot read an OpenGL surface)."""
        image = self.grab().toImage()
        if self.figures3d is not None and self.figures3d.widget.isVisible():
            from PySide6.QtGui import QImage, QPainter

            pixels = np.ascontiguousarray(self.figures3d.image()[..., :3])
            h, w = pixels.shape[:2]
            rendered = QImage(pixels.data, w, h, 3 * w, QImage.Format_RGB888).copy()
            widget = self.figures3d.widget
            corner = widget.mapTo(self, widget.rect().topLeft())
            ratio = image.devicePixelRatio() or 1.0
            painter = QPainter(image)
            painter.drawImage(
                int(corner.x() * ratio), int(corner.y() * ratio),
                rendered.scaled(int(widget.width() * ratio), int(widget.height() * ratio)),
            )  # fmt: skip
            painter.end()
        image.save(str(path))
