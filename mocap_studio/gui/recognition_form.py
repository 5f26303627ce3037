"""The Recognition tab's form: training and test sets, roles, protocol, feature set, template
method and mode (and k), sets and classes. It shows a Qt-free
:class:`~mocap_studio.recognition.settings.RecognitionSettings` (``show_settings``) and sends
each edit as the settings it makes (``settingsEdited``); it holds nothing else."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QSize, Qt, Signal
from PySide6.QtWidgets import (
    QComboBox,
    QFileDialog,
    QFormLayout,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QPushButton,
    QSpinBox,
    QToolButton,
    QVBoxLayout,
    QWidget,
)

from ..core.methods import label as method_label
from ..core.methods import method_keys
from ..recognition.options import FEATURE_SET_LABELS, TEMPLATE_MODE_LABELS
from ..recognition.settings import RecognitionSettings
from .observe import quietly

PROTOCOL_CHOICES = (
    ("Leave-one-out within the training set", "loo"),
    ("Leave-one-set-out within the training set", "loso"),
    ("Training set → test set", "cross-set"),
)
SET_RULES = (
    ("folder", "the folders above each group (sessions)"),
    ("none", "all recordings one set"),
    (r"_([a-z-]+)_\d+\.bvh$", "Bandai Namco's style, from the file name"),
)


class ShrinkingComboBox(QComboBox):
    """As wide as its longest choice when there is room, down to about 16 characters (the text
    elided) when there is not: the tab fits a laptop screen beside the docks."""

    def minimumSizeHint(self) -> QSize:
        hint = super().minimumSizeHint()
        hint.setWidth(min(hint.width(), self.fontMetrics().horizontalAdvance("x" * 16) + 36))
        return hint


def combo(choices, tooltip: str = "") -> QComboBox:
    box = ShrinkingComboBox(toolTip=tooltip)
    for text, value in choices:
        box.addItem(text, value)
    return box


def choose(box: QComboBox, value) -> None:
    """Select the item whose data is ``value`` (as a user picks it)."""
    index = box.findData(value)
    if index < 0:
        raise ValueError(f"no choice {value!r}")
    box.setCurrentIndex(index)


class RecognitionForm(QWidget):
    editRolesRequested = Signal()
    settingsEdited = Signal(object)  # the RecognitionSettings the form shows after an edit

    def __init__(self, parent: QWidget | None = None):
        super().__init__(parent)
        self.start_folder = ""  # where the dialogs open when a field is empty
        self.train_edit = QLineEdit(placeholderText="folder whose technique groups are the classes")
        self.test_edit = QLineEdit(placeholderText="folder with recordings to classify (cross-set)")
        self.roles_edit = QLineEdit(placeholderText="roles file (empty: the built-in namings of common producers)")
        self.edit_roles_button = QPushButton(
            "Edit roles…", toolTip="Which joint of the training skeleton plays each body role"
        )
        self.edit_roles_button.clicked.connect(self.editRolesRequested)
        form = QFormLayout(self)
        form.setContentsMargins(0, 0, 0, 0)
        form.addRow(
            "Training set", self._path_row(self.train_edit, lambda: self._ask_folder(self.train_edit, "Training set"))
        )
        form.addRow("Test set", self._path_row(self.test_edit, lambda: self._ask_folder(self.test_edit, "Test set")))
        roles = self._path_row(self.roles_edit, self._ask_roles_file)
        roles.addWidget(self.edit_roles_button)
        form.addRow("Roles", roles)
        form.addRow(self._create_choices())
        for edit in (self.train_edit, self.test_edit, self.roles_edit, self.classes_edit):
            edit.textChanged.connect(self._edited)
        for box in (self.protocol_box, self.features_box, self.method_box, self.mode_box):
            box.currentIndexChanged.connect(self._edited)
        self.sets_box.currentTextChanged.connect(self._edited)
        self.k_spin.valueChanged.connect(self._edited)
        self.set_busy(False)

    def _edited(self, *_) -> None:
        self.settingsEdited.emit(self.settings())

    def show_settings(self, settings: RecognitionSettings) -> None:
        """Show ``settings`` (the model's), sending nothing back; a field already showing its
        value is left alone (typing goes on where it was)."""
        for edit, text in (
            (self.train_edit, settings.train),
            (self.test_edit, settings.test),
            (self.roles_edit, settings.roles),
            (self.classes_edit, settings.classes),
        ):
            if edit.text().strip() != text:
                quietly(edit, lambda edit=edit, text=text: edit.setText(text))
        for box, value in (
            (self.protocol_box, settings.protocol),
            (self.features_box, settings.features),
            (self.method_box, settings.method),
            (self.mode_box, settings.templates),
        ):
            if box.currentData() != value:
                quietly(box, lambda box=box, value=value: choose(box, value))
        if (self.sets_box.currentText().strip() or "folder") != settings.sets:
            quietly(self.sets_box, lambda: self.sets_box.setEditText(settings.sets))
        if self.k_spin.value() != settings.k:
            quietly(self.k_spin, lambda: self.k_spin.setValue(settings.k))
        self.set_busy(self._busy)  # the test set and k follow the protocol and mode

    def set_start_folder(self, folder) -> None:
        """Where the dialogs open when a field is empty (the open dataset)."""
        self.start_folder = str(folder) if folder else ""

    def _path_row(self, edit: QLineEdit, ask) -> QHBoxLayout:
        row = QHBoxLayout()
        row.addWidget(edit, 1)
        button = QToolButton(text="…", toolTip="Choose")
        button.clicked.connect(ask)
        row.addWidget(button)
        return row

    def _create_choices(self) -> QVBoxLayout:
        self.protocol_box = combo(PROTOCOL_CHOICES)
        self.features_box = combo([(text, name) for name, text in FEATURE_SET_LABELS.items()], "What the DTW compares")
        self.method_box = combo([(method_label(m), m) for m in method_keys()], "Averaging that makes each template")
        self.mode_box = combo([(text, mode) for mode, text in TEMPLATE_MODE_LABELS.items()], "Templates per class")
        self.k_spin = QSpinBox(minimum=1, maximum=25, value=1, toolTip="Neighbours that vote")
        self.sets_box = ShrinkingComboBox(
            editable=True,
            toolTip="What a recording's set (session, style) is: folder, none, "
            "or a regular expression whose first group, searched in the file's path, names it",
        )
        for rule, meaning in SET_RULES:
            self.sets_box.addItem(rule)
            self.sets_box.setItemData(self.sets_box.count() - 1, meaning, Qt.ToolTipRole)
        self.classes_edit = QLineEdit(placeholderText="regular expression, e.g. geri (empty: every group)")
        for box in (self.protocol_box, self.mode_box):
            box.currentIndexChanged.connect(lambda _: self.set_busy(self._busy))
        rows = QVBoxLayout()
        for widgets in (
            (("Protocol", self.protocol_box), ("Features", self.features_box)),
            (
                ("Templates", self.method_box),
                ("", self.mode_box),
                ("k", self.k_spin),
                ("Sets", self.sets_box),
                ("Classes", self.classes_edit),
            ),
        ):
            row = QHBoxLayout()
            for label, widget in widgets:
                if label:
                    row.addWidget(QLabel(label))
                row.addWidget(widget, 1 if widget in (self.classes_edit, self.features_box) else 0)
            rows.addLayout(row)
        return rows

    def settings(self) -> RecognitionSettings:
        """What the form asks for."""
        return RecognitionSettings(
            train=self.train_edit.text().strip(),
            test=self.test_edit.text().strip(),
            protocol=self.protocol_box.currentData(),
            features=self.features_box.currentData(),
            method=self.method_box.currentData(),
            templates=self.mode_box.currentData(),
            k=self.k_spin.value(),
            sets=self.sets_box.currentText().strip() or "folder",
            classes=self.classes_edit.text().strip(),
            roles=self.roles_edit.text().strip(),
        )

    def set_busy(self, busy: bool) -> None:
        """Nothing to change while a classification runs; the test set only for cross-set, k only
        and the method never for the nearest recordings."""
        self._busy = busy
        knn = self.mode_box.currentData() == "knn"
        self.test_edit.setEnabled(self.protocol_box.currentData() == "cross-set" and not busy)
        self.k_spin.setEnabled(knn and not busy)
        self.method_box.setEnabled(not knn and not busy)
        for widget in (
            self.train_edit,
            self.roles_edit,
            self.edit_roles_button,
            self.protocol_box,
            self.features_box,
            self.mode_box,
            self.sets_box,
            self.classes_edit,
        ):
            widget.setEnabled(not busy)

    def _start(self, text: str) -> str:
        return text or self.start_folder

    def _ask_folder(self, edit: QLineEdit, title: str) -> None:
        path = QFileDialog.getExistingDirectory(self, title, self._start(edit.text()))
        if path:
            edit.setText(path)

    def _ask_roles_file(self) -> None:
        start = self._start(self.roles_edit.text()) or str(Path(self.train_edit.text()).parent)
        path, _ = QFileDialog.getOpenFileName(self, "Roles file", start, "Roles files (*.json);;All files (*)")
        if path:
            self.roles_edit.setText(path)
