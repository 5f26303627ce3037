"""The metrics pane's 3D measures (docs/method.md §13): a group's figure per joint and template, and the
dataset's summary per template and figure. The numbers are the JSON report's
(``review.dataset_metrics``); a click on a joint opens that group and joint."""

from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QBrush, QColor, QFont
from PySide6.QtWidgets import (
    QAbstractItemView,
    QComboBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from ..core.methods import methods, short_label
from ..core.report import MEDOID
from ..core.results import GroupResult
from ..render.palette import BEST_CELL_BACKGROUND
from ..review import dataset_metrics
from .table_items import NumberItem

FIGURE_CHOICES = (
    ("aligned MPJPE", "mpjpe_aligned"),
    ("plain MPJPE", "mpjpe_plain"),
    ("aligned geodesic (°)", "geodesic_aligned"),
    ("plain geodesic (°)", "geodesic_plain"),
)
WHOLE_BODY = "whole body"  # the group figure: the mean over joints


def template_titles() -> dict[str, str]:
    """Every template a 3D figure can judge: the methods, then the medoid recording."""
    return {**{m.key: m.short_label for m in methods()}, MEDOID: MEDOID}


def number_item(value: float, digits: int = 2) -> QTableWidgetItem:
    return NumberItem(value if value is not None and math.isfinite(value) else None, digits)


class Joints3DTable(QWidget):
    """One 3D figure of the group on screen: the whole body, then each joint, per template."""

    jointActivated = Signal(str, str)  # group, joint

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self._result: GroupResult | None = None
        self.figure_box = QComboBox(
            toolTip="Aligned: along the DTW path to each recording (NA's measure); plain: frame by frame after slerp time normalisation (LA's)"
        )
        for text, figure in FIGURE_CHOICES:
            self.figure_box.addItem(text, figure)
        self.figure_box.currentIndexChanged.connect(lambda _i: self.set_result(self._result))
        self.label = QLabel("3D per joint (docs/method.md §13): no group averaged")
        self.table = QTableWidget(0, 0)
        self.table.setEditTriggers(QAbstractItemView.NoEditTriggers)
        self.table.setSelectionBehavior(QAbstractItemView.SelectRows)
        self.table.verticalHeader().setVisible(False)
        self.table.verticalHeader().setDefaultSectionSize(20)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeToContents)
        self.table.setToolTip("click a joint to open it in the review")
        self.table.cellClicked.connect(self._clicked)
        top = QHBoxLayout()
        top.addWidget(self.label, 1)
        top.addWidget(QLabel("Figure"))
        top.addWidget(self.figure_box)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addLayout(top)
        layout.addWidget(self.table, 1)

    @property
    def figure(self) -> str:
        return self.figure_box.currentData()

    def set_result(self, result: GroupResult | None) -> None:
        self._result = result
        self.table.setSortingEnabled(False)
        self.table.clear()
        measured = result is not None and getattr(result, "pose_errors", None)
        if not measured:
            self.table.setRowCount(0)
            self.table.setColumnCount(0)
            self.label.setText(
                "3D per joint (docs/method.md §13): "
                + ("no group averaged" if result is None else "not measured for this group")
            )
            return
        templates, joints, per_joint, whole = dataset_metrics.group_joint_figures(result, self.figure)
        self.label.setText(
            f"{result.group_path}: 3D error per joint, mean over the {len(result.recording_names)} recordings"
        )
        self.table.setColumnCount(1 + len(templates))
        self.table.setHorizontalHeaderLabels(["Joint"] + [short_label(t) for t in templates])
        self.table.setRowCount(1 + len(joints))
        bold = QFont(self.table.font())
        bold.setBold(True)
        for row, (name, values) in enumerate([(WHOLE_BODY, whole)] + list(zip(joints, per_joint))):
            item = QTableWidgetItem(name)
            item.setData(Qt.UserRole, None if row == 0 else name)
            self.table.setItem(row, 0, item)
            best = int(np.nanargmin(values)) if np.isfinite(values).any() else -1
            for column, value in enumerate(values, start=1):
                item = number_item(float(value))
                if column - 1 == best:
                    item.setBackground(QBrush(QColor(BEST_CELL_BACKGROUND)))  # the template nearest the recordings here
                self.table.setItem(row, column, item)
            if row == 0:
                for column in range(self.table.columnCount()):
                    self.table.item(row, column).setFont(bold)

    def _clicked(self, row: int, _column: int) -> None:
        item = self.table.item(row, 0)
        joint = item.data(Qt.UserRole) if item is not None else None
        if joint and self._result is not None:
            self.jointActivated.emit(self._result.group_path, joint)


class Summary3DTable(QTableWidget):
    """Per template (rows) and 3D figure (columns): mean ± SD over every technique × joint."""

    def __init__(self, parent: QWidget | None = None):
        super().__init__(0, len(FIGURE_CHOICES), parent)
        self.setHorizontalHeaderLabels([text for text, _ in FIGURE_CHOICES])
        self.setEditTriggers(QAbstractItemView.NoEditTriggers)
        self.horizontalHeader().setSectionResizeMode(QHeaderView.Stretch)
        self.verticalHeader().setSectionResizeMode(
            QHeaderView.Stretch
        )  # every template in sight beside Table 1, no scrolling
        self.setToolTip(
            "3D errors over every averaged technique × joint: mean ± SD (the medoid recording is the floor an average must beat)"
        )

    def fill(self, summary: dict[str, dict[str, dict | None]]) -> None:
        self.setRowCount(len(summary))
        self.setVerticalHeaderLabels([short_label(t) for t in summary])
        for row, figures in enumerate(summary.values()):
            for column, (_text, figure) in enumerate(FIGURE_CHOICES):
                cell = figures.get(figure)
                item = QTableWidgetItem("—" if cell is None else f"{cell['mean']:.2f} ± {cell['sd']:.2f}")
                item.setTextAlignment(Qt.AlignCenter)
                self.setItem(row, column, item)
