"""The compare view's two bodies as 2D stick figures (pyqtgraph), where no 3D view can exist: the
template in its method's colour, the student with joints in their deviation colours. Items are
made once and fed new arrays per frame."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg

from ..recognition.compare_scene import CompareScene
from ..render.palette import BACKGROUND_BOTTOM, OUTLINE_COLOR, STUDENT_COLOR, deviation_colors, method_color

JOINT_SIZE, END_SITE_SIZE, HIGHLIGHT_SIZE = 13, 7, 22


class StickFigures2D(pg.PlotWidget):
    def __init__(self):
        super().__init__(background=BACKGROUND_BOTTOM)
        self.setAspectLocked(True)
        self.hideAxis("left")
        self.hideAxis("bottom")
        self.setMenuEnabled(False)
        self.template_bones = pg.PlotDataItem(connect="pairs")
        self.template_joints = pg.ScatterPlotItem(size=9, pen=None)
        self.student_bones = pg.PlotDataItem(connect="pairs", pen=pg.mkPen(STUDENT_COLOR, width=4))
        self.student_joints = pg.ScatterPlotItem(size=JOINT_SIZE, pen=pg.mkPen(OUTLINE_COLOR, width=1))
        self.template_label = pg.TextItem("Template", anchor=(0.5, 0))
        self.student_label = pg.TextItem("Student", color=STUDENT_COLOR, anchor=(0.5, 0))
        for item in (
            self.template_bones,
            self.template_joints,
            self.student_bones,
            self.student_joints,
            self.template_label,
            self.student_label,
        ):
            self.addItem(item)
        self._label_height = 0.0
        self.set_method("la")

    def set_method(self, method: str) -> None:
        """The template in ``method``'s colour."""
        color = method_color(method)
        self.template_bones.setPen(pg.mkPen(color, width=4))
        self.template_joints.setBrush(pg.mkBrush(color))
        self.template_label.setColor(color)

    def fit(self, scene: CompareScene) -> None:
        """Frame both figures over the whole take, with room for the labels above the heads."""
        low, high = scene.bounds()
        height = high[1] - low[1]
        self.setRange(
            xRange=(low[0] - 0.05 * height, high[0] + 0.05 * height),
            yRange=(low[1] - 0.05 * height, high[1] + 0.15 * height),
            padding=0,
        )
        self._label_height = high[1] + 0.12 * height

    def show_frame(self, scene: CompareScene, frame: int, values: np.ndarray, highlighted: int | None) -> None:
        bones = scene.bones.ravel()
        template, student = scene.template_points(frame), scene.student_points(frame)
        self.template_bones.setData(template[bones, 0], template[bones, 1])
        self.template_joints.setData(template[:, 0], template[:, 1])
        self.student_bones.setData(student[bones, 0], student[bones, 1])
        brushes = [
            pg.mkBrush(int(r * 255), int(g * 255), int(b * 255)) for r, g, b in deviation_colors(values, scene.limits)
        ]
        sizes = np.where(np.isfinite(values), JOINT_SIZE, END_SITE_SIZE).astype(float)
        if highlighted is not None:
            sizes[highlighted] = HIGHLIGHT_SIZE
        self.student_joints.setData(student[:, 0], student[:, 1], brush=brushes, size=sizes)
        self.template_label.setPos(float(template[:, 0].mean()), self._label_height)
        self.student_label.setPos(float(student[:, 0].mean()), self._label_height)
