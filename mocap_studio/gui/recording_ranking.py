"""One recording against the training set: the class it is taken for, the margin, and every class
ranked by the distance of its nearest template, each a click away from the Compare tab."""

from __future__ import annotations

import math

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import QGroupBox, QHeaderView, QLabel, QPushButton, QTableWidget, QTableWidgetItem, QVBoxLayout

from ..recognition.settings import Verdict

HINT = "Drop a BVH file on this tab, or open one with “Classify a recording…”."


class RecordingRanking(QGroupBox):
    compareRequested = Signal(str)  # the class whose nearest template the recording goes beside

    def __init__(self, parent=None):
        super().__init__("A recording against the training set", parent)
        self.verdict: Verdict | None = None
        self.verdict_label = QLabel(HINT)
        self.verdict_label.setObjectName("recognitionVerdict")
        self.verdict_label.setWordWrap(True)
        self.table = QTableWidget(0, 4)
        self.table.setHorizontalHeaderLabels(["Class", "DTWn", "Nearest template", ""])
        self.table.verticalHeader().setVisible(False)
        self.table.setEditTriggers(QTableWidget.NoEditTriggers)
        self.table.setSelectionBehavior(QTableWidget.SelectRows)
        header = self.table.horizontalHeader()
        for column in (0, 1, 3):
            header.setSectionResizeMode(column, QHeaderView.ResizeToContents)
        header.setSectionResizeMode(2, QHeaderView.Stretch)
        self.compare_winner_button = QPushButton("Compare with the winning template")
        self.compare_winner_button.clicked.connect(lambda: self.compareRequested.emit(self.verdict.decision.predicted))
        self.compare_winner_button.setEnabled(False)
        col = QVBoxLayout(self)
        col.addWidget(self.verdict_label)
        col.addWidget(self.table, 1)
        col.addWidget(self.compare_winner_button)

    def show_verdict(self, verdict: Verdict) -> None:
        self.verdict = verdict
        decision = verdict.decision
        margin = "∞" if math.isinf(decision.margin) else f"{decision.margin:.2f}"
        self.verdict_label.setText(
            f"<b>{verdict.name}</b> is <b>{decision.predicted.replace('_', ' ')}</b> — margin {margin} "
            f"(the runner-up's distance over the winner's; 1.0 is a coin toss)<br>{verdict.options.describe()}"
            + (
                "<br><i>It is one of the training recordings, so it is part of its class's templates.</i>"
                if verdict.in_training
                else ""
            )
        )
        rows = verdict.rows()
        self.table.setRowCount(len(rows))
        for row, (label, distance, template) in enumerate(rows):
            votes = decision.votes.get(label) if decision.votes else None
            name = label.replace("_", " ") + (f" ({votes} vote{'s' if votes > 1 else ''})" if votes else "")
            cells = [QTableWidgetItem(name), QTableWidgetItem(f"{distance:.3f}"), QTableWidgetItem(template)]
            cells[1].setTextAlignment(Qt.AlignRight | Qt.AlignVCenter)
            cells[2].setToolTip(template)  # elided in a narrow pane
            for column, cell in enumerate(cells):
                font = cell.font()
                font.setBold(row == 0)
                cell.setFont(font)
                self.table.setItem(row, column, cell)
            button = QPushButton("Compare", toolTip=f"Show {verdict.name} beside this template in the Compare tab")
            button.clicked.connect(lambda _=False, c=label: self.compareRequested.emit(c))
            self.table.setCellWidget(row, 3, button)
        self.compare_winner_button.setEnabled(True)

    def compare_button(self, label: str) -> QPushButton:
        """The "Compare" button of class ``label``'s row."""
        row = [c for c, _, _ in self.verdict.rows()].index(label)
        return self.table.cellWidget(row, 3)
