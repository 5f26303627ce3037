"""Compare a student's recording with a master's template: both played aligned, side by side.

What is drawn comes from ``recognition.compare_scene`` (the alignment and the placed figures),
the clock is a ``review.playback.Playback`` model with the shared transport controls. Where
OpenGL is available the figures are 3D skeletons (``render.compare_figures``), elsewhere 2D stick
figures (``StickFigures2D``), so the view works wherever Qt does. The student's joints are
coloured by their deviation at the shown frame; below, the deviation over time (mean of the joint
angles and the three joints that deviate most) with a cursor that follows playback and can be
dragged, and the moments of largest deviation marked. Aligning two files runs as a worker job.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QColor
from PySide6.QtWidgets import (
    QComboBox,
    QFileDialog,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from ..recognition.compare_scene import CompareScene, Viewpoint
from ..render.palette import (
    BACKGROUND_BOTTOM,
    DEVIATION_COLORMAP,
    HIGHLIGHT_COLOR,
    MEAN_CURVE_COLOR,
    RANKED_JOINT_COLORS,
    TEXT_COLOR,
    colormap_rgb,
    deviation_colors,
    rgb255,
)
from ..review.background import RunNow
from ..review.compare_model import CompareModel, CompareSide
from .observe import observe, quietly
from .transport import TransportBar
from .workers import JobRunner

NOTHING_COMPARED = "Open a template and a recording, or pick a recording in the recognition tab."


def gradient_stylesheet(colormap: str = DEVIATION_COLORMAP, stops: int = 8) -> str:
    fractions = [i / (stops - 1) for i in range(stops)]
    parts = [
        f"stop:{f:.3f} rgb({int(r * 255)},{int(g * 255)},{int(b * 255)})"
        for f, (r, g, b) in zip(fractions, colormap_rgb(colormap, fractions))
    ]
    return "QLabel { background: qlineargradient(x1:0, y1:0, x2:1, y2:0, " + ", ".join(parts) + "); }"


class CurveLegend(QWidget):
    """A row of coloured line marks and names, one per curve (an entry with no name is hidden)."""

    def __init__(self, entries: list[tuple[str, str, str]]):
        super().__init__()
        self.setObjectName("curveLegend")
        self.setAttribute(Qt.WA_StyledBackground)  # on the plot's dark background, where the white mean line shows
        self.setStyleSheet(f"#curveLegend {{ background: {BACKGROUND_BOTTOM}; }} QLabel {{ color: {TEXT_COLOR}; }}")
        row = QHBoxLayout(self)
        row.setContentsMargins(8, 3, 8, 3)
        row.setSpacing(14)
        self.labels: list[QLabel] = []
        for name, color, style in entries:
            label = QLabel()
            label.setProperty(
                "mark", f'<span style="color:{color}; font-weight:bold">{"╍╍" if style == "dash" else "━━"}</span>'
            )
            self.labels.append(label)
            row.addWidget(label)
            self.set_entry(len(self.labels) - 1, name)
        row.addStretch(1)

    def set_entry(self, index: int, name: str | None) -> None:
        label = self.labels[index]
        label.setVisible(name is not None)
        if name is not None:
            label.setText(f"{label.property('mark')} {name}")

    def names(self) -> list[str]:
        return [label.text().split("</span> ", 1)[1] for label in self.labels if not label.isHidden()]


class CompareView(QWidget):
    """The Compare page over its ``CompareModel``: it draws the model's pair and sends it commands."""

    comparisonShown = Signal()  # a new comparison is on screen (the model's ``scene``)

    def __init__(self, model: CompareModel | None = None, parent: QWidget | None = None):
        super().__init__(parent)
        self.model = model or CompareModel()
        self.playback = self.model.playback
        self.jobs = JobRunner("compare", self)
        self.model.set_background(self.jobs)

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
        self.transport = TransportBar(self.playback, self._describe_frame, steps=False, loop=False)
        self.transport.frame_label.setMinimumWidth(230)
        layout.addWidget(self.transport)
        events = self.model.events
        observe(self, self.playback.events.frame, self._show_frame)
        observe(self, events.scene, lambda _scene: self._show_scene())
        observe(self, events.status, lambda text: self.status.setText(text))
        observe(self, events.viewpoint, self._viewpoint_changed)
        observe(self, events.joint, lambda _joint: self._show_joint())
        for event in (events.template_file, events.recording_file):
            observe(self, event, lambda _path: self._say_chosen())
        self._update_enabled()

    # ----- construction -------------------------------------------------------------------------
    def _create_header(self) -> QHBoxLayout:
        row = QHBoxLayout()
        self.open_template_button = QPushButton("Template…", toolTip="The master's template or recording (BVH)")
        self.open_template_button.clicked.connect(lambda: self._ask_file(CompareSide.TEMPLATE))
        self.open_recording_button = QPushButton("Recording…", toolTip="The student's recording (BVH)")
        self.open_recording_button.clicked.connect(lambda: self._ask_file(CompareSide.RECORDING))
        self.title = QLabel(NOTHING_COMPARED)
        self.title.setObjectName("compareTitle")
        self.status = QLabel("")
        self.status.setObjectName("compareStatus")
        self.status.setStyleSheet(f"QLabel {{ color: {HIGHLIGHT_COLOR}; }}")
        row.addWidget(self.open_template_button)
        row.addWidget(self.open_recording_button)
        row.addWidget(self.title, 1)
        row.addWidget(self.status)
        return row

    def _create_figures(self) -> QWidget:
        from ..render.compare_figures import CompareFigures
        from .compare_figures2d import StickFigures2D
        from .gl_canvas import make_canvas

        canvas, plotter, reason, _ = make_canvas(self, multi_samples=4, native=False)
        self.figures3d = CompareFigures(plotter) if plotter is not None else None
        self.figures_note = f"2D drawing ({reason})" if reason else ""
        self.figure_plot = StickFigures2D() if plotter is None else None
        self.figures_widget = canvas if plotter is not None else self.figure_plot
        box = QWidget()
        col = QVBoxLayout(box)
        col.setContentsMargins(0, 0, 0, 0)
        col.addWidget(self.figures_widget, 1)
        legend = QHBoxLayout()
        legend.addWidget(QLabel("Joint deviation"))
        self.low_label = QLabel("0°")
        self.gradient = QLabel()
        self.gradient.setFixedHeight(12)
        self.gradient.setMinimumWidth(160)
        self.gradient.setStyleSheet(gradient_stylesheet())
        self.high_label = QLabel("—")
        for widget, stretch in ((self.low_label, 0), (self.gradient, 1), (self.high_label, 0)):
            legend.addWidget(widget, stretch)
        legend.addSpacing(16)
        legend.addWidget(QLabel("View"))
        self.view_box = QComboBox()
        for viewpoint in Viewpoint:
            self.view_box.addItem(viewpoint.value.capitalize(), viewpoint)
        self.view_box.currentIndexChanged.connect(lambda i: self.model.set_viewpoint(self.view_box.itemData(i)))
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
        self.ranking_table.itemSelectionChanged.connect(self._joint_selected)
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
        self.time_plot = pg.PlotWidget(background=BACKGROUND_BOTTOM)
        self.time_plot.setLabel("bottom", "time in the recording", units="s")
        self.time_plot.setLabel("left", "deviation", units="°")
        self.time_plot.showGrid(x=True, y=True, alpha=0.2)
        self.mean_curve = self.time_plot.plot(pen=pg.mkPen(MEAN_CURVE_COLOR, width=2.5))
        self.joint_curves = [self.time_plot.plot(pen=pg.mkPen(c, width=1.5)) for c in RANKED_JOINT_COLORS]
        self.selected_curve = self.time_plot.plot(pen=pg.mkPen(HIGHLIGHT_COLOR, width=2, style=Qt.DashLine))
        self.moment_points = pg.ScatterPlotItem(
            size=10, symbol="t", brush=pg.mkBrush(*rgb255(HIGHLIGHT_COLOR)), pen=None
        )
        self.time_plot.addItem(self.moment_points)
        self.cursor = pg.InfiniteLine(pos=0, angle=90, movable=True, pen=pg.mkPen((255, 255, 255, 160), width=1.5))
        self.cursor.sigPositionChanged.connect(self._on_cursor_moved)
        self.time_plot.addItem(self.cursor)
        self.time_plot.setMinimumHeight(120)
        # the legend is a row above the plot, not a box inside it, so it never covers a curve
        self.legend = CurveLegend(
            [("mean of joint angles", MEAN_CURVE_COLOR, "solid")]
            + [(None, c, "solid") for c in RANKED_JOINT_COLORS]
            + [(None, HIGHLIGHT_COLOR, "dash")]
        )
        box = QWidget()
        col = QVBoxLayout(box)
        col.setContentsMargins(0, 0, 0, 0)
        col.setSpacing(2)
        col.addWidget(self.legend)
        col.addWidget(self.time_plot, 1)
        return box

    # ----- what the model says -----------------------------------------------------------------
    @property
    def scene(self) -> CompareScene | None:
        return self.model.scene

    def _show_scene(self) -> None:
        """A new aligned pair: every part of the page drawn again (the figures from its first frame)."""
        model, scene = self.model, self.model.scene
        self.title.setText(
            f"<b>{model.recording_name}</b> against <b>{model.template_name}</b> — "
            f"{scene.comparison.frames} frames, aligned by DTW over the joint rotations"
        )
        self.high_label.setText(f"{scene.limits[1]:.0f}°")
        self._fill_ranking()
        self._fill_time_plot()
        self._set_figures()
        self.transport.refresh()
        self._show_frame(self.playback.frame)
        self._update_enabled()
        self.comparisonShown.emit()

    def _viewpoint_changed(self, viewpoint: Viewpoint) -> None:
        quietly(self.view_box, lambda: self.view_box.setCurrentIndex(self.view_box.findData(viewpoint)))
        if self.scene is not None:
            self._set_figures()
            self._show_frame(self.playback.frame)

    def _show_joint(self) -> None:
        """The joint picked in the ranking plotted dashed, its dot enlarged."""
        joint, scene = self.model.joint, self.scene
        if scene is None or joint not in scene.comparison.joints:
            self.selected_curve.setData([], [])
            self.legend.set_entry(len(RANKED_JOINT_COLORS) + 1, None)
        else:
            c = scene.comparison
            self.selected_curve.setData(self._times(), c.deviation[:, c.joints.index(joint)])
            self.legend.set_entry(len(RANKED_JOINT_COLORS) + 1, f"{joint} (selected)")
        self._show_frame(self.playback.frame)

    def _say_chosen(self) -> None:
        """One of the two files chosen: which, and that the other is missing."""
        chosen = {CompareSide.TEMPLATE: self.model.template_file, CompareSide.RECORDING: self.model.recording_file}
        if sum(path is not None for path in chosen.values()) == 1:
            side, path = next((side, path) for side, path in chosen.items() if path is not None)
            self.title.setText(f"{side.value.capitalize()} {path.name} chosen; now open the other file.")

    def shutdown(self) -> None:
        self.playback.pause()
        self.jobs.shutdown()
        self.model.set_background(RunNow())  # the model outlives this page and its thread
        if self.figures3d is not None:
            from .gl_canvas import release_canvas

            release_canvas(self.figures3d.plotter)

    def closeEvent(self, event) -> None:  # a Compare view on its own (a child is never closed)
        self.shutdown()
        super().closeEvent(event)

    # ----- drawing ------------------------------------------------------------------------------
    def _times(self) -> np.ndarray:
        return np.arange(self.scene.frames) * self.scene.recording.frame_time

    def _describe_frame(self, frame: int) -> str:
        scene = self.scene
        if scene is None:
            return "—"
        return (
            f"frame {frame + 1}/{scene.frames} · template frame {scene.template_frame(frame) + 1}/{scene.template.frames}"
            f" · {frame * scene.recording.frame_time:.2f} s"
        )

    def _set_figures(self) -> None:
        if self.figures3d is not None:
            self.figures3d.set_scene(self.scene, self.model.method)
        else:
            self.figure_plot.set_method(self.model.method)
            self.figure_plot.fit(self.scene)

    def _fill_ranking(self) -> None:
        c = self.scene.comparison
        ranking = c.ranking()
        colours = deviation_colors(np.array([v for _, v in ranking]), self.scene.limits)

        def fill():
            self.ranking_table.setRowCount(len(ranking))
            for row, ((name, mean), rgb) in enumerate(zip(ranking, colours)):
                maximum = c.joint_max[c.joints.index(name)]
                items = [QTableWidgetItem(name), QTableWidgetItem(f"{mean:.1f}"), QTableWidgetItem(f"{maximum:.1f}")]
                items[0].setData(Qt.DecorationRole, QColor.fromRgbF(*rgb))
                for col, item in enumerate(items):
                    if col:
                        item.setTextAlignment(Qt.AlignRight | Qt.AlignVCenter)
                    self.ranking_table.setItem(row, col, item)

        quietly(self.ranking_table, fill)
        lines = ["<b>Largest deviations</b>"]
        for m in c.moments:
            lines.append(f"{m.time:.2f} s: {m.joint} {m.joint_deviation:.0f}° (mean {m.deviation:.0f}°)")
        if c.root is not None:
            lines.append(
                f"Body orientation ({c.root}): mean {c.root_deviation.mean():.0f}°, max {c.root_deviation.max():.0f}°"
            )
        self.moments_label.setText("<br>".join(lines))

    def _fill_time_plot(self) -> None:
        c = self.scene.comparison
        t = self._times()
        self.mean_curve.setData(t, c.over_time)
        top = c.ranking()[:3]
        for i, (curve, (name, _)) in enumerate(zip(self.joint_curves, top)):
            curve.setData(t, c.deviation[:, c.joints.index(name)])
            self.legend.set_entry(1 + i, name)
        for i, curve in enumerate(self.joint_curves[len(top) :], start=len(top)):
            curve.setData([], [])
            self.legend.set_entry(1 + i, None)
        self.moment_points.setData([m.time for m in c.moments], [m.deviation for m in c.moments])
        self.selected_curve.setData([], [])
        self.legend.set_entry(len(RANKED_JOINT_COLORS) + 1, None)
        self.cursor.setBounds((0, t[-1]))
        self.time_plot.setXRange(0, t[-1], padding=0.02)
        self.time_plot.enableAutoRange(axis="y")

    def _show_frame(self, frame: int) -> None:
        scene = self.scene
        if scene is None:
            return
        frame = min(frame, scene.frames - 1)
        values = scene.point_deviation(frame)
        names = list(scene.student_pose.names)
        joint = self.model.joint
        highlighted = names.index(joint) if joint in names and joint in scene.comparison.joints else None
        figures = self.figures3d or self.figure_plot
        figures.show_frame(scene, frame, values, highlighted)
        quietly(self.cursor, lambda: self.cursor.setValue(frame * scene.recording.frame_time))

    # ----- events -------------------------------------------------------------------------------
    def _on_cursor_moved(self) -> None:
        if self.scene is not None:
            frame = int(round(self.cursor.value() / self.scene.recording.frame_time))
            self.playback.set_frame(min(max(frame, 0), self.scene.frames - 1))

    def _joint_selected(self) -> None:
        rows = {i.row() for i in self.ranking_table.selectedItems()}
        self.model.select_joint(self.ranking_table.item(min(rows), 0).text() if rows else None)

    def _ask_file(self, side: CompareSide) -> None:
        start = str(self.model.folder) if self.model.folder else ""
        path, _ = QFileDialog.getOpenFileName(self, f"Open the {side.value}", start, "BVH files (*.bvh);;All files (*)")
        if path:
            self.model.choose_file(side, path)

    def _update_enabled(self) -> None:
        has = self.scene is not None
        for widget in (self.transport, self.view_box):
            widget.setEnabled(has)

    def screenshot(self, path) -> None:
        """The whole view as a PNG, the 3D figures painted in."""
        from .export_image import grab_with_views

        views = [(self.figures_widget, self.figures3d.image)] if self.figures3d is not None else []
        grab_with_views(self, views).save(str(path))
