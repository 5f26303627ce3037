"""The roles editor: which joint of the training skeleton plays each body role, changed from the
skeleton's own joints and saved as a roles file the Recognition tab then uses.

It shows a :class:`~mocap_studio.recognition.role_editing.RoleEditing` and changes it only
through its commands; checking and writing the file happen there.
"""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import Signal
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import (
    QComboBox,
    QDialog,
    QFileDialog,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
)

from ..core.errors import MocapInputError
from ..recognition.role_editing import RoleEditing
from ..render.palette import FLAGGED_COLOR, HINT_TEXT

NO_JOINT = "— none —"


class RolesEditor(QDialog):
    rolesSaved = Signal(str)  # the roles file written

    def __init__(self, editing: RoleEditing, parent=None, start_folder: str = ""):
        super().__init__(parent)
        self.editing = editing
        self._start_folder = start_folder
        self.setWindowTitle("Body roles")
        self.resize(560, 640)
        layout = QVBoxLayout(self)
        naming = editing.builtin.naming
        intro = QLabel(
            f"Joints of <b>{editing.source.name}</b>'s skeleton ({len(editing.joints)} joints, read as "
            f"{naming}). Choose another joint for a role where the naming got it wrong."
        )
        intro.setWordWrap(True)
        layout.addWidget(intro)
        self.table = QTableWidget(0, 3)
        self.table.setHorizontalHeaderLabels(["Role", "Joint", ""])
        self.table.verticalHeader().setVisible(False)
        self.table.horizontalHeader().setSectionResizeMode(1, QHeaderView.Stretch)
        layout.addWidget(self.table, 1)
        self.problem_label = QLabel("")
        self.problem_label.setObjectName("rolesProblem")
        self.problem_label.setWordWrap(True)
        self.problem_label.setStyleSheet(f"QLabel {{ color: {FLAGGED_COLOR}; }}")
        layout.addWidget(self.problem_label)
        buttons = QHBoxLayout()
        self.reset_button = QPushButton("Built-in naming", toolTip="Forget every choice of yours")
        self.reset_button.clicked.connect(self.reset)
        self.save_button = QPushButton(
            "Save as roles file…", toolTip="Write your choices and use them for the next run"
        )
        self.save_button.clicked.connect(self._ask_save)
        close = QPushButton("Close")
        close.clicked.connect(self.close)
        buttons.addWidget(self.reset_button)
        buttons.addStretch(1)
        buttons.addWidget(self.save_button)
        buttons.addWidget(close)
        layout.addLayout(buttons)
        self._fill()

    def _fill(self) -> None:
        rows = self.editing.rows()
        self.table.setRowCount(len(rows))
        for row, (role, joint, how) in enumerate(rows):
            self.table.setItem(row, 0, QTableWidgetItem(role.replace("_", " ")))
            box = QComboBox()
            box.addItems([NO_JOINT, *self.editing.joints])
            box.setCurrentText(joint or NO_JOINT)
            box.currentTextChanged.connect(lambda text, r=role: self.assign(r, None if text == NO_JOINT else text))
            self.table.setCellWidget(row, 1, box)
            note = QTableWidgetItem(how)
            note.setForeground(QBrush(QColor(FLAGGED_COLOR if how == "missing" else HINT_TEXT)))
            self.table.setItem(row, 2, note)
        self._show_problem()

    def combo(self, role: str) -> QComboBox:
        return self.table.cellWidget([r for r, _, _ in self.editing.rows()].index(role), 1)

    def assign(self, role: str, joint: str | None) -> None:
        self.editing.assign(role, joint)
        row = [r for r, _, _ in self.editing.rows()].index(role)
        how = self.editing.rows()[row][2]
        self.table.item(row, 2).setText(how)
        self._show_problem()

    def reset(self) -> None:
        self.editing.reset()
        self._fill()

    def _show_problem(self) -> None:
        problem = self.editing.problem()
        self.problem_label.setText(problem or "")
        self.save_button.setEnabled(problem is None)

    def save(self, path) -> None:
        """Write the roles file and say so (the Recognition tab then uses it)."""
        try:
            written = self.editing.save(path)
        except MocapInputError as exc:
            self.problem_label.setText(exc.describe())
            return
        self.problem_label.setText("")
        self.rolesSaved.emit(str(written))

    def _ask_save(self) -> None:
        start = str(Path(self._start_folder) / "roles.json") if self._start_folder else "roles.json"
        path, _ = QFileDialog.getSaveFileName(self, "Save the roles", start, "Roles files (*.json);;All files (*)")
        if path:
            self.save(path)
