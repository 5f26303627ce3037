"""Metrics: the selected group's RMSD and DTWn per channel and its 3D errors per joint (docs/method.md §13),
and Table 1, the 3D summary and the heatmaps of the whole dataset (Figs. 11–14: techniques ×
channels; in 3D techniques × joints, per template). Clicking a cell opens that group and channel,
or that group and joint."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import (
    QAbstractItemView,
    QComboBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from ..core.methods import paper_methods
from ..core.metrics import PAPER_TABLE1
from ..core.results import GroupResult
from ..render.palette import FLAGGED_COLOR, METRIC_COLORMAP
from .metrics_3d import FIGURE_CHOICES, Joints3DTable, Summary3DTable, template_titles
from .table_items import NumberItem, VerticalHeader

METRIC_COLUMNS = tuple((metric, method) for metric in ("rmsd", "dtwn") for method in paper_methods())  # Table 1's
HEATMAP_METRICS = (("RMSD", "rmsd"), ("DTWn", "dtwn")) + FIGURE_CHOICES  # channels for the first two, joints in 3D
STATISTICS = (("max", "max"), ("min", "min"), ("mean", "mean ± SD"), ("median", "median"))


class MetricsPane(QWidget):
    cellActivated = Signal(str, str)  # group, channel
    jointActivated = Signal(str, str)  # group, joint (a 3D figure's cell)
    averageAllRequested = Signal()

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self._rows: list[str] = []
        self._columns: list[str] = []
        self._matrix_source = None  # callable(metric, method) -> rows, columns, matrix
        self._joint_source = None  # callable(template, figure) -> rows, joints, matrix
        self._summary_3d_source = None  # callable() -> template -> figure -> statistics
        self._heatmap_joints = False  # the heatmap's columns are joints (a 3D figure)
        self.tabs = QTabWidget()
        self.tabs.addTab(self._build_group_page(), "This group")
        self.tabs.addTab(self._build_dataset_page(), "Dataset: Table 1 and heatmaps")
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(self.tabs)

        self.group_table.cellClicked.connect(self._group_cell_clicked)
        self.joints_3d.jointActivated.connect(self.jointActivated)
        self.heatmap.cellClicked.connect(self._heatmap_clicked)
        self.heatmap_choice.currentIndexChanged.connect(lambda _i: self._heatmap_metric_changed())
        self.heatmap_template.currentIndexChanged.connect(lambda _i: self.refresh_dataset())
        self.average_all_button.clicked.connect(self.averageAllRequested)
        self._group_path: str | None = None
        self._table1_source = None

    def _build_group_page(self) -> QWidget:
        self.group_label = QLabel("No group averaged")
        self.group_table = QTableWidget(0, 6)
        self.group_table.setHorizontalHeaderLabels(["Channel", "RMSD LA", "RMSD NA", "DTWn LA", "DTWn NA", "Flag"])
        self.group_table.setSortingEnabled(True)
        self.group_table.setEditTriggers(QAbstractItemView.NoEditTriggers)
        self.group_table.setSelectionBehavior(QAbstractItemView.SelectRows)
        self.group_table.verticalHeader().setVisible(False)
        self.group_table.verticalHeader().setDefaultSectionSize(20)
        self.group_table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeToContents)
        self.group_table.horizontalHeader().setStretchLastSection(True)
        channels = QWidget()
        channels_layout = QVBoxLayout(channels)
        channels_layout.setContentsMargins(0, 0, 0, 0)
        channels_layout.addWidget(self.group_label)
        channels_layout.addWidget(self.group_table)
        self.joints_3d = Joints3DTable()
        split = QSplitter(Qt.Vertical)
        split.addWidget(channels)
        split.addWidget(self.joints_3d)
        group_page = QWidget()
        group_layout = QVBoxLayout(group_page)
        group_layout.setContentsMargins(2, 2, 2, 2)
        group_layout.addWidget(split)
        return group_page

    def _build_dataset_page(self) -> QWidget:
        self.table1 = QTableWidget(4, 4)
        self.table1.setHorizontalHeaderLabels([f"{m.upper()} {a.upper()}" for m, a in METRIC_COLUMNS])
        self.table1.setVerticalHeaderLabels([label for _, label in STATISTICS])
        self.table1.setEditTriggers(QAbstractItemView.NoEditTriggers)
        self.table1.horizontalHeader().setSectionResizeMode(QHeaderView.Stretch)
        self.table1.setToolTip("in brackets: the paper's Table 1 (28 techniques × 48 channels, another athlete)")
        self.table1.setMaximumHeight(150)
        self.table1.verticalHeader().setSectionResizeMode(QHeaderView.Stretch)
        self.dataset_label = QLabel("Average groups to fill Table 1 and the heatmaps")
        self.heatmap_choice = QComboBox(toolTip="RMSD and DTWn per channel (the paper's), or a 3D error per joint")
        for text, key in HEATMAP_METRICS:
            self.heatmap_choice.addItem(text, key)
        self.heatmap_template = QComboBox(toolTip="The template judged")
        for key, text in template_titles().items():
            self.heatmap_template.addItem(text, key)
        self.summary_3d = Summary3DTable()
        self.summary_3d.setMaximumHeight(150)
        self.average_all_button = QPushButton("Average all")
        self.heatmap = QTableWidget(0, 0)
        self.heatmap.setEditTriggers(QAbstractItemView.NoEditTriggers)
        self.heatmap.setHorizontalHeader(VerticalHeader(self.heatmap))
        self.heatmap.horizontalHeader().setDefaultSectionSize(30)
        self.heatmap.horizontalHeader().setMinimumSectionSize(20)
        self.heatmap.verticalHeader().setDefaultSectionSize(18)
        self.heatmap.setToolTip("click a cell to open that group and channel")
        top = QHBoxLayout()
        top.addWidget(self.dataset_label, 1)
        top.addWidget(QLabel("Heatmap"))
        top.addWidget(self.heatmap_choice)
        top.addWidget(self.heatmap_template)
        top.addWidget(self.average_all_button)
        dataset_page = QWidget()
        dataset_layout = QVBoxLayout(dataset_page)
        dataset_layout.setContentsMargins(2, 2, 2, 2)
        dataset_layout.addLayout(top)
        tables = QSplitter(Qt.Horizontal)
        tables.addWidget(self.table1)
        tables.addWidget(self.summary_3d)
        splitter = QSplitter(Qt.Vertical)
        splitter.addWidget(tables)
        splitter.addWidget(self.heatmap)
        dataset_layout.addWidget(splitter)
        return dataset_page

    def set_sources(self, matrix_source, table1_source, joint_source=None, summary_3d_source=None) -> None:
        """Where the dataset's figures come from (the workspace's ``metric_matrix``, ``table1``,
        ``joint_matrix`` and ``summary_3d``)."""
        self._matrix_source = matrix_source
        self._table1_source = table1_source
        self._joint_source = joint_source
        self._summary_3d_source = summary_3d_source

    def _heatmap_metric_changed(self) -> None:
        """RMSD and DTWn judge the paper's templates only."""
        in_3d = self.heatmap_choice.currentData() not in ("rmsd", "dtwn")
        model = self.heatmap_template.model()
        for i in range(self.heatmap_template.count()):
            model.item(i).setEnabled(in_3d or self.heatmap_template.itemData(i) in paper_methods())
        if not in_3d and self.heatmap_template.currentData() not in paper_methods():
            self.heatmap_template.setCurrentIndex(0)  # refreshes
            return
        self.refresh_dataset()

    # ------------------------------------------------------------------ this group
    def set_result(self, result: GroupResult | None) -> None:
        self.group_table.setSortingEnabled(False)
        self.group_table.setRowCount(0)
        self.joints_3d.set_result(result)
        self._group_path = result.group_path if result else None
        if result is None:
            self.group_label.setText("No group averaged")
            self.group_table.setSortingEnabled(True)
            return
        flagged = set(result.flagged_channels())
        self.group_label.setText(
            f"{result.group_path}: mean over the {len(result.recording_names)} recordings of each channel (degrees)"
        )
        self.group_table.setRowCount(len(result.channels))
        for row, channel in enumerate(result.channels):
            name = QTableWidgetItem(channel)
            name.setData(Qt.UserRole, channel)
            self.group_table.setItem(row, 0, name)
            for column, (metric, method) in enumerate(METRIC_COLUMNS, start=1):
                value = result.metrics.get(method, {}).get(channel)
                self.group_table.setItem(row, column, NumberItem(getattr(value, metric) if value else None))
            mark = QTableWidgetItem("⚑" if channel in flagged else "")
            if channel in flagged:
                mark.setForeground(QBrush(QColor(FLAGGED_COLOR)))
            self.group_table.setItem(row, 5, mark)
        self.group_table.setSortingEnabled(True)

    def _group_cell_clicked(self, row: int, _column: int) -> None:
        item = self.group_table.item(row, 0)
        if item is not None and self._group_path is not None:
            self.cellActivated.emit(self._group_path, item.data(Qt.UserRole))

    # ------------------------------------------------------------------ dataset
    def refresh_dataset(self) -> None:
        if self._matrix_source is None:
            return
        self._fill_table1(self._table1_source() if self._table1_source else {})
        if self._summary_3d_source is not None:
            self.summary_3d.fill(self._summary_3d_source())
        metric, template = self.heatmap_choice.currentData(), self.heatmap_template.currentData()
        self._heatmap_joints = metric not in ("rmsd", "dtwn")
        if self._heatmap_joints and self._joint_source is not None:
            rows, columns, matrix = self._joint_source(template, metric)
        elif self._heatmap_joints:
            rows, columns, matrix = [], [], np.zeros((0, 0))
        else:
            rows, columns, matrix = self._matrix_source(metric, template)
        self._rows, self._columns = rows, columns
        what = "joints" if self._heatmap_joints else "channels"
        self.dataset_label.setText(
            f"{len(rows)} averaged group(s) × {len(columns)} {what} (in brackets: the paper)"
            if rows
            else "Average groups to fill Table 1 and the heatmaps"
        )
        self._fill_heatmap(rows, columns, matrix, self.heatmap_choice.currentText())

    def _fill_table1(self, summary: dict) -> None:
        for column, (metric, method) in enumerate(METRIC_COLUMNS):
            key = f"{metric}_{method}"
            cell = summary.get(key)
            paper = PAPER_TABLE1.get(key, {})
            for row, (stat, _label) in enumerate(STATISTICS):
                if cell is None:
                    text = "—"
                elif stat == "mean":
                    text = f"{cell['mean']:.2f} ± {cell['sd']:.2f}"
                else:
                    text = f"{cell[stat]:.2f}"
                if paper:
                    p = f"{paper['mean']:.2f} ± {paper['sd']:.2f}" if stat == "mean" else f"{paper[stat]:.2f}"
                    text += f"  ({p})"
                item = QTableWidgetItem(text)
                item.setTextAlignment(Qt.AlignCenter)
                self.table1.setItem(row, column, item)

    def _fill_heatmap(self, rows: list[str], columns: list[str], matrix: np.ndarray, metric: str) -> None:
        self.heatmap.clear()
        self.heatmap.setRowCount(len(rows))
        self.heatmap.setColumnCount(len(columns))
        self.heatmap.setVerticalHeaderLabels(rows)
        self.heatmap.setHorizontalHeaderLabels(columns)
        finite = matrix[np.isfinite(matrix)] if matrix.size else np.array([])
        # as in the figures: clip the colours at the 98th percentile so a few bad cells do not flatten the rest
        top = float(np.percentile(finite, 98)) if finite.size else 1.0
        colormap = pg.colormap.get(METRIC_COLORMAP)
        for i in range(len(rows)):
            for j in range(len(columns)):
                value = matrix[i, j]
                item = QTableWidgetItem("" if not np.isfinite(value) else f"{value:.1f}")
                item.setTextAlignment(Qt.AlignCenter)
                item.setToolTip(f"{rows[i]} · {columns[j]}: {metric} {value:.2f}")
                if np.isfinite(value):
                    fraction = min(1.0, value / top) if top > 0 else 0.0
                    color = colormap.map(fraction, mode="qcolor")
                    item.setBackground(QBrush(color))
                    item.setForeground(QBrush(QColor("black") if fraction > 0.6 else QColor("white")))
                self.heatmap.setItem(i, j, item)
        font = self.heatmap.font()
        font.setPointSizeF(max(6.0, self.font().pointSizeF() * 0.8))
        self.heatmap.setFont(font)
        self.heatmap.horizontalHeader().updateGeometry()

    def _heatmap_clicked(self, row: int, column: int) -> None:
        if row < len(self._rows) and column < len(self._columns):
            (self.jointActivated if self._heatmap_joints else self.cellActivated).emit(
                self._rows[row], self._columns[column]
            )
